"""Stiff lays with a vessel input far from the catenary's, against the independent planar reference
(tests/reference_planar.py, the tangent-angle formulation).

At e = epsilon = 0.3 (lengths in the clamp height d, forces in w d: clamp_height = 1), stern angle
80 deg, the direct solve from the composite fails for these inputs (two of them compress the laid line,
H < 0), and epsilon is above the 0.05 where the continuation in epsilon used to start.  The fallbacks
of numeric/touchdown.py now reach them: epsilon followed up from 0.05 (the start solved with its own
fallbacks), then the homotopy in the vessel input from the near-catenary line at the same epsilon
(``_from_catenary``), then the one from twice the input's excess.
"""
from __future__ import annotations

import math

import pytest

import heavyrod
from heavyrod import Status, check_solution
from heavyrod.numeric.driver import acceptance_threshold
from heavyrod.touchdown import TouchdownProblem

from reference_planar import PlanarLay, solve_planar

EPS, THETA1 = 0.3, math.radians(80.0)


def _solve(**vessel):
    sol = heavyrod.solve(TouchdownProblem(epsilon=EPS, clamp_height=1.0, theta1=THETA1, **vessel))
    assert sol.status is Status.SUCCESS, sol.diagnostics.notes
    assert check_solution(sol).max < acceptance_threshold(1e-8)
    assert sol.touchdown_checks.max < acceptance_threshold(1e-8)
    assert any("continuation in" in note for note in sol.diagnostics.notes)   # a fallback reached it
    return sol


def _reference(**vessel):
    # ``error`` compares the solves at tol = 1e-8 and 10 tol: it bounds the looser one's error
    ref = solve_planar(PlanarLay(EPS**2, 1.0, 1.0, THETA1, **vessel))
    assert ref.success and ref.error < 1e-4, ref.message
    return ref


def _agree(sol, ref):
    # the top (effective) tension: Te at the clamp, in w L (L the suspended length) -> w d
    top = float(sol.effective_tension(1.0)) * sol.suspended_length
    for ours, theirs in ((sol.suspended_length, ref.suspended_length), (sol.layback, ref.layback),
                         (sol.horizontal_tension, ref.horizontal_tension), (top, ref.top_tension)):
        assert ours == pytest.approx(theirs, rel=1e-8, abs=1e-8)


@pytest.mark.parametrize("name, value", [("layback", 0.2), ("top_tension", 0.99)])
def test_stiff_lay_far_from_the_catenary_agrees_with_the_reference(name, value):
    sol = _solve(**{name: value})
    _agree(sol, _reference(**{name: value}))
    assert sol.horizontal_tension < 0.0      # a compressed laid line (docs/touchdown.md)


def test_stiff_lay_at_a_small_horizontal_tension_agrees_with_the_reference():
    # the reference's own start (the catenary of H = 0.001, continued in e) does not reach e = 0.3: it
    # is checked through the same equilibrium closed by its layback, where H must come out 0.001
    sol = _solve(horizontal_tension=0.001)
    assert sol.horizontal_tension == pytest.approx(0.001, abs=1e-12)
    _agree(sol, _reference(layback=sol.layback))


@pytest.mark.parametrize("eps, degrees, name, value", [
    (0.5, 89.0, "layback", 0.2), (1.0, 89.0, "top_tension", math.sin(math.radians(89.0)) + 0.02),
    (1.0, 45.0, "horizontal_tension", 0.3), (0.3, 89.0, "layback", 0.05),
    (1.0, 89.0, "layback", 0.2)])      # the epsilon walk stalls; the near-catenary line's homotopy reaches it
def test_stiff_near_vertical_lays_agree_with_the_reference(eps, degrees, name, value):
    # near vertical the near-catenary line itself needs a homotopy at these epsilon (from epsilon = 0.05
    # up, where it is solved from twice the excess of its top tension)
    theta1 = math.radians(degrees)
    sol = heavyrod.solve(TouchdownProblem(epsilon=eps, clamp_height=1.0, theta1=theta1, **{name: value}))
    assert sol.status is Status.SUCCESS, sol.diagnostics.notes
    assert check_solution(sol).max < acceptance_threshold(1e-8)
    ref = solve_planar(PlanarLay(eps**2, 1.0, 1.0, theta1, **{name: value}))
    assert ref.success and ref.error < 1e-4, ref.message
    _agree(sol, ref)
