"""Outer expansion of Section 3.1: the 3-D catenary R0 (Eq. 16) and its O(epsilon) correction R1
(Eqs. 18-19), with the O(1) matching equations A1 = R0(1) (Eq. 44_1) solved for C0.

Notation (paper symbols in ASCII).  ``C0 = (c_x, c_y, c_z)``, ``alpha`` = -1 on the tensile branch and
+1 on the compressive one (the paper's ``alpha = c_x/|c_x|``, which is the branch sign only when
a1 > 0), ``H = sqrt(c_x^2 + c_z^2)`` (the horizontal force),
``p = s - c_y`` and ``W = |s j - C0| = sqrt(H^2 + p^2)``.  From Eq. (15_1), ``T0 R0' = s j - C0`` with
``T0 = -alpha W``, so the outer tangent is ``R0' = -alpha (s j - C0) / W``.

Conventions that differ from the printed text (see docs/corrections.md):

* Eqs. (16) and (19) write ``|c_x|`` for ``alpha c_x``: equal only when a1 > 0.  With the end behind
  the start (a1 < 0) the tensile branch has c_x > 0, and with a1 = 0 the paper's alpha is 0/0; here
  alpha is the branch sign and ``|c_x|`` is replaced by ``alpha c_x`` throughout.
* Eq. (16_3) reads ``z0 = (c_z/c_x) x0 + Z0``; it holds only for X0 = 0.  In general
  ``z0 = (c_z/c_x) (x0 - X0) + Z0``, i.e. (X0, Y0, Z0) = R0(0) = A0.
* R1 is written with definite integrals from 0, ``R1(s) = R1(0) + K(s) - K(0)``, where ``K(s)`` is
  the printed Eq. (19) without its constants (built from the printed I1, I2, I3, verified correct).
  The paper's constants are ``(X1, Y1, Z1) = R1(0) - K(0)`` (:attr:`OuterExpansion.X1`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..problem import Branch

__all__ = ["CatenaryError", "catenary_constant", "branch_sign", "OuterExpansion", "I1", "I2", "I3"]

_J = np.array([0.0, 1.0, 0.0])


class CatenaryError(ValueError):
    """The O(1) matching equations (44_1) have no catenary root for this end geometry."""


def _solve_sinhc(ratio: float) -> float:
    """The root u > 0 of sinh(u)/u = ratio (> 1), by Newton's method from a bracketing start."""
    # Start: sinh(u)/u ~ 1 + u^2/6 for small u, ~ e^u/(2u) for large u; Newton on log is monotone.
    u = math.sqrt(6.0 * (ratio - 1.0)) if ratio < 3.0 else math.log(2.0 * ratio * math.log(2.0 * ratio) + 1.0)
    for _ in range(60):
        # f(u) = log(sinh u / u) - log(ratio); f' = coth u - 1/u.  Series near 0 for accuracy.
        if u < 1e-4:
            f = u * u / 6.0 - math.log(ratio)
            df = u / 3.0
        else:
            f = math.log(math.sinh(u) / u) - math.log(ratio) if u < 700.0 else u - math.log(2.0 * u * ratio)
            df = 1.0 / math.tanh(u) - 1.0 / u
        step = f / df
        u = max(u - step, 0.5 * u)
        if abs(step) <= 1e-15 * max(u, 1.0):
            break
    return u


def branch_sign(branch: Branch) -> float:
    """alpha: -1 on the tensile branch (T0 = W > 0), +1 on the compressive one (T0 = -W < 0)."""
    return -1.0 if Branch(branch) is Branch.TENSILE else 1.0


def catenary_constant(A0, A1, branch: Branch = Branch.TENSILE) -> np.ndarray:
    """C0 from the O(1) matching equations A1 = R0(1) (Eq. 44_1), with R0(0) = A0 (Eq. 43_1).

    The catenary lies in the vertical plane through A0 and A1 (angle chi = arctan(c_z/c_x) of Eq. 16).
    With horizontal span d, rise a = (A1 - A0).j and length 1, the horizontal force H solves
    ``2 H sinh(d / 2H) = sqrt(1 - a^2)`` and the vertical force at s = 0 follows in closed form
    (``tanh u_m = a`` at the mid-span parameter).  The compressive branch (alpha = +1) is the tensile
    solution of the problem mirrored in the horizontal plane (a -> -a) with the horizontal force reversed.

    Returns C0, shape (3,).  Raises :class:`CatenaryError` if the chord is vertical (d = 0) or too long.
    """
    chord = np.asarray(A1, float) - np.asarray(A0, float)
    d = math.hypot(chord[0], chord[2])
    a = chord[1] if branch is Branch.TENSILE else -chord[1]
    q = 1.0 - a * a
    if not (q > 0.0 and d > 1e-12 * max(1.0, abs(a)) and d * d < q):
        raise CatenaryError(f"no catenary of length 1 spans the chord {chord.tolist()} "
                            "(vertical or too long)")
    u_half = _solve_sinhc(math.sqrt(q) / d)
    H = d / (2.0 * u_half)
    u0 = math.atanh(a) - u_half
    c_y = -H * math.sinh(u0)
    sign = -1.0 if branch is Branch.TENSILE else 1.0
    return np.array([sign * H * chord[0] / d, c_y, sign * H * chord[2] / d])


def I1(s, C0) -> np.ndarray:
    """I1(s) of Eq. (19): -(c_y - s) / ((c_x^2 + c_z^2) W); an antiderivative of 1/W^3."""
    H2 = C0[0] ** 2 + C0[2] ** 2
    p = np.asarray(s, float) - C0[1]
    return p / (H2 * np.sqrt(H2 + p * p))


def I2(s, C0) -> np.ndarray:
    """I2(s) of Eq. (19): 1/W; an antiderivative of -(s - c_y)/W^3."""
    p = np.asarray(s, float) - C0[1]
    return 1.0 / np.sqrt(C0[0] ** 2 + C0[2] ** 2 + p * p)


def I3(s, C0) -> np.ndarray:
    """I3(s) of Eq. (19): (c_y - s)/W - asinh((c_y - s)/H); an antiderivative of (s - c_y)^2/W^3."""
    H = math.hypot(C0[0], C0[2])
    p = np.asarray(s, float) - C0[1]
    return -p / np.sqrt(H * H + p * p) + np.arcsinh(p / H)


def _inverse_W_powers(p, H2, m: int, nu_max: int) -> list[np.ndarray]:
    """[d^k/ds^k W^-m for k = 0..nu_max] with W^2 = H2 + p^2 and dp/ds = 1; each shape of p."""
    W2 = H2 + p * p
    base = W2 ** (-0.5 * m)
    out = [base]
    if nu_max >= 1:
        out.append(-m * p * base / W2)
    if nu_max >= 2:
        out.append((-m + m * (m + 2) * p * p / W2) * base / W2)
    return out


@dataclass(frozen=True)
class OuterExpansion:
    """The two-term outer expansion R0 + epsilon R1 (Eqs. 14, 16, 18, 19).

    Attributes
    ----------
    A0 : R0(0), shape (3,) (Eq. 43_1; the paper's (X0, Y0, Z0)).
    C0 : O(1) constant vector, shape (3,).
    alpha : branch sign, -1 tensile, +1 compressive (:func:`branch_sign`).
    C1 : O(epsilon) constant vector (d_x, d_y, d_z), shape (3,).
    R1_start : R1(0), shape (3,) (from Eq. 43_2).
    """

    A0: np.ndarray
    C0: np.ndarray
    alpha: float
    C1: np.ndarray
    R1_start: np.ndarray

    @property
    def H(self) -> float:
        """Horizontal force sqrt(c_x^2 + c_z^2)."""
        return math.hypot(self.C0[0], self.C0[2])

    @property
    def chi(self) -> float:
        """Angle of the catenary plane with the (i, j) plane, chi = arctan(c_z/c_x) (after Eq. 16)."""
        return math.atan(self.C0[2] / self.C0[0])

    @property
    def X0(self) -> np.ndarray:
        """(X0, Y0, Z0) of Eq. (16) in the corrected form z0 = (c_z/c_x)(x0 - X0) + Z0: equal to A0."""
        return self.A0

    @property
    def X1(self) -> np.ndarray:
        """(X1, Y1, Z1) of Eq. (19) (indefinite I1, I2, I3): R1(0) - K(0)."""
        return self.R1_start - self._K(np.array([0.0]))[:, 0]

    @property
    def W_min(self) -> float:
        """min over [0, 1] of W = |s j - C0| (the smallest outer tension magnitude)."""
        p = min(max(self.C0[1], 0.0), 1.0) - self.C0[1]
        return math.hypot(self.H, p)

    @property
    def curvature_max(self) -> float:
        """max over [0, 1] of the catenary's curvature |R0''| = H/W^2 (at the lowest tension)."""
        return self.H / self.W_min**2

    def tension0(self, s) -> np.ndarray:
        """Leading-order outer (effective) tension T0 = s (R0'.j) - C0.R0' = -alpha W, shape (m,)."""
        p = np.atleast_1d(np.asarray(s, float)) - self.C0[1]
        return -self.alpha * np.sqrt(self.H**2 + p * p)

    def R0(self, s, nu: int = 0) -> np.ndarray:
        """d^nu R0/ds^nu, Eq. (16) (nu = 0) and R0' = -alpha (s j - C0)/W (nu >= 1); shape (3, m)."""
        s = np.atleast_1d(np.asarray(s, float))
        c_x, c_y, c_z = self.C0
        H2 = c_x * c_x + c_z * c_z
        H = math.sqrt(H2)
        p = s - c_y
        if nu == 0:
            F = np.arcsinh(p / H) + math.asinh(c_y / H)     # int_0^s ds/W
            W = np.sqrt(H2 + p * p)
            W_0 = math.hypot(H, c_y)
            a = self.alpha
            return self.A0[:, None] + np.stack([a * c_x * F, -a * (W - W_0), a * c_z * F])
        # v = s j - C0 = p j - (c_x, 0, c_z): R0' = -alpha [j (p W^-1) - (c_x, 0, c_z) W^-1], Leibniz in
        # the scalar factors (p is linear in s).
        k = nu - 1
        w = _inverse_W_powers(p, H2, 1, k)
        pw = p * w[k] + k * w[k - 1] if k >= 1 else p * w[0]
        a = -self.alpha
        return np.stack([-a * c_x * w[k], a * pw, -a * c_z * w[k]])

    def _K(self, s) -> np.ndarray:
        """The printed Eq. (19) without (X1, Y1, Z1): -alpha [int v v^T/W^3 - int 1/W] C1, shape (3, m).

        I1, I2, I3 are evaluated inline from one W (same formulas as :func:`I1`, :func:`I2`, :func:`I3`).
        """
        c_x, c_y, c_z = self.C0
        d_x, d_y, d_z = self.C1
        H2 = c_x * c_x + c_z * c_z
        p = np.asarray(s, float) - c_y
        i2 = 1.0 / np.sqrt(H2 + p * p)
        i1 = p * i2 / H2
        i3 = np.arcsinh(p / math.sqrt(H2)) - p * i2
        a, ax = self.alpha, self.alpha * c_x          # the printed |c_x| is alpha c_x
        return np.stack([(-ax * c_z * d_z + a * c_z**2 * d_x) * i1 - ax * d_y * i2 + a * d_x * i3,
                         a * H2 * d_y * i1 - (a * c_z * d_z + ax * d_x) * i2,
                         (-ax * c_z * d_x + a * c_x**2 * d_z) * i1 - a * c_z * d_y * i2 + a * d_z * i3])

    def R1(self, s, nu: int = 0) -> np.ndarray:
        """d^nu R1/ds^nu: Eq. (19) for nu = 0, Eq. (18) and its derivatives for nu >= 1; shape (3, m)."""
        s = np.atleast_1d(np.asarray(s, float))
        if nu == 0:
            return self.R1_start[:, None] + self._K(s) - self._K(np.array([0.0]))
        # Eq. (18) with T0 = -alpha W: R1' = -alpha [(C1.v) v W^-3 - C1 W^-1].  With v = p j - h,
        # h = (c_x, 0, c_z), g = C1.h: (C1.v) v = (d_y p^2 - g p) j + (g - d_y p) h, so
        # R1' = -alpha [j A + h B - C1 W^-1] with A = (d_y p^2 - g p) W^-3, B = (g - d_y p) W^-3:
        # scalar Leibniz products of quadratic polynomials in p (dp/ds = 1) and W^-3, W^-1.
        c_x, c_y, c_z = self.C0
        H2 = c_x * c_x + c_z * c_z
        p = s - c_y
        d_x, d_y, d_z = self.C1
        g = d_x * c_x + d_z * c_z
        k = nu - 1
        w3 = _inverse_W_powers(p, H2, 3, k)
        w1 = _inverse_W_powers(p, H2, 1, k)
        poly_A = [d_y * p * p - g * p, 2.0 * d_y * p - g, 2.0 * d_y]
        poly_B = [g - d_y * p, -d_y, 0.0]
        binom = [1, k, k * (k - 1) // 2]
        A = sum(binom[i] * poly_A[i] * w3[k - i] for i in range(k + 1))
        B = sum(binom[i] * poly_B[i] * w3[k - i] for i in range(k + 1))
        a = -self.alpha
        return np.stack([a * (c_x * B - d_x * w1[k]), a * (A - d_y * w1[k]), a * (c_z * B - d_z * w1[k])])

    def two_term(self, s, epsilon: float, nu: int = 0) -> np.ndarray:
        """d^nu/ds^nu of the two-term outer solution R0 + epsilon R1, shape (3, m)."""
        return self.R0(s, nu) + epsilon * self.R1(s, nu)

    def influence_matrix(self) -> np.ndarray:
        """G with R1(1) - R1(0) = G C1 (Eq. 19 is linear in C1), shape (3, 3)."""
        c_x, _, c_z = self.C0
        ch = np.array([c_x, 0.0, c_z])
        ends = np.array([0.0, 1.0])
        dI1, dI2, dI3 = (float(v[1] - v[0]) for v in (I1(ends, self.C0), I2(ends, self.C0), I3(ends, self.C0)))
        F = dI3 + (c_x**2 + c_z**2) * dI1
        # int_0^1 v v^T / W^3 with v = p j - ch: J2 = dI3, J1 = -dI2, J0 = dI1.
        M = dI3 * np.outer(_J, _J) + dI2 * (np.outer(_J, ch) + np.outer(ch, _J)) + dI1 * np.outer(ch, ch)
        return -self.alpha * (M - F * np.eye(3))
