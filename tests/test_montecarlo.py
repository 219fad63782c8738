"""Monte Carlo dispersion (flexrocket.montecarlo, flexrocket.dispersion).

References: reproducibility (the same seeded runs whatever the executor); a linear response
(thrust scale only, a small σ): the apogee's spread equals the finite-difference sensitivity
times the input's spread, run by run; the landing ellipses of points drawn from a known
2-D normal (its covariance's axes).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from flexrocket.dispersion import draw, parse_dispersion
from flexrocket.errors import ConfigError
from flexrocket.montecarlo import Dispersion, montecarlo
from rocketpy_spec import without_recovery

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"


def _case(tmp_path, dispersion: str, recovery: bool = False) -> Path:
    """The example with ``dispersion`` for its own and, with ``recovery``, one parachute."""
    text = without_recovery(EXAMPLE.read_text(encoding="utf-8")).replace(
        'file = "motors/', f'file = "{EXAMPLE.parent}/motors/')
    if recovery:
        text += '\n[[recovery]]\nname = "main"\ncd_s = 6.0\ntrigger = "apogee"\nlag = 1.0\n'
    path = tmp_path / "mc.toml"
    path.write_text(text + "\n[dispersion]\n" + dispersion, encoding="utf-8")
    return path


def test_draws_are_seeded_per_run():
    seed, dists = parse_dispersion({"seed": 3, "thrust_scale": {"normal": [1.0, 0.02]},
                                    "azimuth": {"uniform": ["80 deg", "100 deg"]},
                                    "wind_speed": {"triangular": [0, 2, 6]},
                                    "lag": {"choice": [0.5, 1.0]}})
    assert seed == 3 and [d.name for d in dists] == ["thrust_scale", "azimuth", "wind_speed",
                                                      "lag"]
    a, b = draw(dists, 3, 5), draw(dists, 3, 5)
    assert a == b != draw(dists, 3, 6)
    assert math.radians(80) <= a["azimuth"] <= math.radians(100)
    assert a["lag"] in (0.5, 1.0)
    for bad, msg in (({"thrust_scale": {"gauss": [1, 0.1]}}, "expected one of"),
                     ({"thrust_scale": {"normal": [1]}}, "expected 2 values"),
                     ({"elevation": {"uniform": ["85 deg", "80 deg"]}}, "low < high"),
                     # numpy's triangular needs left <= mode <= right and left < right: both
                     # orderings must fail here, naming the input, not at draw time in numpy
                     ({"wind_speed": {"triangular": [2, 1, 0]}},
                      r"dispersion\.wind_speed\.triangular: expected low <= mode <= high"),
                     ({"wind_speed": {"triangular": [1, 1, 1]}}, "and low < high"),
                     ({"wind_speed": {"triangular": [0, 3, 2]}}, "low <= mode <= high"),
                     ({"fin_colour": {"normal": [1, 0.1]}}, "unknown key")):
        with pytest.raises(ConfigError, match=msg):
            parse_dispersion(bad)


def test_a_linear_response_spreads_as_its_sensitivity(tmp_path, validation):
    # thrust scale only, σ = 0.5 %: every run's apogee on the line through the nominal flight
    # with the finite-difference slope dA/ds (central, ±1 %), so the spreads agree
    from flexrocket import load_case
    from flexrocket.montecarlo import variant

    path = _case(tmp_path, 'seed = 11\nthrust_scale = {normal = [1.0, 0.005]}\n')
    res = montecarlo(path, 16, rigid=True)
    assert res.n_runs == 16 and not any(res.errors)
    base = load_case(path)
    hi = variant(base, {"thrust_scale": 1.01}).fly(rigid=True).summary["apogee_m"]
    lo = variant(base, {"thrust_scale": 0.99}).fly(rigid=True).summary["apogee_m"]
    mid = base.fly(rigid=True).summary["apogee_m"]
    slope = (hi - lo) / 0.02
    s = res.inputs["thrust_scale"]
    pred = mid + slope * (s - 1.0)
    np.testing.assert_allclose(res.outputs["apogee_m"], pred, rtol=2e-3)
    ratio = np.std(res.outputs["apogee_m"]) / (abs(slope) * np.std(s))
    assert ratio == pytest.approx(1.0, abs=0.03)
    validation("dispersion: apogee spread over a linear input", "sensitivity × σ_input",
               ratio - 1, "3 %")


def test_the_runs_do_not_depend_on_the_executor(tmp_path, capsys):
    from flexrocket.cli import main

    path = _case(tmp_path, 'seed = 2\nelevation = {normal = ["84 deg", "1 deg"]}\n'
                 'wind_speed = {uniform = [0, 8]}\nwind_direction = {uniform = [0, 360]}\n'
                 'cd_s_scale = {normal = [1.0, 0.1]}\n', recovery=True)
    a = montecarlo(path, 4, rigid=True)
    executors = ["processes:2"]
    try:
        import dask.distributed  # noqa: F401 (a test extra)

        executors.append("dask-local:2")
    except ImportError:
        pass
    for ex in executors:
        b = montecarlo(path, 4, rigid=True, executor=ex)
        for k in a.outputs:
            np.testing.assert_array_equal(a.outputs[k], b.outputs[k], err_msg=ex)
    assert main(["montecarlo", str(path), "-n", "4", "--rigid", "--json", "--out",
                 str(tmp_path / "out")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["n_runs"], out["n_failed"], out["seed"]) == (4, 0, 2)
    assert out["apogee_m"]["mean"] == pytest.approx(float(np.mean(a.outputs["apogee_m"])))
    assert set(out["apogee_m"]) == {"mean", "std", "p01", "p50", "p99"}
    assert [e["sigma"] for e in out["landing"]["ellipses"]] == [1, 2, 3]
    from flexrocket.netcdf import read_netcdf

    ds = read_netcdf(out["file"])
    np.testing.assert_array_equal(ds["apogee_m"].values, a.outputs["apogee_m"])


def test_landing_ellipses_are_the_covariances_axes():
    rng = np.random.default_rng(0)
    cov = np.array([[400.0, 150.0], [150.0, 100.0]])
    pts = rng.multivariate_normal([100.0, -50.0], cov, size=20000)
    res = Dispersion(0, {}, {"landing_x_m": pts[:, 0], "landing_y_m": pts[:, 1]},
                     ("",) * len(pts))
    land = res.landing_ellipses()
    lam, vec = np.linalg.eigh(cov)
    one = land["ellipses"][0]
    assert one["semi_axes_m"] == pytest.approx(np.sqrt(lam[::-1]), rel=0.02)
    assert land["ellipses"][2]["semi_axes_m"][0] == pytest.approx(3 * math.sqrt(lam[1]),
                                                                  rel=0.02)
    major = math.degrees(math.atan2(vec[1, 1], vec[0, 1]))
    assert (one["angle_deg"] - major + 90) % 180 - 90 == pytest.approx(0.0, abs=2.0)
    assert land["mean_xy_m"] == pytest.approx([100.0, -50.0], abs=0.5)


def test_resume_after_a_kill_and_stop_when_converged(tmp_path):
    # the runs recorded as they finish; after a kill (the record cut mid-line) --resume runs
    # only the missing ones, and the set equals an uninterrupted one; --until stops once the
    # mean apogee is known to ±0.1 % (95 %)
    from flexrocket.cli import main
    from flexrocket.montecarlo import parse_until

    path = _case(tmp_path, 'seed = 4\nelevation = {normal = ["84 deg", "0.3 deg"]}\n')
    whole = montecarlo(path, 6, rigid=True)
    out = tmp_path / "out"
    assert main(["montecarlo", str(path), "-n", "6", "--rigid", "--json", "--out",
                 str(out)]) == 0
    log = out / "runs.jsonl"
    lines = log.read_text(encoding="utf-8").splitlines()
    assert len(lines) == 6
    log.write_text("\n".join(lines[:3]) + "\n" + lines[3][:20], encoding="utf-8")  # killed
    again = montecarlo(path, 6, rigid=True, record=log, resume=True)
    order = np.argsort(again.inputs["elevation"])
    ref = np.argsort(whole.inputs["elevation"])
    np.testing.assert_array_equal(again.outputs["apogee_m"][order],
                                  whole.outputs["apogee_m"][ref])
    assert len(log.read_text(encoding="utf-8").splitlines()) == 6  # the cut line dropped
    early = montecarlo(path, 40, rigid=True, until=parse_until("apogee_m:ci=0.1%"))
    assert 10 <= early.n_runs < 40
    with pytest.raises(ConfigError, match="expected OUTPUT:ci=X%"):
        parse_until("apogee:0.1%")


def test_landing_map_in_kml():
    # the ellipses mapped on the sphere around the site: 1 km north is 1/111.195 km of
    # latitude (mean radius), 1 km east at 47° N is 1/(111.195 cos 47°) of longitude
    from xml.etree import ElementTree as ET

    from flexrocket.montecarlo import landing_kml

    pts = np.array([[1000.0, 0.0], [-1000.0, 0.0], [0.0, 500.0], [0.0, -500.0],
                    [0.0, 0.0]])
    res = Dispersion(0, {}, {"landing_x_m": pts[:, 0], "landing_y_m": pts[:, 1]},
                     ("",) * len(pts))
    root = ET.fromstring(landing_kml(res, 47.0, 9.0, "test"))
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    marks = root.findall(".//k:Placemark", ns)
    assert [m.findtext("k:name", namespaces=ns) for m in marks][-3:] == \
        ["1-sigma", "2-sigma", "3-sigma"]
    run0 = next(m for m in marks if m.findtext("k:name", namespaces=ns) == "run 0")
    lon, lat, _ = (float(v) for v in run0.findtext(".//k:coordinates", namespaces=ns)
                   .split(","))
    assert lat == pytest.approx(47.0, abs=1e-9)
    assert lon - 9.0 == pytest.approx(math.degrees(1000.0 / (6371008.8 * math.cos(
        math.radians(47.0)))), abs=1e-7)  # written to 1e-7 deg (1 cm)


def test_the_dispersion_figure(tmp_path):
    from flexrocket.results.dispersionplot import plot_dispersion

    rng = np.random.default_rng(1)
    res = Dispersion(0, {}, {"apogee_m": rng.normal(3000, 30, 50),
                             "max_q_pa": rng.normal(5e4, 1e3, 50),
                             "landing_x_m": rng.normal(500, 80, 50),
                             "landing_y_m": rng.normal(-100, 40, 50)}, ("",) * 50)
    png = tmp_path / "mc.png"
    plot_dispersion(res, png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_normal_force_scale_scales_every_components_lift(tmp_path):
    from flexrocket import load_case
    from flexrocket.montecarlo import variant

    base = load_case(_case(tmp_path, "normal_force_scale = {normal = [1.0, 0.1]}\n"))
    a0 = base.aero_tables()
    a1 = variant(base, {"normal_force_scale": 1.3}).aero_tables()
    np.testing.assert_allclose(a1.total.coefficients["cn_alpha"],
                               1.3 * a0.total.coefficients["cn_alpha"], rtol=1e-12)
    for f0, f1 in zip(a0.fins, a1.fins, strict=True):
        np.testing.assert_allclose(f1.coefficients["cn_alpha"], 1.3 * f0.coefficients["cn_alpha"])
        np.testing.assert_allclose(f1.coefficients["ca"], f0.coefficients["ca"])  # drag kept
    with pytest.raises(ConfigError, match="normal_force_scale must be > 0"):
        variant(base, {"normal_force_scale": -1.0})


def test_mass_and_stiffness_scales_rebuild_the_structure(tmp_path):
    # mass_scale: the structure (not the motor) × s; stiffness_scale: every E × s, so every
    # elastic frequency × √s (a linear structure: K → s K)
    from flexrocket import load_case
    from flexrocket.montecarlo import variant

    base = load_case(_case(tmp_path, "mass_scale = {normal = [1.0, 0.02]}\n"))
    m_motor = sum(p.mass for p in base.spec.vehicle.point_masses
                  if p.name in base.spec.motor.point_masses) + sum(
        p.mass for p in base.spec.motor.added_point_masses())
    m0 = base.model().mass_properties().mass
    heavy = variant(base, {"mass_scale": 1.1})
    assert heavy.model().mass_properties().mass == pytest.approx(
        m_motor + 1.1 * (m0 - m_motor), rel=1e-9)
    soft = variant(base, {"stiffness_scale": 0.81})
    f0, f1 = base.modes(8), soft.modes(8)
    np.testing.assert_allclose(f1.frequencies_hz[f1.n_rigid:],
                               0.9 * f0.frequencies_hz[f0.n_rigid:], rtol=1e-6)
    assert heavy.fly(rigid=True).summary["apogee_m"] < base.fly(rigid=True).summary["apogee_m"]


def test_cg_offset_and_motor_position_move_the_fe_models_cg(tmp_path):
    # the FE mass matrix's own CG (fem.model.mass_properties, a path independent of the
    # geometry's integration) moves by δ·M_dry/M for cg_offset (the dry vehicle's CG moved δ)
    # and by δ·m_motor/M for motor_position; the mass stays
    from flexrocket import load_case
    from flexrocket.geometry import mass_properties
    from flexrocket.montecarlo import variant

    base = load_case(_case(tmp_path, 'cg_offset = {normal = [0, "5 mm"]}\n'))
    motor = base.spec.motor.point_masses
    mp0 = base.model().mass_properties()
    dry = mass_properties(replace_point_masses(base.spec.vehicle, motor)).mass
    m_motor = sum(p.mass for p in base.spec.vehicle.point_masses if p.name in motor)
    for inputs, expected in (({"cg_offset": 0.02}, 0.02 * dry / mp0.mass),
                             ({"motor_position": -0.03}, -0.03 * m_motor / mp0.mass)):
        mp1 = variant(base, inputs).model().mass_properties()
        assert mp1.mass == pytest.approx(mp0.mass, rel=1e-12)
        assert mp1.cg[0] - mp0.cg[0] == pytest.approx(-expected, rel=1e-6)  # x forward in B
    moved = variant(base, {"motor_position": -0.03}).spec.motor
    assert moved.position == pytest.approx(base.spec.motor.position - 0.03)
    with pytest.raises(ConfigError, match="outside the body"):
        variant(base, {"cg_offset": 2.5})


def replace_point_masses(vehicle, drop: tuple):
    from dataclasses import replace

    return replace(vehicle, point_masses=tuple(p for p in vehicle.point_masses
                                               if p.name not in drop))


def test_inertia_scale_scales_the_inertia_about_the_cg(tmp_path):
    # J_cg × s (J_cg from the body's J0, c and m by the parallel-axis theorem), the mass, the
    # first moment and the elastic terms unchanged; the body's reduction not repeated
    from flexrocket import load_case
    from flexrocket.montecarlo import variant

    base = load_case(_case(tmp_path, "inertia_scale = {normal = [1.0, 0.05]}\n"))
    b0 = base.body()
    b1 = variant(base, {"inertia_scale": 1.2}).body()

    def j_cg(b):
        r = b.c / b.mass
        return b.J0 - b.mass * (r @ r * np.eye(3) - np.outer(r, r))

    np.testing.assert_allclose(j_cg(b1), 1.2 * j_cg(b0), rtol=1e-12, atol=1e-12)
    assert (b1.mass, b1.c.tolist()) == (b0.mass, b0.c.tolist())
    np.testing.assert_array_equal(b1.Mq, b0.Mq)
    assert base.body() is b0  # the base case keeps its own


def test_fin_thickness_thickens_the_fins(tmp_path):
    # the FE fin mass grows by ρ·(planform area)·Δt per fin (flat plates)
    from flexrocket import load_case
    from flexrocket.montecarlo import variant

    base = load_case(_case(tmp_path, 'fin_thickness = {uniform = ["3 mm", "5 mm"]}\n'))
    fins = base.spec.vehicle.fins[0]
    area = 0.5 * (fins.root_chord + fins.tip_chord) * fins.span
    t0 = fins.thickness
    thick = variant(base, {"fin_thickness": t0 + 1e-3})
    dm = thick.model().mass_properties().mass - base.model().mass_properties().mass
    assert dm == pytest.approx(fins.material.rho * area * 1e-3 * fins.count, rel=0.02)
    assert thick.spec.vehicle.fins[0].thickness == pytest.approx(t0 + 1e-3)


def test_minimum_flutter_margin_per_run(tmp_path):
    # each run's min_flutter_margin is the TN 4197 governing minimum along its own flight
    # (aeroelastic.study: TN 4197 itself is checked against the note in test_flutter.py)
    from flexrocket import load_case
    from flexrocket.aeroelastic.study import governing_minimum
    from flexrocket.montecarlo import variant

    path = _case(tmp_path, 'seed = 5\nthrust_scale = {normal = [1.0, 0.03]}\n')
    res = montecarlo(path, 2, rigid=True)
    base = load_case(path)
    for k in range(2):
        case = variant(base, {"thrust_scale": float(res.inputs["thrust_scale"][k])})
        flight = case.fly(rigid=True)
        low = governing_minimum(case.flutter_margins(flight, method="tn4197"))
        assert res.outputs["min_flutter_margin"][k] == pytest.approx(low["value"], rel=1e-12)
    assert set(res.summary()["min_flutter_margin"]) == {"mean", "std", "p01", "p50", "p99"}
    with pytest.raises(ConfigError, match="flutter method"):
        montecarlo(path, 1, flutter="vlm")


def test_drops_disperse_the_release_altitude(tmp_path):
    # --scenario drop: run k is the case's drop released at its drawn altitude
    from flexrocket import load_case
    from flexrocket.montecarlo import variant

    path = _case(tmp_path, 'seed = 8\nrelease_altitude = {uniform = ["2000 m", "4000 m"]}\n'
                 'wind_speed = {uniform = [0, 5]}\n')
    res = montecarlo(path, 2, rigid=True, scenario="drop", flutter="none")
    assert not any(res.errors) and "apogee_m" not in res.outputs
    base = load_case(path)
    k = 1
    inputs = {name: float(v[k]) for name, v in res.inputs.items()}
    flight = variant(base, inputs).drop(altitude=inputs["release_altitude"], rigid=True)
    assert float(flight.dataset["height_m"].values[0]) == pytest.approx(
        inputs["release_altitude"], abs=0.5)
    assert res.outputs["max_speed_mps"][k] == pytest.approx(
        flight.summary["max_speed_mps"], rel=1e-12)
    with pytest.raises(ConfigError, match="--scenario drop"):
        montecarlo(path, 1)


def test_each_run_carries_its_loads(tmp_path):
    # --loads: each run's peak loads and per-station maxima are those of its own flight
    # (`Case.loads`); the summary gives their percentile bands over the runs
    from flexrocket import load_case
    from flexrocket.montecarlo import variant

    path = _case(tmp_path, 'seed = 9\nthrust_scale = {normal = [1.0, 0.02]}\n')
    res = montecarlo(path, 3, rigid=True, loads=True, flutter="none")
    assert not any(res.errors) and res.station_outputs["bending_nm"].shape == (3, 23)
    case = variant(load_case(path), {"thrust_scale": float(res.inputs["thrust_scale"][1])})
    direct = case.loads(case.fly(rigid=True))
    assert res.outputs["max_equivalent_axial_n"][1] == pytest.approx(
        float(np.nanmax(direct.equivalent_axial)), rel=1e-12)
    bands = res.summary()["loads"]
    assert len(bands["stations_m"]) == 23
    assert np.all(np.array(bands["equivalent_axial_n"]["p01"])
                  <= np.array(bands["equivalent_axial_n"]["p99"]))
    ds = res.to_dataset()
    assert ds["station_max_bending_nm"].dims == ("run", "station")
    from flexrocket.results.dispersionplot import plot_dispersion

    plot_dispersion(res, tmp_path / "mc.png")  # with the loads' percentile bands
    assert (tmp_path / "mc.png").read_bytes()[:4] == b"\x89PNG"


def test_the_docstring_names_the_inputs_where_they_are_defined():
    # The module docstring's list of inputs refers to `dispersion.INPUTS` (montecarlo defines
    # no INPUTS) for all of them; each input it lists as ``name`` is one of its keys.
    import re

    import flexrocket.dispersion as dispersion
    import flexrocket.montecarlo as mc

    doc = mc.__doc__
    refs = re.findall(r"`([\w.]*INPUTS)`", doc)
    assert refs == ["dispersion.INPUTS"] and not hasattr(mc, "INPUTS")
    listed = set(re.findall(r"``(\w+)``", doc.split("The inputs")[1].split("Run k")[0]))
    assert listed and listed <= set(dispersion.INPUTS)
