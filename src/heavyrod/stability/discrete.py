"""A discrete Kirchhoff rod whose energy is consistent with Eq. (13): equilibrium and constrained Hessian.

The rod of length ``ell`` is a chain of N straight edges with lengths ``h_i`` and unit tangents ``t_i``
(shape (N, 3)); the clamp tangents B0, B1 are fixed extra tangents at both ends, so the tangent path is
``T = (B0, t_0, ..., t_{N-1}, B1)`` with N + 1 arcs, and arc k joins ``T_k`` and ``T_{k+1}`` over the
dual length ``d_k`` (half an edge at the clamps, the mean of the two edges inside).  The energy (in
units of w L, docs/stability.md, Eqs. S1-S4)::

    E_bend    = eps^2/2 sum_k |T_{k+1} - T_k|^2 / d_k                   (eps^2/2 int |t'|^2)
    E_gravity = weight sum_i h_i (ell - s_{i+1/2}) t_{i,y}              (int Y ds, effective weight)
    W         = -sum_k Omega(p, T_k, T_{k+1}) + const                   (the integral of Eq. 5)
    E_twist   = kappa eps^2/2 (phi1 + W)^2     (rotation control: phi1 given, Tw = (phi1 + W)/(2 pi))
              = Q W                            (torque control: Q given, Eq. 9)

with the end-position constraint ``g = sum_i h_i t_i - (A1 - A0) = 0`` (multiplier ``lam``, the
effective tension vector C - ell j of Eq. 10 at the sea-floor end) and ``|t_i| = 1`` (handled by the
sphere's geometry: each t_i moves in its tangent plane, spanned by the columns of ``P_i``, shape (3, 2)).
``Omega(p, a, b) = 2 atan2(p.(a x b), 1 + p.a + p.b + a.b)`` is the signed solid angle of the spherical
triangle (p, a, b): the exact area between the geodesic arc a -> b and the pole p, so that W is the
discrete integral of Eq. (5) in a chart regular everywhere except at the antipode -p, which is chosen
away from the tangents (``+j`` for a hanging rod, whose tangent never points straight down).  The
constant (a winding number of the chart, computed once from the starting state) makes W equal to the
paper's integral; it drops out of every derivative.

Riemannian gradient and Hessian on the product of spheres (at x = 0 of ``t_i(x) = (t_i + P_i x_i) /
|t_i + P_i x_i|``)::

    grad_i = P_i^T G_i           Hess = P^T H P - diag(t_i . G_i) (x) I_2

with G (N, 3) and H (3N, 3N) the ambient gradient and Hessian of the Lagrangian E + lam . g.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

__all__ = ["DiscreteRod", "layer_mesh", "solid_angle", "solid_angle_derivatives"]

_J = np.array([0.0, 1.0, 0.0])
_ROUND_OFF_FLOOR = 1e3      # Newton accepts a stalled residual below this x tol (round-off, not a failure)


def layer_mesh(n_edges: int, layer_width: float, length: float = 1.0, layer_fraction: float = 0.5,
               curvature: Callable[[np.ndarray], np.ndarray] | None = None,
               curvature_fraction: float = 0.5) -> np.ndarray:
    """Nodes 0 = s_0 < ... < s_N = ``length`` (shape (N+1,)) equidistributing the density
    1 + beta/l (exp(-s/l) + exp(-(length - s)/l)), l = ``layer_width``: about ``layer_fraction`` of the
    edges lie within a few layer widths of the two clamps, the rest are uniform.

    With ``curvature`` (s of shape (m,) -> |R''(s)| of shape (m,)), a further density proportional to
    the curvature is added so that ``curvature_fraction`` of the edges follow the turning angle: a loop
    far from the clamps (a hockle) is resolved like a clamp layer."""
    l = min(layer_width, 0.25 * length)
    beta = layer_fraction / (1.0 - layer_fraction) * length / 2.0
    fine = np.linspace(0.0, length, 20 * n_edges + 1)
    F = fine + beta * ((1.0 - np.exp(-fine / l)) + (np.exp(-(length - fine) / l) - np.exp(-length / l)))
    if curvature is not None:
        k = np.abs(np.asarray(curvature(fine), float))
        turning = np.concatenate(([0.0], np.cumsum(0.5 * (k[1:] + k[:-1]) * np.diff(fine))))
        if turning[-1] > 0.0:
            F = F + curvature_fraction / (1.0 - curvature_fraction) * F[-1] * turning / turning[-1]
    nodes = np.interp(np.linspace(0.0, F[-1], n_edges + 1), F, fine)
    nodes[0], nodes[-1] = 0.0, length
    return nodes


def _skew(a):
    """[a]x for a of shape (m, 3) -> (m, 3, 3)."""
    z = np.zeros(a.shape[0])
    return np.stack([np.stack([z, -a[:, 2], a[:, 1]], -1), np.stack([a[:, 2], z, -a[:, 0]], -1),
                     np.stack([-a[:, 1], a[:, 0], z], -1)], 1)


def solid_angle(p, a, b) -> np.ndarray:
    """Omega(p, a, b) for pole p (3,) and tangents a, b (m, 3): shape (m,)."""
    return 2.0 * np.arctan2(np.cross(a, b) @ p, 1.0 + a @ p + b @ p + np.sum(a * b, axis=1))


def solid_angle_derivatives(p, a, b) -> tuple[np.ndarray, np.ndarray]:
    """Gradient (m, 6) and Hessian (m, 6, 6) of Omega(p, a, b) in (a, b) (ambient coordinates).

    Omega = 2 atan2(N, D), N = p.(a x b), D = 1 + p.a + p.b + a.b; with r2 = N^2 + D^2,
    grad = 2 (D gN - N gD)/r2 and Hess = 2 [D HN - N HD + gN gD^T - gD gN^T]/r2
    - 4 (D gN - N gD)(N gN + D gD)^T/r2^2 (symmetric)."""
    m = a.shape[0]
    N = np.cross(a, b) @ p
    D = 1.0 + a @ p + b @ p + np.sum(a * b, axis=1)
    r2 = N * N + D * D
    P = np.broadcast_to(p, a.shape)
    gN = np.concatenate([np.cross(b, P), np.cross(P, a)], axis=1)
    gD = np.concatenate([P + b, P + a], axis=1)
    S = _skew(P)
    HN = np.zeros((m, 6, 6))
    HN[:, 0:3, 3:6] = -S
    HN[:, 3:6, 0:3] = S
    HD = np.zeros((6, 6))
    HD[0:3, 3:6] = HD[3:6, 0:3] = np.eye(3)
    u = D[:, None] * gN - N[:, None] * gD
    grad = 2.0 * u / r2[:, None]
    outer = gN[:, :, None] * gD[:, None, :]
    H = 2.0 * (D[:, None, None] * HN - N[:, None, None] * HD[None] + outer - outer.transpose(0, 2, 1)) / r2[:, None, None]
    H -= 4.0 * u[:, :, None] * (N[:, None] * gN + D[:, None] * gD)[:, None, :] / (r2**2)[:, None, None]
    return grad, 0.5 * (H + H.transpose(0, 2, 1))


def _heading_winding(T) -> float:
    """Sum over the arcs of T (shape (m, 3)) of the heading change d psi (each wrapped to (-pi, pi])."""
    psi = np.arctan2(T[:, 2], T[:, 0])
    return float(np.sum(np.angle(np.exp(1j * np.diff(psi)))))


def tangent_basis(t) -> np.ndarray:
    """Orthonormal bases of the tangent planes of the unit vectors t (N, 3): shape (N, 3, 2)."""
    helper = np.where(np.abs(t[:, 1:2]) < 0.9, _J[None, :], np.array([[1.0, 0.0, 0.0]]))
    e1 = np.cross(t, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(t, e1)
    return np.stack([e1, e2], axis=2)


@dataclass(frozen=True)
class DiscreteRod:
    """The discrete energy of the module docstring for one rod (all lengths in its own units).

    nodes : arclengths s_0 = 0 < ... < s_N = ell, shape (N+1,).
    chord : A1 - A0, shape (3,).  B0, B1 : clamp tangents, shape (3,).
    epsilon, kappa : Eqs. (7), (2).  weight : effective weight per length (1; 0 for a weightless rod).
    rotation : True for the rotation control (``phi1``), False for the torque control (``Q``).
    pole : the chart's pole p (unit vector); W is singular only where a tangent reaches -p.
    """

    nodes: np.ndarray
    chord: np.ndarray
    B0: np.ndarray
    B1: np.ndarray
    epsilon: float
    kappa: float
    rotation: bool
    phi1: float = 0.0
    Q: float = 0.0
    weight: float = 1.0
    pole: tuple = (0.0, 1.0, 0.0)
    W_offset: float = 0.0

    @property
    def h(self) -> np.ndarray:
        return np.diff(self.nodes)

    @property
    def dual(self) -> np.ndarray:
        """d_k, k = 0..N, shape (N+1,)."""
        h = self.h
        return np.concatenate([[h[0] / 2], 0.5 * (h[:-1] + h[1:]), [h[-1] / 2]])

    def path(self, t) -> np.ndarray:
        """T = (B0, t_0..t_{N-1}, B1), shape (N+2, 3)."""
        return np.vstack([self.B0, t, self.B1])

    def with_chart(self, t) -> "DiscreteRod":
        """This rod with the pole (+j or -j) farther from the tangents t and the offset that makes W
        the integral of Eq. (5) at t (paper chart: -int sin(theta) d psi = -sum Omega_{+j} - sum d psi
        = -sum Omega_{-j} + sum d psi, with the arcs' solid angles about either pole)."""
        T = self.path(t)
        sign = 1.0 if np.min(T[:, 1]) > -np.max(T[:, 1]) else -1.0
        pole = (0.0, sign, 0.0)
        return replace(self, pole=pole, W_offset=-sign * _heading_winding(T))

    def writhe(self, t) -> float:
        """W(t): the discrete integral of Eq. (5), 2 pi Tw = phi1 + W (rotation control)."""
        T = self.path(t)
        return -float(np.sum(solid_angle(np.array(self.pole), T[:-1], T[1:]))) + self.W_offset

    def total_twist(self, t) -> float:
        """Tw: (phi1 + W)/(2 pi) (rotation control) or Q/(2 pi kappa eps^2) (torque control)."""
        if self.rotation:
            return (self.phi1 + self.writhe(t)) / (2.0 * np.pi)
        return self.Q / (2.0 * np.pi * self.kappa * self.epsilon**2)

    def constraint(self, t) -> np.ndarray:
        """g = sum h_i t_i - chord, shape (3,)."""
        return self.h @ t - self.chord

    def energy(self, t) -> float:
        """E (S1-S4), without the Lagrange term."""
        T = self.path(t)
        eps2 = self.epsilon**2
        E = 0.5 * eps2 * np.sum(np.sum(np.diff(T, axis=0) ** 2, axis=1) / self.dual)
        mid = 0.5 * (self.nodes[:-1] + self.nodes[1:])
        E += self.weight * np.sum(self.h * (self.nodes[-1] - mid) * t[:, 1])
        W = self.writhe(t)
        E += 0.5 * self.kappa * eps2 * (self.phi1 + W) ** 2 if self.rotation else self.Q * W
        return float(E)

    def blocks(self, t, lam):
        """Ambient gradient G (N, 3) of the Lagrangian E + lam . g and its Hessian in block form: diagonal
        blocks (N, 3, 3), blocks coupling t_i and t_{i+1} (N-1, 3, 3), and the vector v (3N,) of the
        rank-one term kappa eps^2 v v^T (rotation control; zero for the torque control)."""
        N = t.shape[0]
        T = self.path(t)
        eps2 = self.epsilon**2
        c = eps2 / self.dual                                        # (N+1,)
        dT = np.diff(T, axis=0)                                     # (N+1, 3)
        gW, HW = solid_angle_derivatives(np.array(self.pole), T[:-1], T[1:])
        gW, HW = -gW, -HW                                           # W = -sum Omega + const
        moment = self.kappa * eps2 * (self.phi1 + self.writhe(t)) if self.rotation else self.Q  # Q, Eq. 9
        g_arc = np.concatenate([-dT, dT], axis=1) * c[:, None] + moment * gW     # (N+1, 6)
        H_arc = moment * HW
        I3 = np.eye(3)
        H_arc[:, 0:3, 0:3] += c[:, None, None] * I3
        H_arc[:, 3:6, 3:6] += c[:, None, None] * I3
        H_arc[:, 0:3, 3:6] -= c[:, None, None] * I3
        H_arc[:, 3:6, 0:3] -= c[:, None, None] * I3
        # arc k joins T_k and T_{k+1}; the free tangents are T_1..T_N = t_0..t_{N-1}
        G = g_arc[:-1, 3:6] + g_arc[1:, 0:3]
        mid = 0.5 * (self.nodes[:-1] + self.nodes[1:])
        G = G + (self.weight * self.h * (self.nodes[-1] - mid))[:, None] * _J[None, :]
        G = G + self.h[:, None] * np.asarray(lam)[None, :]
        diag = H_arc[:-1, 3:6, 3:6] + H_arc[1:, 0:3, 0:3]
        off = H_arc[1:-1, 0:3, 3:6]
        if self.rotation:
            v = (gW[:-1, 3:6] + gW[1:, 0:3]).ravel()
        else:
            v = np.zeros(3 * N)
        return G, diag, off, v

    def derivatives(self, t, lam) -> tuple[np.ndarray, np.ndarray]:
        """Ambient gradient G (N, 3) and dense Hessian H (3N, 3N) of the Lagrangian E + lam . g."""
        G, diag, off, v = self.blocks(t, lam)
        return G, self._dense(diag, off, v)

    def _dense(self, diag, off, v) -> np.ndarray:
        """The symmetric block-tridiagonal matrix with blocks diag (N, b, b) and off (N-1, b, b), plus
        kappa eps^2 v v^T under the rotation control: shape (N b, N b)."""
        N, b = diag.shape[0], diag.shape[1]
        H = np.zeros((N, b, N, b))
        i = np.arange(N)
        H[i, :, i, :] = diag
        H[i[:-1], :, i[1:], :] = off
        H[i[1:], :, i[:-1], :] = off.transpose(0, 2, 1)
        H = H.reshape(N * b, N * b)
        if self.rotation:
            H += self.kappa * self.epsilon**2 * np.outer(v, v)
        return H

    # -- on the sphere -----------------------------------------------------------------------------
    def reduced(self, t, lam) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(gradient (2N,), Hessian (2N, 2N), constraint Jacobian (3, 2N), bases P (N, 3, 2)) on the
        product of spheres at t."""
        N = t.shape[0]
        G, diag, off, v = self.blocks(t, lam)
        P = tangent_basis(t)
        grad = np.einsum("nia,ni->na", P, G).ravel()
        d = np.einsum("nia,nij,njb->nab", P, diag, P) - np.sum(t * G, axis=1)[:, None, None] * np.eye(2)
        o = np.einsum("nia,nij,njb->nab", P[:-1], off, P[1:])
        hess = self._dense(d, o, np.einsum("nia,ni->na", P, v.reshape(N, 3)).ravel())
        jac = (self.h[:, None, None] * P).transpose(1, 0, 2).reshape(3, 2 * N)
        return grad, 0.5 * (hess + hess.T), jac, P

    def multiplier(self, t) -> np.ndarray:
        """lam minimising |grad| at t (least squares), shape (3,)."""
        grad0, _, jac, _ = self.reduced(t, np.zeros(3))
        return np.linalg.lstsq(jac.T, -grad0, rcond=None)[0]

    def newton(self, t, lam, tol: float = 1e-11, max_iterations: int = 30, max_turn: float = 0.2):
        """Newton on the KKT system (grad + jac^T dlam = 0, g = 0) from (t, lam); a step turning a tangent
        by more than ``max_turn`` rad is shortened (no jumps to a distant equilibrium).

        Returns (t (N, 3), lam (3,), residual, iterations, converged)."""
        scale = max(self.epsilon**2, abs(self.weight), 1e-300)
        previous = np.inf
        for it in range(max_iterations + 1):
            grad, hess, jac, P = self.reduced(t, lam)
            g = self.constraint(t)
            res = max(np.max(np.abs(grad / np.repeat(self.h, 2))) / scale, np.max(np.abs(g)))
            # converged; or at the round-off floor (grad / h grows with N: ~2e-11 at 960 edges), where a
            # Newton step no longer halves the residual
            if res < tol or (res < _ROUND_OFF_FLOOR * tol and res > 0.5 * previous):
                return t, lam, res, it, True
            previous = res
            if it == max_iterations or not np.isfinite(res):
                break
            n = grad.size
            K = np.zeros((n + 3, n + 3))
            K[:n, :n], K[:n, n:], K[n:, :n] = hess, jac.T, jac
            rhs = -np.concatenate([grad, g])
            try:
                step = np.linalg.solve(K, rhs)
            except np.linalg.LinAlgError:
                step = np.linalg.lstsq(K, rhs, rcond=None)[0]
            if not np.all(np.isfinite(step)):
                break
            step *= min(1.0, max_turn / max(float(np.max(np.abs(step[:n]))), 1e-300))
            dx = step[:n].reshape(-1, 2)
            t = t + np.einsum("nij,nj->ni", P, dx)
            t /= np.linalg.norm(t, axis=1, keepdims=True)
            lam = lam + step[n:]
        return t, lam, res, it, False

    def other_control(self, conjugate: float) -> "DiscreteRod":
        """The same rod under the other twist control, at ``conjugate``: the moment Q for a rotation rod,
        the clamp rotation phi1 for a torque rod."""
        if self.rotation:
            return replace(self, rotation=False, Q=float(conjugate), phi1=0.0)
        return replace(self, rotation=True, phi1=float(conjugate), Q=0.0)

    def matching(self, other: "DiscreteRod", t) -> "DiscreteRod":
        """This rod with its load parameter (phi1 or Q) set so that the equilibrium t of ``other`` (the
        same rod under the other control) is an equilibrium of it too: same moment Q = kappa eps^2 2 pi Tw."""
        moment = self.kappa * self.epsilon**2 * (other.phi1 + other.writhe(t)) if other.rotation else other.Q
        if self.rotation:
            return replace(self, phi1=moment / (self.kappa * self.epsilon**2) - self.writhe(t))
        return replace(self, Q=moment)

    def spectrum(self, t, lam, count: int = 6) -> np.ndarray:
        """Eigenvalues of the second variation on the constraint's tangent space, in the L2 metric of
        the tangent perturbations (mass h_i per edge): ascending, shape (2N - rank(jac),)."""
        from scipy.linalg import eigh, null_space

        _, hess, jac, _ = self.reduced(t, lam)
        w = 1.0 / np.sqrt(np.repeat(self.h, 2))
        Hs = hess * w[:, None] * w[None, :]
        Z = null_space(jac * w[None, :], rcond=1e-10)
        A = Z.T @ Hs @ Z
        return eigh(0.5 * (A + A.T), eigvals_only=True)


