"""Eigen-analysis of any railstab model: modes, root locus, critical speed,
parameter sweeps.

Conventions (docs/model.md, "Stability"): eigenvalues ``s`` of ``A(V)``;
frequency ``|Im s| / 2π`` in Hz; damping ratio ``−Re s / |s|``; the
structural zero roots (:mod:`railstab.neutral`) are neutral and are reported
but not counted when judging stability.  Speeds are in m/s in this API; results also
give km/h.

This module holds the public functions and the validation of their
arguments; the machinery under them is in modules named for what they hold:
:mod:`railstab.pencil` (the quadratic pencil and one-root refinement),
:mod:`railstab.dense_search` and :mod:`railstab.sparse_search` (the two
critical-speed searches, each returning a :class:`railstab.finding.Finding`),
:mod:`railstab.sensitivity` (eigenvalue derivatives) and
:mod:`railstab.neutral` (which roots are neutral).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np
import scipy.linalg
from scipy.optimize import linear_sum_assignment

from .dense_search import Spectrum, checked_state_matrix, dense_critical_search
from .energy import energy_shares, kinetic_weights
from .errors import InputError, LimitError
from .finding import Finding
from .infinite import LAW_TOLERANCE, FiniteLengthLaw, fit_finite_length_law, infinite_consist
from .models import LateralModel, Trainset, check_speed, check_speed_range
from .neutral import neutral_mask
from .parameters import Parameters, baseline
from .results import (
    KMH,
    CriticalSpeedResult,
    ModalResult,
    RootLocus,
    SweepResult,
    frequency_damping,
    kmh,
    ms,
    provenance_of,
)
from .sparse_search import SparseSearchFailed, sparse_critical_search
from .threads import single_blas_thread

__all__ = [
    "KMH",
    "kmh",
    "ms",
    "ModalResult",
    "RootLocus",
    "CriticalSpeedResult",
    "SweepResult",
    "modes",
    "root_locus",
    "critical_speed",
    "sweep",
    "growth_rate",
    "finite_length_law",
    "DEFAULT_SPEED_RANGE",
    "SPARSE_THRESHOLD_DOF",
]

DEFAULT_SPEED_RANGE = (50.0 * KMH, 600.0 * KMH)
DEFAULT_SCAN_STEP = 100.0 * KMH


def _normalise_shape(vector: np.ndarray) -> tuple[np.ndarray, int]:
    """Scale so that the largest element is exactly 1; return it and its index."""
    k = int(np.argmax(np.abs(vector)))
    if vector[k] == 0:
        return vector.astype(complex), k
    return vector / vector[k], k


def _eig(model: LateralModel, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and right eigenvectors of the state matrix."""
    return scipy.linalg.eig(checked_state_matrix(model, speed), left=False, right=True, check_finite=False)


@single_blas_thread()
def modes(model: LateralModel, speed: float) -> ModalResult:
    """Every eigenvalue and mode of ``model`` at ``speed`` (m/s).

    Solves the eigenproblem of the state matrix ``A(V)`` (docs/model.md,
    "Equations of motion") and reports frequency, damping ratio and the
    displacement part of each eigenvector.
    """
    speed = check_speed(speed)
    values, vectors = _eig(model, speed)
    order = np.lexsort((-np.abs(values.imag), -values.real))
    values, vectors = values[order], vectors[:, order]
    n = model.n_dof
    shapes = np.empty((n, 2 * n), dtype=complex)
    for j in range(2 * n):
        shapes[:, j], _ = _normalise_shape(vectors[:n, j])
    freq, zeta = frequency_damping(values)
    neutral = neutral_mask(model, speed, values)
    weights = kinetic_weights(model)
    motions: tuple[str, ...] = ()
    if weights.labels:
        energy = np.abs(weights.matrix @ shapes) ** 2
        motions = tuple(weights.labels[int(i)] for i in np.argmax(energy, axis=0))
    return ModalResult(
        speed, values, freq, zeta, shapes, neutral, tuple(model.dof_labels), provenance_of(model), motions
    )


@single_blas_thread()
def growth_rate(model: LateralModel, speed: float) -> float:
    """Largest real part of the non-neutral eigenvalues at ``speed`` (1/s);
    positive means unstable (``-inf`` if every root is neutral).  One
    eigenvalue-only solve, the dense search's σ."""
    return Spectrum(model, check_speed(speed), vectors=False).sigma


@single_blas_thread()
def root_locus(model: LateralModel, speeds: Sequence[float]) -> RootLocus:
    """Track every root of ``model`` over ``speeds`` (m/s, increasing).

    At each speed the eigenvectors are matched to those of the previous
    speed by maximising the summed modal assurance criterion
    ``|v_iᴴ v_j|² / (|v_i|² |v_j|²)`` (Hungarian assignment), so that each
    column is one physical branch even where branches cross.
    """
    grid = np.asarray([check_speed(v) for v in speeds], dtype=float)
    if grid.size == 0:
        raise InputError("speeds is empty; at least one speed in m/s is needed")
    n2 = 2 * model.n_dof
    out = np.empty((grid.size, n2), dtype=np.complex128)
    previous = None
    for i, v in enumerate(grid):
        values, vectors = _eig(model, v)
        vectors = vectors / np.linalg.norm(vectors, axis=0)
        if previous is not None:
            mac = np.abs(previous.conj().T @ vectors) ** 2
            # a small penalty on eigenvalue distance breaks ties between
            # (near-)degenerate modes with similar shapes
            dist = np.abs(out[i - 1][:, None] - values[None, :])
            cost = -mac + 1e-3 * dist / (1.0 + np.abs(out[i - 1][:, None]))
            _, cols = linear_sum_assignment(cost)
            values, vectors = values[cols], vectors[:, cols]
        else:
            order = np.lexsort((-np.abs(values.imag), -values.real))
            values, vectors = values[order], vectors[:, order]
        out[i] = values
        previous = vectors
    n = model.n_dof
    assert previous is not None
    dominant = tuple(model.dof_labels[int(np.argmax(np.abs(previous[:n, j])))] for j in range(n2))
    return RootLocus(grid, out, tuple(model.dof_labels), dominant, provenance_of(model))


#: Above this many coordinates ``method="auto"`` uses the sparse search.
#: Dense eigen-solves cost O(n³) and the sparse search a near-constant
#: number of O(n) LUs plus Arnoldi runs; at this machine's measurements
#: (benchmarks/README.md) the two cost the same near 30 cars (278 DOF), and
#: beyond ~60 cars the dense result also loses accuracy (ill-conditioned
#: hunting roots, see railstab.pencil).
SPARSE_THRESHOLD_DOF = 300
METHODS = ("auto", "dense", "sparse")
#: The smallest ``tolerance`` of :func:`critical_speed`, relative to the top
#: of the speed range: a bracket narrower than this is below what the
#: eigenvalues' rounding errors let a crossing be told apart.
MIN_RELATIVE_TOLERANCE = 1e-7
#: The most coarse-grid points :func:`critical_speed` will place.
MAX_GRID_POINTS = 10_000
#: The highest frequency a sparse band may reach (Hz): above every lateral
#: mode of the models (wheelset kinematic frequency at 1000 km/h: 12 Hz).
MAX_BAND_HZ = 100.0


@single_blas_thread()
def critical_speed(
    model: LateralModel,
    speed_range: Iterable[float] = DEFAULT_SPEED_RANGE,
    *,
    tolerance: float = 0.1 * KMH,
    scan_step: float = DEFAULT_SCAN_STEP,
    method: str = "auto",
    band_hz: tuple[float, float] | None = None,
) -> CriticalSpeedResult:
    """The lowest speed in ``speed_range`` (m/s) at which the largest real
    part ``σ(V)`` of the non-neutral roots crosses zero (paper Section 3.6).

    Dense method (small models)
        1. *Coarse bracket.*  Full eigen-decompositions (with left and
           right eigenvectors) at ``lo`` and on a grid of spacing at most
           ``scan_step`` (default 100 km/h: six intervals of 91.7 km/h over
           50–600 km/h), stopping at the first point where ``σ >= 0``.
           Each gives every root ``s_k`` and its speed derivative
           ``ds_k/dV = w_kᴴ (dA/dV) v_k / (w_kᴴ v_k)``.
        2. *Guard against a narrow unstable window between two stable grid
           points* ``a < b`` (:mod:`railstab.dense_search`).  The roots of ``a`` and
           ``b`` are paired (nearest predicted positions); a confidently
           paired root is judged by the cubic Hermite interpolants of its
           real part (values and slopes at both ends) in ``u = 1/V`` and in
           ``V``, an unpaired one by its tangents from ``a`` (rising) and
           from ``b`` (falling).  A root within ``NEAR_AXIS`` = 0.1 1/s of
           the axis that has lost its partner (a coalescence between the
           grid points) makes an interval longer than 25 km/h suspect by
           itself.  A suspect interval is split and both halves are
           checked again.  A root whose real part is concave on the
           interval (the shape of a bump) cannot hide a window from its
           tangent: a concave function lies below its tangents, so the
           tangent reaches zero before the root does.  What can still hide
           is a window narrower than the grid whose root is born and dies
           between two grid points without either end seeing it.  The
           guard study (``benchmarks/guard_study.py``, results in
           ``benchmarks/README.md``) measured the step against the paper's
           1 km/h scan: on 1200 parameter sets, 54 of them with a window
           that closes again, the 100 km/h grid missed none; the earlier
           guard (tangents and cubics in ``u`` only, no near-axis rule)
           missed 5 of the 51 windows of the window-rich family at 100 km/h
           and 19 at 137.5 km/h, this one 0 and 1.  A finer ``scan_step``
           is slower and safer.
        3. *Newton on the critical root.*  In the bracket ``[a, b]`` the
           root with the largest real part at ``b`` is followed by two-sided
           Rayleigh-functional iteration on ``Q(s)`` (a few n×n LUs per
           Newton step, each step counted as an eigen-solve) and its
           crossing found by Newton steps on ``Re s(V)`` with
           ``d Re s/dV``, starting from the Hermite estimate; a step leaving the bracket, or no convergence, falls
           back to bisection on σ.
        4. *Verification.*  With ``r`` the Newton crossing, ``V_c = r − tol/8``
           and ``V_c + tol``: ``σ(V_c) < 0`` is checked on the full spectrum
           and ``σ(V_c + tol) > 0`` by the critical root itself (an
           eigenvalue with positive real part proves instability).  If
           another root is unstable at ``V_c`` the search continues below.
           A speed is returned only with ``σ(V_c) < 0 < σ(V_c + tol)``
           verified, so it is within ``tolerance`` below the crossing.  The
           root reported (eigenvalue, frequency, mode shape) is the last
           Newton iterate, within ``tol/50`` of the crossing
           (``root_speed``).

    Sparse method (long consists; :mod:`railstab.sparse_search`)
        Shift-invert Arnoldi on the sparse linearised pencil, disks along
        the imaginary axis covering ``band_hz``, ill-conditioned hunting
        roots computed in an exponentially weighted basis.  The same
        coarse grid is walked up; the roots predicted to cross first are
        followed up from the last stable grid speed (or the unstable roots
        of the first unstable one down) to their crossings, and the lowest
        crossing is verified as above, σ at ``V_c`` on every root in the
        covered band and at every grid speed below it.  Roots outside the
        band, and unstable windows narrower than the grid, are not seen:
        the result's ``warnings`` say so.

    Parameters
    ----------
    model : LateralModel
    speed_range : (float, float)
        m/s, ``0 < low < high``.
    tolerance : float
        m/s (default 0.1 km/h).
    scan_step : float
        Largest spacing of the coarse grid, m/s (default 100 km/h).
    method : {"auto", "dense", "sparse"}
        ``"auto"``: dense up to :data:`SPARSE_THRESHOLD_DOF` coordinates
        (about 32 cars), sparse above.
    band_hz : (float, float), optional
        Sparse method: the frequency band searched, Hz, ``0 <= low < high
        <= MAX_BAND_HZ`` (default: at each speed,
        :func:`railstab.sparse_search.default_band_hz`, 0.1 Hz to above a
        free wheelset's kinematic frequency at that speed).
    """
    lo, hi = check_speed_range(speed_range)
    tolerance = _finite("tolerance", tolerance)
    if not tolerance >= MIN_RELATIVE_TOLERANCE * hi:
        raise InputError(
            f"tolerance = {tolerance!r} m/s is not allowed: it must be at least {MIN_RELATIVE_TOLERANCE:g} times "
            f"the top of the speed range ({MIN_RELATIVE_TOLERANCE * hi:.3g} m/s), the resolution that double "
            "precision gives a crossing"
        )
    if method not in METHODS:
        raise InputError(f"method = {method!r} is not known; allowed: {', '.join(METHODS)}")
    step = _finite("scan_step", scan_step)
    if not step > 0:
        raise InputError(f"scan_step = {scan_step!r} m/s is not allowed: it must be > 0")
    if (hi - lo) / step > MAX_GRID_POINTS:
        raise LimitError(
            f"scan_step = {step:.6g} m/s over {lo:.6g}-{hi:.6g} m/s gives more than MAX_GRID_POINTS = "
            f"{MAX_GRID_POINTS} grid points; use a larger scan_step or a narrower speed_range"
        )
    band = _check_band(band_hz)
    if method == "auto":
        method = "sparse" if model.n_dof > SPARSE_THRESHOLD_DOF else "dense"
    if method == "sparse":
        try:
            found = sparse_critical_search(model, lo, hi, tolerance, band, step)
        except SparseSearchFailed as failure:
            # the dense method sees every root: slower, never a doubtful answer
            found = dense_critical_search(model, lo, hi, tolerance, step)
            found.warnings.insert(0, f"the sparse search {failure}; the dense method was used instead")
    else:
        found = dense_critical_search(model, lo, hi, tolerance, step)
    return _result_from(model, found, (lo, hi), tolerance)


def finite_length_law(
    params: Parameters | None,
    cars: Sequence[int],
    *,
    reading: Any = None,
    limit: float | None = None,
    speed_range: Iterable[float] = DEFAULT_SPEED_RANGE,
    speeds: Sequence[float] | None = None,
) -> FiniteLengthLaw:
    """Fit ``V_n ≈ V_∞ + c/(n − a)²`` to the critical speeds of consists of
    ``cars`` cars (:func:`railstab.infinite.fit_finite_length_law`; ``V_∞``
    is ``limit``, m/s, by default the absolute speed of
    :func:`railstab.infinite_consist`).

    ``speeds`` (m/s, one per length) skips the critical-speed searches
    (tolerance 0.001 km/h) when the caller has them already.
    """
    params = baseline() if params is None else params
    lo, hi = check_speed_range(speed_range)
    lengths = [int(n) for n in cars]
    if len(lengths) < 2 or any(n < 1 for n in lengths) or len(set(lengths)) != len(lengths):
        raise InputError(f"cars = {list(cars)!r}: at least two different consist lengths >= 1 are needed")
    if limit is None:
        limit = infinite_consist(params, reading=reading, speed_range=(lo, hi)).absolute_speed
        if limit is None:
            raise InputError("no absolute critical speed in the range: no finite-length law to fit")
    if speeds is None:
        found: list[float] = []
        for n in lengths:
            r = critical_speed(Trainset(params, n, reading=reading), (lo, hi), tolerance=LAW_TOLERANCE)
            if r.outcome != "critical" or r.speed is None:
                raise InputError(f"the {n}-car consist is {r.outcome!r}: no critical speed to fit the law to")
            found.append(r.speed)
        speeds = found
    return fit_finite_length_law(float(limit), lengths, speeds)


def _finite(name: str, value: Any) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{name} = {value!r} is not a number") from None
    if not math.isfinite(x):
        raise InputError(f"{name} = {value!r} is not allowed: it must be finite")
    return x


def _check_band(band_hz: Any) -> tuple[float, float] | None:
    """``band_hz`` as a pair ``0 <= low < high <= MAX_BAND_HZ`` (Hz), or None."""
    if band_hz is None:
        return None
    try:
        f_lo, f_hi = band_hz
    except (TypeError, ValueError):
        raise InputError(f"band_hz = {band_hz!r} is not a pair (low, high) of frequencies in Hz") from None
    f_lo, f_hi = _finite("band_hz[0]", f_lo), _finite("band_hz[1]", f_hi)
    if not 0.0 <= f_lo < f_hi <= MAX_BAND_HZ:
        raise InputError(
            f"band_hz = ({f_lo:g}, {f_hi:g}) Hz is not allowed: it must satisfy 0 <= low < high <= "
            f"MAX_BAND_HZ = {MAX_BAND_HZ:g} Hz"
        )
    return f_lo, f_hi


def _result_from(
    model: LateralModel, f: Finding, speed_range: tuple[float, float], tolerance: float
) -> CriticalSpeedResult:
    shape, _ = _normalise_shape(np.asarray(f.shape, dtype=complex))
    freq, zeta = frequency_damping(np.array([f.value]))
    labels = tuple(model.dof_labels)
    counts = dict(f.counts)
    shares = energy_shares(model, shape)
    return CriticalSpeedResult(
        outcome=f.outcome,
        speed=f.speed,
        speed_range=speed_range,
        tolerance=tolerance,
        root_speed=f.root_speed,
        eigenvalue=complex(f.value),
        frequency_hz=float(freq[0]),
        damping_ratio=float(zeta[0]),
        mode_shape=shape,
        labels=labels,
        dominant_dof=labels[int(np.argmax(np.abs(shape)))],
        eigensolves=int(
            counts.get("full", 0)
            + counts.get("eigvals", 0)
            + counts.get("partial", 0)
            + counts.get("sparse_spectra", 0)
        ),
        model=model.describe(),
        provenance=provenance_of(model),
        method=f.method,
        bracket=f.bracket,
        eigensolve_counts=counts,
        warnings=tuple(f.warnings),
        dominant_motion=shares.dominant_motion,
        dominant_motion_share=shares.dominant_share,
        energy_by_kind=shares.by_kind,
    )


class _SweepPoint:
    """One point of a sweep, picklable for process pools."""

    def __init__(self, build, params, name, speed_range, kwargs):
        self.build, self.params, self.name = build, params, name
        self.speed_range, self.kwargs = speed_range, kwargs

    def __call__(self, value: float) -> CriticalSpeedResult:
        names = (self.name,) if isinstance(self.name, str) else tuple(self.name)
        model = self.build(self.params.replace(**{n: value for n in names}))
        return critical_speed(model, self.speed_range, **self.kwargs)


def sweep(
    build: Callable[[Parameters], LateralModel],
    name: str | Sequence[str],
    values: Iterable[float],
    *,
    params: Parameters | None = None,
    speed_range: Iterable[float] = DEFAULT_SPEED_RANGE,
    executor: Any = None,
    **critical_speed_options: Any,
) -> SweepResult:
    """Critical speed of ``build(params.replace(name=value))`` for each value.

    Parameters
    ----------
    build : callable
        ``Parameters -> model``, e.g. ``functools.partial(Trainset, n_cars=10)``.
    name : str or sequence of str
        The parameter to vary; several names are set to the same value
        (e.g. ``("C_jtf", "C_jtm")`` for the car-to-truck yaw damping).
    values : iterable of float
    params : Parameters, optional
        The set the others come from (Table 2 by default).
    executor : concurrent.futures.Executor, optional
        Runs the points in parallel through ``executor.map``; any Executor
        works (a process pool, or a ``dask.distributed`` client's executor).
    """
    params = baseline() if params is None else params
    names = (name,) if isinstance(name, str) else tuple(name)
    Parameters.check_names(names)
    values = np.asarray(list(values), dtype=float)
    point = _SweepPoint(build, params, names, check_speed_range(speed_range), critical_speed_options)
    mapper = map if executor is None else executor.map
    results = tuple(mapper(point, values))
    label = names[0] if len(names) == 1 else "+".join(names)
    return SweepResult(label, values, results)
