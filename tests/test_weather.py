"""Real weather (dynamics.weather): an ERA5 pressure-level file and a sounding table.

References: the file's own values at its levels and grid points (reading is interpolation
only); RocketPy 1.13 (a test extra) reading the same file at the same site and time
(``Environment.set_atmospheric_model(type="Reanalysis", dictionary="ECMWF")``), side by side;
the ideal-gas law and a = √(γ R T). The file is RocketPy's ``data/weather/
bella_lui_weather_data_ERA5.nc`` (MIT; tests/data/SOURCES.md): ERA5 over Switzerland on
2020-02-22, the day EPFL's Bella Lui flew.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from flexrocket.dynamics.weather import (
    GAMMA,
    R_AIR,
    Sounding,
    geometric_height,
    read_era5,
    read_sounding_csv,
)
from flexrocket.errors import ConfigError

ERA5 = Path(__file__).parent / "data" / "weather" / "bella_lui_weather_data_ERA5.nc"
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
SITE = (47.213, 9.003, "2020-02-22T13:00")


def test_at_a_grid_point_the_column_is_the_files_own():
    import xarray as xr

    s = read_era5(ERA5, 47.25, 9.0, "2020-02-22T12:40")  # a grid point; nearest time 13:00
    ds = xr.open_dataset(ERA5).sel(latitude=47.25, longitude=9.0,
                                   time=np.datetime64("2020-02-22T13:00"))
    order = np.argsort(-ds["level"].values)  # 1000 hPa first: increasing height
    np.testing.assert_allclose(s.pressure, ds["level"].values[order] * 100.0, rtol=1e-12)
    np.testing.assert_allclose(s.temperature, ds["t"].values[order], rtol=1e-12)
    np.testing.assert_allclose(s.wind_east, ds["u"].values[order], rtol=1e-12)
    np.testing.assert_allclose(s.wind_north, ds["v"].values[order], rtol=1e-12)
    np.testing.assert_allclose(s.height, geometric_height(ds["z"].values[order]), rtol=1e-12)
    # geometric from geopotential height: h = R H/(R − H), 1.8 m more at 3 km
    assert geometric_height(9.80665 * 3000.0) == pytest.approx(3000.0 + 3000.0**2 / 6356766
                                                               / (1 - 3000.0 / 6356766))
    p, t, rho = s.conditions(s.height)
    np.testing.assert_allclose(rho, s.pressure / (R_AIR * s.temperature), rtol=1e-12)
    atm = s.atmosphere_table()
    np.testing.assert_allclose(atm.density(s.height), rho, rtol=2e-5)  # its 10 m table
    np.testing.assert_allclose(atm.speed_of_sound(s.height),
                               np.sqrt(GAMMA * R_AIR * s.temperature), rtol=2e-5)


def test_against_rocketpy_reading_the_same_file(validation):
    pytest.importorskip("rocketpy", reason="RocketPy is a test extra")
    from rocketpy import Environment

    s = read_era5(ERA5, *SITE)
    env = Environment(date=(2020, 2, 22, 13), latitude=SITE[0], longitude=SITE[1],
                      elevation=407.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env.set_atmospheric_model(type="Reanalysis", file=str(ERA5), dictionary="ECMWF")
    # at the levels (bilinear between the four grid points in both)
    h = s.height
    p, t, rho = s.conditions(h)
    ref_t = np.array([env.temperature(x) for x in h])
    ref_p = np.array([env.pressure(x) for x in h])
    ref_u = np.array([env.wind_velocity_x(x) for x in h])
    ref_v = np.array([env.wind_velocity_y(x) for x in h])
    np.testing.assert_allclose(t, ref_t, rtol=1e-6)
    np.testing.assert_allclose(p, ref_p, rtol=1e-6)
    np.testing.assert_allclose(s.wind_east, ref_u, atol=1e-4)  # float32 grid weights
    np.testing.assert_allclose(s.wind_north, ref_v, atol=1e-4)
    # between the levels: the same temperature and wind (both linear); the pressure within
    # 0.1 %: RocketPy's is linear in height, this one log-linear (the hydrostatic law's over a
    # layer), and they part by the layer's curvature, 0.01 % at 25 hPa and 0.08 % at 50 hPa
    # spacing
    mid = 0.5 * (h[1:] + h[:-1])
    pm, tm, _ = s.conditions(mid)
    ref_pm = np.array([env.pressure(x) for x in mid])
    np.testing.assert_allclose(tm, [env.temperature(x) for x in mid], rtol=1e-6)
    assert np.max(np.abs(pm / ref_pm - 1)) < 1e-3
    validation("weather: ERA5 pressure between levels", "RocketPy 1.13 reading the file",
               float(np.max(np.abs(pm / ref_pm - 1))), "0.1 %")


def test_a_flight_through_the_days_weather(tmp_path):
    # the example flown through that day's column: a [weather] table replaces [wind]'s
    # profile; the wind drifts it (east and north at 1-13 m/s aloft), the thinner warm air
    # lets it climb higher than in the standard atmosphere of the same site
    from flexrocket import load_case

    text = EXAMPLE.read_text(encoding="utf-8").replace('file = "motors/',
                                                       f'file = "{EXAMPLE.parent}/motors/')
    calm = tmp_path / "calm.toml"
    calm.write_text(text, encoding="utf-8")
    day = tmp_path / "day.toml"
    day.write_text(text + f'\n[weather]\nfile = "{ERA5}"\nlatitude = {SITE[0]}\n'
                   f'longitude = {SITE[1]}\ntime = "{SITE[2]}"\n', encoding="utf-8")
    c = load_case(day)
    assert c.spec.wind.profile.kind == "table"
    assert c.atmosphere.density(300.0) == pytest.approx(float(c.spec.weather.conditions(300.0)[2]),
                                                       rel=1e-4)
    s_day = c.fly(rigid=True).summary
    s_calm = load_case(calm).fly(rigid=True).summary
    assert s_day["reason"] == s_calm["reason"] == "apogee"
    assert s_day["apogee_m"] != pytest.approx(s_calm["apogee_m"], rel=1e-3)
    bad = tmp_path / "both.toml"
    bad.write_text(text + '\n[wind]\nspeed = 3.0\n' + f'\n[weather]\nfile = "{ERA5}"\n'
                   f'latitude = 47.2\nlongitude = 9.0\ntime = "2020-02-22T13:00"\n',
                   encoding="utf-8")
    with pytest.raises(ConfigError, match=r"\[weather\] gives the wind"):
        load_case(bad)
    far = tmp_path / "far.toml"
    far.write_text(text + f'\n[weather]\nfile = "{ERA5}"\nlatitude = 40.0\nlongitude = 9.0\n'
                   'time = "2020-02-22T13:00"\n', encoding="utf-8")
    with pytest.raises(ConfigError, match="outside the file's grid"):
        load_case(far)


def test_a_missing_time_is_an_error_not_the_files_first():
    # read_era5 has no default time: None or NaT (which compares as no time at all, so the
    # nearest-time search would fall on the file's first, 00:00) must be refused by name
    for when in (None, np.datetime64("NaT"), "NaT"):
        with pytest.raises(ConfigError, match=r"ERA5\.nc: time: expected a time"):
            read_era5(ERA5, *SITE[:2], when)


def test_the_site_is_checked_before_the_file_is_read():
    # a latitude is in [-90, 90] deg, a longitude in [-360, 360] deg (east or west, or a
    # 0-360 deg grid): outside, the key and its range are named
    from flexrocket.casefile.flight import parse_weather

    for site, match in (((95.0, 9.0), r"weather.latitude: expected a latitude in \[-90, 90\]"),
                        ((47.2, 400.0), r"weather.longitude: expected a longitude in "
                                        r"\[-360, 360\]")):
        with pytest.raises(ConfigError, match=match):
            parse_weather({"file": str(ERA5), "latitude": site[0], "longitude": site[1],
                           "time": SITE[2]}, ERA5.parent)


def test_a_sounding_table(tmp_path):
    # height ASL, pressure, temperature, wind speed and direction (from): a north wind of
    # 5 m/s blows toward the south
    p = tmp_path / "sounding.csv"
    p.write_text("height_m,pressure_pa,temperature_k,speed_mps,direction_deg\n"
                 "0,101325,288.15,2,90\n1000,89876,281.65,5,0\n3000,70121,268.65,10,270\n",
                 encoding="utf-8")
    s = read_sounding_csv(p)
    assert (s.wind_east[0], s.wind_north[1], s.wind_east[2]) == pytest.approx((-2.0, -5.0, 10.0))
    prof = s.wind_profile(0.0)
    assert math.degrees(prof.directions[1]) == pytest.approx(0.0, abs=1e-9)
    bad = tmp_path / "bad.csv"
    bad.write_text("0,101325,288.15,2,90\n1000,x,281.65,5,0\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="bad.csv, line 2: expected five numbers"):
        read_sounding_csv(bad)
    with pytest.raises(ConfigError, match="strictly increasing height"):
        Sounding(np.array([0.0, 0.0]), np.array([1e5, 9e4]), np.array([288.0, 280.0]),
                 np.zeros(2), np.zeros(2))


# Rows of a University of Wyoming "Text: List" sounding (72493 OAK Oakland, 00Z 26 Sep 2001),
# as quoted in a public converter's source; the layout is the site's (7-character columns)
WYOMING = """<H2>72493 OAK Oakland Int Observations at 00Z 26 Sep 2001</H2>
<PRE>
-----------------------------------------------------------------------------
   PRES   HGHT   TEMP   DWPT   RELH   MIXR   DRCT   SKNT   THTA   THTE   THTV
    hPa     m      C      C      %    g/kg    deg   knot     K      K      K
-----------------------------------------------------------------------------
 1014.0      3   22.8   12.8     53   9.24    260      1  294.8  321.6  296.4
 1000.0    126   19.4   10.4     56   7.97    285      6  292.6  315.6  294.0
  925.0    781
  150.0  14020  -62.7  -69.7     38   0.02    260     57  361.9  362.0  361.9
  100.0  16510  -63.5  -70.5     38   0.03    250     34  404.8  404.9  404.8
</PRE><H3>Station information and sounding indices</H3><PRE>
"""


def test_a_university_of_wyoming_sounding(tmp_path):
    from flexrocket.dynamics.weather import KNOT, read_wyoming

    p = tmp_path / "oak.txt"
    p.write_text(WYOMING, encoding="utf-8")
    s = read_wyoming(p)
    np.testing.assert_allclose(s.height, [3.0, 126.0, 14020.0, 16510.0])  # 925 hPa: no data
    np.testing.assert_allclose(s.pressure, [101400.0, 100000.0, 15000.0, 10000.0])
    np.testing.assert_allclose(s.temperature, [295.95, 292.55, 210.45, 209.65])
    # 57 knots from 260°: toward 80°, mostly east
    speed = math.hypot(s.wind_east[2], s.wind_north[2])
    assert speed == pytest.approx(57 * KNOT, rel=1e-12)
    assert math.degrees(math.atan2(-s.wind_east[2], -s.wind_north[2])) % 360 == \
        pytest.approx(260.0)
    bad = tmp_path / "bad.txt"
    bad.write_text("no table here\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="no 'PRES HGHT TEMP"):
        read_wyoming(bad)


def test_a_flight_through_the_file_against_rocketpy(tmp_path, validation):
    # the example (rigid, its drag table) flown through the ERA5 column by both, RocketPy
    # reading the file itself (Reanalysis, ECMWF names); compared where the column ends
    # (4 000 m above sea level: the file's top level is at 4 378 m, and above it the two
    # extrapolate differently). The climb's time and speed agree to 1e-4; the downrange
    # position (the rail points east) to 1 %; the crosswind drift (north, 46 m) to 25 %: the
    # drift is the difference of the wind's push and the weathercocking into it, so it is
    # sensitive to the normal force, Barrowman's in RocketPy and the estimator's here
    pytest.importorskip("rocketpy", reason="RocketPy is a test extra")
    from rocketpy import Environment, Flight
    from scipy.optimize import brentq

    from flexrocket import load_case
    from rocketpy_reference import build_rocketpy_objects
    from rocketpy_spec import case_with_drag, rocketpy_spec

    case, drag = case_with_drag(tmp_path, EXAMPLE)
    text = case.path.read_text(encoding="utf-8").replace('site_altitude = "0 m"',
                                                         'site_altitude = "407 m"')
    day = tmp_path / "day.toml"
    day.write_text(text + f'\n[weather]\nfile = "{ERA5}"\nlatitude = {SITE[0]}\n'
                   f'longitude = {SITE[1]}\ntime = "{SITE[2]}"\n', encoding="utf-8")
    c = load_case(day)
    ds = c.fly(rigid=True).dataset
    z_top = 4000.0 - 407.0
    h, t = ds["height_m"].values, ds["time"].values
    k = int(np.argmax(h > z_top))
    t_ours = float(np.interp(z_top, h[:k + 1], t[:k + 1]))
    x_ours, y_ours = (float(np.interp(t_ours, t, ds["position_m"].values[:, i]))
                      for i in (0, 1))
    v_ours = float(np.interp(t_ours, t, ds["speed_mps"].values))

    spec = rocketpy_spec(c, drag)
    _env, rocket, _motor, fkw = build_rocketpy_objects(spec)
    env = Environment(gravity=spec["gravity"], date=(2020, 2, 22, 13), latitude=SITE[0],
                      longitude=SITE[1], elevation=407.0, max_expected_height=20_000.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env.set_atmospheric_model(type="Reanalysis", file=str(ERA5), dictionary="ECMWF")
        env.earth_rotation_vector = [0.0, 0.0, 0.0]
        ref = Flight(rocket=rocket, environment=env, **fkw)
    t_ref = brentq(lambda tt: ref.z(tt) - 407.0 - z_top, 0.5, ref.apogee_time)
    assert t_ours == pytest.approx(t_ref, rel=1e-3)
    assert v_ours == pytest.approx(ref.speed(t_ref), rel=1e-3)
    assert x_ours == pytest.approx(ref.x(t_ref), rel=0.01)
    assert y_ours == pytest.approx(ref.y(t_ref), rel=0.25)
    assert y_ours < -20.0  # the day's northerly wind: drift to the south in both
    validation("weather: flight through ERA5, downrange at 4 km", "RocketPy 1.13 reading the "
               "file", x_ours / ref.x(t_ref) - 1, "1 %")
    validation("weather: flight through ERA5, crosswind drift at 4 km", "RocketPy 1.13 "
               "reading the file (normal-force models differ)", y_ours / ref.y(t_ref) - 1,
               "25 %")


def test_an_ensemble_file_gives_every_member(tmp_path):
    # an ERA5-style ensemble ('number' dimension) made from the file: member j's wind is the
    # file's × (1 + 0.2 j); each member's column is the file's own at a grid point, and the
    # Monte Carlo's ensemble_member flies the member's wind
    import xarray as xr

    from flexrocket import load_case
    from flexrocket.montecarlo import variant

    with xr.open_dataset(ERA5) as src:
        ds = xr.concat([src.assign(u=src["u"] * (1 + 0.2 * j), v=src["v"] * (1 + 0.2 * j))
                        for j in range(3)], dim="number").assign_coords(number=[0, 1, 2])
        ds.load()
    ens = tmp_path / "ens.nc"
    ds.to_netcdf(ens)
    plain = read_era5(ERA5, 47.25, 9.0, SITE[2])
    s = read_era5(ens, 47.25, 9.0, SITE[2], member=2)
    assert len(s.ensemble) == 3
    np.testing.assert_allclose(s.wind_east, 1.4 * plain.wind_east, rtol=1e-6)
    for j, m in enumerate(s.ensemble):
        np.testing.assert_allclose(m.wind_north, (1 + 0.2 * j) * plain.wind_north, rtol=1e-6)
        np.testing.assert_allclose(m.temperature, plain.temperature, rtol=1e-12)
    with pytest.raises(ConfigError, match="has 3 members"):
        read_era5(ens, 47.25, 9.0, SITE[2], member=3)
    with pytest.raises(ConfigError, match="no ensemble dimension"):
        read_era5(ERA5, 47.25, 9.0, SITE[2], member=1)
    text = EXAMPLE.read_text(encoding="utf-8").split("\n[dispersion]")[0].replace(
        'file = "motors/', f'file = "{EXAMPLE.parent}/motors/')
    path = tmp_path / "ens.toml"
    path.write_text(text + f'\n[weather]\nfile = "{ens}"\nlatitude = 47.25\nlongitude = 9.0\n'
                    f'time = "{SITE[2]}"\n\n[dispersion]\n'
                    'ensemble_member = {choice = [0, 1, 2]}\n', encoding="utf-8")
    base = load_case(path)
    one = variant(base, {"ensemble_member": 1.0})
    z = np.array([100.0, 1000.0, 3000.0])
    np.testing.assert_allclose(np.asarray(one.spec.wind.profile.velocity(z)),
                               1.2 * np.asarray(base.spec.wind.profile.velocity(z)), rtol=1e-6)
    with pytest.raises(ConfigError, match="member index 0 to 2"):
        variant(base, {"ensemble_member": 3.0})


def test_the_data_stores_2024_names(tmp_path):
    # files from the Copernicus data store since its 2024 upgrade name the axes 'valid_time'
    # and 'pressure_level' (and carry a scalar 'number'): the same column as the old names
    import xarray as xr

    with xr.open_dataset(ERA5) as src:
        new = src.rename({"time": "valid_time", "level": "pressure_level"}).assign_coords(
            number=0)
        new.load()
    path = tmp_path / "new.nc"
    new.to_netcdf(path)
    a = read_era5(ERA5, *SITE)
    b = read_era5(path, *SITE)
    for name in ("height", "pressure", "temperature", "wind_east", "wind_north"):
        np.testing.assert_array_equal(getattr(b, name), getattr(a, name))
    assert b.ensemble == ()


def test_a_gfs_file_in_nomads_names(tmp_path):
    # the same column written as NOAA's GFS (NOMADS) names it: geopotential height hgtprs
    # [gpm] = z/g₀, tmpprs, ugrdprs, vgrdprs over lev, lat, lon; a site west of Greenwich
    # given in −180…180° on the file's 0…360° grid
    import xarray as xr

    with xr.open_dataset(ERA5) as src:
        gfs = src.assign(z=src["z"] / 9.80665).rename(
            {"z": "hgtprs", "t": "tmpprs", "u": "ugrdprs", "v": "vgrdprs", "level": "lev",
             "latitude": "lat", "longitude": "lon"})
        gfs.load()
    path = tmp_path / "gfs.nc"
    gfs.to_netcdf(path)
    a = read_era5(ERA5, *SITE)
    b = read_era5(path, SITE[0], SITE[1] - 360.0, SITE[2])
    for name in ("height", "pressure", "temperature", "wind_east", "wind_north"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-9)
