"""Euler-angle frames of Appendix B: Eq. (B1) orthonormal and right-handed, d3 = tangent (Eq. 45), and an
independent check of the twist formula (B8): integrate the director ODE d_i' = u x d_i (Eq. B3) with
u = t x t' + N' t along a smooth curve and read phi off the integrated frame."""
import numpy as np
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from heavyrod.geometry import angles_from_tangent, directors, tangent_from_angles, twist_rate_geometric

rng = np.random.default_rng(20261213)
THETA = rng.uniform(-1.5, 1.5, 200)
PSI = rng.uniform(-np.pi, np.pi, 200)
PHI = rng.uniform(-np.pi, np.pi, 200)


def test_director_frame_is_orthonormal_and_right_handed():
    d = directors(THETA, PSI, PHI)  # (3 directors, 3 components, m)
    gram = np.einsum("ikm,jkm->ijm", d, d)
    assert_allclose(gram, np.broadcast_to(np.eye(3)[:, :, None], gram.shape), atol=1e-14)
    assert_allclose(np.cross(d[0], d[1], axis=0), d[2], atol=1e-14)
    assert_allclose(np.linalg.det(np.moveaxis(d, -1, 0)), 1.0, atol=1e-13)


def test_d3_is_the_tangent_of_eq_45():
    d3 = directors(THETA, PSI, PHI)[2]
    expected = np.stack([np.cos(PSI) * np.cos(THETA), np.sin(THETA), np.sin(PSI) * np.cos(THETA)])
    assert_allclose(d3, expected, atol=1e-15)
    assert_allclose(tangent_from_angles(THETA, PSI), expected, atol=1e-15)


def test_angles_from_tangent_inverts_eq_45():
    theta, psi = angles_from_tangent(tangent_from_angles(THETA, PSI))
    assert_allclose(theta, THETA, atol=1e-12)
    assert_allclose(psi, PSI, atol=1e-12)


def test_phi_zero_frame_at_theta_zero_psi_zero():
    # theta = psi = phi = 0: d1 = k, d2 = -j, d3 = i (Eq. B1 read off by hand)
    assert_allclose(directors(0.0, 0.0, 0.0), [[0, 0, 1], [0, -1, 0], [1, 0, 0]], atol=0)


# A smooth test curve given by its Euler angles (theta stays well away from +-pi/2) and a varying
# material twist rate N'(s).
def _theta(s):
    return 0.1 + 0.9 * np.sin(2.0 * s), 1.8 * np.cos(2.0 * s)


def _psi(s):
    return 1.5 * s**2 - 0.7 * s, 3.0 * s - 0.7


def _twist_rate(s):
    return 0.8 + 0.5 * np.cos(3.0 * s)


def _tangent_and_derivative(s):
    (th, dth), (ps, dps) = _theta(s), _psi(s)
    t = tangent_from_angles(th, ps)
    dt_dtheta = np.stack([-np.cos(ps) * np.sin(th), np.cos(th), -np.sin(ps) * np.sin(th)])
    dt_dpsi = np.stack([-np.sin(ps) * np.cos(th), np.zeros_like(th), np.cos(ps) * np.cos(th)])
    return t, dt_dtheta * dth + dt_dpsi * dps


def _frame_rhs(s, y):
    t, dt = _tangent_and_derivative(np.array(s))
    u = np.cross(t, dt) + _twist_rate(s) * t  # Darboux vector: bending t x t' plus twist N' t
    d = y[:9].reshape(3, 3)
    dphi = _twist_rate(s) + twist_rate_geometric(t, dt)  # Eq. (B8)
    return np.concatenate([np.cross(u, d).ravel(), [dphi]])


def test_director_ode_reproduces_phi_of_eq_b8():
    s_eval = np.linspace(0.0, 1.0, 11)
    d0 = directors(_theta(0.0)[0], _psi(0.0)[0], 0.0)
    sol = solve_ivp(_frame_rhs, (0.0, 1.0), np.concatenate([d0.ravel(), [0.0]]), t_eval=s_eval,
                    rtol=1e-12, atol=1e-13, method="DOP853")
    assert sol.success
    for k, s in enumerate(s_eval):
        d = sol.y[:9, k].reshape(3, 3)
        phi_b8 = sol.y[9, k]
        # the integrated frame is the Euler frame of Eq. (B1) with the curve's theta, psi and phi of (B8)
        assert_allclose(d, directors(_theta(s)[0], _psi(s)[0], phi_b8), atol=1e-9)
        # and its d3 is the tangent (the ODE transports d3 = t exactly because u x t = t')
        assert_allclose(d[2], tangent_from_angles(_theta(s)[0], _psi(s)[0]), atol=1e-9)
    # the geometric part is not negligible on this curve: phi differs from the material twist N
    N1 = 0.8 + 0.5 * np.sin(3.0) / 3.0
    assert abs(sol.y[9, -1] - N1) > 0.1


def test_planar_curve_has_no_geometric_twist():
    # for a curve in the (i, j) plane the accrued angle phi equals the material twist (Appendix B)
    th = np.linspace(-1.2, 1.2, 50)
    t = tangent_from_angles(th, 0.0)
    dt = np.stack([-np.sin(th), np.cos(th), np.zeros_like(th)]) * 0.7
    assert_allclose(twist_rate_geometric(t, dt), 0.0, atol=1e-15)
