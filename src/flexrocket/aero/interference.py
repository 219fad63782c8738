"""Slender-body wing–body interference factors of a fin pair on a circular body, and the ratio
that an elastic fin's own deflection carries.

Pitts, Nielsen & Kaattari, NACA Report 1307 (1957), eqs. (11)–(13) and (21)–(22); Nielsen,
*Missile Aerodynamics* (1960), ch. 5. With τ = a/s_m (body radius over the semispan measured
from the body axis, 0 < τ < 1) and the "wing alone" the two exposed panels joined:

* K_W(B): the panels' lift in the presence of the body, the combination at angle of attack α;
* K_B(W): the lift the panels carry over onto the body, at α;
* k_W(B), k_B(W): the same for the panels deflected by δ with the body at zero incidence.

Slender-body theory gives K_W(B) + K_B(W) = (1 + τ)² and the reciprocity
k_W(B) + k_B(W) = K_W(B). Missile DATCOM prints these slender-body k factors (``KK-W(B)``,
``KK-B(W)``) beside its own Mach-dependent K factors.

An elastic fin's local angle splits into the part the body's motion gives it (the flow it would
see moving rigidly with the body section at its root: angle-of-attack factors) and its own
deflection relative to that section (deflection factors). With a fin-panel table that carries
the angle-of-attack interference in its C_Nα, the deflection part is scaled by

    r = (k_W(B) + k_B(W)) / (K_W(B) + K_B(W))                                    (the ratio)

— the table coefficient ``deflection_ratio`` (`flexrocket.aero.table`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ConfigError

__all__ = ["K_body_wing", "K_wing_body", "deflection_ratio", "k_body_wing", "k_wing_body",
           "tau_of"]


def tau_of(body_radius: float, span: float) -> float:
    """τ = a / (a + s) of an exposed panel of span ``s`` on a body of radius ``a`` [m].

    Parameters
    ----------
    body_radius : float
        Body radius a [m], > 0.
    span : float
        Exposed panel span s from the root [m], > 0.

    Returns
    -------
    float
        τ = a/s_m, the body radius over the semispan from the body axis.

    Raises
    ------
    ConfigError
        A radius or span not > 0.
    """
    if not (body_radius > 0 and span > 0):
        raise ConfigError(f"interference factors need a body radius and a fin span > 0 m, got "
                          f"{body_radius} and {span}")
    return body_radius / (body_radius + span)


def _tau(tau: Any) -> np.ndarray:
    t = np.asarray(tau, dtype=float)
    if np.any((t <= 0.0) | (t >= 1.0)):
        raise ConfigError(f"interference factors need 0 < τ = a/s_m < 1, got {tau}")
    return t


def K_wing_body(tau: Any) -> np.ndarray:
    """K_W(B) (TR-1307 eq. 11), the panels' lift at α in the presence of the body.

    Parameters
    ----------
    tau : float or array_like
        τ = a/s_m, 0 < τ < 1.

    Returns
    -------
    ndarray
        K_W(B), the shape of ``tau``.

    Raises
    ------
    ConfigError
        τ outside (0, 1).
    """
    t = _tau(tau)
    p = 1.0 / t - t
    braces = (1.0 + t**4) * (0.5 * np.arctan(0.5 * p) + np.pi / 4.0) \
        - t**2 * (p + 2.0 * np.arctan(t))
    return (2.0 / np.pi) * braces / (1.0 - t) ** 2


def K_body_wing(tau: Any) -> np.ndarray:
    """K_B(W) = (1 + τ)² − K_W(B) (TR-1307 eq. 13), the lift carried onto the body at α.

    Parameters
    ----------
    tau : float or array_like
        τ = a/s_m, 0 < τ < 1.

    Returns
    -------
    ndarray
        K_B(W), the shape of ``tau``.

    Raises
    ------
    ConfigError
        τ outside (0, 1).
    """
    t = _tau(tau)
    return (1.0 + t) ** 2 - K_wing_body(t)


def k_wing_body(tau: Any) -> np.ndarray:
    """k_W(B) (TR-1307 eq. 21, written with T = 1/τ), the deflected panels' own lift. The
    1/(T − 1)² terms cancel as τ → 1; in float64 the result is good to about 1e-8 for
    τ ≤ 0.999.

    Parameters
    ----------
    tau : float or array_like
        τ = a/s_m, 0 < τ < 1.

    Returns
    -------
    ndarray
        k_W(B), the shape of ``tau``.

    Raises
    ------
    ConfigError
        τ outside (0, 1).
    """
    t = _tau(tau)
    T = 1.0 / t
    s = np.arcsin((T**2 - 1.0) / (T**2 + 1.0))
    a = (T**2 + 1.0) ** 2 / (T**2 * (T - 1.0) ** 2)
    b = (T + 1.0) / (T * (T - 1.0))
    val = ((np.pi**2 / 4.0) * (T + 1.0) ** 2 / T**2 + np.pi * a * s - 2.0 * np.pi * b
           + a * s**2 - 4.0 * b * s + 8.0 / (T - 1.0) ** 2 * np.log((T**2 + 1.0) / (2.0 * T)))
    return val / np.pi**2


def k_body_wing(tau: Any) -> np.ndarray:
    """k_B(W) = K_W(B) − k_W(B) (reciprocity, TR-1307 eq. 22): the body's lift due to the
    deflected panels.

    Parameters
    ----------
    tau : float or array_like
        τ = a/s_m, 0 < τ < 1.

    Returns
    -------
    ndarray
        k_B(W), the shape of ``tau``.

    Raises
    ------
    ConfigError
        τ outside (0, 1).
    """
    t = _tau(tau)
    return K_wing_body(t) - k_wing_body(t)


def deflection_ratio(deflection_sum: Any, alpha_sum: Any) -> np.ndarray:
    """r = (k_W(B) + k_B(W)) / (K_W(B) + K_B(W)) (module docstring), checked positive.

    Parameters
    ----------
    deflection_sum : float or array_like
        k_W(B) + k_B(W) (or that times a lift slope), > 0.
    alpha_sum : float or array_like
        K_W(B) + K_B(W) (or that times the same slope), > 0; broadcast with ``deflection_sum``.

    Returns
    -------
    ndarray
        The ratio r, the broadcast shape.

    Raises
    ------
    ConfigError
        A sum that is not finite and > 0.
    """
    kk, kk_a = np.asarray(deflection_sum, dtype=float), np.asarray(alpha_sum, dtype=float)
    if np.any(~np.isfinite(kk) | ~np.isfinite(kk_a) | (kk_a <= 0) | (kk <= 0)):
        raise ConfigError("interference factors must be finite and > 0 for the deflection "
                          f"ratio, got k sums {kk} and K sums {kk_a}")
    return kk / kk_a
