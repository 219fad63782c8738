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
