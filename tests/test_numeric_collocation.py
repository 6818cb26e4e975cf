"""The generic Gauss-Legendre collocation engine on problems with exact solutions."""
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.special import erf

from heavyrod.numeric.collocation import GaussLegendre, refine_mesh, solve_collocation
from heavyrod.solution import Status


# y'' = 2 y^3, y(0) = 1, y(1) = 1/2: exact y = 1/(1 + x)
def _cubic(x, y):
    return np.vstack([y[1], 2.0 * y[0] ** 3])


def _cubic_jac(x, y):
    J = np.zeros((2, 2, x.size))
    J[0, 1] = 1.0
    J[1, 0] = 6.0 * y[0] ** 2
    return J


def _cubic_bc(ya, yb):
    return np.array([ya[0] - 1.0, yb[0] - 0.5])


def _cubic_exact(x):
    return np.vstack([1.0 / (1.0 + x), -1.0 / (1.0 + x) ** 2])


def test_tableau_is_gauss_legendre():
    for s in (1, 2, 3, 6):
        tab = GaussLegendre(s)
        x, w = np.polynomial.legendre.leggauss(s)
        assert_allclose(tab.c, 0.5 * (x + 1.0), atol=1e-14)
        assert_allclose(tab.b, 0.5 * w, atol=1e-13)
        # simplifying assumptions C(s): sum_l A_jl c_l^(q-1) = c_j^q / q
        for q in range(1, s + 1):
            assert_allclose(tab.A @ tab.c ** (q - 1), tab.c**q / q, atol=1e-12)


def test_nonlinear_problem_error_below_estimate():
    x = np.linspace(0.0, 1.0, 4)
    res = solve_collocation(_cubic, _cubic_bc, x, np.vstack([np.ones(4), np.zeros(4)]), fun_jac=_cubic_jac,
                            tol=1e-10)
    assert res.status is Status.SUCCESS and res.success
    xx = np.linspace(0.0, 1.0, 301)
    err = np.max(np.abs(res.sol(xx) - _cubic_exact(xx)))
    assert err <= res.error_estimate * 2.0 + 1e-15
    assert res.error_estimate <= 1e-10
    assert_allclose(res.sol(xx, 1)[0], _cubic_exact(xx)[1], atol=1e-8)


def test_finite_difference_jacobian_fallback():
    x = np.linspace(0.0, 1.0, 5)
    res = solve_collocation(_cubic, _cubic_bc, x, np.vstack([np.ones(5), np.zeros(5)]), tol=1e-9)
    assert res.success
    assert_allclose(res.sol(np.array([0.3]))[:, 0], _cubic_exact(np.array([0.3]))[:, 0], atol=1e-9)


@pytest.mark.parametrize("stages", [2, 3])
def test_convergence_orders(stages):
    """Order 2s at the mesh points (superconvergence), s + 1 in between (stage order)."""
    node_err, mid_err, hs = [], [], []
    for N in (4, 8, 16):
        x = np.linspace(0.0, 1.0, N + 1)
        res = solve_collocation(_cubic, _cubic_bc, x, _cubic_exact(x), fun_jac=_cubic_jac, tol=0.5,
                                stages=stages, newton_tol=1e-14)
        assert res.success and res.refinements == 1
        xm = res.x
        node_err.append(np.max(np.abs(res.y[0] - _cubic_exact(xm)[0])))
        xq = xm[:-1] + 0.3 * np.diff(xm)
        mid_err.append(np.max(np.abs(res.sol(xq)[0] - _cubic_exact(xq)[0])))
        hs.append(1.0 / (2 * N))
    node_slope = np.polyfit(np.log(hs), np.log(node_err), 1)[0]
    mid_slope = np.polyfit(np.log(hs), np.log(mid_err), 1)[0]
    assert node_slope > 2 * stages - 0.4
    assert mid_slope > stages + 1 - 0.4


def test_shock_layer():
    """scipy's test_shock_layer: eps y'' + x y' = -eps pi^2 cos(pi x) - pi x sin(pi x)."""
    eps = 1e-4

    def fun(x, y):
        return np.vstack([y[1], (-x * y[1] - eps * np.pi**2 * np.cos(np.pi * x)
                                 - np.pi * x * np.sin(np.pi * x)) / eps])

    def bc(ya, yb):
        return np.array([ya[0] + 2.0, yb[0]])

    x = np.linspace(-1.0, 1.0, 11)
    res = solve_collocation(fun, bc, x, np.zeros((2, 11)), tol=1e-8)
    assert res.success
    xx = np.linspace(-1.0, 1.0, 2001)
    exact = np.cos(np.pi * xx) + erf(xx / np.sqrt(2 * eps)) / erf(1 / np.sqrt(2 * eps))
    assert np.max(np.abs(res.sol(xx)[0] - exact)) <= 3.0 * res.error_estimate + 1e-12


def test_unknown_parameter():
    """y'' + k^2 y = 0, y(0) = y(pi) = 0, y'(0) = k: k = 6 from a nearby start (scipy's example)."""
    def fun(x, y, p):
        return np.vstack([y[1], -p[0] ** 2 * y[0]])

    def bc(ya, yb, p):
        return np.array([ya[0], yb[0], ya[1] - p[0]])

    x = np.linspace(0.0, np.pi, 9)
    y = np.vstack([np.sin(6 * x), 6 * np.cos(6 * x)]) * 0.9
    res = solve_collocation(fun, bc, x, y, p=[5.8], tol=1e-10)
    assert res.success
    assert_allclose(res.p, [6.0], atol=1e-8)
    xx = np.linspace(0.0, np.pi, 101)
    assert_allclose(res.sol(xx)[0], np.sin(6 * xx), atol=1e-8)


def test_periodic_boundary_conditions_use_the_general_solver():
    """Non-separated BCs (y(0) = y(2 pi), y'(0) = y'(2 pi)): y'' + 2 y = cos x has y = cos x."""
    def fun(x, y):
        return np.vstack([y[1], np.cos(x) - 2.0 * y[0]])

    def bc(ya, yb):
        return ya - yb

    x = np.linspace(0.0, 2 * np.pi, 9)
    res = solve_collocation(fun, bc, x, np.zeros((2, 9)), tol=1e-10)
    assert res.success
    xx = np.linspace(0.0, 2 * np.pi, 101)
    assert_allclose(res.sol(xx)[0], np.cos(xx), atol=1e-9)


def test_callable_initial_guess():
    res = solve_collocation(_cubic, _cubic_bc, np.linspace(0.0, 1.0, 4), lambda x: _cubic_exact(x) * 1.1,
                            fun_jac=_cubic_jac, tol=1e-9)
    assert res.success


def test_node_budget_exhausted_is_a_status():
    x = np.linspace(0.0, 1.0, 4)
    res = solve_collocation(_cubic, _cubic_bc, x, np.vstack([np.ones(4), np.zeros(4)]), tol=1e-12,
                            max_nodes=12, stages=1)
    assert res.status is Status.MAX_NODES and not res.success
    assert "max_nodes" in res.message


def test_newton_failure_is_a_status():
    x = np.linspace(0.0, 1.0, 4)
    res = solve_collocation(_cubic, _cubic_bc, x, np.vstack([5 * np.ones(4), np.zeros(4)]), tol=1e-10,
                            max_iterations=1)
    assert res.status is Status.MAX_ITERATIONS and not res.success


def test_bad_shapes_are_rejected():
    with pytest.raises(ValueError, match="strictly increasing"):
        solve_collocation(_cubic, _cubic_bc, np.array([0.0, 0.0, 1.0]), np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        solve_collocation(_cubic, _cubic_bc, np.linspace(0, 1, 3), np.zeros((2, 4)))
    with pytest.raises(ValueError, match="bc must return"):
        solve_collocation(_cubic, lambda a, b: np.zeros(3), np.linspace(0, 1, 3), np.zeros((2, 3)))


def test_refine_mesh_splits_and_merges():
    x = np.linspace(0.0, 1.0, 6)
    err = np.array([1e-3, 1e-12, 1e-12, 1e-12, 1e-12])
    new = refine_mesh(x, err, tol=1e-6, order=4)
    assert new[0] == 0.0 and new[-1] == 1.0 and np.all(np.diff(new) > 0)
    assert np.sum(new < 0.2) > 2                  # the bad interval is split
    assert np.sum(new > 0.2) < 4                  # quiet neighbours are merged
