"""Fin flutter speed by the NACA TN 4197 boundary (Martin 1958), the estimate rocket teams use.

Martin, D. J., "Summary of flutter experiences as a guide to the preliminary design of lifting
surfaces on missiles", NACA TN 4197 (1958), gives the flutter boundary of a panel of aspect
ratio A, taper ratio λ and thickness ratio t/c as (its eq. 1 and fig. 2, in its symbols)

    G_E / p = (24 ε γ / π) · A³ / ((t/c)³ (A + 2)) · (λ + 1)/2 · (V_f / a)⁻²

with G_E the effective shear modulus, p the static pressure, a the speed of sound, γ = 1.4 and
ε = 0.25 the distance of the panel's centre of gravity aft of its quarter chord, in chords, of
the panels the boundary was fitted to. Solved for the flutter speed,

    V_f = a · sqrt( G_E / (K · p · A³ / ((t/c)³ (A + 2)) · (λ + 1)/2) ),   K = 24 ε γ / π = 2.674.

Both sides of the boundary are ratios of pressures, so K is dimensionless and the formula holds
in any consistent units. TN 4197 prints the boundary in inch-pound units as
39.3 A³ / ((t/c)³ (A + 2)) · (λ+1)/2 · p/p₀ with p₀ = 14.7 psi: 39.3 psi = K · 14.7 psi.

The variant in circulation through Apogee Components' *Peak of Flight* newsletter 291 (and
RocketPy's ``fin_flutter_analysis``) writes the denominator as 1.337 A³ p (λ+1) / (2 (A+2)
(t/c)³), i.e. K · p · (λ+1)/4: a factor 2 smaller than TN 4197's, so its flutter speed is √2
higher. ``variant="apogee"`` gives that form for comparison; the default is TN 4197's own.

Symbols for a rocket fin: A = s² / S = 2 s / (c_r + c_t) with s the exposed span and S one
fin's planform area; λ = c_t / c_r; t/c = thickness / root chord; G_E = E / (2 (1 + ν)) of the
fin material (an isotropic idealization; a laminate's in-plane shear modulus is better known
and can be given instead).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

GAMMA_AIR = 1.4
EPSILON = 0.25  # CG aft of the quarter chord, in chords, of TN 4197's panels
K_TN4197 = 24.0 * EPSILON * GAMMA_AIR / math.pi  # = 2.6738, dimensionless
VARIANTS = ("tn4197", "apogee")


@dataclass(frozen=True)
class FinPlanform:
    """One trapezoidal fin: root and tip chord, exposed span and thickness [m]."""

    root_chord: float
    tip_chord: float
    span: float
    thickness: float

    def __post_init__(self) -> None:
        for name in ("root_chord", "span", "thickness"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ConfigError(f"fin {name}: expected a length > 0 m, got {v!r}")
        if not (math.isfinite(self.tip_chord) and self.tip_chord >= 0):
            raise ConfigError(f"fin tip_chord: expected a length >= 0 m, got {self.tip_chord!r}")

    @property
    def area(self) -> float:
        """Planform area S of one fin [m²]."""
        return 0.5 * (self.root_chord + self.tip_chord) * self.span

    @property
    def aspect_ratio(self) -> float:
        """A = s² / S."""
        return self.span**2 / self.area

    @property
    def taper_ratio(self) -> float:
        """λ = c_t / c_r."""
        return self.tip_chord / self.root_chord

    @property
    def thickness_ratio(self) -> float:
        """t / c_r."""
        return self.thickness / self.root_chord


def flutter_parameter(fin: FinPlanform, *, variant: str = "tn4197") -> float:
    """The boundary's geometric factor D with V_f = a · sqrt(G / (D · p)) (dimensionless).

    Parameters
    ----------
    fin : FinPlanform
        The trapezoidal fin.
    variant : str
        ``"tn4197"`` (TN 4197's own) or ``"apogee"`` (half of it; module docstring).

    Returns
    -------
    float
        D = K A³/((t/c)³ (A + 2)) · (λ + 1)/2 (halved for ``"apogee"``).

    Raises
    ------
    ConfigError
        An unknown variant.
    """
    if variant not in VARIANTS:
        raise ConfigError(f"TN 4197 variant: expected one of {VARIANTS}, got {variant!r}")
    A, lam, tc = fin.aspect_ratio, fin.taper_ratio, fin.thickness_ratio
    D = K_TN4197 * A**3 / (tc**3 * (A + 2.0)) * (lam + 1.0) / 2.0
    return D / 2.0 if variant == "apogee" else D


def tn4197_flutter_speed(fin: FinPlanform, shear_modulus: float, pressure, speed_of_sound, *,
                         variant: str = "tn4197"):
    """Flutter speed V_f [m/s] of ``fin`` at static ``pressure`` [Pa] and ``speed_of_sound``
    [m/s] (scalars or arrays) for a material of ``shear_modulus`` [Pa].

    Parameters
    ----------
    fin : FinPlanform
        The trapezoidal fin.
    shear_modulus : float
        Effective shear modulus G_E of the fin material [Pa], > 0.
    pressure : float or array_like
        Static pressure p [Pa], > 0.
    speed_of_sound : float or array_like
        a [m/s], > 0; broadcast with ``pressure``.
    variant : str
        ``"tn4197"`` or ``"apogee"`` (`flutter_parameter`).

    Returns
    -------
    float or ndarray
        V_f [m/s]: a float for scalar inputs, else an array of the broadcast shape.

    Raises
    ------
    ConfigError
        A shear modulus, pressure or speed of sound that is not finite and > 0.
    """
    if not (math.isfinite(shear_modulus) and shear_modulus > 0):
        raise ConfigError(f"fin shear modulus: expected > 0 Pa, got {shear_modulus!r}")
    p = np.asarray(pressure, dtype=float)
    a = np.asarray(speed_of_sound, dtype=float)
    if np.any(~np.isfinite(p) | (p <= 0)) or np.any(~np.isfinite(a) | (a <= 0)):
        raise ConfigError("TN 4197: pressure and speed of sound must be finite and > 0")
    v = a * np.sqrt(shear_modulus / (flutter_parameter(fin, variant=variant) * p))
    return float(v) if v.ndim == 0 else v


def tn4197_flutter_q(fin: FinPlanform, shear_modulus: float, pressure, speed_of_sound, density,
                     *, variant: str = "tn4197"):
    """Dynamic pressure ½ρV_f² [Pa] at the TN 4197 flutter speed.

    Parameters
    ----------
    fin : FinPlanform
        The trapezoidal fin.
    shear_modulus : float
        Effective shear modulus G_E [Pa].
    pressure : float or array_like
        Static pressure p [Pa].
    speed_of_sound : float or array_like
        a [m/s].
    density : float or array_like
        Air density ρ [kg/m³], broadcast with the others.
    variant : str
        ``"tn4197"`` or ``"apogee"``.

    Returns
    -------
    float or ndarray
        q_f [Pa], the broadcast shape.
    """
    v = tn4197_flutter_speed(fin, shear_modulus, pressure, speed_of_sound, variant=variant)
    return 0.5 * np.asarray(density, dtype=float) * np.asarray(v) ** 2


__all__ = ["EPSILON", "FinPlanform", "GAMMA_AIR", "K_TN4197", "VARIANTS", "flutter_parameter",
           "tn4197_flutter_q", "tn4197_flutter_speed"]
