"""Numerical solution of the J-lay with a moment-free touchdown (issue 8; docs/touchdown.md).

The unknown suspended length is mapped onto x in [0, 1] by s = ell x (s the arclength from the TDP in
reference units, ell an unknown parameter).  With the tangent t, w = eps dt/ds, the effective tension
Te = s t_y - C.t and Eq. (13) (C absorbs the choice of origin: s from the TDP, Y from the sea floor):

    dR/dx   = ell t
    dt/dx   = ell w / eps
    dw/dx   = ell (Te t - s j + C - t |w|^2) / eps + ell tau_ref (t x w)
    dphi/dx = 2 pi Tw - ell t_y/(1 - t_y^2) ((t x w).j) / eps         (Eq. B8, rotation condition only)

with tau_ref = 2 pi kappa Tw/ell (rotation; Tw the total twist) or 2 pi kappa Tw_ref (torque; Tw_ref
the twist per reference length, Q = 2 pi kappa eps^2 Tw_ref).

State layout (shape (n, m))::  y[0:3] = R   y[3:6] = t   y[6:9] = w   y[9] = phi (rotation only)
Parameters::                   p = (c_x, c_y, c_z[, Tw], ell)

Boundary conditions::

    TDP    x = 0:  Y = 0 (1)   t = i (3)   w_y = 0 (1, moment-free)             [phi = 0 (1)]
                   lateral = "free": w_z = 0 (1)  |  lateral = "fixed": Z = 0 (1)
    vessel x = 1:  R = A1 (3)  t = B1 (3)                                       [phi = phi1 (1)]
    vessel input:  top tension (Eq. 12 at x = 1) | -c_x = H | X(1) - X(0) = layback      (1)

Count: rotation 10 states + 5 parameters = 15 conditions; torque 9 + 4 = 13.  X(0) (the TDP place) is
free, and with lateral = "free" Z(0) too (its lateral offset from the route).  The full tangent is
imposed at both ends (as in the clamped solver, see :mod:`heavyrod.numeric.formulation`), so |t| = 1
and t.w = 0 hold exactly, and w_x(0) = (t.w)(0) = 0 follows: "free" gives R''(0) = 0 in full;
"fixed" leaves w_z(0), the lateral curvature the laid line takes up (zero for planar lays, where the
two modes coincide).
"""
from __future__ import annotations

import dataclasses
import math
import time
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import ConvergenceError, InputError, ValidityWarning
from ..solution import Checks, Diagnostics, RodSolution, Status, check_solution
from ..touchdown import TouchdownProblem, TouchdownQuantities
from .collocation import CollocationResult, solve_collocation
from .formulation import _cross, _skew
from .mesh import graded_mesh

__all__ = ["TouchdownSystem", "TouchdownChecks", "TouchdownSolution", "solve_touchdown"]

_R, _T, _W, _PHI = slice(0, 3), slice(3, 6), slice(6, 9), 9
_J = np.array([0.0, 1.0, 0.0])
_CHECK_TOL = 1e-5       # a-posteriori checks (force / length units) above this flag CHECK_FAILED
_EPS_START = 0.05       # continuation start when the direct solve fails
_EPS_LATERAL = 1e-3     # out-of-plane continuation at epsilon >= this, then continuation in epsilon
_CONTINUATION_NODES = 5_000   # node budget and tolerance of an intermediate continuation step: a
_CONTINUATION_TOL = 1e-6      # failing step fails fast; only the last step is solved to ``tol``


@dataclass(frozen=True)
class TouchdownSystem:
    """The first-order system and boundary conditions of the module docstring for one problem."""

    problem: TouchdownProblem

    @property
    def rotation(self) -> bool:
        return self.problem.rotation_specified

    @property
    def lateral_free(self) -> bool:
        return self.problem.lateral == "free"

    @property
    def n_states(self) -> int:
        return 10 if self.rotation else 9

    @property
    def n_parameters(self) -> int:
        return 5 if self.rotation else 4

    def unpack(self, p):
        """(C shape (3,), Tw, ell); for the torque condition Tw is the total twist Tw_ref ell."""
        p = np.asarray(p, float)
        ell = p[-1]
        Tw = p[3] if self.rotation else self.problem.twist.total_twist * ell
        return p[:3], float(Tw), float(ell)

    def pack(self, C, Tw, ell) -> np.ndarray:
        return np.concatenate([C, [Tw, ell]]) if self.rotation else np.concatenate([C, [ell]])

    # -- right-hand side and its Jacobian ----------------------------------------------------------
    def fun(self, x, y, p) -> np.ndarray:
        pr = self.problem
        eps = pr.epsilon
        C, Tw, ell = self.unpack(p)
        t, w = y[_T], y[_W]
        s = ell * x
        Te = s * t[1] - C @ t
        txw = _cross(t, w)
        f = np.empty_like(y)
        f[_R] = ell * t
        f[_T] = ell * w / eps
        f[_W] = ell * (Te * t + C[:, None] - t * np.sum(w * w, axis=0)) / eps + 2.0 * np.pi * pr.kappa * Tw * txw
        f[7] -= ell * s / eps
        if self.rotation:
            ty = t[1]
            f[_PHI] = 2.0 * np.pi * Tw - ell * ty / (1.0 - ty**2) * txw[1] / eps
        return f

    def fun_jac(self, x, y, p):
        pr = self.problem
        eps, kappa = pr.epsilon, pr.kappa
        C, Tw, ell = self.unpack(p)
        t, w = y[_T], y[_W]
        m, n, k = x.size, self.n_states, self.n_parameters
        s = ell * x
        Te = s * t[1] - C @ t
        ww = np.sum(w * w, axis=0)
        txw = _cross(t, w)
        tau = 2.0 * np.pi * kappa * Tw
        I3 = np.eye(3)[:, :, None]
        dfy = np.zeros((n, n, m))
        dfp = np.zeros((n, k, m))
        dfy[_R, _T] = ell * I3
        dfy[_T, _W] = ell * I3 / eps
        dTe = s[None, :] * _J[:, None] - C[:, None]
        dfy[_W, _T] = ell * (t[:, None, :] * dTe[None, :, :] + (Te - ww) * I3) / eps - tau * _skew(w)
        dfy[_W, _W] = tau * _skew(t) - ell * 2.0 * t[:, None, :] * w[None, :, :] / eps
        dfp[_W, 0:3] = ell * (I3 - t[:, None, :] * t[None, :, :]) / eps
        G = (Te * t + C[:, None] - t * ww - s * _J[:, None]) / eps
        dG_ds = (t[1] * t - _J[:, None]) / eps
        dfp[_R, -1] = t
        dfp[_T, -1] = w / eps
        dfp[_W, -1] = G + ell * x * dG_ds
        if self.rotation:
            ty = t[1]
            g = ty / (1.0 - ty**2)
            dg = (1.0 + ty**2) / (1.0 - ty**2) ** 2
            c = ell / eps
            dfy[_PHI, 3] = c * g * w[2]
            dfy[_PHI, 4] = -c * dg * txw[1]
            dfy[_PHI, 5] = -c * g * w[0]
            dfy[_PHI, 6] = -c * g * t[2]
            dfy[_PHI, 8] = c * g * t[0]
            dfp[_W, 3] = 2.0 * np.pi * kappa * txw
            dfp[_PHI, 3] = 2.0 * np.pi
            dfp[_PHI, -1] = -g * txw[1] / eps
        else:
            dfp[_W, -1] += tau / ell * txw
        return dfy, dfp

    # -- boundary conditions ----------------------------------------------------------------------
    def bc(self, ya, yb, p) -> np.ndarray:
        pr = self.problem
        C, Tw, ell = self.unpack(p)
        r = [[ya[1], ya[8] if self.lateral_free else ya[2]], ya[_T] - pr.B0, [ya[7]]]
        if self.rotation:
            r.append([ya[_PHI]])
        r += [yb[_R] - pr.A1, yb[_T] - pr.B1]
        if self.rotation:
            r.append([yb[_PHI] - pr.twist.phi1])
        r.append([self._vessel_condition(ya, yb, C, ell)])
        return np.concatenate(r)

    def _vessel_condition(self, ya, yb, C, ell) -> float:
        pr = self.problem
        name, value = pr.vessel_input
        if name == "top_tension":
            t1 = yb[_T]
            return ell * t1[1] - C @ t1 + pr.sigma * (yb[1] - pr.depth) / (1.0 - pr.sigma) - value
        if name == "horizontal_tension":
            return -C[0] - value
        return yb[0] - ya[0] - value

    def bc_jac(self, ya, yb, p):
        pr = self.problem
        n, k = self.n_states, self.n_parameters
        C, Tw, ell = self.unpack(p)
        Ja, Jb, Jp = np.zeros((n + k, n)), np.zeros((n + k, n)), np.zeros((n + k, k))
        Ja[0, 1] = 1.0
        Ja[1, 8 if self.lateral_free else 2] = 1.0
        Ja[2:5, 3:6] = np.eye(3)
        Ja[5, 7] = 1.0
        row = 6
        if self.rotation:
            Ja[6, _PHI] = 1.0
            row = 7
        Jb[row:row + 6, 0:6] = np.eye(6)
        row += 6
        if self.rotation:
            Jb[row, _PHI] = 1.0
            row += 1
        name = pr.vessel_input[0]
        if name == "top_tension":
            Jb[row, 3:6] = ell * _J - C
            Jb[row, 1] = pr.sigma / (1.0 - pr.sigma)
            Jp[row, 0:3] = -yb[_T]
            Jp[row, -1] = yb[4]
        elif name == "horizontal_tension":
            Jp[row, 0] = -1.0
        else:
            Jb[row, 0], Ja[row, 0] = 1.0, -1.0
        return Ja, Jb, Jp


# -- the result --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TouchdownChecks:
    """Touchdown-specific a-posteriori checks (on top of :func:`~heavyrod.solution.check_solution` of the
    equivalent clamped problem, which covers Eq. 13, the clamp conditions, |R'| = 1 and the twist).

    tdp_curvature : |R''(0)| (lateral = "free") or |R''(0).j| ("fixed"): the moment-free condition,
        reference units.
    vessel_input_residual : |the vessel condition| (top tension, H or layback).
    """

    tdp_curvature: float
    vessel_input_residual: float

    @property
    def max(self) -> float:
        return max(self.tdp_curvature, self.vessel_input_residual)


class TouchdownSolution(TouchdownQuantities, RodSolution):
    """Numerical solution of a :class:`~heavyrod.touchdown.TouchdownProblem`.

    Through the shared :class:`~heavyrod.solution.RodSolution` interface it is the clamped rod of its own
    suspended length: ``problem`` is :meth:`TouchdownProblem.equivalent_problem`, s in [0, 1] runs from
    the TDP (s = 0, the origin) to the clamp, ``C`` and forces in units of w L with L the suspended
    length.  Touchdown quantities in reference units (:class:`~heavyrod.touchdown.TouchdownQuantities`):
    ``touchdown_problem``, ``suspended_length`` (ell), ``tdp_position`` (X_T), ``layback``,
    ``horizontal_tension`` (-c_x), ``tdp_reaction``, ``C_reference`` (C in w Lref); and
    ``touchdown_checks``.
    """

    method = "numeric"

    def __init__(self, touchdown_problem: TouchdownProblem, result: CollocationResult, status: Status,
                 diagnostics: Diagnostics | None, touchdown_checks: TouchdownChecks | None = None):
        self.touchdown_problem = touchdown_problem
        self.result = result
        self.system = TouchdownSystem(touchdown_problem)
        C, Tw, ell = self.system.unpack(result.p)
        self.C_reference = np.array(C, float)
        self.suspended_length = float(ell)
        self.total_twist = float(Tw)
        tdp = result.sol(0.0)[:, 0] if result.sol is not None else np.full(3, np.nan)
        self.tdp_position, self.tdp_lateral_offset = float(tdp[0]), float(tdp[2])
        try:
            self.problem = touchdown_problem.equivalent_problem(ell, self.tdp_position, self.tdp_lateral_offset)
        except InputError:
            # a failed solve with an impossible length: keep the interface usable (a reachable length),
            # the status says it failed
            self.problem = touchdown_problem.equivalent_problem(2.0 * np.linalg.norm(touchdown_problem.A1) + 1.0, 0.0)
        self.C = self.C_reference / ell
        self.status = status
        self.diagnostics = diagnostics
        self.touchdown_checks = touchdown_checks

    def state(self, x, nu: int = 0) -> np.ndarray:
        """The raw state (R, t, w[, phi]) at x in [0, 1] (reference units), shape (n, m)."""
        if self.result.sol is None:
            raise ValueError("this failed solve produced no solution to evaluate; see status")
        return self.result.sol(np.atleast_1d(np.asarray(x, float)), nu)

    def derivative(self, s, nu: int = 0) -> np.ndarray:
        """R^(nu)(s) of the equivalent clamped rod (own length scale): (R_ref(ell s) - R_ref(0))/ell, t,
        ell w/eps, (ell/eps) dw/dx."""
        scalar = np.ndim(s) == 0
        s = np.atleast_1d(np.asarray(s, float))
        ell, eps = self.suspended_length, self.touchdown_problem.epsilon
        if nu == 0:
            y = self.state(s)
            out = (y[_R] - self.tdp[:, None]) / ell
        elif nu == 1:
            out = self.state(s)[_T]
        elif nu == 2:
            out = ell * self.state(s)[_W] / eps
        elif nu == 3:
            out = ell * self.state(s, 1)[_W] / eps
        else:
            raise ValueError(f"nu must be 0, 1, 2 or 3, got {nu}")
        return out[:, 0] if scalar else out


# -- initial guesses ---------------------------------------------------------------------------------
def _planar_guess(problem: TouchdownProblem):
    """(state(x), p) from the planar matched asymptotic composite (heavyrod.asymptotic.touchdown)."""
    from ..asymptotic.touchdown import touchdown_asymptotics

    planar = dataclasses.replace(problem, lateral_offset=0.0, psi1=0.0)
    if planar.vessel_input_given is False:
        planar = dataclasses.replace(planar, top_tension=problem.vessel_input[1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)  # a leading-order start is still a start
        asy = touchdown_asymptotics(planar)
    s, R, t, dt = asy.table()
    ell = asy.suspended_length
    x = s / ell
    phi = np.zeros_like(x)
    Tw = problem.twist.phi1 / (2 * np.pi) if problem.rotation_specified else 0.0
    if problem.rotation_specified:
        phi = 2 * np.pi * Tw * x
    table = np.concatenate([R, t, problem.epsilon * dt] + ([phi[None]] if problem.rotation_specified else []))

    def state(xx, _x=x, _table=table):
        return np.array([np.interp(xx, _x, row) for row in _table])

    return state, TouchdownSystem(problem).pack(asy.C, Tw, ell)


def _solution_guess(solution: TouchdownSolution, problem: TouchdownProblem):
    """(state(x), p) from a solution of a neighbouring problem (continuation)."""
    src = solution.system
    C, Tw, ell = src.unpack(solution.result.p)
    dst = TouchdownSystem(problem)
    n = dst.n_states

    def state(xx, _sol=solution.result.sol):
        return _sol(np.atleast_1d(xx))[:n]

    return state, dst.pack(C, Tw, ell)


# -- the solver --------------------------------------------------------------------------------------
def _mesh(problem: TouchdownProblem, p, density: float) -> np.ndarray:
    """Initial mesh graded into both end layers (widths eps/sqrt(H) and eps/sqrt(T_top) in s), steps
    divided by ``density``."""
    system = TouchdownSystem(problem)
    C, _, ell = system.unpack(p)
    return graded_mesh(problem.epsilon * ell**-1.5, C / ell, outer_step=0.05 / density, layer_step=0.5 / density)


def _attempt(problem: TouchdownProblem, guess, tol: float, max_nodes: int, density: float = 1.0) -> TouchdownSolution:
    state, p = guess
    system = TouchdownSystem(problem)
    x = _mesh(problem, p, density)
    result = solve_collocation(system.fun, system.bc, x, state, p, fun_jac=system.fun_jac,
                               bc_jac=system.bc_jac, tol=tol, max_nodes=max_nodes)
    return TouchdownSolution(problem, result, result.status, None)


def _finish(sol: TouchdownSolution, t_start: float, notes: list[str], iterations: int) -> TouchdownSolution:
    """Independent checks; SUCCESS only when they pass."""
    result, problem = sol.result, sol.touchdown_problem
    status = result.status
    if result.sol is None:
        checks = Checks(float("inf"), float("inf"), float("inf"), None, 0)
        td = None
    else:
        checks = check_solution(sol)
        ya, yb = sol.state(0.0)[:, 0], sol.state(1.0)[:, 0]
        C, _, ell = sol.system.unpack(result.p)
        curvature = ya[_W] if sol.system.lateral_free else ya[7]
        td = TouchdownChecks(tdp_curvature=float(np.linalg.norm(curvature) / problem.epsilon),
                             vessel_input_residual=float(abs(sol.system._vessel_condition(ya, yb, C, ell))))
        finite = np.all(np.isfinite(result.y)) and np.all(np.isfinite(result.p))
        if status is Status.SUCCESS and not finite:
            status = Status.NOT_FINITE
        elif status is Status.SUCCESS and not (ell > 0 and max(checks.max, td.max) < _CHECK_TOL):
            status = Status.CHECK_FAILED
    diag = Diagnostics(checks=checks, error_estimate=result.error_estimate, iterations=iterations,
                       n_nodes=result.n_nodes, solve_seconds=time.perf_counter() - t_start,
                       notes=tuple(notes + [result.note] if result.note else notes))
    return TouchdownSolution(problem, result, status, diag, td)


def _continue(start: TouchdownSolution, path, tol, max_nodes, notes):
    """Walk ``path`` (lambda in [0, 1] -> problem, path(1) the target) from ``start`` (solving path(0));
    the step doubles on success and halves on failure, down to 1/64.  Intermediate steps are solved
    to a looser tolerance on a smaller node budget.  Returns (solution, Newton iterations, reached the
    target)."""
    current, iterations = start, 0
    lam, step = 0.0, 0.5
    while lam < 1.0:
        trial_lam = min(1.0, lam + step)
        final = trial_lam >= 1.0
        trial = _attempt(path(trial_lam), _solution_guess(current, path(trial_lam)),
                         tol if final else max(tol, _CONTINUATION_TOL),
                         max_nodes if final else min(max_nodes, _CONTINUATION_NODES))
        iterations += trial.result.iterations
        if trial.result.success:
            current, lam, step = trial, trial_lam, min(1.0, 2.0 * step)
        else:
            step *= 0.5
            if step < 1.0 / 64:
                notes.append(f"continuation stalled at lambda = {lam:.3g}")
                return current, iterations, False
    return current, iterations, True


def _epsilon_path(problem: TouchdownProblem, eps_from: float):
    """lambda -> the problem at epsilon = eps_from^(1 - lambda) eps^lambda (geometric continuation)."""
    log0, log1 = math.log(eps_from), math.log(problem.epsilon)
    def at(lam: float) -> TouchdownProblem:
        return problem if lam >= 1.0 else dataclasses.replace(problem, epsilon=math.exp(log0 + lam * (log1 - log0)))

    return at


def solve_touchdown(problem: TouchdownProblem, *, tol: float = 1e-8, max_nodes: int = 100_000,
                    mesh_density: float = 1.0, throw: bool = False) -> TouchdownSolution:
    """Solve a touchdown problem (module docstring).

    Path: the planar problem from the planar matched asymptotic composite
    (:mod:`heavyrod.asymptotic.touchdown`), with continuation in epsilon from 0.05 if the direct solve
    fails; out-of-plane inputs (lateral offset, yaw) by continuation from the planar solution, at
    epsilon >= 1e-3 (where the lateral clamp layer at the TDP is still wide) and then by continuation
    in epsilon.  ``tol`` is the collocation error target (scaled by 1 + |y|); ``mesh_density``
    multiplies the node density of the initial mesh of the final solve (refinement studies).  The
    result carries the independent checks in ``diagnostics`` and ``touchdown_checks``.
    """
    if not isinstance(problem, TouchdownProblem):
        raise InputError("problem", problem, "a heavyrod.touchdown.TouchdownProblem")
    t_start = time.perf_counter()
    notes: list[str] = []
    eps_lateral = problem.epsilon if problem.planar else max(problem.epsilon, _EPS_LATERAL)
    planar = dataclasses.replace(problem, lateral_offset=0.0, psi1=0.0, epsilon=eps_lateral)
    sol = _attempt(planar, _planar_guess(planar), tol, max_nodes, mesh_density if planar == problem else 1.0)
    iterations, ok = sol.result.iterations, sol.result.success
    if not ok and planar.epsilon < _EPS_START:
        notes.append(f"direct solve failed ({sol.result.status.name}); continuation in epsilon from {_EPS_START}")
        eps0 = dataclasses.replace(planar, epsilon=_EPS_START)
        start = _attempt(eps0, _planar_guess(eps0), tol, max_nodes)
        iterations += start.result.iterations
        if start.result.success:
            sol, its, ok = _continue(start, _epsilon_path(planar, _EPS_START), tol, max_nodes, notes)
            iterations += its
    if ok and not problem.planar:
        notes.append(f"out-of-plane inputs reached by continuation from the planar solution at epsilon = "
                     f"{eps_lateral:g}")
        target = dataclasses.replace(problem, epsilon=eps_lateral)
        sol, its, ok = _continue(sol, lambda lam: dataclasses.replace(
            target, lateral_offset=lam * problem.lateral_offset, psi1=lam * problem.psi1), tol, max_nodes, notes)
        iterations += its
        if ok and eps_lateral > problem.epsilon:
            notes.append(f"continuation in epsilon from {eps_lateral:g}")
            sol, its, ok = _continue(sol, _epsilon_path(problem, eps_lateral), tol, max_nodes, notes)
            iterations += its
    if sol.touchdown_problem != problem:
        # a failed continuation: the last solution belongs to an intermediate problem
        status = Status.CONTINUATION_FAILED if sol.result.success else sol.result.status
        sol = TouchdownSolution(problem, dataclasses.replace(sol.result, status=status), status, None)
    out = _finish(sol, t_start, notes, iterations)
    if throw and not out.converged:
        raise ConvergenceError(out.message, out)
    return out
