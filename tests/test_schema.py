"""The case-file reference cannot drift: `schema` lists exactly the loader's keys, and the
committed ``docs/case-file.md`` is the page generated from it."""

from __future__ import annotations

from pathlib import Path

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
