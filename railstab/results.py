"""Result objects of the analysis functions, and their JSON forms.

Every result is a frozen dataclass with ``to_dict()`` (plain JSON-ready
values: complex numbers as ``[re, im]`` pairs, speeds in m/s and km/h) and
``from_dict()``, which reads that form back, so a stored result can be
reloaded and compared.  Results that come from a model carry its
description and the full parameter set (``provenance``) and record the
railstab version in their JSON form, so that any stored result can be traced
and rerun.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "KMH",
    "kmh",
    "ms",
    "OUTCOMES",
    "ModalResult",
    "RootLocus",
    "CriticalSpeedResult",
    "SweepResult",
    "frequency_damping",
    "provenance_of",
]

KMH = 1.0 / 3.6  # one km/h in m/s


def _pairs(values: np.ndarray) -> list:
    """Complex array -> nested lists of ``[re, im]`` pairs (any shape)."""
    values = np.asarray(values, dtype=complex)
    return np.stack([values.real, values.imag], axis=-1).tolist()


def _complex(pairs: Any) -> np.ndarray:
    """Inverse of :func:`_pairs`."""
    a = np.asarray(pairs, dtype=float)
    if a.size == 0:
        return np.zeros(a.shape[:-1] if a.ndim > 1 else (0,), dtype=complex)
    return a[..., 0] + 1j * a[..., 1]


def _version() -> str:
    from . import __version__

    return __version__



def kmh(speed_ms: float) -> float:
    """m/s to km/h."""
    return speed_ms * 3.6


def ms(speed_kmh: float) -> float:
    """km/h to m/s."""
    return speed_kmh / 3.6


def frequency_damping(eigenvalues: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies ``|Im s|/2π`` (Hz) and damping ratios ``−Re s/|s|`` (0 at s = 0)."""
    size = np.abs(eigenvalues)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(size > 0, -eigenvalues.real / np.where(size > 0, size, 1.0), 0.0)
    return np.abs(eigenvalues.imag) / (2 * math.pi), zeta


@dataclass(frozen=True)
class ModalResult:
    """All modes of a model at one speed, sorted by decreasing real part.

    Attributes
    ----------
    speed : float
        Forward speed, m/s.
    eigenvalues : ndarray of complex, shape (2n,)
        Roots ``s`` of ``det(s² M + s C + K) = 0``, 1/s.
    frequencies_hz, damping_ratios : ndarray
        ``|Im s|/2π`` (Hz) and ``−Re s/|s|``.
    shapes : ndarray of complex, shape (n, 2n)
        Displacement part of each eigenvector, scaled so that its largest
        element is 1; column j belongs to ``eigenvalues[j]``.
    neutral : ndarray of bool
        Roots with ``|s|`` below ``1e-8`` of the largest.
    labels : tuple of str
        The model's DOF labels (rows of ``shapes``).
    """

    speed: float
    eigenvalues: np.ndarray
    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    shapes: np.ndarray
    neutral: np.ndarray
    labels: tuple[str, ...]
    provenance: dict = field(default_factory=dict)

    @property
    def speed_kmh(self) -> float:
        return kmh(self.speed)

    @property
    def dominant_dofs(self) -> list[str]:
        """Label of the largest element of each mode shape."""
        return [self.labels[int(np.argmax(np.abs(self.shapes[:, j])))] for j in range(self.shapes.shape[1])]

    def least_damped(self) -> int:
        """Index of the non-neutral root with the largest real part."""
        candidates = np.flatnonzero(~self.neutral)
        return int(candidates[np.argmax(self.eigenvalues.real[candidates])])

    @property
    def growth_rate(self) -> float:
        """Largest real part of the non-neutral roots, 1/s."""
        return float(self.eigenvalues.real[self.least_damped()])

    @property
    def stable(self) -> bool:
        return self.growth_rate < 0.0

    def to_dict(self, include_shapes: bool = True) -> dict[str, Any]:
        """Plain, JSON-ready form (eigenvalues and shapes as ``[re, im]`` pairs).

        ``include_shapes=False`` leaves out the n × 2n mode shapes (a summary,
        which :meth:`from_dict` cannot read back).
        """
        out = {
            "speed_ms": self.speed,
            "speed_kmh": self.speed_kmh,
            "eigenvalues": _pairs(self.eigenvalues),
            "frequencies_hz": self.frequencies_hz.tolist(),
            "damping_ratios": self.damping_ratios.tolist(),
            "neutral": self.neutral.tolist(),
            "dominant_dofs": self.dominant_dofs,
            "labels": list(self.labels),
            **_provenance_dict(self.provenance),
        }
        if include_shapes:
            out["shapes"] = _pairs(self.shapes)
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ModalResult:
        """Read back the form of :meth:`to_dict` (with its shapes)."""
        if "shapes" not in data:
            raise ValueError("this modal result was stored without its mode shapes; it cannot be read back")
        return cls(
            speed=float(data["speed_ms"]),
            eigenvalues=_complex(data["eigenvalues"]),
            frequencies_hz=np.asarray(data["frequencies_hz"], dtype=float),
            damping_ratios=np.asarray(data["damping_ratios"], dtype=float),
            shapes=_complex(data["shapes"]),
            neutral=np.asarray(data["neutral"], dtype=bool),
            labels=tuple(data["labels"]),
            provenance=_provenance_from(data),
        )


@dataclass(frozen=True)
class RootLocus:
    """Eigenvalues tracked across speed.

    ``eigenvalues[i, j]`` is branch ``j`` at ``speeds[i]``; a branch keeps its
    identity from speed to speed by eigenvector correlation (modal assurance
    criterion with an optimal assignment).
    """

    speeds: np.ndarray
    eigenvalues: np.ndarray
    labels: tuple[str, ...]
    dominant_dofs: tuple[str, ...]
    provenance: dict = field(default_factory=dict)

    @property
    def speeds_kmh(self) -> np.ndarray:
        return kmh(self.speeds)

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.abs(self.eigenvalues.imag) / (2 * math.pi)

    @property
    def damping_ratios(self) -> np.ndarray:
        return frequency_damping(self.eigenvalues)[1]

    def branch_of_least_damped(self) -> int:
        """The branch with the largest real part at the highest speed."""
        return int(np.argmax(self.eigenvalues[-1].real))

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-ready form (eigenvalues as ``[re, im]`` pairs, one row per speed)."""
        return {
            "speeds_ms": self.speeds.tolist(),
            "speeds_kmh": self.speeds_kmh.tolist(),
            "eigenvalues": _pairs(self.eigenvalues),
            "labels": list(self.labels),
            "dominant_dofs": list(self.dominant_dofs),
            **_provenance_dict(self.provenance),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RootLocus:
        """Read back the form of :meth:`to_dict`."""
        return cls(
            speeds=np.asarray(data["speeds_ms"], dtype=float),
            eigenvalues=_complex(data["eigenvalues"]),
            labels=tuple(data["labels"]),
            dominant_dofs=tuple(data["dominant_dofs"]),
            provenance=_provenance_from(data),
        )


OUTCOMES = ("critical", "stable", "unstable_at_lower_end")


@dataclass(frozen=True)
class CriticalSpeedResult:
    """The critical (hunting) speed of a model and its critical root.

    Attributes
    ----------
    outcome : str
        ``"critical"`` (a crossing was found), ``"stable"`` (stable over the
        whole range) or ``"unstable_at_lower_end"``.
    speed : float or None
        Critical speed, m/s (None unless ``outcome == "critical"``).
    frequency_hz, damping_ratio, eigenvalue, mode_shape, dominant_dof :
        Of the critical root at ``root_speed``: for ``"critical"`` the
        speed at which it was computed, within the tolerance of ``speed``
        (the dense search reports it at its Newton crossing, the sparse one
        at ``speed``); for the other outcomes the least damped root at the
        end of the range that decides the outcome.
    eigensolves : int
        Eigenvalue problems solved, every kind counted: full
        eigen-decompositions, eigenvalue-only solves, single-root
        refinements (a few small LUs each) and sparse near-axis searches.
    method : str
        ``"dense"`` or ``"sparse"``.
    bracket : (float, float) or None
        The verified bracket ``(V_c, V_u)``, m/s: ``σ(V_c) < 0 < σ(V_u)``,
        ``V_u − V_c <= tolerance``.
    eigensolve_counts : dict
        ``eigensolves`` by kind.
    warnings : tuple of str
        What the result cannot vouch for (e.g. the sparse search's band).
    """

    outcome: str
    speed: float | None
    speed_range: tuple[float, float]
    tolerance: float
    root_speed: float
    eigenvalue: complex
    frequency_hz: float
    damping_ratio: float
    mode_shape: np.ndarray
    labels: tuple[str, ...]
    dominant_dof: str
    eigensolves: int
    model: dict = field(default_factory=dict)
    method: str = "dense"
    bracket: tuple[float, float] | None = None
    eigensolve_counts: dict = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    provenance: dict = field(default_factory=dict)

    @property
    def speed_kmh(self) -> float | None:
        return None if self.speed is None else kmh(self.speed)

    @property
    def found(self) -> bool:
        return self.outcome == "critical"

    @property
    def message(self) -> str:
        lo, hi = (kmh(v) for v in self.speed_range)
        if self.outcome == "critical":
            return (
                f"critical speed {self.speed_kmh:.1f} km/h, {self.frequency_hz:.3f} Hz, "
                f"largest element {self.dominant_dof}"
            )
        if self.outcome == "stable":
            return f"stable over {lo:.0f}-{hi:.0f} km/h (least damped root {self.damping_ratio:.4f} at {hi:.0f} km/h)"
        kind = "a non-oscillatory divergence" if self.frequency_hz == 0.0 else f"{self.frequency_hz:.3f} Hz"
        return f"already unstable at the lower end of the range, {lo:.0f} km/h ({kind})"

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-ready form."""
        return {
            **self.model,
            "outcome": self.outcome,
            "critical_speed_kmh": self.speed_kmh,
            "critical_speed_ms": self.speed,
            "frequency_hz": self.frequency_hz,
            "damping_ratio": self.damping_ratio,
            "eigenvalue": [float(self.eigenvalue.real), float(self.eigenvalue.imag)],
            "dominant_dof": self.dominant_dof,
            "eigensolves": self.eigensolves,
            "method": self.method,
            "warnings": list(self.warnings),
            "speed_range_kmh": [kmh(v) for v in self.speed_range],
            "tolerance_kmh": kmh(self.tolerance),
            "message": self.message,
            "speed_range_ms": list(self.speed_range),
            "tolerance_ms": self.tolerance,
            "root_speed_ms": self.root_speed,
            "bracket_ms": None if self.bracket is None else list(self.bracket),
            "eigensolve_counts": dict(self.eigensolve_counts),
            "labels": list(self.labels),
            "mode_shape": _pairs(self.mode_shape),
            "model_description": dict(self.model),
            **_provenance_dict(self.provenance),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> CriticalSpeedResult:
        """Read back the form of :meth:`to_dict`."""
        bracket = data.get("bracket_ms")
        return cls(
            outcome=data["outcome"],
            speed=data["critical_speed_ms"],
            speed_range=tuple(data["speed_range_ms"]),
            tolerance=float(data["tolerance_ms"]),
            root_speed=float(data["root_speed_ms"]),
            eigenvalue=complex(*data["eigenvalue"]),
            frequency_hz=float(data["frequency_hz"]),
            damping_ratio=float(data["damping_ratio"]),
            mode_shape=_complex(data["mode_shape"]),
            labels=tuple(data["labels"]),
            dominant_dof=data["dominant_dof"],
            eigensolves=int(data["eigensolves"]),
            model=dict(data["model_description"]),
            method=data["method"],
            bracket=None if bracket is None else tuple(bracket),
            eigensolve_counts=dict(data["eigensolve_counts"]),
            warnings=tuple(data["warnings"]),
            provenance=_provenance_from(data),
        )


@dataclass(frozen=True)
class SweepResult:
    """Critical speed against one parameter."""

    name: str
    values: np.ndarray
    results: tuple[CriticalSpeedResult, ...]

    @property
    def speeds_kmh(self) -> np.ndarray:
        """Critical speed (km/h) at each value; NaN where none was found."""
        return np.array([r.speed_kmh if r.found else np.nan for r in self.results])

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.array([r.frequency_hz for r in self.results])

    @property
    def outcomes(self) -> list[str]:
        return [r.outcome for r in self.results]

    def to_rows(self) -> list[dict[str, Any]]:
        """One flat dictionary per point (for tables)."""
        return [{self.name: float(v), **r.to_dict()} for v, r in zip(self.values, self.results)]

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-ready form."""
        return {
            "name": self.name,
            "values": self.values.tolist(),
            "results": [r.to_dict() for r in self.results],
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SweepResult:
        """Read back the form of :meth:`to_dict`."""
        return cls(
            name=data["name"],
            values=np.asarray(data["values"], dtype=float),
            results=tuple(CriticalSpeedResult.from_dict(r) for r in data["results"]),
        )


def provenance_of(model: Any) -> dict[str, Any]:
    """What produced a result: the railstab version and the model's full parameter set."""
    return {"railstab_version": _version(), "parameters": model.params.as_dict()}


def _provenance_dict(provenance: dict) -> dict[str, Any]:
    out: dict[str, Any] = {"railstab_version": provenance.get("railstab_version", _version())}
    if "parameters" in provenance:
        out["parameters"] = dict(provenance["parameters"])
    return out


def _provenance_from(data: dict[str, Any]) -> dict[str, Any]:
    out = {"railstab_version": data.get("railstab_version", _version())}
    if "parameters" in data:
        out["parameters"] = dict(data["parameters"])
    return out


