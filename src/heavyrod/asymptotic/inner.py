"""Leading-order clamp boundary layers of Section 3.2 (Eqs. 20-39), one class for both ends.

Both layers solve the same O(1) inner equation for the layer tangent tau = dR_layer/dx_layer:

    (G.tau) tau + tau'' + tau |tau'|^2 = G,                            (Eq. 22_1 and its s = 1 analogue)

with ``G = C0``, ``tau(0) = B0``, layer variable ``xi = s/epsilon`` at s = 0 (Eq. 20), and
``G = j - C0``, ``tau(0) = -B1``, ``zeta = (1 - s)/epsilon`` at s = 1 (Eq. 36).  A decaying layer
exists only when the tension in the layer ``-G.tau`` is positive, i.e. on the tensile branch
(alpha = -1): tau -> N = -G/|G|, which is the paper's N = alpha C0/|C0| (Eq. 25) and
P = alpha (j - C0)/|j - C0| (Eq. 38).  Writing tau = cos(phi) N + sin(phi) (-e_rho) gives the
inverted-pendulum separatrix phi'' = |G| sin(phi) with tan(phi/4) = tan(phi_0/4) exp(-sqrt|G| xi),
i.e. sin(phi/2) = sech(sqrt|G| xi + r0): Eq. (34) / (37) with

    sech^2 r0 = (1 - tau(0).N) / 2          (corrected Eqs. 35_1 / 39_1),

the *larger* root of the quadratic for sech^2 r0 when the layer turns the tangent through more than
90 degrees (tau(0).N < 0).  The printed Eqs. (35_1) and (39_1) take ``(1 - |tau(0).N|)/2`` -- the
smaller root -- which is right only for turns up to 90 degrees (docs/corrections.md).

Layer quantities are evaluated through ``E = exp(-x) = q exp(-k xi)``, ``x = k xi + r0``,
``q = exp(-r0) = tan(phi_0/4)`` so that nothing overflows and ``r0 = inf`` (no turn) is harmless:
``sech x = 2E/(1 + E^2)`` and ``1 - tanh x = 2E^2/(1 + E^2)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["LayerError", "ClampLayer", "layer_twist", "cross3"]

_PARALLEL_TOL = 1e-12


def cross3(a, b) -> np.ndarray:
    """a x b for two vectors of shape (3,) (np.cross costs ~10 us of overhead per call)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


class LayerError(ValueError):
    """The leading-order layer constants do not exist (no decaying layer, or undetermined plane)."""


def _sech_and_one_minus_tanh(E):
    """(sech x, 1 - tanh x, tanh x) from E = exp(-x), x >= 0; arrays of the shape of E."""
    d = 1.0 + E * E
    S = 2.0 * E / d
    U = 2.0 * E * E / d
    return S, U, 1.0 - U


def _x_derivatives(S, T, U, nu: int):
    """(d^nu/dx^nu sech x, d^nu/dx^nu (1 - tanh x)) for nu = 0..3 from S = sech, T = tanh, U = 1 - tanh."""
    if nu == 0:
        return S, U
    if nu == 1:
        return -S * T, -S * S
    if nu == 2:
        return S * (T * T - S * S), 2.0 * S * S * T
    if nu == 3:
        return S * T * (5.0 * S * S - T * T), 2.0 * S * S * (S * S - 2.0 * T * T)
    raise ValueError(f"nu = {nu}: derivatives of order 0..3 only")


@dataclass(frozen=True)
class ClampLayer:
    """One leading-order clamp layer (Eq. 34 at s = 0, Eq. 37 at s = 1), in its own variable x_layer.

    Attributes (paper names at s = 0 / s = 1)
    ----------
    G : the layer's load vector, C0 / j - C0, shape (3,).
    k : sqrt|G| = sqrt|C0| / sqrt|j - C0| (inverse layer width in x_layer).
    N : layer-end tangent N (Eq. 25) / P (Eq. 38), shape (3,).
    e_rho : e_rho (Eq. 25) / e_sigma (Eq. 38), shape (3,).
    e_eta : e_eta (Eq. 25) / e_gamma (Eq. 38), shape (3,).
    q : exp(-r0) = tan(phi_0/4), phi_0 the angle the layer turns the tangent through; 0 for no turn.
    tau0 : the clamp tangent in layer variables, B0 / -B1, shape (3,).
    """

    G: np.ndarray
    k: float
    N: np.ndarray
    e_rho: np.ndarray
    e_eta: np.ndarray
    q: float
    tau0: np.ndarray

    @classmethod
    def solve(cls, G, tau0) -> "ClampLayer":
        """Layer constants from the clamp condition dR/dx_layer(0) = tau0 and R(0) = 0 (corrected Eq. 35/39).

        Raises :class:`LayerError` if |G| = 0 or the clamp tangent is antiparallel to N (the layer
        plane, Eq. 25, is undetermined).
        """
        G = np.asarray(G, float)
        tau0 = np.asarray(tau0, float)
        g = float(np.linalg.norm(G))
        if not g > 0.0:
            raise LayerError("the layer load |G| vanishes (zero tension at the clamp)")
        N = -G / g
        cross = cross3(tau0, N)
        sin_phi0 = float(np.linalg.norm(cross))
        cos_phi0 = float(tau0 @ N)
        phi0 = math.atan2(sin_phi0, cos_phi0)
        if sin_phi0 <= _PARALLEL_TOL:
            if cos_phi0 < 0.0:
                raise LayerError("the clamp tangent is antiparallel to the outer tangent: the layer plane "
                                 "(Eq. 25) is undetermined")
            # No turn: the layer vanishes (q = 0); any unit e_eta normal to N completes the basis.
            trial = np.eye(3)[int(np.argmin(np.abs(N)))]
            cross = cross3(trial, N)
            sin_phi0 = float(np.linalg.norm(cross))
        e_eta = cross / sin_phi0
        e_rho = cross3(e_eta, N)
        return cls(G=G, k=math.sqrt(g), N=N, e_rho=e_rho, e_eta=e_eta, q=math.tan(0.25 * phi0), tau0=tau0)

    # -- the paper's constants (Eqs. 35, 39) --------------------------------------------------------
    @property
    def turn_angle(self) -> float:
        """phi_0 = angle between the clamp tangent and the outer tangent N [rad], in [0, pi)."""
        return 4.0 * math.atan(self.q)

    @property
    def r0(self) -> float:
        """r0 (Eq. 35) / r1 (Eq. 39); inf when the layer does not turn the tangent."""
        return math.inf if self.q == 0.0 else -math.log(self.q)

    @property
    def sech_r0(self) -> float:
        return 2.0 * self.q / (1.0 + self.q**2)

    @property
    def tanh_r0(self) -> float:
        return (1.0 - self.q**2) / (1.0 + self.q**2)

    @property
    def rho_inf(self) -> float:
        """rho_inf (Eq. 35) / sigma_inf (Eq. 39) = (2/k) sech r0."""
        return 2.0 / self.k * self.sech_r0

    @property
    def h0(self) -> float:
        """h0 (Eq. 35) / h1 (Eq. 39) = (2/k) tanh r0."""
        return 2.0 / self.k * self.tanh_r0

    @property
    def matching_shift(self) -> np.ndarray:
        """-rho_inf e_rho + (h0 - 2/k) N: the value R1 must take at this clamp (Eqs. 43_2, 44_2)."""
        return -self.rho_inf * self.e_rho + (self.h0 - 2.0 / self.k) * self.N

    @property
    def D(self) -> np.ndarray:
        """D0 of Eq. (27), tau x tau' at the clamp (Eq. 24 at x_layer = 0): rho_inf |G| e_eta, shape (3,)."""
        return self.rho_inf * self.k**2 * self.e_eta

    # -- evaluation ---------------------------------------------------------------------------------
    def _layer_terms(self, x_layer, nu: int):
        """d^nu/dx_layer^nu of (sech(k x + r0), 1 - tanh(k x + r0)), each shape (m,)."""
        E = self.q * np.exp(-self.k * np.asarray(x_layer, float))
        S, U, T = _sech_and_one_minus_tanh(E)
        dS, dU = _x_derivatives(S, T, U, nu)
        return self.k**nu * dS, self.k**nu * dU

    def correction(self, x_layer, nu: int = 0) -> np.ndarray:
        """d^nu/dx_layer^nu of the layer minus its outer limit, R_layer(x) - x N - matching_shift
        = (2/k) [sech(k x + r0) e_rho + (1 - tanh(k x + r0)) N]; decays like exp(-k x).  Shape (3, m)."""
        x_layer = np.atleast_1d(np.asarray(x_layer, float))
        dS, dU = self._layer_terms(x_layer, nu)
        return (2.0 / self.k) * (self.e_rho[:, None] * dS + self.N[:, None] * dU)

    def position(self, x_layer, nu: int = 0) -> np.ndarray:
        """d^nu/dx_layer^nu of R_hat0(xi) (Eq. 34) / R_check0(zeta) (Eq. 37), shape (3, m)."""
        x_layer = np.atleast_1d(np.asarray(x_layer, float))
        out = self.correction(x_layer, nu)
        if nu == 0:
            out = out + self.N[:, None] * x_layer + self.matching_shift[:, None]
        elif nu == 1:
            out = out + self.N[:, None]
        return out


def layer_twist(start, end) -> float:
    """The geometric twist of Eq. (5), int (t.j)/(1 - (t.j)^2) ((t x t').j) ds, accumulated while the
    tangent t turns in a fixed plane from ``start`` to ``end`` (a leading-order layer), shape (3,) each.

    With n the unit normal of the plane, t x t' = phi' n and 1 - (t.j)^2 >= n_y^2, and the integrand
    is the derivative of atan(w/n_y), w = (t x n).j, so the integral is
    ``atan(w_end/n_y) - atan(w_start/n_y)`` (independent of the sign of n and of the layer's speed).
    A layer in a vertical plane (n_y = 0) or without a turn contributes nothing.
    """
    a, b = np.asarray(start, float), np.asarray(end, float)
    n = cross3(a, b)
    norm = float(np.linalg.norm(n))
    if norm <= _PARALLEL_TOL:
        return 0.0
    n = n / norm
    n_y = float(n[1])
    if abs(n_y) <= 1e-15:
        return 0.0
    return math.atan(float(cross3(b, n)[1]) / n_y) - math.atan(float(cross3(a, n)[1]) / n_y)
