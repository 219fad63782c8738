"""`flexrocket.aero.summary` (aero tables from a named source, the `aero --json` object) and
`flexrocket.results.aeroplot`.

References: the estimator's own tables (the summary must report them unchanged); the Missile
DATCOM REV 3/99 listing in the test data (tests/data/SOURCES.md: C_Nα = 10.6321 /rad and
C_mα = −43.1029 /rad at Mach 2, α = 0; XCG = 4 ft, LREF = 0.5 ft; the listing's X-C.P. column,
reference lengths from the moment centre, positive forward); the moment balance of a body plus
fins (C_Nα cp of the whole = Σ of the parts).
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from flexrocket.aero.csv_table import write_csv_table
from flexrocket.aero.datcom import DatcomOutput, read_for006
from flexrocket.aero.datcom_convert import vehicle_from_case
from flexrocket.aero.estimator import estimate
from flexrocket.aero.summary import (
    DEFAULT_MACH,
    AeroSet,
    aero_set_from_datcom,
    aero_summary,
    aero_tables,
    format_summary,
)
from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.errors import ConfigError
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.flexbody.reduce import reduce_model
from flexrocket.geometry import MeshSettings, Vehicle, mass_properties
from flexrocket.materials import LIBRARY
from flexrocket.results.aeroplot import plot_aero
from flexrocket.vehicle import build_flight_vehicle

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
FT = 0.3048
ALU = LIBRARY["aluminium-6061-t6"]
KEYS = {"mach", "components", "total", "static_margin_cal", "reference_area_m2",
        "reference_length_m", "cg_m", "source"}
ENTRY_KEYS = {"cn_alpha_per_rad", "cp_m", "ca"}


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle(EXAMPLE)


@pytest.fixture(scope="module")
def cg(vehicle):
    return float(mass_properties(vehicle).cg_station)


@pytest.fixture(scope="module")
def listing(fixtures):
    return fixtures / "datcom" / "benchmarkDataForMissileDatcomData.dat"


def datcom_vehicle(case, count: int = 4) -> Vehicle:
    """The fixture's body-tail geometry in SI from the echoed namelists
    (`aero.datcom_convert.vehicle_from_case`), with ``count`` panels in its fin set."""
    v = vehicle_from_case(case, material=ALU, name="datcom-body-tail")
    return dataclasses.replace(v, fins=(dataclasses.replace(v.fins[0], count=count),))

def _check_shape(summary: dict, n_mach: int) -> None:
    assert KEYS <= set(summary)
    assert set(summary["total"]) >= ENTRY_KEYS
    assert len(summary["mach"]) == n_mach
    assert len(summary["static_margin_cal"]) == n_mach
    for entry in [summary["total"], *summary["components"].values()]:
        for key in ENTRY_KEYS:
            assert len(entry[key]) == n_mach
            assert all(v is None or type(v) is float for v in entry[key])
    assert json.loads(json.dumps(summary)) == summary  # plain JSON types only


# ---------------------------------------------------------------------------------------------
# estimator
# ---------------------------------------------------------------------------------------------
def test_estimator_summary_reports_the_estimators_tables(vehicle, cg):
    aero = aero_tables(vehicle)  # default source "estimator", Mach DEFAULT_MACH
    assert isinstance(aero, AeroSet) and aero.source == "estimator"
    est = estimate(vehicle, DEFAULT_MACH)
    s = aero_summary(vehicle, aero)
    _check_shape(s, DEFAULT_MACH.size)
    assert s["mach"] == DEFAULT_MACH.tolist()
    assert s["source"] == "estimator"
    assert s["cg_m"] == pytest.approx(cg, rel=1e-12)
    assert s["reference_area_m2"] == pytest.approx(vehicle.reference_area, rel=1e-12)
    assert s["reference_length_m"] == pytest.approx(vehicle.reference_diameter, rel=1e-12)
    m = DEFAULT_MACH
    np.testing.assert_allclose(s["total"]["cn_alpha_per_rad"], est.total("cn_alpha", m),
                               rtol=1e-13)
    np.testing.assert_allclose(s["total"]["cp_m"], est.total("cp", m), rtol=1e-13)
    np.testing.assert_allclose(s["total"]["ca"], est.total("ca", m), rtol=1e-13)
    np.testing.assert_allclose(s["static_margin_cal"], est.static_margin(cg), rtol=1e-12)
    # components: the body and one entry per fin, each with its panel's values
    names = [f"fin-{i}" for i in range(1, vehicle.fins[0].count + 1)]
    assert list(s["components"]) == ["body", *names]
    np.testing.assert_allclose(s["components"]["body"]["cn_alpha_per_rad"],
                               est.body("cn_alpha", m), rtol=1e-13)
    np.testing.assert_allclose(s["components"]["body"]["cp_m"], est.body("cp", m), rtol=1e-13)
    for n in names:
        fin = s["components"][n]
        np.testing.assert_allclose(fin["cn_alpha_per_rad"], est.fins[0]("cn_alpha", m),
                                   rtol=1e-13)
        np.testing.assert_allclose(fin["cp_m"], est.fins[0]("cp", m), rtol=1e-13)
        np.testing.assert_allclose(fin["ca"], est.fins[0]("ca", m), rtol=1e-13)
        assert fin == s["components"]["fin-1"]
    # the parts add up to the whole: Σcos²φ = N/2 panels in the pitch plane, N panels' C_A
    n_pitch = vehicle.fins[0].count / 2
    body, fin = s["components"]["body"], s["components"]["fin-1"]
    cn = np.add(body["cn_alpha_per_rad"], n_pitch * np.asarray(fin["cn_alpha_per_rad"]))
    np.testing.assert_allclose(cn, s["total"]["cn_alpha_per_rad"], rtol=1e-12)
    np.testing.assert_allclose(np.add(body["ca"], vehicle.fins[0].count * np.asarray(fin["ca"])),
                               s["total"]["ca"], rtol=1e-12)


def test_estimator_summary_at_other_mach_numbers(vehicle, cg):
    mach = [0.3, 0.8, 1.5, 2.5]
    s = aero_summary(vehicle, aero_tables(vehicle, "estimator", mach=mach), mach)
    est = estimate(vehicle, mach)
    _check_shape(s, 4)
    np.testing.assert_allclose(s["total"]["cn_alpha_per_rad"], est.total("cn_alpha", mach),
                               rtol=1e-13)
    np.testing.assert_allclose(s["static_margin_cal"], est.static_margin(cg), rtol=1e-12)
    # the documented example value (docs/aero_estimator.md): 11.91 /rad, cp 2.385 m at Mach 0.8
    assert s["total"]["cn_alpha_per_rad"][1] == pytest.approx(11.9085, abs=1e-4)
    # a CG override replaces the mass-properties CG
    s2 = aero_summary(vehicle, aero_tables(vehicle, mach=mach), mach, cg_station=1.9)
    np.testing.assert_allclose(s2["static_margin_cal"], est.static_margin(1.9), rtol=1e-12)
    assert s2["cg_m"] == 1.9


def test_format_summary_lists_total_and_components(vehicle):
    s = aero_summary(vehicle, aero_tables(vehicle, mach=[0.5, 2.0]))
    text = format_summary(s)
    assert "whole vehicle" in text and "body" in text
    assert "fin-1…fin-4, each" in text  # identical fins of one set printed once
    assert f"{s['total']['cn_alpha_per_rad'][1]:12.4f}" in text
    assert f"{s['static_margin_cal'][0]:12.3f}" in text


# ---------------------------------------------------------------------------------------------
# DATCOM
# ---------------------------------------------------------------------------------------------
def test_datcom_total_from_the_listing(listing):
    case = read_for006(listing).case("body-fin-1")
    v = datcom_vehicle(case)
    aero = aero_tables(v, f"datcom:{listing}")
    # this listing's BODY ALONE block has only dynamic derivatives: total only, and it says so
    assert aero.body is None and aero.fins == ()
    assert aero.notes and "BODY ALONE" in aero.notes[0]
    s = aero_summary(v, aero)
    _check_shape(s, 4)
    assert s["mach"] == [2.0, 3.0, 3.5, 4.0]
    assert s["components"] == {}
    assert s["notes"] == list(aero.notes)
    # SOURCES.md: CNA = 10.6321 /rad at Mach 2, α = 0 (printed to 4 decimals)
    assert s["total"]["cn_alpha_per_rad"][0] == pytest.approx(10.6321, abs=5e-5)
    # CA at α = 0: 0.525, 0.408, 0.370, 0.339 (3 decimals)
    np.testing.assert_allclose(s["total"]["ca"], [0.525, 0.408, 0.370, 0.339], atol=5e-4)
    # cp = XCG − (CMα/CNα)·LREF, CMα/CNα = −43.1029/10.6321 (SOURCES.md), in m from the tip
    xcg, lref = 4.0 * FT, 0.5 * FT
    assert s["reference_length_m"] == pytest.approx(lref, rel=1e-12)
    assert s["total"]["cp_m"][0] == pytest.approx(xcg + 43.1029 / 10.6321 * lref, abs=1e-6)
    # … and the listing's X-C.P. column at α = 0 (CM/CN in LREF, positive forward, 3 decimals)
    xcp = case.static["XCP"][:, 0]
    np.testing.assert_allclose(s["total"]["cp_m"], xcg - xcp * lref, atol=0.0005 * lref)
    # static margin about DATCOM's own moment centre is −XCP: 4.054 calibres at Mach 2
    s_xcg = aero_summary(v, aero, cg_station=xcg)
    np.testing.assert_allclose(s_xcg["static_margin_cal"], -xcp, atol=6e-4)
    assert s_xcg["static_margin_cal"][0] == pytest.approx(4.054, abs=6e-4)
    # with the CG of the matching vehicle's own mass properties
    cg = float(mass_properties(v).cg_station)
    np.testing.assert_allclose(s["static_margin_cal"],
                               (np.asarray(s["total"]["cp_m"]) - cg) / v.reference_diameter,
                               rtol=1e-12)
    assert "no component tables" in format_summary(s)


def test_datcom_fin_panel_from_body_alone_difference(listing):
    """A body-alone block with static data (made up here: the fixture has none) gives the body
    table, and the fin panel from total − body over Σcos²φ = N/2, cp by the moment balance."""
    out = read_for006(listing)
    tot = out.case("body-fin-1")
    st = tot.static
    # made-up body alone: 30 % of the total's normal force, cp 1.5 LREF ahead of XCG (XCP
    # positive forward), a third of the axial force
    body_static = {"CN": 0.3 * st["CN"], "CNA": 0.3 * st["CNA"], "CA": st["CA"] / 3.0,
                   "CM": 0.3 * st["CN"] * 1.5, "CMA": 0.3 * st["CNA"] * 1.5}
    body_case = dataclasses.replace(tot, configuration="body", static=body_static)
    fake = DatcomOutput(path=out.path, cases=(tot, body_case))
    v = datcom_vehicle(tot)
    aero = aero_set_from_datcom(fake, v)
    assert aero.body is not None and len(aero.fins) == 1 and aero.notes == ()
    m = aero.total.mach
    cn_t, cp_t = aero.total("cn_alpha", m), aero.total("cp", m)
    cn_b, cp_b = aero.body("cn_alpha", m), aero.body("cp", m)
    panel = aero.fins[0]
    np.testing.assert_allclose(cn_b, 0.3 * tot.static["CNA"][:, 0], rtol=1e-12)
    np.testing.assert_allclose(cp_b, 4.0 * FT - 1.5 * 0.5 * FT, rtol=1e-12)  # forward
    np.testing.assert_allclose(panel("cn_alpha", m), (cn_t - cn_b) / 2.0, rtol=1e-12)
    # moment balance: the body's and the fin set's moments make the total's
    np.testing.assert_allclose(cn_b * cp_b + 2.0 * panel("cn_alpha", m) * panel("cp", m),
                               cn_t * cp_t, rtol=1e-12)
    np.testing.assert_allclose(panel("ca", m), (st["CA"][:, 0] * 2 / 3) / 4, rtol=1e-12)
    s = aero_summary(v, aero)
    assert list(s["components"]) == ["body", "fin-1", "fin-2", "fin-3", "fin-4"]
    assert s["components"]["fin-3"]["cn_alpha_per_rad"][0] == pytest.approx(
        (10.6321 * 0.7) / 2, abs=5e-5)
    # the listing's NPANEL = 4 must agree with the vehicle
    with pytest.raises(ConfigError, match="NPANEL = 4"):
        aero_set_from_datcom(fake, datcom_vehicle(tot, count=3))
    # no vehicle: fin counts and roll angles from the echoed FINSET1 (NPANEL, PHIF)
    alone = aero_set_from_datcom(fake)
    np.testing.assert_allclose(alone.fins[0]("cn_alpha", m), panel("cn_alpha", m), rtol=1e-12)
    # the derived tables drive the component model: a rigid vehicle at small α, rolled by 0.3
    # rad, gets DATCOM's whole-vehicle normal and axial force from the body + 4 panels
    coarse = dataclasses.replace(v, mesh=MeshSettings(0.08, 4, 3))  # loads need no fine mesh
    flex = reduce_model(mesh_vehicle(coarse), "free-free:2+fin-root-clamped:flap,torsion")
    fv = build_flight_vehicle(flex, v, aero.body, aero.fins)
    mach, alpha, roll, a_sound = 2.5, math.radians(0.2), 0.3, 330.0
    d = np.array([0.0, -math.sin(roll), math.cos(roll)])
    speed = mach * a_sound
    vel = speed * (math.cos(alpha) * np.array([1.0, 0.0, 0.0]) + math.sin(alpha) * d)
    z = np.zeros(flex.n_q)
    F, _, _ = fv.generalized_aero_forces(vel, np.zeros(3), z, z, np.zeros(3), 1.0, a_sound)
    qs = 0.5 * speed**2 * aero.total.reference_area
    assert -(F @ d) == pytest.approx(qs * alpha * float(aero.total("cn_alpha", mach)), rel=1e-4)
    assert -F[0] == pytest.approx(qs * float(aero.total("ca", mach, 0.0)), rel=1e-4)


# ---------------------------------------------------------------------------------------------
# CSV
# ---------------------------------------------------------------------------------------------
def test_csv_round_trip_gives_the_same_summary(vehicle, tmp_path):
    mach = np.linspace(0.1, 2.5, 25)
    est = aero_tables(vehicle, mach=mach)
    paths = []
    for name, table in (("body", est.body), ("fin", est.fins[0]), ("total", est.total)):
        p = tmp_path / f"{name}.csv"
        write_csv_table(table, p)
        paths.append(p)
    ref = aero_summary(vehicle, est)
    src = "csv:" + ",".join(map(str, paths))
    back = aero_tables(vehicle, src)
    assert back.source == src
    got = aero_summary(vehicle, back)
    assert got["source"] == src
    assert {k: v for k, v in got.items() if k != "source"} == {
        k: v for k, v in ref.items() if k != "source"}  # repr() round trip: exactly equal
    # the file order does not matter for the roles, only for the fin sets
    rev = aero_summary(vehicle, aero_tables(vehicle, "csv:" + ",".join(map(str, paths[::-1]))))
    assert rev["components"] == ref["components"] and rev["total"] == ref["total"]
    # without the total: it is built from the body and the panel (C_Nα, cp, C_A)
    built = aero_tables(vehicle, f"csv:{paths[0]},{paths[1]}")
    assert any("built from" in n for n in built.notes)
    s = aero_summary(vehicle, built)
    for key in ("cn_alpha_per_rad", "cp_m", "ca"):
        np.testing.assert_allclose(s["total"][key], ref["total"][key], rtol=1e-12)
    np.testing.assert_allclose(s["static_margin_cal"], ref["static_margin_cal"], rtol=1e-10)
    assert s["components"] == ref["components"]
    # a single table of any other name is the whole vehicle
    single = tmp_path / "whole.csv"
    write_csv_table(dataclasses.replace(est.total, name="my-rocket"), single)
    one = aero_summary(vehicle, aero_tables(vehicle, f"csv:{single}"))
    assert one["components"] == {} and one["total"] == ref["total"]


# ---------------------------------------------------------------------------------------------
# errors
# ---------------------------------------------------------------------------------------------
def test_errors_name_the_source(vehicle, listing, tmp_path):
    with pytest.raises(ConfigError, match=r"'openrocket:x\.ork'.*unknown kind 'openrocket'"):
        aero_tables(vehicle, "openrocket:x.ork")
    with pytest.raises(ConfigError, match="unknown kind"):
        aero_tables(vehicle, "estimator:fast")
    missing = tmp_path / "nope" / "for006.dat"
    with pytest.raises(ConfigError, match=f"no such file '{missing}'"):
        aero_tables(vehicle, f"datcom:{missing}")
    with pytest.raises(ConfigError, match=r"no such file '.*absent\.csv'"):
        aero_tables(vehicle, f"csv:{tmp_path / 'absent.csv'}")
    with pytest.raises(ConfigError, match="give a file"):
        aero_tables(vehicle, "datcom:")
    # a file that is not a DATCOM listing / not a coefficient table: the reader's message,
    # prefixed with the source
    junk = tmp_path / "junk.txt"
    junk.write_text("hello\n")
    with pytest.raises(ConfigError, match=r"aero source 'csv:.*junk\.txt'"):
        aero_tables(vehicle, f"csv:{junk}")
    with pytest.raises(ConfigError, match=r"aero source 'datcom:.*junk\.txt'"):
        aero_tables(vehicle, f"datcom:{junk}")
    # Mach outside the listing's 2–4
    with pytest.raises(ConfigError, match=r"aero source 'datcom:.*Mach = 1 is outside"):
        aero_tables(vehicle, f"datcom:{listing}", mach=[1.0, 2.0])
    # a vehicle with two fin sets needs the BODY + 2 FIN SETS configuration
    two = dataclasses.replace(vehicle, fins=(vehicle.fins[0], dataclasses.replace(
        vehicle.fins[0], position=1.0)))
    with pytest.raises(ConfigError, match="'body-fin-1-2'"):
        aero_tables(two, f"datcom:{listing}")
    # the estimator's own checks, named
    with pytest.raises(ConfigError, match="'estimator'.*strictly increasing"):
        aero_tables(vehicle, "estimator", mach=[2.0, 1.0])
    with pytest.raises(ConfigError, match="alpha applies to the estimator only"):
        aero_tables(vehicle, f"datcom:{listing}", alpha=[0.0, 0.1])


def test_estimator_alpha_reaches_the_body_table(vehicle):
    alpha = np.radians([0.0, 10.0, 20.0])
    aero = aero_tables(vehicle, "estimator", mach=[0.3, 0.8], alpha=alpha)
    np.testing.assert_array_equal(aero.body.alpha, alpha)
    assert aero.body.coefficients["cn"].shape == (2, 3)
    assert float(aero.body("cn", 0.3, 0.0)) == 0.0


# ---------------------------------------------------------------------------------------------
# plot
# ---------------------------------------------------------------------------------------------
def test_plot_writes_a_png_atomically(vehicle, listing, tmp_path):
    out = tmp_path / "plots"
    plot_aero(aero_summary(vehicle, aero_tables(vehicle)), out / "aero.png")
    case = read_for006(listing).case("body-fin-1")
    v = datcom_vehicle(case)
    plot_aero(aero_summary(v, aero_tables(v, f"datcom:{listing}")), out / "datcom.png")
    files = sorted(p.name for p in out.iterdir())
    assert files == ["aero.png", "datcom.png"]  # no temporary files left
    for name in files:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        assert len(data) > 10_000
