"""The case file's flight tables — ``[motor]``, ``[launch]``, ``[aero]``, ``[wind]``,
``[drop]``, ``[flight]``, ``[sweep]``, ``[[recovery]]``, ``[weather]``, ``[loads]``,
``[sensors]``, ``[actuators]`` (their spec grammar is `control.signals`'), with
``[dispersion]`` (`dispersion`) checked here too — parsed once into typed specs (`CaseSpec`),
one ``parse_*`` per table.

Every key, its kind, unit and default is in `schema` (and so in ``docs/case-file.md``); the
parsers read their keys and defaults from it (`schema.keys`, `schema.defaults`), and so do the
API's dataclasses that take the same defaults (`dynamics.recovery.RecoveryDevice`,
`dynamics.wind.WindProfile`, …), so a default is written in one place. Every wrong key, unit or
value is a `ConfigError` naming its key path.
"""

from __future__ import annotations

import csv
import io
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import schema
from ..aero.estimator import FIN_PROFILES
from ..aero.table import AeroTable
from ..configtable import REQUIRED, ConfigTable, did_you_mean, show
from ..dynamics.scenarios import Launch
from ..dynamics.wind import DrydenTurbulence, Gust, WindModel, WindProfile, from_direction
from ..errors import ConfigError
from ..geometry import PointMass, Vehicle
from ..propulsion import ThrustCurve, read_thrust_curve
from ..stability.planar import PLANAR_FINS
from .control import ControlSpec, parse_actuators, parse_control, parse_sensors
from .vehicle import VEHICLE_TABLES, load_vehicle

DEFAULT_SHAPES = "free-free:bending-y,bending-z,torsion+fin-root-clamped:flap,torsion"
CASE_TABLES = ("motor", "launch", "aero", "wind", "drop", "flight", "fe_model", "sweep",
               "sensors", "actuators", "control", "recovery", "weather", "dispersion", "loads")
# every table's keys and defaults are the schema's alone (`schema.keys`, `schema.defaults`)
WEATHER_KEYS = schema.keys("weather")
RECOVERY_KEYS = schema.keys("recovery")
MOTOR_KEYS = schema.keys("motor")
LAUNCH_KEYS = schema.keys("launch")
AERO_KEYS = schema.keys("aero")
PROTUBERANCE_KEYS = schema.keys("aero.protuberance")
WIND_KEYS = schema.keys("wind")
GUST_KEYS = schema.keys("wind.gust")
TURBULENCE_KEYS = schema.keys("wind.turbulence")
DROP_KEYS = schema.keys("drop")
SWEEP_KEYS = schema.keys("sweep")
FLIGHT_KEYS = schema.keys("flight")


@dataclass(frozen=True)
class MotorSpec:
    """The ``[motor]`` table resolved: the curve, the nozzle station, the propellant (mass,
    station, inertia about its own CG), the case's mass and where it sits, the names of the
    vehicle point masses that hold them (empty: the motor adds them), misalignment (pitch, yaw)
    [rad], offset (y, z) [m], jet damping."""

    curve: ThrustCurve
    position: float
    propellant_mass: float
    propellant_station: float
    propellant_inertia: tuple[float, float, float]
    case_mass: float
    case_station: float
    case_inertia: tuple[float, float, float]
    point_masses: tuple[str, ...]
    misalignment: tuple[float, float]
    offset: tuple[float, float]
    jet_damping: bool
    notes: tuple[str, ...] = ()  # what the parser assumed or took from the file

    def added_point_masses(self) -> tuple[PointMass, ...]:
        """The point masses the motor adds to the vehicle (none when it names its own).

        Returns
        -------
        tuple of geometry.PointMass
            ``motor-case`` (when its mass is > 0) and ``motor-propellant``, each with its
            station [m], mass [kg] and inertia [kg·m²], ``off_body`` allowed; () when the
            motor names the vehicle's point masses.
        """
        if self.point_masses:
            return ()
        # off_body: a motor may overhang its mount (motor.position is checked for that)
        out = [PointMass("motor-propellant", self.propellant_station, self.propellant_mass,
                         self.propellant_inertia, off_body=True)]
        if self.case_mass > 0:
            out.insert(0, PointMass("motor-case", self.case_station, self.case_mass,
                                    self.case_inertia, off_body=True))
        return tuple(out)

    @property
    def propellant_point_mass(self) -> str:
        return self.point_masses[1] if self.point_masses else "motor-propellant"


@dataclass(frozen=True)
class AeroSpec:
    source: str
    drag: AeroTable | None
    mach_max: float
    out_of_range: str
    key_nodes: dict
    fin_roots: bool
    fin_profile: str
    roughness: float | None
    protuberances: tuple  # aero.protuberance.Protuberance: launch lugs, rail buttons


@dataclass(frozen=True)
class DropSpec:
    altitude: float
    pitch: float
    heading: float
    duration: float | None  # None: until settled (`case.Case.drop`)
    gust: Gust | None


@dataclass(frozen=True)
class FlightSpec:
    rtol: float
    max_step: float
    output_rate: float
    max_time: float
    to_ground: bool
    shapes: str
    damping: float
    compiled_loop: bool


@dataclass(frozen=True)
class SweepDefaults:
    """``[sweep]``: the defaults of ``flexrocket sweep`` for this case — ``thickness`` and
    ``mach`` as ``START:STOP:COUNT`` or lists (values may carry units), ``model`` (``both``,
    ``detailed``, ``planar``), ``planar_fin`` (`stability.planar.PLANAR_FINS`), ``executor``,
    ``basis`` (`stability.thickness.BASES`)."""

    thickness: str
    mach: str
    model: str
    planar_fin: str
    executor: str
    basis: str


@dataclass(frozen=True)
class CaseSpec:
    """A parsed case file: the vehicle and its flight tables (None where absent)."""

    path: Path
    vehicle: Vehicle
    motor: MotorSpec | None
    launch: Launch
    aero: AeroSpec
    wind: WindModel
    drop: DropSpec
    flight: FlightSpec
    sweep: SweepDefaults
    sensors: dict = field(default_factory=dict)  # name -> output spec (control.signals)
    actuators: dict = field(default_factory=dict)  # name -> input spec
    # the flown sensors and actuators with their models (control.closedloop), and [control]
    sensor_specs: tuple = ()
    actuator_specs: tuple = ()
    control: ControlSpec | None = None
    recovery: tuple = ()  # dynamics.recovery.RecoveryDevice, in the file's order
    weather: object = None  # dynamics.weather.Sounding of [weather], or None

    @property
    def base_dir(self) -> Path:
        return self.path.parent


def load_case_spec(path: str | os.PathLike) -> CaseSpec:
    """Read a case file (module docstring); errors name the file and the key path.

    Parameters
    ----------
    path : str or os.PathLike
        The case TOML file: the vehicle tables and the flight tables.

    Returns
    -------
    CaseSpec
        The vehicle and its parsed flight tables (SI).

    Raises
    ------
    ConfigError
        A bad file, table or key, the message starting with the file's path.
    """
    path = Path(path)
    vehicle = load_vehicle(path)
    try:
        return case_spec(path, vehicle)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def unknown_table(key: str) -> str | None:
    """What is wrong with a top-level table ``[key]`` of a case file: None for a vehicle or
    case table, else the message naming the closest table and listing them all (the one
    check, `case_spec`'s and `validate`'s).

    Parameters
    ----------
    key : str
        The top-level table's name.

    Returns
    -------
    str or None
        The error message, or None for a known table.
    """
    tables = (*VEHICLE_TABLES, *CASE_TABLES)
    if key in tables:
        return None
    return (f"unknown table [{key}]{did_you_mean(key, tables)}; the tables are: "
            f"{', '.join(tables)}")


def case_spec(path: Path, vehicle: Vehicle) -> CaseSpec:
    """Parse the flight tables of a case file whose vehicle is already read.

    Parameters
    ----------
    path : pathlib.Path
        The case file: relative file names in its tables are taken from its directory.
    vehicle : geometry.Vehicle
        Its vehicle; the flight tables are its ``extra`` tables.

    Returns
    -------
    CaseSpec
        The vehicle and its parsed tables (defaults from `schema` where absent; a
        ``[weather]`` sounding replaces the wind profile).

    Raises
    ------
    ConfigError
        An unknown table, a bad key, or both ``[weather]`` and a ``[wind]`` profile (the
        message without the file's path: `load_case_spec` adds it).
    """
    extra = dict(vehicle.extra)
    for key in extra:
        problem = unknown_table(key)
        if problem:
            raise ConfigError(problem)
    base = path.parent
    motor = parse_motor(extra["motor"], vehicle, base) if "motor" in extra else None
    launch = parse_launch(extra.get("launch", {}))
    aero = parse_aero(extra.get("aero", {}), vehicle, base)
    wind = parse_wind(extra.get("wind", {}), base, launch)
    weather = parse_weather(extra["weather"], base) if "weather" in extra else None
    if "dispersion" in extra:  # checked here; drawn by montecarlo
        from ..dispersion import parse_dispersion

        parse_dispersion(extra["dispersion"])
    if weather is not None:
        if wind.profile.kind != "none":
            raise ConfigError("[weather] gives the wind; drop [wind]'s profile (its gusts and "
                              "turbulence may stay)")
        wind = replace(wind, profile=weather.wind_profile(launch.site_altitude))
    drop = parse_drop(extra.get("drop", {}))
    flight = parse_flight(extra.get("flight", {}))
    sensors = parse_sensors(extra.get("sensors", {}))
    actuators = parse_actuators(extra.get("actuators", {}))

    return CaseSpec(path=path, vehicle=vehicle, motor=motor, launch=launch, aero=aero,
                    wind=wind, drop=drop, flight=flight, sweep=parse_sweep(extra.get("sweep", {})),
                    sensors={sp.name: sp.signal for sp in sensors},
                    actuators={ap.name: ap.signal for ap in actuators},
                    sensor_specs=sensors, actuator_specs=actuators,
                    control=parse_control(extra["control"]) if "control" in extra else None,
                    recovery=parse_recovery(extra.get("recovery", [])), weather=weather)


def parse_weather(value, base: Path):
    """The ``[weather]`` table: ``file`` (an ERA5 pressure-level netCDF, a University of
    Wyoming sounding, or a sounding CSV), ``format`` (era5, wyoming or csv, default from the
    suffix: .nc or .nc4, .txt or .html, else csv), and for a reanalysis file the site's
    ``latitude`` and ``longitude`` [deg], the ``time`` (ISO 8601) and, for an ensemble file,
    the ``member`` (default 0).

    Parameters
    ----------
    value : object
        The parsed ``[weather]`` table.
    base : pathlib.Path
        The directory a relative ``file`` is taken from.

    Returns
    -------
    dynamics.weather.Sounding
        The sounding read from the file (at the site and time, for ERA5).

    Raises
    ------
    ConfigError
        A bad key, a missing file, a latitude outside [−90, 90]° or a longitude outside
        [−360, 360]°, or a time that is not ISO 8601.
    """
    from ..dynamics.weather import read_era5, read_sounding_csv, read_wyoming

    t = ConfigTable(value, "weather", WEATHER_KEYS)
    path = _resolve(base, t.string("file"), "weather.file")
    suffix = path.suffix.lower()
    fmt = t.string("format", default="era5" if suffix in (".nc", ".nc4") else
                   "wyoming" if suffix in (".txt", ".html") else "csv",
                   choices=("era5", "csv", "wyoming"))
    if fmt == "csv":
        return read_sounding_csv(path)
    if fmt == "wyoming":
        return read_wyoming(path)
    lat = _site_coordinate(t, "latitude")
    lon = _site_coordinate(t, "longitude")
    when = t.string("time")
    try:
        stamp = np.datetime64(when, "ns")
    except ValueError:
        raise ConfigError(f"weather.time: expected an ISO 8601 time such as "
                          f"'2020-02-22T13:00', got {when!r}") from None
    member = t.integer("member", 0, default=schema.default_value("weather", "member"))
    return read_era5(path, lat, lon, stamp, member=member)


def parse_loads(value) -> np.ndarray | None:
    """The ``[loads]`` table's ``stations`` [m]: a list of lengths or ``START:STOP:COUNT``
    (`units.parse_range`); None when not given.

    Parameters
    ----------
    value : object
        The parsed ``[loads]`` table.

    Returns
    -------
    ndarray or None
        (k,) the cut stations [m aft of the nose tip], as given (not sorted or checked
        against the body); None without ``stations``.

    Raises
    ------
    ConfigError
        An unknown key, or ``stations`` neither a non-empty list of lengths nor a range.
    """
    from ..units import parse_quantity, parse_range

    t = ConfigTable(value, "loads", ("stations",))
    if not t.has("stations"):
        return None
    v = t.d["stations"]
    if isinstance(v, str):
        return parse_range(v, "loads.stations", "length")
    if not isinstance(v, list) or not v:
        raise ConfigError(f"loads.stations: expected a list of stations or START:STOP:COUNT, "
                          f"got {v!r}")
    return np.array([parse_quantity(x, "length", f"loads.stations[{i}]")
                     for i, x in enumerate(v)])


def parse_recovery(value) -> tuple:
    """The ``[[recovery]]`` devices (`dynamics.recovery.RecoveryDevice`): each with its drag
    area as ``cd_s``, or ``cd`` and ``diameter`` (a canopy, π d²/4) or ``area``.

    Parameters
    ----------
    value : object
        The parsed ``[[recovery]]`` array of tables (one table is one device).

    Returns
    -------
    tuple of dynamics.recovery.RecoveryDevice
        The devices in the file's order (drag area C_D S [m²], trigger, delays [s], …).

    Raises
    ------
    ConfigError
        A bad key, not exactly one of ``cd_s``, ``diameter``, ``area``, or ``cd`` given with
        ``cd_s``, naming ``recovery[k]``.
    """
    from ..dynamics.recovery import TRIGGERS, RecoveryDevice

    if isinstance(value, dict):
        value = [value]
    t = ConfigTable({"recovery": value}, "recovery", ("recovery",))
    d = schema.defaults("recovery")
    out = []
    for k, r in enumerate(t.tables("recovery", RECOVERY_KEYS)):
        where = f"recovery[{k}]"
        given = [key for key in ("cd_s", "diameter", "area") if r.has(key)]
        if given == ["cd_s"]:
            if r.has("cd"):
                raise ConfigError(f"{where}: cd goes with diameter or area; cd_s is already the "
                                  "drag area C_D·S (give cd_s alone, or cd with diameter or "
                                  "area)")
            cd_s = r.quantity("cd_s", "area")
        elif given in (["diameter"], ["area"]):
            cd = r.number("cd", minimum=0.0, exclusive=True)
            size = r.quantity(given[0], "length" if given[0] == "diameter" else "area")
            cd_s = cd * (np.pi * size * size / 4.0 if given[0] == "diameter" else size)
        else:
            raise ConfigError(f"{where}: give its drag area as cd_s, or cd with diameter or "
                              f"area (got {', '.join(given) or 'none of them'})")
        try:
            out.append(RecoveryDevice(
                name=r.string("name", default=f"device{k + 1}"), cd_s=cd_s,
                kind=r.string("kind", default=d["kind"], choices=("parachute", "streamer")),
                trigger=r.string("trigger", default=d["trigger"],
                                 choices=tuple(x for x in TRIGGERS if x != "predicate")),
                noise=r.quantity("noise", "pressure", default=d["noise"]),
                seed=r.integer("seed", 0, default=d["seed"]),
                altitude=r.quantity("altitude", "length", default=d["altitude"]),
                after=r.string("after", default=d["after"]),
                delay=r.quantity("delay", "time", default=d["delay"]),
                lag=r.quantity("lag", "time", default=d["lag"]),
                inflation=r.quantity("inflation", "time", default=d["inflation"])))
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
    return tuple(out)


def parse_sweep(value) -> SweepDefaults:
    """The ``[sweep]`` table: ``flexrocket sweep``'s defaults for the case.

    Parameters
    ----------
    value : object
        The parsed ``[sweep]`` table.

    Returns
    -------
    SweepDefaults
        ``thickness`` and ``mach`` as range strings (a list joined with commas, units kept
        for `units.parse_range`), and the model, planar fin, executor and basis.

    Raises
    ------
    ConfigError
        An unknown key, a bad range or a choice not allowed.
    """
    t = ConfigTable(value, "sweep", SWEEP_KEYS)
    d = schema.defaults("sweep")

    def grid(key: str) -> str:
        if not t.has(key):
            return d[key]
        v = t.d[key]
        if isinstance(v, list) and v and all(isinstance(x, (int, float, str)) for x in v):
            return ",".join(str(x) for x in v)
        if isinstance(v, str) and v.strip():
            return v
        raise ConfigError(f"sweep.{key}: expected START:STOP:COUNT (e.g. \"0.5mm:6mm:40\") or "
                          f"a list of values, got {v!r}")

    return SweepDefaults(thickness=grid("thickness"), mach=grid("mach"),
                         model=t.string("model", default=d["model"],
                                        choices=("both", "detailed", "planar")),
                         planar_fin=t.string("planar_fin", default=d["planar_fin"],
                                             choices=PLANAR_FINS),
                         executor=t.string("executor", default=d["executor"]),
                         basis=t.string("basis", default=d["basis"], choices=("union", "fresh")))


# the site's coordinates [deg]: a longitude east or west, on a −180–180° or a 0–360° grid
_SITE_RANGES = {"latitude": (-90.0, 90.0), "longitude": (-360.0, 360.0)}


def _site_coordinate(t: ConfigTable, key: str, default=REQUIRED):
    """The site's ``latitude`` or ``longitude`` [deg] of table ``t``, checked against
    `_SITE_RANGES`.

    Parameters
    ----------
    t : ConfigTable
        The table (``[launch]`` or ``[weather]``).
    key : str
        ``"latitude"`` or ``"longitude"``.
    default : object
        Returned as is when the key is absent; `REQUIRED` makes a missing key an error.

    Returns
    -------
    float or object
        The coordinate [deg], or ``default``.

    Raises
    ------
    ConfigError
        A value that is not a number or outside its range, naming the key and the range.
    """
    x = t.number(key, default)
    low, high = _SITE_RANGES[key]
    if t.has(key) and not low <= x <= high:
        raise ConfigError(f"{t.path}.{key}: expected a {key} in [{low:g}, {high:g}] deg, got "
                          f"{show(t.d[key])}")
    return x


def _resolve(base: Path, value: str, where: str) -> Path:
    p = Path(value)
    p = p if p.is_absolute() else base / p
    if not p.exists():
        raise ConfigError(f"{where}: no such file {str(p)!r}")
    return p


def cylinder_inertia(mass: float, radius: float, length: float, *, shell: bool = False
                     ) -> tuple[float, float, float]:
    """(Ixx, Iyy, Izz) of a solid (or thin-walled) cylinder along x about its own CG.

    Parameters
    ----------
    mass : float
        Its mass [kg].
    radius : float
        Its (outer, or the shell's) radius [m].
    length : float
        Its length along x [m].
    shell : bool
        A thin-walled tube (I_xx = m r²) rather than a solid cylinder (I_xx = m r²/2).

    Returns
    -------
    tuple of float
        (Ixx, Iyy, Izz) [kg·m²], Iyy = Izz.
    """
    if shell:
        ixx = mass * radius**2
        iyy = mass * (radius**2 / 2 + length**2 / 12)
    else:
        ixx = mass * radius**2 / 2
        iyy = mass * (3 * radius**2 + length**2) / 12
    return (ixx, iyy, iyy)


def parse_motor(value, vehicle: Vehicle, base: Path) -> MotorSpec:
    """The ``[motor]`` table: the thrust curve (``file`` or ``thrust``), the nozzle station
    ``position`` (default the vehicle's aft end), and the case and propellant either from two
    named vehicle point masses (``point_masses``) or as cylinders (the case a thin tube, the
    propellant solid) centred half the motor's length ahead of the nozzle.

    Parameters
    ----------
    value : object
        The parsed ``[motor]`` table.
    vehicle : geometry.Vehicle
        The vehicle: its length and point masses.
    base : pathlib.Path
        The directory a relative motor file is taken from.

    Returns
    -------
    MotorSpec
        The curve, stations [m], masses [kg], inertias [kg·m²], misalignment [rad], offset
        [m] and jet damping, with notes on what was assumed.

    Raises
    ------
    ConfigError
        A bad key, a quantity the motor file lacks, a propellant heavier than the loaded
        motor, or a nozzle outside the vehicle (beyond the overhang of one motor length).
    """
    t = ConfigTable(value, "motor", MOTOR_KEYS)
    if t.has("file") and t.has("thrust"):
        raise ConfigError("motor: give 'file' or 'thrust', not both")
    key = "file" if t.has("file") else "thrust"
    src = t.string(key)
    curve = read_thrust_curve(_resolve(base, src, f"motor.{key}"))
    position = t.quantity("position", "length", default=vehicle.length)
    d = schema.defaults("motor")
    names = t.strings("point_masses", default=d["point_masses"])
    notes = []
    if names:
        if len(names) != 2:
            raise ConfigError("motor.point_masses: expected the names of two vehicle point "
                              f"masses [case, propellant], got {show(list(names))}")
        by_name = {pm.name: pm for pm in vehicle.point_masses}
        for nm in names:
            if nm not in by_name:
                raise ConfigError(f"motor.point_masses: the vehicle has no point mass {nm!r} "
                                  f"(it has {', '.join(sorted(by_name)) or 'none'})")
        case, prop = by_name[names[0]], by_name[names[1]]
        for k in ("propellant_mass", "loaded_mass", "propellant_station"):
            if t.has(k):
                raise ConfigError(f"motor.{k}: the point mass {names[1]!r} already gives it "
                                  "(drop one of the two)")
        if np.isfinite(curve.propellant_mass) and abs(curve.propellant_mass - prop.mass) > \
                1e-3 * prop.mass:
            notes.append(f"the motor file's propellant mass {curve.propellant_mass:g} kg is "
                         f"replaced by the point mass {prop.name!r}'s {prop.mass:g} kg")
        spec = dict(propellant_mass=prop.mass, propellant_station=prop.station,
                    propellant_inertia=tuple(prop.inertia), case_mass=case.mass,
                    case_station=case.station, case_inertia=tuple(case.inertia))
    else:
        m_p = t.quantity("propellant_mass", "mass", default=curve.propellant_mass)
        m_l = t.quantity("loaded_mass", "mass", default=curve.loaded_mass)
        length = t.quantity("length", "length", default=curve.length)
        dia = t.quantity("diameter", "length", default=curve.diameter)
        for k, v in (("propellant_mass", m_p), ("loaded_mass", m_l), ("length", length),
                     ("diameter", dia)):
            if not (np.isfinite(v) and v > 0):
                raise ConfigError(f"motor.{k}: the motor file does not give it; give it here")
        if m_p > m_l:
            raise ConfigError(f"motor: propellant mass {m_p:g} kg exceeds the loaded mass "
                              f"{m_l:g} kg")
        centre = position - 0.5 * length
        station = t.quantity("propellant_station", "length", default=centre)
        r = 0.5 * dia
        spec = dict(propellant_mass=m_p, propellant_station=station,
                    propellant_inertia=cylinder_inertia(m_p, r, length), case_mass=m_l - m_p,
                    case_station=centre,
                    case_inertia=cylinder_inertia(m_l - m_p, r, length, shell=True))
        notes.append(f"the motor adds its case ({m_l - m_p:g} kg, a thin cylinder) and its "
                     f"propellant ({m_p:g} kg, a solid cylinder) centred at {centre:g} m")
    motor_length = t.quantity("length", "length", default=curve.length)
    overhang = motor_length if np.isfinite(motor_length) and motor_length > 0 else 0.0
    if not 0 < position <= vehicle.length + overhang + 1e-9:
        raise ConfigError(f"motor.position: the nozzle station {position:g} m is outside the "
                          f"vehicle (0 to {vehicle.length:g} m, and a motor may overhang the "
                          f"airframe by at most its length, {overhang:g} m)")
    mis = t.quantities("misalignment", "angle", 2, default=d["misalignment"])
    off = t.quantities("offset", "length", 2, default=d["offset"])
    return MotorSpec(curve=curve, position=position, point_masses=tuple(names),
                     misalignment=tuple(mis), offset=tuple(off),
                     jet_damping=t.boolean("jet_damping", default=d["jet_damping"]),
                     notes=tuple(notes),
                     **spec)


def parse_launch(value) -> Launch:
    """The ``[launch]`` table.

    Parameters
    ----------
    value : object
        The parsed ``[launch]`` table.

    Returns
    -------
    dynamics.scenarios.Launch
        Rail length [m], guide stations (sorted, forward first) [m] or None, elevation and
        azimuth [rad], site altitude [m], latitude and longitude [deg].

    Raises
    ------
    ConfigError
        A bad key or value.
    """
    t = ConfigTable(value, "launch", LAUNCH_KEYS)
    guides = t.quantities("guides", "length", 2, default=None)
    if guides is not None:
        guides = tuple(sorted(guides))
    d = schema.defaults("launch")
    return Launch(rail_length=t.quantity("rail_length", "length", default=d["rail_length"]),
                  guides=guides,
                  elevation=t.quantity("elevation", "angle", default=d["elevation"]),
                  azimuth=t.quantity("azimuth", "angle", default=d["azimuth"]),
                  site_altitude=t.quantity("site_altitude", "length",
                                           default=d["site_altitude"]),
                  latitude=_site_coordinate(t, "latitude", d["latitude"]),
                  longitude=_site_coordinate(t, "longitude", d["longitude"]))


def parse_aero(value, vehicle: Vehicle, base: Path) -> AeroSpec:
    """The ``[aero]`` table, with its ``drag`` CSV table and ``[[aero.protuberance]]``.

    Parameters
    ----------
    value : object
        The parsed ``[aero]`` table.
    vehicle : geometry.Vehicle
        The vehicle: the drag table's reference area and length.
    base : pathlib.Path
        The directory a relative ``drag`` file is taken from.

    Returns
    -------
    AeroSpec
        The source, the drag table (C_A over Mach) or None, the Mach limit, key nodes, fin
        options, roughness [m] or None and the protuberances.

    Raises
    ------
    ConfigError
        A bad key, a drag file without C_A or with C_A over α, a roughness outside
        [0, 10 mm), or a bad protuberance.
    """
    from ..aero.csv_table import read_csv_table

    t = ConfigTable(value, "aero", AERO_KEYS)
    drag = None
    if t.has("drag"):
        p = _resolve(base, t.string("drag"), "aero.drag")
        drag = read_csv_table(p, name="drag", reference_area=vehicle.reference_area,
                              reference_length=vehicle.reference_diameter)
        if not drag.has("ca"):
            raise ConfigError(f"aero.drag: {p} has no C_A column (ca_power_off)")
        if drag.coefficients["ca"].ndim != 1:
            raise ConfigError(f"aero.drag: {p} must give C_A over Mach only (α = 0)")
    keys = t.table("key_nodes") or {}
    d = schema.defaults("aero")
    return AeroSpec(source=t.string("source", default=d["source"]), drag=drag,
                    mach_max=t.number("mach_max", default=d["mach_max"], minimum=0.1),
                    out_of_range=t.string("out_of_range", default=d["out_of_range"],
                                          choices=("error", "clamp")),
                    key_nodes=dict(keys), fin_roots=t.boolean("fin_roots",
                                                              default=d["fin_roots"]),
                    fin_profile=t.string("fin_profile", default=d["fin_profile"],
                                         choices=FIN_PROFILES),
                    roughness=_roughness(t), protuberances=_protuberances(t))


def _protuberances(t: ConfigTable) -> tuple:
    from ..aero.protuberance import KINDS, Protuberance

    d = schema.defaults("aero.protuberance")
    out = []
    for k, p in enumerate(t.tables("protuberance", PROTUBERANCE_KEYS)):
        try:
            out.append(Protuberance(
                kind=p.string("kind", choices=KINDS), station=p.quantity("station", "length"),
                outer_diameter=p.quantity("outer_diameter", "length"),
                inner_diameter=p.quantity("inner_diameter", "length",
                                          default=d["inner_diameter"]),
                length=p.quantity("length", "length", default=d["length"]),
                height=p.quantity("height", "length", default=d["height"]),
                inner_height=p.quantity("inner_height", "length", default=d["inner_height"]),
                count=p.integer("count", 1, default=d["count"])))
        except ConfigError as exc:
            raise ConfigError(f"aero.protuberance[{k}]: {exc}") from None
    return tuple(out)


def _roughness(t: ConfigTable) -> float | None:
    r = t.quantity("roughness", "length", default=None)
    if r is not None and not (0.0 <= r < 0.01):
        raise ConfigError(f"aero.roughness: expected a surface roughness in [0, 10 mm), got "
                          f"{r:g} m")
    return r


def _direction_vector(t: ConfigTable, default_from: float) -> tuple[float, float, float]:
    if t.has("vector"):
        if t.has("direction"):
            raise ConfigError(f"{t.path}: give 'direction' or 'vector', not both")
        vec = t.quantities("vector", "dimensionless", 3)
        if not np.linalg.norm(vec) > 0:
            raise ConfigError(f"{t.path}.vector: must not be zero")
        return tuple(vec)
    d = t.quantity("direction", "angle", default=default_from)
    return tuple(from_direction(1.0, d))


def parse_gust(value, path: str) -> Gust:
    """A gust table (``[[wind.gust]]``, ``[drop.gust]``).

    Parameters
    ----------
    value : object
        The parsed table.
    path : str
        Its path in error messages (``wind.gust[0]``).

    Returns
    -------
    dynamics.wind.Gust
        Peak speed [m/s], length [m], start time [s], direction (a unit vector in I: the
        ``vector`` given, or the one blowing from ``direction``).

    Raises
    ------
    ConfigError
        A bad or missing key, or both ``direction`` and ``vector``.
    """
    t = ConfigTable(value, path, GUST_KEYS)
    return Gust(amplitude=t.quantity("speed", "velocity"), length=t.quantity("length", "length"),
                start_time=t.quantity("time", "time"),
                direction=_direction_vector(t, schema.default_value("wind.gust", "direction")))


def _wind_table(path: Path):
    text = path.read_text(encoding="utf-8-sig", errors="replace")
    rows = []
    for lineno, row in enumerate(csv.reader(io.StringIO(text)), start=1):
        cells = [c.strip() for c in row]
        if not cells or not any(cells) or cells[0].startswith("#"):
            continue
        try:
            vals = [float(c) for c in cells[:3]]
        except ValueError:
            if not rows:
                continue  # header
            raise ConfigError(f"{path}, line {lineno}: expected height [m], speed [m/s], "
                              f"direction [deg], got {','.join(row)!r}") from None
        if len(vals) != 3:
            raise ConfigError(f"{path}, line {lineno}: expected three columns")
        rows.append(vals)
    if not rows:
        raise ConfigError(f"{path}: no wind rows")
    a = np.array(rows)
    if np.any(np.diff(a[:, 0]) <= 0):
        raise ConfigError(f"{path}: heights must increase strictly")
    return a[:, 0], a[:, 1], np.radians(a[:, 2])


def parse_wind(value, base: Path, launch: Launch) -> WindModel:
    """The ``[wind]`` table: the profile (none, constant, power-law or a CSV table), the
    ``[[wind.gust]]`` gusts and the ``[wind.turbulence]``.

    Parameters
    ----------
    value : object
        The parsed ``[wind]`` table.
    base : pathlib.Path
        The directory a relative ``table`` file is taken from.
    launch : dynamics.scenarios.Launch
        The launch: the turbulence's axis is the rail's direction.

    Returns
    -------
    dynamics.wind.WindModel
        The profile, the gusts and the Dryden turbulence (or None).

    Raises
    ------
    ConfigError
        A bad key, a bad wind table file, or turbulence intensities or scales not one or
        three values.
    """
    t = ConfigTable(value, "wind", WIND_KEYS)
    kind = t.string("profile", default="constant" if t.has("speed") else "none",
                    choices=("none", "constant", "power-law", "table"))
    d = schema.defaults("wind")
    prof = WindProfile()
    if kind in ("constant", "power-law"):
        prof = WindProfile(kind, speed=t.quantity("speed", "velocity"),
                           direction=t.quantity("direction", "angle", default=d["direction"]),
                           reference_height=t.quantity("reference_height", "length",
                                                       default=d["reference_height"]),
                           exponent=t.number("exponent", default=d["exponent"], minimum=0.0,
                                             exclusive=True))
    elif kind == "table":
        h, sp, frm = _wind_table(_resolve(base, t.string("table"), "wind.table"))
        prof = WindProfile("table", heights=h, speeds=sp, directions=frm)
    gusts = []
    raw = value.get("gust", []) if isinstance(value, dict) else []
    items = [raw] if isinstance(raw, dict) else raw
    if not isinstance(items, list):
        raise ConfigError("wind.gust: expected a table or an array of tables")
    for i, g in enumerate(items):
        gusts.append(parse_gust(g, f"wind.gust[{i}]"))
    turb = None
    tt = t.table("turbulence")
    if tt is not None:
        tb = ConfigTable(tt, "wind.turbulence", TURBULENCE_KEYS)
        sig = tb.quantities("intensity", "velocity")
        dt = schema.defaults("wind.turbulence")
        sc = tb.quantities("scale", "length", default=(dt["scale"],))
        if len(sig) not in (1, 3) or len(sc) not in (1, 3):
            raise ConfigError("wind.turbulence: intensity and scale take one value or three "
                              "(u, v, w)")
        turb = DrydenTurbulence(intensity=tuple(np.broadcast_to(sig, 3)),
                                scale=tuple(np.broadcast_to(sc, 3)),
                                axis=tuple(launch.direction()),
                                seed=tb.integer("seed", 0, default=dt["seed"]),
                                step=tb.quantity("step", "length", default=dt["step"]),
                                max_path=tb.quantity("max_path", "length",
                                                     default=dt["max_path"]))
    return WindModel(profile=prof, gusts=tuple(gusts), turbulence=turb)


def parse_drop(value) -> DropSpec:
    """The ``[drop]`` table.

    Parameters
    ----------
    value : object
        The parsed ``[drop]`` table.

    Returns
    -------
    DropSpec
        Release altitude [m], pitch and heading [rad], duration [s] (None: until settled)
        and the gust (or None).

    Raises
    ------
    ConfigError
        A bad key, or an altitude or duration not > 0.
    """
    t = ConfigTable(value, "drop", DROP_KEYS)
    gust = parse_gust(t.table("gust"), "drop.gust") if t.table("gust") is not None else None
    d = schema.defaults("drop")
    spec = DropSpec(altitude=t.quantity("altitude", "length", default=d["altitude"]),
                    pitch=t.quantity("pitch", "angle", default=d["pitch"]),
                    heading=t.quantity("heading", "angle", default=d["heading"]),
                    duration=t.quantity("duration", "time", default=None), gust=gust)
    if not spec.altitude > 0 or not (spec.duration is None or spec.duration > 0):
        raise ConfigError("drop: altitude and duration must be > 0")
    return spec


def parse_flight(value) -> FlightSpec:
    """The ``[flight]`` table: the simulator's settings.

    Parameters
    ----------
    value : object
        The parsed ``[flight]`` table.

    Returns
    -------
    FlightSpec
        ``rtol``, ``max_step`` [s], ``output_rate`` [Hz], ``max_time`` [s], ``to_ground``,
        the reduction ``shapes`` (default `DEFAULT_SHAPES`), modal ``damping`` and
        ``compiled_loop`` (`dynamics.simulator.SolverOptions`).

    Raises
    ------
    ConfigError
        A bad key, ``rtol`` outside (1e-14, 0.1), or a step, rate or time not > 0.
    """
    t = ConfigTable(value, "flight", FLIGHT_KEYS)
    d = schema.defaults("flight")
    spec = FlightSpec(rtol=t.number("rtol", default=d["rtol"], minimum=0.0, exclusive=True),
                      max_step=t.quantity("max_step", "time", default=d["max_step"]),
                      output_rate=t.quantity("output_rate", "frequency",
                                             default=d["output_rate"]),
                      max_time=t.quantity("max_time", "time", default=d["max_time"]),
                      to_ground=t.boolean("to_ground", default=d["to_ground"]),
                      shapes=t.string("shapes", default=DEFAULT_SHAPES),
                      damping=t.number("damping", default=d["damping"], minimum=0.0),
                      compiled_loop=t.boolean("compiled_loop", default=d["compiled_loop"]))
    if not (1e-14 < spec.rtol < 1e-1):
        raise ConfigError(f"flight.rtol: expected a tolerance between 1e-14 and 0.1, got "
                          f"{spec.rtol:g}")
    for k in ("max_step", "output_rate", "max_time"):
        if not getattr(spec, k) > 0:
            raise ConfigError(f"flight.{k}: must be > 0")
    return spec


__all__ = ["AERO_KEYS", "DEFAULT_SHAPES", "AeroSpec", "CASE_TABLES", "CaseSpec", "DROP_KEYS",
           "DropSpec",
           "FLIGHT_KEYS", "FlightSpec", "GUST_KEYS", "LAUNCH_KEYS", "MOTOR_KEYS", "MotorSpec",
           "PROTUBERANCE_KEYS", "RECOVERY_KEYS", "SWEEP_KEYS", "SweepDefaults", "TURBULENCE_KEYS",
           "WEATHER_KEYS", "WIND_KEYS", "case_spec", "cylinder_inertia", "load_case_spec",
           "parse_aero", "parse_drop", "parse_flight", "parse_gust", "parse_launch", "parse_loads",
           "parse_motor", "parse_recovery", "parse_sweep",
           "parse_weather", "parse_wind", "unknown_table"]
