"""Long consists: the lean sparse pencil, the sparse form of the neutral-root
rule, and the search's hand-over when ARPACK does not converge (issue 22,
issue 23)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import railstab as rs
import railstab.dense_search as dense_search
import railstab.neutral as neutral
import railstab.pencil as pencil
import railstab.sparse_search as sparse_search
from railstab.pencil import QuadraticPencil, refine_root


@pytest.mark.parametrize(
    "changes",
    [
        {},
        {"k_sy": 0.0},
        {"k_py": 0.0, "k_px": 0.0},
        {"k_sy": 0.0, "C_sy": 0.0},
        {"lam": 0.0},
        {"lam": 0.0, "k_py": 0.0},
    ],
)
def test_sparse_neutral_rule_counts_as_the_dense_svd(base, changes):
    model = rs.Trainset(base.replace(**changes), 45)
    pencil = QuadraticPencil.from_model(model, sparse=True)
    assert pencil.n > neutral.SPARSE_FROM_DOF
    dense = neutral.neutral_roots(pencil.M.toarray(), pencil.K.toarray())
    sparse = neutral.neutral_roots(pencil.M, pencil.K)
    assert sparse.stiffness_nullity == dense.stiffness_nullity
    assert sparse.diverging == dense.diverging
    # Lanczos's largest singular value against the dense SVD's: the scale only sets the neutral threshold
    # 1e-4 ω_ref, so a relative difference of 1e-5 (measured up to 2.5e-7, ARPACK's start vector is random)
    # moves no root across it
    assert sparse.scale == pytest.approx(dense.scale, rel=1e-5)
    for speed in (rs.ms(60.0), rs.ms(300.0)):
        C = pencil.damping(speed)
        assert sparse.count(C) == dense.count(C.toarray())


@pytest.mark.parametrize("pull", [0.5, 3.0])
def test_sparse_neutral_rule_sees_a_static_divergence(base, pull):
    # a negative spring on one coordinate: det K changes sign once it is strong enough
    pencil = QuadraticPencil.from_model(rs.Trainset(base, 45), sparse=True)
    e = np.zeros(pencil.n)
    e[4] = pull * pencil.K[4, 4]
    K = (pencil.K - sp.diags(e)).tocsc()
    dense = neutral.neutral_roots(pencil.M.toarray(), K.toarray())
    sparse = neutral.neutral_roots(pencil.M, K)
    assert sparse.diverging == dense.diverging
    assert sparse.stiffness_nullity == dense.stiffness_nullity == 0


def test_lean_pencil_matches_the_model_parts(base):
    model = rs.Trainset(base, 12)
    sparse = QuadraticPencil.from_model(model, sparse=True)
    dense = QuadraticPencil.from_model(model, sparse=False)
    s, v = 0.1 + 9.7j, rs.ms(300.0)
    np.testing.assert_allclose(sparse.matrix(s, v).toarray(), dense.matrix(s, v), rtol=0, atol=1e-6)
    g = 0.02
    np.testing.assert_allclose(
        sparse.weighted(g).matrix(s, v).toarray(), dense.weighted(g).matrix(s, v), rtol=1e-12, atol=1e-6
    )
    a = refine_root(sparse, v, 9.7j)
    b = refine_root(dense, v, 9.7j)
    assert a.value == pytest.approx(b.value, abs=1e-9)
    assert a.slope == pytest.approx(b.slope, rel=1e-6)


def test_a_disk_arpack_never_converges_on_hands_over_to_the_dense_method(base, monkeypatch):
    def never(*args, **kwargs):
        raise spla.ArpackNoConvergence("no convergence", np.zeros(0), np.zeros((0, 0)))

    monkeypatch.setattr(sparse_search.spla, "eigs", never)
    model = rs.Trainset(base, 3)
    result = rs.critical_speed(model, method="sparse")
    dense = rs.critical_speed(model, method="dense")
    assert result.method == "dense" and result.speed == dense.speed
    assert "ARPACK" in result.warnings[0] and "dense method was used instead" in result.warnings[0]


def test_dense_bisection_path_checks_the_conditioning_as_newton_does(base, monkeypatch):
    """Issue 23: the bisection fallback of the dense search judged nothing;
    now its deciding root is refined and judged as the Newton path's is."""
    model = rs.Trainset(base, 3)
    monkeypatch.setattr(dense_search.DenseSearch, "_newton", lambda self, a, b: None)
    trusted = rs.critical_speed(model, method="dense")
    assert any("bisection" in w for w in trusted.warnings)
    assert not any("ill-conditioned" in w for w in trusted.warnings)
    monkeypatch.setattr(pencil, "RELIABLE_ERROR", 0.0)  # no root passes: the warning must come
    doubtful = rs.critical_speed(model, method="dense")
    assert doubtful.speed == trusted.speed
    assert any("ill-conditioned" in w for w in doubtful.warnings)


@pytest.mark.slow
@pytest.mark.parametrize("changes", [{}, {"C_sy": 5000.0}, {"lam": 0.05}])
def test_predicted_crossing_gives_the_grid_walks_speed(base, changes, monkeypatch):
    """The crossing followed up from the last stable grid speed and the one
    followed down from the first unstable grid speed are certified alike
    and settle to the same speed: both stop when a Newton step is below
    tol/2000 = 5e-5 km/h, far below the 1e-3 km/h a user could see, on the
    baseline, the low-speed window and the rear end truck's hunting."""
    model = rs.Trainset(base.replace(**changes), 40)
    predicted = rs.critical_speed(model, method="sparse")
    monkeypatch.setattr(sparse_search, "PREDICTED_ROOTS", 0)
    walked = rs.critical_speed(model, method="sparse")
    assert predicted.outcome == walked.outcome == "critical"
    assert predicted.speed_kmh == pytest.approx(walked.speed_kmh, abs=1e-4)
    # the point of the prediction: never more spectra of the whole band
    full = [r.eigensolve_counts["sparse_spectra"] for r in (predicted, walked)]
    assert full[0] <= full[1]


@pytest.mark.slow
def test_disk_budgets_do_not_change_the_answer(base, monkeypatch):
    """The restart budgets (a stalled disk run again with a larger basis,
    the one-root top disk tried first) only save work: without them the
    50-car speed is the same."""
    model = rs.Trainset(base, 50)
    budgeted = rs.critical_speed(model, method="sparse")
    monkeypatch.setattr(sparse_search, "DISK_RESTARTS", None)
    original = sparse_search._top_roots
    monkeypatch.setattr(sparse_search, "_top_roots", lambda hint, top_k: original(hint, top_k) or top_k)
    unbudgeted = rs.critical_speed(model, method="sparse")
    assert budgeted.speed_kmh == pytest.approx(unbudgeted.speed_kmh, abs=1e-5)


@pytest.mark.parametrize("gamma", [0.0, 0.02, -0.02, 0.04])
@pytest.mark.parametrize(("speed_kmh", "f_hz"), [(50.0, 0.1), (50.0, 5.0), (233.0, 0.9), (305.0, 1.53), (600.0, 4.0)])
def test_sparse_factor_of_q_is_backward_stable(base, gamma, speed_kmh, f_hz):
    """The sparse LU of Q(s) (SuperLU, symmetric mode, minimum-degree order
    of Q + Qᵀ, partial pivoting) solves with a backward error of a few
    roundoffs, in plain and weighted bases, across the speeds and the band."""
    p = QuadraticPencil.from_model(rs.Trainset(base, 40), sparse=True).weighted(gamma)
    s, v = 2j * np.pi * f_hz, rs.ms(speed_kmh)
    Q = p.matrix(s, v).astype(complex)
    x0 = np.random.default_rng(1).standard_normal(p.n) + 0j
    x = p.factor(s, v).solve(Q @ x0)
    backward = np.linalg.norm(Q @ x - Q @ x0) / (spla.norm(Q, 1) * np.linalg.norm(x))
    assert backward < 1e-14
