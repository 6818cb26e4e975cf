"""The scipy baseline: Eq. (13) solved with :func:`scipy.integrate.solve_bvp`, written the way a
competent user would write it (issue 5).

First-order system (10 states, 4 unknown parameters, 14 boundary conditions)
------------------------------------------------------------------------------
With ``t = R'`` and the scaled curvature ``w = epsilon t'`` (O(1) inside the clamp layers), Eq. (13)
becomes::

    R'   = t                                                        rows 0-2
    t'   = w / epsilon                                              rows 3-5
    w'   = (Te t - s j + C + epsilon tau t x w - t |w|^2) / epsilon   rows 6-8
    phi' = 2 pi Tw - t_y / (t_x^2 + t_z^2) ((t x w / epsilon) . j)    row 9   (Eq. B8)

with ``Te = s t_y - C.t`` (the effective tension of Eq. 12) and ``tau = 2 pi kappa Tw``.  In Eq. (B8)
``1 - t_y^2`` is written ``t_x^2 + t_z^2`` (equal on |t| = 1): positive also for Newton iterates with
|t| != 1, where ``1 - t_y^2`` can vanish and make solve_bvp's residual NaN (it then adds two nodes per
iteration until max_nodes).  The state
is ``y = (R, t, w, phi)`` and the unknown parameters are ``p = (C, Tw)``.  Dotting the w-equation with
t shows that ``g = |t|^2 - 1`` and ``h = t.w`` obey a homogeneous linear system (``g' = 2h/epsilon``,
``h' = (Te - |w|^2) g / epsilon``), so the constraints |R'| = 1 and R'.R'' = 0 hold exactly once
g vanishes at both ends.  Hence the full clamp tangents are imposed at both ends::

    R(0) = A0, t(0) = B0, R(1) = A1, t(1) = B1   (12 conditions, Eq. 4)
    phi(0) = 0, phi(1) = phi1                     (2 conditions, Eq. 5 / B9)

Pinning only two tangent components at one end instead is exponentially ill-conditioned (errors grow
like exp(sqrt(2 T)/epsilon)); do not.

Two ways to reach small epsilon are offered, and the benchmark takes the better one per case:
(a) :func:`solve_by_continuation`, natural continuation in epsilon from 0.3 with an adaptive step;
(b) :func:`solve_from_asymptotic`, one solve started from the matched asymptotic composite of
:mod:`heavyrod.asymptotic` on a mesh graded into the clamp layers.

Only the rotation condition (:class:`heavyrod.SpecifiedRotation`) is implemented: it is the case of
the paper's Section 4 and of the benchmark.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
from scipy.integrate import solve_bvp
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from heavyrod import Diagnostics, InputError, RodProblem, RodSolution, SpecifiedRotation, Status
from heavyrod.solution import check_solution

__all__ = ["rhs", "rhs_jacobian", "boundary_residual", "boundary_jacobian", "BaselineSolution",
           "graded_mesh", "asymptotic_guess", "solve_from_guess", "solve_by_continuation",
           "solve_from_asymptotic",
           "N_STATES", "N_PARAMETERS"]

N_STATES = 10
N_PARAMETERS = 4
TWO_PI = 2.0 * math.pi
_EYE = np.eye(3)
_CONSTRAINT_TOL = 1e-6  # max | |t| - 1 | at the nodes of an accepted solution
_J = np.array([0.0, 1.0, 0.0])
# solve_bvp's `status` codes -> heavyrod's Status
_STATUS = {0: Status.SUCCESS, 1: Status.MAX_NODES, 2: Status.SINGULAR, 3: Status.MAX_ITERATIONS}


# -- the first-order system and its Jacobians -------------------------------------------------------
def rhs(s, y, p, epsilon: float, kappa: float) -> np.ndarray:
    """Right-hand side of the first-order form of Eq. (13) and Eq. (B8).

    s shape (m,), y shape (10, m), p shape (4,) -> shape (10, m).
    """
    t, w = y[3:6], y[6:9]
    C, Tw = p[:3], p[3]
    Te = s * t[1] - C @ t
    txw = np.cross(t, w, axis=0)
    F = Te * t + C[:, None] + epsilon * TWO_PI * kappa * Tw * txw - t * np.sum(w * w, axis=0)
    F[1] -= s
    dphi = TWO_PI * Tw - t[1] / (t[0] ** 2 + t[2] ** 2) * txw[1] / epsilon
    return np.vstack([t, w / epsilon, F / epsilon, dphi])


def _skew(v) -> np.ndarray:
    """[v]_x with [v]_x u = v x u; v shape (3, m) -> shape (3, 3, m)."""
    z = np.zeros_like(v[0])
    return np.array([[z, -v[2], v[1]], [v[2], z, -v[0]], [-v[1], v[0], z]])


def rhs_jacobian(s, y, p, epsilon: float, kappa: float) -> tuple[np.ndarray, np.ndarray]:
    """Analytic Jacobians of :func:`rhs`: df/dy shape (10, 10, m) and df/dp shape (10, 4, m).

    Block layout of df/dy (rows: equation for R, t, w, phi; columns: R, t, w, phi)::

        [ 0   I        0        0 ]
        [ 0   0        I/eps    0 ]
        [ 0   dF/dt/eps dF/dw/eps 0 ]
        [ 0   dphi/dt  dphi/dw  0 ]

    with dF/dt = t (s j - C)^T + (Te - |w|^2) I - eps tau [w]_x and
    dF/dw = eps tau [t]_x - 2 t w^T.
    """
    m = s.size
    t, w = y[3:6], y[6:9]
    C, Tw = p[:3], p[3]
    tau = TWO_PI * kappa * Tw
    Te = s * t[1] - C @ t
    ww = np.sum(w * w, axis=0)
    txw = np.cross(t, w, axis=0)
    sj_minus_C = -np.repeat(C[:, None], m, axis=1)
    sj_minus_C[1] += s
    eye = _EYE[:, :, None]

    df_dy = np.zeros((N_STATES, N_STATES, m))
    df_dy[0:3, 3:6] = eye
    df_dy[3:6, 6:9] = eye / epsilon
    dF_dt = t[:, None, :] * sj_minus_C[None, :, :] + (Te - ww) * eye - epsilon * tau * _skew(w)
    dF_dw = epsilon * tau * _skew(t) - 2.0 * t[:, None, :] * w[None, :, :]
    df_dy[6:9, 3:6] = dF_dt / epsilon
    df_dy[6:9, 6:9] = dF_dw / epsilon
    # phi' = 2 pi Tw - g (t_z w_x - t_x w_z) / eps with g = t_y / (t_x^2 + t_z^2)
    den = t[0] ** 2 + t[2] ** 2
    g = t[1] / den
    df_dy[9, 3] = (g * w[2] + 2.0 * t[0] * g / den * txw[1]) / epsilon
    df_dy[9, 4] = -txw[1] / den / epsilon
    df_dy[9, 5] = (-g * w[0] + 2.0 * t[2] * g / den * txw[1]) / epsilon
    df_dy[9, 6] = -g * t[2] / epsilon
    df_dy[9, 8] = g * t[0] / epsilon

    df_dp = np.zeros((N_STATES, N_PARAMETERS, m))
    df_dp[6:9, 0:3] = (eye - t[:, None, :] * t[None, :, :]) / epsilon
    df_dp[6:9, 3] = TWO_PI * kappa * txw
    df_dp[9, 3] = TWO_PI
    return df_dy, df_dp


def boundary_residual(ya, yb, p, problem: RodProblem) -> np.ndarray:
    """The 14 boundary conditions: Eq. (4) in full and phi(0) = 0, phi(1) = phi1.  -> shape (14,)."""
    return np.concatenate([ya[0:3] - problem.A0, ya[3:6] - problem.B0, yb[0:3] - problem.A1,
                           yb[3:6] - problem.B1, [ya[9], yb[9] - problem.twist.phi1]])


def boundary_jacobian(ya, yb, p, problem: RodProblem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """d(bc)/d(ya) shape (14, 10), d(bc)/d(yb) shape (14, 10), d(bc)/dp shape (14, 4)."""
    dya = np.zeros((14, N_STATES))
    dyb = np.zeros((14, N_STATES))
    dya[0:6, 0:6] = np.eye(6)
    dyb[6:12, 0:6] = np.eye(6)
    dya[12, 9] = 1.0
    dyb[13, 9] = 1.0
    return dya, dyb, np.zeros((14, N_PARAMETERS))


# -- the solution object ----------------------------------------------------------------------------
class BaselineSolution(RodSolution):
    """A :func:`scipy.integrate.solve_bvp` result behind the shared :class:`RodSolution` interface.

    ``bvp`` is scipy's result object; derivatives come from its C1 cubic interpolant of the state:
    nu = 0 -> R, 1 -> t, 2 -> w / epsilon, 3 -> w' / epsilon from :func:`rhs`.
    """

    method = "scipy.solve_bvp"

    def __init__(self, problem: RodProblem, bvp, seconds: float, notes: tuple[str, ...] = ()):
        self.problem = problem
        self.bvp = bvp
        self.C = np.array(bvp.p[:3])
        self.total_twist = float(bvp.p[3])
        status = _STATUS.get(bvp.status, Status.MAX_ITERATIONS)
        if status is Status.SUCCESS and not np.all(np.isfinite(bvp.y)):
            status = Status.NOT_FINITE
        elif status is Status.SUCCESS and _spurious(bvp):
            status = Status.CHECK_FAILED
        self.status = status
        with np.errstate(all="ignore"):
            checks = check_solution(self)
        self.diagnostics = Diagnostics(checks=checks, iterations=int(bvp.niter), n_nodes=int(bvp.x.size),
                                       solve_seconds=seconds, notes=notes)

    def derivative(self, s, nu: int = 0) -> np.ndarray:
        scalar = np.ndim(s) == 0
        s = np.atleast_1d(np.asarray(s, float))
        y = self.bvp.sol(s)
        eps = self.problem.epsilon
        if nu == 0:
            out = y[0:3]
        elif nu == 1:
            out = y[3:6]
        elif nu == 2:
            out = y[6:9] / eps
        elif nu == 3:
            out = rhs(s, y, self.bvp.p, eps, self.problem.kappa)[6:9] / eps
        else:
            raise InputError("nu", nu, "0, 1, 2 or 3")
        return out[:, 0] if scalar else out


# -- solving ----------------------------------------------------------------------------------------
def graded_mesh(epsilon: float, n_uniform: int = 41, n_layer: int = 30, width: float = 12.0) -> np.ndarray:
    """An initial mesh: ``n_uniform`` uniform nodes plus ``n_layer`` nodes graded geometrically into
    each clamp layer (from 0.01 epsilon to ``width`` epsilon).  Shape (m,), sorted, unique."""
    depth = np.geomspace(0.01 * epsilon, min(width * epsilon, 0.4), n_layer)
    # rounding merges near-duplicate nodes (a zero-width interval makes solve_bvp's residuals NaN)
    return np.unique(np.round(np.concatenate([np.linspace(0.0, 1.0, n_uniform), depth, 1.0 - depth]), 12))


def _require_rotation(problem: RodProblem):
    if not isinstance(problem.twist, SpecifiedRotation):
        raise InputError("twist", problem.twist, "SpecifiedRotation (the baseline implements Eq. 5 only)")


def _bvp(problem: RodProblem, s, y, p, tol: float, max_nodes: int):
    eps, kappa = problem.epsilon, problem.kappa
    # far-off Newton iterates can hit the Euler-angle singularity (t_x = t_z = 0); solve_bvp copes
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return solve_bvp(lambda x, yy, pp: rhs(x, yy, pp, eps, kappa),
                         lambda ya, yb, pp: boundary_residual(ya, yb, pp, problem),
                         s, y, p=p, tol=tol, max_nodes=max_nodes,
                         fun_jac=lambda x, yy, pp: rhs_jacobian(x, yy, pp, eps, kappa),
                         bc_jac=lambda ya, yb, pp: boundary_jacobian(ya, yb, pp, problem))


def solve_from_guess(problem: RodProblem, s, y, p, *, tol: float = 1e-8,
                     max_nodes: int = 100_000, notes: tuple[str, ...] = ()) -> BaselineSolution:
    """One solve_bvp call from the guess (mesh s shape (m,), state y shape (10, m), p shape (4,))."""
    _require_rotation(problem)
    start = time.perf_counter()
    bvp = _bvp(problem, s, y, p, tol, max_nodes)
    return BaselineSolution(problem, bvp, time.perf_counter() - start, notes)


def _hermite_guess(problem: RodProblem, s) -> tuple[np.ndarray, np.ndarray]:
    """A start at large epsilon (O(0.1..1)): the cubic Hermite curve through the clamps plus a sag
    ``-delta 16 u^2 (1 - u)^2 j`` sized so that the curve has length 1, reparametrised by arclength
    (so that R' = t is a unit vector); C is the least-squares fit of Eq. (13) on that shape, Tw = 0.
    A start off the constraint |t| = 1 tends to converge to one of the spurious solutions."""
    u = np.linspace(0.0, 1.0, 2001)
    basis = (2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2)
    ends = np.outer(problem.A0, basis[0]) + np.outer(problem.B0, basis[1]) + np.outer(problem.A1, basis[2]) \
        + np.outer(problem.B1, basis[3])
    sag = 16.0 * np.outer(_J, u**2 * (1 - u) ** 2)

    def arclength(delta):
        return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(ends - delta * sag, axis=1), axis=0))])

    delta = 0.0 if arclength(0.0)[-1] >= 1.0 else brentq(lambda d: arclength(d)[-1] - 1.0, 0.0, 10.0)
    arc = arclength(delta)
    curve = CubicSpline(arc / arc[-1], ends - delta * sag, axis=1)
    R, t, dt, ddt = (curve(s, nu) for nu in range(4))
    t = t / np.linalg.norm(t, axis=0)
    # Eq. (13) is linear in C: (I - t t^T) C = -(s t_y t - s j - eps^2 (t'' + t |t'|^2))
    rest = s * t[1] * t - np.outer(_J, s) - problem.epsilon**2 * (ddt + t * np.sum(dt * dt, axis=0))
    lhs = _EYE[None] - np.einsum("am,bm->mab", t, t)
    C = np.linalg.lstsq(lhs.reshape(-1, 3), -rest.T.reshape(-1), rcond=None)[0]
    return np.vstack([R, t, problem.epsilon * dt, np.zeros_like(s)]), np.append(C, 0.0)


def _spurious(bvp) -> bool:
    """True for a converged solution of the extended system off the constraint |t| = 1."""
    return bool(np.max(np.abs(np.linalg.norm(bvp.y[3:6], axis=0) - 1.0)) > _CONSTRAINT_TOL)


def solve_by_continuation(problem: RodProblem, *, tol: float = 1e-8, max_nodes: int = 100_000,
                          epsilon_start: float = 0.1, first_ratio: float = 0.5, max_ratio: float = 0.95,
                          time_budget: float | None = None) -> BaselineSolution:
    """Natural continuation in epsilon from ``epsilon_start`` down to ``problem.epsilon``.

    Each step multiplies the last converged epsilon by a ratio (at first ``first_ratio``) and starts
    from the previous solution (its mesh and values).  A failed step moves the ratio halfway to 1; a
    step that needed no mesh refinement squares it (bolder).  Intermediate steps use 100 tol (they
    only need to be good guesses), the last one ``tol``.  Gives up, with a failed status, when the
    ratio exceeds ``max_ratio`` or ``time_budget`` [s] is spent.  The time reported is the whole path.
    """
    _require_rotation(problem)
    start = time.perf_counter()
    target = problem.epsilon
    eps = max(epsilon_start, target)
    s = np.linspace(0.0, 1.0, 41)
    y, p = _hermite_guess(replace(problem, epsilon=eps), s)
    ratio, steps, converged_eps, last = first_ratio, 0, None, None
    while True:
        bvp = _bvp(replace(problem, epsilon=eps), s, y, p, tol if eps == target else 100 * tol, max_nodes)
        steps += 1
        elapsed = time.perf_counter() - start
        if bvp.status == 0 and not _spurious(bvp):
            if eps == target:
                return BaselineSolution(problem, bvp, elapsed,
                                        (f"continuation from epsilon = {epsilon_start:g} in {steps} solves",))
            converged_eps, last = eps, bvp
            if bvp.niter <= 1:
                ratio = max(ratio**2, 0.05)
        elif converged_eps is None:
            return BaselineSolution(problem, bvp, elapsed, ("continuation failed at its first step",))
        else:
            ratio = 0.5 * (1.0 + ratio)
        if ratio > max_ratio or (time_budget is not None and elapsed > time_budget):
            failed = bvp if bvp.status else last
            return BaselineSolution(problem, _as_failed(failed), elapsed,
                                    (f"continuation stalled at epsilon = {converged_eps:g} after {steps} solves",))
        eps = converged_eps * ratio
        if eps < 1.05 * target:
            eps = target
        s, y, p = last.x, last.y, last.p


def _as_failed(bvp):
    """A copy of a solve_bvp result marked as not converged (status 1, node budget or time spent)."""
    out = type(bvp)(bvp)
    if out.status == 0:
        out.status = 1
    return out


def asymptotic_guess(problem: RodProblem, s) -> tuple[np.ndarray, np.ndarray]:
    """State shape (10, m) and parameters shape (4,) from the matched asymptotic composite on the
    mesh ``s``: R, R', epsilon R'', phi from Eq. (B8) integrated; C and Tw of the composite."""
    from heavyrod.asymptotic import solve as asymptotic_solve
    sol = asymptotic_solve(problem, warn=False)
    t = sol.derivative(s, 1)
    t = t / np.linalg.norm(t, axis=0)
    y = np.vstack([sol.derivative(s, 0), t, problem.epsilon * sol.derivative(s, 2), sol.euler_angles(s)[2]])
    return y, np.append(np.asarray(sol.C, float), sol.total_twist)


def solve_from_asymptotic(problem: RodProblem, *, tol: float = 1e-8, max_nodes: int = 100_000,
                          mesh: np.ndarray | None = None) -> BaselineSolution:
    """One solve_bvp call started from the asymptotic composite on a mesh graded into the layers.
    The time reported includes building the composite and the guess."""
    _require_rotation(problem)
    start = time.perf_counter()
    s = graded_mesh(problem.epsilon) if mesh is None else mesh
    y, p = asymptotic_guess(problem, s)
    bvp = _bvp(problem, s, y, p, tol, max_nodes)
    return BaselineSolution(problem, bvp, time.perf_counter() - start, ("start from the asymptotic composite",))
