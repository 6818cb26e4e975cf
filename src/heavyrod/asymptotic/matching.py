"""Matching the outer expansion to the clamp layers (Section 3.3, Eqs. 43-44).

O(1): ``R0(0) = A0`` fixes (X0, Y0, Z0) and ``R0(1) = A1`` (Eq. 44_1) fixes C0
(:func:`~heavyrod.asymptotic.outer.catenary_constant`).  O(epsilon): the layers' far fields require

    R1(0) = -rho_inf e_rho + (h0 - 2/sqrt|C0|) N,                        (Eq. 43_2)
    R1(1) = -sigma_inf e_sigma + (h1 - 2/sqrt|j - C0|) P,                (Eq. 44_2)

six linear equations for C1 and the integration constants of R1.  With R1 written from its value at
s = 0, they decouple: R1(0) is given, and C1 solves ``G C1 = R1(1) - R1(0)`` with the 3x3 influence
matrix G of Eq. (19) (:meth:`OuterExpansion.influence_matrix`), which is minus the integral of the
projector normal to the catenary tangent over W -- positive definite up to the sign alpha.
"""
from __future__ import annotations

import numpy as np

from .inner import ClampLayer
from .outer import OuterExpansion

__all__ = ["first_order_outer"]


def first_order_outer(A0, C0, alpha: float, bottom: ClampLayer, top: ClampLayer) -> OuterExpansion:
    """The two-term outer expansion (branch sign ``alpha``) whose R1 satisfies Eqs. (43_2) and (44_2)."""
    R1_start = bottom.matching_shift
    zero = OuterExpansion(A0=np.asarray(A0, float), C0=np.asarray(C0, float), alpha=alpha, C1=np.zeros(3),
                          R1_start=R1_start)
    C1 = np.linalg.solve(zero.influence_matrix(), top.matching_shift - R1_start)
    return OuterExpansion(A0=zero.A0, C0=zero.C0, alpha=alpha, C1=C1, R1_start=R1_start)
