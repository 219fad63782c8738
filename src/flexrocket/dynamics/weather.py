"""Real weather: the atmosphere and the wind of a day, from a reanalysis file or a sounding.

A `Sounding` is the column above the launch site: geometric height [m above sea level],
pressure [Pa], temperature [K], and the wind's east and north components [m/s]. It gives

- the **atmosphere** the flight reads (`Sounding.atmosphere_table`): between the levels the
  temperature is linear in height and the pressure log-linear (hydrostatic across a layer of
  linear temperature to second order), ρ = p/(R T) and a = √(γ R T) with dry air's R and γ;
  below the lowest and above the highest level, the 1976 standard atmosphere scaled to meet
  the sounding there (continuous in ρ and a);
- the **wind** (`Sounding.wind_profile`): the case's wind table over height above the site,
  linear between the levels, held beyond them.

Readers:

- `read_era5`: ECMWF ERA5 (or any CF) pressure-level netCDF with geopotential ``z``
  [m²/s²], temperature ``t`` [K] and wind ``u``, ``v`` [m/s] over (time, level [hPa],
  latitude, longitude), read with xarray — or a NOAA GFS/GEFS one in NOMADS' names
  (``hgtprs`` geopotential height [gpm], ``tmpprs``, ``ugrdprs``, ``vgrdprs`` over ``lev``,
  ``lat``, ``lon`` from 0 to 360°, the ensemble over ``ens``); the column at the site's
  latitude and longitude (bilinear between the four grid points around it, as RocketPy reads
  such files) and the
  file's nearest time. Geopotential height H = z/g₀ becomes geometric h = R H/(R − H)
  (R = 6 356 766 m, the 1976 atmosphere's). An ensemble file (ERA5's ``number`` dimension,
  or ``member``/``realization``) gives one column per member: the `Sounding` of the chosen
  ``member`` (default 0) holds them all in ``ensemble`` (a dispersion input,
  `montecarlo`).
- `read_sounding_csv`: a plain table of height [m above sea level], pressure [Pa],
  temperature [K], wind speed [m/s] and direction [deg, where it blows from].
- `read_wyoming`: a radiosonde sounding as the University of Wyoming lists it ("Text: List":
  fixed columns of 7 characters, PRES [hPa], HGHT [m], TEMP [°C], …, DRCT [deg], SKNT
  [knot], …); levels without temperature or wind (below ground, or not reported) are left
  out. Its heights are geopotential metres, taken as geometric (1.4 m apart at 3 km).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .environment import Z_MAX, Z_MIN, AtmosphereTable, standard_atmosphere_table
from .tables import UniformTable
from .wind import WindProfile, from_direction

R_AIR = 287.05287  # J/(kg K), dry air (the 1976 atmosphere's)
GAMMA = 1.4
G0 = 9.80665
R_GEOPOTENTIAL = 6_356_766.0  # m, the 1976 atmosphere's Earth radius for geopotential height


@dataclass(frozen=True)
class Sounding:
    """The column above the site (module docstring); arrays over strictly increasing
    ``height`` [m above sea level]."""

    height: np.ndarray
    pressure: np.ndarray
    temperature: np.ndarray
    wind_east: np.ndarray
    wind_north: np.ndarray
    source: str = ""
    ensemble: tuple = ()  # every member's Sounding, when read from an ensemble file

    def __post_init__(self) -> None:
        h = np.asarray(self.height, dtype=float)
        where = self.source or "sounding"
        if h.size < 2 or np.any(np.diff(h) <= 0):
            raise ConfigError(f"{where}: needs two or more levels of strictly increasing height")
        for name in ("pressure", "temperature"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != h.shape or not np.all(np.isfinite(v) & (v > 0)):
                raise ConfigError(f"{where}: {name} must be positive at every level")

    def conditions(self, z) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(pressure [Pa], temperature [K], density [kg/m³]) at heights ``z`` [m above sea
        level] within the levels.

        Parameters
        ----------
        z : float or array_like
            Height [m above sea level]; beyond the levels the end values are held.

        Returns
        -------
        pressure : ndarray
            p [Pa], log-linear between the levels, shape of ``z``.
        temperature : ndarray
            T [K], linear between the levels.
        density : ndarray
            ρ = p/(R T) [kg/m³], dry air.
        """
        z = np.asarray(z, dtype=float)
        t = np.interp(z, self.height, self.temperature)
        p = np.exp(np.interp(z, self.height, np.log(self.pressure)))
        return p, t, p / (R_AIR * t)

    def atmosphere_table(self) -> AtmosphereTable:
        """The flight's atmosphere table (module docstring).

        Returns
        -------
        environment.AtmosphereTable
            ln ρ and a every 10 m over the standard table's range: the sounding within its
            levels, the scaled 1976 atmosphere below and above them.
        """
        std = standard_atmosphere_table()
        lo, hi = float(self.height[0]), float(self.height[-1])
        _, t_lo, r_lo = self.conditions(lo)
        _, t_hi, r_hi = self.conditions(hi)
        k_rho = (float(r_lo) / float(std.density(lo)), float(r_hi) / float(std.density(hi)))
        k_a = (float(np.sqrt(GAMMA * R_AIR * t_lo)) / float(std.speed_of_sound(lo)),
               float(np.sqrt(GAMMA * R_AIR * t_hi)) / float(std.speed_of_sound(hi)))

        def fn(z):
            z = np.asarray(z, dtype=float)
            _, t, rho = self.conditions(np.clip(z, lo, hi))
            a = np.sqrt(GAMMA * R_AIR * t)
            below, above = z < lo, z > hi
            rho = np.where(below, std.density(z) * k_rho[0], rho)
            rho = np.where(above, std.density(z) * k_rho[1], rho)
            a = np.where(below, std.speed_of_sound(z) * k_a[0], a)
            a = np.where(above, std.speed_of_sound(z) * k_a[1], a)
            return np.column_stack([np.log(rho), a])

        return AtmosphereTable(UniformTable.from_function(fn, Z_MIN, Z_MAX, 10.0))

    def wind_profile(self, site_altitude: float) -> WindProfile:
        """The wind over height above the site (module docstring).

        Parameters
        ----------
        site_altitude : float
            The site's altitude [m above sea level].

        Returns
        -------
        wind.WindProfile
            A ``table`` profile: speed [m/s] and direction it blows from [rad, clockwise
            from north] at each level's height above the site [m].
        """
        east, north = np.asarray(self.wind_east, float), np.asarray(self.wind_north, float)
        speed = np.hypot(east, north)
        direction = np.arctan2(-east, -north) % (2 * np.pi)  # where it blows from
        return WindProfile("table", heights=np.asarray(self.height, float) - site_altitude,
                           speeds=speed, directions=direction)


def geometric_height(geopotential: np.ndarray) -> np.ndarray:
    """Geometric height [m] of a geopotential [m²/s²] (module docstring).

    Parameters
    ----------
    geopotential : array_like
        Geopotential Φ [m²/s²].

    Returns
    -------
    ndarray
        h = R H/(R − H) with H = Φ/g₀ [m], shape of ``geopotential``.
    """
    h_geo = np.asarray(geopotential, dtype=float) / G0
    return R_GEOPOTENTIAL * h_geo / (R_GEOPOTENTIAL - h_geo)


ENSEMBLE_DIMS = ("number", "member", "realization")


def read_era5(path: str | Path, latitude: float, longitude: float, time,
              member: int | None = None) -> Sounding:
    """The column of an ERA5 pressure-level file at the site and the nearest time (module
    docstring); ``time`` a numpy datetime64, a datetime, or an ISO string; ``member`` the
    ensemble member of an ensemble file (default 0).

    Parameters
    ----------
    path : str or Path
        The netCDF file (ERA5/CF or NOAA GFS/GEFS pressure levels).
    latitude, longitude : float
        The site [deg]; a negative longitude is mapped onto a 0–360° grid.
    time : numpy.datetime64, datetime or str
        The wanted time (required: there is no default); the file's nearest is taken.
    member : int, optional
        Ensemble member; None: 0. Only 0 or None for a file without an ensemble.

    Returns
    -------
    Sounding
        The column (levels sorted by height), its ``source`` naming file, site and time;
        ``ensemble`` every member's column for an ensemble file.

    Raises
    ------
    ConfigError
        For a ``time`` that is None, NaT or not a time, an unreadable file, missing
        variables or dimensions, a site outside the grid, or a member out of range.
    """
    try:
        import xarray as xr
    except ImportError as exc:  # pragma: no cover - xarray is a core dependency
        raise ConfigError("reading a reanalysis file needs xarray") from exc
    path = Path(path)
    want = _era5_time(time, path)
    try:
        ds = xr.open_dataset(path)
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{path}: not a readable netCDF file ({exc})") from None
    with ds:
        ds = _as_era5_names(ds)
        if float(ds["longitude"].min()) >= 0.0 and longitude < 0.0:
            longitude = longitude + 360.0  # a 0–360° grid (GFS)
        for var in ("z", "t", "u", "v"):
            if var not in ds:
                raise ConfigError(f"{path}: no {var!r} variable (an ERA5 pressure-level file "
                                  "holds z, t, u, v)")
        level = "level" if "level" in ds.dims else "pressure_level"
        if level not in ds.dims:
            raise ConfigError(f"{path}: no pressure-level dimension ('level')")
        lat, lon = ds["latitude"].values, ds["longitude"].values
        if not (lat.min() <= latitude <= lat.max() and lon.min() <= longitude <= lon.max()):
            raise ConfigError(f"{path}: the site ({latitude:g}°, {longitude:g}°) is outside "
                              f"the file's grid ({lat.min():g}–{lat.max():g}°, "
                              f"{lon.min():g}–{lon.max():g}°)")
        # the time axis: 'time', or 'valid_time' in the files the Copernicus data store has
        # written since its 2024 upgrade (with 'pressure_level' for 'level')
        tname = "time" if "time" in ds.dims else "valid_time"
        if tname not in ds.dims:
            raise ConfigError(f"{path}: no time dimension ('time' or 'valid_time')")
        times = ds[tname].values
        k = int(np.argmin(np.abs(times - want)))
        col = ds.isel({tname: k}).interp(latitude=latitude, longitude=longitude)
        where = (f"{path.name} at {latitude:g}°, {longitude:g}°, "
                 f"{np.datetime_as_string(times[k], unit='m')}")
        ens = next((d for d in ENSEMBLE_DIMS if d in col.dims), None)
        if ens is None:
            if member not in (None, 0):
                raise ConfigError(f"{path}: weather.member = {member}, but the file has no "
                                  f"ensemble dimension ({', '.join(ENSEMBLE_DIMS)})")
            return _era5_column(col, level, where)
        n = col.sizes[ens]
        member = 0 if member is None else member
        if not 0 <= member < n:
            raise ConfigError(f"{path}: weather.member = {member}, but the file has {n} "
                              f"members (0 to {n - 1})")
        members = tuple(_era5_column(col.isel({ens: j}), level, f"{where}, member {j}")
                        for j in range(n))
        chosen = members[member]
        return Sounding(chosen.height, chosen.pressure, chosen.temperature, chosen.wind_east,
                        chosen.wind_north, source=chosen.source, ensemble=members)


def _era5_time(time, path: Path) -> np.datetime64:
    """``time`` as a numpy datetime64 [ns]: None, NaT (which would silently pick the file's
    first time) and anything not a time are errors naming the file."""
    try:
        want = None if time is None else np.datetime64(time, "ns")
    except (TypeError, ValueError):
        want = None
    if want is None or np.isnat(want):
        raise ConfigError(f"{path}: time: expected a time (a numpy datetime64, a datetime or "
                          f"an ISO 8601 string such as '2020-02-22T13:00'), got {time!r}")
    return want


GFS_NAMES = {"hgtprs": "z", "tmpprs": "t", "ugrdprs": "u", "vgrdprs": "v", "lev": "level",
             "lat": "latitude", "lon": "longitude"}  # NOAA GFS/GEFS pressure-level files


def _as_era5_names(ds):
    """``ds`` in ERA5's names: a NOAA GFS or GEFS pressure-level file (NOMADS' ``hgtprs``,
    ``tmpprs``, ``ugrdprs``, ``vgrdprs`` over ``lev`` [hPa], ``lat``, ``lon``; the ensemble
    over ``ens``) renamed, its geopotential height [gpm] made geopotential (× g₀)."""
    if "hgtprs" not in ds:
        return ds
    names = {k: v for k, v in GFS_NAMES.items() if k in ds.variables}
    if "ens" in ds.dims:
        names["ens"] = "member"
    out = ds.rename(names)
    return out.assign(z=out["z"] * G0)


def _era5_column(col, level: str, where: str) -> Sounding:
    pressure = col[level].values.astype(float) * 100.0  # hPa → Pa
    height = geometric_height(col["z"].values)
    order = np.argsort(height)
    return Sounding(height[order], pressure[order], col["t"].values[order].astype(float),
                    col["u"].values[order].astype(float), col["v"].values[order].astype(float),
                    source=where)


def read_sounding_csv(path: str | Path) -> Sounding:
    """A sounding table (module docstring): columns height [m ASL], pressure [Pa],
    temperature [K], wind speed [m/s], wind direction [deg, from]; a header line allowed;
    every fault names the file and line.

    Parameters
    ----------
    path : str or Path
        The table: comma- (or semicolon-) separated, ``#`` comments allowed.

    Returns
    -------
    Sounding
        The levels in the file's order (heights must increase).

    Raises
    ------
    ConfigError
        For an unreadable file, a bad row, or fewer than two levels.
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror or exc})") from None
    rows = []
    for n, line in enumerate(lines, start=1):
        cells = [c.strip() for c in line.replace(";", ",").split(",") if c.strip()]
        if not cells or cells[0].startswith("#"):
            continue
        try:
            vals = [float(c) for c in cells[:5]]
        except ValueError:
            if not rows:
                continue  # a header
            raise ConfigError(f"{path}, line {n}: expected five numbers (height, pressure, "
                              f"temperature, wind speed, direction), got {line!r}") from None
        if len(vals) != 5:
            raise ConfigError(f"{path}, line {n}: expected five columns, got {len(vals)}")
        rows.append(vals)
    if len(rows) < 2:
        raise ConfigError(f"{path}: needs two or more levels")
    a = np.asarray(rows)
    w = from_direction(a[:, 3], np.radians(a[:, 4]))
    return Sounding(a[:, 0], a[:, 1], a[:, 2], w[:, 0], w[:, 1], source=path.name)


KNOT = 0.514444  # m/s
WYOMING_COLUMNS = ("PRES", "HGHT", "TEMP", "DWPT", "RELH", "MIXR", "DRCT", "SKNT", "THTA",
                   "THTE", "THTV")


def read_wyoming(path: str | Path) -> Sounding:
    """A University of Wyoming "Text: List" sounding (module docstring); the file may hold
    the page's HTML around the table (its first table is read).

    Parameters
    ----------
    path : str or Path
        The saved listing.

    Returns
    -------
    Sounding
        The complete levels sorted by height: pressure [Pa], temperature [K], wind from
        DRCT and SKNT as east/north components [m/s].

    Raises
    ------
    ConfigError
        For an unreadable file, no header, a bad row, or fewer than two complete levels.
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror or exc})") from None
    head = next((i for i, ln in enumerate(lines) if ln.split()[:3] == ["PRES", "HGHT", "TEMP"]),
                None)
    if head is None:
        raise ConfigError(f"{path}: no 'PRES HGHT TEMP …' header (a University of Wyoming "
                          "'Text: List' sounding)")
    rows = []
    for n, line in enumerate(lines[head + 3:], start=head + 4):
        if line.startswith("-") or not line.strip():
            if rows:
                break
            continue
        if line.lstrip().startswith("<") or line[:1].isalpha():
            break
        cells = [line[7 * i:7 * (i + 1)].strip() for i in range(len(WYOMING_COLUMNS))]
        try:
            vals = [float(c) if c else np.nan for c in cells]
        except ValueError:
            raise ConfigError(f"{path}, line {n}: not a row of the sounding: {line!r}") from None
        p, h, t, d, s = vals[0], vals[1], vals[2], vals[6], vals[7]
        if np.isfinite([p, h, t, d, s]).all():
            rows.append((h, p * 100.0, t + 273.15, s * KNOT, np.radians(d)))
    if len(rows) < 2:
        raise ConfigError(f"{path}: fewer than two complete levels in the sounding")
    a = np.asarray(rows)
    a = a[np.argsort(a[:, 0])]
    w = from_direction(a[:, 3], a[:, 4])
    return Sounding(a[:, 0], a[:, 1], a[:, 2], w[:, 0], w[:, 1], source=path.name)


__all__ = ["Sounding", "geometric_height", "read_era5", "read_sounding_csv", "read_wyoming"]
