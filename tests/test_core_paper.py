"""The cases of Section 4: the near-catenary end of Eq. (48) with a2 = 2 a1 and the four figure problems."""
import math

import numpy as np
from numpy.testing import assert_allclose

from heavyrod.lay.catenary import NearCatenary
from heavyrod.paper import family_problem, near_catenary_double_height, paper_cases


def test_near_catenary_double_height_satisfies_eq_48():
    end = near_catenary_double_height()
    beta = end.beta
    assert_allclose(end.a2, 2 * end.a1, rtol=1e-14)
    assert_allclose(end.a2, beta * (math.cosh(end.a1 / beta) - 1), rtol=1e-13)   # Eq. (48)_1
    assert_allclose(math.tan(end.theta1), 1 / beta, rtol=1e-13)                  # Eq. (48)_2
    assert_allclose((end.a2 + beta) ** 2, 1 + beta**2, rtol=1e-13)               # Eq. (48)_3
    # the values printed in Section 4
    assert_allclose([beta, end.a1, end.a2], [0.170995, 0.421760, 0.843519], atol=6e-7)
    assert round(math.degrees(end.theta1), 2) == 80.30


def test_near_catenary_agrees_with_the_lay_front_end():
    # heavyrod.lay solves Eq. (48) its own way (beta from the stern angle)
    end = near_catenary_double_height()
    lay = NearCatenary.from_stern_angle(end.theta1)
    assert_allclose([lay.beta, lay.a1, lay.a2], [end.beta, end.a1, end.a2], rtol=1e-12)


def test_paper_cases_are_the_four_figures():
    cases = paper_cases()
    assert [c.figure for c in cases] == [2, 3, 4, 5]
    assert [c.problem.epsilon for c in cases] == [0.05, 0.01, 0.05, 0.01]
    for c in cases:
        p = c.problem
        assert p.kappa == 0.75 and p.rotation_specified and p.twist.phi1 == 0.0
        assert p.end[2] == 0.1
    fig2, fig4 = family_problem("figure2/3", 0.05), family_problem("near-catenary", 0.05)
    assert_allclose(fig2.B1, [0, 0, -1], atol=1e-15)                     # theta1 = 0, psi1 = -90 deg
    assert_allclose(fig4.psi1, math.pi / 2, rtol=1e-15)
    assert_allclose(np.degrees(fig4.theta1), 80.2965369, atol=1e-6)
