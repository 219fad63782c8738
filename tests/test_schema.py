"""The case-file reference cannot drift: `schema` lists exactly the loader's keys, and the
committed ``docs/case-file.md`` is the page generated from it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexrocket import schema
from flexrocket.casefile import fe_model
from flexrocket.casefile import flight as casefile
from flexrocket.casefile import vehicle as vehicle_tables


def test_schema_keys_are_the_loaders():
    for name, table in schema.VEHICLE.items():
        assert tuple(table.keys) == vehicle_tables.VEHICLE_KEYS[name], name
    loader = {"motor": casefile.MOTOR_KEYS, "launch": casefile.LAUNCH_KEYS,
              "aero": casefile.AERO_KEYS, "wind": casefile.WIND_KEYS,
              "drop": casefile.DROP_KEYS, "flight": casefile.FLIGHT_KEYS,
              "sweep": casefile.SWEEP_KEYS, "fe_model": fe_model.FE_MODEL_KEYS}
    for name, keys in loader.items():
        assert set(schema.CASE[name].keys) == set(keys), name
    assert set(schema.CASE) == set(casefile.CASE_TABLES)
    assert set(schema.VEHICLE) == set(vehicle_tables.VEHICLE_TABLES)
    from flexrocket.materials import known_materials

    for name in known_materials():  # the material library named in the reference
        assert name in schema.MATERIAL[2], name


def test_the_reference_page_is_generated():
    page = Path(__file__).resolve().parents[1] / "docs" / "case-file.md"
    assert page.read_text(encoding="utf-8") == schema.markdown(), (
        "docs/case-file.md is stale: python -m flexrocket.schema > docs/case-file.md")


def test_a_default_is_written_once_in_the_schema():
    # [motor], [launch], [aero], [drop], [flight] and [sweep] take their keys and defaults from the
    # schema alone: an empty table parses to every value default the schema states, and the
    # specs they build carry no defaults of their own (so no second copy can drift)
    import dataclasses

    from flexrocket.casefile.flight import (
        AeroSpec,
        DropSpec,
        FlightSpec,
        MotorSpec,
        SweepDefaults,
        parse_aero,
        parse_drop,
        parse_flight,
        parse_launch,
        parse_motor,
        parse_sweep,
    )
    from flexrocket.casefile.vehicle import load_vehicle
    from flexrocket.dynamics.scenarios import Launch

    vehicle = load_vehicle("examples/sounding_rocket.toml")
    named_otherwise = {("aero", "protuberance")}  # a list of tables: AeroSpec.protuberances
    for table, parse, cls in (("launch", parse_launch, Launch), ("drop", parse_drop, DropSpec),
                              ("flight", parse_flight, FlightSpec),
                              ("aero", lambda v: parse_aero(v, vehicle, Path(".")), AeroSpec),
                              ("sweep", parse_sweep, SweepDefaults),
                              ("motor", lambda v: parse_motor(
                                  {"file": "motors/flexrocket-demo-N9500.eng", **v}, vehicle,
                                  Path("examples")), MotorSpec)):
        spec = parse({})
        want = schema.defaults(table)
        assert want, table
        for key, value in want.items():
            if (table, key) not in named_otherwise:
                assert getattr(spec, key) == value, (table, key)
        assert all(f.default is dataclasses.MISSING and
                   f.default_factory is dataclasses.MISSING for f in dataclasses.fields(cls)
                   if f.name in schema.keys(table))
        assert casefile.__dict__[f"{table.upper()}_KEYS"] == schema.keys(table)
    assert schema.default_value("launch", "rail_length") == 6.0  # "6 m"
    assert schema.default_value("launch", "elevation") == pytest.approx(np.radians(84.0))
    with pytest.raises(ValueError, match="computed by the parser"):
        schema.default_value("launch", "guides")  # "the nozzle"


# the API's dataclasses whose field defaults are case-file defaults: each reads them from the
# schema (so a default is written once), and the parser of each table reads them there too
SCHEMA_DATACLASSES = {
    "recovery": ("flexrocket.dynamics.recovery", "RecoveryDevice"),
    "wind": ("flexrocket.dynamics.wind", "WindProfile"),
    "wind.turbulence": ("flexrocket.dynamics.wind", "DrydenTurbulence"),
    "aero.protuberance": ("flexrocket.aero.protuberance", "Protuberance"),
    "mesh": ("flexrocket.geometry", "MeshSettings"),
    "point_mass": ("flexrocket.geometry", "PointMass"),
    "fins": ("flexrocket.geometry", "FinSet"),
}


def _class_defaults_source(module, name: str) -> dict[str, object]:
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(getattr(module, name)))
    return {n.target.id: n.value for n in tree.body[0].body
            if isinstance(n, ast.AnnAssign) and n.value is not None}


@pytest.mark.parametrize("table", sorted(SCHEMA_DATACLASSES))
def test_dataclass_defaults_are_read_from_the_schema(table):
    import ast
    import dataclasses
    import importlib

    mod_name, cls_name = SCHEMA_DATACLASSES[table]
    module = importlib.import_module(mod_name)
    cls = getattr(module, cls_name)
    source = _class_defaults_source(module, cls_name)
    want = schema.defaults(table)
    checked = 0
    for f in dataclasses.fields(cls):
        if f.name not in want or f.default is dataclasses.MISSING:
            continue
        expected = want[f.name]
        got = f.default
        if isinstance(got, tuple) and not isinstance(expected, tuple):
            expected = (expected,) * len(got)  # one value for (u, v, w)
        assert got == expected, (table, f.name, got, expected)
        # written as a read of the schema, not as a literal copy of its value
        node = source[f.name]
        with pytest.raises(ValueError):  # a literal copy of the value would evaluate
            ast.literal_eval(node)
        checked += 1
    assert checked >= 1, table


def test_parsers_hold_no_literal_defaults():
    # the case-file parsers take every value default from the schema: no `default=<literal>`
    # (None, "not given", is not a default value)
    import ast

    src = Path(__file__).resolve().parents[1] / "src" / "flexrocket"
    files = [*sorted((src / "casefile").glob("*.py")), src / "dispersion.py"]
    found = []
    for path in files:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.Call):
                continue
            for kw in node.keywords:
                if kw.arg != "default":
                    continue
                try:
                    value = ast.literal_eval(kw.value)
                except ValueError:
                    continue  # read from the schema (or computed)
                if value is not None:
                    found.append(f"{path.name}:{node.lineno}: {ast.unparse(node)[:80]}")
    assert not found, found


def test_the_other_tables_parse_to_the_schema_defaults(tmp_path):
    from flexrocket.casefile.flight import parse_launch, parse_recovery, parse_wind
    from flexrocket.casefile.vehicle import parse_fins, parse_mesh, parse_point_mass
    from flexrocket.dispersion import parse_dispersion

    (device,) = parse_recovery([{"cd_s": 1.5}])
    for key, value in schema.defaults("recovery").items():
        if value is not None and key != "name":
            assert getattr(device, key) == value, key
    assert device.name == "device1"  # "deviceN"
    launch = parse_launch({})
    wind = parse_wind({"profile": "power-law", "speed": 5.0, "turbulence": {"intensity": 1.0},
                       "gust": {"speed": 3.0, "length": 50.0, "time": 1.0}}, tmp_path, launch)
    d = schema.defaults("wind")
    assert wind.profile.direction == pytest.approx(np.radians(270.0)) == d["direction"]
    assert wind.profile.reference_height == d["reference_height"] == 10.0
    assert wind.profile.exponent == pytest.approx(1 / 7) == d["exponent"]
    dt = schema.defaults("wind.turbulence")
    assert wind.turbulence.scale == (dt["scale"],) * 3 == (533.4,) * 3  # MIL-F-8785C 1750 ft
    assert (wind.turbulence.seed, wind.turbulence.max_path) == (dt["seed"], dt["max_path"])
    # from the west (270 deg): the gust blows toward +east
    assert wind.gusts[0].direction == pytest.approx((1.0, 0.0, 0.0), abs=1e-12)
    mesh = parse_mesh({})
    assert {k: getattr(mesh, k) for k in schema.defaults("mesh")} == schema.defaults("mesh")
    mass = parse_point_mass("point_mass[0]", {"station": 1.0, "mass": 2.0}, 1)
    assert (mass.inertia, mass.off_body) == (schema.default_value("point_mass", "inertia"),
                                             schema.default_value("point_mass", "off_body"))
    fins = parse_fins("fins[0]", {"count": 3, "root_chord": 0.2, "tip_chord": 0.1, "span": 0.1,
                                  "sweep": 0.1, "thickness": 0.003, "position": 1.0,
                                  "material": "g10-fr4"})
    assert (fins.roll_offset, fins.planform) == (0.0, "trapezoid")
    seed, dists = parse_dispersion({})
    assert (seed, dists) == (schema.default_value("dispersion", "seed"), ())


def test_dispersion_inputs_take_the_schema_units():
    from flexrocket.dispersion import INPUTS

    assert set(INPUTS) == set(schema.keys("dispersion")) - {"seed"}
    assert INPUTS["elevation"] == "angle"  # "distribution of angles"
    assert INPUTS["wind_speed"] == "velocity"  # "distribution of velocities"
    assert INPUTS["lag"] == "time" and INPUTS["thrust_scale"] == "dimensionless"


def test_list_defaults_read_their_items_in_the_plural_kinds_units(monkeypatch):
    # "list of 2 velocities" holds velocities (quantity_kind's plural rule, "ies" → "y"), so
    # its default ["3 m/s", "36 km/h"] reads as (3, 36/3.6) = (3, 10) m/s by hand; a plain
    # rstrip("s") would look for a kind "velocitie" and leave the strings unread.
    monkeypatch.setitem(schema.table_spec("launch").keys, "_speeds",
                        ("list of 2 velocities", '["3 m/s", "36 km/h"]', "a test key"))
    assert schema.quantity_kind("launch", "_speeds") == "velocity"
    assert schema.default_value("launch", "_speeds") == pytest.approx((3.0, 10.0), rel=1e-12)
    # the existing list defaults keep their values: "[0, 0, 0]" inertias, "[0, 0]" angles
    assert schema.default_value("point_mass", "inertia") == (0.0, 0.0, 0.0)
    assert schema.default_value("motor", "misalignment") == (0.0, 0.0)
