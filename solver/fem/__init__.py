"""Full 3D finite-strain continuum FEM of unit and block geometry (mm, N, MPa)."""
