"""The kernels of the collocation solver, in the order of a Newton step: the roles of the states
(:func:`state_roles`), the per-interval condensation (:func:`condense`), the banded system of the mesh
corrections (:func:`band_system`), the recovery of the stage corrections (:func:`recover`); and the
evaluation of the collocation polynomial (:func:`evaluate`).

Each kernel works on the whole stack of mesh intervals at once: batched matrix products (one C loop
over the intervals, no Python loop), one batched LU solve (``numpy.linalg.solve``, LAPACK getrf/getrs
per interval), index arrays computed once per shape for the band fill.  Index conventions are those of
:func:`heavyrod.numeric.collocation._newton_correction`: the dynamic states (those that enter f) are
split into the *kinematic* ones K (no entry of df/dy couples two of them, ``J[K, K] = 0``: for the rod
t, with t' = ell w/eps) and the rest S, and are handled in the order ``P = (S, K)``; the stage
corrections of interval i are ordered (stage j, position in P).
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = ["condense", "recover", "band_system", "evaluate", "state_roles"]


def state_roles(Jy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The roles of the states from the structure of df/dy, ``Jy`` shape (N, s, n, n) -> (D, Q,
    kinematic): the dynamic states D (df/dy_b != 0 somewhere: y_b enters f), the quadrature states Q
    (the others), and per state of D 1 if it is kinematic, else 0, chosen greedily in the order of D
    such that df_a/dy_b = 0 for every pair (a, b) of kinematic states, a = b included."""
    nonzero = np.any(Jy != 0.0, axis=(0, 1))
    dynamic = nonzero.any(axis=0)
    D, Q = np.flatnonzero(dynamic), np.flatnonzero(~dynamic)
    pattern = nonzero.tolist()              # n x n booleans: the greedy choice below is plain Python
    chosen: list[int] = []
    for a in D.tolist():
        if not (pattern[a][a] or any(pattern[a][e] or pattern[e][a] for e in chosen)):
            chosen.append(a)
    return D, Q, np.array([int(a in chosen) for a in D.tolist()], np.int64)


def condense(Jy, Jp, G, h, A, b, P, nK: int):
    """Eliminate the dynamic stage corrections interval by interval.

    ``Jy`` (N, s, n, n) and ``Jp`` (N, s, n, k): df/dy, df/dp at the Gauss points; ``G`` (N, s, n)
    stage residuals; ``h`` (N,); ``A`` (s, s), ``b`` (s,) the tableau; ``P`` (nD,) the dynamic states,
    the nS coupled ones S first, then the ``nK`` kinematic ones K.

    The linearised stage equations of the dynamic states read, per interval (``x`` = (dy_i[P], dp)),
    ``dY_j = dy_i + h sum_l A_jl (J_l dY_l + P_l dp) - G_j``.  Those of the kinematic states give
    dY[K] explicitly in terms of dY[S] (J[K, K] = 0): ``dY[K] = E_K + (hA x I) J_KS dY[S]``, with
    ``E_K`` their right-hand side.  Substituted into the others they leave the dense system
    ``M dY[S] = rhs`` of size s nS (18 instead of 36 for the rod), with ``M = I - (hA x I) (J_SS +
    J_SK (hA x I) J_KS)`` (J block-diagonal over the stages) and ``rhs = E_S + (hA x I) J_SK E_K``.
    The result is ``W`` (N, s, nD, nD + k + 1), rows (stage, position in P), columns (dy_i[P], dp,
    residual): dY[P] = W_E dy_i[P] + W_P dp - W_G; with ``K = h [b_j J_j[:, P]]``, ``Gamma`` (N, n, n)
    = I + K W_E, ``Phi`` (N, n, k) = K W_P + h sum_j b_j P_j and ``Kg`` (N, n) = K W_G.
    """
    N, s, n = G.shape
    k = Jp.shape[3]
    nD = P.size
    nS = nD - nK
    mS = s * nS
    ncol = nD + k + 1
    hA = h[:, None, None] * A                                    # (N, s, s): h_i A_jl
    Jn = Jy[..., P]                                              # (N, s, n, nD): the columns of P
    J = Jn[:, :, P]                                              # (N, s, nD, nD): rows and columns in P order
    J_SK, J_KS = J[:, :, :nS, nS:], J[:, :, nS:, :nS]
    # Inner[i, (l, a), (m, b)] = delta_lm J_l[a, b] + hA[l, m] (J_l[S, K] J_m[K, S])[a, b] (a, b in S),
    # the second term one product per interval; then M = I - (hA x I) Inner
    Inner = (J_SK.reshape(N, mS, nK) @ J_KS.transpose(0, 2, 1, 3).reshape(N, nK, mS)).reshape(N, s, nS, s, nS)
    Inner *= hA[:, :, None, :, None]
    stage = np.arange(s)
    Inner[:, stage, :, stage, :] += J[:, :, :nS, :nS].transpose(1, 0, 2, 3)
    M = hA @ Inner.reshape(N, s, nS * mS)
    np.negative(M, out=M)
    M = M.reshape(N, mS, mS)
    M.reshape(N, mS * mS)[:, ::mS + 1] += 1.0
    # right-hand sides, columns (dy_i[P], dp, residual): E_K of the kinematic rows, then
    # rhs = E_S + (hA x I) (J_SK E_K + P_S)
    E_K = np.zeros((N, s, nK, ncol))
    E_K[:, :, np.arange(nK), nS + np.arange(nK)] = 1.0
    E_K[..., nD:nD + k] = (hA @ Jp[:, :, P[nS:]].reshape(N, s, nK * k)).reshape(N, s, nK, k)
    E_K[..., -1] = G[:, :, P[nS:]]
    rhs = J_SK @ E_K
    rhs[..., nD:nD + k] += Jp[:, :, P[:nS]]
    rhs = (hA @ rhs.reshape(N, s, nS * ncol)).reshape(N, s, nS, ncol)
    rhs[:, :, np.arange(nS), np.arange(nS)] += 1.0
    rhs[..., -1] += G[:, :, P[:nS]]
    W = np.empty((N, s, nD, ncol))
    W[:, :, :nS] = np.linalg.solve(M, rhs.reshape(N, mS, ncol)).reshape(N, s, nS, ncol)
    W_K = W[:, :, nS:]
    W_K[...] = (hA @ (J_KS @ W[:, :, :nS]).reshape(N, s, nK * ncol)).reshape(N, s, nK, ncol)
    W_K += E_K
    KW = (b @ (Jn @ W).reshape(N, s, n * ncol)).reshape(N, n, ncol)
    KW *= h[:, None, None]
    Gamma = np.zeros((N, n, n))
    Gamma[:, :, P] = KW[:, :, :nD]
    Gamma.reshape(N, n * n)[:, ::n + 1] += 1.0
    Phi = KW[:, :, nD:nD + k] + h[:, None, None] * (b @ Jp.reshape(N, s, n * k)).reshape(N, n, k)
    return Gamma, Phi, KW[:, :, -1], W


def recover(W, Jy, Jp, G, h, A, P, Q, dy, dp):
    """Stage corrections dY (N, s, n) from the mesh corrections ``dy`` (N+1, n) and ``dp`` (k,):
    dynamic rows ``dY[P] = W_E dy_i[P] + W_P dp - W_G``, then the quadrature rows
    ``dY_j[Q] = dy_i[Q] + h sum_l A_jl (J_l[Q, P] dY_l[P] + P_l[Q] dp) - G_j[Q]``."""
    N, s, n = G.shape
    nD, k = P.size, dp.size
    x = np.empty((N, nD + k + 1))                                # per interval (dy_i[P], dp, -1)
    x[:, :nD] = dy[:-1, P]
    x[:, nD:nD + k] = dp
    x[:, -1] = -1.0
    dY_P = (W.reshape(N, s * nD, nD + k + 1) @ x[:, :, None]).reshape(N, s, nD)
    dY = np.empty((N, s, n))
    dY[:, :, P] = dY_P
    if Q.size:
        rate = (Jy[:, :, Q[:, None], P] @ dY_P[..., None])[..., 0] + Jp[:, :, Q] @ dp       # (N, s, nQ)
        dY[:, :, Q] = dy[:-1, None, Q] - G[:, :, Q] + h[:, None, None] * (A @ rate)
    return dY


def band_system(Gamma, Phi, left, right, r, rb_left, rb_right):
    """The condensed system of the mesh corrections in LAPACK band storage, for separated boundary
    conditions.  The unknowns are ``z_i = (dy_i, dp)`` (m = n + k per node, dp carried as a constant
    state); the rows are the ``n_a`` start conditions ``left @ z_0`` (left (n_a, m)), per interval
    ``z_(i+1) - [[Gamma_i, Phi_i], [0, I]] z_i`` (m rows), then the end conditions ``right @ z_N``
    (right (m - n_a, m)).  ``Gamma`` (N, n, n), ``Phi`` (N, n, k), continuity right-hand sides ``r``
    (N, n), ``rb_left`` (n_a,), ``rb_right`` (m - n_a,).

    Returns (``ab`` shape (size, 2 lo + up + 1), the transpose of the gbsv storage, in which entry
    (row, col) of the matrix sits at ``ab[col, lo + up + row - col]``; rhs (size,); lo; up), size =
    m (N + 1).
    """
    N, n, k = Phi.shape
    layout = _band_layout(N, n, k, left.shape[0])
    ab = np.zeros(layout.size * layout.width)
    ab[layout.constant_at] = layout.constant
    ab[layout.entries_at] = np.concatenate([left.ravel(), -Gamma.ravel(), -Phi.ravel(), right.ravel()])
    rhs = np.zeros(layout.size)
    rhs[layout.rhs_at] = np.concatenate([rb_left, r.ravel(), rb_right])
    return ab.reshape(layout.size, layout.width), rhs, layout.lo, layout.up


class _BandLayout:
    """Where :func:`band_system` puts each entry (flat indices into ``ab``), for one shape."""

    def __init__(self, N: int, n: int, k: int, n_a: int):
        m = n + k
        self.lo = n_a + m - 1                 # continuity: row - col in [n_a - m, n_a + m - 1]
        self.up = max(m - 1, m - n_a)         # boundary rows: in [-(m - 1), m - 1]
        self.size = m * (N + 1)
        self.width = 2 * self.lo + self.up + 1
        i = np.arange(N)[:, None, None]       # interval; its rows start at n_a + m i, its columns at m i
        r0, c0 = n_a + m * i, m * i
        a = np.arange(n)[None, :, None]
        at = lambda row, col: (col * self.width + self.lo + self.up + row - col).ravel()   # noqa: E731
        start = at(np.arange(n_a)[:, None], np.arange(m)[None, :])
        gamma = at(r0 + a, c0 + np.arange(n)[None, None, :])
        phi = at(r0 + a, c0 + n + np.arange(k)[None, None, :])
        end = at(n_a + m * N + np.arange(m - n_a)[:, None], m * N + np.arange(m)[None, :])
        self.entries_at = np.concatenate([start, gamma, phi, end])
        q, c = np.arange(k)[None, :, None], np.arange(m)[None, None, :]
        # the constant entries: -1 on dp_(i) in the parameter rows, +1 on z_(i+1)
        minus, plus = at(r0[:, :, :1] + n + q, c0[:, :, :1] + n + q), at(r0[:, :, :1] + c, c0[:, :, :1] + m + c)
        self.constant_at = np.concatenate([minus, plus])
        self.constant = np.concatenate([np.full(minus.size, -1.0), np.ones(plus.size)])
        self.rhs_at = np.concatenate([np.arange(n_a), (r0 + a)[:, :, 0].ravel(), n_a + m * N + np.arange(m - n_a)])


@lru_cache(maxsize=64)
def _band_layout(N: int, n: int, k: int, n_a: int) -> _BandLayout:
    return _BandLayout(N, n, k, n_a)


def evaluate(coef, mesh, x, nu: int, rows=None):
    """d^nu/dx^nu of the piecewise polynomial with monomial coefficients ``coef`` (s+1, n, N) in
    theta = (x - x_i)/h_i on the intervals of ``mesh`` (N+1,), at ``x`` (m,) (clamped to the first and
    last interval outside), for the components ``rows`` (all if None) -> shape (rows, m).  Horner's
    rule, vectorised over the points."""
    degree = coef.shape[0] - 1
    i = np.searchsorted(mesh, x, side="right") - 1
    np.clip(i, 0, mesh.size - 2, out=i)
    left = mesh[i]
    h = mesh[i + 1] - left
    theta = (x - left) / h
    c = np.take(coef if rows is None else coef[:, rows], i, axis=2)         # (s+1, rows, m)
    if nu == 0:
        val = c[degree].copy()
        for kk in range(degree - 1, -1, -1):
            val *= theta
            val += c[kk]
        return val
    factor = _falling_factorials(degree, nu)
    val = factor[degree] * c[degree]
    for kk in range(degree - 1, nu - 1, -1):
        val *= theta
        val += factor[kk] * c[kk]
    val /= h**nu
    return val


@lru_cache(maxsize=None)
def _falling_factorials(degree: int, nu: int) -> np.ndarray:
    """k!/(k - nu)! for k = 0..degree (0 for k < nu): the factors of the nu-th derivative of theta^k."""
    f = np.zeros(degree + 1)
    for kk in range(nu, degree + 1):
        f[kk] = np.prod(np.arange(kk - nu + 1, kk + 1, dtype=float))
    f.setflags(write=False)
    return f
