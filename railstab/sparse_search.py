"""The sparse critical-speed search for long consists: a shift-invert search
of the spectrum near the imaginary axis, and the search built on it.

The quadratic pencil, its weighted bases and the one-root refinement are in
:mod:`railstab.pencil`; this module decides where to look.

**Coverage.**  Shift-invert Arnoldi with shift ``iω`` and ``k`` wanted roots
returns exactly the k roots nearest to ``iω``: every root inside the disk of
radius ``r`` (the k-th distance) is known.  Disks are placed until their
union covers the segment ``i[ω_lo, ω_hi]`` of the imaginary axis; a root
outside the union is not seen, which the result reports.  The least damped
roots of every disk are refined and their condition assessed; a disk whose
roots are ill-conditioned in plain coordinates is computed again in the
weighted basis that suits them (:func:`railstab.pencil.optimal_weight`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .finding import Finding
from .neutral import NeutralRoots, neutral_roots
from .pencil import QuadraticPencil, Root, refine_reliably, refine_root
from .threads import single_blas_thread

__all__ = [
    "Disk",
    "NearAxisSpectrum",
    "near_axis_spectrum",
    "sparse_critical_search",
    "DEFAULT_BAND_HZ",
    "KINEMATIC_MARGIN",
    "SparseSearchFailed",
    "default_band_hz",
]

#: Frequency band (Hz) searched by default, before :func:`default_band_hz`
#: widens it for the model: from below the carbody modes (~0.3 Hz) to above
#: the hunting frequencies of trucks at the top of the default speed range
#: (~4 Hz at 600 km/h).  Real roots need no band of their own: one changes
#: sign only through s = 0, where Q(0) = K does not depend on the speed (an
#: odd number unstable at every speed shows as det K < 0,
#: :class:`railstab.neutral.NeutralRoots`); otherwise unstable real roots
#: come in pairs from a complex pair that crossed the axis at ω ≠ 0.
DEFAULT_BAND_HZ = (0.1, 5.0)
#: Margin of the default band over a free wheelset's kinematic frequency.
KINEMATIC_MARGIN = 1.25
#: Roots per disk; 0: chosen by the size of the model (in
#: :func:`sparse_critical_search`).
ROOTS_PER_DISK = 0
#: Restarts allowed to the second ARPACK run of a disk (the first did not
#: converge with its default); beyond, the disk fails and the search hands
#: over to the dense method (a 49-car random consist once spent 110 s here).
RETRY_RESTARTS = 300


#: Roots of a stable grid speed followed up towards the next one, in the
#: order of their predicted crossings (:func:`sparse_critical_search`).
PREDICTED_ROOTS = 2
#: A root is followed only if its tangent predicts a crossing below this
#: times the next grid speed.
PREDICTION_REACH = 1.5


#: ARPACK restarts a disk is given before it is run again with a larger
#: basis (:func:`_arnoldi_disk`); the slowest regular disks of the
#: baseline at 20-200 cars converge in about 45.
DISK_RESTARTS = 60
#: ARPACK restarts allowed to the one-root top disk tried when the
#: previous speed shows no gap: a root separated from the rest converges in
#: a few (200 cars, 141.67 km/h: 44 operator products, against 1,529 for
#: ten roots); one inside a cluster does not, and the top disk then asks
#: for ``top_k`` roots.
TOP_PROBE_RESTARTS = 6


class _OverBudget(Exception):
    """A disk tried within a budget of restarts did not converge in it."""


class SparseSearchFailed(RuntimeError):
    """The sparse search could not give a verified answer (the message says
    why); :func:`railstab.critical_speed` then uses the dense method."""


def default_band_hz(model: Any, speed: float) -> tuple[float, float]:
    """The band the sparse search covers by default at ``speed`` (Hz): from
    ``DEFAULT_BAND_HZ[0]`` to the larger of ``DEFAULT_BAND_HZ[1]`` and
    ``KINEMATIC_MARGIN`` times the kinematic (Klingel) frequency
    ``V/(2π) √(λ/(r_0 a))`` of a free wheelset at ``speed``, the highest
    frequency a wheelset or truck can hunt at (a truck's rigid-frame
    kinematic frequency is lower)."""
    p = model.params
    klingel = speed / (2 * math.pi) * math.sqrt(max(p.lam, 0.0) / (p.r_0 * p.a))
    return DEFAULT_BAND_HZ[0], max(DEFAULT_BAND_HZ[1], KINEMATIC_MARGIN * klingel)


@dataclass(frozen=True)
class Disk:
    """All roots within ``radius`` of ``1j*omega`` were found, in basis ``gamma``.

    ``top`` marks the disk centred on the top of the band, and
    ``distances`` holds the sorted distances of its roots from the centre
    (the next speed plans its number of roots from them)."""

    omega: float
    radius: float
    gamma: float
    k: int
    top: bool = False
    distances: tuple[float, ...] = ()


#: Roots of a disk refined and judged: those within this (1/s) of its
#: least damped one, and of the axis (:func:`near_axis_spectrum`).
ASSESS_WINDOW = 0.1
#: ARPACK's relative residual on a disk: its least damped roots are
#: refined to working precision all the same (:func:`refine_root`), and the
#: others need only be told apart from the axis and placed inside or outside
#: the radius, which is shrunk by 100 times this (200 cars: 11,708 operator
#: products against 13,350 at 1e-11).
DISK_TOLERANCE = 1e-8
#: ARPACK's tolerance on the top-of-band disk: its roots are far from the
#: hunting clusters and the least damped of them are refined all the same;
#: its radius is shrunk by 100 times this (200 cars, 50 km/h: 2,878 operator
#: products against 4,135 at 1e-11).
TOP_TOLERANCE = 1e-6
#: The top disk of the next speed asks for the roots up to the widest gap in
#: its distances when that gap is at least this ratio: ARPACK converges fast
#: on roots separated from the rest (200 cars, 305 km/h: 75 operator products
#: for the 2 roots before a gap of 1.11, 2,118 for 10 roots that end in the
#: hunting cluster).
TOP_GAP = 1.03


def _top_roots(hint: Sequence[Disk] | None, top_k: int) -> int:
    """Roots for the top disk: up to the widest gap of the previous speed's
    top disk (ratio at least :data:`TOP_GAP`); 0 when that speed shows no
    gap: then one root is tried within :data:`TOP_PROBE_RESTARTS`, and
    ``top_k`` if it does not converge in them."""
    prev = next((d for d in (hint or ()) if d.top and d.distances), None)
    if prev is None:
        return 0
    if len(prev.distances) == 1:
        # the previous speed asked for the one root before its gap: again
        return 1
    d = np.asarray(prev.distances)
    ratios = d[1:] / np.maximum(d[:-1], 1e-300)
    j = int(np.argmax(ratios))
    return j + 1 if ratios[j] >= TOP_GAP else 0


@dataclass(frozen=True, eq=False)
class NearAxisSpectrum:
    """The roots near the imaginary axis at one speed.

    Attributes
    ----------
    speed : float
    values : ndarray of complex
        The roots found in the disks (upper half plane and the real axis;
        the others are their conjugates), each from the basis where it was
        judged reliable when it was assessed.
    slopes : ndarray of float
        ``d Re s / dV`` (1/m) of the assessed roots, NaN for the others.
    assessed : list of Root
        Refined roots (the least damped of each disk), reliable ones.
    unresolved : list of Root
        Assessed roots not reliable in any basis tried.
    disks : list of Disk
    band : (float, float)
        The imaginary-axis segment (rad/s) the disks must cover.
    covered : bool
        Whether they do.
    arnoldi_runs, factorizations : int
        Work done.
    neutral : ndarray of bool
        The structural zero roots among ``values`` (:mod:`railstab.neutral`);
        ``assessed`` holds none of them.
    """

    speed: float
    values: np.ndarray
    slopes: np.ndarray
    assessed: list
    unresolved: list
    disks: list
    band: tuple[float, float]
    covered: bool
    arnoldi_runs: int
    factorizations: int
    neutral: np.ndarray

    @property
    def sigma(self) -> float:
        """Largest real part of the non-neutral roots found (1/s)."""
        live = self.values[~self.neutral]
        return float(live.real.max()) if live.size else -math.inf


def _arnoldi_disk(
    pencil: QuadraticPencil,
    speed: float,
    omega: float,
    k: int,
    tol: float = DISK_TOLERANCE,
    budget: int | None = None,
    restarts: int | None = DISK_RESTARTS,
) -> tuple[np.ndarray, np.ndarray, float]:
    """The ``k`` roots nearest ``1j*omega``: values, displacement vectors,
    radius (ARPACK's relative residual ``tol``; the radius is shrunk by a
    hundred times ``tol``, more than a well-conditioned root moves with
    that residual).  ``budget``: restarts allowed to a trial run, which
    raises ``_OverBudget`` when they do not suffice; ``restarts``: those of
    the first run before a larger basis is tried (None: no limit)."""
    n = pencil.n
    shift = 1j * omega
    C = pencil.damping(speed)
    f = pencil.factor(shift, speed, C)
    # [C + σM, M] on one pattern: the operator is one product and one solve
    B = sp.hstack([pencil.M * shift + C, pencil.M], format="csr")

    def op(x: np.ndarray) -> np.ndarray:
        # (A - σB)⁻¹ B x through one solve with Q(σ) (module docstring)
        z1 = -f.solve(B @ x)
        return np.concatenate([z1, x[:n] + shift * z1])

    A = spla.LinearOperator((2 * n, 2 * n), matvec=op, dtype=complex)
    kk = min(k, 2 * n - 2)
    # a fixed start vector: the same disks, and so the same result, every run
    rng = np.random.default_rng(2024)
    v0 = rng.standard_normal(2 * n) + 1j * rng.standard_normal(2 * n)
    ncv = min(2 * n, max(2 * kk + 1, kk + 20))
    if budget is not None:
        try:
            mu, X = spla.eigs(A, k=kk, which="LM", tol=tol, v0=v0, ncv=ncv, maxiter=budget)
        except spla.ArpackNoConvergence:
            raise _OverBudget from None
        return shift + 1.0 / mu, X[:n], float(np.abs(1.0 / mu).max()) * (1.0 - 100 * tol)
    mu = X = None
    if restarts is not None:
        # a disk whose k-th and next roots are at almost the same distance
        # stalls with 2k + 1 basis vectors and converges at once with 3k + 1
        # (50 cars, 305.55 km/h, 1.97 Hz: distances 3.1915 and 3.1917,
        # 12,327 operator products against 200): both within a budget first
        for basis in (ncv, min(2 * n, 3 * kk + 1)):
            try:
                mu, X = spla.eigs(A, k=kk, which="LM", tol=tol, v0=v0, ncv=basis, maxiter=restarts)
                break
            except spla.ArpackNoConvergence:
                mu = X = None
    if mu is None:
        try:
            mu, X = spla.eigs(A, k=kk, which="LM", tol=tol, v0=v0, ncv=ncv)
        except spla.ArpackNoConvergence:
            mu = None
    if mu is None:
        try:
            mu, X = spla.eigs(A, k=kk, which="LM", tol=1e-9, v0=v0, ncv=min(2 * n, 3 * kk + 1), maxiter=RETRY_RESTARTS)
        except spla.ArpackNoConvergence:
            # the search's own failure: critical_speed then uses the dense method
            raise SparseSearchFailed(
                f"found no convergence of ARPACK on the disk at {omega / (2 * math.pi):.3f} Hz, "
                f"{speed * 3.6:.1f} km/h (k = {kk}, twice)"
            ) from None
    values = shift + 1.0 / mu
    radius = float(np.abs(1.0 / mu).max()) * (1.0 - 100 * tol)
    return values, X[:n], radius


def near_axis_spectrum(
    pencil: QuadraticPencil,
    speed: float,
    band: tuple[float, float],
    *,
    k: int = 40,
    hint: Sequence[Disk] | None = None,
    max_disks: int = 60,
    top_k: int | None = 10,
    neutral: NeutralRoots | None = None,
) -> NearAxisSpectrum:
    """Every root within disks centred on the imaginary axis whose union
    covers ``i[band[0], band[1]]`` (rad/s), with the least damped roots of
    each disk refined and checked for reliability (module docstring).

    A disk whose least damped roots are ill-conditioned in plain
    coordinates is computed again in the basis that suits them
    (:func:`optimal_weight`); its raw plain-basis values are then dropped,
    keeping only the plain-basis roots that were assessed reliable.

    Parameters
    ----------
    pencil : QuadraticPencil
        In the model's coordinates (γ = 0).
    speed : float
        m/s.
    band : (float, float)
        Segment of the imaginary axis to cover, rad/s, ``0 <= lo < hi``.
    k : int
        Roots per disk.
    hint : sequence of Disk, optional
        Disks of a previous speed: their centres are tried first, which
        usually covers the band without searching.
    max_disks : int
        Give up (``covered = False``) after this many disks.
    top_k : int or None
        Roots of a first disk centred on the top of the band (None: no such
        disk).  Above the hunting roots the spectrum near the axis is
        nearly empty, so a disk there reaches far down, but its ``k``-th
        and following roots are members of a distant cluster at almost the
        same distance, on which ARPACK converges slowly with many wanted
        roots (200 cars: 3.5 s for k = 40, 0.6 s for k = 10, about the same
        radius).  Every root inside it is known all the same.
    """
    lo, hi = band
    if neutral is None:
        neutral = neutral_roots(pencil.M, pencil.K)
    raw: list[np.ndarray] = []
    disks: list[Disk] = []
    assessed: list[Root] = []
    unresolved: list[Root] = []
    work = {"runs": 0, "lu": 0}

    def first_gap() -> float:
        u = lo
        for d in sorted(disks, key=lambda d: d.omega - d.radius):
            if d.omega - d.radius <= u:
                u = max(u, d.omega + d.radius)
        return u

    def gap_end(u: float) -> float:
        """Where coverage starts again above the gap that begins at ``u``."""
        return min([d.omega - d.radius for d in disks if d.omega - d.radius > u] + [hi])

    def assess(vals: np.ndarray, vecs: np.ndarray, basis: QuadraticPencil) -> tuple[np.ndarray, list, list]:
        """Refine the least damped roots of a disk (upper half plane, within
        :data:`ASSESS_WINDOW` of its top, at most 6); return the other raw
        values and the reliable and unreliable refined roots.  The least
        damped is always refined (it judges the basis); the others only
        if they lie within the window of the axis too: the roots below the
        window are trusted to it raw, so a root further from the axis than
        the window cannot be unstable either."""
        up = np.flatnonzero(vals.imag >= -1e-9 * np.abs(vals))
        order = up[np.argsort(-vals.real[up])] if up.size else up
        floor = vals.real[order[0]] - ASSESS_WINDOW if order.size else 0.0
        top = [
            int(j) for i, j in enumerate(order) if vals.real[j] >= floor and (i == 0 or vals.real[j] >= -ASSESS_WINDOW)
        ][:6]
        good: list[Root] = []
        bad: list[Root] = []
        for j in top:
            r = refine_root(basis, speed, vals[j], vecs[:, j])
            work["lu"] += r.factorizations
            (good if r.reliable else bad).append(r)
        rest = np.delete(vals, top)
        return rest, good, bad

    kk, is_top = k, False  # the roots asked of the disk being computed, and whether it is the top one

    def arnoldi(basis: QuadraticPencil, c: float) -> tuple[np.ndarray, np.ndarray, float]:
        nonlocal kk
        work["runs"] += 1
        work["lu"] += 1
        tolerance = TOP_TOLERANCE if is_top else DISK_TOLERANCE
        if kk == 0:
            try:
                out = _arnoldi_disk(basis, speed, c, 1, tolerance, budget=TOP_PROBE_RESTARTS)
                kk = 1
                return out
            except _OverBudget:
                kk = top_k if top_k is not None else k
                work["runs"] += 1
                work["lu"] += 1
        # the top disk's nearest roots are often a distant cluster, on which
        # ARPACK converges slowly for any k: no budget
        return _arnoldi_disk(basis, speed, c, kk, tolerance, restarts=None if is_top else DISK_RESTARTS)

    centres = [(d.omega, d.gamma) for d in hint] if hint else []
    guess_r = (hi - lo) / 8
    last_gamma = 0.0  # the weight the last weighted disk needed: tried first for the next
    top_pending = top_k is not None and top_k < k and hi > lo
    restore = None  # the top disk says nothing about the next disk's radius and weight
    with single_blas_thread():
        while len(disks) < max_disks:
            if restore is not None:
                guess_r, last_gamma = restore
                restore = None
            u = first_gap()
            if u >= hi:
                break
            c, hint_gamma, kk, is_top = None, 0.0, k, False
            if top_pending:
                # the top of the band first, with few roots (``top_k``, or
                # up to the widest gap the previous speed's top disk showed)
                top_pending = False
                is_top = True
                c, kk = hi, (_top_roots(hint, top_k) if top_k is not None else k)
                restore = (guess_r, last_gamma)
                hint_gamma = next((d.gamma for d in (hint or ()) if d.omega == hi), 0.0)
            while c is None and centres:
                cand, cand_gamma = centres.pop(0)
                if cand + 0.5 * guess_r >= u and not any(abs(cand - d.omega) < 0.5 * d.radius for d in disks):
                    c, hint_gamma = cand, cand_gamma
                    break
            if c is None:
                # a gap narrower than the disk expected: centred on it, so
                # that a disk smaller than the last closes it at once
                end = gap_end(u)
                c = 0.5 * (u + end) if end - u < 1.6 * guess_r else u + 0.8 * guess_r
            if hint_gamma == 0.0:
                hint_gamma = last_gamma
            if hint_gamma != 0.0:
                # this disk needed a weighted basis at the previous speed:
                # try that basis first; its roots are the same (a similarity),
                # and its least damped ones are refined and checked as usual
                wp = pencil.weighted(hint_gamma)
                wvals, wvecs, wr = arnoldi(wp, c)
                rest, good, bad = assess(wvals, wvecs, wp)
                if not bad:
                    guess_r, last_gamma = wr, hint_gamma
                    disks.append(Disk(float(c), float(wr) * (1 - 1e-9), hint_gamma, kk, is_top, _distances(wvals, c)))
                    raw.append(rest)
                    assessed += good
                    continue
                # not the right weight any more: the basis its least damped
                # root needs now, found from this basis, before the plain one
                better = refine_reliably(wp, bad[0])
                work["lu"] += better.factorizations
                if better.reliable and better.gamma not in (0.0, hint_gamma):
                    gamma = last_gamma = better.gamma
                    wp2 = pencil.weighted(gamma)
                    vals2, vecs2, r2 = arnoldi(wp2, c)
                    rest2, good2, bad2 = assess(vals2, vecs2, wp2)
                    if not bad2:
                        guess_r = r2
                        r2 = min(wr, r2)
                        disks.append(Disk(float(c), float(r2) * (1 - 1e-9), gamma, kk, is_top, _distances(vals2, c)))
                        raw.append(rest2)
                        assessed += good + good2
                        continue
            vals, vecs, r = arnoldi(pencil, c)
            guess_r = r
            rest, good, bad = assess(vals, vecs, pencil)
            gamma = 0.0
            if bad:
                # the least damped roots here are ill-conditioned in plain
                # coordinates: redo the disk in the basis that suits them
                better = refine_reliably(pencil, bad[0])
                work["lu"] += better.factorizations
                if better.reliable and better.gamma != 0.0:
                    gamma = last_gamma = better.gamma
                    wp = pencil.weighted(gamma)
                    wvals, wvecs, wr = arnoldi(wp, c)
                    rest, wgood, bad = assess(wvals, wvecs, wp)
                    good = good + wgood
                    r = min(r, wr)
                else:
                    bad = [better] + bad[1:]
            disks.append(Disk(float(c), float(r) * (1 - 1e-9), gamma, kk, is_top, _distances(vals, c)))
            raw.append(rest)
            assessed += good
            unresolved += bad
    good = _dedupe_roots(assessed)
    rest = np.concatenate(raw) if raw else np.zeros(0, complex)
    for g in good:  # the same root seen raw by a neighbouring disk
        rest = rest[np.abs(rest - g.value) > 1e-6 * max(1.0, abs(g.value))]
    rest = _dedupe_values(rest)
    values = np.concatenate([np.array([g.value for g in good], complex), rest])
    slopes = np.concatenate([np.array([g.slope.real for g in good]), np.full(rest.size, np.nan)])
    is_neutral = neutral.mask(values, pencil.damping(speed))
    good = [g for g, z in zip(good, is_neutral[: len(good)]) if not z]
    unresolved = [r for r in unresolved if not abs(r.value) <= neutral.bound]
    return NearAxisSpectrum(
        float(speed),
        values,
        slopes,
        good,
        _dedupe_roots(unresolved),
        disks,
        (lo, hi),
        first_gap() >= hi,
        work["runs"],
        work["lu"],
        is_neutral,
    )


def _distances(values: np.ndarray, omega: float) -> tuple[float, ...]:
    """Sorted distances of ``values`` from ``1j*omega``."""
    return tuple(float(x) for x in np.sort(np.abs(values - 1j * omega)))


def _dedupe_roots(roots: list[Root]) -> list[Root]:
    """One Root per eigenvalue, the most accurate."""
    out: list[Root] = []
    for r in sorted(roots, key=lambda r: r.error):
        if all(abs(r.value - o.value) > 1e-7 * max(1.0, abs(r.value)) for o in out):
            out.append(r)
    return out


def _dedupe_values(values: np.ndarray) -> np.ndarray:
    """Merge the raw values that two overlapping disks both found."""
    out: list[complex] = []
    for z in values[np.argsort(values.real)]:
        if not out or all(abs(z - o) > 1e-7 * max(1.0, abs(z)) for o in out[-8:]):
            out.append(complex(z))
    return np.array(out, complex)


#: A crossing is settled when a Newton step on ``Re s(V)`` is below the
#: tolerance divided by this: far below the tolerance, so that the speed
#: returned does not depend on the path the root was followed by (down
#: from an unstable grid speed, or up from a stable one), and one Newton
#: step beyond the tolerance/50 the dense search stops at (the steps
#: converge quadratically).
CROSSING_SETTLED = 2000.0


def _descend(
    pencil: QuadraticPencil, root: Root, lo: float, tol: float, counts: dict, hi: float = math.inf
) -> tuple[str, Root]:
    """Follow ``root`` in speed to its crossing by Newton steps on
    ``Re s(V)`` (each a refinement in the root's own basis, steps at most
    50 km/h so that the predicted root stays the nearest): down from an
    unstable root, up from a stable one.

    Returns ``("crossing", root near the crossing)``, ``("below", root at
    lo)`` when it is still unstable at ``lo``, or ``("above", root at hi)``
    when it is still stable at ``hi``.
    """
    max_step = 50.0 / 3.6
    for _ in range(40):
        slope = root.slope.real
        if not (np.isfinite(slope) and slope > 0):
            # a stable root followed up towards ``hi`` keeps going up; otherwise down
            nxt = root.speed + max_step if (root.value.real < 0 and hi < math.inf) else root.speed - max_step
        else:
            nxt = root.speed - root.value.real / slope
        nxt = min(max(nxt, root.speed - max_step, lo), root.speed + max_step, hi)
        if abs(nxt - root.speed) < tol / CROSSING_SETTLED:
            return "crossing", root
        basis = pencil.weighted(root.gamma)
        new = refine_root(basis, nxt, root.value + root.slope * (nxt - root.speed), root.right, root.left)
        counts["partial"] += 1
        if not new.reliable:
            new = refine_reliably(basis, new)
        root = new
        if nxt == lo and root.value.real >= 0:
            return "below", root
        if nxt == hi and root.value.real < 0:
            return "above", root
    return "crossing", root


def sparse_critical_search(
    model: Any, lo: float, hi: float, tol: float, band_hz: tuple[float, float] | None, scan_step: float
) -> Finding:
    """The sparse critical-speed search of :func:`railstab.critical_speed`.

    1. Near-axis spectrum (:func:`near_axis_spectrum`) at ``lo``: an
       unstable root there gives ``"unstable_at_lower_end"``.  Then up the
       coarse grid of spacing at most ``scan_step`` (the dense search's)
       to the first speed with an unstable root; none up to ``hi``: the
       outcome is ``"stable"``.  Before each grid speed's spectrum, the
       :data:`PREDICTED_ROOTS` roots of the last (stable) one whose tangent
       in ``1/V`` predicts the earliest crossing are followed up towards
       it (:func:`_descend`): a root that crosses on the way is taken to
       step 3 directly, and the spectrum at the first unstable grid speed
       is not computed.  The prediction saves work only; what is returned
       is verified in steps 3 and 4 whichever way its root was found.
    2. Every assessed unstable root of that speed is followed down to its
       crossing (:func:`_descend`, one-root refinements) and the lowest
       crossing ``r`` is kept.  A crossing is settled when the Newton step
       is below ``tol``/:data:`CROSSING_SETTLED`, so that the speed does
       not depend on the way the root was followed.
    3. At ``V_c = r − tol/8`` one disk centred on that root's frequency
       (its cluster) is searched first; if roots there are still unstable,
       they are followed down in turn (step 2).  Otherwise ``V_c`` is
       verified stable on the whole near-axis spectrum and ``V_c + tol``
       unstable by the followed root; if the full spectrum shows another
       unstable root, back to step 2.
    4. A grid speed below ``V_c`` not checked yet is checked in turn; a
       root unstable at one of them (a window that closes again below
       ``V_c``) is followed down, back to step 2.

    The neutral roots (:mod:`railstab.neutral`) are never taken for
    unstable ones.  A search that cannot cover the band or does not settle
    raises :class:`SparseSearchFailed`, and :func:`railstab.critical_speed`
    then uses the dense method.

    What it cannot see is said in the returned warnings: roots outside the
    covered band, and unstable windows that open and close again between
    the speeds checked.
    """
    pencil = QuadraticPencil.from_model(model, sparse=True)
    neutral = neutral_roots(pencil.M, pencil.K)

    def band_at(v: float) -> tuple[float, float]:
        """The band (Hz) at speed ``v``: the caller's, or the default for ``v``."""
        return band_hz if band_hz is not None else default_band_hz(model, v)

    counts = {"sparse_spectra": 0, "partial": 0, "arnoldi_runs": 0, "factorizations": 0}
    warnings = [
        f"sparse search: roots were searched only near the imaginary axis between {band_at(lo)[0]:g} and "
        f"{band_at(hi)[1]:g} Hz (at most); a root crossing outside this band would be missed",
    ]
    hint: list = []
    # roots per disk, measured (idle 2-core machine, one BLAS thread): a
    # disk's Arnoldi cost is set by ARPACK's orthogonalisation, which grows
    # with k, while its radius grows slowly with k inside a cluster and
    # hardly at all where the nearest roots are a distant cluster (200 cars,
    # 233 km/h, 0.93 Hz: radius 1.526 with k = 16 in 0.22 s, 1.680 with
    # k = 40 in 0.38 s).  Whole search, 200 cars: 11.1 s with 24, 12.7 s with
    # 16, 14.0 s with 40, once gaps are closed by a disk centred on them.
    k = ROOTS_PER_DISK if ROOTS_PER_DISK else 24

    def spectrum(v: float) -> NearAxisSpectrum:
        nonlocal hint
        f_lo, f_hi = band_at(v)
        s = near_axis_spectrum(pencil, v, (2 * math.pi * f_lo, 2 * math.pi * f_hi), k=k, hint=hint, neutral=neutral)
        counts["sparse_spectra"] += 1
        counts["arnoldi_runs"] += s.arnoldi_runs
        counts["factorizations"] += s.factorizations
        hint = s.disks
        if not s.covered:
            raise SparseSearchFailed(f"could not cover the band {f_lo:g}-{f_hi:g} Hz at {v * 3.6:.1f} km/h")
        for r in s.unresolved:
            if r.value.real > -0.1:
                warnings.append(
                    f"at {v * 3.6:.1f} km/h a root near {r.value:.4f} 1/s is ill-conditioned in every basis "
                    f"tried (estimated error {r.error:.1e} 1/s)"
                )
        return s

    def top_unstable(s: NearAxisSpectrum) -> Root | None:
        """The unstable root predicted (tangent in u = 1/V) to cross first:
        following it down saves re-verifications."""
        unstable = [r for r in s.assessed if r.value.real >= 0.0]
        if not unstable:
            return None

        def predicted(r: Root) -> float:
            g = -(r.speed**2) * r.slope.real  # d Re/du
            if not (np.isfinite(g) and g < 0):
                return r.speed
            return 1.0 / (1.0 / r.speed - r.value.real / g)

        return min(unstable, key=predicted)

    def found(outcome: str, speed: float | None, bracket, root: Root) -> Any:
        return Finding(
            outcome, "sparse", speed, bracket, root.speed, root.value, root.displacement(pencil), dict(counts), warnings
        )

    def unstable(s: NearAxisSpectrum) -> list:
        return [r for r in s.assessed if r.value.real >= 0.0]

    def local_unstable(v: float, root: Root) -> list:
        """The unstable roots of one disk at ``v`` centred on ``root``'s
        frequency, in its basis: the other members of its cluster.  Not a
        certification (the disk covers little of the band); it only saves
        certifying a speed where the cluster is visibly still unstable."""
        w = abs(root.value.imag)
        s = near_axis_spectrum(
            pencil, v, (w - 1e-9 * max(1.0, w), w), k=k, hint=[Disk(w, 0.0, root.gamma, k)], top_k=None, neutral=neutral
        )
        counts["partial"] += 1
        counts["arnoldi_runs"] += s.arnoldi_runs
        counts["factorizations"] += s.factorizations
        return unstable(s)

    grid = np.linspace(lo, hi, max(2, int(math.ceil((hi - lo) / scan_step - 1e-9))) + 1)

    def predicted_crossing(s: NearAxisSpectrum, below: float) -> Root | None:
        """A root of the stable spectrum ``s`` followed up in speed to its
        crossing under ``below``: of the assessed roots whose tangent in
        ``u = 1/V`` reaches the axis under ``PREDICTION_REACH`` times
        ``below``, the :data:`PREDICTED_ROOTS` predicted to cross first are
        followed (:func:`_descend`); the lowest crossing, or None."""
        rising = []
        for r in s.assessed:
            g = -(r.speed**2) * r.slope.real  # d Re s/du
            if np.isfinite(g) and g < 0 and r.value.real < 0:
                u = 1.0 / r.speed - r.value.real / g
                if u > 0 and 1.0 / u < PREDICTION_REACH * below:
                    rising.append((1.0 / u, r))
        best = None
        for _, r in sorted(rising, key=lambda t: t[0])[:PREDICTED_ROOTS]:
            where, r = _descend(pencil, r, s.speed, tol, counts, hi=below)
            if where == "crossing" and r.speed < below - tol and (best is None or r.speed < best.speed):
                best = r
        return best

    def unstable_on_grid(below: float) -> list:
        """The unstable roots at the lowest grid speed under ``below`` not yet
        checked where any are (the speeds under it are then stable)."""
        for v in grid:
            if v >= below - tol:
                break
            if v in checked:
                continue
            checked.add(v)
            roots = unstable(spectrum(v))
            if roots:
                return roots
        return []

    def lowest_crossing(roots: list) -> tuple[str, Root]:
        """Follow every root down to its crossing; the lowest (cheap:
        one-root refinements), or ``"below"`` as soon as one is unstable at
        ``lo``."""
        best = None
        for r in roots:
            where, r = _descend(pencil, r, lo, tol, counts)
            if where == "below":
                return where, r
            if best is None or r.speed < best.speed:
                best = r
        if best is None:
            raise SparseSearchFailed("had no unstable root to follow down")
        return "crossing", best

    with single_blas_thread():
        if neutral.diverging:
            # a real root is unstable at every speed, wherever it is: the dense
            # search finds and reports it at the lower end in one solve
            raise SparseSearchFailed("found det K < 0, a static divergence at every speed")
        # the lower end first: a model already unstable there needs no more
        s_lo = spectrum(lo)
        if unstable(s_lo):
            return found("unstable_at_lower_end", None, None, max(unstable(s_lo), key=lambda r: r.value.real))
        checked = {lo}
        # up the grid, as the dense search goes: the first unstable grid speed
        # gives the roots to follow down, and every grid speed below it is
        # stable.  Before the spectrum of the next grid speed, the roots the
        # last one predicts to cross first are followed up to it: one that
        # crosses on the way gives the crossing to verify, and the spectrum
        # at the first unstable grid speed is not needed (the verification
        # below is the same whichever way the root was found)
        last = s_lo
        for v in grid[1:]:
            crossing = predicted_crossing(last, v)
            if crossing is not None:
                candidates = [crossing]
                break
            last = spectrum(v)
            checked.add(v)
            candidates = unstable(last)
            if candidates:
                break
        else:
            warnings.append(
                f"stability was checked on a grid of {len(grid)} speeds only; an unstable window between "
                "them would be missed"
            )
            best = max(last.assessed, key=lambda r: r.value.real)
            return found("stable", None, None, best)
        for _ in range(16):
            where, root = lowest_crossing(candidates)
            if where == "below":
                return found("unstable_at_lower_end", None, None, root)
            v_s = max(lo, root.speed - tol / 8)
            v_u = v_s + tol
            basis = pencil.weighted(root.gamma)
            up = refine_root(basis, v_u, root.value + root.slope * (v_u - root.speed), root.right, root.left)
            counts["partial"] += 1
            if not up.value.real > 0:
                candidates = [up]
                continue
            others = local_unstable(v_s, root)
            if others:
                candidates = others
                continue
            s_s = spectrum(v_s)
            others = unstable(s_s)
            if others:
                candidates = others
                continue
            # a root unstable lower down, in a window that closes again
            # below v_s, shows on the grid (up to windows narrower than it)
            others = unstable_on_grid(v_s)
            if others:
                candidates = others
                continue
            at = refine_root(basis, v_s, root.value + root.slope * (v_s - root.speed), root.right, root.left)
            counts["partial"] += 1
            warnings.append(
                f"sparse search: stability below the critical speed was checked on a grid of spacing "
                f"{(grid[1] - grid[0]) * 3.6:.0f} km/h; an unstable window narrower than it could be missed"
            )
            return found("critical", v_s, (v_s, v_u), at)
    raise SparseSearchFailed("did not settle on a verified crossing in 16 rounds")
