"""U.S. Standard Atmosphere, 1976 (NOAA-S/T 76-1562, NASA-TM-X-74335), −5 km to 1000 km.

Everything is vectorized over the geometric altitude ``z`` [m] (arrays of any shape) and in SI
units: temperature [K], pressure [Pa], density [kg/m³], speed of sound [m/s], dynamic viscosity
[Pa·s], kinematic viscosity [m²/s], gravity [m/s²].

Lower atmosphere, −5 km ≤ z ≤ 86 km
    Seven layers linear in the *molecular-scale* temperature T_M over the geopotential height
    H = r0·z/(r0 + z) (r0 = 6 356 766 m), base pressures chained from 101 325 Pa exactly as the
    standard does (they reproduce its Table 4 to all 7 printed digits); the first layer
    extends down to z = −5 km. The kinetic temperature is T = T_M·(M/M0) with the M/M0 ratio
    of the standard's Table 8 (1 below 80 km, 0.999579 at 86 km, linear between its 0.5 km
    entries): **the correction is applied**, so T(86 km) is the standard's 186.8672 K, not
    T_M = 186.9459 K. Density ρ = p·M0/(R*·T_M) and speed of sound a = (γ·R*·T_M/M0)^½ use
    T_M, as the standard does; the viscosity uses the kinetic T (Sutherland's law,
    β = 1.458e-6 kg/(m·s·K^½), S = 110.4 K). Closed form, exact to float rounding.

Upper atmosphere, 86 km < z ≤ 1000 km
    Kinetic temperature from the standard's four segments (isothermal 86–91 km, elliptical
    91–110 km, linear 12 K/km 110–120 km, exponential toward T∞ = 1000 K above 120 km).
    Pressure p = Σnᵢ·k·T and density ρ = Σnᵢ·Mᵢ/N_A come from the number densities of N2, O,
    O2, Ar, He and H, integrated from the standard's diffusion equations with the constants
    of its Tables 6, 7 and 9: N2 hydrostatic with M = M0 below 100 km and M(N2) above; O, O2,
    Ar, He with molecular and eddy diffusion (D through N2 for O and O2, through N2+O+O2 for
    Ar and He; the M of the eddy term M·K/D is M0 below 100 km and the mean weight of that
    background gas above), the vertical-flux terms, thermal diffusion of He; H from 150 km up
    with the escape flux φ = 7.2e11 m⁻²s⁻¹ below 500 km and n(H, 500 km) = 8e10 m⁻³. The
    integrals (composite Simpson, 25 m steps below 150 km, coarser above) are computed once,
    on first use above 86 km (~10 ms), into a table of ln p and ln ρ with their exact slopes;
    evaluation is cubic-Hermite interpolation of that table. Quadrature plus interpolation
    error < 1e-9 relative (halving the steps changes ln p, ln ρ by < 2e-10). Against the
    standard's Table I (87 levels, 86–1000 km) p agrees to < 1e-4 at all but one level
    (1.4e-4 at 290 km), and the mean molecular weight ρ·R*·T/p within the table's rounding.

    The standard's own constants make three tiny steps, kept as published: at 86 km (T
    +1e-4 K, p +1.1e-5 and ρ +8e-6 relative: the rounded 86-km number densities), at 110 km
    (T +2.8e-4 K: the rounded ellipse constants) and at 150 km (p +7e-6: H starts there).

    The standard defines neither the speed of sound nor the viscosity above 86 km (its
    transport tables stop there; continuum notions fade as the mean free path grows).
    Returned there, for continuity only: a = (γ·p/ρ)^½ with γ = 1.4 (= (γ·R*·T/M)^½ with the
    local mean molecular weight; continuous at 86 km), μ from Sutherland's law at the kinetic
    temperature, ν = μ/ρ. Treat them as nominal.

Gravity g(z) = g0·(r0/(r0 + z))² at every altitude.

Out of range: ``out_of_range="error"`` (default) raises :class:`AltitudeOutOfRangeError` (a
:class:`~flexrocket.errors.ConfigError`) naming the offending altitude and the valid range;
``"clamp"`` evaluates at the nearest end of the range, with a :func:`warnings.warn`. NaN
altitudes always raise.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = [
    "AltitudeOutOfRangeError",
    "AtmosphereState",
    "StandardAtmosphere1976",
    "gravity",
    "standard_atmosphere",
]

# --------------------------------------------------------------------------------------------
# Defining constants of the standard, SI with molecular weights in kg/kmol.
# --------------------------------------------------------------------------------------------
G0 = 9.80665  # m/s², sea-level gravity
R0 = 6_356_766.0  # m, effective Earth radius r0
RSTAR = 8314.32  # J/(kmol·K), gas constant R*
M0 = 28.9644  # kg/kmol, sea-level mean molecular weight
P0 = 101_325.0  # Pa
T0 = 288.15  # K
K_BOLTZMANN = 1.380622e-23  # J/K
N_AVOGADRO = 6.022169e26  # 1/kmol
GAMMA = 1.40  # ratio of specific heats
SUTHERLAND_BETA = 1.458e-6  # kg/(m·s·K^½)
SUTHERLAND_S = 110.4  # K

MIN_ALTITUDE = -5_000.0  # m
MAX_ALTITUDE = 1_000_000.0  # m
Z_86 = 86_000.0  # m, top of the lower atmosphere

# Layer bases: geopotential height [m'] and molecular-temperature gradient [K/m'] (Table 4).
_H_BASE = np.array([0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0])
_L_BASE = np.array([-6.5e-3, 0.0, 1.0e-3, 2.8e-3, 0.0, -2.8e-3, -2.0e-3])
_GMR = G0 * M0 / RSTAR  # K/m', hydrostatic constant g0·M0/R*


def _layer_bases() -> tuple[np.ndarray, np.ndarray]:
    """Base T_M [K] and pressure [Pa] of the seven layers, chained from sea level."""
    tb = [T0]
    pb = [P0]
    for i in range(len(_H_BASE) - 1):
        dh = _H_BASE[i + 1] - _H_BASE[i]
        t1 = tb[-1] + _L_BASE[i] * dh
        if _L_BASE[i] == 0.0:
            pb.append(pb[-1] * math.exp(-_GMR * dh / tb[-1]))
        else:
            pb.append(pb[-1] * (tb[-1] / t1) ** (_GMR / _L_BASE[i]))
        tb.append(t1)
    return np.array(tb), np.array(pb)


_T_BASE, _P_BASE = _layer_bases()

# Table 8: M/M0 from 80 to 86 km (geometric) every 0.5 km.
_MRATIO_Z = np.arange(80_000.0, 86_000.0 + 1.0, 500.0)
_MRATIO = np.array([
    1.000000, 0.999996, 0.999989, 0.999971, 0.999941, 0.999909, 0.999870,
    0.999829, 0.999786, 0.999741, 0.999694, 0.999641, 0.999579,
])

# Upper atmosphere (Tables 5, 6, 7 and 9); lengths in m.
_Z7, _Z8, _Z9, _Z10, _Z11, _Z12 = 86e3, 91e3, 110e3, 120e3, 500e3, 1000e3
_T7 = 186.8673  # K
_T9 = 240.0  # K
_T10 = 360.0  # K
_T11 = 999.2356  # K
_T_INF = 1000.0  # K
_LK9 = 0.012  # K/m
_LAMBDA = 1.875e-5  # 1/m
_TC = 263.1905  # K, ellipse centre temperature
_A_ELL = -76.3232  # K
_a_ELL = -19_942.9  # m

_SPECIES = ("N2", "O", "O2", "Ar", "He", "H")
_MW = {"N2": 28.0134, "O": 15.9994, "O2": 31.9988, "Ar": 39.948, "He": 4.0026, "H": 1.00797}
_N7 = {"N2": 1.129794e20, "O": 8.6e16, "O2": 3.030898e19, "Ar": 1.351400e18, "He": 7.5817e14}
_ALPHA = {"N2": 0.0, "O": 0.0, "O2": 0.0, "Ar": 0.0, "He": -0.40, "H": -0.25}
_DIFF_A = {"O": 6.986e20, "O2": 4.863e20, "Ar": 4.487e20, "He": 1.700e21, "H": 3.305e21}
_DIFF_B = {"O": 0.750, "O2": 0.750, "Ar": 0.870, "He": 0.691, "H": 0.500}
# Vertical-flux term (eq. 37), Q·(z−U)²·exp(−W·(z−U)³) [1/m] (Table 7, in m units).
_FLUX = {
    "O": (-5.809644e-13, 56_903.11, 2.706240e-14),
    "O2": (1.366212e-13, 86_000.0, 8.333333e-14),
    "Ar": (9.434079e-14, 86_000.0, 8.333333e-14),
    "He": (-2.457369e-13, 86_000.0, 6.666667e-13),
}
_FLUX_O_LOW = (-3.416248e-12, 97_000.0, 5.008765e-13)  # q, u, w: O only, below 97 km
_K7 = 120.0  # m²/s, eddy diffusion below 95 km
_Z_EDDY, _Z_EDDY_TOP, _EDDY_A = 95e3, 115e3, 4.0e8  # m, m, m²
_Z_M_CHANGE = 100e3  # m: M0 below, background-gas weight above
_Z_H_START = 150e3  # m
_N_H11 = 8.0e10  # 1/m³, H at 500 km
_PHI_H = 7.2e11  # 1/(m²·s), H escape flux

# Integration segments (m) and step targets: every break of a formula is a segment end.
_SEGMENTS = (86e3, 91e3, 95e3, 97e3, 100e3, 110e3, 115e3, 120e3, 150e3, 500e3, 1000e3)
_STEP_BELOW_150 = 25.0  # m
_STEP_150_500 = 250.0  # m
_STEP_ABOVE_500 = 500.0  # m


class AltitudeOutOfRangeError(ConfigError):
    """An altitude outside [−5 km, 1000 km] with ``out_of_range="error"``."""


@dataclass(frozen=True)
class AtmosphereState:
    """Atmosphere at a set of altitudes; every field has the shape of the input altitude.

    Attributes
    ----------
    altitude
        geometric altitude [m] at which the state was evaluated (after clamping, if any).
    temperature
        kinetic temperature T [K].
    pressure
        static pressure p [Pa].
    density
        mass density ρ [kg/m³].
    speed_of_sound
        a [m/s]; nominal above 86 km (see the module docstring).
    dynamic_viscosity
        μ [Pa·s], Sutherland's law; nominal above 86 km.
    kinematic_viscosity
        ν = μ/ρ [m²/s]; nominal above 86 km.
    gravity
        acceleration of gravity g [m/s²].
    """

    altitude: np.ndarray
    temperature: np.ndarray
    pressure: np.ndarray
    density: np.ndarray
    speed_of_sound: np.ndarray
    dynamic_viscosity: np.ndarray
    kinematic_viscosity: np.ndarray
    gravity: np.ndarray


# --------------------------------------------------------------------------------------------
# Shared helpers
# --------------------------------------------------------------------------------------------
def gravity(altitude) -> np.ndarray:
    """Acceleration of gravity g0·(r0/(r0 + z))² [m/s²] at geometric altitude ``z`` [m].

    Parameters
    ----------
    altitude : float or array_like
        Geometric altitude z [m], any shape; not range-checked.

    Returns
    -------
    ndarray
        g [m/s²] with the shape of ``altitude`` (0-d for a scalar).
    """
    z = np.asarray(altitude, dtype=float)
    return G0 * (R0 / (R0 + z)) ** 2


def _sutherland(t: np.ndarray) -> np.ndarray:
    """Dynamic viscosity [Pa·s] at kinetic temperature ``t`` [K] (eq. 51)."""
    return SUTHERLAND_BETA * t * np.sqrt(t) / (t + SUTHERLAND_S)


def _check_policy(out_of_range: str) -> str:
    if out_of_range not in ("error", "clamp"):
        raise ConfigError(
            f"atmosphere: out_of_range must be 'error' or 'clamp', got {out_of_range!r}"
        )
    return out_of_range


def _as_altitude(altitude, out_of_range: str) -> np.ndarray:
    """Altitudes as a float array, range-checked (and clamped with a warning if asked)."""
    try:
        z = np.asarray(altitude, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"atmosphere: altitude must be numeric [m], got {altitude!r}") from exc
    if z.size == 0:
        return z
    lo = z.min()
    hi = z.max()
    if lo >= MIN_ALTITUDE and hi <= MAX_ALTITUDE:  # fast path; NaN compares False
        return z
    if np.isnan(z).any():
        raise ConfigError(f"atmosphere: altitude is NaN at {int(np.isnan(z).sum())} point(s)")
    bad = (z < MIN_ALTITUDE) | (z > MAX_ALTITUDE)
    worst = lo if MIN_ALTITUDE - lo > hi - MAX_ALTITUDE else hi
    others = int(bad.sum()) - 1
    msg = (
        f"altitude {worst:.10g} m"
        + (f" (and {others} other point(s))" if others else "")
        + f" outside the U.S. Standard Atmosphere 1976 range [{MIN_ALTITUDE:.0f}, "
        f"{MAX_ALTITUDE:.0f}] m"
    )
    if out_of_range == "error":
        raise AltitudeOutOfRangeError(msg)
    warnings.warn(msg + "; clamped to the end of the range", stacklevel=3)
    return np.clip(z, MIN_ALTITUDE, MAX_ALTITUDE)


# --------------------------------------------------------------------------------------------
# Lower atmosphere: closed form
# --------------------------------------------------------------------------------------------
# Layer of each 1-km bin of geopotential height from −6 km (every layer base is a whole km).
_LAYER_LUT_OFFSET_KM = 6
_LAYER_LUT = (
    np.searchsorted(_H_BASE, 1e3 * (np.arange(100) - _LAYER_LUT_OFFSET_KM), side="right") - 1
).clip(0)
# Per layer, T_M = _TM_0 + L·H and ln p = _LNP_0 − _LNP_LOG·ln T_M − _LNP_LIN·H: the
# integrated hydrostatic equation with its constants gathered (_LNP_LOG = g0·M0/(R*·L) on
# gradient layers, _LNP_LIN = g0·M0/(R*·T_b) on isothermal ones, the other one zero).
_ISO = _L_BASE == 0.0
_TM_0 = _T_BASE - _L_BASE * _H_BASE
_LNP_LOG = np.where(_ISO, 0.0, _GMR / np.where(_ISO, 1.0, _L_BASE))
_LNP_LIN = np.where(_ISO, _GMR / _T_BASE, 0.0)
_LNP_0 = np.log(_P_BASE) + _LNP_LOG * np.log(_T_BASE) + _LNP_LIN * _H_BASE


def _lower(z: np.ndarray, zmax: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(T, T_M, p, ρ) at geometric altitudes −5 km ≤ z ≤ 86 km; ``zmax`` ≥ max(z)."""
    h = R0 * z / (R0 + z)
    i = _LAYER_LUT[(h * 1e-3 + _LAYER_LUT_OFFSET_KM).astype(np.intp)]
    tm = _TM_0[i] + _L_BASE[i] * h
    p = np.exp(_LNP_0[i] - _LNP_LOG[i] * np.log(tm) - _LNP_LIN[i] * h)
    rho = p * (M0 / RSTAR) / tm
    t = tm * np.interp(z, _MRATIO_Z, _MRATIO) if zmax > _MRATIO_Z[0] else tm
    return t, tm, p, rho


# --------------------------------------------------------------------------------------------
# Upper atmosphere: temperature profile, diffusion integrals, interpolation table
# --------------------------------------------------------------------------------------------
def _exospheric(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(T, T∞ − T, (r0 + Z10)/(r0 + z)) of the exponential segment above 120 km."""
    b = (R0 + _Z10) / (R0 + z)
    e = (_T_INF - _T10) * np.exp(-_LAMBDA * (z - _Z10) * b)
    return _T_INF - e, e, b


def _upper_temperature(
    z: np.ndarray, branch_at: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic temperature T [K] and dT/dz [K/m] for 86 km ≤ z ≤ 1000 km.

    The segment is chosen per point (91, 110 and 120 km belong to the segment below), or for
    all points by the altitude ``branch_at``: with the standard's rounded ellipse constants T
    steps by −2.7e-4 K at 110 km, and the integration evaluates each side with its own formula.
    """
    z = np.asarray(z, dtype=float)
    zb = z if branch_at is None else branch_at
    x = (np.clip(z, _Z8, _Z9) - _Z8) / _a_ELL
    root = np.sqrt(1.0 - x * x)
    t_exo, e, b = _exospheric(z)
    t = np.where(zb <= _Z8, _T7, np.where(zb <= _Z9, _TC + _A_ELL * root,
                                          np.where(zb <= _Z10, _T9 + _LK9 * (z - _Z9), t_exo)))
    dt = np.where(zb <= _Z8, 0.0, np.where(zb <= _Z9, -_A_ELL * x / (_a_ELL * root),
                                           np.where(zb <= _Z10, _LK9, _LAMBDA * b * b * e)))
    return t, dt


def _upper_temperature_only(z: np.ndarray) -> np.ndarray:
    """T [K] alone for 86 km < z ≤ 1000 km (1-D): the cheap path of the evaluation."""
    t = _exospheric(z)[0]
    below = z <= _Z10
    if below.any():
        t[below] = _upper_temperature(z[below])[0]
    return t


def _eddy(z: np.ndarray) -> np.ndarray:
    """Eddy-diffusion coefficient K [m²/s] for 86 km ≤ z ≤ 115 km (zero above)."""
    k = np.full(z.shape, _K7)
    m = z > _Z_EDDY
    d2 = (z[m] - _Z_EDDY) ** 2
    with np.errstate(divide="ignore"):  # K → 0 as z → 115 km: exp(−inf) = 0 exactly there
        k[m] = _K7 * np.exp(1.0 - _EDDY_A / np.maximum(_EDDY_A - d2, 0.0))
    return k


def _flux(species: str, z: np.ndarray) -> np.ndarray:
    """Vertical-transport term νᵢ/(Dᵢ + K) of eq. 37 [1/m]."""
    q, u, w = _FLUX[species]
    d = z - u
    v = q * d * d * np.exp(-w * d * d * d)
    if species == "O":
        q2, u2, w2 = _FLUX_O_LOW
        d2 = np.where(z < u2, u2 - z, 0.0)
        v = v + q2 * d2 * d2 * np.exp(-w2 * d2 * d2 * d2)
    return v


def _cumulative_simpson(y: np.ndarray, h: float) -> np.ndarray:
    """∫ from the first node of ``y`` (uniform step ``h``, odd node count ≥ 3), at every node.

    Even nodes: composite Simpson; odd nodes: the exact-for-quadratics half-panel rule.
    """
    out = np.zeros_like(y)
    panels = (h / 3.0) * (y[:-2:2] + 4.0 * y[1:-1:2] + y[2::2])
    out[2::2] = np.cumsum(panels)
    out[1::2] = out[:-2:2] + (h / 12.0) * (5.0 * y[:-2:2] + 8.0 * y[1:-1:2] - y[2::2])
    return out


def _segment_grids(scale: float) -> list[np.ndarray]:
    grids = []
    for lo, hi in zip(_SEGMENTS[:-1], _SEGMENTS[1:], strict=True):
        step = _STEP_BELOW_150 if hi <= _Z_H_START else (
            _STEP_150_500 if hi <= _Z11 else _STEP_ABOVE_500)
        n = max(2, math.ceil((hi - lo) / (step * scale)))
        n += n % 2  # even number of intervals for Simpson
        grids.append(np.linspace(lo, hi, n + 1))
    return grids


def _number_densities(scale: float = 1.0,
                      eddy_weight: str = "standard") -> list[dict[str, np.ndarray]]:
    """Number densities [1/m³] and integrands on each integration segment, 86–1000 km.

    Returns one dict per segment with ``z``, ``t``, ``dt`` and, per species, ``n_<s>`` and
    ``y_<s>`` where d ln nₛ/dz = −yₛ − (dT/dz)/T. Each segment evaluates its own formula at
    its end nodes, so the one-sided values at a break (100 km, 150 km, 500 km) are exact.
    ``scale`` multiplies every integration step (for convergence checks). ``eddy_weight``
    picks the molecular weight M of the eddy term M·K/D (eq. 36): ``"standard"`` is M0 below
    100 km and the mean weight of the gas the species diffuses through above, which
    reproduces the standard's Table I; ``"ussa1976"`` is the choice of the ``ussa1976`` PyPI
    package (M(N2) at every altitude for O; M0, then M(N2) above 100 km for O2, Ar, He), kept
    only so that the tests can check this integration against that package.
    """
    segs = []
    for z in _segment_grids(scale):
        zmid = 0.5 * (z[0] + z[-1])
        t, dt = _upper_temperature(z, branch_at=zmid)
        segs.append({
            "z": z, "t": t, "dt": dt, "g": gravity(z),
            "below100": zmid < _Z_M_CHANGE, "eddy": zmid < _Z_EDDY_TOP,
            "k": _eddy(z) if zmid < _Z_EDDY_TOP else None, "h": z[1] - z[0],
        })

    def integrate(species: str, integrand) -> None:
        offset = 0.0
        for s in segs:
            y = integrand(s)
            s["y_" + species] = y
            cum = offset + _cumulative_simpson(y, s["h"])
            offset = cum[-1]
            s["n_" + species] = _N7[species] * (_T7 / s["t"]) * np.exp(-cum)

    def n2(s):
        m = M0 if s["below100"] else _MW["N2"]
        return m * s["g"] / (RSTAR * s["t"])

    integrate("N2", n2)

    def diffusing(species: str, background: tuple[str, ...]):
        mi, alpha = _MW[species], _ALPHA[species]
        a, b = _DIFF_A[species], _DIFF_B[species]

        def integrand(s):
            t, g, dt = s["t"], s["g"], s["dt"]
            bracket = mi + alpha * RSTAR * dt / g
            if s["eddy"]:
                nb = sum(s["n_" + x] for x in background)
                if eddy_weight == "ussa1976":
                    mbar = M0 if s["below100"] and species != "O" else _MW["N2"]
                elif s["below100"]:
                    mbar = M0
                else:
                    mbar = sum(s["n_" + x] * _MW[x] for x in background) / nb
                d = a * (t / 273.15) ** b / nb
                k = s["k"]
                f = g / (RSTAR * t) * d / (d + k) * (bracket + mbar * k / d)
            else:
                f = g / (RSTAR * t) * bracket
            return f + _flux(species, s["z"])

        return integrand

    for species in ("O", "O2"):
        integrate(species, diffusing(species, ("N2",)))
    for species in ("Ar", "He"):
        integrate(species, diffusing(species, ("N2", "O", "O2")))

    # Atomic hydrogen: zero below 150 km.
    high = [s for s in segs if s["z"][0] >= _Z_H_START]
    for s in segs:
        if s["z"][0] < _Z_H_START:
            s["n_H"] = np.zeros_like(s["z"])
            s["y_H"] = np.zeros_like(s["z"])
    # τ(z) = ∫_{500 km}^{z} g·M_H/(R*·T) dz
    offset = 0.0
    for s in high:
        s["tau_rate"] = _MW["H"] * s["g"] / (RSTAR * s["t"])
        s["tau"] = offset + _cumulative_simpson(s["tau_rate"], s["h"])
        offset = s["tau"][-1]
    tau11 = next(s["tau"][-1] for s in high if s["z"][-1] == _Z11)
    for s in high:
        s["tau"] = s["tau"] - tau11
    # I(z) = ∫_z^{500 km} (φ/D_H)·(T/T11)^(1+α)·exp(τ) dz (zero above 500 km).
    alpha = _ALPHA["H"]
    offset = 0.0
    for s in high:
        if s["z"][0] < _Z11:
            nb = sum(s["n_" + x] for x in ("N2", "O", "O2", "Ar", "He"))
            d = _DIFF_A["H"] * (s["t"] / 273.15) ** _DIFF_B["H"] / nb
            s["flux_h"] = _PHI_H / d * (s["t"] / _T11) ** (1.0 + alpha) * np.exp(s["tau"])
            s["cum_h"] = offset + _cumulative_simpson(s["flux_h"], s["h"])
            offset = s["cum_h"][-1]
        else:
            s["flux_h"] = np.zeros_like(s["z"])
    total_h = offset
    for s in high:
        integral = total_h - s["cum_h"] if "cum_h" in s else np.zeros_like(s["z"])
        s["n_H"] = (_N_H11 + integral) * (_T11 / s["t"]) ** (1.0 + alpha) * np.exp(-s["tau"])
        s["y_H"] = (s["flux_h"] / (_N_H11 + integral) + alpha * s["dt"] / s["t"]
                    + s["tau_rate"])
    return segs


def _build_table(scale: float = 1.0, eddy_weight: str = "standard") -> dict[str, np.ndarray]:
    """Cubic-Hermite table of ln p and ln ρ over 86–1000 km, one row per grid interval.

    ``coef[k]`` holds the cubic coefficients (in t = (z − z_k)/h ∈ [0, 1]) of ln p, then
    ln ρ, on interval k, built from the values and exact slopes d ln p/dz = −Σnᵢyᵢ/Σnᵢ and
    d ln ρ/dz = −T'/T − ΣnᵢMᵢyᵢ/ΣnᵢMᵢ at both ends (one-sided at breaks).
    ``seg_lo``, ``seg_h``, ``seg_first``, ``seg_n`` locate the uniform segments; ``seg_of_km``
    maps each whole km above 86 km to its segment (every segment end is a whole km).
    """
    coef, lo, step, first, count = [], [], [], [], []
    k0 = 0
    for s in _number_densities(scale, eddy_weight):
        n = [s["n_" + x] for x in _SPECIES]
        y = [s["y_" + x] for x in _SPECIES]
        mw = [_MW[x] for x in _SPECIES]
        ntot = sum(n)
        mass = sum(ni * mi for ni, mi in zip(n, mw, strict=True))
        h = s["h"]
        cols = []
        for val, slope in (
            (np.log(ntot * K_BOLTZMANN * s["t"]),
             -sum(ni * yi for ni, yi in zip(n, y, strict=True)) / ntot),
            (np.log(mass / N_AVOGADRO),
             -s["dt"] / s["t"]
             - sum(ni * mi * yi for ni, mi, yi in zip(n, mw, y, strict=True)) / mass),
        ):
            v0, v1, d0, d1 = val[:-1], val[1:], h * slope[:-1], h * slope[1:]
            cols += [v0, d0, 3.0 * (v1 - v0) - 2.0 * d0 - d1, 2.0 * (v0 - v1) + d0 + d1]
        coef.append(np.column_stack(cols))
        lo.append(s["z"][0])
        step.append(h)
        first.append(k0)
        count.append(s["z"].size - 1)
        k0 += s["z"].size - 1
    seg_lo = np.array(lo)
    km = _Z7 + 1e3 * np.arange(round((_Z12 - _Z7) / 1e3) + 1)
    return {
        "coef": np.vstack(coef),
        "seg_lo": seg_lo,
        "seg_h": np.array(step),
        "seg_first": np.array(first),
        "seg_n": np.array(count),
        "seg_of_km": (np.searchsorted(seg_lo, km, side="right") - 1).clip(0, seg_lo.size - 1),
    }


@functools.cache
def _upper_table() -> dict[str, np.ndarray]:
    """The table of :func:`_build_table`, built on first use above 86 km (~10 ms)."""
    return _build_table()


def _interpolate(tab: dict[str, np.ndarray], z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(ln p, ln ρ) from table ``tab`` at 86 km ≤ z ≤ 1000 km (1-D)."""
    seg = tab["seg_of_km"][((z - _Z7) * 1e-3).astype(np.intp)]
    u = (z - tab["seg_lo"][seg]) / tab["seg_h"][seg]
    j = np.clip(u.astype(np.intp), 0, tab["seg_n"][seg] - 1)
    t = u - j
    c = tab["coef"].take(tab["seg_first"][seg] + j, axis=0)
    lnp = c[:, 0] + t * (c[:, 1] + t * (c[:, 2] + t * c[:, 3]))
    lnr = c[:, 4] + t * (c[:, 5] + t * (c[:, 6] + t * c[:, 7]))
    return lnp, lnr


def _upper(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(T, p, ρ) for 86 km < z ≤ 1000 km (1-D)."""
    lnp, lnr = _interpolate(_upper_table(), z)
    return _upper_temperature_only(z), np.exp(lnp), np.exp(lnr)


# --------------------------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------------------------
def standard_atmosphere(altitude, *, out_of_range: str = "error") -> AtmosphereState:
    """U.S. Standard Atmosphere 1976 at geometric altitude(s) ``altitude`` [m].

    Parameters
    ----------
    altitude
        geometric altitude z [m], scalar or array of any shape; valid −5000 ≤ z ≤ 1 000 000.
    out_of_range
        ``"error"`` (default): raise :class:`AltitudeOutOfRangeError` (a ConfigError) naming
        the altitude; ``"clamp"``: evaluate at the nearest end of the range and warn.

    Returns
    -------
    AtmosphereState
        arrays of the input's shape (0-d for a scalar): T [K], p [Pa], ρ [kg/m³], a [m/s],
        μ [Pa·s], ν [m²/s], g [m/s²].
    """
    z = _as_altitude(altitude, _check_policy(out_of_range))
    shape = z.shape
    zf = z.ravel()
    zmax = zf.max() if zf.size else 0.0
    if zmax <= Z_86:
        t, tm, p, rho = _lower(zf, zmax)
        a = np.sqrt((GAMMA * RSTAR / M0) * tm)
    else:
        t, p, rho, a = (np.empty_like(zf) for _ in range(4))
        low = zf <= Z_86
        if low.any():
            tl, tml, p[low], rho[low] = _lower(zf[low], Z_86)
            t[low] = tl
            a[low] = np.sqrt((GAMMA * RSTAR / M0) * tml)
        up = ~low
        t[up], p[up], rho[up] = _upper(zf[up])
        a[up] = np.sqrt(GAMMA * p[up] / rho[up])
    mu = _sutherland(t)
    return AtmosphereState(
        altitude=z.copy(),
        temperature=t.reshape(shape),
        pressure=p.reshape(shape),
        density=rho.reshape(shape),
        speed_of_sound=a.reshape(shape),
        dynamic_viscosity=mu.reshape(shape),
        kinematic_viscosity=(mu / rho).reshape(shape),
        gravity=gravity(zf).reshape(shape),
    )


class StandardAtmosphere1976:
    """U.S. Standard Atmosphere 1976 as a callable: ``atm(z) -> AtmosphereState``.

    Altitudes are geometric [m], valid from :attr:`min_altitude` (−5 km) to
    :attr:`max_altitude` (1000 km); ``out_of_range`` is ``"error"`` or ``"clamp"`` as for
    :func:`standard_atmosphere`. The convenience methods return one quantity with the input's
    shape.
    """

    min_altitude: float = MIN_ALTITUDE
    max_altitude: float = MAX_ALTITUDE

    def __init__(self, *, out_of_range: str = "error") -> None:
        self.out_of_range = _check_policy(out_of_range)

    def __repr__(self) -> str:
        return f"StandardAtmosphere1976(out_of_range={self.out_of_range!r})"

    def __call__(self, altitude) -> AtmosphereState:
        """Full state at geometric altitude(s) ``altitude`` [m]."""
        return standard_atmosphere(altitude, out_of_range=self.out_of_range)

    def temperature(self, altitude) -> np.ndarray:
        """Kinetic temperature [K].

        Parameters
        ----------
        altitude : float or array_like
            Geometric altitude z [m], any shape, in [−5 km, 1000 km] (else per ``out_of_range``).

        Returns
        -------
        ndarray
            Kinetic temperature T [K] with the shape of ``altitude``.
        """
        return self(altitude).temperature

    def pressure(self, altitude) -> np.ndarray:
        """Static pressure [Pa].

        Parameters
        ----------
        altitude : float or array_like
            Geometric altitude z [m], any shape, in [−5 km, 1000 km] (else per ``out_of_range``).

        Returns
        -------
        ndarray
            Static pressure p [Pa] with the shape of ``altitude``.
        """
        return self(altitude).pressure

    def density(self, altitude) -> np.ndarray:
        """Density [kg/m³].

        Parameters
        ----------
        altitude : float or array_like
            Geometric altitude z [m], any shape, in [−5 km, 1000 km] (else per ``out_of_range``).

        Returns
        -------
        ndarray
            Mass density ρ [kg/m³] with the shape of ``altitude``.
        """
        return self(altitude).density

    def speed_of_sound(self, altitude) -> np.ndarray:
        """Speed of sound [m/s] (nominal above 86 km).

        Parameters
        ----------
        altitude : float or array_like
            Geometric altitude z [m], any shape, in [−5 km, 1000 km] (else per ``out_of_range``).

        Returns
        -------
        ndarray
            Speed of sound a [m/s] with the shape of ``altitude``.
        """
        return self(altitude).speed_of_sound

    def dynamic_viscosity(self, altitude) -> np.ndarray:
        """Dynamic viscosity [Pa·s] (nominal above 86 km).

        Parameters
        ----------
        altitude : float or array_like
            Geometric altitude z [m], any shape, in [−5 km, 1000 km] (else per ``out_of_range``).

        Returns
        -------
        ndarray
            Dynamic viscosity μ [Pa·s] (Sutherland's law) with the shape of ``altitude``.
        """
        return self(altitude).dynamic_viscosity

    def kinematic_viscosity(self, altitude) -> np.ndarray:
        """Kinematic viscosity [m²/s] (nominal above 86 km).

        Parameters
        ----------
        altitude : float or array_like
            Geometric altitude z [m], any shape, in [−5 km, 1000 km] (else per ``out_of_range``).

        Returns
        -------
        ndarray
            Kinematic viscosity ν = μ/ρ [m²/s] with the shape of ``altitude``.
        """
        return self(altitude).kinematic_viscosity

    def gravity(self, altitude) -> np.ndarray:
        """Acceleration of gravity [m/s²].

        Parameters
        ----------
        altitude : float or array_like
            Geometric altitude z [m], any shape, in [−5 km, 1000 km] (else per ``out_of_range``).

        Returns
        -------
        ndarray
            Acceleration of gravity g [m/s²] with the shape of ``altitude``.
        """
        return self(altitude).gravity
