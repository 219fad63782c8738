"""Drag of the small parts that stand out of the airframe: launch lugs and rail buttons.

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

Every coefficient here is on the vehicle's reference area, per part and summed over ``count``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

KINDS = ("launch-lug", "rail-button")
# OpenRocket's RailButtonCalc: C_D of the button over its local Mach number
_BUTTON_MACH = np.array([0.0, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 1.0, 1.6, 2.0, 2.8, 100.0])
_BUTTON_CD = np.array([1.2, 1.22, 1.25, 1.3, 1.4, 1.5, 1.6, 2.1, 1.5, 1.45, 1.33, 1.33])


@dataclass(frozen=True)
class Protuberance:
    """A launch lug or rail button (``kind``): ``station`` [m from the nose tip] of its fore
    end (a lug) or its centre (a button), ``outer_diameter`` and ``inner_diameter`` [m] (a
    lug's bore, a button's waist), ``length`` [m] (a lug), ``height`` and ``inner_height``
    [m] (a button: its standoff and its waist), ``count`` of them."""

    kind: str
    station: float
    outer_diameter: float
    inner_diameter: float = 0.0
    length: float = 0.0
    height: float = 0.0
    inner_height: float = 0.0
    count: int = 1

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
        if self.kind == "launch-lug" and not self.length > 0:
            raise ConfigError(f"{where}.length: a launch lug needs its length > 0 m")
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


def protuberance_drag(parts, mach: np.ndarray, stag: np.ndarray, base: np.ndarray,
                      speed_of_sound: float, kinematic_viscosity: float,
                      reference_area: float, roughness: float | None = None) -> np.ndarray:
    """Their summed drag coefficient over ``mach`` on ``reference_area`` [m²] (module
    docstring); ``stag`` and ``base`` are the stagnation and base drag coefficients at those
    Mach numbers, ``roughness`` [m] the surface's (for a lug's bore; default smooth)."""
    speed = np.asarray(mach, dtype=float) * speed_of_sound
    eps = 0.0 if roughness is None else float(roughness)
    total = np.zeros_like(speed)
    for p in parts:
        if p.kind == "launch-lug":
            one = _lug(p, stag, base, speed, kinematic_viscosity, eps)
        else:
            one = _button(p, stag, mach, speed, kinematic_viscosity)
        total = total + p.count * one
    return total / reference_area
