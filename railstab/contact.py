r"""Where the creep coefficients come from: Hertz contact and Kalker's linear theory.

Table 2 of the paper gives the creep coefficients ``f_11``, ``f_12``, ``f_22``
and ``f_33`` as numbers.  This module computes them from the wheel-rail
contact, in two steps.

1. **Hertz.**  Two smooth elastic bodies pressed together by a normal load
   ``N`` touch on an ellipse with semi-axes ``a_e`` (along the rail, the
   rolling direction x) and ``b_e`` (across it, y).  Near the contact the gap
   between the undeformed surfaces is ``A x² + B y²``, with the curvature
   sums

   .. math::

       A = \tfrac12\left(\frac{1}{r_w} + \frac{1}{R_{rx}}\right), \qquad
       B = \tfrac12\left(\frac{1}{R_{wy}} + \frac{1}{R_{ry}}\right),

   where ``r_w`` is the wheel's rolling radius, ``R_wy`` its transverse
   profile radius (infinite for a conical tread), ``R_ry`` the rail head's
   transverse radius and ``R_rx`` the rail's longitudinal radius (infinite on
   straight track).  Let ``m ≥ n`` be the major and minor semi-axes, the
   major one lying in the direction of the smaller curvature sum, and
   ``e² = 1 − n²/m²``.  With the complete elliptic integrals ``K(e)``,
   ``E(e)`` (``scipy.special.ellipk``/``ellipe`` take ``e²``) Hertz's
   solution is (Johnson, *Contact Mechanics*, 1985, §4.2)

   .. math::

       \frac{A_{\max}}{A_{\min}} = \frac{(m/n)^2 E(e) - K(e)}{K(e) - E(e)},
       \qquad
       m^3 = \frac{3 N \,[K(e) - E(e)]}{2\pi e^2 E^* A_{\min}},
       \qquad
       p_0 = \frac{3 N}{2 \pi a_e b_e},

   with the contact modulus ``E* = E / (2 (1 − ν²))`` for two bodies of the
   same steel.  The first relation fixes the shape (solved numerically for
   ``e``), the second the size.  For equal curvature sums the ellipse is a
   circle of radius ``(3 N R / (4 E*))^{1/3}``, ``R = 1/(2A)``.

2. **Kalker.**  Kalker's linear theory of rolling contact (no slip anywhere
   in the contact, small creepages) gives, per wheel, with the shear modulus
   ``G = E / (2 (1 + ν))``,

   .. math::

       f_{33} = G\, a_e b_e\, C_{11}, \qquad
       f_{11} = G\, a_e b_e\, C_{22}, \qquad
       f_{12} = G\, (a_e b_e)^{3/2} C_{23}, \qquad
       f_{22} = G\, (a_e b_e)^{2}\, C_{33},

   where Kalker's dimensionless coefficients ``C_ij`` depend only on the
   axis ratio and on Poisson's ratio.  They are tabulated in
   :data:`KALKER_TABLE` and interpolated by :func:`kalker_coefficients`.

The paper's notation is kept: ``f_33`` longitudinal, ``f_11`` lateral,
``f_12`` lateral/spin, ``f_22`` spin (docs/model.md, "Wheelset").

Main entry points: :func:`creep_coefficients` (any wheel and rail),
:func:`contact_from_parameters` (the wheel of a :class:`~railstab.Parameters`
set) and :meth:`ContactResult.compare_with_table2`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq
from scipy.special import ellipe, ellipkm1

from .parameters import Parameters, baseline

__all__ = [
    "KALKER_SOURCE",
    "KALKER_NU",
    "KALKER_RATIOS",
    "KALKER_TABLE",
    "STEEL_YOUNGS_MODULUS",
    "STEEL_POISSON_RATIO",
    "HertzContact",
    "ContactResult",
    "hertz_contact",
    "kalker_coefficients",
    "creep_coefficients",
    "contact_from_parameters",
]

#: Young's modulus of wheel and rail steel, Pa.
STEEL_YOUNGS_MODULUS = 2.1e11
#: Poisson's ratio of wheel and rail steel.
STEEL_POISSON_RATIO = 0.3

KALKER_SOURCE = (
    "J. J. Kalker, Three-dimensional elastic bodies in rolling contact, Kluwer (Solid Mechanics "
    "and its Applications 2), Dordrecht, 1990, Appendix E, Table E3 (first published in "
    "J. J. Kalker, On the rolling contact of two elastic bodies in the presence of dry friction, "
    "thesis, TH Delft, 1967)"
)
"""Where :data:`KALKER_TABLE` comes from."""

#: Poisson's ratios of the table's columns.
KALKER_NU = (0.0, 0.25, 0.5)

# --- Kalker's table -------------------------------------------------------
# One row per axis ratio, in the table's own order: a/b = 0.1 ... 1.0
# (contact ellipse short in the rolling direction), then b/a = 0.9 ... 0.1
# (long in the rolling direction).  a is the semi-axis along the rolling
# direction x, b across it.  Each row: C11, C22, C23, C33, each for
# ν = 0, 0.25, 0.5.
#
# Checks made on entry (see also tests/test_contact.py):
# * C11, C22 and C23 agree entry by entry with the independent transcription
#   of Table E3 in the open-source CONTACT program of Vollebregt & Kalker
#   (module m_hertz).  One copy of that transcription has C23 = 1.15 at
#   a/b = 0.8, ν = 0.25; the other copy and the smooth run of the column
#   (1.03, 1.14, 1.25, 1.36, 1.47) give 1.25, which is entered here.
# * C11 = C22 at ν = 0, as the theory requires.
# * The a/b → 0 asymptotes C11 → π²/(4(1−ν)), C22 → π²/4 and
#   C33 → π²/(16 (1−ν) (a/b)) match the a/b = 0.1 row to within a few per cent.
#   The C33 column could not be cross-checked against a second transcription.
#             C11                 C22                 C23                   C33
_ROWS = (
    # a/b
    (0.1, (2.51, 3.31, 4.85), (2.51, 2.52, 2.53), (0.334, 0.473, 0.731), (6.42, 8.28, 11.7)),
    (0.2, (2.59, 3.37, 4.81), (2.59, 2.63, 2.66), (0.483, 0.603, 0.809), (3.46, 4.27, 5.66)),
    (0.3, (2.68, 3.44, 4.80), (2.68, 2.75, 2.81), (0.607, 0.715, 0.889), (2.49, 2.96, 3.72)),
    (0.4, (2.78, 3.53, 4.82), (2.78, 2.88, 2.98), (0.720, 0.823, 0.977), (2.02, 2.32, 2.77)),
    (0.5, (2.88, 3.62, 4.83), (2.88, 3.01, 3.14), (0.827, 0.929, 1.07), (1.74, 1.93, 2.22)),
    (0.6, (2.98, 3.72, 4.91), (2.98, 3.14, 3.31), (0.930, 1.03, 1.18), (1.56, 1.68, 1.86)),
    (0.7, (3.09, 3.81, 4.97), (3.09, 3.28, 3.48), (1.03, 1.14, 1.29), (1.43, 1.50, 1.60)),
    (0.8, (3.19, 3.91, 5.05), (3.19, 3.41, 3.65), (1.13, 1.25, 1.40), (1.34, 1.37, 1.42)),
    (0.9, (3.29, 4.01, 5.12), (3.29, 3.54, 3.82), (1.23, 1.36, 1.51), (1.27, 1.27, 1.27)),
    (1.0, (3.40, 4.12, 5.20), (3.40, 3.67, 3.98), (1.33, 1.47, 1.63), (1.21, 1.19, 1.16)),
    # b/a (given here as a/b = 1 / (b/a))
    (1 / 0.9, (3.51, 4.22, 5.30), (3.51, 3.81, 4.16), (1.44, 1.59, 1.77), (1.16, 1.11, 1.06)),
    (1 / 0.8, (3.65, 4.36, 5.42), (3.65, 3.99, 4.39), (1.58, 1.75, 1.94), (1.10, 1.04, 0.954)),
    (1 / 0.7, (3.82, 4.54, 5.58), (3.82, 4.21, 4.67), (1.76, 1.95, 2.18), (1.05, 0.965, 0.852)),
    (1 / 0.6, (4.06, 4.78, 5.80), (4.06, 4.50, 5.04), (2.01, 2.23, 2.50), (1.01, 0.892, 0.751)),
    (1 / 0.5, (4.37, 5.10, 6.11), (4.37, 4.90, 5.56), (2.35, 2.62, 2.96), (0.958, 0.819, 0.650)),
    (1 / 0.4, (4.84, 5.57, 6.57), (4.84, 5.48, 6.31), (2.88, 3.24, 3.70), (0.912, 0.747, 0.549)),
    (1 / 0.3, (5.57, 6.34, 7.34), (5.57, 6.40, 7.51), (3.79, 4.32, 5.01), (0.868, 0.674, 0.446)),
    (1 / 0.2, (6.96, 7.78, 8.82), (6.96, 8.14, 9.79), (5.72, 6.63, 7.89), (0.828, 0.601, 0.341)),
    (1 / 0.1, (10.7, 11.7, 12.9), (10.7, 12.8, 16.0), (12.2, 14.6, 18.0), (0.795, 0.526, 0.228)),
)

#: Axis ratios a/b of the table's rows (a along the rolling direction), increasing.
KALKER_RATIOS = np.array([row[0] for row in _ROWS])

KALKER_TABLE: dict[str, np.ndarray] = {
    name: np.array([row[1 + k] for row in _ROWS]) for k, name in enumerate(("C11", "C22", "C23", "C33"))
}
"""Kalker's coefficients, ``KALKER_TABLE["C11"][i, j]`` at ``a/b = KALKER_RATIOS[i]``
and ``ν = KALKER_NU[j]`` (source: :data:`KALKER_SOURCE`)."""


def _table_coordinate(ratio: np.ndarray | float) -> np.ndarray:
    """The table's own, evenly spaced abscissa: ``a/b − 1`` for ``a ≤ b``
    (−0.9 … 0) and ``1 − b/a`` for ``a ≥ b`` (0 … 0.9).

    Interpolating in it rather than in ``a/b`` keeps the nodes evenly spaced
    on both halves of the table, so neither half is squeezed.
    """
    r = np.asarray(ratio, dtype=float)
    return np.where(r <= 1.0, r - 1.0, 1.0 - 1.0 / r)


# One shape-preserving cubic (PCHIP) per coefficient and per ν column,
# through the nodes: between two nodes it stays between their values, so
# it never overshoots where a plain spline could (the columns are monotone
# in the axis ratio except C11 at ν = 0.5, which dips slightly near
# a/b = 0.3 in Kalker's table).
_INTERPOLANTS = {
    name: [PchipInterpolator(_table_coordinate(KALKER_RATIOS), values[:, j]) for j in range(3)]
    for name, values in KALKER_TABLE.items()
}


def _check_number(name: str, value: Any, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} = {value!r} is not a number; a real number in {unit} is allowed")
    return float(value)


def _check_poisson(nu: Any) -> float:
    nu = _check_number("poisson_ratio", nu, "1")
    if not (0.0 <= nu <= 0.5):
        raise ValueError(
            f"poisson_ratio = {nu!r} is not allowed: Kalker's table covers 0 <= ν <= 0.5 (steel: about 0.3)"
        )
    return nu


def kalker_coefficients(ratio: float, poisson_ratio: float = STEEL_POISSON_RATIO) -> dict[str, float]:
    r"""Kalker's coefficients ``C11, C22, C23, C33`` at an axis ratio and Poisson's ratio.

    Parameters
    ----------
    ratio : float
        ``a/b``, the semi-axis along the rolling direction over the one
        across it; the table covers ``0.1 <= a/b <= 10``.
    poisson_ratio : float
        ``ν``, in ``[0, 0.5]``.

    Returns
    -------
    dict
        ``{"C11": ..., "C22": ..., "C23": ..., "C33": ...}``, dimensionless.

    Notes
    -----
    Along the axis ratio each column is interpolated by a shape-preserving
    cubic (PCHIP, no overshoot between nodes) in the table's own abscissa (``a/b − 1`` below 1, ``1 − b/a``
    above).  Across ν the three columns are joined by the parabola through
    the reciprocals ``1/C`` at ν = 0, 0.25, 0.5: for narrow ellipses Kalker's
    asymptotes go as ``C11 ∝ 1/(1 − ν)``, so ``1/C`` is close to linear in ν
    and a parabola in it is more faithful than one in ``C``.  At the table's
    nodes both interpolations return the table's values exactly.

    Raises
    ------
    ValueError
        For a ratio outside the table or ν outside ``[0, 0.5]``.
    """
    ratio = _check_number("ratio", ratio, "1 (a/b)")
    nu = _check_poisson(poisson_ratio)
    lo, hi = KALKER_RATIOS[0], KALKER_RATIOS[-1]
    # a small tolerance so that 1 / (1 / 0.1) style round-off stays inside
    if not (lo * (1 - 1e-12) <= ratio <= hi * (1 + 1e-12)):
        raise ValueError(
            f"ratio a/b = {ratio!r} is outside Kalker's table ({lo:g} <= a/b <= {hi:g}); "
            "the contact ellipse is too slender for the tabulated linear theory"
        )
    s = float(np.clip(_table_coordinate(ratio), -0.9, 0.9))
    # Lagrange basis of the parabola through ν = 0, 0.25, 0.5
    weights = (
        (nu - 0.25) * (nu - 0.5) / ((0.0 - 0.25) * (0.0 - 0.5)),
        (nu - 0.0) * (nu - 0.5) / ((0.25 - 0.0) * (0.25 - 0.5)),
        (nu - 0.0) * (nu - 0.25) / ((0.5 - 0.0) * (0.5 - 0.25)),
    )
    out = {}
    for name, columns in _INTERPOLANTS.items():
        values = [float(c(s)) for c in columns]
        for j, nu_j in enumerate(KALKER_NU):
            if nu == nu_j:  # exactly the table's column: no round-off from the parabola
                out[name] = values[j]
                break
        else:
            out[name] = 1.0 / sum(w / v for w, v in zip(weights, values, strict=True))
    return out


@dataclass(frozen=True)
class HertzContact:
    """A Hertz contact ellipse.

    Attributes
    ----------
    a, b : float
        Semi-axes along the rolling direction (x) and across it (y), m.
    max_pressure : float
        Peak contact pressure ``p_0 = 3 N / (2 π a b)``, Pa.
    mean_pressure : float
        ``N / (π a b)``, Pa.
    approach : float
        Approach of distant points of the two bodies, m.
    A, B : float
        Curvature sums along x and y, 1/m.
    eccentricity : float
        ``e = sqrt(1 − (minor/major)²)``.
    contact_modulus : float
        ``E* = E / (2 (1 − ν²))``, Pa.
    """

    a: float
    b: float
    max_pressure: float
    mean_pressure: float
    approach: float
    A: float
    B: float
    eccentricity: float
    contact_modulus: float

    @property
    def ratio(self) -> float:
        """``a/b`` (rolling direction over lateral)."""
        return self.a / self.b

    @property
    def area(self) -> float:
        """``π a b``, m²."""
        return math.pi * self.a * self.b


def _curvature(radius: float) -> float:
    return 0.0 if math.isinf(radius) else 1.0 / radius


def _shape_ratio(k: float) -> float:
    """``A_max/A_min`` of an ellipse with axis ratio ``k = minor/major`` (Hertz)."""
    m = 1.0 - k * k  # e², the parameter of scipy's elliptic integrals
    # ellipkm1(k²) = K(1 − k²) is accurate for slender ellipses, where
    # ellipk(m) would lose digits as m → 1.
    K, E = float(ellipkm1(k * k)), float(ellipe(m))
    return (E / (k * k) - K) / (K - E)


def hertz_contact(
    normal_load: float,
    wheel_radius: float,
    rail_head_radius: float,
    *,
    wheel_profile_radius: float = math.inf,
    rail_radius: float = math.inf,
    youngs_modulus: float = STEEL_YOUNGS_MODULUS,
    poisson_ratio: float = STEEL_POISSON_RATIO,
) -> HertzContact:
    r"""The Hertz contact ellipse of a wheel on a rail (same material).

    Parameters
    ----------
    normal_load : float
        ``N`` > 0, N (per wheel).
    wheel_radius : float
        Rolling radius ``r_w`` > 0, m.
    rail_head_radius : float
        Transverse radius of the rail head ``R_ry`` > 0, m.
    wheel_profile_radius : float, optional
        Transverse radius of the wheel tread ``R_wy``, m: ``inf`` (default)
        for a conical tread, positive for a convex one, negative for a
        concave (worn, hollow) one, which must then be flatter than the rail
        head (``|R_wy| > R_ry``) so that the surfaces still touch at a point.
    rail_radius : float, optional
        Longitudinal radius of the rail ``R_rx`` > 0, m; ``inf`` (default) on
        straight track.
    youngs_modulus : float, optional
        ``E`` > 0, Pa (steel by default).
    poisson_ratio : float, optional
        ``ν`` in ``[0, 0.5]``.

    Returns
    -------
    HertzContact

    Notes
    -----
    Solves Hertz's shape relation (module docstring) for the axis ratio
    ``k = minor/major`` by Brent's method, then

    .. math::

        m^3 = \frac{3 N (K - E)}{2 \pi e^2 E^* A_{\min}}, \qquad
        \delta = \frac{3 N K(e)}{2 \pi m E^*}

    for the major semi-axis and the approach.  Equal curvature sums give a
    circle and the closed forms ``a = (3 N R / (4 E*))^{1/3}``,
    ``δ = a² / R`` with ``R = 1/(2A)``.

    Raises
    ------
    ValueError
        Naming the input that is not allowed.
    """
    N = _check_number("normal_load", normal_load, "N")
    r_w = _check_number("wheel_radius", wheel_radius, "m")
    r_ry = _check_number("rail_head_radius", rail_head_radius, "m")
    r_wy = _check_number("wheel_profile_radius", wheel_profile_radius, "m")
    r_rx = _check_number("rail_radius", rail_radius, "m")
    E = _check_number("youngs_modulus", youngs_modulus, "Pa")
    nu = _check_poisson(poisson_ratio)
    if not (math.isfinite(N) and N > 0.0):
        raise ValueError(f"normal_load = {N!r} N is not allowed: the wheel must press on the rail, N > 0")
    for name, value in (("wheel_radius", r_w), ("rail_head_radius", r_ry)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} = {value!r} m is not allowed: a finite radius > 0 is needed")
    if not (r_rx > 0.0) or math.isnan(r_rx):
        raise ValueError(f"rail_radius = {r_rx!r} m is not allowed: a radius > 0 (inf for straight track)")
    if r_wy == 0.0 or math.isnan(r_wy):
        raise ValueError(
            f"wheel_profile_radius = {r_wy!r} m is not allowed: non-zero (inf for a cone, < 0 for a hollow tread)"
        )
    if not (math.isfinite(E) and E > 0.0):
        raise ValueError(f"youngs_modulus = {E!r} Pa is not allowed: a finite modulus > 0 is needed")

    A = 0.5 * (_curvature(r_w) + _curvature(r_rx))
    B = 0.5 * (_curvature(r_wy) + _curvature(r_ry))
    if not B > 0.0:
        raise ValueError(
            f"wheel_profile_radius = {r_wy!r} m with rail_head_radius = {r_ry!r} m is not allowed: "
            "a hollow tread must be flatter than the rail head (|R_wy| > R_ry) for a Hertz point contact"
        )
    E_star = E / (2.0 * (1.0 - nu * nu))
    A_min, A_max = min(A, B), max(A, B)
    beta = A_max / A_min

    if beta - 1.0 < 1e-12:
        # circle: the shape relation is 0/0 here; use the closed form
        R = 1.0 / (2.0 * A_min)
        major = minor = (3.0 * N * R / (4.0 * E_star)) ** (1.0 / 3.0)
        approach = major**2 / R
        e = 0.0
    else:
        # _shape_ratio falls from +inf (k → 0) to 1 (k → 1): one root
        k = brentq(lambda k: _shape_ratio(k) - beta, 1e-8, 1.0 - 1e-9, xtol=1e-15, rtol=1e-14)
        e2 = 1.0 - k * k
        K, Ee = float(ellipkm1(k * k)), float(ellipe(e2))
        major = (3.0 * N * (K - Ee) / (2.0 * math.pi * e2 * E_star * A_min)) ** (1.0 / 3.0)
        minor = k * major
        approach = 3.0 * N * K / (2.0 * math.pi * major * E_star)
        e = math.sqrt(e2)
    # the major axis lies along the direction of the smaller curvature sum
    a, b = (major, minor) if A <= B else (minor, major)
    return HertzContact(
        a=a,
        b=b,
        max_pressure=3.0 * N / (2.0 * math.pi * a * b),
        mean_pressure=N / (math.pi * a * b),
        approach=approach,
        A=A,
        B=B,
        eccentricity=e,
        contact_modulus=E_star,
    )


#: The coefficient names, in the order used by results and comparisons.
COEFFICIENT_NAMES = ("f_11", "f_12", "f_22", "f_33")


@dataclass(frozen=True)
class ContactResult:
    """Creep coefficients of one wheel from Hertz contact and Kalker's linear theory.

    Attributes
    ----------
    f_11, f_12, f_22, f_33 : float
        Lateral (N), lateral/spin (N·m), spin (N·m²) and longitudinal (N)
        creep coefficients, per wheel, in the paper's notation.
    hertz : HertzContact
        The contact ellipse (semi-axes ``a`` along and ``b`` across the
        rail, pressures).
    C : dict
        Kalker's coefficients ``C11, C22, C23, C33`` used.
    shear_modulus : float
        ``G = E / (2 (1 + ν))``, Pa.
    inputs : dict
        The inputs (load, radii, material), SI units.
    """

    f_11: float
    f_12: float
    f_22: float
    f_33: float
    hertz: HertzContact
    C: dict[str, float]
    shear_modulus: float
    inputs: dict[str, float] = field(default_factory=dict)

    @property
    def a(self) -> float:
        """Semi-axis along the rolling direction, m."""
        return self.hertz.a

    @property
    def b(self) -> float:
        """Semi-axis across the rail, m."""
        return self.hertz.b

    @property
    def max_pressure(self) -> float:
        """Peak Hertz pressure, Pa."""
        return self.hertz.max_pressure

    def coefficients(self) -> dict[str, float]:
        """``{"f_11": ..., "f_12": ..., "f_22": ..., "f_33": ...}``."""
        return {name: getattr(self, name) for name in COEFFICIENT_NAMES}

    def compare_with_table2(self, params: Parameters | None = None) -> dict[str, dict[str, float | None]]:
        """These coefficients beside Table 2's (or those of ``params``).

        Returns
        -------
        dict
            ``{name: {"kalker": value, "table2": value, "ratio": kalker/table2}}``
            for each coefficient; ``ratio`` is ``None`` where the table's
            value is 0 (Table 2 sets ``f_22 = 0``).

        Notes
        -----
        Table 2's values are the paper's choice for its hypothetical
        trainset; creep coefficients used in vehicle studies are often
        reduced from Kalker's to allow for contamination and roughness.  The
        ratios are reported as they come; nothing is fitted.
        """
        params = baseline() if params is None else params
        out: dict[str, dict[str, float | None]] = {}
        for name in COEFFICIENT_NAMES:
            ours, theirs = getattr(self, name), getattr(params, name)
            out[name] = {"kalker": ours, "table2": theirs, "ratio": ours / theirs if theirs != 0.0 else None}
        return out

    def as_parameters(self, params: Parameters | None = None, *, scale: float = 1.0) -> Parameters:
        """A copy of ``params`` (Table 2 by default) with these creep coefficients.

        Parameters
        ----------
        params : Parameters, optional
        scale : float
            A factor applied to all four coefficients (1 = Kalker's values),
            for the reduced coefficients often used for real rails.
        """
        params = baseline() if params is None else params
        scale = _check_number("scale", scale, "1")
        if not (math.isfinite(scale) and scale >= 0.0):
            raise ValueError(f"scale = {scale!r} is not allowed: a finite factor >= 0 is needed")
        return params.replace(**{n: scale * getattr(self, n) for n in COEFFICIENT_NAMES})

    def to_dict(self) -> dict[str, Any]:
        """Plain ``{name: float}`` form (an infinite radius stays ``inf``)."""
        return {
            **self.coefficients(),
            "a_m": self.a,
            "b_m": self.b,
            "ratio_a_over_b": self.hertz.ratio,
            "max_pressure_pa": self.max_pressure,
            "shear_modulus_pa": self.shear_modulus,
            **{k: float(v) for k, v in self.C.items()},
            **{f"input_{k}": v for k, v in self.inputs.items()},
        }


def creep_coefficients(
    normal_load: float,
    wheel_radius: float,
    rail_head_radius: float,
    *,
    wheel_profile_radius: float = math.inf,
    rail_radius: float = math.inf,
    youngs_modulus: float = STEEL_YOUNGS_MODULUS,
    poisson_ratio: float = STEEL_POISSON_RATIO,
) -> ContactResult:
    r"""Kalker's linear creep coefficients of a wheel on a rail.

    Parameters
    ----------
    normal_load : float
        ``N`` > 0, N per wheel (Table 2's ``W_app``).
    wheel_radius : float
        Rolling radius > 0, m (Table 2's ``r_0``).
    rail_head_radius : float
        Transverse radius of the rail head > 0, m (about 0.3 m for a UIC 60
        rail's crown).
    wheel_profile_radius, rail_radius, youngs_modulus, poisson_ratio :
        As in :func:`hertz_contact`.

    Returns
    -------
    ContactResult

    Notes
    -----
    With the Hertz semi-axes ``a`` (rolling direction) and ``b``, and
    ``G = E / (2 (1 + ν))``:

    .. math::

        f_{33} = G a b C_{11}, \quad f_{11} = G a b C_{22}, \quad
        f_{12} = G (ab)^{3/2} C_{23}, \quad f_{22} = G (ab)^2 C_{33}.

    Since ``ab ∝ N^{2/3}`` at fixed geometry, ``f_11`` and ``f_33`` grow as
    ``N^{2/3}``, ``f_12`` as ``N`` and ``f_22`` as ``N^{4/3}``; the axis ratio
    and so the ``C_ij`` do not depend on the load.

    Examples
    --------
    >>> from railstab.contact import creep_coefficients
    >>> c = creep_coefficients(150e3, 0.45, 0.3)
    >>> round(c.a / c.b, 2) > 1    # longer along the rail than across it
    True
    """
    hertz = hertz_contact(
        normal_load,
        wheel_radius,
        rail_head_radius,
        wheel_profile_radius=wheel_profile_radius,
        rail_radius=rail_radius,
        youngs_modulus=youngs_modulus,
        poisson_ratio=poisson_ratio,
    )
    nu = float(poisson_ratio)
    G = float(youngs_modulus) / (2.0 * (1.0 + nu))
    C = kalker_coefficients(hertz.ratio, nu)
    ab = hertz.a * hertz.b
    return ContactResult(
        f_11=G * ab * C["C22"],
        f_12=G * ab**1.5 * C["C23"],
        f_22=G * ab**2 * C["C33"],
        f_33=G * ab * C["C11"],
        hertz=hertz,
        C=C,
        shear_modulus=G,
        inputs={
            "normal_load": float(normal_load),
            "wheel_radius": float(wheel_radius),
            "rail_head_radius": float(rail_head_radius),
            "wheel_profile_radius": float(wheel_profile_radius),
            "rail_radius": float(rail_radius),
            "youngs_modulus": float(youngs_modulus),
            "poisson_ratio": nu,
        },
    )


def contact_from_parameters(
    params: Parameters | None = None,
    *,
    rail_head_radius: float = 0.3,
    wheel_profile_radius: float = math.inf,
    youngs_modulus: float = STEEL_YOUNGS_MODULUS,
    poisson_ratio: float = STEEL_POISSON_RATIO,
) -> ContactResult:
    """The creep coefficients of the wheel of a parameter set.

    Uses the set's load per wheel ``W_app`` and rolling radius ``r_0``
    (Table 2: 150 kN, 0.45 m).  The paper gives neither the rail nor the
    wheel profile nor the material; the defaults are a rail head of 0.3 m
    transverse radius, a conical tread and steel (E = 210 GPa, ν = 0.3) —
    assumptions of railstab, not of the paper.

    Parameters
    ----------
    params : Parameters, optional
        Table 2 when omitted.
    rail_head_radius, wheel_profile_radius, youngs_modulus, poisson_ratio :
        As in :func:`hertz_contact`.

    Returns
    -------
    ContactResult
    """
    params = baseline() if params is None else params
    if not isinstance(params, Parameters):
        raise TypeError(f"params must be a railstab.Parameters, not {type(params).__name__}")
    return creep_coefficients(
        params.W_app,
        params.r_0,
        rail_head_radius,
        wheel_profile_radius=wheel_profile_radius,
        youngs_modulus=youngs_modulus,
        poisson_ratio=poisson_ratio,
    )
