"""A generic Gauss-Legendre collocation solver for two-point boundary-value problems.

Solves ``y' = f(x, y, p)`` on ``[a, b]`` with ``bc(y(a), y(b), p) = 0`` (``n`` states, ``k`` unknown
parameters, ``n + k`` boundary conditions), with the calling convention of
:func:`scipy.integrate.solve_bvp`.  The file reads in the order of the method:

1. Tableau: ``s``-stage Gauss-Legendre collocation (Ascher, Mattheij & Russell, *Numerical Solution
   of Boundary Value Problems for ODEs*, SIAM 1995, Sec. 5.4-5.6; the method of COLNEW).  On each mesh
   interval ``[x_i, x_i + h_i]`` the solution is a polynomial ``u`` of degree ``s`` with
   ``u(x_i) = y_i`` and ``u' = f(x, u, p)`` at the ``s`` Gauss points ``x_i + c_j h_i``.  Mesh values are
   superconvergent, O(h^(2s)); the polynomial between mesh points is O(h^(s+1)) (stage order ``s``).
2. Residual: stage equations ``Y_ij - y_i - h_i sum_l A_jl F_il = 0`` and continuity
   ``y_(i+1) - y_i - h_i sum_j b_j F_ij = 0`` with ``F_ij = f(x_i + c_j h_i, Y_ij, p)``.
3. Newton with condensation: the linearised stage equations are eliminated interval by interval
   (kernels in :mod:`._kernels`, vectorised over the intervals; states that do not enter f, such as quadratures, drop out of
   the dense per-interval solve, and so do kinematic states, no two of which are coupled, such as the
   rod's tangent with t' = ell w/eps: their stage corrections are explicit), leaving a block-bidiagonal system in the mesh corrections ``dy_i``
   and ``dp`` (drawn below).  With separated boundary conditions it is banded once ``dp`` is carried
   as a constant state (LAPACK gbsv, partial pivoting, O(N)); otherwise a sparse LU (SuperLU).  Both
   are stable for dichotomic, stiff problems, unlike compactification.  Steps are damped by an Armijo
   line search on the residual; a quadratic-convergence prediction saves the last iteration.
4. Error estimate: the problem is re-solved on the mesh with every interval halved (one Newton step
   from the coarse solution, usually); the difference of the two collocation polynomials at the fine
   Gauss points (in the controlled components) and of the parameters estimates the error of the
   coarse solution, hence bounds the error of the returned fine one (by a wide margin: about
   2^(s+1) asymptotically).
5. Mesh refinement equidistributing that estimate (the error per interval scales as h^(s+1)).

Condensed Newton system (``n`` columns per mesh node, ``k`` parameter columns at the right)::

      dy_0   dy_1   dy_2  ...  dy_N     dp
    [  Ba                       Bb      Bp  ]   boundary conditions     (n + k rows)
    [ -G_0    I                        -P_0 ]   continuity, interval 0  (n rows)
    [        -G_1    I                 -P_1 ]   continuity, interval 1
    [                 ...   ...         ... ]
    [               -G_(N-1)    I    -P_(N-1)]
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np
from scipy.linalg.lapack import dgbsv as _gbsv

from ..solution import Status
from ._kernels import band_system, condense, evaluate, recover, state_roles

__all__ = ["GaussLegendre", "CollocationResult", "CollocationPolynomial", "solve_collocation",
           "refine_mesh"]


# -- 1. the tableau ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class GaussLegendre:
    """The ``stages``-point Gauss-Legendre collocation tableau on [0, 1].

    Attributes (``s = stages``): ``c`` nodes, shape (s,); ``A`` shape (s, s) with
    ``A_jl = int_0^c_j L_l``; ``b`` weights, shape (s,); ``P`` shape (s, s), monomial coefficients of
    the Lagrange basis, ``L_l(t) = sum_m P[m, l] t^m``.
    """

    stages: int

    @property
    def order(self) -> int:
        """Order at mesh points (superconvergence), 2 s."""
        return 2 * self.stages

    @property
    def stage_order(self) -> int:
        """Order of the collocation polynomial between mesh points, s + 1."""
        return self.stages + 1

    @property
    def c(self) -> np.ndarray:
        return _tableau(self.stages)[0]

    @property
    def A(self) -> np.ndarray:
        return _tableau(self.stages)[1]

    @property
    def b(self) -> np.ndarray:
        return _tableau(self.stages)[2]

    @property
    def P(self) -> np.ndarray:
        return _tableau(self.stages)[3]


@lru_cache(maxsize=None)
def _tableau(s: int):
    x, _ = np.polynomial.legendre.leggauss(s)
    c = 0.5 * (x + 1.0)
    V = c[:, None] ** np.arange(s)[None, :]          # V[j, m] = c_j^m
    P = np.linalg.inv(V)                              # L_l(t) = sum_m P[m, l] t^m
    m = np.arange(s)
    A = (c[:, None] ** (m + 1) / (m + 1)) @ P         # A_jl = int_0^c_j L_l
    b = (1.0 / (m + 1)) @ P                           # b_l = int_0^1 L_l
    for arr in (c, A, b, P):
        arr.setflags(write=False)
    return c, A, b, P


# -- the interpolant -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class CollocationPolynomial:
    """The piecewise collocation polynomial: ``sol(x, nu)`` -> d^nu y/dx^nu, shape (n, m) (nu = 0, 1, 2).

    Attributes: ``x`` mesh, shape (N+1,); ``y`` mesh values, shape (n, N+1); ``F`` the derivatives at
    the Gauss points, shape (N, s, n); ``tableau``.  On interval i, with theta = (x - x_i)/h_i,
    ``u = y_i + h_i sum_l (int_0^theta L_l) F_il``, stored as monomial coefficients in theta
    (shape (s+1, n, N)) and evaluated by Horner's rule (:func:`._kernels.evaluate`).
    """

    x: np.ndarray
    y: np.ndarray
    F: np.ndarray
    tableau: GaussLegendre

    def __post_init__(self):
        h = np.diff(self.x)
        s = self.tableau.stages
        PF = (self.tableau.P @ self.F).transpose(1, 2, 0)                      # (s, n, N): sum_l P_ml F_il
        coef = np.empty((s + 1, self.y.shape[0], h.size))                        # (s+1, n, N)
        coef[0] = self.y[:, :-1]
        coef[1:] = h * PF / np.arange(1, s + 1)[:, None, None]
        object.__setattr__(self, "_coef", coef)
        object.__setattr__(self, "x", np.asarray(self.x, float))

    def __call__(self, x, nu: int = 0, components=slice(None)) -> np.ndarray:
        """d^nu y/dx^nu at ``x`` (shape (m,)) -> shape (n, m); ``components`` selects rows of y."""
        if nu not in (0, 1, 2):
            raise ValueError(f"nu must be 0, 1 or 2, got {nu}")
        x = np.atleast_1d(np.asarray(x, float)).ravel()
        rows = None if components == slice(None) else np.atleast_1d(np.arange(self.y.shape[0])[components])
        return evaluate(self._coef, self.x, x, nu, rows)


# -- the result ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CollocationResult:
    """Outcome of :func:`solve_collocation`.

    Attributes
    ----------
    status : :class:`~heavyrod.solution.Status` (SUCCESS, MAX_NODES, MAX_ITERATIONS, SINGULAR, NOT_FINITE).
    sol : the :class:`CollocationPolynomial` (on the finest mesh solved), ``sol(x, nu)``.
    x : that mesh, shape (N+1,); ``y``: the solution there, shape (n, N+1).
    p : the parameters, shape (k,) (empty if there are none).
    error_estimate : max over the mesh of the estimated error of the controlled components (scaled by
        1 + |y|), from the solve on the halved mesh; also covers ``p``.  ``inf`` when no estimate was
        obtained.
    iterations : Newton iterations in total (all meshes).
    refinements : number of meshes solved.
    note : what happened, human readable.
    """

    status: Status
    sol: CollocationPolynomial | None
    x: np.ndarray
    y: np.ndarray
    p: np.ndarray
    error_estimate: float
    iterations: int
    refinements: int
    note: str = ""

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS

    @property
    def message(self) -> str:
        return self.status.value + (f" ({self.note})" if self.note else "")

    @property
    def n_nodes(self) -> int:
        return int(self.x.size)


# -- 2. the collocation residual --------------------------------------------------------------------
@dataclass
class _Problem:
    """The user functions wrapped to the internal point-major layout (arrays of shape (m, n))."""

    fun: Callable
    bc: Callable
    fun_jac: Callable | None
    bc_jac: Callable | None
    n: int
    k: int

    def f(self, x, Y, p):
        """Y shape (m, n) -> f, shape (m, n)."""
        return np.asarray(self.fun(x, Y.T, p) if self.k else self.fun(x, Y.T), float).T

    def jac(self, x, Y, p, F):
        """df/dy shape (m, n, n), df/dp shape (m, n, k)."""
        if self.fun_jac is not None:
            out = self.fun_jac(x, Y.T, p) if self.k else self.fun_jac(x, Y.T)
            if self.k:
                dfy, dfp = out
                return np.moveaxis(np.asarray(dfy, float), -1, 0), np.moveaxis(np.asarray(dfp, float), -1, 0)
            return np.moveaxis(np.asarray(out, float), -1, 0), np.zeros((x.size, self.n, 0))
        return _fd_fun_jac(self, x, Y, p, F)

    def bcv(self, ya, yb, p):
        return np.asarray(self.bc(ya, yb, p) if self.k else self.bc(ya, yb), float)

    def bcj(self, ya, yb, p, r):
        if self.bc_jac is not None:
            out = self.bc_jac(ya, yb, p) if self.k else self.bc_jac(ya, yb)
            if self.k:
                return tuple(np.asarray(a, float) for a in out)
            return np.asarray(out[0], float), np.asarray(out[1], float), np.zeros((self.n, 0))
        return _fd_bc_jac(self, ya, yb, p, r)


def _fd_fun_jac(prob, x, Y, p, F):
    """Forward-difference Jacobians (fallback when no fun_jac is given)."""
    m, n = Y.shape
    dfy = np.empty((m, n, n))
    for a in range(n):
        step = 1.5e-8 * (1.0 + np.abs(Y[:, a]))
        Yp = Y.copy()
        Yp[:, a] += step
        dfy[:, :, a] = (prob.f(x, Yp, p) - F) / step[:, None]
    dfp = np.empty((m, n, prob.k))
    for a in range(prob.k):
        step = 1.5e-8 * (1.0 + abs(p[a]))
        pp = p.copy()
        pp[a] += step
        dfp[:, :, a] = (prob.f(x, Y, pp) - F) / step
    return dfy, dfp


def _fd_bc_jac(prob, ya, yb, p, r):
    n, k = prob.n, prob.k
    out = []
    for base, size in ((ya, n), (yb, n), (p, k)):
        J = np.empty((n + k, size))
        for a in range(size):
            step = 1.5e-8 * (1.0 + abs(base[a]))
            pert = base.copy()
            pert[a] += step
            args = [ya, yb, p]
            args[len(out)] = pert
            J[:, a] = (prob.bcv(*args) - r) / step
        out.append(J)
    return tuple(out)


@dataclass
class _State:
    """Discrete unknowns: mesh values ``y`` (N+1, n), stage values ``Y`` (N, s, n), parameters ``p`` (k,)."""

    y: np.ndarray
    Y: np.ndarray
    p: np.ndarray

    def axpy(self, lam, d: "_State") -> "_State":
        return _State(self.y + lam * d.y, self.Y + lam * d.Y, self.p + lam * d.p)

    def finite(self) -> bool:
        return bool(np.all(np.isfinite(self.y)) and np.all(np.isfinite(self.Y)) and np.all(np.isfinite(self.p)))


def _stage_points(x, tab):
    h = np.diff(x)
    return x[:-1, None] + tab.c[None, :] * h[:, None], h          # (N, s), (N,)


def _residual(prob, x, z: _State, tab):
    """Stage residuals G (N, s, n), continuity residuals H (N, n), BC residual (n+k,) and F (N, s, n)."""
    xs, h = _stage_points(x, tab)
    N, s = xs.shape
    F = prob.f(xs.ravel(), z.Y.reshape(N * s, prob.n), z.p).reshape(N, s, prob.n)
    G = z.Y - z.y[:-1, None, :] - h[:, None, None] * (tab.A @ F)          # sum_l A_jl F_il
    H = z.y[1:] - z.y[:-1] - h[:, None] * (tab.b @ F)                      # sum_j b_j F_ij
    B = prob.bcv(z.y[0], z.y[-1], z.p)
    return G, H, B, F


# -- 3. Newton's method with condensation -----------------------------------------------------------
@lru_cache(maxsize=64)
def _pattern(N: int, n: int, k: int):
    """Row and column indices of the condensed matrix (see the module docstring), in the data order of
    :func:`_assemble`."""
    nb = n + k
    rows, cols = [], []
    # BC rows: Ba (nb x n) at column block 0, Bb at block N, Bp at the parameter columns
    r = np.arange(nb)
    for c0, width in ((0, n), (N * n, n), ((N + 1) * n, k)):
        rr, cc = np.meshgrid(r, c0 + np.arange(width), indexing="ij")
        rows.append(rr.ravel())
        cols.append(cc.ravel())
    # continuity rows of interval i: -Gamma_i at block i, I at block i+1, -Phi_i at the parameters
    i = np.arange(N)[:, None, None]
    a = np.arange(n)[None, :, None]
    for block_col, width in ((i * n, n), ((i + 1) * n, n), (np.full_like(i, (N + 1) * n), k)):
        bb = np.arange(width)[None, None, :]
        rr = nb + i * n + a + 0 * bb
        cc = block_col + bb + 0 * a
        rows.append(rr.ravel())
        cols.append(cc.ravel())
    rows = np.concatenate(rows)
    cols = np.concatenate(cols)
    size = (N + 1) * n + k
    # CSC ordering, computed once: permutation of the data and the CSC index arrays
    order = np.lexsort((rows, cols))
    indptr = np.searchsorted(cols[order], np.arange(size + 1))
    return order, rows[order].astype(np.int32), indptr.astype(np.int32), size


def _solve_condensed(Ba, Bb, Bp, Gamma, Phi, rb, r):
    """Solve the condensed system (module docstring) for (dy shape (N+1, n), dp shape (k,)).

    ``Gamma`` (N, n, n), ``Phi`` (N, n, k), continuity right-hand sides ``r`` (N, n), boundary rows
    ``Ba dy_0 + Bb dy_N + Bp dp = rb``.  Separated boundary conditions (each row involves y(a) or y(b),
    not both) give a banded matrix once dp is carried along as a constant state
    (:func:`._kernels.band_system`): LAPACK gbsv, partial pivoting, O(N).  Otherwise a sparse LU
    (SuperLU) with partial pivoting.  Raises LinAlgError on a singular matrix.
    """
    left = ~np.any(Bb != 0.0, axis=1)
    right = ~left
    if np.any(Ba[right] != 0.0):
        return _solve_sparse(Ba, Bb, Bp, Gamma, Phi, rb, r)
    N, n, k = Phi.shape
    ab, rhs, lo, up = band_system(Gamma, Phi, np.concatenate([Ba[left], Bp[left]], axis=1),
                                  np.concatenate([Bb[right], Bp[right]], axis=1), r, rb[left], rb[right])
    _, _, zsol, info = _gbsv(lo, up, ab.T, rhs[:, None], overwrite_ab=1, overwrite_b=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"gbsv: {'singular matrix' if info > 0 else 'illegal argument'} ({info})")
    zsol = zsol.reshape(N + 1, n + k)
    return zsol[:, :n], zsol[0, n:]


def _solve_sparse(Ba, Bb, Bp, Gamma, Phi, rb, r):
    import scipy.sparse as sp  # here: only non-separated boundary conditions need SuperLU
    import scipy.sparse.linalg as spla

    N, n, k = Phi.shape
    data = np.concatenate([Ba.ravel(), Bb.ravel(), Bp.ravel(), (-Gamma).ravel(),
                           np.broadcast_to(np.eye(n), (N, n, n)).ravel(), (-Phi).ravel()])
    order, indices, indptr, size = _pattern(N, n, k)
    S = sp.csc_matrix((data[order], indices, indptr), shape=(size, size))
    sol = spla.splu(S).solve(np.concatenate([rb, r.ravel()]))
    return sol[:(N + 1) * n].reshape(N + 1, n), sol[(N + 1) * n:]


def _newton_correction(prob, x, z: _State, tab, G, H, B, F) -> _State:
    """The Newton correction dz solving J(z) dz = -(G, H, B), by condensation (module docstring).

    The structure of df/dy at this iterate splits the states in three (:func:`_state_roles`):
    quadratures (all-zero columns, e.g. R' = t), eliminated after the mesh corrections are known;
    kinematic states (dynamic, with no two of them coupled, e.g. t' = ell w/eps), whose stage
    corrections are explicit in those of the others; and the rest, the only unknowns of the dense
    per-interval solve: (s nS)^3 instead of (s n)^3 work.  The step is the exact Newton step in every
    case.  Raises LinAlgError/RuntimeError on a singular matrix.
    """
    xs, h = _stage_points(x, tab)
    N, s = xs.shape
    n, k = prob.n, prob.k
    Jy, Jp = prob.jac(xs.ravel(), z.Y.reshape(N * s, n), z.p, F.reshape(N * s, n))
    # views (no copy): the kernels gather the blocks they need, which is faster from the state-major
    # layout of fun_jac than from a point-major copy
    Jy, Jp = Jy.reshape(N, s, n, n), Jp.reshape(N, s, n, k)
    D, Q, kinematic = _state_roles(Jy)
    P = np.concatenate([D[kinematic == 0], D[kinematic == 1]])     # the coupled states, then the kinematic ones
    Gamma, Phi, Kg, W = condense(Jy, Jp, G, h, tab.A, tab.b, P, int(kinematic.sum()))
    Ba, Bb, Bp = prob.bcj(z.y[0], z.y[-1], z.p, B)
    dy, dp = _solve_condensed(Ba, Bb, Bp, Gamma, Phi, -B, -H - Kg)
    dY = recover(W, Jy, Jp, G, h, tab.A, P, Q, dy, dp)
    return _State(dy, dY, dp)


def _state_roles(Jy) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(D, Q, kinematic) from df/dy, shape (N, s, n, n), at the current iterate: the dynamic states D
    (a non-zero column: they enter f), the quadrature states Q (the others), and per state of D, 1 if
    it is kinematic, else 0 (:func:`._kernels.state_roles`: chosen greedily in the order of D such that
    df_a/dy_b = 0 for every pair (a, b) of them, a = b included; their stage corrections are then
    explicit)."""
    return state_roles(Jy)


def _norm(d: _State, z: _State) -> float:
    """Max norm of a correction, scaled by 1 + |z| componentwise (the convergence test)."""
    return max(float(np.max(np.abs(d.y) / (1.0 + np.abs(z.y)), initial=0.0)),
               float(np.max(np.abs(d.Y) / (1.0 + np.abs(z.Y)), initial=0.0)),
               float(np.max(np.abs(d.p) / (1.0 + np.abs(z.p)), initial=0.0)))


@dataclass(frozen=True)
class _NewtonOutcome:
    status: Status
    z: _State
    F: np.ndarray | None
    iterations: int
    omega: float | None = None


def _cost(G, H, B) -> float:
    """Sum of squares of the collocation residual (the merit function of the line search)."""
    return float(np.sum(G * G) + np.sum(H * H) + np.sum(B * B))


def _newton(prob, x, z: _State, tab, tol: float, max_iterations: int, omega: float | None = None,
            armijo: float = 0.2, backtrack: float = 0.5, n_trials: int = 6, safety: float = 4.0):
    """Newton's method with an Armijo line search on the residual (as in solve_bvp; Kierzenka &
    Shampine 2001, Sec. 4): a step ``lambda`` is accepted when the sum of squares drops by the factor
    1 - 2 armijo lambda; after ``n_trials`` halvings the smallest step is taken.

    Converged when the scaled max-norm ``nu`` of the correction is below ``tol`` (or stagnates below
    100 tol: round-off), or when after a full step the quadratic prediction ``safety omega nu^2`` of the
    next one is; ``omega`` (the observed
    ratio nu_(k+1)/nu_k^2, or the caller's estimate from a previous mesh) is returned for reuse.
    """
    with np.errstate(all="ignore"):
        G, H, B, F = _residual(prob, x, z, tab)
    if not (np.all(np.isfinite(F)) and z.finite()):
        return _NewtonOutcome(Status.NOT_FINITE, z, None, 0)
    cost = _cost(G, H, B)
    nu_prev = None
    for it in range(1, max_iterations + 1):
        try:
            with np.errstate(all="ignore"):
                dz = _newton_correction(prob, x, z, tab, G, H, B, F)
        except (RuntimeError, np.linalg.LinAlgError):
            return _NewtonOutcome(Status.SINGULAR, z, F, it)
        if not dz.finite():
            return _NewtonOutcome(Status.SINGULAR, z, F, it)
        nu = _norm(dz, z)
        if nu_prev is not None and nu_prev > 0.0:
            omega = max(nu / nu_prev**2, 1.0)
        # converged, or stagnating at the round-off level (within 100 tol, no longer halving)
        converged = nu <= tol or (nu_prev is not None and nu <= 100.0 * tol and nu > 0.5 * nu_prev)
        lam = 1.0
        for trial_no in range(n_trials + 1):
            trial = z.axpy(lam, dz)
            with np.errstate(all="ignore"):
                Gt, Ht, Bt, Ft = _residual(prob, x, trial, tab)
            ok = bool(np.all(np.isfinite(Ft)) and trial.finite())
            cost_t = _cost(Gt, Ht, Bt) if ok else np.inf
            if converged or cost_t <= (1.0 - 2.0 * armijo * lam) * cost or (ok and trial_no == n_trials):
                break
            lam *= backtrack
        if not ok:
            return _NewtonOutcome(Status.NOT_FINITE, z, F, it)
        z, G, H, B, F, cost = trial, Gt, Ht, Bt, Ft, cost_t
        predicted = lam == 1.0 and omega is not None and safety * omega * nu**2 <= tol
        if converged or predicted:
            return _NewtonOutcome(Status.SUCCESS, z, F, it, omega)
        nu_prev = nu if lam == 1.0 else None
    return _NewtonOutcome(Status.MAX_ITERATIONS, z, F, max_iterations, omega)


# -- 4. error estimate ----------------------------------------------------------------------------
def _halve(x):
    mid = 0.5 * (x[:-1] + x[1:])
    out = np.empty(2 * x.size - 1)
    out[0::2] = x
    out[1::2] = mid
    return out


def _state_from_function(guess, x, tab, n) -> tuple[np.ndarray, np.ndarray]:
    """Mesh values (N+1, n) and stage values (N, s, n) of a callable ``guess(x) -> (n, m)`` (one call
    at the mesh and stage points together)."""
    xs, _ = _stage_points(x, tab)
    values = np.asarray(guess(np.concatenate([x, xs.ravel()])), float).T
    return values[:x.size], values[x.size:].reshape(xs.shape[0], xs.shape[1], n)


def _interval_errors(coarse_at_fine_stages, z_fine: _State, components):
    """Estimated error of the coarse solution per coarse interval, shape (N,): max over the fine Gauss
    points in it (two fine intervals per coarse one) and over ``components`` of
    |u_coarse - u_fine| / (1 + |u_fine|); ``coarse_at_fine_stages`` (N_fine, s, n) is the coarse
    polynomial at the fine Gauss points (the start of the fine Newton iteration)."""
    Y = z_fine.Y[:, :, components]
    u_c = coarse_at_fine_stages[:, :, components]
    e = np.max(np.abs(u_c - Y) / (1.0 + np.abs(Y)), axis=(1, 2))                # per fine interval
    return np.maximum(e[0::2], e[1::2])


# -- 5. mesh refinement ---------------------------------------------------------------------------
def refine_mesh(x, err, tol, order, safety: float = 0.2, max_split: int = 8):
    """Split each interval so that its error ``err_i`` (scaling as h^order) falls below ``safety*tol``:
    interval i becomes ``ceil((err_i / (safety tol))^(1/order))`` equal parts (at most ``max_split``).
    Pairs of neighbouring intervals with errors far below the target are merged (equidistribution both
    ways).  Returns the new mesh, shape (N'+1,)."""
    ratio = np.maximum(err, 1e-300) / (safety * tol)
    parts = np.clip(np.ceil(ratio ** (1.0 / order)), 1, max_split).astype(int)
    # merge two neighbours when doubling both would still be 50x under the target
    merge = np.zeros(x.size, bool)
    small = ratio * 2.0**order < 0.02
    pair = small[:-1] & small[1:] & (parts[:-1] == 1) & (parts[1:] == 1)
    i = 0
    while i < pair.size:
        if pair[i]:
            merge[i + 1] = True
            i += 2
        else:
            i += 1
    pieces = [x[:1]]
    for j in range(x.size - 1):
        a, b = x[j], x[j + 1]
        pieces.append(a + (b - a) * np.arange(1, parts[j] + 1) / parts[j])
    new = np.concatenate(pieces)
    # drop merged interior nodes (node j+1 is shared by intervals j and j+1)
    keep = np.ones(new.size, bool)
    node_index = np.concatenate([[0], np.cumsum(parts)])
    keep[node_index[merge]] = False
    return new[keep]


# -- the public entry point -----------------------------------------------------------------------
def solve_collocation(fun, bc, x, y, p=None, *, fun_jac=None, bc_jac=None, tol: float = 1e-8,
                      max_nodes: int = 20000, stages: int = 6, max_iterations: int = 30,
                      max_refinements: int = 12, newton_tol: float | None = None,
                      error_components=slice(None)) -> CollocationResult:
    """Solve a two-point BVP by Gauss-Legendre collocation with error control (see the module docstring).

    Parameters
    ----------
    fun : ``fun(x, y, p) -> f`` (or ``fun(x, y)`` when ``p`` is None); ``x`` shape (m,), ``y`` shape
        (n, m), ``f`` shape (n, m).
    bc : ``bc(ya, yb, p) -> r``, shape (n + k,).
    x : initial mesh, shape (m,), strictly increasing, m >= 2.
    y : initial guess: values at ``x``, shape (n, m) (interpolated linearly to the Gauss points), or a
        callable ``y(x) -> (n, len(x))`` evaluated at mesh and Gauss points.
    p : initial parameters, shape (k,), or None.
    fun_jac : ``fun_jac(x, y, p) -> (df_dy (n, n, m), df_dp (n, k, m))`` (just df_dy when p is None);
        forward differences if None.
    bc_jac : ``bc_jac(ya, yb, p) -> (dbc_dya (n+k, n), dbc_dyb (n+k, n), dbc_dp (n+k, k))``.
    tol : target for the estimated error, scaled componentwise by 1 + |y| (and 1 + |p|).
    max_nodes : budget of mesh nodes; exceeded -> Status.MAX_NODES.
    stages : Gauss points per interval (order 2 stages at mesh points, stages + 1 in between).
    max_iterations : Newton iterations per mesh.
    max_refinements : number of mesh adaptations before giving up (Status.MAX_NODES).
    error_components : the components of y (index, slice or index array) whose error is estimated and
        controlled (default all); the parameters always are.
    newton_tol : Newton on the halved mesh (whose solution is returned) stops when the scaled correction
        is below this (default tol / 100).  On the coarse mesh tol / 10 suffices: its Newton error only
        enlarges the error estimate, which compares it with the halved-mesh solution.
    """
    x = np.asarray(x, float)
    if x.ndim != 1 or x.size < 2 or not np.all(np.diff(x) > 0):
        raise ValueError(f"x must be a strictly increasing 1-D array with >= 2 points, got shape {x.shape}")
    p = np.zeros(0) if p is None else np.atleast_1d(np.asarray(p, float))
    k = p.size
    tab = GaussLegendre(stages)
    if callable(y):
        guess = y
        n = np.asarray(guess(x[:1]), float).shape[0]
    else:
        y_arr = np.asarray(y, float)
        if y_arr.ndim != 2 or y_arr.shape[1] != x.size:
            raise ValueError(f"y must have shape (n, {x.size}), got {y_arr.shape}")
        n = y_arr.shape[0]

        def guess(xx, _x=x, _y=y_arr):
            return np.array([np.interp(xx, _x, row) for row in _y])

    prob = _Problem(fun, bc, fun_jac, bc_jac, n, k)
    r0 = prob.bcv(np.asarray(guess(x[:1]), float)[:, 0], np.asarray(guess(x[-1:]), float)[:, 0], p)
    if r0.shape != (n + k,):
        raise ValueError(f"bc must return shape ({n + k},) = (n + k,), got {r0.shape}")
    newton_tol = 1e-2 * tol if newton_tol is None else newton_tol

    iterations = 0
    best = None
    for refinement in range(1, max_refinements + 1):
        if 2 * x.size - 1 > max_nodes:
            return _failure(Status.MAX_NODES, best, x, n, p, iterations, refinement - 1,
                            f"the next mesh needs {2 * x.size - 1} nodes > max_nodes = {max_nodes}")
        yv, Yv = _state_from_function(guess, x, tab, n)
        out = _newton(prob, x, _State(yv, Yv, p), tab, max(newton_tol, 0.1 * tol), max_iterations)
        iterations += out.iterations
        if out.status is not Status.SUCCESS:
            return _failure(out.status, best or _last(out, x, tab), x, n, p, iterations, refinement,
                            f"Newton failed on a mesh of {x.size} nodes")
        coarse = CollocationPolynomial(x, out.z.y.T, out.F, tab)
        x2 = _halve(x)
        y2, Y2 = _state_from_function(coarse, x2, tab, n)
        out2 = _newton(prob, x2, _State(y2, Y2, out.z.p), tab, newton_tol, max_iterations, out.omega)
        iterations += out2.iterations
        if out2.status is not Status.SUCCESS:
            return _failure(out2.status, best, x, n, p, iterations, refinement,
                            f"Newton failed on the halved mesh of {x2.size} nodes")
        fine = CollocationPolynomial(x2, out2.z.y.T, out2.F, tab)
        err = _interval_errors(Y2, out2.z, error_components)
        err_p = float(np.max(np.abs(out.z.p - out2.z.p) / (1.0 + np.abs(out2.z.p)), initial=0.0))
        estimate = max(float(err.max()), err_p)
        best = CollocationResult(Status.SUCCESS, fine, x2, out2.z.y.T, out2.z.p, estimate, iterations,
                                 refinement)
        if estimate <= tol:
            return best
        # parameters too inaccurate although every interval meets tol: tighten the interval target
        target = tol if err.max() > tol else tol * float(err.max()) / err_p
        x = refine_mesh(x, err, target, tab.stage_order)
        guess = fine
        p = out2.z.p
    return dataclasses.replace(best, status=Status.MAX_NODES,
                               note=f"error estimate {best.error_estimate:.3g} > tol after "
                                    f"{max_refinements} meshes")


def _last(out: _NewtonOutcome, x, tab) -> CollocationResult | None:
    """The last (unconverged) Newton iterate as a result, when it is finite."""
    if out.F is None or not (out.z.finite() and np.all(np.isfinite(out.F))):
        return None
    return CollocationResult(out.status, CollocationPolynomial(x, out.z.y.T, out.F, tab), x, out.z.y.T,
                             out.z.p, float("inf"), out.iterations, 1)


def _failure(status, best, x, n, p, iterations, refinements, note):
    if best is not None:
        return dataclasses.replace(best, status=status, iterations=iterations, refinements=refinements,
                                   note=note)
    return CollocationResult(status, None, x, np.full((n, x.size), np.nan), p, float("inf"), iterations,
                             refinements, note)
