"""Scenes: frozen descriptions of units and blocks, and stimulus protocols."""
from .builders import (bending_block, curling_block, elongation_block, gripper, ring,
                       s_shape, unit)
from .protocol import Protocol, Step, lock_and_unload, table1
from .scene import Cell, Finger, RigidObject, Scene

__all__ = ["Cell", "Finger", "Protocol", "RigidObject", "Scene", "Step", "bending_block",
           "curling_block", "elongation_block", "gripper", "lock_and_unload", "ring",
           "s_shape", "table1", "unit"]
