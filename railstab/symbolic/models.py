"""Symbolic models: the wheelset, the truck, the vehicle and the trainset.

Each model is a list of coordinates (same order and labels as the numeric
:mod:`railstab.models`) and a list of elements
(:mod:`railstab.symbolic.elements`); :func:`derive` applies Lagrange's
equations (:mod:`railstab.symbolic.lagrange`) and caches the result.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cache, cached_property
from types import MappingProxyType

import numpy as np
import sympy as sp

from ..parameters import Parameters
from . import printing
from .codegen import lambdify_parts
from .elements import (
    Element,
    car_to_car,
    carbody,
    joint_mass,
    primary_suspension,
    secondary_lateral,
    secondary_springs,
    truck,
    wheelset,
    yaw_connection,
)
from .kinematics import FIXED, RigidBody, carbody_from_joints
from .lagrange import lagrange_parts
from .symbols import SPEED, Coordinate, P, coordinate, parameter_symbols

__all__ = ["MODELS", "SymbolicModel", "derive", "derivation_times", "clear_cache"]

#: Model names accepted by :func:`derive`.
MODELS = ("free_wheelset", "wheelset", "truck", "vehicle", "trainset")

_TRUCK_DOF = ("w1.y", "w1.yaw", "w2.y", "w2.yaw", "y", "yaw", "roll")

#: External generalised forces of the free wheelset (docs/model.md's right-hand sides).
F_y, M_z = sp.symbols("F_y M_z")


@dataclass(frozen=True, eq=False)
class SymbolicModel:
    """A derived model: coordinates, element energies and the seven parts.

    Do not build one directly; use :func:`derive`.

    Attributes
    ----------
    name : str
        One of :data:`MODELS`.
    n_cars : int or None
        Number of cars (trainset and vehicle), else None.
    end_truck_secondary_yaw : bool or None
        The end-truck option (truck, vehicle, trainset), else None.
    coords : tuple of Coordinate
        Label and the three symbols of each coordinate.
    elements : tuple of Element
        Energies and generalised forces of every element.
    parts : mapping of str to sympy.ImmutableMatrix
        ``M, C_s, C_cr, G, K_s, K_cr, K_g`` (docs/model.md, "Equations of motion").
    lagrange_lhs : mapping of str to sympy.Expr
        Left-hand side of each coordinate's Lagrange equation, as derived.
    external : mapping of str to sympy.Expr
        Right-hand sides (external generalised forces), by dof label.
    derivation_time : float
        Seconds the derivation took (not counting :meth:`numeric` compilation).
    """

    name: str
    n_cars: int | None
    end_truck_secondary_yaw: bool | None
    coords: tuple[Coordinate, ...]
    elements: tuple[Element, ...]
    parts: Mapping[str, sp.ImmutableMatrix]
    lagrange_lhs: Mapping[str, sp.Expr]
    external: Mapping[str, sp.Expr] = field(default_factory=dict)
    derivation_time: float = 0.0

    # --- structure --------------------------------------------------------------
    @property
    def dof_labels(self) -> tuple[str, ...]:
        """Labels of the coordinates, as ``dof_labels`` of the numeric model."""
        return tuple(c.label for c in self.coords)

    @property
    def coordinates(self) -> tuple[sp.Symbol, ...]:
        """Displacement symbols ``q`` (``y_{t1,w1}``, ``\\psi_{t1}``, ...)."""
        return tuple(c.q for c in self.coords)

    @property
    def velocities(self) -> tuple[sp.Symbol, ...]:
        """Velocity symbols ``q'`` (``\\dot y_{t1,w1}``, ...)."""
        return tuple(c.qd for c in self.coords)

    @property
    def accelerations(self) -> tuple[sp.Symbol, ...]:
        """Acceleration symbols ``q''`` (``\\ddot y_{t1,w1}``, ...)."""
        return tuple(c.qdd for c in self.coords)

    @property
    def symbols(self) -> dict[str, sp.Symbol]:
        """Every parameter symbol by name, and the speed ``"V"``."""
        return {**parameter_symbols(), "V": SPEED}

    @property
    def energies(self) -> dict[str, Element]:
        """The elements by name: ``energies["t1.w1"].T``, ``energies["t2.secondary.lateral"].V`` ..."""
        return {e.name: e for e in self.elements}

    @cached_property
    def total(self) -> Element:
        """The sum of all elements: total ``T``, ``V``, ``D`` and forces."""
        q_cr: dict[sp.Symbol, sp.Expr] = {}
        q_g: dict[sp.Symbol, sp.Expr] = {}
        for e in self.elements:
            for src, dst in ((e.Q_cr, q_cr), (e.Q_g, q_g)):
                for k, v in src.items():
                    dst[k] = dst.get(k, sp.S.Zero) + v
        return Element(
            "total",
            T=sp.Add(*(e.T for e in self.elements)),
            V=sp.Add(*(e.V for e in self.elements)),
            D=sp.Add(*(e.D for e in self.elements)),
            Q_cr=q_cr,
            Q_g=q_g,
        )

    @cached_property
    def used_parameters(self) -> tuple[str, ...]:
        """Names of the parameters the model's matrices depend on, in Table 2 order."""
        used = set().union(*(m.free_symbols for m in self.parts.values()))
        return tuple(n for n, s in parameter_symbols().items() if s in used)

    # --- printing ---------------------------------------------------------------
    def equations(self, notation: str = "paper") -> list[sp.Eq]:
        """The equations of motion, one :class:`sympy.Eq` per coordinate.

        ``M q'' + (C_s + C_cr/V + V G) q' + (K_s + K_cr + K_g) q = external``;
        see :func:`railstab.symbolic.printing.equations` for ``notation``.
        """
        return printing.equations(self.parts, self.coords, self.external, notation)

    def latex(self, terms_per_line: int = 4) -> str:
        """The equations as a LaTeX ``aligned`` block in the paper's notation."""
        return printing.equations_to_latex(self.parts, self.coords, self.external, terms_per_line)

    def _repr_latex_(self) -> str:
        return "$$" + self.latex() + "$$"

    def __repr__(self) -> str:
        opts = f"n_cars={self.n_cars}, " if self.name == "trainset" else ""
        if self.end_truck_secondary_yaw is not None:
            opts += f"end_truck_secondary_yaw={self.end_truck_secondary_yaw}, "
        return f"SymbolicModel({self.name!r}, {opts}n_dof={len(self.coords)})"

    # --- code generation --------------------------------------------------------
    @cached_property
    def numeric_function(self) -> Callable[[Parameters | Mapping[str, float]], dict[str, np.ndarray]]:
        """The parts compiled with ``sympy.lambdify`` (numpy, ``cse=True``); compiled once."""
        return lambdify_parts(self.parts)

    def numeric(self, params: Parameters | Mapping[str, float]) -> dict[str, np.ndarray]:
        """The seven parts as numpy arrays for a parameter set.

        Parameters
        ----------
        params : Parameters or mapping of str to float

        Returns
        -------
        dict of str to numpy.ndarray
            Keys ``M, C_s, C_cr, G, K_s, K_cr, K_g``, comparable with the
            numeric model's ``parts``.
        """
        return self.numeric_function(params)


# --- model layouts ------------------------------------------------------------------


@dataclass
class _Layout:
    coords: list[Coordinate] = field(default_factory=list)
    elements: list[Element] = field(default_factory=list)
    external: dict[str, sp.Expr] = field(default_factory=dict)

    def add(self, label: str) -> Coordinate:
        c = coordinate(label)
        self.coords.append(c)
        return c

    def add_truck(self, name: str) -> RigidBody:
        coords = [self.add(f"{name}.{d}") for d in _TRUCK_DOF]
        bodies, elements = truck(name, coords)
        self.elements += elements
        return bodies.frame


def _wheelset_layout(with_suspension: bool) -> _Layout:
    lay = _Layout()
    y, yaw = lay.add("w1.y"), lay.add("w1.yaw")
    body, elements = wheelset("w1", y, yaw)
    lay.elements += elements
    if with_suspension:
        lay.elements += primary_suspension("w1.primary", body, FIXED, sp.S.Zero)
    else:
        lay.external = {y.label: F_y, yaw.label: M_z}
    return lay


def _truck_layout(end_yaw: bool) -> _Layout:
    lay = _Layout()
    frame = lay.add_truck("t1")
    # the carbody held fixed, connected as at the front end truck
    lay.elements.append(secondary_lateral("t1.secondary.lateral", FIXED.lateral(), frame))
    lay.elements.append(yaw_connection("t1.yaw.jtm", P.k_jtm, P.C_jtm, FIXED, frame))
    lay.elements += secondary_springs("t1.secondary.c1", FIXED, P.S_f, frame, yaw=end_yaw)
    return lay


def _consist_layout(n_cars: int, end_yaw: bool, articulated: bool) -> _Layout:
    lay = _Layout()
    n_trucks = n_cars + 1
    frames = [lay.add_truck(f"t{i + 1}") for i in range(n_trucks)]
    if articulated:
        joints = [lay.add(f"j{i + 1}.y") for i in range(n_trucks)]
        rolls = [lay.add(f"c{i + 1}.roll") for i in range(n_cars)]
        cars = [
            carbody_from_joints(joints[i].q, joints[i + 1].q, rolls[i].q, f"c{i + 1}") for i in range(n_cars)
        ]
        joint_lateral = [j.q for j in joints]
        # the end joints are carbody points above the end trucks, without mass
        lay.elements += [joint_mass(f"j{i + 1}", joints[i]) for i in range(1, n_trucks - 1)]
    else:
        y, yaw, roll = (lay.add(f"c1.{d}") for d in ("y", "yaw", "roll"))
        cars = [RigidBody("c1", y.q, yaw.q, roll.q)]
        joint_lateral = [cars[0].lateral(x=P.S_f, z=-P.h_f), cars[0].lateral(x=-P.S_r, z=-P.h_r)]
    lay.elements += [carbody(car.name, car) for car in cars]
    for i, frame in enumerate(frames):
        t = f"t{i + 1}"
        lay.elements.append(secondary_lateral(f"{t}.secondary.lateral", joint_lateral[i], frame))
        end = i in (0, n_trucks - 1)
        if i > 0:  # the car ahead rests on this truck with its rear (female) end
            lay.elements += secondary_springs(
                f"{t}.secondary.c{i}", cars[i - 1], -P.S_r, frame, yaw=end and end_yaw
            )
        if i < n_cars:  # the car behind rests on it with its front (male) end
            lay.elements += secondary_springs(
                f"{t}.secondary.c{i + 1}", cars[i], P.S_f, frame, yaw=end and end_yaw
            )
    lay.elements.append(yaw_connection("t1.yaw.jtm", P.k_jtm, P.C_jtm, cars[0], frames[0]))
    lay.elements.append(yaw_connection(f"t{n_trucks}.yaw.jtf", P.k_jtf, P.C_jtf, cars[-1], frames[-1]))
    for i in range(1, n_cars):
        t = f"t{i + 1}"
        lay.elements.append(yaw_connection(f"{t}.yaw.jtf", P.k_jtf, P.C_jtf, cars[i - 1], frames[i]))
        lay.elements.append(yaw_connection(f"{t}.yaw.jtm", P.k_jtm, P.C_jtm, cars[i], frames[i]))
        lay.elements += car_to_car(f"c{i}-c{i + 1}", cars[i - 1], cars[i])
    return lay


# --- derivation and cache ------------------------------------------------------------

_TIMES: dict[str, float] = {}


def _key(model: str, n_cars: int, end_truck_secondary_yaw: bool) -> tuple[str, int | None, bool | None]:
    if model not in MODELS:
        raise ValueError(f"model = {model!r} is not known; allowed: {', '.join(MODELS)}")
    if model == "trainset":
        if isinstance(n_cars, bool) or not isinstance(n_cars, (int, np.integer)) or n_cars < 1:
            raise ValueError(f"n_cars = {n_cars!r} is not allowed: a whole number of cars >= 1 is allowed")
        return model, int(n_cars), bool(end_truck_secondary_yaw)
    if model == "vehicle":
        return model, 1, bool(end_truck_secondary_yaw)
    if model == "truck":
        return model, None, bool(end_truck_secondary_yaw)
    return model, None, None


def _describe(key: tuple[str, int | None, bool | None]) -> str:
    model, n_cars, option = key
    opts = []
    if model == "trainset":
        opts.append(f"n_cars={n_cars}")
    if option is not None:
        opts.append(f"end_truck_secondary_yaw={option}")
    return f"{model}({', '.join(opts)})"


def _build(key: tuple[str, int | None, bool | None]) -> SymbolicModel:
    model, n_cars, option = key
    start = time.perf_counter()
    if model in ("free_wheelset", "wheelset"):
        lay = _wheelset_layout(with_suspension=model == "wheelset")
    elif model == "truck":
        lay = _truck_layout(bool(option))
    else:
        lay = _consist_layout(int(n_cars or 1), bool(option), articulated=model == "trainset")
    parts, lhs = lagrange_parts(lay.elements, lay.coords)
    elapsed = time.perf_counter() - start
    _TIMES[_describe(key)] = elapsed
    return SymbolicModel(
        name=model,
        n_cars=n_cars,
        end_truck_secondary_yaw=option,
        coords=tuple(lay.coords),
        elements=tuple(lay.elements),
        parts=MappingProxyType(parts),
        lagrange_lhs=MappingProxyType(lhs),
        external=MappingProxyType(dict(lay.external)),
        derivation_time=elapsed,
    )


@cache
def _derive_cached(key: tuple[str, int | None, bool | None]) -> SymbolicModel:
    return _build(key)


def derive(model: str = "wheelset", n_cars: int = 1, end_truck_secondary_yaw: bool = True) -> SymbolicModel:
    """Derive a model's equations of motion symbolically (cached per process).

    Parameters
    ----------
    model : {"free_wheelset", "wheelset", "truck", "vehicle", "trainset"}
        ``free_wheelset``: one wheelset on the rails, no suspension, with the
        external forces ``F_y``, ``M_z`` (docs/model.md's wheelset
        equations).  The others are the numeric models of
        :mod:`railstab.models`: ``wheelset`` (in a fixed truck frame through
        its primary suspension), ``truck`` (under a fixed carbody, connected as
        the front end truck), ``vehicle`` (one carbody on two trucks, carbody
        cg coordinates) and ``trainset`` (9n + 8 coordinates, Table 1 order).
    n_cars : int
        Number of cars of the trainset (ignored by the other models).
    end_truck_secondary_yaw : bool
        Add the secondary springs' yaw resistance at the end trucks (truck,
        vehicle, trainset; docs/model.md, "Articulated trainset").

    Returns
    -------
    SymbolicModel
        The same object for the same arguments, within a process.
    """
    return _derive_cached(_key(model, n_cars, end_truck_secondary_yaw))


#: The cases :func:`derivation_times` measures with ``fresh=True``.
TIMING_CASES = (
    ("wheelset", 1, True),
    ("truck", 1, True),
    ("vehicle", 1, True),
    ("trainset", 1, True),
    ("trainset", 2, True),
    ("trainset", 3, True),
)


def derivation_times(
    fresh: bool = False, cases: tuple[tuple[str, int, bool], ...] = TIMING_CASES
) -> dict[str, float]:
    """Seconds taken by derivations.

    Parameters
    ----------
    fresh : bool
        False: report the derivations done so far in this process (cache
        misses of :func:`derive`; the latest time of each case).  True: derive each of ``cases`` again,
        bypassing the cache (shared one-off kinematics, such as the wheelset's
        angular velocity, stay cached), and report those.
    cases : tuple of (model, n_cars, end_truck_secondary_yaw)

    Returns
    -------
    dict of str to float
        ``{"trainset(n_cars=3, end_truck_secondary_yaw=True)": 0.9, ...}``.
    """
    if not fresh:
        return dict(_TIMES)
    out = {}
    for case in cases:
        key = _key(*case)
        out[_describe(key)] = _build(key).derivation_time
    return out


def clear_cache() -> None:
    """Forget cached derivations and recorded times."""
    _derive_cached.cache_clear()
    _TIMES.clear()
