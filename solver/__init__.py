"""morph-env simulator core: material laws, scenes, reduced-order and full FEM models.

Units: mm, N, MPa, s, K throughout (pH unitless); conversions happen at the boundary.
"""

from ._numba_cache import guard as _guard

_guard()   # before any kernel module is imported

from . import scenes  # noqa: E402
from .result import Result  # noqa: E402
from .simulate import simulate  # noqa: E402

__all__ = ["Result", "scenes", "simulate"]
