"""Every file the tool writes reads back (issue 32): the datasets with whatever is empty (no
shapes, no fins, no events, a zero-length run) through every netCDF reader installed, the
plants through SciPy and NumPy, the thrust files spreadsheets write.

References: the in-memory results themselves (values compared after the round trip), and the
readers users have — xarray with its scipy and netcdf4 engines, netCDF4-python, SciPy's
loadmat, NumPy's load.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from flexrocket.case import load_case
from flexrocket.errors import ConfigError
from flexrocket.netcdf import EMPTY_ATTR, read_netcdf, write_netcdf
from flexrocket.propulsion import read_thrust_curve

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
ENGINES = ["scipy"] + (["netcdf4"] if importlib.util.find_spec("netCDF4") else [])


@pytest.fixture(scope="module")
def case():
    return load_case(EXAMPLE)


@pytest.fixture(scope="module")
def rigid_flight(case):
    return case.fly(rigid=True)


def _same(a: xr.Dataset, b: xr.Dataset) -> None:
    """Every variable of ``a`` is in ``b`` with the same dims, shape and values."""
    assert set(a.variables) == set(b.variables)
    assert dict(a.sizes) == dict(b.sizes)
    for name, var in a.variables.items():
        other = b[name].variable
        assert other.dims == var.dims, name
        if var.dtype.kind in "fc":
            np.testing.assert_allclose(other.values, var.values, rtol=0, atol=0, err_msg=name)
        else:
            np.testing.assert_array_equal(np.asarray(other.values).astype(str)
                                          if var.dtype.kind in "OU" else other.values,
                                          np.asarray(var.values).astype(str)
                                          if var.dtype.kind in "OU" else var.values,
                                          err_msg=name)


@pytest.mark.parametrize("engine", ENGINES)
def test_rigid_flight_without_shapes_or_fins_opens_everywhere(rigid_flight, tmp_path, engine):
    ds = rigid_flight.dataset
    assert ds.sizes["shape"] == 0
    path = tmp_path / "flight_rigid.nc"
    rigid_flight.to_netcdf(path)
    with xr.open_dataset(path, engine=engine) as f:  # a valid netCDF-3 file
        f.load()
        assert EMPTY_ATTR in f.attrs and "q" not in f
    _same(ds, read_netcdf(path, engine=engine))


@pytest.mark.parametrize("edge", ["no time", "no fins", "no events"])
def test_datasets_with_an_empty_dimension_round_trip(rigid_flight, tmp_path, edge):
    ds = rigid_flight.dataset
    if edge == "no time":  # a zero-length run
        ds = ds.isel(time=slice(0, 0))
    elif edge == "no fins":
        ds = ds.isel(component=slice(0, 1))
        ds = ds.assign(fin_tip_deflection_m=(("time", "fin"), np.zeros((ds.sizes["time"], 0))))
    else:
        ds = ds.assign_coords(event=("event", np.array([], dtype=str)))
        ds["event_time_s"] = ("event", np.array([], dtype=float), {"units": "s"})
    path = tmp_path / "edge.nc"
    write_netcdf(ds, path)
    for engine in ENGINES:
        _same(ds, read_netcdf(path, engine=engine))


def test_flexible_drop_and_modes_round_trip(case, tmp_path):
    from flexrocket.results.modes import modes_dataset, write_modes

    drop = case.drop(duration=2.0, altitude=2000.0)
    drop.to_netcdf(tmp_path / "drop.nc")
    _same(drop.dataset, read_netcdf(tmp_path / "drop.nc"))
    results = {"free_free": case.modes(4), "fin_root": case.modes(3, clamp="fin-roots")}
    write_modes(case.model(), results, tmp_path / "modes.nc", tmp_path / "frequencies.csv")
    _same(modes_dataset(case.model(), results), read_netcdf(tmp_path / "modes.nc"))
    rows = (tmp_path / "frequencies.csv").read_text().splitlines()
    assert len(rows) == 1 + 10 + 3  # header, 6 rigid + 4 elastic, 3 fin modes


def test_plants_read_back_in_every_format(case, tmp_path):
    from scipy.io import loadmat

    from flexrocket.control.export import to_dataset, write_plant

    plant = case.plant(mach=0.8, rigid=True)
    A, B = plant.A, plant.B
    mat = loadmat(write_plant(plant, tmp_path / "p.mat", "mat"))
    np.testing.assert_array_equal(mat["A"], A)
    np.testing.assert_array_equal(mat["B"], B)
    with np.load(write_plant(plant, tmp_path / "p.npz", "npz"), allow_pickle=False) as z:
        np.testing.assert_array_equal(z["A"], A)
    path = write_plant(plant, tmp_path / "p.nc", "nc")
    for engine in ENGINES:
        _same(to_dataset(plant), read_netcdf(path, engine=engine))


BLANKS = "\ufeff0 0\n0.1 900\n1.0 800\n1.2 0\n"
SEMICOLONS = "\ufefftime;thrust\n0;0\n0.1;900\n1.0;800\n1.2;0\n"
TABS = "0\t0\n0.1\t900\n1.0\t800\n1.2\t0\n"
# ';' starts a comment in a RASP .eng file, so a semicolon table is a CSV or text file only
THRUST_TABLES = [(text, suffix) for text in (BLANKS, SEMICOLONS, TABS)
                 for suffix in (".csv", ".eng", ".txt")
                 if not (suffix == ".eng" and text is SEMICOLONS)]


@pytest.mark.parametrize("text,suffix", THRUST_TABLES)
def test_thrust_files_as_spreadsheets_write_them(tmp_path, text, suffix):
    path = tmp_path / f"motor{suffix}"
    path.write_text(text, encoding="utf-8")
    curve = read_thrust_curve(path)
    np.testing.assert_array_equal(curve.time, [0.0, 0.1, 1.0, 1.2])
    np.testing.assert_array_equal(curve.thrust, [0.0, 900.0, 800.0, 0.0])
    assert np.isnan(curve.propellant_mass)  # a plain table gives no masses


def test_a_semicolon_table_named_eng_is_refused_naming_its_line(tmp_path):
    # in an .eng file ';' starts a comment: 'time;thrust' reads as 'time', no RASP header
    path = tmp_path / "motor.eng"
    path.write_text(SEMICOLONS, encoding="utf-8")
    with pytest.raises(ConfigError, match=r"motor\.eng, line 1: expected the RASP header"):
        read_thrust_curve(path)


def test_a_headerless_motor_needs_its_masses_from_the_case(tmp_path):
    (tmp_path / "thrust.csv").write_text("\ufeff0 0\n0.1 9000\n3.4 8000\n3.5 0\n",
                                         encoding="utf-8")
    text = EXAMPLE.read_text().replace('file = "motors/flexrocket-demo-N9500.eng"',
                                       'file = "thrust.csv"')
    text = text.replace('point_masses = ["motor-case", "propellant"]', "")
    path = tmp_path / "case.toml"
    path.write_text(text, encoding="utf-8-sig")  # the case file with a BOM, too
    with pytest.raises(ConfigError, match=r"propellant_mass"):
        load_case(path)
    text = text.replace("[motor]\n", '[motor]\npropellant_mass = "17 kg"\nloaded_mass = "25 kg"\n'
                        'length = "1.2 m"\ndiameter = "140 mm"\n')
    path.write_text(text, encoding="utf-8-sig")
    case = load_case(path)
    assert case.spec.motor.propellant_mass == pytest.approx(17.0)
    assert case.spec.motor.curve.total_impulse == pytest.approx(
        0.5 * 0.1 * 9000 + 0.5 * 3.3 * 17000 + 0.5 * 0.1 * 8000)  # the trapezoids
