"""``heavyrod solve`` and ``heavyrod compare``: one problem, from flags or from a TOML case file.

The problem comes EITHER from a case file (``heavyrod solve case.toml``, schema in
:mod:`heavyrod.config`) OR from the problem flags (``--eps --end --theta1 ...``); giving both is an
error.  The solver/output flags (``--method --points --tol --max-nodes --json``) may be combined with
a case file and then take precedence over its ``[solver]`` table.

Exit status: 0 converged or an asymptotic approximation inside its validity (``approximate: true``,
``converged: false``), 2 bad input (one line on stderr), 3 not converged or an asymptotic solution
outside its validity (the JSON is still written, with ``null`` for every result).
"""
from __future__ import annotations

import contextlib
import sys
import warnings
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from .. import api
from ..config import load_toml, problem_from_mapping, solver_options
from ..errors import InputError
from ..io import write_json
from ..report import compare_solutions, solution_document
from .app import EXIT_NOT_CONVERGED, EXIT_OK, OneLineUsageErrors, app, input_errors_exit_2

__all__ = ["solve_command", "compare_command", "one_line_warnings", "write_output"]

_PROBLEM = "Problem (or a case file)"
_SOLVER = "Solver and output"

CaseFile = Annotated[Optional[Path], typer.Argument(
    help="TOML case file with a \\[problem] and an optional \\[solver] table (schema: heavyrod.config).", show_default=False)]
Eps = Annotated[Optional[float], typer.Option("--eps", metavar="E", rich_help_panel=_PROBLEM,
                                              help="epsilon, the bending-rigidity parameter of Eq. (7); > 0.")]
Kappa = Annotated[Optional[float], typer.Option("--kappa", metavar="K", rich_help_panel=_PROBLEM,
                                                help="kappa = K/B (Eq. 2) (default 0.75).")]
Poisson = Annotated[Optional[float], typer.Option("--poisson-ratio", metavar="NU", rich_help_panel=_PROBLEM,
                                                  help="Poisson's ratio; kappa = 1/(1 + nu) (Eq. 2). Not with --kappa.")]
End = Annotated[Optional[tuple[float, float, float]], typer.Option(
    "--end", metavar="A1 A2 A3", rich_help_panel=_PROBLEM, help="Top clamp A1 = (a1, a2, a3), |A1| < 1 (Eq. 46).")]
Theta1 = Annotated[Optional[float], typer.Option("--theta1", metavar="DEG", rich_help_panel=_PROBLEM,
                                                 help="Stern angle theta1 in deg (Eq. 45), in [-90, 90].")]
Psi1 = Annotated[Optional[float], typer.Option("--psi1", metavar="DEG", rich_help_panel=_PROBLEM,
                                               help="Yaw angle psi1 in deg (Eq. 45) (default 0).")]
Phi1 = Annotated[Optional[float], typer.Option("--phi1", metavar="DEG", rich_help_panel=_PROBLEM,
                                               help="Specified rotation phi1 in deg (Eq. 5) (the default, 0).")]
Twist = Annotated[Optional[float], typer.Option("--twist", metavar="TW", rich_help_panel=_PROBLEM,
                                                help="Specified torque through the total twist Tw (Eq. 9). Not with --phi1.")]
Sigma = Annotated[Optional[float], typer.Option("--sigma", metavar="S", rich_help_panel=_PROBLEM,
                                                help="sigma = m_f/m in [0, 1) (Eq. 6) (default 0).")]
Depth = Annotated[Optional[float], typer.Option("--depth", metavar="D", rich_help_panel=_PROBLEM,
                                                help="Dimensionless water depth D (Eq. 6) (default a2).")]
BranchOpt = Annotated[Optional[str], typer.Option("--branch", metavar="tensile|compressive",
                                                  rich_help_panel=_PROBLEM, help="Catenary branch (default tensile).")]
Method = Annotated[Optional[str], typer.Option("--method", metavar="numeric|asymptotic", rich_help_panel=_SOLVER,
                                               help="Solution method (default numeric).")]
Points = Annotated[Optional[int], typer.Option("--points", metavar="N", rich_help_panel=_SOLVER,
                                               help="Output points, uniform on [0, 1] (default 201).")]
Tol = Annotated[Optional[float], typer.Option("--tol", metavar="TOL", rich_help_panel=_SOLVER,
                                              help="Tolerance of the numerical solver.")]
MaxNodes = Annotated[Optional[int], typer.Option("--max-nodes", metavar="N", rich_help_panel=_SOLVER,
                                                 help="Mesh node budget of the numerical solver.")]
JsonPath = Annotated[Optional[str], typer.Option("--json", metavar="PATH", rich_help_panel=_SOLVER,
                                                 help="Write the JSON document here ('-' = stdout).")]
StabilityFlag = Annotated[bool, typer.Option("--stability", rich_help_panel=_SOLVER,
                                             help="Assess the stability of the equilibrium under its twist "
                                                  "condition (docs/stability.md).")]

# flag -> case-file key, in the order of the help text
PROBLEM_FLAGS = {"--eps": "epsilon", "--kappa": "kappa", "--poisson-ratio": "poisson_ratio", "--end": "end",
                  "--theta1": "theta1_deg", "--psi1": "psi1_deg", "--phi1": "phi1_deg",
                  "--twist": "total_twist", "--sigma": "sigma", "--depth": "depth", "--branch": "branch"}
_SOLVER_FLAGS = {"--method": "method", "--points": "points", "--tol": "tol", "--max-nodes": "max_nodes"}


def case_from_input(case: Path | None, problem_flags: dict[str, Any], solver_flags: dict[str, Any]):
    """(problem, options) from a case file or from flags; errors name the flag when a flag was used."""
    problem_given = {f: v for f, v in problem_flags.items() if v is not None}
    solver_given = {f: v for f, v in solver_flags.items() if v is not None}
    if case is not None:
        if problem_given:
            flag, value = next(iter(problem_given.items()))
            raise InputError(flag, value, f"no problem flags together with the case file {case} "
                             "(give the problem either in the file or as flags)")
        mapping = load_toml(case)
    else:
        mapping = {"problem": {PROBLEM_FLAGS[f]: (list(v) if f == "--end" else v)
                               for f, v in problem_given.items()}}
    if solver_given:
        solver = mapping.get("solver", {})
        if isinstance(solver, dict):
            mapping = {**mapping, "solver": {**solver, **{_SOLVER_FLAGS[f]: v for f, v in solver_given.items()}}}
    flag_of = {f"solver.{_SOLVER_FLAGS[f]}": f for f in solver_given}
    if case is None:
        flag_of.update({f"problem.{PROBLEM_FLAGS[f]}": f for f in PROBLEM_FLAGS})
    try:
        return problem_from_mapping(mapping)
    except InputError as exc:
        key = exc.parameter.split("[")[0]
        if key in flag_of:
            raise InputError(flag_of[key], exc.value, exc.expected) from None
        raise


@contextlib.contextmanager
def one_line_warnings():
    """Show each warning raised inside (e.g. a ValidityWarning of the asymptotic solution) as one line
    ``heavyrod: warning: ...`` on stderr, once, instead of Python's two-line file:line format."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            yield
        finally:
            for message in dict.fromkeys(str(w.message) for w in caught):
                print(f"heavyrod: warning: {' '.join(message.split())}", file=sys.stderr)


def write_output(flag: str, path: str | Path, document: dict) -> None:
    """write_json, with an unwritable path reported as bad input naming the flag (exit 2)."""
    try:
        write_json(path, document)
    except OSError as exc:
        raise InputError(flag, str(path), f"a writable file path ({exc.strerror or exc})") from None


def _fmt(x) -> str:
    return "n/a" if x is None else f"{x:.6g}"


def _pair(values) -> tuple[str, str]:
    return ("n/a", "n/a") if values is None else (_fmt(values[0]), _fmt(values[1]))


def _summary(doc: dict) -> str:
    C = "n/a" if doc["C"] is None else "[" + ", ".join(f"{c:.8g}" for c in doc["C"]) + "]"
    state = "converged" if doc["converged"] else "APPROXIMATE" if doc["approximate"] else "NOT converged"
    T0, T1 = _pair(doc["end_tension"])
    M0, M1 = _pair(doc["clamp_moment_magnitude"])
    lines = [f"heavyrod solve: {doc['method']}, {state} ({doc['status']}) in {doc['solve_seconds']:.3g} s"
             + (f", {doc['n_nodes']} nodes, {doc['iterations']} iterations" if doc["n_nodes"] else ""),
             f"  {doc['message']}",
             f"  C = {C}",
             f"  Tw = {_fmt(doc['total_twist'])}   2 pi Tw = {_fmt(doc['total_twist_angle'])}   "
             f"Q = {_fmt(doc['twisting_moment'])}",
             f"  tension T(0) = {T0}   T(1) = {T1}",
             f"  clamp moments |M(0)| = {M0}   |M(1)| = {M1}",
             f"  max residual of Eq. (13) = {_fmt(doc['max_residual'])}   "
             f"error estimate = {_fmt(doc['error_estimate'])}"]
    # a solve that ended in a fold or at the end of a branch says where (the note of the homotopy)
    where = next((n for n in reversed(doc["notes"]) if n.startswith("homotopy: ")), None)
    if not doc["converged"] and where is not None:
        lines.insert(2, f"  {where}")
    return "\n".join(lines)


@app.command("solve", cls=OneLineUsageErrors)
@input_errors_exit_2
def solve_command(case: CaseFile = None, eps: Eps = None, kappa: Kappa = None, poisson_ratio: Poisson = None,
                  end: End = None, theta1: Theta1 = None, psi1: Psi1 = None, phi1: Phi1 = None,
                  twist: Twist = None, sigma: Sigma = None, depth: Depth = None, branch: BranchOpt = None,
                  method: Method = None, points: Points = None, tol: Tol = None, max_nodes: MaxNodes = None,
                  json_path: JsonPath = None, stability: StabilityFlag = False) -> None:
    """Solve one clamped, heavy, twisted rod (Eq. 13) and report C, Tw, tensions and moments."""
    problem, options = case_from_input(case, dict(zip(PROBLEM_FLAGS, (eps, kappa, poisson_ratio, end, theta1, psi1,
                                                             phi1, twist, sigma, depth, branch))),
                             dict(zip(_SOLVER_FLAGS, (method, points, tol, max_nodes))))
    with one_line_warnings():
        solution = api.solve(problem, options["method"], **solver_options(options))
    doc = solution_document(solution, points=options["points"])
    if stability:
        from ..stability.assess import MAX_REFINED_EDGES, stability_document

        doc.update(stability_document(solution, max_edges=MAX_REFINED_EDGES))
    if json_path is not None:
        write_output("--json", json_path, doc)
    if json_path != "-":
        typer.echo(_summary(doc) + (_stability_summary(doc) if stability else ""))
    raise typer.Exit(EXIT_OK if solution.success else EXIT_NOT_CONVERGED)


def _stability_summary(doc: dict) -> str:
    """The ``--stability`` line of the summary."""
    if doc["stable"] is None:
        return f"\n  stability: {doc['stability_method']}"
    verdict = "STABLE" if doc["stable"] else f"UNSTABLE ({doc['stability_index']} unstable direction(s))"
    return (f"\n  stability ({doc['stability_control']} control): {verdict}, smallest eigenvalue "
            f"{doc['min_eigenvalue']:.6g}" + ("" if doc["stability_resolved"] else
                                               " (NOT resolved: the two resolutions disagree or it is ~0)")
            + f"\n  method: {doc['stability_method']}")


def _compare_table(doc: dict) -> str:
    num, asy, d = doc["numeric"], doc["asymptotic"], doc["differences"]
    rows = [("status", num["status"], asy["status"])]
    for key, label in (("C_x", "C_x"), ("C_y", "C_y"), ("C_z", "C_z"), ("total_twist", "Tw"),
                       ("total_twist_angle", "2 pi Tw"), ("clamp_moment_start", "|M(0)|"),
                       ("clamp_moment_end", "|M(1)|"), ("tension_start", "T(0)"), ("tension_end", "T(1)"),
                       ("solve_seconds", "solve time [s]")):
        rows.append((label, _fmt(num[key]), _fmt(asy[key])))
    lines = [f"{'':16s}{'numeric':>16s}{'asymptotic':>16s}"]
    lines += [f"{label:16s}{a:>16s}{b:>16s}" for label, a, b in rows]
    lines += ["differences (numeric - asymptotic):",
              f"  max |R_num - R_asy| = {_fmt(d['max_position_error'])} at s = {_fmt(d['max_position_error_at'])}",
              f"  |C_num - C_asy| = {_fmt(d['C_error'])}" + (f"   |C_num - C0| = {_fmt(d['C0_error'])}"
                                                           if d.get("C0_error") is not None else ""),
              f"  Tw difference = {_fmt(d['total_twist_difference'])}   clamp moment differences "
              f"= {_fmt(d['clamp_moment_start_difference'])}, {_fmt(d['clamp_moment_end_difference'])}"]
    return "\n".join(lines)


@app.command("compare", cls=OneLineUsageErrors)
@input_errors_exit_2
def compare_command(case: CaseFile = None, eps: Eps = None, kappa: Kappa = None, poisson_ratio: Poisson = None,
                    end: End = None, theta1: Theta1 = None, psi1: Psi1 = None, phi1: Phi1 = None,
                    twist: Twist = None, sigma: Sigma = None, depth: Depth = None, branch: BranchOpt = None,
                    tol: Tol = None, max_nodes: MaxNodes = None, json_path: JsonPath = None) -> None:
    """Solve by both methods and print the differences (position, C, Tw, clamp moments)."""
    problem, options = case_from_input(case, dict(zip(PROBLEM_FLAGS, (eps, kappa, poisson_ratio, end, theta1, psi1,
                                                             phi1, twist, sigma, depth, branch))),
                             dict(zip(("--tol", "--max-nodes"), (tol, max_nodes))))
    with one_line_warnings():
        numeric = api.solve(problem, "numeric", **options["solver"])
        asymptotic = api.solve(problem, "asymptotic")
    doc = compare_solutions(numeric, asymptotic)
    if json_path is not None:
        write_output("--json", json_path, doc)
    if json_path != "-":
        typer.echo(_compare_table(doc))
    raise typer.Exit(EXIT_OK if doc["converged"] else EXIT_NOT_CONVERGED)
