"""Matched asymptotic solution of Section 3: outer catenary R0 + eps R1 (Eqs. 16-19), leading-order
clamp layers (Eqs. 20-39, corrected Eqs. 35/39), matching (Eqs. 43-44) and the uniformly valid
composite.  Entry point :func:`solve`; corrections to the printed formulas in docs/corrections.md.
"""
from .composite import common_bottom, common_top, composite
from .inner import ClampLayer, LayerError, layer_twist
from .matching import first_order_outer
from .outer import I1, I2, I3, CatenaryError, OuterExpansion, branch_sign, catenary_constant
from .solution import AsymptoticSolution, solve

__all__ = ["solve", "AsymptoticSolution", "OuterExpansion", "ClampLayer", "catenary_constant",
           "branch_sign", "first_order_outer", "composite", "common_bottom", "common_top", "layer_twist", "I1", "I2",
           "I3", "CatenaryError", "LayerError"]
