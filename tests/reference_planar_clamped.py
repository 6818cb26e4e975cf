"""An independent reference for the planar heavy rod clamped at both ends: the compressive arch and its
fold in epsilon, in the tangent angle.

Written from the planar Kirchhoff rod equations alone, sharing no code and no formulation with heavyrod
(which solves the 3-D Eq. 13 in the position R(s) with a constant force vector C and a collocation
solver of its own): here the unknown is the tangent angle theta(s) of a planar, inextensible elastica of
length 1 in the vertical (x, y) plane, in the units of the paper's Eq. (6) (lengths in L, forces in the
weight w L of the rod, bending stiffness eps^2).

The force n(s) exerted on the part [0, s] by the part beyond it obeys n' = j (the weight per length,
j up), so n(s) = (h, v + s) with n(0) = (h, v); the bending moment is eps^2 theta' k and the moment
balance m' + t x n = 0 reads

    eps^2 theta'' = h sin(theta) - (v + s) cos(theta),     x' = cos(theta),   y' = sin(theta).

(In the notation of the paper, Eq. 10, n = s j - C: C = -(h, v).)  Clamps: x(0) = y(0) = 0,
theta(0) = theta0; x(1) = a1, y(1) = a2, theta(1) = theta1.  The arch is the solution that stands above
its chord: its mean height z(1) = int_0^1 (y - a2 s) ds > 0.

Numerics: the state (theta, mu = eps theta', x, y, z) with z' = y - a2 s, ``scipy.integrate.solve_bvp``.
At fixed eps the unknowns are (h, v).  The fold in eps is found with eps as a third unknown and the mean
height prescribed (z(1) = height): the height decreases monotonically along the arch through the fold,
so eps(height) is a smooth function whose minimum is the fold (natural continuation in the height, then
Brent's method on the bracket).  The start is a bowed curve theta = theta0 (1 - s) + theta1 s +
A sin(2 pi s) + B sin(pi s), with (A, B) making it reach the clamp, at a stiff eps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_trapezoid, solve_bvp
from scipy.optimize import fsolve, minimize_scalar

__all__ = ["ClampedPlanar", "arch", "arch_fold"]

_NODES = 401


@dataclass(frozen=True)
class ClampedPlanar:
    """A reference solution: eps, the end force C = -(h, v) (shape (2,)), the mean height above the chord,
    the solve_bvp result (``sol(s)`` -> (theta, mu, x, y, z)), and success."""

    success: bool
    eps: float
    C: np.ndarray
    height: float
    sol: object


def _rhs(s, y, h, v, eps, a2):
    th, mu = y[0], y[1]
    return np.vstack([mu / eps, (h * np.sin(th) - (v + s) * np.cos(th)) / eps, np.cos(th), np.sin(th),
                      y[3] - a2 * s])


def _bc(ya, yb, end, theta0, theta1):
    return [ya[0] - theta0, ya[2], ya[3], ya[4], yb[0] - theta1, yb[2] - end[0], yb[3] - end[1]]


def _solve_fixed_eps(eps, end, theta0, theta1, s, y, p, tol):
    """(h, v) unknown at the given eps."""
    res = solve_bvp(lambda x, yy, pp: _rhs(x, yy, pp[0], pp[1], eps, end[1]),
                    lambda ya, yb, pp: np.array(_bc(ya, yb, end, theta0, theta1)),
                    s, y, p, tol=tol, max_nodes=50_000, bc_tol=1e-11)
    return res


def _solve_fixed_height(height, end, theta0, theta1, s, y, p, tol):
    """(h, v, eps) unknown at the given mean height z(1)."""
    res = solve_bvp(lambda x, yy, pp: _rhs(x, yy, pp[0], pp[1], pp[2], end[1]),
                    lambda ya, yb, pp: np.array(_bc(ya, yb, end, theta0, theta1) + [yb[4] - height]),
                    s, y, p, tol=tol, max_nodes=50_000, bc_tol=1e-11)
    return res


def _bowed_start(eps, end, theta0, theta1):
    s = np.linspace(0.0, 1.0, _NODES)

    def shape(ab):
        th = theta0 * (1 - s) + theta1 * s + ab[0] * np.sin(2 * np.pi * s) + ab[1] * np.sin(np.pi * s)
        return th, cumulative_trapezoid(np.cos(th), s, initial=0.0), cumulative_trapezoid(np.sin(th), s, initial=0.0)

    def miss(ab):
        _, x, y = shape(ab)
        return [x[-1] - end[0], y[-1] - end[1]]

    ab = fsolve(miss, [1.0, 0.0])
    th, x, y = shape(ab)
    dth = np.gradient(th, s)
    z = cumulative_trapezoid(y - end[1] * s, s, initial=0.0)
    # the Euler load of a clamped-clamped strut, 4 pi^2 eps^2, as the start of the compressive end force
    return s, np.vstack([th, eps * dth, x, y, z]), np.array([-4 * np.pi**2 * eps**2, 0.0])


def _result(res, eps) -> ClampedPlanar:
    h, v = res.p[0], res.p[1]
    return ClampedPlanar(bool(res.success), float(eps), np.array([-h, -v]), float(res.y[4, -1]), res)


def arch(eps: float, end, theta0: float = 0.0, theta1: float = 0.0, *, eps_start: float = 0.5,
         tol: float = 1e-9) -> ClampedPlanar:
    """The arch at ``eps``: solved at max(eps, eps_start) from the bowed start, then by natural continuation
    in eps (geometric steps, halved on failure) down to ``eps``."""
    e = max(eps, eps_start)
    res = _solve_fixed_eps(e, end, theta0, theta1, *_bowed_start(e, end, theta0, theta1), tol)
    if not res.success or res.y[4, -1] <= 0.0:
        return _result(res, e)
    ratio = 0.8
    while e > eps and ratio < 0.999:
        trial = max(eps, e * ratio)
        new = _solve_fixed_eps(trial, end, theta0, theta1, res.x, res.y, res.p, tol)
        if new.success:
            res, e = new, trial
        else:
            ratio = math.sqrt(ratio)
    return _result(res, e)


def arch_fold(end, theta0: float = 0.0, theta1: float = 0.0, *, tol: float = 1e-8, eps_start: float = 0.3,
              max_height_step: float = 0.003, max_eps_step: float = 0.02) -> tuple[float, float]:
    """(eps, mean height) at the fold of the arch in eps: the minimum of eps(height) (module docstring).
    From the arch at ``eps_start``, natural continuation in the height downwards, the step predicted from
    the last secant so that eps changes by at most ``max_eps_step`` (eps(height) is steep on a stiff
    arch) until eps turns back up; then Brent's method on the bracket."""
    start = arch(eps_start, end, theta0, theta1, tol=tol)
    if not (start.success and start.height > 0.0):
        raise RuntimeError("the reference arch did not converge")
    res, mesh = start.sol, np.linspace(0.0, 1.0, _NODES)
    history = [(start.height, start.eps, mesh, res.sol(mesh), np.array([res.p[0], res.p[1], start.eps]))]

    def solve_at(hgt, s0, y0, p0):
        out = _solve_fixed_height(hgt, end, theta0, theta1, s0, y0, p0, tol)
        if not out.success:
            raise RuntimeError(f"the reference solve at height {hgt} failed: {out.message}")
        return out

    step = max_height_step / 10.0
    while not (len(history) >= 3 and history[-1][1] > history[-2][1] < history[-3][1]):
        if len(history) >= 2:
            slope = abs((history[-1][1] - history[-2][1]) / (history[-1][0] - history[-2][0]))
            step = min(max_height_step, max_eps_step / max(slope, 1e-12), 2.0 * step)
        height = history[-1][0] - step
        if height <= 0.0:
            raise RuntimeError("no fold in eps above zero mean height")
        out = solve_at(height, *history[-1][2:])
        mesh = np.linspace(0.0, 1.0, _NODES)   # solve_bvp only adds nodes: restart each step from a fixed mesh
        history.append((height, float(out.p[2]), mesh, out.sol(mesh), out.p))
    h_hi, h_lo = history[-3][0], history[-1][0]
    guess = history[-2][2:]
    best = minimize_scalar(lambda hgt: solve_at(hgt, *guess).p[2], bounds=(h_lo, h_hi), method="bounded",
                           options={"xatol": 1e-7})
    return float(best.fun), float(best.x)
