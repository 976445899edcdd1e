"""Input checks at the package boundary.

Every check raises ``ValueError`` naming the parameter, the offending value and the
valid range, so a bad scene or action fails loudly before it reaches a kernel.
"""
from __future__ import annotations

import math

import numpy as np


def _fmt(value) -> str:
    arr = np.asarray(value)
    if arr.ndim == 0:
        return repr(arr.item())
    return f"array(shape={arr.shape})"


def check_scalar(name: str, value, lo: float = -math.inf, hi: float = math.inf,
                 *, lo_open: bool = False, hi_open: bool = False) -> float:
    """Return ``value`` as float if it is a finite real in the range, else raise."""
    lo_b, hi_b = ("(" if lo_open else "["), (")" if hi_open else "]")
    rng = f"{lo_b}{lo}, {hi}{hi_b}"
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r} is not a number; valid range {rng}") from None
    if arr.ndim != 0:
        raise ValueError(f"{name} must be a scalar, got shape {arr.shape}; valid range {rng}")
    x = float(arr)
    if not math.isfinite(x):
        raise ValueError(f"{name}={x!r} is not finite; valid range {rng}")
    bad_lo = x <= lo if lo_open else x < lo
    bad_hi = x >= hi if hi_open else x > hi
    if bad_lo or bad_hi:
        raise ValueError(f"{name}={x!r} is outside the valid range {rng}")
    return x


def check_array(name: str, value, lo: float = -math.inf, hi: float = math.inf,
                *, shape_tail: tuple[int, ...] | None = None,
                lo_open: bool = False, hi_open: bool = False) -> np.ndarray:
    """Return ``value`` as a float64 array whose entries are finite and in range.

    ``shape_tail`` fixes the trailing dimensions (e.g. ``(3, 3)`` for an array of
    deformation gradients).
    """
    lo_b, hi_b = ("(" if lo_open else "["), (")" if hi_open else "]")
    rng = f"{lo_b}{lo}, {hi}{hi_b}"
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r} is not numeric; valid range {rng}") from None
    if shape_tail is not None:
        k = len(shape_tail)
        if arr.ndim < k or tuple(arr.shape[arr.ndim - k:]) != tuple(shape_tail):
            raise ValueError(
                f"{name} has shape {arr.shape}; expected (..., {', '.join(map(str, shape_tail))})")
    if not np.all(np.isfinite(arr)):
        i = int(np.flatnonzero(~np.isfinite(arr.ravel()))[0])
        raise ValueError(f"{name} has a non-finite entry {arr.ravel()[i]!r} at flat index {i}; "
                         f"valid range {rng}")
    bad = (arr <= lo if lo_open else arr < lo) | (arr >= hi if hi_open else arr > hi)
    if np.any(bad):
        i = int(np.flatnonzero(bad.ravel())[0])
        raise ValueError(f"{name} has entry {arr.ravel()[i]!r} at flat index {i} outside the "
                         f"valid range {rng}")
    return arr


def check_choice(name: str, value, choices) -> str:
    if value not in choices:
        raise ValueError(f"{name}={value!r} is not one of {sorted(choices)}")
    return value


def check_int(name: str, value, lo: int = 1, hi: int = 10**9) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, (float, np.floating)) and float(value).is_integer():
            value = int(value)
        else:
            raise ValueError(f"{name}={value!r} must be an integer in [{lo}, {hi}]")
    v = int(value)
    if v < lo or v > hi:
        raise ValueError(f"{name}={v!r} is outside the valid range [{lo}, {hi}]")
    return v
