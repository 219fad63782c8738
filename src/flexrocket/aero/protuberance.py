"""Parts that stand out of the airframe: the drag of launch lugs and rail buttons, and the
lift and drag of tube fins.

Both follow OpenRocket's component drag (``aerodynamics.barrowman``, 24.12; facts, not code):

- **Launch lug** (``TubeCalc``, ``LaunchLugCalc``): a short open tube along the flow. Its
  annulus takes 0.7 (C_stag + C_base) of the dynamic pressure, and the air through its bore
  the pipe-flow loss of a tube of length L and bore d (Haaland's explicit Colebrook friction
  factor f = 0.25 / log₁₀²(ε/(3.7 d) + 5.74/Re_d^0.9)):

      C_D A = f L/d · π d²/4 + 0.7 (C_stag + C_base) · π (D² − d²)/4.

  Its skin friction is not counted (OpenRocket's choice).
- **Rail button** (``RailButtonCalc``): a bluff standoff in the body's boundary layer. The
  button of height h at station x meets the flow at the local Mach M_l = M (h − δ/2)/h when
  it stands out of the layer (δ = 0.37 x / Re_x^0.2, the turbulent flat plate), else
  M δ_h/δ with δ_h = h/2; its drag coefficient C(M_l) from OpenRocket's table of a cylinder in
  cross flow, scaled by (M_l/M)², on its side area h D less the waist's notch:

      C_D A = C_stag · C(M_l) (M_l/M)² · (h D − (D − d) h_w).

- **Tube fins** (``TubeFinSetCalc``): ``count`` open tubes of outer radius r_o, bore r_i and
  length c around a body of radius R, each a ring wing whose normal force does not depend on
  the roll angle: C_Nα = 2 (A'/(1 + A')) π² r_i c per tube, with A = 2 r_i/c and
  A' = 2A/π, capped at α = 20° (its stall); its cp c/4 aft of the tube's fore end below Mach
  0.5 and the fins' transonic and supersonic law above (`estimator.fin_cp_fraction` with
  A: OpenRocket's evident intent; its 24.12 code leaves that polynomial unset, which puts the
  cp at the fore end between Mach 0.5 and 2). Drag: each tube a launch lug (above) plus
  (C_stag + C_base) on the interstice between two neighbouring tubes and the body, and the skin
  friction of the wetted surface (the tube's outside less what the body masks).

Every coefficient here is on the vehicle's reference area, per part and summed over ``count``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from .. import schema
from ..errors import ConfigError

KINDS = ("launch-lug", "rail-button", "tube-fins")
STALL = np.radians(20.0)  # a tube fin's normal force stops growing (OpenRocket's STALL_ANGLE)
# OpenRocket's RailButtonCalc: C_D of the button over its local Mach number
_BUTTON_MACH = np.array([0.0, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 1.0, 1.6, 2.0, 2.8, 100.0])
_BUTTON_CD = np.array([1.2, 1.22, 1.25, 1.3, 1.4, 1.5, 1.6, 2.1, 1.5, 1.45, 1.33, 1.33])


@dataclass(frozen=True)
class Protuberance:
    """A launch lug, rail button or tube-fin set (``kind``): ``station`` [m from the nose tip]
    of its fore end (a lug, the tubes) or its centre (a button), ``outer_diameter`` and
    ``inner_diameter`` [m] (a lug's or tube's bore, a button's waist), ``length`` [m] (a lug,
    the tubes), ``height`` and ``inner_height`` [m] (a button: its standoff and its waist),
    ``count`` of them (the tubes of the set)."""

    kind: str
    station: float
    outer_diameter: float
    # the defaults are the case file's [[aero.protuberance]] table's (`schema`, their one home)
    inner_diameter: float = schema.default_value("aero.protuberance", "inner_diameter")
    length: float = schema.default_value("aero.protuberance", "length")
    height: float = schema.default_value("aero.protuberance", "height")
    inner_height: float = schema.default_value("aero.protuberance", "inner_height")
    count: int = schema.default_value("aero.protuberance", "count")

    def __post_init__(self) -> None:
        where = f"protuberance {self.kind!r}"
        if self.kind not in KINDS:
            raise ConfigError(f"protuberance kind: expected one of {', '.join(KINDS)}, "
                              f"got {self.kind!r}")
        for name in ("station", "outer_diameter", "inner_diameter", "length", "height",
                     "inner_height"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ConfigError(f"{where}.{name}: expected a length >= 0 m, got {v!r}")
        if not self.outer_diameter > 0:
            raise ConfigError(f"{where}.outer_diameter: expected > 0 m, got "
                              f"{self.outer_diameter!r}")
        if self.inner_diameter > self.outer_diameter:
            raise ConfigError(f"{where}.inner_diameter: expected at most the outer diameter "
                              f"{self.outer_diameter!r} m, got {self.inner_diameter!r} m")
        if self.kind in ("launch-lug", "tube-fins") and not self.length > 0:
            raise ConfigError(f"{where}.length: a {self.kind} needs its length > 0 m")
        if self.kind == "rail-button" and not self.height > 0:
            raise ConfigError(f"{where}.height: a rail button needs its height > 0 m")
        if self.inner_height > self.height:
            raise ConfigError(f"{where}.inner_height: expected at most the height "
                              f"{self.height!r} m, got {self.inner_height!r} m")
        if not (isinstance(self.count, int) and self.count >= 1):
            raise ConfigError(f"{where}.count: expected an integer >= 1, got {self.count!r}")


def _lug(p: Protuberance, stag: np.ndarray, base: np.ndarray, speed: np.ndarray,
         nu: float, roughness: float) -> np.ndarray:
    """C_D·A [m²] of one launch lug (module docstring)."""
    d, big = p.inner_diameter, p.outer_diameter
    annulus = 0.7 * (stag + base) * np.pi * (big * big - d * d) / 4.0
    if d <= 0.0:
        return annulus
    re = np.maximum(speed * d / nu, 1.0)
    f = 0.25 / np.log10(roughness / (3.7 * d) + 5.74 / re**0.9) ** 2
    return f * p.length / d * np.pi * d * d / 4.0 + annulus


def _button(p: Protuberance, stag: np.ndarray, mach: np.ndarray, speed: np.ndarray,
            nu: float) -> np.ndarray:
    """C_D·A [m²] of one rail button (module docstring)."""
    h = p.height
    x = max(p.station, 1e-6)
    re_x = np.maximum(speed * x / nu, 1.0)
    delta = 0.37 * x / re_x**0.2
    local = np.where(h > delta, (h - 0.5 * delta) * mach / h,
                     np.minimum(0.5 * h / delta, 1.0) * mach)
    ratio = np.where(mach > 1e-9, (local / np.where(mach > 1e-9, mach, 1.0)) ** 2, 0.0)
    cd = np.interp(local, _BUTTON_MACH, _BUTTON_CD) * ratio
    cd = np.where(mach > 1e-9, cd, 8.786395072609939e-4)  # OpenRocket's value at rest
    area = h * p.outer_diameter - (p.outer_diameter - p.inner_diameter) * p.inner_height
    return stag * cd * area


def _tube_geometry(p: Protuberance, body_radius: float) -> tuple[float, float]:
    """(wetted area [m²] of one tube: its outside less what the body masks, interstice area
    [m²] between two neighbouring tubes and the body), OpenRocket's TubeFinSetCalc."""
    ro, big = 0.5 * p.outer_diameter, body_radius
    theta1 = np.arccos(ro / (ro + big))
    theta2 = 0.5 * np.pi - theta1
    d = np.sqrt((big + ro) ** 2 - ro * ro)
    interstice = d * ro - ro * ro * theta1 - big * big * theta2
    wetted = p.length * 2.0 * (np.pi - theta1) * ro - p.length * 2.0 * theta2 * big
    return float(wetted), float(interstice)


def protuberance_drag(parts, mach: np.ndarray, stag: np.ndarray, base: np.ndarray,
                      speed_of_sound: float, kinematic_viscosity: float,
                      reference_area: float, roughness: float | None = None, *,
                      skin_friction: np.ndarray | None = None,
                      body_radius=None) -> np.ndarray:
    """Their summed drag coefficient over ``mach`` on ``reference_area`` (module docstring).

    Parameters
    ----------
    parts : iterable of Protuberance
        The launch lugs, rail buttons and tube-fin sets.
    mach : ndarray
        Mach numbers.
    stag, base : ndarray
        Stagnation and base drag coefficients at those Mach numbers (`aero.drag`).
    speed_of_sound : float
        a [m/s].
    kinematic_viscosity : float
        ν [m²/s].
    reference_area : float
        Reference area of the coefficient [m²].
    roughness : float, optional
        Surface roughness ε [m] (for a lug's bore); None: smooth.
    skin_friction : ndarray, optional
        The body's C_f over ``mach``; needed with tube fins.
    body_radius : callable, optional
        Station [m] → body radius [m]; needed with tube fins.

    Returns
    -------
    ndarray
        C_D on ``reference_area``, summed over the parts and their ``count``, the shape of
        ``mach``.
    """
    speed = np.asarray(mach, dtype=float) * speed_of_sound
    eps = 0.0 if roughness is None else float(roughness)
    total = np.zeros_like(speed)
    for p in parts:
        if p.kind == "launch-lug":
            one = _lug(p, stag, base, speed, kinematic_viscosity, eps)
        elif p.kind == "rail-button":
            one = _button(p, stag, mach, speed, kinematic_viscosity)
        else:
            wetted, interstice = _tube_geometry(p, body_radius(p.station + 0.5 * p.length))
            one = (_lug(p, stag, base, speed, kinematic_viscosity, eps)
                   + (stag + base) * interstice + skin_friction * wetted)
        total = total + p.count * one
    return total / reference_area


def _tube_sets(parts, m: np.ndarray, reference_area: float, cp_fraction
               ) -> Iterator[tuple[float, np.ndarray]]:
    """Per tube-fin set among ``parts``: (C_Nα [1/rad] of its ``count`` tubes, cp station [m
    from the nose tip] over ``m``). A solid tube (``inner_diameter`` 0) has A = A' = 0, hence
    C_Nα = 0 (Ribner's ring wing carries no lift without a bore) and its cp the A → 0 one."""
    for p in parts:
        if p.kind != "tube-fins":
            continue
        ri = 0.5 * p.inner_diameter
        ar = 2.0 * ri / p.length
        arp = 2.0 * ar / np.pi
        one = 2.0 * (arp / (1.0 + arp)) * np.pi**2 * ri * p.length / reference_area
        cp = p.station + cp_fraction(max(ar, 1e-9), m) * p.length
        yield p.count * one, cp


def tube_fin_lift(parts, mach: np.ndarray, reference_area: float, cp_fraction
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Normal-force slope and its moment of the tube-fin sets among ``parts`` (module docstring).

    Parameters
    ----------
    parts : iterable of Protuberance
        The protuberances; only the ``"tube-fins"`` ones count.
    mach : ndarray
        Mach numbers.
    reference_area : float
        Reference area of the coefficients [m²].
    cp_fraction : callable
        ``cp_fraction(aspect_ratio, mach)``: the cp as a fraction of the tube length from its
        fore end (`estimator.fin_cp_fraction`).

    Returns
    -------
    cn_alpha : ndarray
        C_Nα [1/rad] over ``mach``, summed over the sets and their tubes.
    moment : ndarray
        Σ C_Nα × cp station [m/rad] (stations from the nose tip), over ``mach``.
    """
    m = np.asarray(mach, dtype=float)
    cna, moment = np.zeros_like(m), np.zeros_like(m)
    for one, cp in _tube_sets(parts, m, reference_area, cp_fraction):
        cna = cna + one
        moment = moment + one * cp
    return cna, moment


def tube_fin_moment2(parts, mach: np.ndarray, reference_area: float, x_m: float, cp_fraction
                     ) -> np.ndarray:
    """Σ C_Nα (cp − x_m)² [m²/rad] of the tube fins over ``mach``: their share of the pitch
    damping, −2 Σ C_Nα ((cp − x_m)/d)², as a fin's (`estimator`).

    Parameters
    ----------
    parts : iterable of Protuberance
        The protuberances; only the ``"tube-fins"`` ones count.
    mach : ndarray
        Mach numbers.
    reference_area : float
        Reference area of the coefficients [m²].
    x_m : float
        Moment reference station [m from the nose tip].
    cp_fraction : callable
        As for `tube_fin_lift`.

    Returns
    -------
    ndarray
        Σ C_Nα (cp − x_m)² [m²/rad] over ``mach``.
    """
    m = np.asarray(mach, dtype=float)
    out = np.zeros_like(m)
    # each set's own cp, not Σ moment / Σ C_Nα: 0/0 for a solid tube, whose share is 0
    for one, cp in _tube_sets(parts, m, reference_area, cp_fraction):
        out = out + one * (cp - x_m) ** 2
    return out


__all__ = ["KINDS", "Protuberance", "STALL", "protuberance_drag", "tube_fin_lift",
           "tube_fin_moment2"]
