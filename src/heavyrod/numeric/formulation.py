"""Eq. (13) as a first-order boundary-value problem, with analytic Jacobians.

With the tangent ``t = R'``, the effective tension ``Te = s t_y - C.t`` (Eq. 12 without the
hydrostatic term) and ``tau = 2 pi kappa Tw`` (Eq. 9), Eq. (13) reads

    eps^2 t'' = Te t - s j + C + eps^2 tau t x t' - eps^2 t |t'|^2.

The curvature is carried in the scaled variable ``w = eps t'`` (= eps R''), which is O(1) inside the
clamp layers of width O(eps), so the Jacobian is O(1/eps) and ``h J`` is O(1) on a layer-resolving
mesh:

    R'   = t
    t'   = w / eps
    w'   = (Te t - s j + C + eps tau t x w - t |w|^2 + lam q t) / eps
    phi' = 2 pi Tw - t_y / (1 - t_y^2) ((t x w).j) / eps          (Eq. B8, rotation condition only)

where ``q = |t|^2 - 1`` and ``lam = 2 + |w|^2 + Te^2``.  The term ``lam q t`` vanishes on every solution
of Eq. (13) (q = 0, see below); it is a constraint stabilisation that removes spurious solutions with
|t| != 1 (without it the extended system has them, e.g. at eps = 0.1 for the Figure 2 geometry).

State layout (``y`` has shape (n, m))::

    y[0:3] = R = (X, Y, Z)      y[3:6] = t = R'      y[6:9] = w = eps R''      y[9] = phi

Unknown parameters ``p``: ``C = (c_x, c_y, c_z)`` (Eq. 10), plus ``Tw`` for the rotation condition.

Boundary conditions (Eq. 4, plus Eq. B9 for the rotation condition)::

    R(0) = A0 (3)   t(0) = B0 (3)   R(1) = A1 (3)   t(1) = B1 (3)   [phi(0) = 0   phi(1) = phi1]

Count: specified torque (Eq. 9, Tw given): 9 states + 3 parameters = 12 boundary conditions; specified
rotation (Eq. 5): 10 states + 4 parameters = 14 boundary conditions.

Why the full tangent at both ends.  With ``q = |t|^2 - 1`` and ``P = t.t'`` the system gives
``q' = 2 P`` and ``P' = q (Te + lam (1 + q) - |w|^2) / eps^2``: a homogeneous second-order equation for
q.  Imposing |t| = 1 at both clamps (q(0) = q(1) = 0, implied by t(0) = B0, t(1) = B1 with unit B0, B1)
forces q == 0, i.e. |R'| = 1 and R'.R'' = 0 on the solution: near q = 0 the coefficient is
(Te^2 + Te + 2)/eps^2 > 0, so by the maximum principle the only solution is q = 0.  (Without the
stabilisation the coefficient Te/eps^2 - |t'|^2 changes sign in strongly bent layers or under
compression, and solutions with q != 0 exist.)  Pinning instead t(0) and t.t'(0) = 0 at one end (with
two components of t(1)) shoots the q-modes exp(+-sqrt(2 Te) s / eps) across the rod and is
exponentially ill-conditioned.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..problem import RodProblem

__all__ = ["RodSystem"]

_R, _T, _W, _PHI = slice(0, 3), slice(3, 6), slice(6, 9), 9


def _cross(a, b):
    """a x b for arrays of shape (3, m)."""
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _skew(a):
    """[a]x with [a]x b = a x b; a shape (3, m) -> shape (3, 3, m)."""
    z = np.zeros_like(a[0])
    return np.array([[z, -a[2], a[1]], [a[2], z, -a[0]], [-a[1], a[0], z]])


def _stabilisation(Te, ww):
    """lam = 2 + |w|^2 + Te^2 of the constraint stabilisation (module docstring); Te + lam - |w|^2
    = Te^2 + Te + 2 > 0 for every Te."""
    return 2.0 + ww + Te**2


@dataclass(frozen=True)
class RodSystem:
    """The first-order system of Eq. (13) for one problem (see the module docstring).

    ``rotation``: True for the specified rotation (phi state, Tw a parameter), False for the
    specified torque (Tw = ``problem.given_total_twist``).
    """

    problem: RodProblem

    @property
    def rotation(self) -> bool:
        return self.problem.rotation_specified

    @property
    def n_states(self) -> int:
        return 10 if self.rotation else 9

    @property
    def n_parameters(self) -> int:
        return 4 if self.rotation else 3

    @property
    def controlled(self) -> list[int]:
        """State components whose error the solver controls: R (and phi); with C and Tw (parameters)
        these are the accuracy contract (position, C, Tw)."""
        return [0, 1, 2, 9] if self.rotation else [0, 1, 2]

    def unpack(self, p):
        """(C shape (3,), Tw) from the parameter vector."""
        p = np.asarray(p, float)
        Tw = p[3] if self.rotation else self.problem.given_total_twist
        return p[:3], float(Tw)

    # -- right-hand side ----------------------------------------------------------------------------
    def fun(self, s, y, p) -> np.ndarray:
        """f(s, y, p), shape (n, m)."""
        eps = self.problem.epsilon
        C, Tw = self.unpack(p)
        tau = 2.0 * np.pi * self.problem.kappa * Tw
        t, w = y[_T], y[_W]
        Te = s * t[1] - C @ t
        txw = _cross(t, w)
        f = np.empty_like(y)
        f[_R] = t
        f[_T] = w / eps
        ww = np.sum(w * w, axis=0)
        q = np.sum(t * t, axis=0) - 1.0
        lam = _stabilisation(Te, ww)
        f[_W] = (Te * t + C[:, None] + eps * tau * txw - t * ww + lam * q * t) / eps
        f[7] -= s / eps
        if self.rotation:
            ty = t[1]
            f[_PHI] = 2.0 * np.pi * Tw - ty / (1.0 - ty**2) * txw[1] / eps
        return f

    def fun_jac(self, s, y, p) -> tuple[np.ndarray, np.ndarray]:
        """(df/dy shape (n, n, m), df/dp shape (n, k, m))."""
        eps = self.problem.epsilon
        C, Tw = self.unpack(p)
        kappa = self.problem.kappa
        tau = 2.0 * np.pi * kappa * Tw
        t, w = y[_T], y[_W]
        m = s.size
        n, k = self.n_states, self.n_parameters
        Te = s * t[1] - C @ t
        ww = np.sum(w * w, axis=0)
        I3 = np.eye(3)[:, :, None]
        dfy = np.zeros((n, n, m))
        dfy[_R, _T] = I3
        dfy[_T, _W] = I3 / eps
        dTe = s[None, :] * np.array([0.0, 1.0, 0.0])[:, None] - C[:, None]          # dTe/dt, (3, m)
        # d/dt of (Te t + eps tau t x w - t |w|^2); d(t x w)/dt = -[w]x
        dfy[_W, _T] = (t[:, None, :] * dTe[None, :, :] + (Te - ww) * I3 - eps * tau * _skew(w)) / eps
        # d/dw: eps tau [t]x - 2 t w^T
        dfy[_W, _W] = (eps * tau * _skew(t) - 2.0 * t[:, None, :] * w[None, :, :]) / eps
        dfp = np.zeros((n, k, m))
        dfp[_W, 0:3] = (I3 - t[:, None, :] * t[None, :, :]) / eps
        # the stabilisation lam q t, lam = 2 + |w|^2 + Te^2: d/dt, d/dw, d/dC
        q = np.sum(t * t, axis=0) - 1.0
        lam = _stabilisation(Te, ww)
        tt = t[:, None, :] * t[None, :, :]
        dfy[_W, _T] += (2.0 * q * Te * t[:, None, :] * dTe[None, :, :] + 2.0 * lam * tt + lam * q * I3) / eps
        dfy[_W, _W] += 2.0 * q * t[:, None, :] * w[None, :, :] / eps
        dfp[_W, 0:3] -= 2.0 * q * Te * tt / eps
        if self.rotation:
            txw = _cross(t, w)
            ty = t[1]
            g = ty / (1.0 - ty**2)
            dg = (1.0 + ty**2) / (1.0 - ty**2) ** 2
            # f_phi = 2 pi Tw - g(t_y) (t_z w_x - t_x w_z) / eps
            dfy[_PHI, 3] = g * w[2] / eps
            dfy[_PHI, 4] = -dg * txw[1] / eps
            dfy[_PHI, 5] = -g * w[0] / eps
            dfy[_PHI, 6] = -g * t[2] / eps
            dfy[_PHI, 8] = g * t[0] / eps
            dfp[_W, 3] = 2.0 * np.pi * kappa * txw
            dfp[_PHI, 3] = 2.0 * np.pi
        return dfy, dfp

    # -- boundary conditions ------------------------------------------------------------------------
    def bc(self, ya, yb, p) -> np.ndarray:
        """Residuals of Eq. (4) (and phi(0) = 0, phi(1) = phi1), shape (n + k,)."""
        pr = self.problem
        r = [ya[_R] - pr.A0, ya[_T] - pr.B0, yb[_R] - pr.A1, yb[_T] - pr.B1]
        if self.rotation:
            r.append([ya[_PHI], yb[_PHI] - pr.twist.phi1])
        return np.concatenate(r)

    def bc_jac(self, ya, yb, p):
        """(dbc/dya (n+k, n), dbc/dyb (n+k, n), dbc/dp (n+k, k))."""
        n, k = self.n_states, self.n_parameters
        Ja, Jb = np.zeros((n + k, n)), np.zeros((n + k, n))
        Ja[0:6, 0:6] = np.eye(6)
        Jb[6:12, 0:6] = np.eye(6)
        if self.rotation:
            Ja[12, _PHI] = 1.0
            Jb[13, _PHI] = 1.0
        return Ja, Jb, np.zeros((n + k, k))

    # -- from the state to the derivatives of R -----------------------------------------------------
    def derivative(self, sol, s, nu: int) -> np.ndarray:
        """R^(nu)(s) from the collocation polynomial ``sol(s, nu, components)``: nu = 0 -> R,
        1 -> t, 2 -> w/eps, 3 -> w'/eps.  Shape (3, m)."""
        eps = self.problem.epsilon
        if nu == 0:
            return sol(s, 0, _R)
        if nu == 1:
            return sol(s, 0, _T)
        if nu == 2:
            return sol(s, 0, _W) / eps
        if nu == 3:
            return sol(s, 1, _W) / eps
        raise ValueError(f"nu must be 0, 1, 2 or 3, got {nu}")

    def derivative_from_state(self, y, sol, s, nu: int) -> np.ndarray:
        """As :meth:`derivative`, with the state rows 0:9 at s already evaluated in ``y`` (shape (9, m))."""
        if nu == 3:
            return sol(s, 1, _W) / self.problem.epsilon
        if nu not in (0, 1, 2):
            raise ValueError(f"nu must be 0, 1, 2 or 3, got {nu}")
        return y[(_R, _T, _W)[nu]] / (self.problem.epsilon if nu == 2 else 1.0)
