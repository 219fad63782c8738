"""Solid-motor thrust curves: RASP ``.eng`` and CSV files, burned impulse, propellant mass.

A thrust curve is piecewise linear in time through its data points, zero before the first point
and after the last (burnout). RASP files start burning at t = 0: a (0, 0) point is put in front
of the data when the first point is later, as RASP itself does (SOURCES.md of the test data).
The propellant mass falls in proportion to the burned impulse,

    m_p(t) = m_p0 · (1 − I(t)/I_tot),   I(t) = ∫₀ᵗ F dt,   ṁ = −m_p0 F(t)/I_tot,

the usual assumption of a constant effective exhaust velocity c = I_tot/m_p0 (OpenRocket and
RocketPy make the same one). I(t) is integrated exactly on the piecewise-linear curve.

Units: time s, thrust N, masses kg, lengths m (RASP headers give mm, converted here).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import ConfigError


@dataclass(frozen=True)
class ThrustCurve:
    """Thrust over time of one motor.

    Attributes
    ----------
    time, thrust
        (k,) data points [s], [N]; time strictly increasing from 0, thrust ≥ 0, zero after the
        last point. Given times starting after 0 get a (0 s, 0 N) point prepended (RASP's
        implied start), so one given point at t > 0 is a curve.
    cumulative_impulse
        (k,) the impulse from ignition to each data point [N·s] (derived; the kernels read it).
    designation, manufacturer
        as the file names them ("M1670-BS", "CTI"); empty for a CSV curve.
    diameter, length
        motor case [m] (NaN when the source does not say).
    propellant_mass, loaded_mass
        [kg] (NaN when the source does not say).
    delays
        ejection delays as written in a RASP header ("6-10-14-18"), or "".
    source
        the file it came from.
    """

    time: np.ndarray
    thrust: np.ndarray
    designation: str = ""
    manufacturer: str = ""
    diameter: float = float("nan")
    length: float = float("nan")
    propellant_mass: float = float("nan")
    loaded_mass: float = float("nan")
    delays: str = ""
    source: str = ""
    cumulative_impulse: np.ndarray = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        t = np.asarray(self.time, dtype=float).ravel()
        f = np.asarray(self.thrust, dtype=float).ravel()
        where = self.source or "thrust curve"
        if t.size != f.size or t.size < 1:
            raise ConfigError(f"{where}: a thrust curve needs at least one (time, thrust) point "
                              f"(got {t.size} times and {f.size} thrusts)")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(f))):
            raise ConfigError(f"{where}: times and thrusts must be finite numbers")
        if t[0] < 0 or np.any(np.diff(t) <= 0):
            raise ConfigError(f"{where}: times must start at or after 0 s and increase strictly")
        if np.any(f < 0):
            k = int(np.argmax(f < 0))
            raise ConfigError(f"{where}: negative thrust {f[k]:g} N at t = {t[k]:g} s")
        if t[0] > 0:  # burning starts at t = 0 (RASP's convention)
            t, f = np.concatenate([[0.0], t]), np.concatenate([[0.0], f])
        if t.size < 2:  # a lone point at t = 0: no burn time
            raise ConfigError(f"{where}: a thrust curve needs at least two (time, thrust) points, "
                              "counting the (0 s, 0 N) start implied when the first time is > 0; "
                              f"got only t = {t[0]:g} s")
        if not np.any(f > 0):
            raise ConfigError(f"{where}: the thrust is zero everywhere")
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "thrust", f)
        seg = 0.5 * np.diff(t) * (f[1:] + f[:-1])
        object.__setattr__(self, "cumulative_impulse", np.concatenate([[0.0], np.cumsum(seg)]))

    # ------------------------------------------------------------------ values
    @property
    def burn_time(self) -> float:
        """Time of the last data point [s] (thrust is zero after it)."""
        return float(self.time[-1])

    @property
    def total_impulse(self) -> float:
        """I_tot [N·s]."""
        return float(self.cumulative_impulse[-1])

    @property
    def average_thrust(self) -> float:
        """I_tot / burn time [N]."""
        return self.total_impulse / self.burn_time

    @property
    def max_thrust(self) -> float:
        return float(self.thrust.max())

    def __call__(self, t) -> np.ndarray:
        """Thrust [N] at time(s) ``t`` [s]; zero before 0 and after burnout."""
        t = np.asarray(t, dtype=float)
        return np.interp(t, self.time, self.thrust, left=0.0, right=0.0)

    def impulse(self, t) -> np.ndarray:
        """Burned impulse I(t) [N·s], exact on the piecewise-linear curve.

        Parameters
        ----------
        t : float or array_like
            Time(s) since ignition [s]; clipped to [0, burn time].

        Returns
        -------
        ndarray
            I(t) [N·s], shaped as ``t``: 0 at ignition, I_tot from burnout on.
        """
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.time[-1])
        k = np.clip(np.searchsorted(self.time, t, side="right") - 1, 0, self.time.size - 2)
        t0, f0 = self.time[k], self.thrust[k]
        slope = (self.thrust[k + 1] - f0) / (self.time[k + 1] - t0)
        dt = t - t0
        return self.cumulative_impulse[k] + f0 * dt + 0.5 * slope * dt * dt

    def burned_fraction(self, t) -> np.ndarray:
        """I(t)/I_tot, from 0 at ignition to 1 at burnout.

        Parameters
        ----------
        t : float or array_like
            Time(s) since ignition [s].

        Returns
        -------
        ndarray
            The burned share of the total impulse (dimensionless), shaped as ``t``.
        """
        return self.impulse(t) / self.total_impulse

    def summary(self) -> dict:
        """The curve's figures as a JSON-ready dict.

        Returns
        -------
        dict
            ``designation``, ``manufacturer``, ``source`` (str); ``total_impulse_ns`` [N·s],
            ``burn_time_s`` [s], ``average_thrust_n``, ``max_thrust_n`` [N]; ``propellant_mass_kg``,
            ``loaded_mass_kg`` [kg] or None when the source does not say.
        """
        return {"designation": self.designation, "manufacturer": self.manufacturer,
                "total_impulse_ns": self.total_impulse, "burn_time_s": self.burn_time,
                "average_thrust_n": self.average_thrust, "max_thrust_n": self.max_thrust,
                "propellant_mass_kg": _num(self.propellant_mass),
                "loaded_mass_kg": _num(self.loaded_mass), "source": self.source}


def _num(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def read_eng(path: str | os.PathLike) -> ThrustCurve:
    """A RASP ``.eng`` file: ``;`` comments, one header line ``NAME DIAMETER_mm LENGTH_mm
    DELAYS PROPELLANT_kg LOADED_kg MANUFACTURER``, then ``time thrust`` pairs. Only the first
    motor of a multi-motor file is read. Every fault names the file and line. The (0 s, 0 N)
    start is implied (RASP's format), so a single data line at t > 0 is a valid curve.

    A file whose first non-comment line holds two values (no header) is read as a plain table
    by `read_thrust_csv`.

    Parameters
    ----------
    path : str or os.PathLike
        The motor file.

    Returns
    -------
    ThrustCurve
        The curve with the header's designation, manufacturer, delays, diameter and length
        (converted from mm to [m]), propellant and loaded masses [kg].

    Raises
    ------
    ConfigError
        If the file cannot be read, or its header or data are malformed or out of range.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig", errors="replace")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the motor file ({exc.strerror or exc})") from None
    header = None
    times: list[float] = []
    thrusts: list[float] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if header is None:
            if len([c for c in re.split(r"[,;\s]+", line) if c]) == 2:
                return read_thrust_csv(path)  # no RASP header: a plain time/thrust table
            if len(parts) < 7:
                raise ConfigError(
                    f"{path}, line {lineno}: expected the RASP header 'NAME DIAMETER_mm "
                    f"LENGTH_mm DELAYS PROPELLANT_kg LOADED_kg MANUFACTURER', got {raw.strip()!r}")
            try:
                dia, length, prop, loaded = (float(parts[i]) for i in (1, 2, 4, 5))
            except ValueError:
                raise ConfigError(
                    f"{path}, line {lineno}: the header's diameter, length, propellant and "
                    f"loaded mass must be numbers, got {raw.strip()!r}") from None
            if not (dia > 0 and length > 0 and loaded > 0 and 0 < prop <= loaded):
                raise ConfigError(
                    f"{path}, line {lineno}: header values out of range (diameter {dia:g} mm, "
                    f"length {length:g} mm, propellant {prop:g} kg, loaded {loaded:g} kg; "
                    "expected positive, propellant ≤ loaded)")
            header = (parts[0], dia * 1e-3, length * 1e-3, parts[3], prop, loaded,
                      " ".join(parts[6:]))
            continue
        if len(parts) != 2:
            if times and not _is_number(parts[0]):
                break  # the header of a second motor: stop after the first
            raise ConfigError(f"{path}, line {lineno}: expected 'time thrust', got "
                              f"{raw.strip()!r}")
        try:
            t, f = float(parts[0]), float(parts[1])
        except ValueError:
            raise ConfigError(f"{path}, line {lineno}: expected two numbers 'time thrust', got "
                              f"{raw.strip()!r}") from None
        if times and t <= times[-1]:
            raise ConfigError(f"{path}, line {lineno}: time {t:g} s does not increase (previous "
                              f"{times[-1]:g} s)")
        times.append(t)
        thrusts.append(f)
    if header is None:
        raise ConfigError(f"{path}: no RASP header line found (is this an .eng file?)")
    if len(times) < 1:
        raise ConfigError(f"{path}: the motor has no thrust data points")
    name, dia, length, delays, prop, loaded, maker = header
    return ThrustCurve(np.array(times), np.array(thrusts), designation=name, manufacturer=maker,
                       diameter=dia, length=length, propellant_mass=prop, loaded_mass=loaded,
                       delays=delays, source=str(path))


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def read_thrust_csv(path: str | os.PathLike) -> ThrustCurve:
    """A thrust table: two columns, time [s] and thrust [N], separated by commas, semicolons,
    tabs or blanks, an optional header line (``#`` and ``;`` comments allowed, a UTF-8 byte
    order mark too, as spreadsheets write). It gives no masses: the case's ``[motor]`` then
    names them. Every fault names the file and line.

    Parameters
    ----------
    path : str or os.PathLike
        The table file.

    Returns
    -------
    ThrustCurve
        The curve, with the source set and the names, sizes and masses left empty / NaN.

    Raises
    ------
    ConfigError
        If the file cannot be read or a row is malformed or out of order.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig", errors="replace")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the thrust file ({exc.strerror or exc})") from None
    times, thrusts = [], []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line[0] in "#;":
            continue
        cells = [c for c in re.split(r"[,;\s]+", line) if c]
        if len(cells) < 2:
            raise ConfigError(f"{path}, line {lineno}: expected 'time, thrust', got {raw!r}")
        try:
            t, f = float(cells[0]), float(cells[1])
        except ValueError:
            if not times:  # a header line
                continue
            raise ConfigError(f"{path}, line {lineno}: expected two numbers 'time, thrust', "
                              f"got {raw.strip()!r}") from None
        if times and t <= times[-1]:
            raise ConfigError(f"{path}, line {lineno}: time {t:g} s does not increase (previous "
                              f"{times[-1]:g} s)")
        times.append(t)
        thrusts.append(f)
    if not times:
        raise ConfigError(f"{path}: no (time, thrust) rows found")
    return ThrustCurve(np.array(times), np.array(thrusts), source=str(path))


def read_thrust_curve(path: str | os.PathLike) -> ThrustCurve:
    """``.eng`` → `read_eng`, anything else → `read_thrust_csv`.

    Parameters
    ----------
    path : str or os.PathLike
        The motor file; chosen by its suffix (case-insensitive).

    Returns
    -------
    ThrustCurve
        The curve read.
    """
    return read_eng(path) if Path(path).suffix.lower() == ".eng" else read_thrust_csv(path)


@dataclass(frozen=True)
class Motor:
    """A solid motor in the vehicle.

    Attributes
    ----------
    curve
        its `ThrustCurve`.
    nozzle_station
        station of the nozzle exit [m from the nose tip]; the thrust acts at the structure's
        node nearest it (the nozzle key node), along that node's deformed axis.
    propellant_mass
        m_p0 [kg] at ignition.
    propellant_station
        station of the propellant's centre of mass [m].
    propellant_inertia
        (Ixx, Iyy, Izz) of the propellant about its own centre of mass at ignition [kg·m²];
        it falls in proportion to the remaining mass (fixed geometry, falling density — the
        shapes of the reduced body stay those of the loaded vehicle).
    misalignment
        (pitch, yaw) angles [rad] of the thrust line from the body axis, about B's y and z.
    offset
        (y, z) lateral offset of the thrust line from the nozzle node [m].
    jet_damping
        apply the jet-damping moment −ṁ_out·d×(ω×d), d from the CG to the nozzle exit.
    point_masses
        names of the vehicle point masses that hold the motor's case and propellant (empty:
        the motor added them itself, see `config` / `case`).
    """

    curve: ThrustCurve
    nozzle_station: float
    propellant_mass: float
    propellant_station: float
    propellant_inertia: tuple[float, float, float]
    misalignment: tuple[float, float] = (0.0, 0.0)
    offset: tuple[float, float] = (0.0, 0.0)
    jet_damping: bool = True
    point_masses: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.propellant_mass > 0:
            raise ConfigError(f"motor: propellant mass must be > 0 kg, got {self.propellant_mass}")

    def thrust(self, t) -> np.ndarray:
        """Thrust magnitude [N] at time(s) ``t``, the thrust curve's value.

        Parameters
        ----------
        t : float or array_like
            Time(s) since ignition [s].

        Returns
        -------
        ndarray
            F(t) [N], shaped as ``t``; zero before ignition and after burnout.
        """
        return self.curve(t)

    def propellant_fraction(self, t) -> np.ndarray:
        """Remaining propellant m_p(t)/m_p0 = 1 − I(t)/I_tot.

        Parameters
        ----------
        t : float or array_like
            Time(s) since ignition [s].

        Returns
        -------
        ndarray
            The remaining share of the propellant mass (dimensionless, 1 to 0), shaped as ``t``.
        """
        return 1.0 - self.curve.burned_fraction(t)

    def mass_flow(self, t) -> np.ndarray:
        """Propellant mass leaving the vehicle per second, −ṁ_p = m_p0 F(t)/I_tot ≥ 0 [kg/s].

        Parameters
        ----------
        t : float or array_like
            Time(s) since ignition [s].

        Returns
        -------
        ndarray
            −ṁ_p [kg/s], shaped as ``t``.
        """
        return self.propellant_mass * self.curve(t) / self.curve.total_impulse

    @property
    def burn_time(self) -> float:
        return self.curve.burn_time


__all__ = ["Motor", "ThrustCurve", "read_eng", "read_thrust_csv", "read_thrust_curve"]
