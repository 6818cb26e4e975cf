"""The touchdown asymptotics (heavyrod.asymptotic.touchdown) against the numerical solution: error
orders by log-log slopes, and each layer's own equation and conditions (issue 8, docs/touchdown.md)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from heavyrod import InputError
from heavyrod.asymptotic.touchdown import touchdown_asymptotics
from heavyrod.lay.touchdown import sagbend_maximum
from heavyrod.numeric.touchdown import solve_touchdown
from heavyrod.touchdown import TouchdownProblem

THETA1 = math.radians(80.0)
BETA = 1.0 / math.tan(THETA1)
A2 = math.hypot(1.0, BETA) - BETA
EPSILONS = [0.01, 0.005, 0.002, 0.001]


def slope(eps, err):
    return np.polyfit(np.log(eps), np.log(err), 1)[0]


@pytest.fixture(scope="module", params=[{}, {"top_tension": 1.2}], ids=["near-catenary", "top-tension"])
def family(request):
    """(asymptotic, numeric, leading-order) triples over EPSILONS for one vessel input."""
    out = []
    for eps in EPSILONS:
        p = TouchdownProblem(epsilon=eps, clamp_height=A2, theta1=THETA1, **request.param)
        sol = solve_touchdown(p, tol=1e-10)
        assert sol.converged
        out.append((touchdown_asymptotics(p), sol))
    return request.param, out


def test_length_and_tdp_shift_orders(family):
    """Two-term suspended length, TDP place and H: error O(eps^2); leading order (the catenary): O(eps)."""
    _, runs = family
    two_term = np.array([[abs(s.suspended_length - a.suspended_length), abs(s.tdp_position - a.tdp_position),
                          abs(s.horizontal_tension - a.H)] for a, s in runs])
    # leading order: the bending-free catenary, whose vertex is the TDP (shift and extra length eps/sqrt(H))
    one_term = np.array([[abs(s.suspended_length - a.u), abs(s.tdp_position - (a.tdp_position + a.c_y))]
                         for a, s in runs])
    for k in range(3):
        assert slope(EPSILONS, two_term[:, k]) > 1.8, (k, two_term[:, k])
    for k in range(2):
        assert 0.9 < slope(EPSILONS, one_term[:, k]) < 1.1, (k, one_term[:, k])
    # the shift itself: the TDP moves eps/sqrt(H) away from the vessel, the line grows by as much
    a, s = runs[-1]
    assert_allclose(s.suspended_length - a.u, a.epsilon / math.sqrt(a.H), rtol=0.02)


def test_sagbend_maximum_location_and_size(family):
    """s* = eps/sqrt(H) (1 + W0(H^3/(2 e eps^2))) and M* = eps^2/H (1 - eps^2 W (W + 2)/H^3): relative
    errors vanish faster than eps (location) and like eps^1.7 or better (size)."""
    _, runs = family
    pos, size = [], []
    for a, s in runs:
        s_num, M_num = sagbend_maximum(s)
        pos.append(abs(s_num * s.suspended_length - a.max_sagbend_position) / a.max_sagbend_position)
        size.append(abs(M_num * s.suspended_length**2 - a.max_sagbend_moment) / a.max_sagbend_moment)
    assert pos[-1] < 0.01 and size[-1] < 1e-3
    assert slope(EPSILONS, pos) > 1.1, pos
    assert slope(EPSILONS, size) > 1.6, size


def test_vessel_clamp_moment(family):
    """Clamp moment 2 eps sqrt(T_o) sin(Delta/2) + eps^2 H/T_o^2: relative error O(eps) or better."""
    _, runs = family
    rel = [abs(float(np.linalg.norm(s.bending_moment(1.0))) * s.suspended_length**2 - a.clamp_moment) / a.clamp_moment
           for a, s in runs]
    assert rel[-1] < 0.02 and slope(EPSILONS, rel) > 0.9, rel


def test_composite_solves_the_planar_equation_in_the_tdp_layer():
    """The composite angle satisfies eps^2 theta'' = H sin(theta) + (c_y - s) cos(theta) (planar Eq. 13)
    across the TDP layer up to the outer catenary's own eps^2 theta_0'' and O(eps^2) (the terms are
    O(eps)), with theta(0) = O(eps^3), theta'(0) = O(eps^2)."""
    for eps in (1e-3, 1e-4):
        a = touchdown_asymptotics(TouchdownProblem(epsilon=eps, clamp_height=A2, theta1=THETA1))
        H, c_y = a.H, a.c_y
        s = np.linspace(0.0, 12 * eps / math.sqrt(H), 4001)
        theta = a.angle(s)
        d2 = np.gradient(a.curvature(s), s)
        outer_d2 = -2.0 * H * (s - c_y) / (H**2 + (s - c_y) ** 2) ** 2
        residual = eps**2 * (d2 - outer_d2) - (H * np.sin(theta) + (c_y - s) * np.cos(theta))
        assert np.max(np.abs(residual[5:-5])) < 5 * eps**2, eps
        assert abs(theta[0]) < eps**3 / H**4.5 and abs(a.curvature(0.0)) < 2 * eps**2 / H**4


def test_asymptotics_are_planar_only():
    with pytest.raises(InputError):
        touchdown_asymptotics(TouchdownProblem(epsilon=1e-3, clamp_height=A2, theta1=THETA1, lateral_offset=0.1))
