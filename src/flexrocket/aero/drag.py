"""The axial-force pieces of the semi-empirical estimator (`aero.estimator`): base and
stagnation-point drag, the rounded leading edge's drag, skin friction (turbulent, with
compressibility and roughness), and the nose's and cones' pressure drag over Mach. Each
function's docstring gives its formula and source."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..geometry import NoseCone
from .atmosphere import GAMMA


def base_drag_coefficient(mach: Any) -> np.ndarray:
    """Base drag on the base area: 0.12 + 0.13 M² (M ≤ 1), 0.25/M (M > 1) (TD eq. 3.94).

    Parameters
    ----------
    mach : float or array_like
        Mach number(s).

    Returns
    -------
    ndarray
        Base drag coefficient on the base area, the shape of ``mach``.
    """
    m = np.asarray(mach, dtype=float)
    return np.where(m <= 1.0, 0.12 + 0.13 * m * m, 0.25 / np.maximum(m, 1.0))


def stagnation_drag_coefficient(mach: Any) -> np.ndarray:
    """Blunt-face drag 0.85 q_stag/q on the frontal area (TD eqs. B.1–B.2).

    Parameters
    ----------
    mach : float or array_like
        Mach number(s).

    Returns
    -------
    ndarray
        Stagnation-pressure drag coefficient on the frontal area, the shape of ``mach``.
    """
    m = np.asarray(mach, dtype=float)
    ms = np.maximum(m, 1.0)
    sub = 1.0 + m * m / 4.0 + m**4 / 40.0
    sup = 1.84 - 0.76 / ms**2 + 0.166 / ms**4 + 0.035 / ms**6
    return 0.85 * np.where(m <= 1.0, sub, sup)


def rounded_leading_edge_drag(mach: Any) -> np.ndarray:
    """Rounded fin leading edge normal to the flow, on its frontal area (TD eq. 3.89).

    Parameters
    ----------
    mach : float or array_like
        Mach number(s).

    Returns
    -------
    ndarray
        Drag coefficient on the leading edge's frontal area, the shape of ``mach``.
    """
    m = np.asarray(mach, dtype=float)
    ml = np.minimum(m, 0.9)
    mh = np.maximum(m, 1.0)
    return np.where(m < 0.9, (1.0 - ml * ml) ** -0.417 - 1.0,
                    np.where(m < 1.0, 1.0 - 1.785 * (m - 0.9),
                             1.214 - 0.502 / mh**2 + 0.1095 / mh**4))  # fmt: skip


def skin_friction_coefficient(reynolds: Any, mach: Any, roughness: float | None = None,
                              length: float | None = None) -> np.ndarray:
    """Compressible turbulent skin-friction coefficient (TD §3.4.2, eqs. 3.78–3.84).

    C_f = 1/(1.50 ln Re − 5.6)² (1.48e-2 below Re = 1e4), × (1 − 0.1 M²) below M 0.9 and
    × (1 + 0.15 M²)^−0.58 above M 1.1, linear in M between (as OR). With ``roughness`` ε [m]
    and the reference ``length`` L, C_f is at least 0.032 (ε/L)^0.2 × (1 − 0.1 M²) or
    × 1/(1 + 0.18 M²) (blended the same way).

    Parameters
    ----------
    reynolds : float or array_like
        Reynolds number V L/ν on the reference length.
    mach : float or array_like
        Mach number(s), broadcast with ``reynolds``.
    roughness : float, optional
        Equivalent sand roughness ε [m]; None or 0: smooth.
    length : float, optional
        Reference length L [m] of the roughness limit; needed with a positive ``roughness``.

    Returns
    -------
    ndarray
        C_f on the wetted area, the broadcast shape of ``reynolds`` and ``mach``.

    Raises
    ------
    ValueError
        A positive ``roughness`` without a positive ``length``.
    """
    re = np.asarray(reynolds, dtype=float)
    m = np.asarray(mach, dtype=float)
    cf = np.where(re < 1e4, 1.48e-2,
                  1.0 / (1.50 * np.log(np.maximum(re, 1e4)) - 5.6) ** 2)  # fmt: skip

    def blend(sub: np.ndarray, sup: np.ndarray) -> np.ndarray:
        w = np.clip((m - 0.9) / 0.2, 0.0, 1.0)
        return sub * (1.0 - w) + sup * w

    cf = cf * blend(1.0 - 0.1 * m * m, (1.0 + 0.15 * m * m) ** -0.58)
    if roughness is not None and roughness > 0.0:
        if not length or length <= 0.0:
            raise ValueError("a roughness-limited skin friction needs the reference length")
        rough = 0.032 * (roughness / length) ** 0.2 * blend(1.0 - 0.1 * m * m,
                                                            1.0 / (1.0 + 0.18 * m * m))
        cf = np.maximum(cf, rough)
    return cf


# Stoney's fineness-3 nose pressure-drag data as tabulated in OR (SymmetricComponentCalc).
_NOSE_DATA = {
    "ellipsoid": ([1.2, 1.25, 1.3, 1.4, 1.6, 2.0, 2.4],
                  [0.110, 0.128, 0.140, 0.148, 0.152, 0.159, 0.162]),
    "von-karman": ([0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.4, 1.6, 2.0, 3.0],
                   [0, 0.010, 0.027, 0.055, 0.070, 0.081, 0.095, 0.097, 0.091, 0.083]),
    "lv-haack": ([0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.4, 1.6, 2.0],
                 [0, 0.010, 0.024, 0.066, 0.084, 0.100, 0.114, 0.117, 0.113]),
}  # fmt: skip


def _subsonic_extension(m: np.ndarray, m_min: float, value: float, slope: float,
                        cd0: float) -> np.ndarray:
    """a M^b + cd0 below ``m_min`` fitted to the value and slope there (TD eq. 3.87); constant
    when the fit is ill-posed (OR's guard)."""
    if value < 0.001:
        return np.zeros_like(m)
    if cd0 >= value - 0.01 or slope <= 0.01:
        return np.full_like(m, value)
    b = m_min * slope / (value - cd0)
    a = (value - cd0) / m_min**b
    return a * np.maximum(m, 0.0) ** b + cd0


def cone_pressure_drag(m: np.ndarray, sin_e: float, mul: float, cd0: float) -> np.ndarray:
    """Conical/ogive nose pressure drag on the base area (TD App. B.2, eqs. B.4–B.6, 3.86–3.87).

    ``mul`` × (sin ε at M 1, a cubic bridge, 2.1 sin²ε + 0.5 sin ε/√(M² − 1) from M 1.3); below
    M 1, a M^b + ``cd0`` fitted to that value and slope at M 1 (TD eq. 3.87).

    Parameters
    ----------
    m : ndarray
        Mach number(s).
    sin_e : float
        Sine of the half-apex angle ε of the (equivalent) cone.
    mul : float
        Factor on the transonic and supersonic value (1 for a cone; the ogive's shape factor).
    cd0 : float
        The subsonic fit's value at M = 0 (where the fit is ill-posed the subsonic value is
        held constant instead).

    Returns
    -------
    ndarray
        Pressure drag coefficient on the base area, the shape of ``m``.
    """
    v1 = sin_e
    d1 = 4.0 / (GAMMA + 1.0) * (1.0 - 0.5 * v1)
    v2 = 2.1 * sin_e**2 + 0.5 * sin_e / math.sqrt(1.3**2 - 1.0)
    d2 = -0.5 * sin_e * 1.3 / (1.3**2 - 1.0) ** 1.5
    h = 0.3
    t = np.clip((m - 1.0) / h, 0.0, 1.0)
    t2, t3 = t * t, t**3
    cubic = ((2 * t3 - 3 * t2 + 1) * v1 + (t3 - 2 * t2 + t) * h * d1
             + (-2 * t3 + 3 * t2) * v2 + (t3 - t2) * h * d2)  # fmt: skip
    ms = np.maximum(m, 1.3)
    sup = 2.1 * sin_e**2 + 0.5 * sin_e / np.sqrt(ms * ms - 1.0)
    sub = _subsonic_extension(m, 1.0, mul * v1, mul * d1, cd0)
    return np.where(m < 1.0, sub, mul * np.where(m < 1.3, cubic, sup))


def nose_pressure_drag(nose: NoseCone, mach: Any) -> np.ndarray:
    """Pressure (wave) drag of the nose on its base area (TD §3.4.3 and Appendix B).

    Conical and tangent-ogive noses from the cone of equal length and base diameter
    (`cone_pressure_drag`); elliptical and Haack/von Kármán noses from Stoney's fineness-3 data
    scaled to the nose's fineness.

    Parameters
    ----------
    nose : geometry.NoseCone
        The nose (its shape, length, base radius and Haack C).
    mach : float or array_like
        Mach number(s).

    Returns
    -------
    ndarray
        Pressure drag coefficient on the nose's base area, the shape of ``mach``.
    """
    m = np.asarray(mach, dtype=float)
    f = nose.length / (2.0 * nose.base_radius)
    sin_e = 1.0 / math.sqrt(1.0 + 4.0 * f * f)  # half-apex angle of the cone of equal L and d
    if nose.shape == "conical":
        return cone_pressure_drag(m, sin_e, 1.0, 0.8 * sin_e**2)
    if nose.shape == "tangent-ogive":
        kappa = 1.0  # tangent ogive; the joint is smooth, so 0.8 sin²φ = 0 (TD eq. 3.86)
        return cone_pressure_drag(m, sin_e, 0.72 * (kappa - 0.5) ** 2 + 0.82, 0.0)
    if nose.shape == "elliptical":
        xs, ys = _NOSE_DATA["ellipsoid"]
        xs, ys = np.array(xs), np.array(ys)
    else:
        c = nose.haack_c
        assert c is not None
        p = min(3.0 * c, 1.0)
        x1, y1 = _NOSE_DATA["von-karman"]
        x2, y2 = _NOSE_DATA["lv-haack"]
        xs = np.union1d(x1, x2)
        ys = (1.0 - p) * np.interp(xs, x1, y1) + p * np.interp(xs, x2, y2)
    stag = stagnation_drag_coefficient(xs)
    with np.errstate(divide="ignore"):
        ratio = np.where(ys > 0, ys / stag, 0.0)
    yf = stag * ratio ** (math.log(f + 1.0) / math.log(4.0))
    out = np.interp(m, xs, yf)
    slope = (np.interp(xs[0] + 0.01, xs, yf) - yf[0]) / 0.01
    below = _subsonic_extension(m, float(xs[0]), float(yf[0]), float(slope), 0.0)
    return np.where(m < xs[0], below, out)


__all__ = ["base_drag_coefficient", "cone_pressure_drag", "nose_pressure_drag",
           "rounded_leading_edge_drag", "skin_friction_coefficient",
           "stagnation_drag_coefficient"]
