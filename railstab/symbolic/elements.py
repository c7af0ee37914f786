"""Element energies and generalised forces, written with sympy symbols.

Each function returns :class:`Element` objects: the kinetic energy ``T``,
potential energy ``V``, Rayleigh dissipation ``D`` and the generalised
forces of one physical element, in the coordinates of the model it belongs
to.  Nothing here knows about matrices: :mod:`railstab.symbolic.lagrange`
turns the elements into equations of motion.

Element by element (docs/model.md sections in brackets):

* :func:`wheelset` — wheelset inertia with its roll ``φ_w = Γ y / a`` and
  spin ``Ω = V / r_0`` ("Wheelset"), and its wheel-rail contact: creep forces
  from the linearised creepages and Kalker's linear law, and the lateral
  components of the normal loads (gravitational stiffness).
* :func:`primary_suspension` — two axle boxes at ``y = ±b`` ("Truck").
* :func:`truck` — frame, two wheelsets at ``+d_f`` and ``−d_r``, primary
  suspension ("Truck").
* :func:`carbody`, :func:`joint_mass` — carbody and articulation joint inertia
  ("Articulated trainset").
* :func:`secondary_lateral`, :func:`secondary_springs`, :func:`yaw_connection`,
  :func:`car_to_car` — the connections of a consist ("Articulated trainset").
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache

import sympy as sp

from .kinematics import RigidBody, wheelset_angular_velocity
from .symbols import SPEED, Coordinate, P, coordinate, time_derivative

__all__ = [
    "Element",
    "TruckBodies",
    "rigid_body_inertia",
    "spring_damper",
    "wheelset",
    "primary_suspension",
    "truck",
    "carbody",
    "joint_mass",
    "secondary_lateral",
    "secondary_springs",
    "yaw_connection",
    "car_to_car",
    "order",
]

_EPS = sp.Symbol("epsilon_")


def order(expr: sp.Expr, variables: list[sp.Symbol], n: int) -> sp.Expr:
    """The part of ``expr`` of order exactly ``n`` in the small ``variables``.

    Every variable is scaled by ε and the Taylor coefficient of εⁿ taken, so
    trigonometric kinematics become the quadratic energies (``n = 2``) or
    linear forces (``n = 1``) of the linear model.
    """
    scaled = sp.sympify(expr).xreplace({v: _EPS * v for v in variables})
    return sp.expand(sp.diff(scaled, _EPS, n).subs(_EPS, 0) / sp.factorial(n))


@dataclass
class Element:
    """Energies and generalised forces of one element.

    Attributes
    ----------
    name : str
    T : sympy.Expr
        Kinetic energy, quadratic in the coordinates and velocities; terms
        linear in the velocities times the speed are the gyroscopic ones.
    V : sympy.Expr
        Potential energy of springs.
    D : sympy.Expr
        Rayleigh dissipation function of dampers.
    Q_cr : dict of sympy.Symbol to sympy.Expr
        Generalised creep forces, keyed by the coordinate symbol ``q``.
    Q_g : dict of sympy.Symbol to sympy.Expr
        Generalised forces of the normal contact loads (gravitational stiffness).
    """

    name: str
    T: sp.Expr = sp.S.Zero
    V: sp.Expr = sp.S.Zero
    D: sp.Expr = sp.S.Zero
    Q_cr: dict[sp.Symbol, sp.Expr] = field(default_factory=dict)
    Q_g: dict[sp.Symbol, sp.Expr] = field(default_factory=dict)

    def expressions(self) -> list[sp.Expr]:
        """Every expression of the element (for finding the coordinates it touches)."""
        return [
            sp.sympify(self.T),
            sp.sympify(self.V),
            sp.sympify(self.D),
            *self.Q_cr.values(),
            *self.Q_g.values(),
        ]


@dataclass(frozen=True)
class TruckBodies:
    """The bodies of one truck: its frame and its two wheelsets (front first)."""

    frame: RigidBody
    wheelsets: tuple[RigidBody, RigidBody]


def rigid_body_inertia(name: str, body: RigidBody, mass: sp.Expr, I_x: sp.Expr, I_z: sp.Expr) -> Element:
    """``T = ½ m y'² + ½ I_x φ'² + ½ I_z ψ'²`` of a body in lateral, roll and yaw."""
    y, phi, psi = (time_derivative(e) for e in (body.y, body.phi, body.psi))
    return Element(name, T=(mass * y**2 + I_x * phi**2 + I_z * psi**2) / 2)


def spring_damper(name: str, k: sp.Expr, c: sp.Expr, deflection: sp.Expr) -> Element:
    """A spring and a damper in parallel on ``deflection`` (linear in q).

    ``V = ½ k δ²`` and ``D = ½ c δ'²`` (docs/model.md, "Equations of motion").
    """
    rate = time_derivative(deflection)
    return Element(name, V=k * deflection**2 / 2, D=c * rate**2 / 2)


# --- wheelset and wheel-rail contact ----------------------------------------------


def _wheelset_inertia(name: str, y: Coordinate, yaw: Coordinate, body: RigidBody) -> Element:
    (w_x, w_y, w_z), (s_psi, s_psid, s_phi, s_phid, s_spin) = wheelset_angular_velocity()
    subs = {
        s_psi: yaw.q,
        s_psid: yaw.qd,
        s_phi: body.phi,
        s_phid: time_derivative(body.phi),
        # the spin perturbation is not a coordinate: the wheelset spins at the rolling speed
        s_spin: SPEED / P.r_0,
    }
    rotation = (P.I_wx * w_x**2 + P.I_wy * w_y**2 + P.I_wz * w_z**2) / 2
    T = P.m_w * y.qd**2 / 2 + rotation.xreplace(subs)
    # the constant ½ I_wy Ω² does not enter Lagrange's equations; keep order 2
    return Element(name, T=order(T, [y.q, y.qd, yaw.q, yaw.qd], 2))


def _wheel_rail_contact(name: str, y: Coordinate, yaw: Coordinate) -> Element:
    small = [y.q, y.qd, yaw.q, yaw.qd]
    spin = SPEED / P.r_0
    q_cr = {y.q: sp.S.Zero, yaw.q: sp.S.Zero}
    q_g = {y.q: sp.S.Zero, yaw.q: sp.S.Zero}
    for s in (+1, -1):  # left wheel (upper sign in docs/model.md), right wheel
        radius = P.r_0 + s * P.lam * y.q
        angle = P.delta_0 + s * P.Delta * y.q / P.a
        # creepages: slip velocity of the contact point over V
        xi_x = (SPEED - spin * radius - s * P.a * yaw.qd) / SPEED
        xi_y = (y.qd - SPEED * yaw.q) / SPEED
        xi_sp = (yaw.qd - s * spin * angle) / SPEED
        F_x = -P.f_33 * xi_x
        F_y = -P.f_11 * xi_y - P.f_12 * xi_sp
        M_z = P.f_12 * xi_y - P.f_22 * xi_sp
        # wheelset axes in track axes; the contact point is the wheelset point (0, ±a)
        x_w = sp.Matrix([sp.cos(yaw.q), sp.sin(yaw.q)])
        y_w = sp.Matrix([-sp.sin(yaw.q), sp.cos(yaw.q)])
        r_c = sp.Matrix([0, y.q]) + s * P.a * y_w
        # creep forces lie along the wheel's rolling and axle directions, so they turn with the yaw
        creep = F_x * x_w + F_y * y_w
        # the normal load's lateral component W tan δ ≈ W δ (small contact angles, paper
        # Section 3.1) points to the track centre along the rail's normal, fixed to the track
        normal = sp.Matrix([0, -s * P.W_app * angle])
        for c in (y, yaw):
            dr = r_c.diff(c.q)
            q_cr[c.q] += creep.dot(dr) + M_z * sp.diff(yaw.q, c.q)
            q_g[c.q] += normal.dot(dr)
    for forces in (q_cr, q_g):
        for key, value in forces.items():
            if order(value, small, 0) != 0:
                raise AssertionError(f"{name}: the static contact forces must balance")
            forces[key] = order(value, small, 1)
    return Element(name, Q_cr=q_cr, Q_g=q_g)


@cache
def _wheelset_template() -> tuple[Coordinate, Coordinate, Element, Element]:
    # every wheelset has the same energies in its own coordinates: derive them once
    y, yaw = coordinate("w1.y"), coordinate("w1.yaw")
    body = RigidBody("w", y.q, yaw.q, P.Gamma * y.q / P.a)
    return y, yaw, _wheelset_inertia("w", y, yaw, body), _wheel_rail_contact("w.contact", y, yaw)


def _rename(element: Element, name: str, subs: dict[sp.Symbol, sp.Symbol]) -> Element:
    return Element(
        name,
        T=sp.sympify(element.T).xreplace(subs),
        V=sp.sympify(element.V).xreplace(subs),
        D=sp.sympify(element.D).xreplace(subs),
        Q_cr={subs.get(k, k): v.xreplace(subs) for k, v in element.Q_cr.items()},
        Q_g={subs.get(k, k): v.xreplace(subs) for k, v in element.Q_g.items()},
    )


def wheelset(name: str, y: Coordinate, yaw: Coordinate) -> tuple[RigidBody, list[Element]]:
    """A wheelset on the rails: inertia, spin gyroscopics, creep and normal forces.

    Implements docs/model.md's "Wheelset" section.

    *Derived here*

    - Kinetic energy from the angular velocity of the spinning wheelset
      (:func:`~railstab.symbolic.kinematics.wheelset_angular_velocity`) with
      roll ``φ_w = Γ y / a`` and spin ``θ' = Ω = V / r_0``, truncated to second
      order: ``T = ½ m_w y'² + ½ I_wx (Γ/a)² y'² + ½ I_wz ψ'² + I_wy Ω (Γ/a) y ψ'``.
      The last term gives, through Lagrange's equations, the spin
      gyroscopics ``+I_wy (V/r_0)(Γ/a) y'`` in yaw and ``−I_wy (V/r_0)(Γ/a) ψ'``
      in lateral, and the second the roll inertia ``I_wx Γ²/a²``.
    - Longitudinal creepage from the rolling radii ``r_L,R = r_0 ± λ y``:
      ``ξ_x = (V − Ω r ∓ a ψ') / V = ∓(a ψ'/V + λ y / r_0)``.
    - Creep generalised forces by virtual work of Kalker's linear law
      ``F_x = −f_33 ξ_x``, ``F_y = −f_11 ξ_y − f_12 ξ_sp``,
      ``M_z = f_12 ξ_y − f_22 ξ_sp`` at the contact points ``(0, ±a)`` of the
      yawing wheelset, the forces along the wheelset's own (yawed) axes; this
      gives docs/model.md's ``Q_y = F_yL + F_yR`` and
      ``Q_ψ = a (F_xR − F_xL) + M_zL + M_zR``.  (Were the creep forces taken
      along the track axes instead, the static spin-creep forces ``±f_12 δ_0 /
      r_0`` that a nonzero δ_0 causes would add ``2 f_12 a δ_0 / r_0`` to the yaw
      stiffness.)
    - Gravitational stiffness by virtual work of the lateral components
      ``∓W_app δ_L,R`` (``δ_L,R = δ_0 ± Δ y / a``) of the normal loads, along
      the rails' normals and so fixed to the track, at the same contact
      points: ``Q_y = −2 W_app Δ y / a`` and ``Q_ψ = 2 W_app a δ_0 sin ψ``, i.e.
      docs/model.md's stiffnesses ``2 W_app Δ / a`` and ``−2 W_app a δ_0``.

    *Taken from docs/model.md as stated*

    - The lateral and spin creepages ``ξ_y = y'/V − ψ`` and
      ``ξ_sp = ψ'/V ∓ δ_L,R / r_0`` (a fuller contact kinematics adds small
      terms such as ``r_0 φ_w'/V`` in ξ_y, which the paper's linearisation
      drops).
    - Small contact angles: the normal load's vertical component is
      ``W_app`` and its lateral component ``W_app δ``; the wheelset's
      vertical motion is not modelled.

    Parameters
    ----------
    name : str
    y, yaw : Coordinate
        The wheelset's lateral and yaw coordinates (track axes).

    Returns
    -------
    body : RigidBody
    elements : list of Element
        The inertia element ``name`` and the contact element ``name.contact``.
    """
    body = RigidBody(name, y.q, yaw.q, P.Gamma * y.q / P.a)
    ty, tyaw, inertia, contact = _wheelset_template()
    subs = {
        a: b for ta, ca in ((ty, y), (tyaw, yaw)) for a, b in ((ta.q, ca.q), (ta.qd, ca.qd), (ta.qdd, ca.qdd))
    }
    return body, [_rename(inertia, name, subs), _rename(contact, f"{name}.contact", subs)]


# --- truck -------------------------------------------------------------------------


def primary_suspension(name: str, wheelset_body: RigidBody, frame: RigidBody, x_w: sp.Expr) -> list[Element]:
    """Two axle boxes at ``y = ±b`` between a wheelset and its truck frame.

    Each box connects the wheelset point ``(0, ±b, 0)`` to the frame point
    ``(x_w, ±b, −h_4)`` (the lateral spring sits ``h_4`` below the frame cg)
    with longitudinal ``k_px, C_px``, lateral ``k_py, C_py`` and vertical
    ``k_pz, C_pz`` spring-dampers on the x, y and z components of the relative
    displacement (docs/model.md, "Truck"): ``±b (ψ_w − ψ_t)``,
    ``y_w − (y_t + x_w ψ_t + h_4 φ_t)``, ``±b (φ_w − φ_t)``.

    Parameters
    ----------
    name : str
    wheelset_body, frame : RigidBody
    x_w : sympy.Expr
        Longitudinal position of the wheelset ahead of the frame cg.

    Returns
    -------
    list of Element
    """
    out = []
    for s, side in ((+1, "left"), (-1, "right")):
        d = wheelset_body.displacement(0, s * P.b, 0) - frame.displacement(x_w, s * P.b, -P.h_4)
        for axis, k, c, comp in (
            ("x", P.k_px, P.C_px, d[0]),
            ("y", P.k_py, P.C_py, d[1]),
            ("z", P.k_pz, P.C_pz, d[2]),
        ):
            out.append(spring_damper(f"{name}.{side}.{axis}", k, c, comp))
    return out


def truck(name: str, coords: list[Coordinate]) -> tuple[TruckBodies, list[Element]]:
    """A two-axle truck: frame, wheelsets at ``+d_f`` and ``−d_r``, primary suspension.

    Parameters
    ----------
    name : str
        ``"t1"`` ...
    coords : list of Coordinate
        The seven truck coordinates in the order ``w1.y, w1.yaw, w2.y, w2.yaw,
        y, yaw, roll`` (docs/model.md, "Articulated trainset").

    Returns
    -------
    bodies : TruckBodies
    elements : list of Element
    """
    w1y, w1yaw, w2y, w2yaw, ty, tyaw, troll = coords
    frame = RigidBody(f"{name}.frame", ty.q, tyaw.q, troll.q)
    elements = [rigid_body_inertia(f"{name}.frame", frame, P.m_t, P.I_tx, P.I_tz)]
    w1, e1 = wheelset(f"{name}.w1", w1y, w1yaw)
    w2, e2 = wheelset(f"{name}.w2", w2y, w2yaw)
    elements += e1 + e2
    elements += primary_suspension(f"{name}.w1.primary", w1, frame, P.d_f)
    elements += primary_suspension(f"{name}.w2.primary", w2, frame, -P.d_r)
    return TruckBodies(frame, (w1, w2)), elements


# --- carbodies, joints and connections -----------------------------------------------


def carbody(name: str, car: RigidBody) -> Element:
    """``½ m_c y_c'² + ½ I_cz ψ_c'² + ½ I_cx φ_c'²`` (docs/model.md, "Articulated trainset")."""
    return rigid_body_inertia(name, car, P.m_c, P.I_cx, P.I_cz)


def joint_mass(name: str, y_joint: Coordinate) -> Element:
    """``½ m_j y_J'²`` of an inner articulation joint (paper Section 3.3)."""
    return Element(name, T=P.m_j * y_joint.qd**2 / 2)


def secondary_lateral(name: str, joint_lateral: sp.Expr, frame: RigidBody) -> Element:
    """Joint-to-truck lateral ``k_sy, C_sy`` between the joint point and the frame
    point ``h_3`` above the frame cg: deflection ``y_J − (y_t − h_3 φ_t)``."""
    return spring_damper(name, P.k_sy, P.C_sy, joint_lateral - frame.lateral(z=P.h_3))


def secondary_springs(
    name: str, car: RigidBody, x_car: sp.Expr, frame: RigidBody, yaw: bool
) -> list[Element]:
    """The pair of secondary springs ``k_sz`` and dampers ``C_sz`` at ``y = ±p``
    between a carbody and the truck under it.

    Vertically they act on ``±p (φ_c − φ_t)``.  With ``yaw`` (the end trucks,
    the reading of docs/model.md of the paper's "yaw stiffness (N/m)") the same
    springs and dampers also act longitudinally, on ``∓p (ψ_c − ψ_t)``, which
    is the yaw resistance ``2 k_sz p²``, ``2 C_sz p²``.

    Parameters
    ----------
    name : str
    car : RigidBody
    x_car : sympy.Expr
        Longitudinal position of the truck relative to the carbody cg.
    frame : RigidBody
    yaw : bool
    """
    out = []
    for s, side in ((+1, "left"), (-1, "right")):
        d = car.displacement(x_car, s * P.p, 0) - frame.displacement(0, s * P.p, 0)
        out.append(spring_damper(f"{name}.{side}.z", P.k_sz, P.C_sz, d[2]))
        if yaw:
            out.append(spring_damper(f"{name}.{side}.x", P.k_sz, P.C_sz, d[0]))
    return out


def yaw_connection(name: str, k: sp.Expr, c: sp.Expr, car: RigidBody, frame: RigidBody) -> Element:
    """A car-to-truck yaw spring-damper (``k_jtf, C_jtf`` or ``k_jtm, C_jtm``) on ``ψ_c − ψ_t``."""
    return spring_damper(name, k, c, car.psi - frame.psi)


def car_to_car(name: str, ahead: RigidBody, behind: RigidBody) -> list[Element]:
    """Inter-car roll ``k_cx, C_cx`` on ``φ_i − φ_i+1`` and yaw ``k_cz, C_cz`` on ``ψ_i − ψ_i+1``."""
    return [
        spring_damper(f"{name}.roll", P.k_cx, P.C_cx, ahead.phi - behind.phi),
        spring_damper(f"{name}.yaw", P.k_cz, P.C_cz, ahead.psi - behind.psi),
    ]
