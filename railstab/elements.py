"""Element-level assembly: bodies, spring-damper elements and wheel-rail contact.

Each element adds its quadratic form to the system matrices (docs/model.md,
"Equations of motion"):

* a body whose velocity component is ``h·q'`` adds ``m h hᵀ`` to ``M``;
* a spring ``k`` and damper ``c`` acting on the deflection ``g·q`` add
  ``k g gᵀ`` to ``K_s`` and ``c g gᵀ`` to ``C_s``;
* a wheelset's contact with the rails adds the creep, gravitational and
  gyroscopic terms of docs/model.md's wheelset equations.

Kinematics are linear maps from the generalised coordinates ``q`` to a body's
lateral displacement ``y``, yaw ``ψ`` and roll ``φ``; a point at
longitudinal offset ``x`` and height ``h`` above the body's cg moves
laterally by ``y + x ψ − h φ``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .parameters import Parameters

__all__ = ["Body", "Assembly", "SystemParts"]


class Body:
    """Linear kinematic map of a rigid body: ``y``, ``yaw`` and ``roll`` rows.

    Each row has one entry per generalised coordinate.  A body held fixed
    (the ground, or a carbody held still) has all-zero rows.  The rows are
    kept compressed (a body touches a handful of coordinates), so the bodies
    of a consist take memory linear in its length; ``y``, ``yaw`` and
    ``roll`` give them as dense arrays.
    """

    __slots__ = ("name", "n_dof", "_rows")

    def __init__(self, name: str, y: np.ndarray, yaw: np.ndarray, roll: np.ndarray) -> None:
        self.name = name
        rows = tuple(np.asarray(r, dtype=float) for r in (y, yaw, roll))
        self.n_dof = rows[0].size
        self._rows = tuple((np.flatnonzero(r), r[np.flatnonzero(r)]) for r in rows)

    def _dense(self, k: int) -> np.ndarray:
        idx, val = self._rows[k]
        out = np.zeros(self.n_dof)
        out[idx] = val
        return out

    @property
    def y(self) -> np.ndarray:
        return self._dense(0)

    @property
    def yaw(self) -> np.ndarray:
        return self._dense(1)

    @property
    def roll(self) -> np.ndarray:
        return self._dense(2)

    def motion(self, q: np.ndarray) -> tuple[float, float, float]:
        """Lateral displacement, yaw and roll of the cg for coordinates ``q``."""
        return tuple(val @ q[idx] for idx, val in self._rows)  # type: ignore[return-value]

    def lateral_at(self, x: float = 0.0, h: float = 0.0) -> np.ndarray:
        """Lateral displacement of the point ``x`` ahead of and ``h`` above the cg."""
        return self.y + x * self.yaw - h * self.roll

    def __repr__(self) -> str:
        return f"Body({self.name!r}, n_dof={self.n_dof})"

    @staticmethod
    def fixed(name: str, n_dof: int) -> Body:
        zero = np.zeros(n_dof)
        return Body(name, zero, zero, zero)


@dataclass(frozen=True)
class SystemParts:
    """The speed-independent parts of ``M q'' + C(V) q' + K q = 0``.

    ``C(V) = C_s + C_cr / V + V G`` and ``K = K_s + K_cr + K_g`` (docs/model.md).
    """

    M: np.ndarray
    C_s: np.ndarray
    C_cr: np.ndarray
    G: np.ndarray
    K_s: np.ndarray
    K_cr: np.ndarray
    K_g: np.ndarray

    def damping(self, speed: float) -> np.ndarray:
        return self.C_s + self.C_cr / speed + speed * self.G

    def stiffness(self) -> np.ndarray:
        return self.K_s + self.K_cr + self.K_g

    def transformed(self, T: np.ndarray) -> SystemParts:
        """The parts in coordinates ``q = T q̃`` (congruence ``Tᵀ X T``)."""
        return SystemParts(*(T.T @ getattr(self, n) @ T for n in self.names()))

    @staticmethod
    def names() -> tuple[str, ...]:
        return ("M", "C_s", "C_cr", "G", "K_s", "K_cr", "K_g")


@dataclass
class Assembly:
    """Accumulates element contributions into the system parts.

    Contributions are kept as small dense blocks on the coordinates they
    touch, so that a consist of hundreds of cars assembles in linear time and
    can be returned either dense (:meth:`result`) or sparse
    (:meth:`sparse_result`).
    """

    n_dof: int
    blocks: dict[str, list[tuple[np.ndarray, np.ndarray]]] = field(init=False)
    bodies: dict[str, Body] = field(init=False)

    def __post_init__(self) -> None:
        self.blocks = {n: [] for n in SystemParts.names()}
        self.bodies = {}

    def register(self, body: Body) -> None:
        """Keep a moving body's kinematic map (for plots of the motion)."""
        self.bodies[body.name] = body

    def unit(self, index: int) -> np.ndarray:
        e = np.zeros(self.n_dof)
        e[index] = 1.0
        return e

    def _add(self, part: str, idx: np.ndarray, block: np.ndarray) -> None:
        self.blocks[part].append((idx, block))

    def _quadratic(self, part: str, coefficient: float, h: np.ndarray) -> None:
        if coefficient == 0.0:
            return
        idx = np.flatnonzero(h)
        self._add(part, idx, coefficient * np.outer(h[idx], h[idx]))

    def inertia(self, mass: float, h: np.ndarray) -> None:
        """Kinetic energy ½ m (h·q')²."""
        self._quadratic("M", mass, h)

    def rigid_body(self, body: Body, mass: float, I_x: float, I_z: float) -> None:
        """Lateral, roll and yaw kinetic energy of a rigid body."""
        self.register(body)
        self.inertia(mass, body.y)
        self.inertia(I_x, body.roll)
        self.inertia(I_z, body.yaw)

    def spring_damper(self, k: float, c: float, g: np.ndarray) -> None:
        """Potential energy ½ k (g·q)² and dissipation ½ c (g·q')²."""
        self._quadratic("K_s", k, g)
        self._quadratic("C_s", c, g)

    def wheel_rail_contact(self, y: int, yaw: int, p: Parameters) -> None:
        """Creep forces, gravitational stiffness, roll inertia and spin
        gyroscopics of one wheelset whose lateral and yaw coordinates are
        ``q[y]`` and ``q[yaw]``.

        Implements the wheelset equations of docs/model.md (Kalker's linear
        law with the linearised creepages of both wheels)::

            C_cr = [[2 f_11, 2 f_12], [-2 f_12, 2 (f_33 a² + f_22)]]
            K_cr = [[-2 f_12 Δ/(a r_0), -2 f_11],
                    [2 f_33 a λ/r_0 - 2 f_22 Δ/(a r_0), 2 f_12]]
            K_g  = diag(2 W_app Δ/a, -2 W_app a δ_0)
            G    = I_wy Γ/(r_0 a) [[0, -1], [1, 0]]

        and the wheelset roll inertia ``I_wx Γ²/a²`` on the lateral mass.
        """
        a, r0 = p.a, p.r_0
        idx = np.array([y, yaw])
        # Wheelset roll is not a coordinate: it follows y as φ_w = Γ y / a.
        self.inertia(p.I_wx, (p.Gamma / a) * self.unit(y))
        self._add(
            "C_cr",
            idx,
            np.array([[2 * p.f_11, 2 * p.f_12], [-2 * p.f_12, 2 * (p.f_33 * a**2 + p.f_22)]]),
        )
        self._add(
            "K_cr",
            idx,
            np.array(
                [
                    [-2 * p.f_12 * p.Delta / (a * r0), -2 * p.f_11],
                    [2 * p.f_33 * a * p.lam / r0 - 2 * p.f_22 * p.Delta / (a * r0), 2 * p.f_12],
                ]
            ),
        )
        self._add("K_g", idx, np.diag([2 * p.W_app * p.Delta / a, -2 * p.W_app * a * p.delta_0]))
        gyro = p.I_wy * p.Gamma / (r0 * a)
        self._add("G", idx, gyro * np.array([[0.0, -1.0], [1.0, 0.0]]))

    def result(self) -> SystemParts:
        """The parts as dense arrays."""
        dense = {}
        for name, blocks in self.blocks.items():
            m = np.zeros((self.n_dof, self.n_dof))
            for idx, block in blocks:
                m[np.ix_(idx, idx)] += block
            dense[name] = m
        return SystemParts(**dense)

    def sparse_result(self) -> dict[str, Any]:
        """The parts as ``scipy.sparse`` CSR arrays (duplicates summed)."""
        import scipy.sparse as sp

        out = {}
        for name, blocks in self.blocks.items():
            rows = [np.repeat(idx, len(idx)) for idx, _ in blocks]
            cols = [np.tile(idx, len(idx)) for idx, _ in blocks]
            vals = [block.ravel() for _, block in blocks]
            if blocks:
                r, c, v = (np.concatenate(x) for x in (rows, cols, vals))
            else:
                r = c = np.zeros(0, dtype=int)
                v = np.zeros(0)
            out[name] = sp.coo_array((v, (r, c)), shape=(self.n_dof, self.n_dof)).tocsr()
        return out
