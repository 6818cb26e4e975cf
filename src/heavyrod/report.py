"""A solution as data: the JSON document of ``heavyrod solve`` and the flat scalars of a sweep point.

Everything is dimensionless (Eq. 6) and computed through the shared post-processing of
:mod:`heavyrod.forces`, so the numerical and the asymptotic solutions give documents with the same
keys.  Non-finite numbers become ``null`` (:func:`heavyrod.io.to_jsonable`); a converged solution has
none.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from .config import problem_to_mapping
from .solution import RodSolution, sample_grid

__all__ = ["solution_document", "solution_scalars", "compare_solutions", "clamp_moments", "end_tensions"]


def clamp_moments(sol: RodSolution) -> np.ndarray:
    """Bending moments M = epsilon^2 R' x R'' (Eq. 7_5) at the clamps s = 0 and s = 1, shape (2, 3)."""
    return sol.bending_moment(np.array([0.0, 1.0])).T


def end_tensions(sol: RodSolution) -> tuple[np.ndarray, np.ndarray]:
    """(true tension, effective tension) at s = 0 and s = 1 (Eq. 12), each shape (2,)."""
    ends = np.array([0.0, 1.0])
    return sol.tension(ends), sol.effective_tension(ends)


def _asymptotic_constants(sol: RodSolution) -> dict[str, Any]:
    """C0 and C1 of Eq. (14)_2 when the solution is a matched asymptotic one."""
    out = {}
    for name in ("C0", "C1"):
        value = getattr(sol, name, None)
        if value is not None:
            out[name] = np.asarray(value, float)
    return out


def _peak_moment(sol: RodSolution) -> tuple[float, float]:
    """max_s |M(s)| and where it occurs, on a grid that resolves both clamp layers."""
    s = sample_grid(sol.problem.epsilon, n=2001, n_layer=200)
    m = np.linalg.norm(sol.bending_moment(s), axis=0)
    k = int(np.argmax(m)) if np.all(np.isfinite(m)) else 0
    return float(m[k]), float(s[k])


def solution_document(sol: RodSolution, points: int = 201) -> dict:
    """The JSON document of ``heavyrod solve`` (issue 2, 3, 5 keys), ready for :func:`heavyrod.io.write_json`.

    Top-level keys: ``converged`` (True when the solution is usable: the numerical solver converged
    and passed its checks, or the asymptotic solution exists), ``status`` (the Status name),
    ``message``, ``method``, ``C`` ([3]), ``total_twist`` (Tw of Eq. 5), ``total_twist_angle``
    (2 pi Tw, the number the paper quotes), ``twisting_moment`` (Q, Eq. 9), ``max_residual`` (Eq. 13
    on a layer-resolving grid), ``checks``, ``error_estimate``, ``iterations``, ``n_nodes``,
    ``solve_seconds``, ``notes``, ``end_tension`` / ``end_effective_tension`` ([2]: s = 0, 1),
    ``clamp_moment_start`` / ``clamp_moment_end`` ([3]), ``clamp_moment_magnitude`` ([2]),
    ``max_bending_moment`` and its position ``max_bending_moment_position``; the input ``problem``
    echoed as a case-file mapping; on ``points`` uniform points: ``s`` ([N]), ``R`` ([N][3]),
    ``tension``, ``effective_tension`` ([N]) and ``bending_moment`` ([N][3]).  The asymptotic method
    adds ``C0`` and ``C1``.
    """
    from . import __version__  # here, not at module level: heavyrod/__init__ may import this module

    points = int(points)
    s = np.linspace(0.0, 1.0, points)
    diag = sol.diagnostics
    checks = diag.checks
    tension, effective = end_tensions(sol)
    moments = clamp_moments(sol)
    peak, peak_at = _peak_moment(sol)
    doc: dict[str, Any] = {
        "heavyrod_version": __version__,
        "converged": bool(sol.success),
        "status": sol.status.name,
        "message": sol.message,
        "method": sol.method,
        "C": np.asarray(sol.C, float),
        **_asymptotic_constants(sol),
        "total_twist": float(sol.total_twist),
        "total_twist_angle": 2.0 * math.pi * float(sol.total_twist),
        "twisting_moment": float(sol.twisting_moment),
        "max_residual": checks.max_residual,
        "checks": {"max_residual": checks.max_residual, "bc_residual": checks.bc_residual,
                   "unit_tangent_error": checks.unit_tangent_error,
                   "twist_residual": checks.twist_residual, "n_points": checks.n_points},
        "error_estimate": diag.error_estimate,
        "iterations": diag.iterations,
        "n_nodes": diag.n_nodes,
        "solve_seconds": diag.solve_seconds,
        "notes": list(diag.notes),
        "end_tension": tension,
        "end_effective_tension": effective,
        "clamp_moment_start": moments[0],
        "clamp_moment_end": moments[1],
        "clamp_moment_magnitude": np.linalg.norm(moments, axis=1),
        "max_bending_moment": peak,
        "max_bending_moment_position": peak_at,
        "problem": problem_to_mapping(sol.problem)["problem"],
        "points": points,
        "s": s,
        "R": sol.position(s).T,
        "tension": sol.tension(s),
        "effective_tension": sol.effective_tension(s),
        "bending_moment": sol.bending_moment(s).T,
    }
    return doc


def solution_scalars(sol: RodSolution) -> dict[str, Any]:
    """Flat dict of the scalar outputs of a solution (one row of a sweep).

    Keys: converged, status, message, method, C_x, C_y, C_z, total_twist, total_twist_angle,
    twisting_moment, max_residual, bc_residual, unit_tangent_error, twist_residual, error_estimate,
    iterations, n_nodes, solve_seconds, tension_start, tension_end, effective_tension_start,
    effective_tension_end, clamp_moment_start, clamp_moment_end (magnitudes), max_bending_moment,
    max_bending_moment_position, and C0_x ... C1_z for the asymptotic method.  Values are Python
    scalars or None.
    """
    diag = sol.diagnostics
    tension, effective = end_tensions(sol)
    moments = np.linalg.norm(clamp_moments(sol), axis=1)
    peak, peak_at = _peak_moment(sol)
    out: dict[str, Any] = {"converged": bool(sol.success), "status": sol.status.name,
                           "message": sol.message, "method": sol.method}
    vectors = {"C": np.asarray(sol.C, float), **_asymptotic_constants(sol)}
    for name, vec in vectors.items():
        out.update({f"{name}_{axis}": float(v) for axis, v in zip("xyz", vec)})
    out.update({
        "total_twist": float(sol.total_twist),
        "total_twist_angle": 2.0 * math.pi * float(sol.total_twist),
        "twisting_moment": float(sol.twisting_moment),
        "max_residual": diag.checks.max_residual,
        "bc_residual": diag.checks.bc_residual,
        "unit_tangent_error": diag.checks.unit_tangent_error,
        "twist_residual": diag.checks.twist_residual,
        "error_estimate": diag.error_estimate,
        "iterations": diag.iterations,
        "n_nodes": diag.n_nodes,
        "solve_seconds": diag.solve_seconds,
        "tension_start": float(tension[0]), "tension_end": float(tension[1]),
        "effective_tension_start": float(effective[0]), "effective_tension_end": float(effective[1]),
        "clamp_moment_start": float(moments[0]), "clamp_moment_end": float(moments[1]),
        "max_bending_moment": peak, "max_bending_moment_position": peak_at,
    })
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in out.items()}


def compare_solutions(reference: RodSolution, other: RodSolution) -> dict[str, Any]:
    """Differences of two solutions of the same problem (``heavyrod compare``: numeric vs asymptotic).

    Returns ``{"converged", "problem", <reference.method>: scalars, <other.method>: scalars,
    "differences": {...}}``.  ``differences`` holds ``max_position_error`` = max_s |R_ref - R_other|
    on a grid that resolves both clamp layers and ``max_position_error_at`` (its s), ``C_error`` =
    |C_ref - C_other|, ``C0_error`` = |C_ref - C0| when ``other`` has C0, ``total_twist_difference``
    (Tw_ref - Tw_other) and ``clamp_moment_start_difference`` / ``clamp_moment_end_difference``
    (|M_ref - M_other| at s = 0, 1).
    """
    s = sample_grid(reference.problem.epsilon, n=2001, n_layer=200)
    dist = np.linalg.norm(reference.position(s) - other.position(s), axis=0)
    k = int(np.nanargmax(dist)) if np.any(np.isfinite(dist)) else 0
    dM = np.linalg.norm(clamp_moments(reference) - clamp_moments(other), axis=1)
    C_ref = np.asarray(reference.C, float)
    C0 = getattr(other, "C0", None)
    differences = {
        "max_position_error": float(dist[k]), "max_position_error_at": float(s[k]),
        "C_error": float(np.linalg.norm(C_ref - np.asarray(other.C, float))),
        "C0_error": None if C0 is None else float(np.linalg.norm(C_ref - np.asarray(C0, float))),
        "total_twist_difference": float(reference.total_twist - other.total_twist),
        "clamp_moment_start_difference": float(dM[0]), "clamp_moment_end_difference": float(dM[1]),
    }
    return {"converged": bool(reference.success and other.success),
            "problem": problem_to_mapping(reference.problem)["problem"],
            reference.method: solution_scalars(reference), other.method: solution_scalars(other),
            "differences": differences}
