"""Plots of the paper's studies: mode shape along the train (Figure 2),
critical speed against a parameter (Figures 3–13), consist length, the
yaw-connection and mass cases, and a sensitivity (tornado) chart.

Every function takes the result objects of :mod:`railstab.studies` and
computes nothing but the drawing.  Without ``ax`` a new
:class:`matplotlib.figure.Figure` is made directly, not through
``pyplot``: no GUI backend is involved, so the functions work in a headless
run (``railstab reproduce`` writes PNGs with ``fig.savefig``) and a returned
figure still shows inline in Jupyter.  Pass ``ax`` (e.g. from
``plt.subplots()``) to draw into an interactive figure instead.

Examples
--------
>>> from railstab import studies as st
>>> from railstab.plotting import studies as ps
>>> sweep = st.figure_sweep("k_sy", n_cars=3, quick=True)          # doctest: +SKIP
>>> fig = ps.plot_figure_sweep(st.FIGURES["k_sy"], sweep)          # doctest: +SKIP
>>> fig.savefig("k_sy.png")                                        # doctest: +SKIP
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter

from ..analysis import CriticalSpeedResult, SweepResult
from ..parameters import parameter_info
from ..studies import Case, FigureStudy, Optimum, Sensitivity

__all__ = [
    "plot_figure_sweep",
    "plot_consist_length",
    "plot_cases",
    "plot_tornado",
    "parameter_label",
    "scaled_unit",
]

SPEED_LABEL = "critical speed (km/h)"

_PREFIXES = {3: "k", 6: "M", 9: "G"}


def scaled_unit(unit: str, exponent: int) -> str:
    """``unit`` scaled by ``10**exponent``, for an axis label.

    Units that start with the newton take an SI prefix (``"N·m/rad"``, 6 ->
    ``"MN·m/rad"``); any other unit, or an exponent without a prefix, gets a
    power of ten (``"kg"``, 3 -> ``"10³ kg"``).

    Parameters
    ----------
    unit : str
        SI unit as in :func:`railstab.parameter_info` (``"1"`` for a ratio).
    exponent : int
        A multiple of 3 from :func:`_axis_exponent`, or 0.

    Returns
    -------
    str
    """
    if exponent == 0:
        return unit
    if exponent in _PREFIXES and re.match(r"N(?![a-z])", unit):
        return _PREFIXES[exponent] + unit
    power = str(exponent).translate(str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹"))
    return f"10{power}" if unit == "1" else f"10{power} {unit}"


def _axis_exponent(values: Sequence[float]) -> int:
    """The multiple of 3 that brings the largest |value| into [1, 1000)."""
    finite = np.abs(np.asarray(values, dtype=float))
    finite = finite[np.isfinite(finite) & (finite > 0)]
    if not finite.size:
        return 0
    exponent = 3 * math.floor(math.log10(float(finite.max())) / 3)
    return exponent if exponent >= 3 else 0


def _set_scaled_xaxis(ax: Axes, symbol: str, unit: str, values: Sequence[float]) -> None:
    """Linear x axis in SI data, ticks and label in a scaled unit: no offset text ("1e6") that
    could collide with the label; the scale is in the unit."""
    exponent = _axis_exponent(values)
    ax.set_xlabel(f"{symbol} ({scaled_unit(unit, exponent)})")
    scale = 10.0**exponent
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v / scale:.6g}"))


def parameter_label(name: str) -> str:
    """``"d_r, distance from truck cg to rear wheelset (m)"``: name, meaning and unit of a parameter.

    Parameters
    ----------
    name : str
        A field of :class:`railstab.Parameters`.

    Returns
    -------
    str
        The description is :func:`railstab.parameter_info`'s ``doc`` without
        its parenthetical remarks.

    Raises
    ------
    ValueError
        If ``name`` is not a parameter.
    """
    info = {row["name"]: row for row in parameter_info()}
    if name not in info:
        raise ValueError(f"name = {name!r} is not a railstab parameter; allowed: {', '.join(info)}")
    doc = re.sub(r"\s*\([^)]*\)", "", info[name]["doc"]).strip()
    return f"{name}, {doc} ({info[name]['unit']})"


def _axes(ax: Axes | None, size: tuple[float, float] = (6.4, 4.0)) -> tuple[Figure, Axes]:
    if ax is not None:
        return ax.figure, ax  # type: ignore[return-value]
    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.add_subplot()


def plot_figure_sweep(
    study: FigureStudy,
    sweep: SweepResult,
    *,
    baseline_value: float | None = None,
    optimum: Optimum | None = None,
    paper_points: Sequence[tuple[float, float]] = (),
    extra: Mapping[str, SweepResult] | None = None,
    ax: Axes | None = None,
) -> Figure:
    """One of Figures 3–13: critical speed against the study's parameter.

    Parameters
    ----------
    study : FigureStudy
    sweep : SweepResult
    baseline_value : float, optional
        Marked with a vertical line (Table 2's value).
    optimum : Optimum, optional
        Marked with a star.
    paper_points : sequence of (value, km/h)
        The paper's numbers, where it gives any.
    extra : mapping of label to SweepResult
        Further curves over the same parameter (e.g. λ = Δ = Γ).
    """
    fig, ax = _axes(ax)
    x = np.asarray(sweep.values, dtype=float)
    ax.plot(x, sweep.speeds_kmh, "o-", color="tab:blue", markersize=4, label="railstab")
    for (label, other), color in zip((extra or {}).items(), ("tab:green", "tab:purple", "tab:brown"), strict=False):
        ax.plot(other.values, other.speeds_kmh, "s--", color=color, markersize=4, label=label)
    if baseline_value is not None:
        ax.axvline(baseline_value, color="0.5", linestyle=":", linewidth=1, label="Table 2 value")
    if optimum is not None and optimum.result.found:
        ax.plot([optimum.value], [optimum.speed_kmh], "*", color="tab:red", markersize=12, label="optimum (optimiser)")
    if paper_points:
        px, pv = zip(*paper_points, strict=True)
        ax.plot(px, pv, "x", color="black", markersize=8, mew=2, label="paper")
    if study.log:
        ax.set_xscale("log")
        ax.set_xlabel(study.label)
    else:
        shown = [*x, *(v for v, _ in paper_points), *(baseline_value,) * (baseline_value is not None)]
        _set_scaled_xaxis(ax, study.symbol, study.unit, shown)
    ax.set_ylabel(SPEED_LABEL)
    ax.set_title(f"Figure {study.figure}: {study.caption}", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def plot_consist_length(
    cars: Sequence[int],
    results: Sequence[CriticalSpeedResult],
    *,
    paper: tuple[int, float] | None = None,
    ax: Axes | None = None,
) -> Figure:
    """Critical speed against the number of cars; ``paper`` = (cars, km/h)."""
    fig, ax = _axes(ax)
    v = [r.speed_kmh if r.found else np.nan for r in results]
    ax.plot(cars, v, "o-", color="tab:blue", label="railstab")
    if paper is not None:
        ax.plot([paper[0]], [paper[1]], "x", color="black", markersize=8, mew=2, label="paper (10 cars)")
    ax.set_xlabel("number of cars (1)")
    ax.set_ylabel(SPEED_LABEL)
    ax.set_xticks(list(cars))
    ax.set_title("Critical speed against consist length", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def plot_cases(cases: Sequence[Case], *, baseline_kmh: float | None = None, ax: Axes | None = None) -> Figure:
    """Bars of railstab's critical speed for each case, the paper's beside it."""
    fig, ax = _axes(ax, (7.0, 4.0))
    pos = np.arange(len(cases))
    ours = [c.speed_kmh if c.result.found else np.nan for c in cases]
    paper = [c.paper_kmh if c.paper_kmh is not None else np.nan for c in cases]
    ax.bar(pos - 0.2, ours, 0.4, color="tab:blue", label="railstab")
    ax.bar(pos + 0.2, paper, 0.4, color="0.6", label="paper")
    if baseline_kmh is not None:
        ax.axhline(baseline_kmh, color="tab:red", linestyle=":", label="railstab baseline")
    ax.set_xticks(pos, [c.key for c in cases], fontsize=8)
    ax.set_ylabel(SPEED_LABEL)
    ax.set_title("Yaw-connection and mass cases", fontsize=10)
    ax.legend(fontsize=8)
    return fig


def plot_tornado(sensitivity: Sensitivity, *, top: int = 15, ax: Axes | None = None) -> Figure:
    """Elasticities ``dV_c/dp · p/V_c`` of the ``top`` most influential parameters.

    Each bar is labelled with the parameter's name, meaning and unit
    (:func:`parameter_label`); blue bars raise the critical speed with the
    parameter, red ones lower it.
    """
    fig, ax = _axes(ax, (9.0, 0.32 * top + 1.4))
    idx = sensitivity.ranked()[:top][::-1]
    e = sensitivity.elasticities[idx]
    ax.barh(np.arange(len(idx)), e, color=["tab:blue" if v > 0 else "tab:red" for v in e])
    ax.set_yticks(np.arange(len(idx)), [parameter_label(sensitivity.names[i]) for i in idx], fontsize=8)
    ax.axvline(0.0, color="0.3", linewidth=0.8)
    ax.set_xlabel("elasticity dV_c/dp · p/V_c (1): % change of V_c per 1 % change of p")
    ax.set_title(f"Sensitivity of the critical speed at {sensitivity.result.speed_kmh:.1f} km/h", fontsize=10)
    ax.grid(True, axis="x", alpha=0.3)
    return fig
