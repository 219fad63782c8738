"""Real OpenRocket designs (tests/data/openrocket/corpus: RocketSerializer's example and team
designs, OpenRocket 15.03 to 23.09; SOURCES.md): every design either imports, validates and
flies, or is refused at import in one line; the flown ones are checked against the flight
OpenRocket stored in the file.

References: each design's stored simulation of its default motor configuration — its first
data point (lift-off mass and CG) and its summary (apogee, max speed, time to apogee) — as
OpenRocket computed them. The flights here use the stored thrust, motor masses and drag, the
stored mean wind, and the flexible body.
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from flexrocket.openrocket.convert import import_ork
from flexrocket.openrocket.reader import OrkError, read_ork
from flexrocket.openrocket.selection import select_flight
from flexrocket.openrocket.storedsim import liftoff_mass_cg

DATA = Path(__file__).parent / "data" / "openrocket"
CORPUS = sorted((DATA / "corpus").glob("*.ork")) + [DATA / "rocket_with_elliptical_fins.ork"]

# What flexrocket refuses, and the reason it must give (SOURCES.md says what each file holds).
REFUSED = {
    "Team08.ork": "2 stages",
    "Team16.ork": "2 motors fire together",
    "Team21--OldFile.ork": "holds no curve and no stored simulation",
    "Team21--OldFile--V2.1.ork": "holds no curve and no stored simulation",
}


def _import(ork: Path, tmp_path: Path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a converted case draws no validation warning either
        return import_ork(ork, tmp_path / f"{ork.stem}.toml", **kw)


def _fixture_with(tmp_path: Path, name: str, old: str, new: str) -> Path:
    """The first fixture with its first ``old`` replaced by ``new``, written as ``name``."""
    text = (DATA / "rocket_with_elliptical_fins.ork").read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def test_the_corpus_is_there():
    assert len(CORPUS) == 17
    assert set(REFUSED) <= {p.name for p in CORPUS}


@pytest.mark.filterwarnings("error::UserWarning")  # nor a warning from validation or flight
@pytest.mark.parametrize("ork", CORPUS, ids=lambda p: p.stem)
def test_every_design_imports_and_flies_or_is_refused_in_one_line(ork, tmp_path, validation):
    from flexrocket import load_case
    from flexrocket.validate import check_case

    if ork.name in REFUSED:
        with pytest.raises(OrkError) as info:
            _import(ork, tmp_path)
        msg = str(info.value)
        assert REFUSED[ork.name] in msg and "\n" not in msg
        assert not list(tmp_path.iterdir())  # nothing half-written
        return
    path, conv = _import(ork, tmp_path)
    assert check_case(path) == []
    design = read_ork(ork)
    sim = select_flight(design).simulation
    m_ref, cg_ref = liftoff_mass_cg(sim)
    case = load_case(path)
    mp = case.model().mass_properties()
    # lift-off mass and CG: within 1 % of the stored first data point (measured: mass within
    # 0.3 %, CG within 0.5 %; docs/openrocket.md lists them per design)
    assert mp.mass == pytest.approx(m_ref, rel=0.01)
    assert mp.cg_station == pytest.approx(cg_ref, rel=0.01)
    where = f"OpenRocket corpus, {ork.stem}"
    validation(f"{where}: lift-off mass", "the stored first data point", mp.mass / m_ref - 1,
               "1 %")
    flight = case.fly()
    s = flight.summary
    ref = sim.summary
    # the mass over the burn (solid, hybrid alike): the stored total mass history within 1 %
    # of the lift-off mass (OpenRocket burns the motor's mass in proportion to its impulse, as
    # flexrocket does; measured within 0.5 %, the hybrids Team21 0.23 % and Jupiter 0.48 %)
    t_ref, m_hist = sim.data["Time"], sim.data["Mass"]
    burn = (t_ref > 0) & (t_ref < s["events"]["burnout"]) & np.isfinite(m_hist)
    ds = flight.dataset
    m_ours = np.interp(t_ref[burn], ds["time"].values, ds["mass_kg"].values)
    assert np.max(np.abs(m_ours - m_hist[burn])) < 0.01 * m_ref
    # the stored flight: within 3 % (measured: apogee −2.9 % to +0.7 %, docs/openrocket.md)
    assert s["reason"] == "apogee"
    assert s["apogee_m"] == pytest.approx(ref["maxaltitude"], rel=0.03)
    assert s["max_speed_mps"] == pytest.approx(ref["maxvelocity"], rel=0.03)
    assert s["apogee_time_s"] == pytest.approx(ref["timetoapogee"], rel=0.03)
    validation(f"{where}: apogee", "the stored flight", s["apogee_m"] / ref["maxaltitude"] - 1,
               "3 %")


def test_the_default_configuration_and_config_by_name_or_id(tmp_path):
    # WERT--Prometheus--2022 has six configurations; the default ("Blue Streak") flies the
    # 7579M1520-P and has the one stored simulation; the others have no stored flight
    ork = DATA / "corpus" / "WERT--Prometheus--2022.ork"
    d = read_ork(ork)
    assert len(d.configurations) == 6 and sum(c.default for c in d.configurations) == 1
    sel = select_flight(d)
    assert (sel.configuration.name, sel.motor.designation) == ("Blue Streak", "7579M1520-P")
    assert sel.simulation.name == "Blue Streak"
    other = next(c for c in d.configurations if not c.default and c.name)
    sel2 = select_flight(d, config=other.name)
    assert sel2.configuration == other and sel2.simulation is None
    assert select_flight(d, config=other.config_id).motor == sel2.motor
    with pytest.raises(OrkError, match="no stored simulation of it: give --motor"):
        _import(ork, tmp_path, config=other.config_id)
    with pytest.raises(OrkError, match="no motor configuration 'nope'"):
        select_flight(d, config="nope")


def test_a_motor_file_finishes_the_case_or_is_refused_at_import(tmp_path):
    # Team21's old file stores no simulation: an .eng (which holds the masses) makes a case
    # that flies; a CSV curve (no masses) is refused at import, saying what to give
    from flexrocket import load_case

    ork = DATA / "corpus" / "Team21--OldFile.ork"
    eng = Path(__file__).parent / "data" / "motors" / "Cesaroni_M1670.eng"
    path, _ = _import(ork, tmp_path, motor_file=str(eng))
    s = load_case(path).fly(rigid=True).summary
    assert s["reason"] == "apogee" and s["apogee_m"] > 100
    csv = tmp_path / "curve.csv"
    csv.write_text("time,thrust\n0,0\n0.1,1000\n2,1000\n2.1,0\n", encoding="utf-8")
    with pytest.raises(OrkError, match="gives no motor masses .* give an .eng file"):
        _import(ork, tmp_path / "x", motor_file=str(csv))


def test_a_relative_motor_file_is_written_relative_to_the_case(tmp_path, monkeypatch):
    # --motor is a path from the working directory; the case file's [motor] file is read from
    # the case file's directory (casefile.flight.parse_motor): the import must write the path
    # from there, so that the case loads from any working directory. The masses are the .eng
    # header's (RASP format: propellant 3.101 kg, loaded 5.231 kg, Cesaroni_M1670.eng)
    from flexrocket import load_case

    ork = DATA / "corpus" / "Team21--OldFile.ork"
    eng = Path(__file__).parent / "data" / "motors" / "Cesaroni_M1670.eng"
    (tmp_path / "motors").mkdir()
    (tmp_path / "motors" / "m.eng").write_text(eng.read_text(encoding="utf-8"),
                                              encoding="utf-8")
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path)
    path, conv = import_ork(ork, Path("cases") / "sub" / "t.toml", motor_file="motors/m.eng")
    assert conv.doc["motor"]["file"] == "../../motors/m.eng"
    monkeypatch.chdir(tmp_path / "elsewhere")
    motor = load_case(tmp_path / path).spec.motor
    assert motor.propellant_mass == pytest.approx(3.101, rel=1e-12)
    assert motor.propellant_mass + motor.case_mass == pytest.approx(5.231, rel=1e-12)
    # an absolute --motor stays as given
    _, conv = import_ork(ork, tmp_path / "abs.toml", motor_file=str(eng))
    assert conv.doc["motor"]["file"] == str(eng)


def test_localized_columns_read_as_the_english_ones():
    # the same design saved with Portuguese column names (Massa., Massa do propelente, …) and
    # with English ones: the same stored lift-off mass, CG and thrust
    pt = select_flight(read_ork(DATA / "corpus" / "EPFL--BellaLui--2020--pt.ork")).simulation
    en = select_flight(read_ork(DATA / "corpus" / "EPFL--BellaLui--2020.ork")).simulation
    assert "Massa." in pt.data and "Massa." not in en.data
    for col in ("Time", "Thrust", "Mass", "Propellant mass", "CG location", "Mach number",
                "Drag coefficient"):
        assert col in pt.data, col
    assert liftoff_mass_cg(pt) == pytest.approx(liftoff_mass_cg(en), rel=1e-9)
    assert np.nanmax(pt.data["Thrust"]) == pytest.approx(np.nanmax(en.data["Thrust"]), rel=1e-6)


def test_bare_auto_radii_take_the_neighbours():
    # OpenRocket 15.03 writes a bare "auto": EPFL's tubes take the nose cone's base radius
    # (OpenRocket's BodyTube.getAutoOuterRadius: the nearest stated radius ahead)
    d = read_ork(DATA / "corpus" / "EPFL--BellaLui--2020.ork")
    nose, *tubes = d.body
    r = nose.number("aftradius")
    assert all(t.number("radius") == r for t in tubes if t.kind == "bodytube")


def test_recovery_devices_are_kept(tmp_path, capsys):
    # Team06's two parachutes as its XML gives them (drogue: C_D 0.97, 0.9144 m, at apogee;
    # main: C_D 2.2, 1.8288 m, at 450 m); a bare "auto" C_D is OpenRocket's default 0.8 and a
    # streamer's automatic C_D its Streamer.getComponentCD
    import io
    import json
    import math
    import zipfile

    from flexrocket.cli import main
    from flexrocket.openrocket.recovery import recovery_devices

    ork = DATA / "corpus" / "Team06.ork"
    drogue, main_ = recovery_devices(read_ork(ork))
    assert (drogue.cd, drogue.event, main_.cd, main_.event, main_.altitude) == \
        (0.97, "apogee", 2.2, "altitude", 450.0)
    assert drogue.area == pytest.approx(math.pi / 4 * 0.9144**2, rel=1e-12)
    assert main(["import-ork", str(ork), "-o", str(tmp_path / "t.toml"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["motor"] == "21062-O3400-IM"
    assert out["simulation"] == "EuRoC 2022-10-15 launch at Santa Margarida Military Camp"
    rec = out["recovery"]
    assert [r["name"] for r in rec] == ["R.1 Drogue chute", "R.2 Main Parachute"]
    assert rec[1]["drag_area"] == pytest.approx(2.2 * math.pi / 4 * 1.8288**2, rel=1e-12)
    xml = zipfile.ZipFile(io.BytesIO(ork.read_bytes())).read("rocket.ork").decode("utf-8")
    auto = tmp_path / "auto.ork"
    auto.write_text(xml.replace("<cd>0.97</cd>", "<cd>auto</cd>").replace(
        "<parachute>", "<streamer><name>S</name><material type=\"surface\" density=\"0.05\">"
        "Mylar</material><striplength>2.0</striplength><stripwidth>0.1</stripwidth>"
        "<cd>auto</cd><deployevent>apogee</deployevent></streamer><parachute>", 1),
        encoding="utf-8")
    devices = recovery_devices(read_ork(auto))
    assert next(r for r in devices if r.name == "R.1 Drogue chute").cd == 0.8
    streamer = next(r for r in devices if r.kind == "streamer")
    assert streamer.cd == pytest.approx(0.034 * (0.05 + 0.025) / 0.105 * 3.0 / 2.0, rel=1e-12)
    assert streamer.area == pytest.approx(0.2)


def test_fin_angles_are_read_in_degrees():
    # Team21 (a hybrid) flies four one-fin sets at 45°, 135°, −135° and −45° (<angleoffset>,
    # degrees in the file: OpenRocket's DocumentConfig reads × π/180); read as radians they
    # scattered the fins and the flight diverged at 2.9 s, rigid too
    from flexrocket.openrocket.convert import design_to_case

    fins = design_to_case(read_ork(DATA / "corpus" / "Team21.ork")).doc["fins"]
    assert sorted(round(np.degrees(f["roll_offset"]), 9) for f in fins) == \
        [-135.0, -45.0, 45.0, 135.0]
    assert all(f["count"] == 1 for f in fins)


def test_launch_lugs_become_protuberances():
    # Team06's two launch lugs (XML: radius 11 mm, thickness 9.5 mm, length 70 mm):
    # [[aero.protuberance]] rows with their dimensions
    from flexrocket.openrocket.convert import design_to_case

    rows = design_to_case(read_ork(DATA / "corpus" / "Team06.ork")).doc["aero"]["protuberance"]
    assert [r["kind"] for r in rows] == ["launch-lug", "launch-lug"]
    for r in rows:
        assert (r["outer_diameter"], r["length"]) == pytest.approx((0.022, 0.07))
        assert r["inner_diameter"] == pytest.approx(0.003, abs=1e-12)


def test_rail_buttons_become_protuberances(tmp_path):
    # two rail buttons injected in the first fixture as OpenRocket 23.09 writes them
    from flexrocket.openrocket.convert import design_to_case

    button = ("<railbutton><name>Buttons</name><instancecount>2</instancecount>"
              "<instanceseparation>0.1</instanceseparation>"
              "<axialoffset method=\"top\">0.02</axialoffset>"
              "<material type=\"bulk\" density=\"1420.0\">Delrin</material>"
              "<outerdiameter>0.0097</outerdiameter><innerdiameter>0.008</innerdiameter>"
              "<height>0.0097</height><baseheight>0.002</baseheight>"
              "<flangeheight>0.002</flangeheight><screwheight>0.0</screwheight></railbutton>")
    ork = _fixture_with(tmp_path, "buttons.ork", "<masscomponent>", button + "<masscomponent>")
    (row,) = design_to_case(read_ork(ork)).doc["aero"]["protuberance"]
    assert (row["kind"], row["count"], row["outer_diameter"], row["inner_diameter"]) == \
        ("rail-button", 2, 0.0097, 0.008)
    assert row["height"] == 0.0097 and row["inner_height"] == pytest.approx(0.0057)


def test_a_multilevel_wind_becomes_the_case_wind_table(tmp_path):
    # OpenRocket 24.12 stores a wind per altitude (<wind model="multilevel">, directions in
    # radians, altitudes above sea level here); the case flies it as its [wind] table
    from flexrocket import load_case

    levels = ('<wind model="multilevel" altituderef="MSL">'
              '<windlevel altitude="100.0" speed="2.0" direction="1.5707963" '
              'standarddeviation="0.2"/>'
              '<windlevel altitude="600.0" speed="8.0" direction="3.1415926" '
              'standarddeviation="0.8"/></wind><windmodeltype>multilevel</windmodeltype>')
    ork = _fixture_with(tmp_path, "levels.ork", "<launchaltitude>0.0</launchaltitude>",
                        "<launchaltitude>100.0</launchaltitude>" + levels)
    path, conv = _import(ork, tmp_path)
    case = load_case(path)
    prof = case.spec.wind.profile
    assert prof.kind == "table"
    np.testing.assert_allclose(prof.heights, [0.0, 500.0])  # above the 100 m site
    np.testing.assert_allclose(prof.speeds, [2.0, 8.0])
    np.testing.assert_allclose(prof.directions, [1.5707963, 3.1415926])
    assert any("2 wind levels" in n for n in conv.notes)
    assert case.fly(rigid=True).summary["reason"] == "apogee"


# Where OpenRocket wrote a value its own rule does not give on loading: Team21's 22.02.beta
# file holds "auto 0.025" (the 25 mm default) for the skirt's connecting tube and the skirt's
# fore radius, behind a 66.5 mm motor section; OpenRocket recomputes them on loading (its
# getters resolve automatic radii from the neighbours), as this reader does.
STALE_AUTO = {("Team21.ork", "Skirt connection", "radius"), ("Team21.ork", "Skirt", "foreradius")}


@pytest.mark.parametrize("name", ["WERT--Prometheus--2022.ork", "Team21.ork",
                                  "../rocket_with_elliptical_fins.ork"])
def test_automatic_radii_follow_openrockets_rule(name, tmp_path):
    # OpenRocket 22 on write an automatic radius with the value it had ("auto 0.025"): the
    # neighbour rule gives the same values (except the stale ones above), and a file written
    # as 15.03 does (a bare "auto") reads the same
    import io
    import zipfile

    from flexrocket.openrocket.reader import AutoValue

    ork = DATA / "corpus" / name
    raw = ork.read_bytes()
    xml = (zipfile.ZipFile(io.BytesIO(raw)).read("rocket.ork") if raw[:2] == b"PK"
           else raw).decode("utf-8")
    written = {}
    for tag, value in re.findall(r"<(radius|foreradius|aftradius)>auto ([0-9.eE+-]+)<", xml):
        written.setdefault(tag, []).append(float(value))
    assert written
    design = read_ork(ork)
    checked = 0
    for c in design.body:
        for key in ("radius", "foreradius", "aftradius"):
            v = c.values.get(key)
            assert not isinstance(v, AutoValue)  # every automatic radius was recomputed
    bare = tmp_path / "bare.ork"
    bare.write_text(re.sub(r">auto [0-9.eE+-]+<", ">auto<", xml), encoding="utf-8")
    resolved = read_ork(bare)
    for a, b in zip(design.body, resolved.body, strict=True):
        for key in ("radius", "foreradius", "aftradius"):
            if key in a.values:
                assert b.values[key] == a.values[key], (a.name, key)
    # against the values OpenRocket wrote, body component by body component
    from xml.etree import ElementTree as ET

    elements = [e for st in ET.fromstring(xml).findall("rocket/subcomponents/stage")
                for e in st.find("subcomponents") if e.tag in ("nosecone", "bodytube",
                                                                "transition")]
    assert len(elements) == len(design.body)
    for c, e in zip(design.body, elements, strict=True):
        for key in ("radius", "foreradius", "aftradius"):
            text = (e.findtext(key) or "").strip()
            if not text.startswith("auto "):
                continue
            value = float(text[5:])
            if (ork.name, c.name, key) in STALE_AUTO:
                assert c.values[key] != pytest.approx(value)
            else:
                assert c.values[key] == pytest.approx(value, rel=1e-12), (c.name, key)
            checked += 1
    assert checked == sum(len(v) for v in written.values())




def test_stage_and_subcomponent_overrides_follow_openrocket(tmp_path):
    # OpenRocket's MassCalculation: an assembly has no mass of its own, so an overridden
    # stage mass sits at its children's CG, and with "overrides subcomponents" (15.03's one
    # flag, or 22.02's …mass and …cg) the children weigh nothing; an overridden CG with the
    # flag moves the whole stage's CG there
    from flexrocket.openrocket.mass import structure_mass

    base = DATA / "rocket_with_elliptical_fins.ork"
    text = base.read_text(encoding="utf-8")
    m0, cg0 = structure_mass(read_ork(base))

    def variant(name: str, tags: str):
        p = tmp_path / name
        p.write_text(text.replace("<name>Sustainer</name>", "<name>Sustainer</name>" + tags, 1),
                     encoding="utf-8")
        return structure_mass(read_ork(p))

    m, cg = variant("legacy.ork", "<overridemass>1.361</overridemass>"
                                  "<overridesubcomponents>true</overridesubcomponents>")
    assert m == pytest.approx(1.361, rel=1e-12) and cg == pytest.approx(cg0, rel=1e-12)
    m, cg = variant("both.ork", "<overridemass>1.361</overridemass><overridecg>0.4</overridecg>"
                                "<overridesubcomponentsmass>true</overridesubcomponentsmass>"
                                "<overridesubcomponentscg>true</overridesubcomponentscg>")
    assert m == pytest.approx(1.361, rel=1e-12) and cg == pytest.approx(0.4, rel=1e-12)
    # without the flag the stage's override adds to its children (OpenRocket's code path)
    m, _ = variant("add.ork", "<overridemass>0.2</overridemass>")
    assert m == pytest.approx(m0 + 0.2, rel=1e-12)
    # and the converted case weighs the override
    p = tmp_path / "legacy.ork"
    from flexrocket.casefile.vehicle import vehicle_from_dict
    from flexrocket.geometry import mass_properties
    from flexrocket.openrocket.convert import design_to_case

    doc = design_to_case(read_ork(p)).doc
    mp = mass_properties(vehicle_from_dict(doc))
    # the zeroed shapes keep the 10 kg/m³ floor: 2.4 g here (0.18 %)
    assert mp.mass == pytest.approx(1.361, rel=0.005)
    assert mp.cg_station == pytest.approx(cg0, rel=0.005)


def test_a_mass_aft_of_the_airframe_is_carried_rigidly():
    # [[point_mass]] off_body: 2 kg 0.3 m aft of the example's airframe. The meshed model's
    # mass properties (Rᵀ M R of its matrices) equal the parametric vehicle's closed-form ones
    # (the point mass at its station: m, m·x and m·d² about the CG), which they would not if
    # the mass were lumped on the aft node (0.3 m off)
    from dataclasses import replace

    from flexrocket import load_case
    from flexrocket.casefile.vehicle import vehicle_from_dict
    from flexrocket.casefile.writer import vehicle_to_dict
    from flexrocket.errors import ConfigError
    from flexrocket.fem.mesher import mesh_vehicle
    from flexrocket.geometry import PointMass, mass_properties

    example = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
    v = load_case(example).spec.vehicle
    far = PointMass("retainer", v.length + 0.3, 2.0, (0.001, 0.002, 0.002), off_body=True)
    v2 = replace(v, point_masses=(*v.point_masses, far))
    # the FE model's change from the added mass against the closed form's change (the rest
    # of the meshed vehicle differs from its closed form by its discretization, 5e-7 here)
    a0, a1 = mesh_vehicle(v).mass_properties(), mesh_vehicle(v2).mass_properties()
    e0, e1 = mass_properties(v), mass_properties(v2)
    assert a1.mass - a0.mass == pytest.approx(2.0, rel=1e-9)
    assert (a1.mass * a1.cg_station - a0.mass * a0.cg_station) == pytest.approx(
        2.0 * far.station, rel=1e-9)
    d_fe = np.diag(a1.inertia_cg)[1:] - np.diag(a0.inertia_cg)[1:]
    d_exact = np.diag(e1.inertia_cg)[1:] - np.diag(e0.inertia_cg)[1:]
    np.testing.assert_allclose(d_fe, d_exact, rtol=1e-5)
    doc = vehicle_to_dict(v2)
    assert doc["point_mass"][-1]["off_body"] is True  # written back
    doc["point_mass"][-1].pop("off_body")
    with pytest.raises(ConfigError, match="set off_body = true"):
        vehicle_from_dict(doc)


def test_unrun_and_outdated_simulations_and_zero_length_tubes(tmp_path):
    # a simulation never run (no flight data) is passed over for one that was; an outdated one
    # is used and said so; a zero-length body tube is left out, said so
    from flexrocket.openrocket.convert import design_to_case

    text = (DATA / "rocket_with_elliptical_fins.ork").read_text(encoding="utf-8")
    head, rest = text.split('<simulation status="uptodate">', 1)
    unrun = ('<simulation status="new"><name>Not run</name><conditions><configid>'
             + re.search(r"<configid>([^<]+)</configid>", rest).group(1)
             + "</configid></conditions></simulation>")
    ork = tmp_path / "sims.ork"
    ork.write_text(head + unrun + '<simulation status="outdated">' + rest, encoding="utf-8")
    d = read_ork(ork)
    assert [s.has_data for s in d.simulations] == [False, True]
    sel = select_flight(d)
    assert sel.simulation.name == d.simulations[1].name
    conv = design_to_case(d)
    assert any("is outdated" in n for n in conv.notes)
    with pytest.raises(OrkError, match="was never run"):
        select_flight(d, simulation=0)
    tube = ("<bodytube><name>Nothing</name><material type=\"bulk\" density=\"680.0\">"
            "Cardboard</material><length>0.0</length><thickness>0.001</thickness>"
            "<radius>auto</radius></bodytube>")
    conv = design_to_case(read_ork(_fixture_with(tmp_path, "zero.ork", "<transition>",
                                                 tube + "<transition>")))
    assert any("'Nothing': of zero length, left out" in n for n in conv.notes)


def test_the_wind_direction_15_03_did_not_store_is_read_off_the_drift():
    # 15.03 stores the mean wind's speed, not its direction. Where the design launched into the
    # wind (15.03's default: Team07, Team17, rod toward 90°) the descent drifts toward 270° at
    # the wind's speed, so the wind came from the rod's direction; Team06's two runs had other
    # winds (from the south and from the west, to 0.05°), which is why flying them into the
    # wind missed their apogees by −1 % and −8 %
    import math

    from flexrocket.openrocket.storedsim import descent_drift_direction

    def drift(sim):
        return descent_drift_direction(sim, sim.conditions["windaverage"])

    for name in ("Team07.ork", "Team17.ork"):
        sim = select_flight(read_ork(DATA / "corpus" / name)).simulation
        rod = math.radians(sim.conditions["launchroddirection"])
        assert math.degrees(abs(drift(sim) - rod)) < 5.0
    runs = read_ork(DATA / "corpus" / "Team06.ork").simulations
    assert [math.degrees(drift(s)) for s in runs] == \
        [pytest.approx(180.0, abs=0.05), pytest.approx(270.0, abs=0.05)]
    # EPFL's descent drifts at 22 m/s in a 2 m/s wind (a fast, tumbling descent): not the
    # wind's speed, so not read as its direction
    assert drift(select_flight(read_ork(DATA / "corpus" / "EPFL--BellaLui--2020.ork"))
                 .simulation) is None


def test_tube_fins_are_flown(tmp_path):
    # six tube fins with OpenRocket's automatic radius (touching neighbours:
    # R sin(π/6)/(1 − sin(π/6)) = R on a body of radius R), as 23.09 writes them, on the
    # fixture's last tube (radius 25 mm): an [[aero.protuberance]] row, their mass a point mass,
    # and the case flies
    import math

    from flexrocket import load_case
    from flexrocket.openrocket.convert import design_to_case

    tubes = ("<tubefinset><name>Tubes</name><axialoffset method=\"bottom\">0.0</axialoffset>"
             "<material type=\"bulk\" density=\"680.0\">Cardboard</material>"
             "<fincount>6</fincount><radius>auto</radius><length>0.1</length>"
             "<thickness>0.001</thickness></tubefinset>")
    ork = _fixture_with(tmp_path, "tubes.ork", "</ellipticalfinset>",
                        "</ellipticalfinset>" + tubes)
    d = read_ork(ork)
    conv = design_to_case(d)
    (row,) = [r for r in conv.doc["aero"]["protuberance"] if r["kind"] == "tube-fins"]
    s = math.sin(math.pi / 6)
    assert row["outer_diameter"] == pytest.approx(2 * 0.025 * s / (1 - s), rel=1e-12)
    assert row["inner_diameter"] == pytest.approx(row["outer_diameter"] - 0.002, rel=1e-12)
    assert (row["count"], row["length"]) == (6, 0.1)
    assert any("tube fins: their lift" in n for n in conv.notes)
    path, _ = _import(ork, tmp_path)
    assert load_case(path).fly(rigid=True).summary["reason"] == "apogee"


def test_fin_sets_weigh_their_profile_tab_and_fillets(tmp_path):
    # OpenRocket's FinSet.calculateCM: each fin's plate × its cross-section's relative volume
    # (airfoil 0.85), plus its tab, plus two root fillets of the fillet material; the fillet's
    # cross-section against a grid count of the region it fills
    import math

    from flexrocket.openrocket.mass import component_masses, fillet_area

    extra = ("<crosssection>airfoil</crosssection><tabheight>0.01</tabheight>"
             "<tablength>0.05</tablength><filletradius>0.004</filletradius>"
             "<filletmaterial type=\"bulk\" density=\"1200.0\">Epoxy</filletmaterial>")
    text = (DATA / "rocket_with_elliptical_fins.ork").read_text(encoding="utf-8")
    plain = next(p for p in component_masses(read_ork(DATA / "rocket_with_elliptical_fins.ork"))
                 if p.component.kind == "ellipticalfinset")
    fin = text[text.index("<ellipticalfinset>"):text.index("</ellipticalfinset>")]
    assert "<crosssection>" in fin
    new_fin = re.sub(r"<(crosssection|tabheight|tablength|filletradius|filletmaterial)\b[^>]*>"
                     r"[^<]*</\1>", "", fin) + extra
    ork = tmp_path / "fins.ork"
    ork.write_text(text.replace(fin, new_fin, 1), encoding="utf-8")
    heavy = next(p for p in component_masses(read_ork(ork))
                 if p.component.kind == "ellipticalfinset")
    c = heavy.component
    n, t, rho, R = 4, 0.003, 680.0, 0.025
    area = math.pi / 4 * 0.09 * 0.08
    want = n * (rho * t * (0.85 * area + 0.01 * 0.05) + 1200.0 * 0.09 * fillet_area(0.004, R))
    assert heavy.mass == pytest.approx(want, rel=1e-9)
    assert plain.mass == pytest.approx(n * rho * t * area * (1.0 if "square" in fin else 0.99),
                                       rel=1e-9)
    # the fillet: between the body circle (R), the fin's face and the fillet circle (radius r
    # centred r off the face, tangent to the body): one side, on a grid
    r = 0.004
    xs, ys = np.meshgrid(np.linspace(0, r, 1500), np.linspace(R - r, R + r, 1500))
    centre_y = math.sqrt((R + r) ** 2 - r * r)
    in_fillet = ((np.hypot(xs, ys) > R) & (np.hypot(xs - r, ys - centre_y) > r)
                 & (ys < centre_y) & (ys * r - xs * centre_y >= 0))  # below the centre, O–F line
    cell = r / 1499 * 2 * r / 1499
    assert fillet_area(r, R) == pytest.approx(2 * in_fillet.sum() * cell, rel=0.03)
    assert c.values["filletdensity"] == 1200.0


def test_fins_past_the_airframe_are_refused_in_one_line(tmp_path):
    from flexrocket.openrocket.convert import design_to_case

    text = (DATA / "rocket_with_elliptical_fins.ork").read_text(encoding="utf-8")
    fin = text[text.index("<ellipticalfinset>"):text.index("</ellipticalfinset>")]
    moved = re.sub(r"<axialoffset method=\"(\w+)\">[^<]*</axialoffset>",
                   '<axialoffset method="bottom">0.03</axialoffset>', fin)
    moved = re.sub(r"<position type=\"(\w+)\">[^<]*</position>",
                   '<position type="bottom">0.03</position>', moved)
    ork = tmp_path / "past.ork"
    ork.write_text(text.replace(fin, moved, 1), encoding="utf-8")
    with pytest.raises(OrkError, match=r"root chord ends 30\.0 mm aft of the airframe") as info:
        design_to_case(read_ork(ork))
    assert "\n" not in str(info.value)


def test_fins_counted_as_24_12_writes_them(tmp_path):
    # OpenRocket 24.12 no longer writes <fincount>: the fin set's <instancecount> says it
    from flexrocket.openrocket.convert import design_to_case

    text = (DATA / "rocket_with_elliptical_fins.ork").read_text(encoding="utf-8")
    assert "<instancecount>4</instancecount>" in text and "<fincount>4</fincount>" in text
    ork = tmp_path / "v24.ork"
    ork.write_text(text.replace("<fincount>4</fincount>", "", 1), encoding="utf-8")
    (fins,) = design_to_case(read_ork(ork)).doc["fins"]
    assert fins["count"] == 4


@pytest.mark.parametrize("name", ["Anonymous--Alpha.ork", "Team06.ork", "Team07.ork",
                                  "Team15.ork", "Team17.ork", "Team21.ork",
                                  "ProjetoJupiter--Valetudo--2019.ork",
                                  "WERT--Prometheus--2022.ork"])
def test_the_descent_against_openrockets_stored_descent(name, tmp_path, validation):
    # the .ork's parachutes and streamers fly as [[recovery]]: the descent rate on the main,
    # between 200 m and 10 m above the site (the median: OpenRocket's stored descent is
    # turbulent), against the stored flight's. In the standard atmosphere both agree within
    # 1 % (measured 0.0-0.6 %); the stored runs of Jupiter and WERT flew a hot day
    # (OpenRocket's ISA through 301 K and 306 K at their sites), which the case does not: the
    # header says so, and the descent in the thinner air was 2.6 % and 3.9 % faster
    from flexrocket import load_case

    ork = DATA / "corpus" / name
    path, conv = _import(ork, tmp_path)
    assert conv.doc["recovery"]
    sim = select_flight(read_ork(ork)).simulation
    f = load_case(path).fly(rigid=True)
    h, vz, t = sim.data["Altitude"], sim.data["Vertical velocity"], sim.data["Time"]
    ref = -np.median(vz[(h > 10) & (h < 200) & (t > sim.summary["timetoapogee"])])
    d = f.descent
    low = (d.position[:, 2] > 10) & (d.position[:, 2] < 200)
    ours = -np.median(d.velocity[low, 2])
    if sim.conditions.get("atmosphere") == "extendedisa":
        assert any("is not applied; the standard atmosphere is flown" in n for n in conv.notes)
        assert 0.94 * ref < ours < ref
        return
    assert ours == pytest.approx(ref, rel=0.01)
    assert f.summary["landing_time_s"] == pytest.approx(sim.summary["flighttime"], rel=0.03)
    validation(f"OpenRocket corpus, {ork.stem}: descent rate", "the stored descent",
               ours / ref - 1, "1 %")
