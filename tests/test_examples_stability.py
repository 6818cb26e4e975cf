"""The stability examples stay true: the hockling cable loses stability where docs/stability.md says
(15.5 turns of residual twist, Greenhill's long-line criterion), `heavyrod continue` reports it, the
branch turns back at its fold, and the example scripts run."""
from __future__ import annotations

import dataclasses
import importlib.util
import json
import math
from pathlib import Path

import pytest
from typer.testing import CliRunner

from heavyrod.cli import app
from heavyrod.numeric.continuation import ContinuationOptions
from heavyrod.stability import assess, hockling_index

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
HOCKLING = EXAMPLES / "lay" / "power_cable_hockling.toml"
TURN = 2.0 * math.pi
# the documented answer (docs/stability.md, "A hockling cable") and its stated tolerance
CRITICAL_TURNS, CRITICAL_TOL = 15.5, 0.3


def _module(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def hockling():
    return _module(EXAMPLES / "lay" / "power_cable_hockling.py")


def test_hockling_cable_loses_stability_at_the_documented_rotation(hockling):
    """The branch from the untwisted cable (large steps, no verdicts on the way) at 15 and 16 turns: stable
    with the hockling index at 1 (Greenhill), then unstable with two unstable directions (a near pair of
    eigenvalues: the nearly straight, nearly axisymmetric sagbend); the smallest eigenvalue's zero lies at
    the documented rotation."""
    setup = hockling.case_setup()
    options = dataclasses.replace(hockling.FAR, max_points=20)
    at15 = hockling.far_branch(hockling.solve(setup.problem, tol=1e-6), 15.0, options)
    assert at15.completed
    at16 = hockling.far_branch(at15.points[-1].solution, 16.0, options)
    assert at16.completed and not at16.special_points
    s15, s16 = at15.points[-1].solution, at16.points[-1].solution
    v15, v16 = assess(s15), assess(s16)
    assert v15.stable and v15.index == 0 and v15.resolved
    assert not v16.stable and v16.index == 2 and v16.coarse.index == 2
    assert v16.fine.eigenvalues[1] == pytest.approx(v16.fine.eigenvalues[0], rel=0.2)
    assert hockling_index(s15).value == pytest.approx(1.0, abs=0.02)
    zero = 15.0 + v15.min_eigenvalue / (v15.min_eigenvalue - v16.min_eigenvalue)
    assert abs(zero - CRITICAL_TURNS) < CRITICAL_TOL, zero


@pytest.mark.slow
def test_hockling_cable_cli_reports_the_critical_rotation(tmp_path):
    """The command of docs/stability.md: critical_clamp_rotation and critical_twisting_moment."""
    js, shapes = tmp_path / "h.json", tmp_path / "h.png"
    res = CliRunner().invoke(app, ["continue", str(HOCKLING), "--param", "vessel.clamp_rotation", "--to", "6500 deg",
                                   "--step", "0.3", "--max-points", "80", "--json", str(js),
                                   "--shape-plot", str(shapes)])
    assert res.exit_code == 0, res.output
    doc = json.loads(js.read_text())
    assert doc["completed"] and "critical clamp rotation" in res.output
    critical = doc["critical_point"]
    # the index changes 0 -> 2 without a fold (a near-double crossing): a branch point, never dropped --
    # located, or reported with its bracket (the two points where the index changes) and a note
    (bp,) = [sp for sp in doc["special_points"] if sp["kind"] == "branch_point"]
    if bp["located"]:
        assert critical["kind"] == "branch_point" and critical["index"] == bp["index"]
    else:
        lo, hi = bp["bracket"]["indices"]
        assert hi == bp["index"] == critical["index"] and critical["kind"] == "first_unstable_point"
        assert [doc["points"][i]["stability_index"] for i in (lo, hi)] == [0, 2] and "not located" in bp["note"]
        assert bp["bracket"]["value"][0] < bp["estimate"] < bp["bracket"]["value"][1]
        assert "NOT located" in res.output
    turns = doc["critical_clamp_rotation"] / TURN
    assert CRITICAL_TURNS - CRITICAL_TOL < turns < CRITICAL_TURNS + CRITICAL_TOL + 0.4   # + one step (0.39 turn)
    assert doc["critical_twisting_moment"] == pytest.approx(30.6e3, rel=0.03)
    k = critical["index"]
    indices = [p["stability_index"] for p in doc["points"]]
    assert set(indices[:k]) == {0} and indices[k] in (1, 2) and set(indices[k + 1:k + 3]) == {2}
    assert shapes.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_hockling_cable_branch_turns_back_at_its_fold(hockling):
    """Followed on past the loss of stability, the branch has a fold of the clamp rotation at the
    documented value, with the extremum of Tw just after it."""
    setup = hockling.case_setup()
    branch = hockling.far_branch(hockling.solve(setup.problem, tol=1e-6), 30.0)
    (fold, *_) = branch.folds("phi1")
    assert fold.lam / TURN == pytest.approx(22.378, abs=0.01)
    assert any(sp.parameter == "total_twist" and abs(sp.lam - fold.lam) < 1e-3 for sp in branch.special_points)
    assert min(p.lam for p in branch.points[fold.index:]) < fold.lam     # the branch turns back


def test_hockling_script_runs(hockling, tmp_path):
    """The script's code on a short branch (the full run is the slow test above and docs/img)."""
    setup = hockling.case_setup()
    near = hockling.near_branch(setup, 0.5, dataclasses.replace(hockling.NEAR, max_points=4, step=1.0))
    assert all(p.stability.stable for p in near.points)
    far = hockling.far_branch(near.points[-1].solution, 1.0, dataclasses.replace(hockling.FAR, max_points=3))
    lines = hockling.summary(setup, near, far)
    assert len(lines) >= 1 + len(near.points)
    hockling.plot(setup, near, far, tmp_path / "b.png", tmp_path / "s.png")
    assert (tmp_path / "b.png").stat().st_size > 0 and (tmp_path / "s.png").stat().st_size > 0


def test_f2_script_runs(tmp_path):
    """examples/stability_f2.py on the first points of its branch: stable under both controls."""
    f2 = _module(EXAMPLES / "stability_f2.py")
    f2.OPTIONS = ContinuationOptions(step=0.3, max_points=3, tol=1e-6, locate_tol=1e-4)
    branch, rows = f2.branch_with_stability(n_edges=60)
    assert len(rows) == 3 and all(r[2].stable and r[3].stable for r in rows)
    f2.plot(branch, rows, tmp_path / "f2.png")
    assert (tmp_path / "f2.png").stat().st_size > 0


@pytest.mark.slow
def test_hockling_cable_on_a_touchdown_floor_loses_stability_at_its_fold(tmp_path):
    """The same cable with the touchdown model (free lift-off): the branch in the clamp rotation has a fold
    at 15.054 turns where the lift-off test turns unstable (index 0 -> 1, the span itself stable), and
    a second fold at 15.007 turns where it turns stable again (1 -> 0): a snap between the two."""
    case = tmp_path / "t.toml"
    case.write_text(HOCKLING.read_text().replace('model = "clamped"', 'model = "touchdown"'))
    js = tmp_path / "t.json"
    res = CliRunner().invoke(app, ["continue", str(case), "--param", "vessel.clamp_rotation", "--to", "6500 deg",
                                   "--step", "0.3", "--max-points", "80", "--json", str(js)])
    assert res.exit_code == 0, res.output
    doc = json.loads(js.read_text())
    folds = [sp for sp in doc["special_points"] if sp["kind"] == "fold" and sp["parameter"] == "phi1"]
    assert [round(sp["phi1_deg"] / 360.0, 3) for sp in folds] == [15.054, 15.007]
    indices = [p["stability_index"] for p in doc["points"]]
    first, second = folds[0]["index"], folds[1]["index"]
    assert set(indices[:first - 1]) == {0} and set(indices[first + 1:second - 1]) == {1}
    assert set(indices[second + 1:]) == {0}
    assert doc["critical_clamp_rotation"] / TURN == pytest.approx(15.054, abs=1e-3)
    assert doc["critical_point"]["kind"] == "fold" and doc["critical_point"]["parameter"] == "phi1"
    assert doc["critical_twisting_moment"] == pytest.approx(29.48e3, rel=1e-3)
    # twisted out of the plane: the verdicts are the touchdown model's determinant test, and say so
    assert doc["critical_point"]["approximate"] and "not energy tests" in doc["critical_point"]["note"]
    assert "WARNING: the critical point" in res.output
    # from the first fraction of a turn on (g/T_TDP ~ 2.6 (Tw/15 turns)^2 > 1e-3 from Tw ~ 0.3)
    k = doc["approximate_points"][0]
    assert k >= 1 and doc["approximate_points"] == list(range(k, len(doc["points"])))
    assert doc["points"][k]["total_twist"] < 1.0 and doc["points"][0]["stability_energy_test"] is True


@pytest.mark.slow
def test_hockling_cable_on_a_touchdown_floor_torque_held_loses_stability_at_the_maximum_of_Q(tmp_path):
    """The touchdown cable with the clamp torque held, followed in it from 29.3 kN m: Q passes both folds
    in phi1 (15.054, 15.007 turns) with the index unchanged, and the index changes by one at the maximum
    of Q (29.660 kN m, 15.021 turns), the critical point of the torque-held lay (docs/stability.md)."""
    case = tmp_path / "t.toml"
    case.write_text(HOCKLING.read_text().replace('model = "clamped"', 'model = "touchdown"')
                    .replace('clamp_rotation = "0 deg"', 'clamp_torque = "29.3 kN*m"'))
    js = tmp_path / "t.json"
    res = CliRunner().invoke(app, ["continue", str(case), "--param", "vessel.clamp_torque", "--to", "29.7 kN*m",
                                   "--max-points", "10", "--json", str(js)])     # the default step
    assert res.exit_code == 0, res.output
    doc = json.loads(js.read_text())
    assert doc["fold_parameter"] == "twisting_moment"
    phi1_folds = [sp for sp in doc["special_points"] if sp["kind"] == "fold" and sp["parameter"] == "phi1"]
    assert [round(sp["phi1_deg"] / 360.0, 3) for sp in phi1_folds] == [15.054, 15.007]
    q_folds = [sp for sp in doc["special_points"] if sp["kind"] == "fold" and sp["parameter"] == "twisting_moment"]
    assert len(q_folds) == 1
    k = q_folds[0]["index"]
    Q = [p["twisting_moment"] for p in doc["points"]]
    assert Q[k] == max(Q) and Q[k] == pytest.approx(29.660e3, rel=1e-4)
    assert doc["points"][k]["phi1_deg"] / 360.0 == pytest.approx(15.021, abs=1e-3)
    regular = [(i, p["stability_index"]) for i, p in enumerate(doc["points"]) if p["special"] is None]
    assert {s for i, s in regular if i < k} == {0} and {s for i, s in regular if i > k} == {1}
    critical = doc["critical_point"]
    assert (critical["kind"], critical["parameter"], critical["index"], critical["resolved"]) == \
        ("fold", "twisting_moment", k, True)
    assert doc["critical_twisting_moment"] == pytest.approx(29.660e3, rel=1e-4)
