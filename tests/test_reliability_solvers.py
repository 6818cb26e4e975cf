"""Property-based tests of both solvers over the feasible input space (issue 7).

Numeric: either the result is converged, finite everywhere and passes the independent a-posteriori
checks (Eq. 13 residual, Eq. 4 boundary conditions, |R'| = 1, the twist condition of Eq. 5 or 9), or it
reports non-convergence with a message -- never NaN in a converged result, never an exception other
than heavyrod's typed errors.  (Q is one constant of the solution object, Eq. 9; Q' = 0 is then the
tangential moment balance, which the Eq. 13 residual contains.)

Asymptotic: where it succeeds without a ValidityWarning and epsilon <= 0.01, it agrees with the
converged numerical solution within its documented error estimate epsilon^2 S(geometry); where it
fails, it has warned.

The classification is :func:`heavyrod.campaign.assess` / :func:`~heavyrod.campaign.assess_asymptotic`,
the same code that runs the large campaign (``python -m heavyrod.campaign``).  Samples here are small
(deterministic, ``derandomize=True``); the ``campaign`` marker runs a larger one.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings

import heavyrod
from heavyrod.campaign import CHECK_TOLERANCES, Outcome, assess, problem_from_unit, run_case

import strategies as hs

def _solves(n: int) -> settings:
    return settings(max_examples=n, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
TIMEOUT = 120.0

# Regression cases (unit-cube coordinates of heavyrod.campaign.problem_from_unit) found by campaigns.
# Each must stay acceptable.
REGRESSION_UNITS: list[tuple[float, ...]] = []


def _acceptable(result):
    assert result.outcome.acceptable, (result.outcome, result.detail, result.unit)


@_solves(20)
@given(u=hs.unit_points)
@example(u=(0.5,) * 10).via("the centre of the input space")
@example(u=(0.0,) * 10).via("the smallest epsilon, shortest chord, compressive branch")
@example(u=(1.0,) * 10).via("the largest epsilon, longest chord, tensile branch")
def test_numeric_converges_and_checks_hold_or_fails_cleanly(u):
    _acceptable(run_case(problem_from_unit(u), "numeric", unit=u, timeout=TIMEOUT))


@_solves(150)
@given(u=hs.unit_points)
def test_asymptotic_agrees_within_its_estimate_or_warns(u):
    _acceptable(run_case(problem_from_unit(u), "asymptotic", unit=u, timeout=TIMEOUT))


@pytest.mark.parametrize("u", REGRESSION_UNITS or [pytest.param(None, marks=pytest.mark.skip("none yet"))])
@pytest.mark.parametrize("method", ["numeric", "asymptotic"])
def test_campaign_regressions(u, method):
    _acceptable(run_case(problem_from_unit(u), method, unit=u, timeout=TIMEOUT))


@pytest.mark.parametrize("options", [{"max_nodes": 10}, {"max_iterations": 1, "initial_guess": "continuation"}])
def test_forced_failures_are_clean(options):
    p = heavyrod.RodProblem.from_angles(0.01, (0.75, 0.2, 0.1), 0.0, -math.pi / 2)
    sol = heavyrod.solve(p, **options)
    outcome, detail, _ = assess(sol)
    assert outcome is Outcome.CLEAN_FAILURE, detail
    assert not sol.success and sol.message
    with pytest.raises(heavyrod.ConvergenceError):
        heavyrod.solve(p, throw=True, **options)


@pytest.mark.xfail(strict=True, reason="numeric/solution.py: evaluating a failed solve without a shape raises a "
                                        "bare ValueError, not a heavyrod error (HeavyrodError/ConvergenceError)")
def test_failed_solution_evaluation_raises_a_typed_error_or_is_finite():
    p = heavyrod.RodProblem.from_angles(0.01, (0.75, 0.2, 0.1), 0.0, -math.pi / 2)
    sol = heavyrod.solve(p, max_nodes=10)
    try:
        values = sol.derivative(np.linspace(0.0, 1.0, 5))
    except heavyrod.HeavyrodError:
        return
    assert np.all(np.isfinite(values))


@pytest.mark.parametrize("option, value", [("tol", 0.0), ("tol", -1.0), ("tol", math.nan), ("tol", "1e-8"),
                                           ("max_nodes", 0), ("max_nodes", 2.5), ("max_nodes", "many"),
                                           ("max_iterations", -1), ("initial_guess", "magic"),
                                           ("no_such_option", 1)])
@pytest.mark.parametrize("method", ["numeric", "asymptotic"])
def test_bad_solver_options_are_input_errors(method, option, value):
    """The numerical solver validates its options; the asymptotic method takes none at all."""
    p = heavyrod.RodProblem.from_angles(0.05, (0.75, 0.2, 0.1), 0.0, -math.pi / 2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", heavyrod.ValidityWarning)
        with pytest.raises(heavyrod.InputError) as info:
            heavyrod.solve(p, method=method, **{option: value})
    assert info.value.parameter == option


def test_check_tolerances_are_meaningful():
    """The converged-result bounds are far tighter than anything a wrong solution satisfies: a
    solution with its end moved by 1e-3 fails them."""
    sol = heavyrod.solve(heavyrod.RodProblem.from_angles(0.05, (0.75, 0.2, 0.1), 0.0, -math.pi / 2))
    assert sol.converged

    class Shifted(type(sol)):
        def derivative(self, s, nu=0):
            value = super().derivative(s, nu)
            return value + (1e-3 * np.asarray(s)[None] * np.array([[1.0], [0.0], [0.0]]) if nu == 0 else 0.0)

    shifted = Shifted.__new__(Shifted)
    shifted.__dict__.update(sol.__dict__)
    assert assess(sol)[0] is Outcome.CONVERGED
    outcome, detail, badness = assess(shifted)
    assert outcome is Outcome.SILENT_WRONG and badness > 1, detail
    assert set(CHECK_TOLERANCES) == {"max_residual", "bc_residual", "unit_tangent_error", "twist_residual"}


@pytest.mark.campaign
@_solves(500)
@given(u=hs.unit_points)
def test_numeric_property_large_sample(u):
    _acceptable(run_case(problem_from_unit(u), "numeric", unit=u, timeout=TIMEOUT))


@pytest.mark.campaign
@_solves(500)
@given(u=hs.unit_points)
def test_asymptotic_property_large_sample(u):
    _acceptable(run_case(problem_from_unit(u), "asymptotic", unit=u, timeout=TIMEOUT))
