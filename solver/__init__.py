"""morph-env simulator core: material laws, scenes, reduced-order and full FEM models.

Units: mm, N, MPa, s, K throughout (pH unitless); conversions happen at the boundary.
"""
