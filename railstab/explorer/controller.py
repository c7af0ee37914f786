"""The explorer's state and computations, without widgets or figures.

:class:`Analyses` holds what the explorer knows: for each parameter set and
number of cars (the *key*) the model and its critical speed, for each key and
slider speed the modes, for each key the root locus.  Every result comes from
:mod:`railstab.analysis`; nothing here is physics.  The caches are bounded
(least recently used first out) so that going back to a setting is instant
without the memory growing.

:class:`Jobs` runs computations off the kernel's event loop and drops stale
work: a job is tagged with the *generation* of the slider state it was
started for, and its answer is shown only if no slider has moved since.  One
result job runs at a time; moves that arrive while it runs start nothing, and
when it finishes the latest state is computed (if it is not known already), so
a burst of moves costs at most two searches, not one per move.  One worker
thread runs every job, one at a time (see :class:`Jobs`).
"""

from __future__ import annotations

import asyncio
import math
import time
import warnings
from collections import OrderedDict
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from ..analysis import KMH, CriticalSpeedResult, ModalResult, RootLocus, critical_speed, modes, ms, root_locus
from ..models import LateralModel
from ..parameters import Parameters

__all__ = ["SliderSpec", "SLIDERS", "Key", "Computed", "Analyses", "Jobs"]

Key = tuple[Parameters, "int | None"]


@dataclass(frozen=True)
class SliderSpec:
    """One slider of the explorer.

    Attributes
    ----------
    description : str
        Shown next to the slider, with the unit.
    minimum, maximum, step : float
        Range and step, in the unit of the description.
    readout_format : str
        d3-format of the slider's number (``".3s"``: SI prefixes).
    parameters : tuple of str
        The :class:`~railstab.parameters.Parameters` fields it sets (all to
        the slider's value); empty for the speed and the number of cars.
    """

    description: str
    minimum: float
    maximum: float
    step: float
    readout_format: str
    parameters: tuple[str, ...]


# Ranges cover the paper's parameter studies (Figures 3, 4, 6, 9, 10) around
# Table 2's values; a Parameters value outside a range widens it.
SLIDERS: dict[str, SliderSpec] = {
    "lam": SliderSpec("λ conicity (–)", 0.005, 0.08, 0.0005, ".4f", ("lam",)),
    "C_jt": SliderSpec("C_jt car-truck yaw damping (N·m·s/rad)", 0.0, 1.2e6, 1e4, ".3s", ("C_jtf", "C_jtm")),
    "C_sy": SliderSpec("C_sy joint-truck lateral damping (N·s/m)", 0.0, 4e5, 2.5e3, ".3s", ("C_sy",)),
    "k_sy": SliderSpec("k_sy joint-truck lateral stiffness (N/m)", 0.0, 1.5e6, 1e4, ".3s", ("k_sy",)),
    "k_py": SliderSpec("k_py primary lateral stiffness (N/m)", 0.0, 2e7, 1e4, ".3s", ("k_py",)),
    "speed_kmh": SliderSpec("V speed (km/h)", 50.0, 600.0, 5.0, ".0f", ()),
    "n_cars": SliderSpec("n cars (–)", 1, 12, 1, "d", ()),
}


def _one_blas_thread() -> Any:
    """BLAS limited to one thread for a whole job, by threadpoolctl in the
    thread that computes.  The analysis limits BLAS itself, but measured in
    the explorer's worker thread on the shared two-core machine, a ten-car
    search took 0.5-11 s with that alone and 0.09 s inside this."""
    return threadpool_limits(limits=1, user_api="blas")


@dataclass
class Computed:
    """What one job computed for a key and a slider speed (m/s): the pieces
    that were not cached when it started, seconds spent in each, and the
    Python warnings the analysis raised."""

    key: Any
    speed: float
    analysed: tuple[LateralModel, CriticalSpeedResult] | None = None
    modal: ModalResult | None = None
    seconds: dict[str, float] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()


class Analyses:
    """Bounded caches of models, critical speeds, modes and root loci.

    Parameters
    ----------
    factory : callable
        ``factory(params, n_cars) -> LateralModel``.
    speed_range_kmh : (float, float)
        Search range of the critical speed, km/h.
    locus_speeds_kmh : ndarray
        Speeds of the root locus, km/h.
    cache_size : int
        Entries kept in each cache.

    Notes
    -----
    :meth:`compute` may run in a worker thread: it only reads the caches
    (single dictionary look-ups, atomic in CPython) and returns what it
    computed; :meth:`store` writes, on the thread that owns the explorer.
    """

    def __init__(
        self,
        factory: Callable[[Parameters, int | None], LateralModel],
        speed_range_kmh: tuple[float, float],
        locus_speeds_kmh: np.ndarray,
        cache_size: int = 32,
    ) -> None:
        if int(cache_size) < 1:
            raise ValueError(f"cache_size = {cache_size!r} is not allowed; at least 1 is needed")
        self.factory = factory
        self.speed_range_kmh = speed_range_kmh
        self.locus_speeds_kmh = locus_speeds_kmh
        self.cache_size = int(cache_size)
        self.results: OrderedDict[Any, tuple[LateralModel, CriticalSpeedResult]] = OrderedDict()
        self.modal: OrderedDict[Any, ModalResult] = OrderedDict()
        self.loci: OrderedDict[Any, RootLocus] = OrderedDict()
        self.warnings: OrderedDict[Any, tuple[str, ...]] = OrderedDict()
        self.seconds_per_solve: dict[int, float] = {}
        self.counts = {"critical_speed": 0, "modes": 0, "root_locus": 0}

    # --- look-ups ------------------------------------------------------------

    def knows(self, key: Any, speed: float) -> bool:
        """True when the result of ``key`` and its modes at ``speed`` are cached."""
        return key in self.results and (key, speed) in self.modal

    def _remember(self, cache: OrderedDict, key: Any, value: Any) -> Any:
        cache[key] = value
        cache.move_to_end(key)
        while len(cache) > self.cache_size:
            cache.popitem(last=False)
        return value

    # --- computing ----------------------------------------------------------

    def compute(self, key: Any, speed: float) -> Computed:
        """Compute what is missing for ``key`` at ``speed`` (m/s); thread-safe
        towards the owner thread, which may look things up meanwhile.  The
        Python warnings raised meanwhile are recorded (``warnings`` of the
        answer); ``warnings.catch_warnings`` is process-wide, so a warning
        another thread raises during the job is recorded too."""
        out = Computed(key, speed)
        # one BLAS thread for the whole job, set in the thread that computes
        # (see _one_blas_thread)
        with _one_blas_thread(), warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            analysed = self.results.get(key)
            if analysed is None:
                params, n = key
                model = self.factory(params, n)
                t0 = time.perf_counter()
                # v * KMH, as analysis.DEFAULT_SPEED_RANGE is written, so that
                # the default range gives bit for bit rs.critical_speed(model)
                result = critical_speed(model, tuple(v * KMH for v in self.speed_range_kmh))
                out.seconds["critical_speed"] = time.perf_counter() - t0
                analysed = out.analysed = (model, result)
            if self.modal.get((key, speed)) is None:
                t0 = time.perf_counter()
                out.modal = modes(analysed[0], speed)
                out.seconds["modes"] = time.perf_counter() - t0
        out.warnings = tuple(dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught))
        return out

    def store(self, computed: Computed) -> None:
        """Keep what :meth:`compute` returned (on the owner thread)."""
        key = computed.key
        if computed.analysed is not None:
            self._remember(self.results, key, computed.analysed)
            self._remember(self.warnings, key, computed.warnings)
            self.counts["critical_speed"] += 1
        elif computed.warnings:
            old = self.warnings.get(key, ())
            self._remember(self.warnings, key, tuple(dict.fromkeys(old + computed.warnings)))
        if computed.modal is not None:
            self._remember(self.modal, (key, computed.speed), computed.modal)
            self.counts["modes"] += 1
            model = (computed.analysed or self.results[key])[0]
            self.seconds_per_solve[model.n_dof] = computed.seconds["modes"]

    def get(self, key: Any, speed: float) -> tuple[LateralModel, CriticalSpeedResult, ModalResult]:
        """Model, critical speed and modes at ``speed``, computed now if not
        cached (on the owner thread)."""
        if not self.knows(key, speed):
            self.store(self.compute(key, speed))
        self.results.move_to_end(key)
        self.modal.move_to_end((key, speed))
        model, result = self.results[key]
        return model, result, self.modal[(key, speed)]

    def result_warnings(self, key: Any) -> tuple[str, ...]:
        """The critical speed's own warnings, then the Python warnings raised
        while computing for ``key``, each once."""
        result = self.results[key][1]
        return tuple(dict.fromkeys(tuple(result.warnings) + self.warnings.get(key, ())))

    def compute_locus(self, key: Any, model: LateralModel) -> tuple[RootLocus, float]:
        """The root locus of ``model`` and the seconds it took (any thread)."""
        t0 = time.perf_counter()
        with _one_blas_thread():
            locus = root_locus(model, [ms(float(v)) for v in self.locus_speeds_kmh])
        return locus, time.perf_counter() - t0

    def store_locus(self, key: Any, locus: RootLocus, seconds: float) -> RootLocus:
        self.counts["root_locus"] += 1
        self.seconds_per_solve[locus.eigenvalues.shape[1] // 2] = seconds / locus.speeds.size
        return self._remember(self.loci, key, locus)

    def locus(self, key: Any) -> RootLocus:
        """The root locus of ``key``, computed now if not cached."""
        if key not in self.loci:
            self.store_locus(key, *self.compute_locus(key, self.results[key][0]))
        self.loci.move_to_end(key)
        return self.loci[key]

    def estimated_locus_seconds(self, n_dof: int) -> float:
        """Estimated cost (s) of a root locus for ``n_dof`` coordinates: one
        eigen-solve with vectors, as last measured, per locus speed; an
        unmeasured size scales the nearest measured one as n³."""
        per = self.seconds_per_solve.get(n_dof)
        if per is None:
            if not self.seconds_per_solve:
                return math.inf
            m, t = min(self.seconds_per_solve.items(), key=lambda kv: abs(kv[0] - n_dof))
            per = t * (n_dof / m) ** 3
        return per * self.locus_speeds_kmh.size


class Jobs:
    """The explorer's worker thread, with stale work dropped.

    ``generation`` counts slider states; :meth:`advance` starts a new one.
    :meth:`run` computes in a worker and calls ``done(generation, value)`` on
    the event loop's thread; the caller compares the generation with the
    current one to know whether the answer is stale.

    There is one worker thread, and jobs run one after the other: two
    CPU-bound Python threads (or one and the kernel drawing) take turns at
    the GIL, and on a loaded machine each turn waits for the operating system
    to schedule the other thread -- measured in the browser on the shared
    two-core machine, a root locus computed while the kernel drew the other
    panels delayed their frames by 0.5-1 s.  ``lane`` names the kind of job
    (``busy[lane]`` counts the jobs of that kind queued or running; a lane
    is not a thread of its own).
    """

    def __init__(self) -> None:
        self.generation = 0
        self._executor: ThreadPoolExecutor | None = None
        self.busy: dict[str, int] = {}

    def advance(self) -> int:
        self.generation += 1
        return self.generation

    @staticmethod
    def loop() -> asyncio.AbstractEventLoop | None:
        """The running event loop (a Jupyter kernel's), or None (a script)."""
        try:
            return asyncio.get_running_loop()
        except RuntimeError:
            return None

    def run(
        self,
        lane: str,
        loop: asyncio.AbstractEventLoop,
        work: Callable[[], Any],
        done: Callable[[int, Any], None],
        skip: Callable[[], bool] | None = None,
    ) -> None:
        """Run ``work()`` in lane ``lane``; ``done(generation, value or
        exception)`` follows on ``loop``.  ``skip()``, checked when the job
        starts, drops it unrun (``done`` is then called with None)."""
        generation = self.generation
        if self._executor is None:
            self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="railstab-explorer")
        self.busy[lane] = self.busy.get(lane, 0) + 1

        def job() -> None:
            value: Any
            try:
                value = None if skip is not None and skip() else work()
            except Exception as exc:  # noqa: BLE001 - handed to done() on the loop
                value = exc
            loop.call_soon_threadsafe(self._finish, lane, done, generation, value)

        self._executor.submit(job)

    def _finish(self, lane: str, done: Callable[[int, Any], None], generation: int, value: Any) -> None:
        self.busy[lane] -= 1
        done(generation, value)

    @property
    def started(self) -> bool:
        return self._executor is not None

    def close(self) -> None:
        if self._executor is not None:
            self._executor.shutdown(wait=False, cancel_futures=True)
            self._executor = None
