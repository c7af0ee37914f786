"""The quadratic eigenproblem of a railstab model and the refinement of one root.

The equations of motion ``M q'' + C(V) q' + K q = 0`` give the quadratic
eigenproblem ``Q(s) v = (s² M + s C(V) + K) v = 0``.  Its linearisation

    [[I, 0], [0, M]] x' = [[0, I], [-K, -C]] x,    x = [q, q']

is never formed densely: a shift-invert step ``(A - σB)⁻¹ B`` needs only one
LU of the n×n matrix ``Q(σ)`` (:meth:`QuadraticPencil.factor`), and the
matrices of a trainset are banded after reordering, so a sparse LU costs
O(n).  Both critical-speed searches use this module: the dense one
(:mod:`railstab.dense_search`) refines its critical root with
:func:`refine_root` on the dense pencil, the sparse one
(:mod:`railstab.sparse_search`) every root it assesses on the sparse pencil.

**Ill-conditioning of long consists.**  A trainset is a chain of identical
cars; its hunting roots are those of a non-normal, Toeplitz-like operator,
and their condition numbers grow exponentially with the number of cars
(about 10², 10³, 10⁷, 10¹³ for 10, 20, 50, 100 cars at 312 km/h).  In plain
coordinates, double precision then puts those roots wrong by more than
their distance to the axis (100 cars: ~0.1 1/s, i.e. several km/h of
critical speed).  The cure is a diagonal similarity with exponential
weights along the train, ``q̃ = D q``, ``D = diag(exp(γ x))`` with ``x`` the
longitudinal position of each coordinate (:meth:`QuadraticPencil.weighted`):
the eigenvalues are unchanged, and with γ chosen for the root
(:func:`optimal_weight`) its condition number drops to ~10² at any length
(:func:`refine_reliably`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.optimize import minimize_scalar

from .models import LateralModel

__all__ = [
    "QuadraticPencil",
    "Root",
    "refine_root",
    "optimal_weight",
    "refine_reliably",
    "RELIABLE_ERROR",
]

#: A root whose estimated error (condition number × backward error) exceeds
#: this (1/s) is not trusted: at 0.1 km/h tolerance the critical root moves
#: by ~1e-4 1/s, so its sign must be known far better than that.
RELIABLE_ERROR = 1e-6
_EPS = np.finfo(float).eps


class _Factor:
    """LU of ``Q(μ)``, solving with it and with its conjugate transpose."""

    def __init__(self, Q: Any, sparse: bool) -> None:
        self.sparse = sparse
        if sparse:
            # Q(s) has a symmetric pattern: SuperLU's symmetric mode on the
            # minimum-degree order of Q + Qᵀ, still with partial pivoting
            # (threshold 1), fills less and solves about 3 times faster than
            # its default COLAMD (200 cars: 0.042 against 0.117 ms a solve)
            self._lu = spla.splu(sp.csc_matrix(Q), permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
            diag = self._lu.U.diagonal()
        else:
            with warnings.catch_warnings():
                # an exactly singular Q(μ) is reported below, and nudged by the caller
                warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
                self._lu = scipy.linalg.lu_factor(Q, check_finite=False)
            diag = np.diag(self._lu[0])
        if not np.all(np.isfinite(diag)) or np.min(np.abs(diag)) == 0.0:
            raise np.linalg.LinAlgError("singular")

    def solve(self, b: np.ndarray) -> np.ndarray:
        if self.sparse:
            return self._lu.solve(b)
        return scipy.linalg.lu_solve(self._lu, b, check_finite=False)

    def solve_h(self, b: np.ndarray) -> np.ndarray:
        if self.sparse:
            return self._lu.solve(b, trans="H")
        return scipy.linalg.lu_solve(self._lu, b, trans=2, check_finite=False)


@dataclass(frozen=True, eq=False)
class QuadraticPencil:
    """``Q(s) = s² M + s (C_s + C_cr/V + V G) + K`` in the weighted coordinates
    ``q̃ = diag(exp(γ x)) q`` (``gamma = 0``: the model's own coordinates).

    The parts are either all ``scipy.sparse`` arrays or all dense arrays.
    A weighted pencil keeps the plain one it was made from (``base``), which
    caches every weighted basis made from it.
    """

    M: Any
    C_s: Any
    C_cr: Any
    G: Any
    K: Any
    positions: np.ndarray
    sparse: bool
    gamma: float = 0.0
    #: the plain-coordinates pencil (γ = 0) a weighted one was made from; None for that one itself
    base: QuadraticPencil | None = field(default=None, compare=False, repr=False)
    _weighted: dict = field(default_factory=dict, compare=False, repr=False)

    @classmethod
    def from_model(cls, model: Any, sparse: bool) -> QuadraticPencil:
        """The pencil of a railstab model.

        Sparse parts come from ``model.sparse_parts()`` (linear-time assembly)
        unless the model overrides ``parts`` (e.g. renumbered coordinates),
        in which case the dense parts are converted so the two never differ.
        """
        try:
            x = np.asarray(model.dof_positions, dtype=float)
        except NotImplementedError:
            x = np.zeros(model.n_dof)
        x = x - 0.5 * (x.max() + x.min()) if x.size else x  # centred: weights within e^{±γL/2}
        if sparse and type(model).parts is LateralModel.parts:
            p = model.sparse_parts()
            parts = {k: sp.csr_matrix(v) for k, v in p.items()}
        elif sparse:
            parts = {k: sp.csr_matrix(getattr(model.parts, k)) for k in ("M", "C_s", "C_cr", "G", "K_s", "K_cr", "K_g")}
        else:
            parts = {k: np.asarray(getattr(model.parts, k)) for k in ("M", "C_s", "C_cr", "G", "K_s", "K_cr", "K_g")}
        K = parts["K_s"] + parts["K_cr"] + parts["K_g"]
        if sparse:
            M, C_s, C_cr, G, K = _on_one_pattern([parts["M"], parts["C_s"], parts["C_cr"], parts["G"], K])
            return cls(M, C_s, C_cr, G, K, x, sparse)
        return cls(parts["M"], parts["C_s"], parts["C_cr"], parts["G"], K, x, sparse)

    @property
    def n(self) -> int:
        return self.M.shape[0]

    def weighted(self, gamma: float) -> QuadraticPencil:
        """The same pencil in the coordinates weighted by ``exp(gamma x)``
        (absolute γ, 1/m); cached."""
        gamma = float(gamma)
        if gamma == self.gamma:
            return self
        base = self if self.base is None else self.base
        if gamma == 0.0:
            return base
        if gamma in base._weighted:
            return base._weighted[gamma]
        w = np.exp(gamma * self.positions)
        if self.sparse:
            # D X D⁻¹ on the common pattern: one elementwise scale of each part's data
            rows, cols = _rows_cols(base.M)
            scale = w[rows] / w[cols]

        def similar(X: Any) -> Any:
            if self.sparse:
                return _with_data(X, X.data * scale)
            return X * np.outer(w, 1.0 / w)

        out = QuadraticPencil(
            similar(base.M),
            similar(base.C_s),
            similar(base.C_cr),
            similar(base.G),
            similar(base.K),
            self.positions,
            self.sparse,
            gamma,
            base,
        )
        base._weighted[gamma] = out
        return out

    def damping(self, speed: float) -> Any:
        if self.sparse:
            return _with_data(self.C_s, self.C_s.data + self.C_cr.data * (1.0 / speed) + self.G.data * speed)
        return self.C_s + self.C_cr * (1.0 / speed) + self.G * speed

    def damping_derivative(self, speed: float) -> Any:
        """``dC/dV = -C_cr/V² + G``."""
        if self.sparse:
            return _with_data(self.G, self.C_cr.data * (-1.0 / speed**2) + self.G.data)
        return self.C_cr * (-1.0 / speed**2) + self.G

    def matrix(self, s: complex, speed: float, damping: Any = None) -> Any:
        """``Q(s)``; ``damping``: ``C(V)`` if the caller has it already.  Sparse:
        one vector operation on the data of the common pattern (CSC)."""
        C = self.damping(speed) if damping is None else damping
        if self.sparse:
            return _with_data(self.M, self.M.data * (s * s) + C.data * s + self.K.data)
        return self.M * (s * s) + C * s + self.K

    def factor(self, s: complex, speed: float, damping: Any = None) -> _Factor:
        """LU of ``Q(s)``; a shift that hits an eigenvalue exactly is nudged."""
        for nudge in (0.0, 1e-10, 1e-7):
            mu = s + nudge * max(1.0, abs(s))
            try:
                Q = self.matrix(mu, speed, damping)
                f = _Factor(Q.astype(complex), self.sparse)
                return f
            except (RuntimeError, np.linalg.LinAlgError, scipy.linalg.LinAlgError):
                continue
        raise np.linalg.LinAlgError(f"Q(s) is singular at s = {s!r}, V = {speed!r} m/s")

    def norms(self, speed: float, damping: Any = None) -> tuple[float, float, float]:
        """1-norms of ``M``, ``C(V)``, ``K`` (for condition numbers)."""
        C = self.damping(speed) if damping is None else damping

        def n1(X: Any) -> float:
            if self.sparse:
                _, cols = _rows_cols(X)
                return float(np.bincount(cols, weights=np.abs(X.data), minlength=self.n).max()) if X.nnz else 0.0
            return float(np.abs(X).sum(axis=0).max()) if X.size else 0.0

        return n1(self.M), n1(C), n1(self.K)

    def to_weighted_vectors(self, v: np.ndarray, u: np.ndarray, gamma_from: float) -> tuple[np.ndarray, np.ndarray]:
        """Right and left vectors of basis ``gamma_from`` in this basis."""
        d = np.exp((self.gamma - gamma_from) * self.positions)
        return v * d, u / d


def _on_one_pattern(parts: list) -> list:
    """The sparse ``parts`` as CSC matrices on the union of their patterns
    (sorted indices, explicit zeros kept), sharing one ``indices`` and
    ``indptr``: then every combination ``a M + b C + K`` is one vector
    operation on their ``data``."""
    n = parts[0].shape[0]
    coo = [sp.coo_matrix(X) for X in parts]
    keys = [X.col.astype(np.int64) * n + X.row for X in coo]
    union = np.unique(np.concatenate(keys)) if keys else np.zeros(0, np.int64)
    cols, rows = np.divmod(union, n)
    indptr = np.concatenate([[0], np.cumsum(np.bincount(cols, minlength=n))]).astype(np.int32)
    indices = rows.astype(np.int32)
    out = []
    for X, key in zip(coo, keys):
        data = np.zeros(union.size)
        np.add.at(data, np.searchsorted(union, key), X.data)
        out.append(sp.csc_matrix((data, indices, indptr), shape=(n, n)))
    return out


def _rows_cols(X: Any) -> tuple[np.ndarray, np.ndarray]:
    """Row and column of every stored entry of a CSC matrix."""
    cols = np.repeat(np.arange(X.shape[1]), np.diff(X.indptr))
    return X.indices, cols


def _with_data(X: Any, data: np.ndarray) -> Any:
    """A CSC matrix on the pattern of ``X`` with the entries ``data``."""
    out = sp.csc_matrix((data, X.indices, X.indptr), shape=X.shape, copy=False)
    out.has_sorted_indices = True
    return out


@dataclass(frozen=True, eq=False)
class Root:
    """One eigenvalue, refined, with its vectors, speed derivative and
    condition.

    Attributes
    ----------
    value : complex
        The root ``s``, 1/s.
    speed : float
        m/s.
    right, left : ndarray of complex, shape (n,)
        Right and left eigenvectors of ``Q(s)`` in the basis ``gamma``.
    slope : complex
        ``ds/dV = -s uᴴ (dC/dV) v / (uᴴ Q'(s) v)``, 1/m.
    condition : float
        Absolute condition number ``(|s|²‖M‖ + |s|‖C‖ + ‖K‖) ‖u‖‖v‖ / |uᴴ Q'(s) v|``
        (Tisseur) in the basis ``gamma``.
    error : float
        Estimated error of ``value``: condition × backward error.
    gamma : float
        Weight of the basis it was computed in, 1/m.
    factorizations : int
        LU factorizations spent on it.
    """

    value: complex
    speed: float
    right: np.ndarray
    left: np.ndarray
    slope: complex
    condition: float
    error: float
    gamma: float
    factorizations: int

    @property
    def reliable(self) -> bool:
        return bool(self.error <= RELIABLE_ERROR * max(1.0, abs(self.value)))

    def displacement(self, pencil: QuadraticPencil) -> np.ndarray:
        """The right vector in the model's own coordinates (γ = 0)."""
        return self.right * np.exp(-self.gamma * pencil.positions)


def _rayleigh_functional(pencil: QuadraticPencil, C: Any, v: np.ndarray, u: np.ndarray, near: complex) -> complex:
    """The root of the scalar quadratic ``uᴴ Q(s) v = 0`` (damping ``C``)
    nearest ``near``."""
    a = np.vdot(u, pencil.M @ v)
    b = np.vdot(u, C @ v)
    c = np.vdot(u, pencil.K @ v)
    if not (np.isfinite(a) and np.isfinite(b) and np.isfinite(c)):
        return near
    if abs(a) <= 1e-14 * (abs(b) + abs(c)):
        return complex(-c / b) if abs(b) > 0 else near
    # the two roots without cancellation: q = −(b + sign·√disc)/2, s = q/a, c/q
    disc = np.sqrt(complex(b * b - 4 * a * c))
    q = -0.5 * (b + disc if abs(b + disc) >= abs(b - disc) else b - disc)
    roots = [q / a] + ([c / q] if q != 0 else [])
    return complex(min(roots, key=lambda r: abs(r - near)))


def refine_root(
    pencil: QuadraticPencil,
    speed: float,
    guess: complex,
    right: np.ndarray | None = None,
    left: np.ndarray | None = None,
    *,
    max_iterations: int = 6,
) -> Root:
    """Refine one root of ``Q(s)`` near ``guess`` by two-sided Rayleigh
    functional iteration (cubically convergent; one LU per iteration).

    ``right``/``left`` are starting vectors in the pencil's basis.
    """
    n = pencil.n
    rng = np.random.default_rng(12345)  # fixed: the same start every call
    v = right.astype(complex) if right is not None else rng.standard_normal(n) + 0j
    u = left.astype(complex) if left is not None else rng.standard_normal(n) + 0j
    mu = complex(guess)
    count = 0
    C = pencil.damping(speed)
    M, MT, CT = pencil.M, pencil.M.T, C.T  # real parts: Q'(μ)ᴴ u = conj(2μ) Mᵀ u + Cᵀ u
    for _ in range(max_iterations):
        f = pencil.factor(mu, speed, C)
        count += 1
        v_new = f.solve((M @ v) * (2 * mu) + C @ v)
        u_new = f.solve_h((MT @ u) * np.conj(2 * mu) + CT @ u)
        nv, nu = np.linalg.norm(v_new), np.linalg.norm(u_new)
        if not (np.isfinite(nv) and np.isfinite(nu) and nv > 0 and nu > 0):
            break  # μ sits on the root to working precision: keep the last vectors
        v, u = v_new / nv, u_new / nu
        new = _rayleigh_functional(pencil, C, v, u, mu)
        if not np.isfinite(new):
            break
        step = abs(new - mu)
        mu = new
        if step <= 1e-13 * max(1.0, abs(mu)):
            break
    nM, nC, nK = pencil.norms(speed, C)
    scale = abs(mu) ** 2 * nM + abs(mu) * nC + nK
    Mv, Cv = M @ v, C @ v
    Qpv = Mv * (2 * mu) + Cv  # Q'(μ) v
    denom = abs(np.vdot(u, Qpv))
    residual = np.linalg.norm(Mv * (mu * mu) + Cv * mu + pencil.K @ v) / (scale * np.linalg.norm(v))
    condition = scale * np.linalg.norm(u) * np.linalg.norm(v) / denom if denom > 0 else math.inf
    # the backward error of a computed pair is at least a few roundoffs
    error = condition * max(residual, 4 * _EPS)
    # ∂s/∂V = −s uᴴ (dC/dV) v / (uᴴ Q'(s) v) (railstab.sensitivity.quadratic_root_derivative)
    slope = -mu * np.vdot(u, pencil.damping_derivative(speed) @ v) / np.vdot(u, Qpv) if denom > 0 else complex("nan")
    return Root(complex(mu), float(speed), v, u, complex(slope), float(condition), float(error), pencil.gamma, count)


def optimal_weight(pencil: QuadraticPencil, root: Root) -> float:
    """The weight γ (1/m) that minimises the condition of ``root``:
    ``‖D v‖ ‖D⁻¹ u‖`` with ``D = diag(exp(Δγ x))`` is log-convex in Δγ."""
    x = pencil.positions
    span = float(x.max() - x.min()) if x.size else 0.0
    if span <= 0.0:
        return root.gamma
    av, au = np.abs(root.right), np.abs(root.left)
    keep_v, keep_u = av > 0, au > 0
    lv, lu = np.log(av[keep_v]), np.log(au[keep_u])
    xv, xu = x[keep_v], x[keep_u]

    def phi(dg: float) -> float:
        a = 2 * (lv + dg * xv)
        b = 2 * (lu - dg * xu)
        return 0.5 * (np.logaddexp.reduce(a) + np.logaddexp.reduce(b))

    bound = 40.0 / span  # weights within e^{±20}: beyond, the basis itself loses digits
    best = minimize_scalar(phi, bounds=(-bound, bound), method="bounded", options={"xatol": 1e-3 / span})
    return float(root.gamma + best.x)


def refine_reliably(pencil: QuadraticPencil, root: Root, *, rounds: int = 3) -> Root:
    """Re-refine ``root`` in better-weighted bases until it is reliable (or
    no better basis is found).  ``pencil`` is any basis of the problem."""
    best = root
    for _ in range(rounds):
        if best.reliable:
            break
        gamma = optimal_weight(pencil, best)
        if abs(gamma - best.gamma) * max(1.0, float(np.ptp(pencil.positions))) < 1e-3:
            break
        target = pencil.weighted(gamma)
        v, u = target.to_weighted_vectors(best.right, best.left, best.gamma)
        cand = refine_root(target, best.speed, best.value, v / np.linalg.norm(v), u / np.linalg.norm(u))
        cand = Root(**{**cand.__dict__, "factorizations": cand.factorizations + best.factorizations})
        if cand.error >= best.error:
            break
        best = cand
    return best
