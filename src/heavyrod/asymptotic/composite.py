"""The uniformly valid composite solution (the paper stops short of it; derivation in
docs/asymptotics.md).

Additive composite of the two-term outer expansion and the one-term inner expansions at both clamps:

    R_c(s) = [R0(s) + eps R1(s)] + [A0 + eps R_hat0(xi)] + [A1 + eps R_check0(zeta)]
             - [A0 + s N + eps R1(0)] - [A1 + (1 - s) P + eps R1(1)],    xi = s/eps, zeta = (1 - s)/eps.

The brackets subtracted are the common parts: the outer expansion written in the inner variable and
truncated (Van Dyke's rule, two outer terms against one inner term).  Using ``R1(0)`` and ``R1(1)``
from Eqs. (43_2)/(44_2), each layer's contribution collapses to its exponentially decaying part
``eps L(x_layer)``, ``L = (2/k) [sech(k x + r0) e_rho + (1 - tanh(k x + r0)) N]``
(:meth:`ClampLayer.correction`), so

    d^nu R_c/ds^nu = R0^(nu) + eps R1^(nu) + eps^(1-nu) L_0^(nu)(xi) + (-1)^nu eps^(1-nu) L_1^(nu)(zeta).
"""
from __future__ import annotations

import numpy as np

from .inner import ClampLayer
from .outer import OuterExpansion

__all__ = ["composite", "common_bottom", "common_top"]


def composite(outer: OuterExpansion, bottom: ClampLayer, top: ClampLayer, epsilon: float, s,
              nu: int = 0) -> np.ndarray:
    """d^nu R_c/ds^nu at arclengths s (shape (m,)) -> shape (3, m), nu = 0..3."""
    s = np.atleast_1d(np.asarray(s, float))
    scale = epsilon ** (1 - nu)
    out = outer.R0(s, nu)
    out += epsilon * outer.R1(s, nu)                    # in place: fewer (3, m) temporaries
    out += scale * bottom.correction(s / epsilon, nu)
    out += (-1) ** nu * scale * top.correction((1.0 - s) / epsilon, nu)
    return out


def common_bottom(outer: OuterExpansion, bottom: ClampLayer, epsilon: float, s, nu: int = 0) -> np.ndarray:
    """d^nu/ds^nu of the common part at s = 0, A0 + s N + eps R1(0); shape (3, m)."""
    s = np.atleast_1d(np.asarray(s, float))
    if nu == 0:
        return (outer.A0 + epsilon * outer.R1_start)[:, None] + bottom.N[:, None] * s
    return np.repeat(bottom.N[:, None], s.size, axis=1) if nu == 1 else np.zeros((3, s.size))


def common_top(outer: OuterExpansion, top: ClampLayer, A1, epsilon: float, s, nu: int = 0) -> np.ndarray:
    """d^nu/ds^nu of the common part at s = 1, A1 + (1 - s) P + eps R1(1); shape (3, m)."""
    s = np.atleast_1d(np.asarray(s, float))
    if nu == 0:
        R1_end = outer.R1(np.array([1.0]))[:, 0]
        return (np.asarray(A1, float) + epsilon * R1_end)[:, None] + top.N[:, None] * (1.0 - s)
    return np.repeat(-top.N[:, None], s.size, axis=1) if nu == 1 else np.zeros((3, s.size))
