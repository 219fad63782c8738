"""OpenRocket designs (`openrocket`): the fixture `rocket_with_elliptical_fins.ork`
(OpenRocket 23.09, RocketSerializer's example; tests/data/SOURCES.md) read, weighed, converted
and flown against the design's own stored simulation and RocketSerializer's independent
reading (its `parameters.json` and `thrust_source.csv`)."""

from __future__ import annotations

import json
import math
import zipfile

import numpy as np
import pytest

from flexrocket.cli import main
from flexrocket.openrocket.convert import design_to_case, import_ork
from flexrocket.openrocket.mass import component_masses, fin_planform, structure_mass
from flexrocket.openrocket.reader import OrkError, read_ork
from flexrocket.openrocket.storedsim import (
    drag_table,
    liftoff_mass_cg,
    motor_masses,
    thrust_curve,
)


@pytest.fixture(scope="module")
def ork(fixtures):
    return fixtures / "openrocket" / "rocket_with_elliptical_fins.ork"


@pytest.fixture(scope="module")
def design(ork):
    return read_ork(ork)


@pytest.fixture(scope="module")
def params(fixtures):
    return json.loads((fixtures / "openrocket" /
                       "rocket_with_elliptical_fins.parameters.json").read_text())


def test_components_dimensions_and_materials(design, params):
    # SOURCES.md and RocketSerializer's parameters.json
    assert design.version == "1.9" and design.creator == "OpenRocket 23.09"
    assert design.name == "Rocket example with Elliptical Fins"
    kinds = [c.kind for c in design.body]
    assert kinds == ["nosecone", "bodytube", "transition", "bodytube", "transition", "bodytube"]
    assert [round(c.length, 6) for c in design.body] == [0.15, 0.05, 0.025, 0.2, 0.11, 0.2]
    assert design.length == pytest.approx(0.735, abs=1e-12)
    nose = design.body[0]
    assert nose.values["shape"] == "ogive" and nose.number("aftradius") == 0.025
    tails = params["tails"]
    for c, key in zip([design.body[2], design.body[4]], ("0", "1"), strict=True):
        assert c.start == pytest.approx(tails[key]["position"], abs=1e-12)
        assert c.number("foreradius") == pytest.approx(tails[key]["top_radius"])
        assert c.number("aftradius") == pytest.approx(tails[key]["bottom_radius"])
    fin = next(c for c in design.components() if c.kind == "ellipticalfinset")
    ef = params["elliptical_fins"]["0"]
    assert fin.start == pytest.approx(ef["position"], abs=1e-12)
    assert (fin.number("fincount"), fin.length, fin.number("height"), fin.number("thickness")) \
        == (4, ef["root_chord"], ef["span"], 0.003)
    assert {c.material.name for c in design.components() if c.material} == {"Cardboard"}
    assert {c.material.density for c in design.components() if c.material} == {680.0}
    (m,) = design.motors
    assert (m.designation, m.manufacturer, m.diameter, m.delay) == ("G66-LR", "Loki Research",
                                                                    0.038, 5.0)
    assert m.length == pytest.approx(0.1222, abs=1e-6)
    assert design.unsupported() == []


def test_liftoff_mass_and_cg_against_the_stored_simulation(design, params):
    # the stored simulation's first data point: 0.509 kg, CG 0.515 m (SOURCES.md); the motor
    # at its mount's aft end, its loaded mass from the stored "Motor mass"
    sim = design.simulations[0]
    m_s, cg_s = structure_mass(design)
    loaded, empty = motor_masses(sim, m_s)
    mot = design.motors[0]
    cg_motor = mot.aft_station - mot.length / 2
    m = m_s + loaded
    cg = (m_s * cg_s + loaded * cg_motor) / m
    m_ref, cg_ref = liftoff_mass_cg(sim)
    assert (m_ref, cg_ref) == (0.509, 0.515)
    assert m == pytest.approx(m_ref, rel=0.01)
    assert cg == pytest.approx(cg_ref, rel=0.01)
    # RocketSerializer's dry rocket (motor case included, no propellant): 0.437 kg, CG 0.489 m
    m_dry = m_s + empty
    assert m_dry == pytest.approx(params["rocket"]["mass"], rel=0.01)
    assert (m_s * cg_s + empty * cg_motor) / m_dry == pytest.approx(
        params["rocket"]["center_of_mass_without_propellant"], rel=0.01)


def test_thrust_curve_is_the_stored_one(design, fixtures):
    # RocketSerializer takes the curve from the same column: its thrust_source.csv
    t, f = thrust_curve(design.simulations[0])
    ref = np.loadtxt(fixtures / "openrocket" / "rocket_with_elliptical_fins.thrust_source.csv",
                     delimiter=",")
    np.testing.assert_allclose(np.interp(ref[:, 0], t, f), ref[:, 1], rtol=1e-12)
    assert np.trapezoid(f, t) == pytest.approx(np.trapezoid(ref[:, 1], ref[:, 0]), rel=0.01)


def test_elliptical_fin_is_carried_over_exactly(design):
    fin = next(c for c in design.components() if c.kind == "ellipticalfinset")
    area, xc = fin_planform(fin)
    assert area == pytest.approx(math.pi / 4 * 0.09 * 0.08, rel=1e-12)  # π/4 c_r s
    assert xc == pytest.approx(0.045, rel=1e-12)
    conv = design_to_case(design)
    f = conv.doc["fins"][0]
    assert (f["planform"], f["root_chord"], f["span"]) == ("elliptical", 0.09, 0.08)
    from flexrocket.casefile.vehicle import vehicle_from_dict

    v = vehicle_from_dict(conv.doc)
    # its equivalent trapezoid (for the trapezoid-only models) keeps area and centroid
    fs = v.fins[0]
    assert fs.planform_area() == pytest.approx(area, rel=1e-12)
    cr, ct, sw = fs.root_chord, fs.tip_chord, fs.sweep
    assert (sw * (cr + 2 * ct) + cr * cr + cr * ct + ct * ct) / (3 * (cr + ct)) == \
        pytest.approx(xc, rel=1e-12)
    # the transitions are exact: conical body sections from fore to aft diameter
    tr = [b for b in conv.doc["body"] if "aft_diameter" in b]
    assert [(b["outer_diameter"], b["aft_diameter"]) for b in tr] == [(0.05, 0.03), (0.03, 0.05)]


def test_converted_case_weighs_what_openrocket_weighs(ork, tmp_path):
    from flexrocket import load_case

    path, conv = import_ork(ork, tmp_path / "rocket.toml")
    case = load_case(path)
    mp = case.model().mass_properties()  # the FE model, the motor's masses attached
    assert mp.mass == pytest.approx(0.509, rel=0.01)  # measured 0.5085 kg
    assert mp.cg_station == pytest.approx(0.515, rel=0.01)  # measured 0.5150 m
    text = path.read_text()
    assert text.startswith("# flexrocket case converted from")
    assert "#   - material 'Cardboard'" in text  # the approximations head the file


def test_flight_matches_the_stored_simulation(ork, tmp_path):
    # the stored simulation (SOURCES.md): apogee 662.045 m, max speed 181.876 m/s, apogee at
    # 9.735 s; flown here with its own thrust and drag, within 2 % (measured: +0.99 %,
    # +0.77 %, −0.07 %; the stored run had a 2 m/s wind this one does not)
    from flexrocket import load_case

    path, _ = import_ork(ork, tmp_path / "rocket.toml")
    s = load_case(path).fly().summary
    assert s["apogee_m"] == pytest.approx(662.045, rel=0.02)
    assert s["max_speed_mps"] == pytest.approx(181.876, rel=0.02)
    assert s["apogee_time_s"] == pytest.approx(9.735, rel=0.02)


def test_drag_table_from_the_stored_run(design):
    dt = drag_table(design.simulations[0])
    assert dt.mach[0] == 0.0 and dt.mach[-1] == pytest.approx(4.0)
    assert np.all(np.diff(dt.mach) > 0)
    sim = design.simulations[0]
    mach, cd, thrust = (sim.data[k] for k in ("Mach number", "Drag coefficient", "Thrust"))
    for on, table in ((thrust > 0, dt.cd_power_on), (thrust <= 0, dt.cd_power_off)):
        ok = on & np.isfinite(cd) & (mach > 0.05)
        err = np.interp(mach[ok], dt.mach, table) / cd[ok] - 1
        assert np.median(np.abs(err)) < 0.02  # the table is the stored run's own drag


def test_every_command_takes_the_ork(ork, capsys):
    assert main(["validate", str(ork)]) == 0
    capsys.readouterr()
    assert main(["aero", str(ork), "--mach", "0.3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["total"]["cn_alpha_per_rad"][0] > 0
    assert main(["model", str(ork), "--json"]) == 0
    # the model as flown, motor included: OpenRocket's stored run starts at 0.509 kg
    # (SOURCES.md); the vehicle alone was 0.2585 kg, which `model` reported before issue 24
    assert json.loads(capsys.readouterr().out)["mass_kg"] == pytest.approx(0.509, rel=0.01)


def test_cli_import_ork(ork, tmp_path, capsys):
    assert main(["import-ork", str(ork), "-o", str(tmp_path / "r.toml"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["case"].endswith("r.toml") and out["approximations"]
    assert all((tmp_path / f).exists() for f in ("r.toml", "r_thrust.csv", "r_drag.csv"))


def test_malformed_designs_get_clear_errors(ork, tmp_path):
    text = ork.read_text(encoding="utf-8")
    cut = tmp_path / "cut.ork"
    cut.write_text(text[: len(text) // 3], encoding="utf-8")
    with pytest.raises(OrkError, match="cut.ork: not well-formed XML"):
        read_ork(cut)
    bad = tmp_path / "bad.ork"
    bad.write_text(text.replace("<thickness>0.003</thickness>",
                                "<thickness>thin</thickness>", 1)
                   .replace("<rootchord>0.09</rootchord>", "<rootchord>x</rootchord>"),
                   encoding="utf-8")
    with pytest.raises(OrkError, match="ellipticalfinset 'Elliptical Fin Set'"):
        read_ork(bad)
    z = tmp_path / "empty.ork"
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("readme.txt", "nothing")
    with pytest.raises(OrkError, match="without a rocket.ork"):
        read_ork(z)
    zz = tmp_path / "zipped.ork"
    with zipfile.ZipFile(zz, "w") as zf:
        zf.writestr("rocket.ork", text)
    assert read_ork(zz).length == pytest.approx(0.735)
    pod = tmp_path / "pod.ork"
    pod.write_text(text.replace("<masscomponent>", "<podset><name>Side pod</name></podset>"
                                "<masscomponent>", 1), encoding="utf-8")
    d = read_ork(pod)
    assert d.unsupported() == ["podset 'Side pod'"]
    # refused at import, in one line naming the component and the reason
    with pytest.raises(OrkError, match=r"podset 'Side pod': pods and parallel boosters are not "
                                       r"modelled$"):
        design_to_case(d)
    ring = tmp_path / "ring.ork"
    ring.write_text(text.replace("<masscomponent>", "<ringtail><name>Ring</name>"
                                 "</ringtail><masscomponent>", 1), encoding="utf-8")
    assert any("ringtail 'Ring': not modelled" in n
               for n in design_to_case(read_ork(ring)).notes)


def test_component_masses_are_listed(design):
    parts = {p.component.kind: p for p in component_masses(design)}
    assert parts["masscomponent"].mass == 0.095
    assert parts["masscomponent"].cg == pytest.approx(0.15 + 0.025 / 2)
    # the fins: 4 × ρ t π/4 c_r s
    assert parts["ellipticalfinset"].mass == pytest.approx(
        4 * 680 * 0.003 * math.pi / 4 * 0.09 * 0.08, rel=1e-12)


def test_own_drag_against_the_stored_drag(ork, tmp_path, validation):
    # Flown with flexrocket's own estimator instead of the stored drag (the fins' square
    # cross-section carried over as [aero] fin_profile, the "normal" finish as its roughness),
    # the flight matches the stored one within 1 % (measured +0.75 %, +0.67 %, −0.21 %):
    # the base drag (TD eq. 3.86 in both), the pressure drag (the square fin edges with
    # OpenRocket's span-averaged leading-edge sweep, the transitions) and the roughness-
    # limited friction (TD eq. 3.80) each agree with the stored breakdown.
    from flexrocket import load_case
    from flexrocket.aero.estimator import estimate

    path, _ = import_ork(ork, tmp_path / "rocket.toml")
    own = tmp_path / "own.toml"
    own.write_text(path.read_text().replace('drag = "rocket_drag.csv"\n', ""))
    case = load_case(own)
    a = case.spec.aero
    assert a.drag is None and a.fin_profile == "square" and a.roughness == 60e-6
    s = case.fly().summary
    for key, ref in (("apogee_m", 662.045), ("max_speed_mps", 181.876),
                     ("apogee_time_s", 9.735)):
        assert s[key] == pytest.approx(ref, rel=0.02)
        validation(f"OpenRocket import, own drag: {key}", f"the stored flight: {ref:g}",
                   s[key] / ref - 1, "2 %")
    e = estimate(case.vehicle, [0.3], moment_reference=0.5, density=1.2,
                 speed_of_sound=340.0, dynamic_viscosity=1.8e-5, fin_profile="square",
                 roughness=a.roughness)
    sim = read_ork(ork).simulations[0]
    m = sim.data["Mach number"]
    sel = (m > 0.28) & (m < 0.32)
    base_ork = float(np.nanmedian(sim.data["Base drag coefficient"][sel]))
    assert float(e.breakdown["base"][0]) == pytest.approx(base_ork, rel=0.01)
    press_ork = float(np.nanmedian(sim.data["Pressure drag coefficient"][sel]))
    press = float(e.breakdown["fin_pressure"][0] + e.breakdown["boattail"][0]
                  + e.breakdown["nose_pressure"][0])
    assert press == pytest.approx(press_ork, rel=0.02)
    validation("OpenRocket import: pressure drag at Mach 0.3", "the .ork's stored simulation",
               press / press_ork - 1, "2 %")
    fric_ork = float(np.nanmedian(sim.data["Friction drag coefficient"][sel]))
    fric = float(e.breakdown["friction_body"][0] + e.breakdown["friction_fins"][0])
    assert fric == pytest.approx(fric_ork, rel=0.02)
    validation("OpenRocket import: friction drag at Mach 0.3", "the .ork's stored simulation",
               fric / fric_ork - 1, "2 %")
    validation("OpenRocket import: base drag at Mach 0.3", "the .ork's stored simulation",
               float(e.breakdown["base"][0]) / base_ork - 1, "1 %")


def test_rail_buttons_and_launch_lugs_are_weighed(ork, tmp_path):
    # injected into the fixture's first body tube: two rail buttons (OpenRocket's RailButton
    # volume: base + flange discs of the outer diameter, the waist of the inner, a screw cap)
    # and a launch lug (an annulus), both of the design's cardboard
    text = ork.read_text(encoding="utf-8")
    extra = ("<railbutton><name>RB</name><material type=\"bulk\" density=\"1000.0\">Delrin"
             "</material><position type=\"top\">0.01</position><outerdiameter>0.01"
             "</outerdiameter><innerdiameter>0.006</innerdiameter><height>0.008</height>"
             "<baseheight>0.002</baseheight><flangeheight>0.002</flangeheight><screwheight>"
             "0.001</screwheight><instancecount>2</instancecount><instanceseparation>0.02"
             "</instanceseparation></railbutton>"
             "<launchlug><name>LL</name><material type=\"bulk\" density=\"680.0\">Cardboard"
             "</material><position type=\"top\">0.0</position><length>0.03</length>"
             "<radius>0.003</radius><thickness>0.0005</thickness></launchlug>")
    p = tmp_path / "buttons.ork"
    p.write_text(text.replace("<masscomponent>", extra + "<masscomponent>", 1),
                 encoding="utf-8")
    parts = {c.component.kind: c for c in component_masses(read_ork(p))}
    vol = math.pi * 0.005**2 * 0.004 + math.pi * 0.003**2 * 0.004 + 2 / 3 * math.pi * 0.005**2 \
        * 0.001
    assert parts["railbutton"].mass == pytest.approx(2 * 1000 * vol, rel=1e-12)
    assert parts["launchlug"].mass == pytest.approx(
        680 * math.pi * (0.003**2 - 0.0025**2) * 0.03, rel=1e-12)


def test_stability_sweep_of_the_converted_design(ork):
    # a case with a drag table gives every fin component its own table: the sweep's check
    # against fresh reductions must still find one table per fin set
    from flexrocket import load_case

    res = load_case(ork).sweep([1e-3, 3e-3], [0.8, 1.2], models="detailed")
    assert np.all(np.isfinite(res.sigma["detailed"]))
    assert res.basis_check and all(np.isfinite(c["sigma_fresh"]) for c in res.basis_check)


def test_a_massless_part_weighs_nothing_and_a_massless_structure_is_refused(ork, tmp_path):
    # OpenRocket accepts a zero wall and a zero density (a part without mass, reader's
    # OrkComponent.thickness): such a nose cone weighs 0 and the rest of the design is
    # untouched, so the structure is the original's less the nose's own mass (same shells,
    # same formulas: equal to rounding)
    text = ork.read_text(encoding="utf-8")
    nose_wall = "<thickness>0.002</thickness>"  # the nose cone's, the first in the file
    nose_rho = 'density="680.0">Cardboard'  # the nose cone's material, the first in the file
    assert text.index(nose_wall) < text.index("<bodytube>")
    assert text.index(nose_rho) < text.index("<bodytube>")
    base = component_masses(read_ork(ork))
    assert base[0].component.kind == "nosecone" and base[0].mass > 0
    m0, _ = structure_mass(read_ork(ork))
    for name, old, new in (("wall.ork", nose_wall, "<thickness>0.0</thickness>"),
                           ("rho.ork", nose_rho, 'density="0.0">Cardboard')):
        path = tmp_path / name
        path.write_text(text.replace(old, new, 1), encoding="utf-8")
        parts = component_masses(read_ork(path))
        assert parts[0].component.kind == "nosecone" and parts[0].mass == 0.0
        assert math.isfinite(parts[0].cg)
        assert [p.mass for p in parts[1:]] == pytest.approx([p.mass for p in base[1:]],
                                                            rel=1e-12)
        m, cg = structure_mass(read_ork(path))
        assert m == pytest.approx(m0 - base[0].mass, rel=1e-12)
        assert math.isfinite(cg)
    # every part massless (all densities and the mass component's mass zero): no CG, refused
    # in one line naming the file
    none = tmp_path / "massless.ork"
    none.write_text(text.replace('density="680.0"', 'density="0.0"')
                    .replace("<mass>0.095</mass>", "<mass>0.0</mass>"), encoding="utf-8")
    with pytest.raises(OrkError, match=r"massless\.ork: the structure weighs nothing"):
        structure_mass(read_ork(none))


def test_stored_conditions_are_read_without_an_elements_truth_value(ork):
    # Python 3.12 deprecates an XML element's truth value (the ElementTree docs: "Testing the
    # truth value of an Element emits DeprecationWarning"; an element without children is
    # falsy): the reader must test for None. An element class that warns as 3.12's does makes
    # the check independent of the running Python; the conditions are the fixture's own
    # (<launchrodlength>1.0</launchrodlength>, <windaverage>2.0</windaverage>)
    import warnings
    from xml.etree import ElementTree as ET

    from flexrocket.openrocket.reader import _simulation

    class Element(ET.Element):
        def __bool__(self):
            warnings.warn("Testing an element's truth value", DeprecationWarning, stacklevel=2)
            return len(self) != 0

    def parse(xml: str) -> ET.Element:
        parser = ET.XMLParser(target=ET.TreeBuilder(element_factory=Element))
        parser.feed(xml)
        return parser.close()

    root = parse(ork.read_text(encoding="utf-8"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sim = _simulation(root.find("simulations/simulation"), "x")
        bare = _simulation(parse("<simulation><name>bare</name><conditions/></simulation>"),
                           "x")
    assert sim.conditions["launchrodlength"] == pytest.approx(1.0, abs=0)
    assert sim.conditions["windaverage"] == pytest.approx(2.0, abs=0)
    assert bare.name == "bare" and bare.conditions == {}
