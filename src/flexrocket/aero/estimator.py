"""Built-in semi-empirical aerodynamic estimator, for vehicles that have no DATCOM run.

:func:`estimate` turns a parametric :class:`~flexrocket.geometry.Vehicle` into
:class:`~flexrocket.aero.table.AeroTable` objects over Mach — the body alone, each fin set (one
panel), and the whole vehicle — by the extended Barrowman method as OpenRocket implements it,
with supersonic linear theory for the fins and OpenRocket's drag build-up.

References (cited below by short name)
--------------------------------------
* **TD** — S. Niskanen, *OpenRocket technical documentation*, for OpenRocket 13.05 (2013).
  Chapter 3 and Appendix B; equation numbers as in that edition (counted from its LaTeX
  source, ``doc/techdoc/chapter-aerodynamic-properties.tex``).
* **OR** — OpenRocket source, ``core/.../aerodynamics/barrowman/FinSetCalc.java``,
  ``SymmetricComponentCalc.java`` and ``BarrowmanCalculator.java``; where the code and TD
  differ, the choice is stated.
* J. S. Barrowman, *The practical calculation of the aerodynamic characteristics of slender
  finned vehicles*, M.Sc. thesis, Catholic University of America, 1967.
* Ackeret linear supersonic theory and the rectangular-wing tip correction: e.g. J. D. Anderson,
  *Modern Compressible Flow*, §9.7; H. W. Liepmann & A. Roshko, *Elements of Gasdynamics*, §8.
* Slender-body theory for the body's rate derivatives: M. J. Hemsch (ed.), *Tactical Missile
  Aerodynamics*, ch. 3 (Nielsen's slender-body results); TD eqs. 3.15–3.19 give the same
  local-force law.

What is computed
----------------
Normal force and centre of pressure (α = 0 slopes; TD §3.2):

* nose, transitions, boat tail and diameter steps: C_Nα = 2 (A_aft − A_fore)/A_ref
  (TD eq. 3.19), cp at (l·A_aft − V)/(A_aft − A_fore) from the component's fore end
  (TD eq. 3.28): 2L/3 for a cone, L − V/A_base for ogive, von Kármán, Haack, ellipsoid (closed-
  form volumes); a diameter step is a zero-length transition at its station. The body C_Nα and
  cp are taken as Mach-independent (TD §3.2.1, as OpenRocket does).
* body lift (Galejs, TD eq. 3.26): C_N = K (A_plan/A_ref) sin²α, K = 1.1, at the planform
  centroid (TD eq. 3.27); zero slope at α = 0, so it enters only the α-dependent ``cn``/``cm``.
  With the potential part, C_N,body(α) = C_Nα sin α + K (A_plan/A_ref) sin α |sin α| (as OR).
* one fin panel, subsonic (M ≤ 0.9): Barrowman/Diederich TD eq. 3.40,
  (C_Nα)_1 = (2π s²/A_ref) / (1 + √(1 + (β s²/(A_fin cos Γ_c))²)), β = √(1 − M²);
  supersonic (M ≥ 1.2): Ackeret, 4/β per unit planform area, with the rectangular-wing tip
  Mach-cone loss, (C_Nα)_1 = (A_fin/A_ref)(4/β)(1 − 1/(2βA)), A = 2s²/A_fin the aspect ratio of
  the two-panel wing; for βA < 1 (tip cones cross the panel) the per-area slope is the
  quadratic A (π/2 + (2 − π/2)(2x − x²)), x = βA, joining slender-wing theory's πA/2 at β = 0
  to the linear-theory value 2A at βA = 1 with matching slope, so it stays finite as β → 0
  and is C¹ in Mach. Busemann's second-order term
  cancels between the two faces of a flat plate and the third-order term only adds an α²
  correction, so neither is used. Transonic (0.9 < M < 1.2): a cubic Hermite in Mach between
  the two formulas, matching value and slope at both ends (C¹). OR blends 0.9–1.5 with a
  quartic and uses K1 = 2/β per unit area supersonically — half the two-sided flat-plate value
  4/β; this module uses 4/β.
* fin–body interference: the fin in the presence of the body, K_T(B) = 1 + r_t/(s + r_t)
  (TD eqs. 3.55–3.56, the classical Barrowman factor OR's FinSetCalc uses, at every Mach), plus
  the lift the panel carries onto the body, K_B(W), at supersonic speeds by the planar linear
  theory of NACA TR-1307 (Pitts, Nielsen & Kaattari 1957; :mod:`flexrocket.aero.carryover`:
  the body a zero-incidence strip 2r_t wide, the panel's source sheet spreading onto it inside
  its Mach cones, with Evvard's tip correction, alongside the root chord) for M ≥ 1.2, none for
  M ≤ 0.9 (Barrowman/OR), a C¹ cubic Hermite between, the sum K_T(B) + K_B(W) capped at
  slender-body theory's (1 + r_t/(r_t + s))² (TR-1307's limit); the carry-over's centre of
  pressure (2c_r/3 for a wide body) is weighted into the panel's, at the root spanwise. The fin–fin
  factor for N_tot > 4 parallel fins (1, 0.948, 0.913, 0.854, 0.81, 0.75; TD eq. 3.54)
  multiplies both. The set's pitch-plane slope is Σ_i cos²φ_i × (one panel), = N/2 for N ≥ 3
  (TD eqs. 3.52–3.53). A panel's own deflection relative to the body (twist, bending slope)
  carries the slender-body deflection factors instead, k_W(B) + k_B(W) = K_W(B)^SBT(τ)
  (TR-1307; the values Missile DATCOM prints as KK-W(B) + KK-B(W)): the fin table's
  ``deflection_ratio`` = that sum over this module's K_T(B) + K_B(W) (`aero.interference`).
* fin cp: on the MAC (TD eqs. 3.30–3.34, Barrowman's closed form for a trapezoid) at 25 % below
  M 0.5, Fleeman's (AR β − 0.67)/(2 AR β − 1) above M 2 (TD eq. 3.35, AR β floored at 1), and
  the fifth-order polynomial of TD eq. 3.36 between (solved exactly here; OR's hard-coded
  coefficients agree to 1e-5).

Damping (per q̂ = q l_ref/(2V), p̂ = p l_ref/(2V), α̇̂ = α̇ l_ref/(2V); moments nose-up positive
about ``moment_reference`` x_m):

* fins, quasi-steady: each set sees Δα = q (x_f − x_m)/V, so C_Nq = 2 C_Nα,set (x_f − x_m)/l and
  C_mq = −2 C_Nα,set ((x_f − x_m)/l)². This is the linear counterpart of OR's quadratic fin
  damping moment (TD eq. 3.60), which is not a derivative and is not used.
* body, slender-body theory with the local force law of TD eq. 3.15 applied to the local
  incidence α + q(x − x_m)/V: C_Nq = 4 (A_b/A_ref)(x_b − x_m)/l,
  C_mq = 4 [V (x_c − x_m) − A_b (x_b − x_m)²]/(A_ref l²) (A_b, x_b: base area and station; V,
  x_c: body volume and its centroid); apparent mass gives C_Nα̇ = 4V/(A_ref l) and
  C_mα̇ = 4V (x_m − x_c)/(A_ref l²). OR's body term (TD eq. 3.59, crossflow drag) is quadratic
  in the rate and is not used.
* fins' α̇ terms are zero: no lifting surface ahead of the fins sheds downwash onto them, and
  the fins' own apparent mass is neglected.
* roll damping (TD eqs. 3.67–3.70 with the trapezoid's ∫c (r_t + y)² dy): per panel
  C_lp = −2 a ∫c (r_t + y)² dy / (A_ref l²), with a the panel's own 3-D lift slope per unit
  area ((C_Nα)_1 A_ref/A_fin, no interference, as OR); TD uses the 2-D 2π/β, which diverges at
  M 1 — the 3-D slope tends to it for a high-aspect-ratio fin and stays finite.

Axial force at α = 0 (TD §3.4, power off; ``ca_on`` power on):

* skin friction, fully turbulent: C_f = 1/(1.50 ln Re − 5.6)² (TD eq. 3.78; 1.48e-2 below
  Re = 1e4, TD eq. 3.81), Re = V L/ν on the vehicle length with ρ, μ, a of the US 1976
  atmosphere; roughness-limited C_f = 0.032 (ε/L)^0.2 when a roughness ε is given (TD eq. 3.80);
  compressibility (1 − 0.1 M²) subsonic, (1 + 0.15 M²)^−0.58 supersonic, (1 + 0.18 M²)^−1 for
  the roughness limit (TD eqs. 3.82–3.84), blended linearly over M 0.9–1.1 as OR does;
  C_D,f = C_f [(1 + 1/(2 f_B)) A_wet,body + (1 + 2t/c̄) A_wet,fins]/A_ref (TD eq. 3.85, f_B the
  fineness L/d as TD states; OR's code divides by the radius).
* nose pressure/wave drag (TD §3.4.3 and Appendix B): cone — Hoerner's supersonic formula
  2.1 sin²ε + 0.5 sin ε/√(M² − 1) above M 1.3 (TD eq. B.4), sin ε at M 1 (B.6) with the slope of
  B.5, a cubic between M 1 and 1.3, and a·M^b + 0.8 sin²φ below M 1 (TD eqs. 3.86–3.87);
  tangent ogive — the cone of the same length and diameter times 0.72(κ − ½)² + 0.82 = 1 for
  κ = 1 (TD App. B.4; OR's code passes the ogive's zero joint angle instead and so gives it no
  wave drag at all — this module follows TD); von Kármán, Haack (interpolated in C, LV-Haack
  data for C ≥ 1/3) and ellipsoid — Stoney's fineness-3 data (as tabulated in OR), carried to
  the actual fineness by C = C_stag (C₃/C_stag)^(ln(f_N + 1)/ln 4) (TD eq. B.7).
* boat tail: base-drag fraction 1, (3 − γ)/2, 0 for γ = l/(d₁ − d₂) < 1, 1–3, > 3 (TD eq. 3.88,
  on the annulus as OR); forward-facing steps: stagnation drag 0.85 q_stag/q (TD eq. B.2) on the
  annulus; rearward steps: base drag on the annulus (OR).
* base drag 0.12 + 0.13 M² (M ≤ 1), 0.25/M (M > 1) on the aft base area (TD eq. 3.94); power
  on, the motor exit area carries none.
* fin pressure drag on the frontal area N t s (TD eqs. 3.89–3.93): leading edge
  cos²Γ_L × ((1 − M²)^−0.417 − 1 | 1 − 1.785 (M − 0.9) | 1.214 − 0.502/M² + 0.1095/M⁴)
  ("rounded", "airfoil") or the stagnation value ("square"); trailing edge the base drag
  ("square"), half of it ("rounded"), none ("airfoil"). ``fin_profile="wedge"`` (sharp double
  wedge, as DATCOM's HEX section) has no edge drag but the supersonic thickness wave drag of
  Ackeret theory, 4 (t/c̄)²/β on the planform (faded in over M 1–1.2 with β held at its M 1.2
  value).
"""

from __future__ import annotations

import functools
import math
import weakref
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..geometry import FinSet, NoseCone, Vehicle, mass_properties
from .atmosphere import standard_atmosphere
from .carryover import supersonic_carryover
from .drag import (
    base_drag_coefficient,
    cone_pressure_drag,
    nose_pressure_drag,
    rounded_leading_edge_drag,
    skin_friction_coefficient,
    stagnation_drag_coefficient,
)
from .interference import K_wing_body, deflection_ratio, tau_of
from .protuberance import STALL, protuberance_drag, tube_fin_lift, tube_fin_moment2
from .table import AeroTable

__all__ = [
    "BODY_LIFT_K",
    "FIN_PROFILES",
    "MACH_BLEND",
    "EstimatedAero",
    "FinGeometry",
    "NoseProperties",
    "body_carryover",
    "estimate",
    "fin_cn_alpha",
    "fin_cp_fraction",
    "fin_geometry",
    "fin_interference_factor",
    "nose_properties",
]

FLIGHT_MACH_STEP = 0.025


def flight_mach_grid(mach_max: float) -> np.ndarray:
    """The estimator's Mach grid for flight: from rest (Mach 0) to ``mach_max``."""
    return np.unique(np.round(np.concatenate([[0.0, 0.005, 0.01],
                                              np.arange(0.025, mach_max + 1e-9,
                                                        FLIGHT_MACH_STEP)]), 6))

BODY_LIFT_K = 1.1
"""Galejs' body-lift constant K (TD eq. 3.26)."""
MACH_BLEND = (0.9, 1.2)
"""Mach range of the transonic cubic-Hermite blend of the fin normal-force slope."""
CP_MACH = (0.5, 2.0)
"""Below the first, the fin cp is at 25 % MAC; above the second, Fleeman's formula (TD §3.2.2)."""
FIN_PROFILES = ("rounded", "square", "airfoil", "wedge")
SOURCE = "flexrocket estimator (Barrowman/OpenRocket, Ackeret supersonic fins, TR-1307 carry-over)"


# ---------------------------------------------------------------------------------------------
# Geometry
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FinGeometry:
    """Planform quantities of one trapezoidal fin panel (lengths in m, stations from the root LE).

    ``mac_lead`` is the axial distance from the root leading edge to the MAC leading edge,
    ``mac_span`` the MAC's spanwise distance from the root, ``roll_integral`` ∫c(y)(r_t + y)² dy.
    """

    span: float
    root_chord: float
    tip_chord: float
    sweep: float
    thickness: float
    root_radius: float
    area: float
    aspect_ratio: float
    mac_length: float
    mac_lead: float
    mac_span: float
    cos_gamma_c: float
    cos_gamma_le: float
    roll_integral: float

    @property
    def barrowman_cp(self) -> float:
        """Quarter-MAC centre of pressure from the root leading edge (TD eq. 3.34)."""
        return self.mac_lead + 0.25 * self.mac_length


def fin_geometry(fin: FinSet, root_radius: float, divisions: int | None = None) -> FinGeometry:
    """Planform of one panel of ``fin`` with its root at ``root_radius``.

    ``divisions=None``: the closed forms for a trapezoid (TD eqs. 3.30–3.34 and 3.70).
    ``divisions=n``: OpenRocket's strip sums instead (FinSetCalc.calculateFinGeometry, n = 48
    there): chords at y_i = i s/(n − 1), MAC = Σc²/Σc, MAC LE = Σx_LE c/Σc, y_MAC = Σy c/Σc,
    roll sum Σc (r + y)² Δy, each a rectangle rule. OpenRocket's unit-test value of the Estes
    Alpha III fin cp (0.0193484 m) is this 48-strip sum; the closed form gives 0.019375 m.

    Parameters
    ----------
    fin : geometry.FinSet
        The fin set (its planform, span, chords, sweep and thickness [m]).
    root_radius : float
        Body radius at the fin root r_t [m].
    divisions : int, optional
        None: the closed forms; n ≥ 2: OpenRocket's n-strip sums. Trapezoids only: other
        planforms always use their exact integrals.

    Returns
    -------
    FinGeometry
        The panel's planform quantities [m, m², dimensionless aspect ratio 2s²/A_fin].

    Raises
    ------
    ValueError
        ``divisions`` < 2.
    """
    s, cr, ct, xt = fin.span, fin.root_chord, fin.tip_chord, fin.sweep
    r = float(root_radius)
    area = 0.5 * (cr + ct) * s
    tan_gc = (xt + 0.5 * ct - 0.5 * cr) / s
    cos_gc = 1.0 / math.sqrt(1.0 + tan_gc * tan_gc)
    cos_le = s / math.hypot(xt, s)
    if fin.planform != "trapezoid":
        # the exact planform's integrals (`planform`); the sweeps from its root and tip: the
        # mid-chord line root mid-chord → tip mid-chord, the leading edge root → tip
        shape = fin.shape()
        g = shape.integrals(r)
        # curved edges: the span averages of the cosines of the local mid-chord and
        # leading-edge sweeps, as OpenRocket's FinSetCalc takes them (there on 48 strips,
        # here on 2000)
        eta = np.linspace(0.0, 1.0, 2001)
        le = shape.leading_edge(eta)
        mid = le + 0.5 * shape.chord(eta)
        dy = s / 2000
        cos_gc = float(np.mean(dy / np.hypot(np.diff(mid), dy)))
        cos_le = float(np.mean(dy / np.hypot(np.diff(le), dy)))
        return FinGeometry(
            span=s, root_chord=cr, tip_chord=ct, sweep=xt, thickness=fin.thickness,
            root_radius=r, area=g.area, aspect_ratio=2.0 * s * s / g.area, mac_length=g.mac,
            mac_lead=g.mac_lead, mac_span=g.mac_span, cos_gamma_c=cos_gc, cos_gamma_le=cos_le,
            roll_integral=g.roll,
        )  # fmt: skip
    if divisions is None:
        mac = 2.0 / 3.0 * (cr * cr + cr * ct + ct * ct) / (cr + ct)
        mac_lead = xt / 3.0 * (cr + 2.0 * ct) / (cr + ct)
        mac_span = s / 3.0 * (cr + 2.0 * ct) / (cr + ct)
        roll = (cr + ct) / 2.0 * r * r * s + (cr + 2.0 * ct) / 3.0 * r * s * s \
            + (cr + 3.0 * ct) / 12.0 * s**3
    else:
        n = int(divisions)
        if n < 2:
            raise ValueError(f"divisions must be >= 2, got {divisions!r}")
        y = np.arange(n) * s / (n - 1)
        lead = xt * y / s
        chord = cr + (ct - cr) * y / s
        csum = chord.sum()
        mac = float((chord * chord).sum() / csum)
        mac_lead = float((lead * chord).sum() / csum)
        mac_span = float((y * chord).sum() / csum)
        roll = float((chord * (r + y) ** 2).sum() * s / (n - 1))
    return FinGeometry(
        span=s, root_chord=cr, tip_chord=ct, sweep=xt, thickness=fin.thickness,
        root_radius=r, area=area, aspect_ratio=2.0 * s * s / area, mac_length=mac,
        mac_lead=mac_lead, mac_span=mac_span, cos_gamma_c=cos_gc, cos_gamma_le=cos_le,
        roll_integral=roll,
    )  # fmt: skip


@dataclass(frozen=True)
class NoseProperties:
    """Integral properties of a nose cone (SI): volume and its centroid, the Barrowman cp
    (L − V/A_base), planform area and centroid, wetted area, fineness L/d."""

    volume: float
    volume_centroid: float
    cp: float
    planform_area: float
    planform_centroid: float
    wetted_area: float
    fineness: float


def _nose_volume(nose: NoseCone) -> float:
    """Closed-form volume of the nose shapes of :data:`flexrocket.geometry.NOSE_SHAPES`."""
    L, R = nose.length, nose.base_radius
    if nose.shape == "conical":
        return math.pi * R * R * L / 3.0
    if nose.shape == "elliptical":
        return 2.0 / 3.0 * math.pi * R * R * L
    if nose.shape == "tangent-ogive":
        rho = (R * R + L * L) / (2.0 * R)
        # V = π ∫ (√(ρ² − (L − x)²) + R − ρ)² dx over [0, L], expanded in closed form.
        u = L
        a = rho - R
        int_sq = rho * rho * u - u**3 / 3.0  # ∫ (ρ² − t²) dt, t = L − x
        int_sqrt = 0.5 * (u * math.sqrt(rho * rho - u * u) + rho * rho * math.asin(u / rho))
        return math.pi * (int_sq - 2.0 * a * int_sqrt + a * a * u)
    c = nose.haack_c
    assert c is not None
    return math.pi * R * R * L / 2.0 * (1.0 + 3.0 * c / 8.0)


def _profile(nose: NoseCone, n: int = 4001) -> tuple[np.ndarray, np.ndarray]:
    # cosine clustering toward the tip, where Haack and elliptical profiles go like √x
    u = np.linspace(0.0, 1.0, n)
    x = nose.length * (1.0 - np.cos(0.5 * np.pi * u))
    return x, np.asarray(nose.outer_radius(x), dtype=float)


def nose_properties(nose: NoseCone) -> NoseProperties:
    """Volume (closed form), volume centroid, cp = L − V/A_base (TD eq. 3.28), planform area and
    centroid, wetted area (frustum sum on a 4001-point profile) of ``nose``.

    Parameters
    ----------
    nose : geometry.NoseCone
        The nose; its tip at station 0.

    Returns
    -------
    NoseProperties
        Volume [m³], volume centroid, cp and planform centroid [m aft of the tip], planform
        area and wetted area [m²], fineness L/d.
    """
    L, R = nose.length, nose.base_radius
    vol = _nose_volume(nose)
    x, r = _profile(nose)
    dx, dr = np.diff(x), np.diff(r)
    xm = 0.5 * (x[1:] + x[:-1])
    # exact for piecewise-linear r: ∫ r² dx, ∫ x r² dx, ∫ r dx, ∫ x r dx per segment
    r0, r1 = r[:-1], r[1:]
    sq = (r0 * r0 + r0 * r1 + r1 * r1) / 3.0 * dx
    v_num = math.pi * sq.sum()
    xc = float(math.pi * (xm * sq).sum() / v_num)
    plan = 2.0 * (0.5 * (r0 + r1) * dx)
    a_plan = float(plan.sum())
    x_plan = float((xm * plan).sum() / a_plan)
    wet = float((math.pi * (r0 + r1) * np.hypot(dx, dr)).sum())
    return NoseProperties(
        volume=vol, volume_centroid=xc, cp=L - vol / (math.pi * R * R),
        planform_area=a_plan, planform_centroid=x_plan, wetted_area=wet, fineness=L / (2.0 * R),
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# Fin normal force and centre of pressure
# ---------------------------------------------------------------------------------------------
def _sub_cna(g: FinGeometry, m: np.ndarray, a_ref: float) -> tuple[np.ndarray, np.ndarray]:
    """TD eq. 3.40 and its Mach derivative (valid for M < 1)."""
    k = g.span**2 / (g.area * g.cos_gamma_c)
    c = 2.0 * math.pi * g.span**2 / a_ref
    gg = np.sqrt(1.0 + (1.0 - m * m) * k * k)
    f = c / (1.0 + gg)
    df = c * m * k * k / (gg * (1.0 + gg) ** 2)
    return f, df


def _sup_cna(g: FinGeometry, m: np.ndarray, a_ref: float) -> tuple[np.ndarray, np.ndarray]:
    """Ackeret 4/β per unit area with the tip Mach-cone loss (1 − 1/(2βA)) for βA ≥ 1; below,
    A (π/2 + (2 − π/2)(2x − x²)), x = βA: from slender-wing theory's πA/2 at β = 0 to 2A at
    βA = 1 with zero slope there (C¹)."""
    ar = g.aspect_ratio
    beta = np.sqrt(m * m - 1.0)
    x = beta * ar
    hi = x >= 1.0
    b = np.where(hi, beta, 1.0)
    k = 2.0 - 0.5 * math.pi
    per_area = np.where(hi, 4.0 / b - 2.0 / (b * b * ar), ar * (0.5 * math.pi + k * x * (2.0 - x)))
    dper = np.where(hi, (-4.0 / (b * b) + 4.0 / (b**3 * ar)),
                    ar * ar * k * (2.0 - 2.0 * x)) * m / np.where(beta > 0, beta, 1.0)
    scale = g.area / a_ref
    return scale * per_area, scale * dper


def fin_cn_alpha(g: FinGeometry, mach: Any, reference_area: float) -> np.ndarray:
    """Normal-force slope [1/rad] of ONE isolated panel (no interference), on ``reference_area``,
    per unit of the panel's own angle of attack: TD eq. 3.40 for M ≤ 0.9, Ackeret with tip loss
    for M ≥ 1.2, cubic Hermite in Mach between (C¹).

    Parameters
    ----------
    g : FinGeometry
        The panel's planform (`fin_geometry`).
    mach : float or array_like
        Mach number(s) ≥ 0.
    reference_area : float
        Reference area of the coefficient [m²].

    Returns
    -------
    ndarray
        (C_Nα)_1 [1/rad], the shape of ``mach``.
    """
    m = np.asarray(mach, dtype=float)
    lo, hi = MACH_BLEND
    fs, _ = _sub_cna(g, np.minimum(m, lo), reference_area)
    fp, _ = _sup_cna(g, np.maximum(m, hi), reference_area)
    f0, d0 = _sub_cna(g, np.array(lo), reference_area)
    f1, d1 = _sup_cna(g, np.array(hi), reference_area)
    return np.where(m <= lo, fs, np.where(m >= hi, fp, _hermite(m, f0, d0, f1, d1)))


def _hermite(m: np.ndarray, f0, d0, f1, d1) -> np.ndarray:
    """Cubic Hermite in Mach across MACH_BLEND with end values f and slopes d [1/Mach]."""
    lo, hi = MACH_BLEND
    h = hi - lo
    t = np.clip((m - lo) / h, 0.0, 1.0)
    t2, t3 = t * t, t * t * t
    return ((2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * h * d0
            + (-2 * t3 + 3 * t2) * f1 + (t3 - t2) * h * d1)  # fmt: skip


@functools.lru_cache(maxsize=32)
def _carryover(span: float, root_chord: float, tip_chord: float, sweep: float, radius: float,
               length_aft: float, mach: tuple, reference_area: float):
    """`supersonic_carryover`'s (slope, cp), kept for the planform: it does not depend on the
    fin's thickness, which a sweep varies."""
    c = supersonic_carryover(span=span, root_chord=root_chord, tip_chord=tip_chord, sweep=sweep,
                             body_radius=radius, body_length_aft=length_aft,
                             mach=np.array(mach), reference_area=reference_area)
    return c.lift_slope, c.cp


def body_carryover(g: FinGeometry, body_length_aft: float, mach: Any,
                   reference_area: float) -> tuple[np.ndarray, np.ndarray]:
    """Lift slope [1/rad, on ``reference_area``] that ONE panel carries onto the body, and its
    centre of pressure [m aft of the root leading edge]: NACA TR-1307's supersonic planar
    linear theory (:mod:`flexrocket.aero.carryover`) for M ≥ 1.2; none for M ≤ 0.9, where
    Barrowman's K_T(B) stands for the whole interference (TD eq. 3.56, as OpenRocket); a cubic
    Hermite from zero to the M 1.2 value and slope between (C¹), at the M 1.2 centre of
    pressure. With Barrowman's K_T(B) = 1 + τ (τ = r_t/(r_t + s)), the total is capped at
    slender-body theory's (1 + τ)², i.e. K_B(W) ≤ τ(1 + τ): planar theory exceeds it only
    outside its validity (panels of tiny span near Mach 1, both tips reaching the body).
    ``body_length_aft``: body length from the root leading edge to the aft end [m]. Where the
    slope is zero (M ≤ 0.9) the returned cp is 0 and unused.

    Parameters
    ----------
    g : FinGeometry
        The panel's planform (`fin_geometry`), its root at ``g.root_radius``.
    body_length_aft : float
        Body length from the root leading edge to the aft end [m].
    mach : float or array_like
        Mach number(s) ≥ 0.
    reference_area : float
        Reference area of the slope [m²].

    Returns
    -------
    slope : ndarray
        Carried-over lift slope K_B(W)·(C_Nα)_1 [1/rad] on ``reference_area``, the shape of
        ``mach``.
    cp : ndarray
        Its centre of pressure [m aft of the root leading edge] (0 where the slope is zero).
    """
    m = np.asarray(mach, dtype=float)
    lo, hi = MACH_BLEND

    tau = g.root_radius / (g.root_radius + g.span)

    def sup(x: np.ndarray):
        lift, cp = _carryover(float(g.span), float(g.root_chord), float(g.tip_chord),
                              float(g.sweep), float(g.root_radius), float(body_length_aft),
                              tuple(x.tolist()), float(reference_area))
        # K_T(B) + K_B(W) at most slender-body theory's (1 + τ)² (TR-1307): K_B(W) ≤ τ(1 + τ)
        cap = tau * (1.0 + tau) * fin_cn_alpha(g, x, reference_area)
        return np.minimum(lift, cap), cp.copy()

    flat = np.atleast_1d(m).ravel()
    high = flat >= hi
    mid = (flat > lo) & ~high
    slope = np.zeros_like(flat)
    cp = np.zeros_like(flat)
    if np.any(high | mid):
        dm = 1e-4  # one call: the supersonic points and the blend's anchor at M 1.2 ± dm
        f, c = sup(np.concatenate([flat[high], [hi, hi + dm, hi - dm]]))
        slope[high], cp[high] = f[:-3], c[:-3]
        if np.any(mid):
            f1, fp, fm = f[-3:]
            slope[mid] = _hermite(flat[mid], 0.0, 0.0, f1, (fp - fm) / (2 * dm))
            cp[mid] = c[-3]
    return slope.reshape(m.shape), cp.reshape(m.shape)


def _fleeman(ar: float, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    beta = np.sqrt(np.maximum(m * m - 1.0, 0.0))
    x = ar * beta
    floor = x < 1.0
    xe = np.where(floor, 1.0, x)
    f = (xe - 0.67) / (2.0 * xe - 1.0)
    df = np.where(floor, 0.0, 0.34 / (2.0 * xe - 1.0) ** 2 * ar * m / np.where(beta > 0, beta, 1))
    return f, df


def fin_cp_fraction(aspect_ratio: float, mach: Any) -> np.ndarray:
    """Fin cp as a fraction of the MAC from its leading edge (TD eqs. 3.35–3.36): 0.25 for
    M ≤ 0.5, Fleeman's (ARβ − 0.67)/(2ARβ − 1) for M ≥ 2 (ARβ floored at 1), and between them the
    quintic with p(0.5) = 0.25, p'(0.5) = 0, p, p' matching at 2 and p'' = p''' = 0 at 2.
    ``aspect_ratio`` is 2 s²/A_fin.

    Parameters
    ----------
    aspect_ratio : float
        The two-panel aspect ratio 2 s²/A_fin.
    mach : float or array_like
        Mach number(s) ≥ 0.

    Returns
    -------
    ndarray
        The cp's distance from the MAC leading edge over the MAC length, the shape of ``mach``.
    """
    m = np.asarray(mach, dtype=float)
    m0, m1 = CP_MACH
    f1, d1 = _fleeman(aspect_ratio, np.array(m1))
    k = np.arange(6)
    rows = [m0**k, k * m0 ** np.maximum(k - 1, 0), m1**k, k * m1 ** np.maximum(k - 1, 0),
            k * (k - 1) * m1 ** np.maximum(k - 2, 0),
            k * (k - 1) * (k - 2) * m1 ** np.maximum(k - 3, 0)]  # fmt: skip
    coef = np.linalg.solve(np.array(rows, dtype=float), np.array([0.25, 0.0, f1, d1, 0.0, 0.0]))
    poly = np.polyval(coef[::-1], m)
    sup, _ = _fleeman(aspect_ratio, np.maximum(m, m1))
    return np.where(m <= m0, 0.25, np.where(m >= m1, sup, poly))


def fin_interference_factor(n_total: int) -> float:
    """Fin–fin interference multiplier for ``n_total`` parallel fins (TD eq. 3.54).

    Parameters
    ----------
    n_total : int
        Number of fins at the same axial station (all sets overlapping the panel's root).

    Returns
    -------
    float
        1 for up to 4 fins, then 0.948, 0.913, 0.854, 0.81 for 5–8 and 0.75 beyond.
    """
    table = {5: 0.948, 6: 0.913, 7: 0.854, 8: 0.81}
    return 1.0 if n_total <= 4 else table.get(n_total, 0.75)


# ---------------------------------------------------------------------------------------------
# Result
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class EstimatedAero:
    """Result of :func:`estimate`.

    ``body``: the body alone (cn_alpha, cp, ca [, ca_on], cm_alpha, cnq, cmq, cn_alphadot,
    cm_alphadot [, cn, cm over (Mach, α)]). ``fins``: one table per fin set for ONE panel —
    cn_alpha (with body interference, per unit of the panel's own local α), cp (station),
    cp_span (spanwise distance of the cp from the fin root), ca (axial force of one panel),
    clp (roll damping of one panel), deflection_ratio (`aero.interference`). ``total``: the
    whole vehicle in the x–z pitch plane (cn_alpha, cp, ca [, ca_on], cm_alpha, cnq, cmq,
    cn_alphadot, cm_alphadot, clp [, cn, cm]).
    ``breakdown``: the α = 0 axial-force build-up on A_ref (arrays over Mach) and the Reynolds
    number and skin-friction coefficient used.
    """

    body: AeroTable
    fins: tuple[AeroTable, ...]
    total: AeroTable
    breakdown: Mapping[str, np.ndarray] = field(default_factory=dict)

    @property
    def mach(self) -> np.ndarray:
        return self.total.mach

    def static_margin(self, cg_station: float, mach: Any = None) -> np.ndarray:
        """Static margin (x_cp − x_cg)/d_ref [calibres] at ``mach`` (default: the table's Mach
        numbers); positive is stable.

        Parameters
        ----------
        cg_station : float
            CG station [m aft of the nose tip].
        mach : float or array_like, optional
            Mach number(s); None: the table's own.

        Returns
        -------
        ndarray
            Static margin [calibres of d_ref = ``total.reference_length``], the shape of ``mach``.
        """
        m = self.total.mach if mach is None else mach
        return (np.asarray(self.total("cp", m)) - float(cg_station)) / self.total.reference_length


# ---------------------------------------------------------------------------------------------
# The estimator
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Piece:
    """A body component's potential normal-force slope and its cp station."""

    name: str
    cn_alpha: float
    cp: float


def _atmosphere(altitude: float, density: float | None, viscosity: float | None,
                sound: float | None) -> tuple[float, float, float]:
    given = [v is not None for v in (density, viscosity, sound)]
    if all(given):
        rho, mu, a = float(density), float(viscosity), float(sound)  # type: ignore[arg-type]
    elif any(given):
        raise ConfigError("estimate: give all of density, dynamic_viscosity and speed_of_sound "
                          "or none of them (then the US 1976 atmosphere at `altitude` is used)")
    else:
        st = standard_atmosphere(float(altitude))
        rho = float(st.density)
        mu = float(st.dynamic_viscosity)
        a = float(st.speed_of_sound)
    if not (rho > 0 and mu > 0 and a > 0):
        raise ConfigError(f"estimate: density, viscosity and speed of sound must be > 0, got "
                          f"{rho!r}, {mu!r}, {a!r}")
    return rho, mu, a


_CG_CACHE: dict[int, tuple[weakref.ref, float]] = {}


def _cg_station(vehicle: Vehicle) -> float:
    """CG station of ``vehicle`` from :func:`mass_properties` (~25 ms), remembered per vehicle
    object (vehicles are frozen; a weak reference guards against a reused ``id``)."""
    key = id(vehicle)
    hit = _CG_CACHE.get(key)
    if hit is not None and hit[0]() is vehicle:
        return hit[1]
    cg = float(mass_properties(vehicle).cg_station)
    try:
        ref = weakref.ref(vehicle, lambda _r, k=key: _CG_CACHE.pop(k, None))
    except TypeError:  # not weak-referenceable: do not cache
        return cg
    _CG_CACHE[key] = (ref, cg)
    return cg


def _check_mach(mach: Any) -> np.ndarray:
    m = np.atleast_1d(np.asarray(mach, dtype=float)).ravel()
    if m.size < 1 or not np.all(np.isfinite(m)) or np.any(m < 0.0):
        raise ConfigError(f"estimate: Mach numbers must be finite and >= 0, got {mach!r}")
    if np.any(np.diff(m) <= 0.0):
        raise ConfigError("estimate: Mach numbers must be strictly increasing")
    return m


def estimate(
    vehicle: Vehicle,
    mach: Any,
    *,
    alpha: Any = None,
    power_on: bool = False,
    altitude: float = 0.0,
    density: float | None = None,
    dynamic_viscosity: float | None = None,
    speed_of_sound: float | None = None,
    moment_reference: float | None = None,
    roughness: float | None = None,
    fin_profile: str = "rounded",
    exit_area: float | None = None,
    protuberances: tuple = (),
) -> EstimatedAero:
    """Semi-empirical aerodynamics of ``vehicle`` at the Mach numbers ``mach`` (see the module
    docstring for every formula and its source).

    Parameters
    ----------
    vehicle
        the parametric vehicle (`geometry.Vehicle`): its nose, body sections, boat tail and
        fin sets.
    mach
        strictly increasing Mach numbers ≥ 0 (vectorized; a scalar gives a one-point table).
    alpha
        optional strictly increasing angles of attack [rad]; adds ``cn`` and ``cm`` over
        (Mach, α) to the body and total tables (body lift and sin α, fins linear).
    power_on
        also tabulate ``ca_on``: the axial force with no base drag over the motor exit.
    altitude, density, dynamic_viscosity, speed_of_sound
        flight condition for the Reynolds number: the US 1976 atmosphere at ``altitude`` [m],
        unless all three of ρ [kg/m³], μ [Pa·s], a [m/s] are given.
    moment_reference
        station [m] of the moment reference; default the vehicle's CG from
        :func:`flexrocket.geometry.mass_properties` (all point masses included; ~25 ms the
        first time, then remembered for that vehicle object).
    roughness
        surface roughness height [m] for the roughness-limited skin friction (default smooth).
    fin_profile
        ``"rounded"`` (default), ``"square"``, ``"airfoil"`` or ``"wedge"`` (edge and wave drag).
    exit_area
        motor exit area [m²] for ``ca_on``; default the whole aft base area.
    protuberances
        launch lugs and rail buttons (`protuberance.Protuberance`): their drag
        (`protuberance.protuberance_drag`) joins the body's axial force.

    Returns
    -------
    EstimatedAero
        the body's and each fin panel's coefficients over ``mach``, their totals, and the
        axial force's build-up.

    Examples
    --------
    >>> import flexrocket
    >>> vehicle = flexrocket.load_case("examples/sounding_rocket.toml").vehicle
    >>> aero = estimate(vehicle, [0.5, 2.0])
    >>> [round(float(c), 2) for c in aero.total("cn_alpha", [0.5, 2.0])]   # per radian
    [11.46, 12.0]
    >>> [round(float(x), 2) for x in aero.total("cp", [0.5, 2.0])]        # m aft of the tip
    [2.36, 2.42]
    """
    # Read whole (over 120 lines): the build-up of every coefficient, piece by piece, in the
    # order of the module docstring.
    m = _check_mach(mach)
    if fin_profile not in FIN_PROFILES:
        raise ConfigError(f"estimate: fin_profile must be one of {', '.join(FIN_PROFILES)}, "
                          f"got {fin_profile!r}")
    alphas = None
    if alpha is not None:
        alphas = np.atleast_1d(np.asarray(alpha, dtype=float)).ravel()
        if alphas.size < 2 or np.any(np.diff(alphas) <= 0.0) or not np.all(np.isfinite(alphas)):
            raise ConfigError("estimate: alpha must hold at least two strictly increasing angles")
    rho, mu, a_sound = _atmosphere(altitude, density, dynamic_viscosity, speed_of_sound)
    x_m = _cg_station(vehicle) if moment_reference is None else float(moment_reference)

    d_ref = vehicle.reference_diameter
    a_ref = vehicle.reference_area
    l_ref = d_ref
    length = vehicle.length
    segs = vehicle.segments()
    nose = vehicle.nose
    npr = nose_properties(nose)

    # -- body of revolution: potential normal force, planform, volume, wetted area ----------
    pieces = [_Piece("nose", 2.0 * math.pi * nose.base_radius**2 / a_ref, npr.cp)]
    a_plan, m_plan = npr.planform_area, npr.planform_area * npr.planform_centroid
    vol, m_vol = npr.volume, npr.volume * npr.volume_centroid
    wet = npr.wetted_area
    step_up = np.zeros_like(m)
    step_down_area = 0.0
    boattail_cd = np.zeros_like(m)
    base_cd = base_drag_coefficient(m)
    stag_cd = stagnation_drag_coefficient(m)
    for prev, seg in zip(segs[:-1], segs[1:], strict=True):
        r1, r2 = float(prev.outer_radius(prev.s1)), float(seg.outer_radius(seg.s0))
        if abs(r2 - r1) > 1e-12 * d_ref:
            pieces.append(_Piece(f"step@{seg.s0:.4g}",
                                 2.0 * math.pi * (r2 * r2 - r1 * r1) / a_ref, seg.s0))
            annulus = math.pi * abs(r2 * r2 - r1 * r1) / a_ref
            if r2 > r1:
                step_up = step_up + stag_cd * annulus
            else:
                step_down_area += annulus
    for seg in segs[1:]:
        L = seg.length
        ra, rb = float(seg.outer_radius(seg.s0)), float(seg.outer_radius(seg.s1))
        plan = (ra + rb) * L
        a_plan += plan
        m_plan += plan * (seg.s0 + L * (ra + 2.0 * rb) / (3.0 * (ra + rb)))
        v = math.pi * L / 3.0 * (ra * ra + ra * rb + rb * rb)
        vol += v
        m_vol += v * (seg.s0 + L * (ra * ra + 2.0 * ra * rb + 3.0 * rb * rb)
                      / (4.0 * (ra * ra + ra * rb + rb * rb)))  # fmt: skip
        wet += math.pi * (ra + rb) * math.hypot(L, rb - ra)
        if seg.kind in ("boattail", "transition") and abs(rb - ra) > 1e-12 * d_ref:
            va = math.pi * L / 3.0 * (ra * ra + ra * rb + rb * rb)
            aa, ab = math.pi * ra * ra, math.pi * rb * rb
            pieces.append(_Piece(seg.kind if seg.kind == "boattail" else f"transition:{seg.name}",
                                 2.0 * (ab - aa) / a_ref,
                                 seg.s0 + (L * ab - va) / (ab - aa)))
            annulus = abs(ab - aa) / a_ref
            gam = L / (2.0 * abs(ra - rb))
            if rb < ra:  # boat tail (TD eq. 3.88)
                frac = 1.0 if gam <= 1.0 else (0.0 if gam >= 3.0 else (3.0 - gam) / 2.0)
                boattail_cd = boattail_cd + base_cd * annulus * frac
            else:  # flare: a conical shoulder
                sin_p = (rb - ra) / math.hypot(rb - ra, L)
                boattail_cd = boattail_cd + cone_pressure_drag(m, sin_p, 1.0,
                                                               0.8 * sin_p**2) * annulus
    x_plan = m_plan / a_plan
    x_vol = m_vol / vol
    r_base = float(segs[-1].outer_radius(segs[-1].s1))
    a_base = math.pi * r_base * r_base

    cna_revolution = sum(p.cn_alpha for p in pieces)
    cp_revolution = sum(p.cn_alpha * p.cp for p in pieces) / cna_revolution
    # tube fins are part of the body component (a ring wing's lift, any roll angle)
    cna_tube, mom_tube = tube_fin_lift(protuberances, m, a_ref, fin_cp_fraction)
    cna_body = cna_revolution + cna_tube
    cp_body = (cna_revolution * cp_revolution + mom_tube) / cna_body
    lift_k = BODY_LIFT_K * a_plan / a_ref

    # -- flow condition, skin friction -----------------------------------------------------
    speed = m * a_sound
    reynolds = rho * speed * length / mu
    cf = skin_friction_coefficient(reynolds, m, roughness, length)
    f_body = length / d_ref
    cd_fric_body = cf * (1.0 + 1.0 / (2.0 * f_body)) * wet / a_ref
    cd_nose = nose_pressure_drag(nose, m) * math.pi * nose.base_radius**2 / a_ref
    cd_base = base_cd * a_base / a_ref
    cd_steps = step_up + base_cd * step_down_area
    cd_prot = protuberance_drag(protuberances, m, stag_cd, base_cd, a_sound, mu / rho, a_ref,
                                roughness, skin_friction=cf, body_radius=vehicle.body_radius_at)
    ca_body = cd_fric_body + cd_nose + cd_base + cd_steps + boattail_cd + cd_prot
    if exit_area is None:
        a_exit = a_base
    else:
        if exit_area < 0.0:
            raise ConfigError(f"estimate: exit_area must be >= 0 m^2, got {exit_area!r}")
        a_exit = min(float(exit_area), a_base)
    ca_body_on = ca_body - base_cd * a_exit / a_ref

    # -- fins ---------------------------------------------------------------------------------
    fin_tables: list[AeroTable] = []
    cna_fins_total = np.zeros_like(m)
    mom_fins_total = np.zeros_like(m)
    cnq_fins = np.zeros_like(m)
    cmq_fins = np.zeros_like(m)
    clp_total = np.zeros_like(m)
    ca_fins_total = np.zeros_like(m)
    cd_fin_fric = np.zeros_like(m)
    cd_fin_press = np.zeros_like(m)
    cd_fin_wave = np.zeros_like(m)
    lin_terms: list[tuple[np.ndarray, np.ndarray]] = []
    for k, fin in enumerate(vehicle.fins):
        r_t = vehicle.fin_root_radius(k)
        g = fin_geometry(fin, r_t)
        lead, trail = fin.position, fin.position + fin.root_chord
        n_tot = sum(o.count for o in vehicle.fins
                    if o.position < trail and o.position + o.root_chord > lead)  # fmt: skip
        k_tb = 1.0 + r_t / (fin.span + r_t)
        cn1 = fin_cn_alpha(g, m, a_ref)
        on_fin = cn1 * k_tb
        carry, cp_carry = body_carryover(g, length - fin.position, m, a_ref)
        panel = (on_fin + carry) * fin_interference_factor(n_tot)
        # The panel's own deflection relative to the body carries the slender-body k factors,
        # k_W(B) + k_B(W) = K_W(B)^SBT(τ) (DATCOM's practice), against the α factors used here.
        tau = tau_of(r_t, fin.span)
        defl = deflection_ratio(K_wing_body(tau) * cn1, on_fin + carry)
        frac = fin_cp_fraction(g.aspect_ratio, m)
        cp_local = ((g.mac_lead + frac * g.mac_length) * on_fin + cp_carry * carry) / (
            on_fin + carry)
        cp = fin.position + cp_local
        cp_span = g.mac_span * on_fin / (on_fin + carry)  # the carry-over acts at the root
        per_area = cn1 * a_ref / g.area
        clp_panel = -2.0 * per_area * g.roll_integral / (a_ref * l_ref * l_ref)
        # axial force of one panel
        fric = cf * (1.0 + 2.0 * g.thickness / g.mac_length) * 2.0 * g.area / a_ref
        frontal = g.span * g.thickness / a_ref
        cos2 = g.cos_gamma_le**2
        if fin_profile == "square":
            press = (stag_cd * cos2 + base_cd) * frontal
        elif fin_profile == "rounded":
            press = (rounded_leading_edge_drag(m) * cos2 + 0.5 * base_cd) * frontal
        elif fin_profile == "airfoil":
            press = rounded_leading_edge_drag(m) * cos2 * frontal
        else:
            press = np.zeros_like(m)
        wave = np.zeros_like(m)
        if fin_profile == "wedge":
            tc = g.thickness / g.mac_length
            w = np.clip((m - 1.0) / 0.2, 0.0, 1.0)
            w = w * w * (3.0 - 2.0 * w)
            beta = np.sqrt(np.maximum(m * m, 1.2**2) - 1.0)
            wave = w * 4.0 * tc * tc / beta * g.area / a_ref
        ca_panel = fric + press + wave
        n_pitch = (fin.count / 2.0 if fin.count >= 3
                   else float(np.sum(np.cos(fin.roll_angles()) ** 2)))  # fmt: skip
        cna_set = n_pitch * panel
        dx = (cp - x_m) / l_ref
        cna_fins_total += cna_set
        mom_fins_total += cna_set * cp
        cnq_fins += 2.0 * cna_set * dx
        cmq_fins += -2.0 * cna_set * dx * dx
        clp_total += fin.count * clp_panel
        ca_fins_total += fin.count * ca_panel
        cd_fin_fric += fin.count * fric
        cd_fin_press += fin.count * press
        cd_fin_wave += fin.count * wave
        lin_terms.append((cna_set, cp))
        fin_tables.append(AeroTable(
            name=f"fins[{k}]", mach=m,
            coefficients={"cn_alpha": panel, "cp": cp,
                          "cp_span": cp_span, "ca": ca_panel,
                          "clp": clp_panel, "deflection_ratio": defl},
            reference_area=a_ref, reference_length=l_ref, moment_reference=x_m,
            source=SOURCE,
        ))  # fmt: skip

    # -- body table ---------------------------------------------------------------------------
    ones = np.ones_like(m)
    x_b = length
    body_coefs: dict[str, np.ndarray] = {
        "cn_alpha": cna_body * ones,
        "cp": cp_body * ones,
        "ca": ca_body,
        "cm_alpha": -cna_body * (cp_body - x_m) / l_ref * ones,
        "cnq": 4.0 * (a_base / a_ref) * (x_b - x_m) / l_ref * ones
        + 2.0 * (mom_tube - cna_tube * x_m) / l_ref,
        "cmq": 4.0 * (vol * (x_vol - x_m) - a_base * (x_b - x_m) ** 2) / (a_ref * l_ref**2)
        * ones - 2.0 * tube_fin_moment2(protuberances, m, a_ref, x_m, fin_cp_fraction) / l_ref**2,
        "cn_alphadot": 4.0 * vol / (a_ref * l_ref) * ones,
        "cm_alphadot": 4.0 * vol * (x_m - x_vol) / (a_ref * l_ref**2) * ones,
        # the axial force's parts (power off), where they act: for the structural loads
        "ca_friction": cd_fric_body, "ca_nose": cd_nose, "ca_base": cd_base,
    }
    if power_on:
        body_coefs["ca_on"] = ca_body_on
    if alphas is not None:
        sa = np.sin(alphas)
        cn_pot = cna_revolution * sa
        cn_lift = lift_k * sa * np.abs(sa)
        body_cn = np.broadcast_to(cn_pot + cn_lift, (m.size, alphas.size)).copy()
        body_cm = np.broadcast_to(-(cn_pot * (cp_revolution - x_m) + cn_lift * (x_plan - x_m))
                                  / l_ref, (m.size, alphas.size)).copy()
        if np.any(cna_tube):  # tube fins: linear to their stall, then held
            a_t = np.minimum(np.abs(alphas), STALL) * np.sign(alphas)
            body_cn += cna_tube[:, None] * a_t[None, :]
            body_cm += -(mom_tube - cna_tube * x_m)[:, None] * a_t[None, :] / l_ref
        body_coefs["cn"] = body_cn
        body_coefs["cm"] = body_cm
    body = AeroTable(name="body", mach=m, coefficients=body_coefs, reference_area=a_ref,
                     reference_length=l_ref, moment_reference=x_m, alpha=alphas,
                     source=SOURCE)  # fmt: skip

    # -- total ----------------------------------------------------------------------------------
    cna_tot = cna_body + cna_fins_total
    cp_tot = (cna_body * cp_body + mom_fins_total) / cna_tot
    tot: dict[str, np.ndarray] = {
        "cn_alpha": cna_tot,
        "cp": cp_tot,
        "ca": ca_body + ca_fins_total,
        "cm_alpha": -cna_tot * (cp_tot - x_m) / l_ref,
        "cnq": body_coefs["cnq"] + cnq_fins,
        "cmq": body_coefs["cmq"] + cmq_fins,
        "cn_alphadot": body_coefs["cn_alphadot"].copy(),
        "cm_alphadot": body_coefs["cm_alphadot"].copy(),
        "clp": clp_total,
    }
    if power_on:
        tot["ca_on"] = ca_body_on + ca_fins_total
    if alphas is not None:
        cn = body_coefs["cn"].copy()
        cm = body_coefs["cm"].copy()
        for cna_set, cp in lin_terms:
            cn += cna_set[:, None] * alphas[None, :]
            cm += -cna_set[:, None] * alphas[None, :] * ((cp - x_m) / l_ref)[:, None]
        tot["cn"] = cn
        tot["cm"] = cm
    total = AeroTable(name="total", mach=m, coefficients=tot, reference_area=a_ref,
                      reference_length=l_ref, moment_reference=x_m, alpha=alphas,
                      source=SOURCE)  # fmt: skip
    breakdown = {
        "friction_body": cd_fric_body,
        "friction_fins": cd_fin_fric,
        "nose_pressure": cd_nose,
        "base": cd_base,
        "steps": cd_steps,
        "boattail": boattail_cd,
        "fin_pressure": cd_fin_press,
        "fin_wave": cd_fin_wave,
        "protuberances": cd_prot,
        "reynolds": reynolds,
        "cf": cf,
    }
    return EstimatedAero(body=body, fins=tuple(fin_tables), total=total, breakdown=breakdown)
