"""Gymnasium environments over the morph-env reduced-order model (issue 5: not built yet)."""
