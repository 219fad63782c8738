"""Fin flutter of a vehicle: at an altitude over speed, along a flight, over fin thickness.

The flow model follows the Mach number of each speed (a matched analysis): strip theory with
Theodorsen's function below Mach 1, first-order piston theory above. Neither holds
in the transonic band [`TRANSONIC`] = [0.8, 1.2], and flutter is most likely there (the
transonic dip). The default (``transonic="strip"``) carries strip theory through the band,
with the Prandtl–Glauert factor of Mach 0.8: lift at the quarter chord, which is what drives
bending–torsion coalescence; ``transonic="blend"`` interpolates Q linearly in Mach from strip
theory at 0.8 to piston theory at 1.2, whose centre of pressure at midchord is optimistic.
Neither is a transonic theory: every result in the band says so (``transonic``).

Structural damping: ``damping_ratio`` ζ_s of every mode (`finmodel.STRUCTURAL_DAMPING` = 0.01,
g = 0.02, the allowance flutter clearances usually make; 0 finds marginal branches that any
real fin's damping removes). The flutter speed is the lowest speed at which a
branch of the p–k solution turns unstable; the divergence speed is reported beside it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..aero.atmosphere import standard_atmosphere
from ..errors import ConfigError
from .finmodel import FinFlutterModel
from .pk import FlutterSweep, pk_sweep
from .tn4197 import tn4197_flutter_speed
from .unsteady import PistonStrips, TheodorsenStrips

TRANSONIC = (0.8, 1.2)
TRANSONIC_MODELS = ("strip", "blend")
METHODS = ("tn4197", "modal", "both")


@dataclass(frozen=True)
class MatchedFlow:
    """Q(ω, V) of a fin at one altitude (density [kg/m³], speed of sound [m/s])."""

    subsonic: TheodorsenStrips
    supersonic: PistonStrips
    density: float
    speed_of_sound: float
    transonic: str = "strip"

    def __post_init__(self) -> None:
        if self.transonic not in TRANSONIC_MODELS:
            raise ConfigError(f"transonic model: expected one of {TRANSONIC_MODELS}, got "
                              f"{self.transonic!r}")

    def __call__(self, omega: float, speed: float) -> np.ndarray:
        mach = speed / self.speed_of_sound
        lo, hi = TRANSONIC
        if mach <= lo:
            return self.subsonic.gaf(omega, speed, self.density, mach)
        if mach >= hi:
            return self.supersonic.gaf(omega, speed, self.density, mach)
        if self.transonic == "strip":
            return self.subsonic.gaf(omega, speed, self.density, lo)
        s = (mach - lo) / (hi - lo)
        return ((1.0 - s) * self.subsonic.gaf(omega, speed, self.density, lo)
                + s * self.supersonic.gaf(omega, speed, self.density, hi))


def matched_flow(fin: FinFlutterModel, altitude: float, *, piston: str = "lighthill",
                 transonic: str = "strip") -> MatchedFlow:
    """The matched flow model Q(ω, V) of ``fin`` at ``altitude`` (module docstring).

    Parameters
    ----------
    fin : finmodel.FinFlutterModel
        A modal fin model (with its ``strips``).
    altitude : float
        Geometric altitude [m] of the US 1976 atmosphere that gives ρ and a.
    piston : str
        Piston-theory form above Mach 1.2, ``"lighthill"`` or ``"van-dyke"`` (`unsteady`).
    transonic : str
        Model in the transonic band, ``"strip"`` or ``"blend"``.

    Returns
    -------
    MatchedFlow
        Strip theory, piston theory and the atmosphere's density [kg/m³] and speed of sound
        [m/s]; ``flow(ω [rad/s], V [m/s])`` gives Q, (n × n) complex.
    """
    atm = standard_atmosphere(float(altitude))
    return MatchedFlow(TheodorsenStrips(fin.strips), PistonStrips(fin.strips, piston),
                       float(atm.density), float(atm.speed_of_sound), transonic)


@dataclass(frozen=True)
class FinFlutter:
    """One fin set at one altitude [m]: the modal p–k sweep (None for TN 4197 only) and the TN
    4197 estimate [m/s]."""

    fin: FinFlutterModel
    altitude: float
    sweep: FlutterSweep | None
    tn4197_speed: float
    density: float
    speed_of_sound: float

    @property
    def modal_speed(self) -> float | None:
        """The lowest instability of the modal analysis [m/s]: flutter or divergence."""
        if self.sweep is None:
            return None
        cands = [v for v in (self.sweep.flutter and self.sweep.flutter.speed,
                             self.sweep.divergence_speed) if v]
        return min(cands) if cands else None

    @property
    def modal_instability(self) -> str | None:
        """Which instability `modal_speed` is: ``"flutter"`` or ``"divergence"`` (flutter when
        both come at the same speed); None without one."""
        vs = self.modal_speed
        if vs is None:
            return None
        f = self.sweep.flutter
        return "flutter" if f is not None and f.speed == vs else "divergence"

    @property
    def modal_frequency_hz(self) -> float | None:
        """Frequency [Hz] of the instability at `modal_speed`: the flutter point's, 0 for
        divergence (a static instability); None without one."""
        kind = self.modal_instability
        if kind is None:
            return None
        return float(self.sweep.flutter.frequency_hz) if kind == "flutter" else 0.0

    def as_dict(self) -> dict:
        """The ``flutter --json`` entry of this fin set (DESIGN §10 keys).

        Returns
        -------
        dict
            ``fin_set``, ``fin``, ``altitude_m``, ``tn4197`` and ``modal`` (None for TN 4197 only)
            sub-dicts, the primary method's ``flutter_speed_mps``, ``flutter_q_pa``,
            ``flutter_frequency_hz``, ``divergence_speed_mps`` (SI; None where absent) and
            ``method``. ``modal`` adds ``flutter_below_first_speed``: True when a branch is
            unstable at the sweep's first speed already (the flutter speed given is that
            speed, an upper bound), and ``divergence_below_first_speed`` likewise for the
            divergence.
        """
        rho, a = self.density, self.speed_of_sound
        tn = {"flutter_speed_mps": self.tn4197_speed,
              "flutter_q_pa": 0.5 * rho * self.tn4197_speed**2,
              "flutter_mach": self.tn4197_speed / a,
              "flutter_frequency_hz": None, "divergence_speed_mps": None}
        out = {"fin_set": self.fin.fin_set, "fin": self.fin.group, "altitude_m": self.altitude,
               "tn4197": tn, "modal": None}
        if self.sweep is not None:
            f, d = self.sweep.flutter, self.sweep.divergence_speed
            out["modal"] = {
                "flutter_speed_mps": None if f is None else f.speed,
                "flutter_q_pa": None if f is None else f.dynamic_pressure,
                "flutter_mach": None if f is None else f.mach,
                "flutter_frequency_hz": None if f is None else f.frequency_hz,
                "coalescing_modes": None if f is None else list(f.modes),
                "flutter_below_first_speed": None if f is None else bool(f.below_first_speed),
                "transonic": None if f is None else bool(TRANSONIC[0] <= f.mach <= TRANSONIC[1]),
                "divergence_speed_mps": d,
                "divergence_below_first_speed": None if d is None
                else bool(self.sweep.divergence_below_first_speed),
                "in_vacuo_hz": self.fin.frequencies_hz.tolist(),
                "max_speed_checked_mps": float(self.sweep.speeds[-1]),
            }
        primary = out["modal"] if out["modal"] is not None else tn
        out.update({k: primary[k] for k in ("flutter_speed_mps", "flutter_q_pa",
                                            "flutter_frequency_hz", "divergence_speed_mps")})
        out["method"] = "modal" if out["modal"] is not None else "tn4197"
        return out

    def text(self) -> str:
        """The `flexrocket flutter` lines of this fin set: TN 4197's flutter speed, the modal
        p–k flutter (speed, Mach, q, frequency, the coalescing modes) and divergence.

        Returns
        -------
        str
            Newline-joined lines, no final newline.
        """
        e = self.as_dict()
        tn = e["tn4197"]
        lines = [f"fin set {e['fin_set']} ({e['fin']}) at {e['altitude_m']:.0f} m",
                 f"  TN 4197      flutter {tn['flutter_speed_mps']:8.1f} m/s  "
                 f"(Mach {tn['flutter_mach']:.3f}, q {tn['flutter_q_pa'] / 1e3:.1f} kPa)"]
        m = e["modal"]
        if m is not None:
            if m["flutter_speed_mps"] is None:
                lines.append(f"  modal p–k    no flutter up to {m['max_speed_checked_mps']:.0f} "
                             "m/s")
            else:
                tr = "  [transonic: outside both theories]" if m["transonic"] else ""
                if m["flutter_below_first_speed"]:
                    tr += "  [unstable at the first speed checked: flutter at or below it]"
                lines.append(f"  modal p–k    flutter {m['flutter_speed_mps']:8.1f} m/s  "
                             f"(Mach {m['flutter_mach']:.3f}, q {m['flutter_q_pa'] / 1e3:.1f} "
                             f"kPa, {m['flutter_frequency_hz']:.1f} Hz, "
                             f"{' + '.join(m['coalescing_modes'])}){tr}")
            div = m["divergence_speed_mps"]
            lines.append("  divergence   " + ("none in range" if div is None
                                             else f"{div:.1f} m/s") +
                         ("  [lost at the first speed checked: divergence at or below it]"
                          if m["divergence_below_first_speed"] else ""))
        return "\n".join(lines)


def speed_grid(speed_of_sound: float, v_max: float, n: int = 160) -> np.ndarray:
    """Speeds [m/s] from 2 % of ``v_max`` to ``v_max``, with the transonic band's edges.

    Parameters
    ----------
    speed_of_sound : float
        a [m/s], which places the transonic band's edges (Mach 0.8 and 1.2).
    v_max : float
        Highest speed [m/s].
    n : int
        Number of evenly spaced speeds before the band edges are added.

    Returns
    -------
    ndarray
        Ascending speeds [m/s], ``n`` to ``n + 2`` of them.
    """
    v = np.linspace(0.02 * v_max, v_max, n)
    edges = [speed_of_sound * m for m in TRANSONIC]
    return np.unique(np.concatenate([v, [e for e in edges if v[0] < e < v[-1]]]))


def flutter_at_altitude(fin: FinFlutterModel, altitude: float, *, method: str = "both",
                        max_mach: float = 6.0, n_speeds: int = 160, piston: str = "lighthill",
                        transonic: str = "strip") -> FinFlutter:
    """Fin set ``fin`` at ``altitude`` [m] over speeds up to ``max_mach``.

    Parameters
    ----------
    fin : finmodel.FinFlutterModel
        The fin set's model (a TN 4197-only model suffices for ``method="tn4197"``).
    altitude : float
        Geometric altitude [m] (US 1976 atmosphere).
    method : str
        ``"tn4197"``, ``"modal"`` (the p–k sweep) or ``"both"``; TN 4197 is always evaluated.
    max_mach : float
        Highest Mach number of the modal speed sweep.
    n_speeds : int
        Number of speeds of the sweep (`speed_grid`).
    piston : str
        Piston-theory form, ``"lighthill"`` or ``"van-dyke"``.
    transonic : str
        Transonic model, ``"strip"`` or ``"blend"``.

    Returns
    -------
    FinFlutter
        The p–k sweep (None for ``method="tn4197"``), the TN 4197 flutter speed [m/s] and the
        density [kg/m³] and speed of sound [m/s] used.
    """
    if method not in METHODS:
        raise ConfigError(f"flutter method: expected one of {METHODS}, got {method!r}")
    atm = standard_atmosphere(float(altitude))
    rho, a, p = float(atm.density), float(atm.speed_of_sound), float(atm.pressure)
    tn = tn4197_flutter_speed(fin.planform, fin.shear_modulus, p, a)
    sweep = None
    if method != "tn4197":
        flow = matched_flow(fin, altitude, piston=piston, transonic=transonic)
        sweep = pk_sweep(fin.structure, flow, speed_grid(a, max_mach * a, n_speeds),
                         density=rho, speed_of_sound=a)
    return FinFlutter(fin, float(altitude), sweep, float(tn), rho, a)


@dataclass(frozen=True)
class FlightMargins:
    """Flutter margins V_f / V over a flight for one fin set: per method, per time; the
    flight's dynamic pressure q [Pa] and density [kg/m³] (q_f = ½ρV_f² at the same
    altitude, so q_f / q = margin²)."""

    fin_set: int
    time: np.ndarray
    altitude: np.ndarray
    airspeed: np.ndarray
    mach: np.ndarray
    margins: dict[str, np.ndarray]  # method -> V_f/V (nan where V below the floor)
    flutter_speed: dict[str, np.ndarray]
    density: np.ndarray | None = None

    @property
    def dynamic_pressure(self) -> np.ndarray:
        return 0.5 * self.density * self.airspeed**2

    def flutter_q(self, method: str) -> np.ndarray:
        """Flutter dynamic pressure q_f = ½ρV_f² [Pa] of ``method`` along the flight.

        Parameters
        ----------
        method : str
            ``"tn4197"`` or ``"modal"``, a key of `flutter_speed`.

        Returns
        -------
        ndarray
            q_f [Pa] per time (inf where the modal analysis found no instability).
        """
        return 0.5 * self.density * self.flutter_speed[method] ** 2

    def minimum(self, method: str) -> dict:
        """The lowest margin: value, time [s], Mach, altitude [m], q and q_f [Pa] there.

        Parameters
        ----------
        method : str
            ``"tn4197"`` or ``"modal"``, a key of `margins`.

        Returns
        -------
        dict
            ``value`` (V_f/V), ``time_s``, ``mach``, ``altitude_m``, ``q_pa``, ``flutter_q_pa`` at
            the lowest margin; all None when no margin is finite.
        """
        m = self.margins[method]
        if not np.any(np.isfinite(m)):
            return {"value": None, "time_s": None, "mach": None, "altitude_m": None,
                    "q_pa": None, "flutter_q_pa": None}
        i = int(np.nanargmin(m))
        return {"value": float(m[i]), "time_s": float(self.time[i]), "mach": float(self.mach[i]),
                "altitude_m": float(self.altitude[i]),
                "q_pa": float(self.dynamic_pressure[i]),
                "flutter_q_pa": float(self.flutter_q(method)[i])}


def margins_along_flight(fin: FinFlutterModel, time, altitude, airspeed, *, method="both",
                         n_levels: int = 7, min_speed: float = 10.0, max_mach: float = 6.0,
                         piston: str = "lighthill", transonic: str = "strip",
                         progress=None) -> FlightMargins:
    """V_f(h(t)) / V(t) along a flight (arrays over time; altitude [m], airspeed [m/s]).

    TN 4197 is evaluated at every time; the modal flutter speed at ``n_levels`` altitudes over
    the flight's range (a matched sweep each), interpolated linearly in altitude.

    Parameters
    ----------
    fin : finmodel.FinFlutterModel
        The fin set's model.
    time : array_like
        Times [s], shape ``(n_t,)``.
    altitude : array_like
        Geometric altitude [m] at those times; TN 4197 takes the atmosphere clipped to
        [−5 km, 86 km].
    airspeed : array_like
        Airspeed V [m/s] at those times.
    method : str
        ``"tn4197"``, ``"modal"`` or ``"both"``.
    n_levels : int
        Altitudes of the modal analysis, evenly spaced over the flight's range (one when the
        range is under 1 m).
    min_speed : float
        Airspeed [m/s] below which the margin is NaN.
    max_mach : float
        Highest Mach number of each modal speed sweep.
    piston : str
        Piston-theory form, ``"lighthill"`` or ``"van-dyke"``.
    transonic : str
        Transonic model, ``"strip"`` or ``"blend"``.
    progress : callable, optional
        Called with no argument after each modal altitude.

    Returns
    -------
    FlightMargins
        Per method the margins V_f/V and flutter speeds V_f [m/s] over time (modal: interpolated
        between the levels, inf next to a level with no instability up to ``max_mach``), with
        the times, altitudes, airspeeds, Mach numbers and densities [kg/m³].

    Raises
    ------
    ConfigError
        An unknown ``method``.
    """
    if method not in METHODS:
        raise ConfigError(f"flutter method: expected one of {METHODS}, got {method!r}")
    t = np.asarray(time, dtype=float)
    h = np.asarray(altitude, dtype=float)
    v = np.asarray(airspeed, dtype=float)
    atm = standard_atmosphere(np.clip(h, -5e3, 8.6e4))
    a, p, rho = (np.asarray(atm.speed_of_sound), np.asarray(atm.pressure),
                 np.asarray(atm.density))
    valid = v >= min_speed
    out_v: dict[str, np.ndarray] = {}
    if method in ("tn4197", "both"):
        out_v["tn4197"] = np.asarray(tn4197_flutter_speed(fin.planform, fin.shear_modulus, p, a))
    if method in ("modal", "both"):
        levels = np.linspace(h.min(), h.max(), n_levels) if np.ptp(h) > 1.0 else h[:1]
        vf = []
        for z in levels:
            r = flutter_at_altitude(fin, float(z), method="modal", max_mach=max_mach,
                                    piston=piston, transonic=transonic)
            vf.append(np.inf if r.modal_speed is None else r.modal_speed)
            if progress is not None:
                progress()
        vf = np.asarray(vf)
        out_v["modal"] = np.interp(h, levels, vf) if levels.size > 1 else np.full_like(h, vf[0])
    margins = {k: np.where(valid, vf_k / np.maximum(v, 1e-9), np.nan)
               for k, vf_k in out_v.items()}
    return FlightMargins(fin.fin_set, t, h, v, v / a, margins, out_v, rho)


def thickness_grid(spec: str, what: str = "thickness") -> np.ndarray:
    """Fin thicknesses [m] from ``"T1:T2:N"`` or a comma list, lengths with units or in m
    (`units.parse_range`, the sweep's grammar); positive and increasing.

    Parameters
    ----------
    spec : str
        ``"T1:T2:N"`` (N values from T1 to T2) or a comma list, e.g. ``"1mm:6mm:11"``.
    what : str
        Name of the value in error messages.

    Returns
    -------
    ndarray
        Thicknesses [m], positive and strictly increasing.

    Raises
    ------
    ConfigError
        An unreadable spec (`ParameterError` for values that are not positive and increasing).
    """
    from ..errors import ParameterError
    from ..units import parse_range

    t = parse_range(spec, what, "length")
    if t.size < 1 or np.any(t <= 0) or np.any(np.diff(t) <= 0):
        raise ParameterError(what, f"{spec!r}: expected positive, increasing thicknesses")
    return t


def required_thickness(thickness: Sequence[float], flutter_speed: Sequence[float],
                       speed: float) -> float | None:
    """The thinnest fin [m] whose flutter speed reaches ``speed`` [m/s]: linear between the
    samples that bracket it, the first sample with no instability (inf) when the crossing
    lies before it (the sweep cannot place it closer).

    Parameters
    ----------
    thickness : sequence of float
        Fin thicknesses [m], increasing.
    flutter_speed : sequence of float
        Flutter speed [m/s] at each thickness (inf: no instability found).
    speed : float
        The speed to reach [m/s].

    Returns
    -------
    float or None
        The thickness [m]; the first sample when it already reaches ``speed``; None when no
        sample does.
    """
    t = np.asarray(thickness, dtype=float)
    vf = np.asarray(flutter_speed, dtype=float)
    ok = vf >= speed
    if not ok.any():
        return None
    i = int(np.argmax(ok))
    if i == 0:
        return float(t[0])
    if not np.isfinite(vf[i]):
        return float(t[i])
    return float(np.interp(speed, [vf[i - 1], vf[i]], [t[i - 1], t[i]]))


__all__ = ["FinFlutter", "FlightMargins", "METHODS", "MatchedFlow", "TRANSONIC", "TRANSONIC_MODELS",
           "flutter_at_altitude", "margins_along_flight", "matched_flow", "required_thickness",
           "speed_grid", "thickness_grid"]
