"""Structural loads by force summation (flexrocket.loads).

References: the free-free uniform beam's closed forms — under an end thrust T the axial load
is N(x) = −T x/L (compression; the mass ahead of x pushed at T/m), with no shear or moment;
under a pure couple C at one end the beam turns about its CG at α = C/I and the shear and
moment follow by integrating the inertial line load μ α (s − L/2) and the section's rotary
inertia ρ I α (any statics text) — converging as h² with the mesh. A rigid fin under a uniform
acceleration needs from the body m_fin a at its root, with the moment of that force about the
root (the geometry's own mass integration, not the FE model's). On the example's ascent: the
free-body residual (the loads at a cut behind the vehicle) against the largest load.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexrocket.loads.cuts import station_weights
from flexrocket.loads.summation import CutLoads, internal_loads, loads_table
from test_femodel import RHO, RI, RO, L, beam_model

Z3 = np.zeros((1, 3))
Z0 = np.zeros((1, 0))


def _beam_cuts(n: int, stations):
    model = beam_model(n=n)
    cuts = CutLoads.build(model.M, model.coords, model.dof_node_index, model.dofs[:, 1],
                          np.zeros((model.n_dof, 0)), stations)
    return model, cuts


def test_end_thrust_compresses_the_beam_linearly():
    st = np.linspace(0.0, L, 14)[1:-1]  # cuts through nodes and elements alike
    model, cuts = _beam_cuts(25, st)
    m = model.mass_properties().mass
    thrust = 1000.0
    aft = model.coords[-1:]
    point = [(aft, np.array([[[thrust, 0.0, 0.0]]]), np.zeros((1, 1, 3)),
              station_weights(aft, st, -model.coords[:, 0]))]
    motion = dict(burnt=[0.0], a_origin=[[thrust / m, 0.0, 0.0]], alpha=Z3, omega=Z3,
                  q_dd=Z0, q_d=Z0, g_b=Z3)
    out = loads_table(internal_loads(cuts, motion, point))[0]
    np.testing.assert_allclose(out[:, 0], -thrust * st / L, rtol=1e-12)
    assert np.abs(out[:, 1:]).max() < 1e-9 * thrust


def _pitch_error(n: int) -> float:
    st = np.linspace(0.0, L, 11)[1:-1]
    model, cuts = _beam_cuts(n, st)
    mp = model.mass_properties()
    couple = 500.0
    al = couple / mp.inertia_cg[1, 1]
    alpha = np.array([0.0, al, 0.0])
    a_o = -np.cross(alpha, [-mp.cg_station, 0.0, 0.0])  # the CG does not accelerate
    aft = model.coords[-1:]
    point = [(aft, np.zeros((1, 1, 3)), np.array([[[0.0, couple, 0.0]]]),
              station_weights(aft, st, -model.coords[:, 0]))]
    motion = dict(burnt=[0.0], a_origin=[a_o], alpha=[alpha], omega=Z3, q_dd=Z0, q_d=Z0,
                  g_b=Z3)
    out = loads_table(internal_loads(cuts, motion, point))[0]
    # closed form: a section at station s accelerates at a_z = α (s − L/2); the part ahead of
    # x needs V_z = ∫₀ˣ μ a_z ds from the part behind, and about the cut (arm x − s along −x)
    # M_y = −∫₀ˣ μ a_z (x − s) ds + ρ I α x = −μ α (x³/6 − L x²/4) + ρ I α x
    mu = mp.mass / L
    i_area = np.pi / 4 * (RO**4 - RI**4)
    v_ref = mu * al * (st**2 / 2 - L * st / 2)
    m_ref = -mu * al * (st**3 / 6 - L * st**2 / 4) + RHO * i_area * al * st
    assert np.abs(out[:, [0, 1, 3, 5]]).max() < 1e-9 * couple
    return max(np.abs(out[:, 2] - v_ref).max() / np.abs(v_ref).max(),
               np.abs(out[:, 4] - m_ref).max() / np.abs(m_ref).max())


def test_a_couple_bends_the_beam_as_the_closed_form(validation):
    errors = [_pitch_error(n) for n in (20, 40, 80)]
    assert errors[-1] < 5e-4
    rates = [errors[i] / errors[i + 1] for i in range(2)]
    assert min(rates) > 3.5  # h²
    validation("loads: free-free beam under a couple, shear and moment", "closed form "
               "(inertia relief)", errors[-1], "5e-4 at 80 elements, O(h²)")


@pytest.fixture(scope="module")
def ascent():
    from flexrocket import load_case

    case = load_case("examples/sounding_rocket.toml")
    flight = case.fly()
    return case, flight, case.loads(flight)


def test_the_ascent_is_a_free_body(ascent, validation):
    # the loads at a cut behind the whole vehicle vanish: the summation of the FE mass matrix
    # times the nodal accelerations balances the external loads as the flight's reduced
    # equations do (to first order in the elastic motion)
    _case, _flight, loads = ascent
    res = loads.summary()["free_body_residual"]
    assert res["largest_load"] > 1e3
    assert res["force_n"] < 1e-4 * res["largest_load"]
    assert res["moment_nm"] < 1e-4 * res["largest_load"] * 3.0  # × the body length
    validation("loads: free-body residual on the ascent", "zero (equilibrium)",
               res["force_n"] / res["largest_load"], "1e-4 of the largest load")


def test_the_ascent_loads_and_their_envelope(ascent, tmp_path):
    # during the burn, ahead of the motor, the section carries the mass ahead of it times
    # the thrust acceleration plus the drag ahead: compression, largest near the motor
    case, flight, loads = ascent
    s = loads.summary()
    assert set(s) >= {"stations_m", "envelope", "fin_root", "critical"}
    env = s["envelope"]["axial_n"]
    assert env["min"] < -1e3 and env["time_min_s"] < case.spec.motor.curve.time[-1]
    crit = s["critical"]
    assert crit["load"] == "equivalent_axial_n" and crit["value"] >= -env["min"]
    assert np.isfinite(loads.loads).all()  # on the rail too (the guides' reactions)
    ds = loads.to_dataset()
    path = tmp_path / "loads.nc"
    from flexrocket.netcdf import read_netcdf, write_netcdf

    write_netcdf(ds, path)
    back = read_netcdf(path)
    np.testing.assert_array_equal(back["axial_n"].values, ds["axial_n"].values)
    assert back.sizes["station"] == len(s["stations_m"])


def test_a_fin_under_uniform_acceleration_needs_m_a_from_its_root():
    # a rigid uniform acceleration a (and no aerodynamics): the body exerts m a on each fin,
    # and the moment of it about the root centre. The fin is its FE group: for the meshed
    # fins, the plate outboard of its root row, whose half-row strip the rigid links give to
    # the body, so m = ρ t ∫ c(y) dy from Δ/2 (Δ the first row's width) to the tip, with c(y)
    # the trapezoid's chord (the geometry, not the FE model); its CG lies near mid-span
    from flexrocket import load_case
    from flexrocket.loads.flight import _fin_parts

    case = load_case("examples/sounding_rocket.toml")
    model = case.model()
    fins = _fin_parts(model)
    fs = case.vehicle.fins[0]
    r_root = case.vehicle.fin_root_radius(0)
    weights = np.stack([w for _n, w, _r, _a in fins])
    centres = np.stack([r for _n, _w, r, _a in fins])
    cuts = CutLoads.build(model.M, model.coords, model.dof_node_index, model.dofs[:, 1],
                          np.zeros((model.n_dof, 0)), np.zeros(len(fins)), weights=weights,
                          centres=centres)
    a = np.array([[5.0, 3.0, -4.0]])
    raw = cuts.inertial(burnt=[0.0], a_origin=a, alpha=Z3, omega=Z3, q_dd=Z0, q_d=Z0,
                        g_b=Z3)[0]
    for i, (name, _w, _root, (_ex, e_span, _en)) in enumerate(fins):
        pts = model.coords[model.node_rows(model.groups[name])]
        first = np.hypot(pts[:, 1], pts[:, 2]).min() - r_root
        y0, b = 0.5 * first, fs.span
        strip = fs.root_chord * (b - y0) + 0.5 * (fs.tip_chord - fs.root_chord) * \
            (b**2 - y0**2) / b
        m_out = fs.material.rho * fs.thickness * strip
        np.testing.assert_allclose(raw[i, :3], m_out * a[0], rtol=0.01)
        # along x alone, the moment about the root row's centre is m a d_s about −e_n, with
        # d_s the strip's CG span from that row: ∫ y c dy / ∫ c dy − Δ
        first_moment = fs.root_chord * (b**2 - y0**2) / 2 + (fs.tip_chord - fs.root_chord) \
            / b * (b**3 - y0**3) / 3
        d_s = first_moment / strip - first
        ax = np.array([[7.0, 0.0, 0.0]])
        mx = cuts.inertial(burnt=[0.0], a_origin=ax, alpha=Z3, omega=Z3, q_dd=Z0, q_d=Z0,
                           g_b=Z3)[0, i, 3:]
        e_n = np.cross([1.0, 0.0, 0.0], e_span)
        assert -(mx @ e_n) / (m_out * 7.0) == pytest.approx(d_s, rel=0.03)


def test_the_loads_command(tmp_path, capsys):
    # the CLI's JSON keys (issue #29) and its files; [loads] stations read from the case
    import json

    from flexrocket.cli import main

    text = Path("examples/sounding_rocket.toml").read_text(encoding="utf-8").replace(
        'file = "motors/', f'file = "{Path("examples").resolve()}/motors/')
    path = tmp_path / "case.toml"
    # the motor section's allowable: the margin is allowable / P_eq − 1 at its stations
    text = text.replace('name = "motor"', 'name = "motor"\nallowable_axial = "40 kN"', 1)
    path.write_text(text + '\n[loads]\nstations = ["0.5 m", "1.5 m", "2.5 m"]\n',
                    encoding="utf-8")
    assert main(["loads", str(path), "--rigid", "--json", "--out", str(tmp_path / "o")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["stations_m"] == [0.5, 1.5, 2.5]
    assert {"max", "min", "time_max_s", "time_min_s"} <= set(out["envelope"]["axial_n"])
    assert set(out["fin_root"]) == {"fin-1", "fin-2", "fin-3", "fin-4"}
    assert set(out["fin_root"]["fin-1"]) == {"shear_n", "moment_nm", "torque_nm"}
    assert set(out["critical"]) == {"load", "station_m", "time_s", "value"}
    env = out["envelope"]["equivalent_axial_n"]
    assert out["margin"]["station_m"] == 2.5 and out["margin"]["allowable_n"] == 40e3
    assert env["station_max_m"] == 2.5  # the largest compression: at the motor
    assert out["margin"]["min"] == pytest.approx(40e3 / env["max"] - 1.0, rel=1e-9)
    assert (tmp_path / "o" / "loads.nc").stat().st_size > 0
    assert (tmp_path / "o" / "loads.png").read_bytes()[:4] == b"\x89PNG"
    assert main(["loads", str(path), "--stations", "0.5m,9m", "--json"]) != 0  # outside
    assert "stations" in capsys.readouterr().err


def test_mode_displacement_converges_to_force_summation(validation):
    # the paper's drop test (side gust): the bending moment at three body stations by force
    # summation, and by mode displacement (−S K Φ q) as the free-free basis grows. Force
    # summation barely moves with the basis; mode displacement converges to it (the classic
    # result: it needs the shapes to carry the static deflection, force summation does not)
    from dataclasses import replace

    from flexrocket import load_case
    from flexrocket.flexbody.reduce import shape_matrix
    from flexrocket.loads.summation import mode_displacement

    base = load_case("examples/sounding_rocket.toml")
    st = np.array([0.75, 1.55, 2.2])
    peaks, errors = [], []
    for n in (4, 8, 16):
        spec = replace(base.spec, flight=replace(base.spec.flight, shapes=f"free-free:{n}"))
        case = base.derived(spec, structure=True, aero=False)
        flight = case.drop(duration=45.0)
        fs = case.loads(flight, stations=st).loads
        model, body = case.model(), case.body()
        q = flight.run.states[:, flight.run.system.layout.q]
        md = loads_table(mode_displacement(model.K, model.coords, model.dof_node_index,
                                           model.dofs[:, 1], shape_matrix(body, model), st,
                                           q))
        ok = np.isfinite(fs[:, 0, 0])
        mb_fs = np.hypot(fs[ok, :, 4], fs[ok, :, 5])
        mb_md = np.hypot(md[ok, :, 4], md[ok, :, 5])
        k = np.argmax(mb_fs, axis=0)
        peaks.append(mb_fs.max(axis=0))
        errors.append(np.abs(mb_md[k, range(3)] / mb_fs.max(axis=0) - 1))
    peaks, errors = np.array(peaks), np.array(errors)
    assert peaks.min() > 10.0  # N m: the gust bends the body
    np.testing.assert_allclose(peaks, np.broadcast_to(peaks[-1], peaks.shape), rtol=0.03)
    assert np.all(errors[1] < errors[0]) and np.all(errors[2] < errors[1])
    assert errors[2, 1:].max() < 0.02 and errors[2, 0] < 0.12
    validation("loads: mode displacement vs force summation, drop with gust, 16 shapes",
               "force summation (same flight)", float(errors[2, 1:].max()),
               "2 % mid-body (12 % near the nose), converging with the shapes")


def test_on_the_rail_the_guides_carry_the_weights_lateral_part(ascent):
    # at lift-off the rail holds the vehicle at its elevation θ: ahead of the forward guide a
    # cut carries the lateral part of the weight of what is ahead of it, m g cos θ (the
    # nose cone's mass from the geometry's shell integration)
    from flexrocket.geometry import segment_mass_properties

    case, flight, _loads = ascent
    nose = next(seg for seg in case.vehicle.segments() if seg.kind == "nose")
    loads = case.loads(flight, stations=[nose.s1, 2.0])
    assert flight.run.phases[0] != 1  # FREE is 1: the first sample is on the rail
    shear = np.hypot(loads.loads[0, 0, 1], loads.loads[0, 0, 2])
    g = float(flight.run.system.atmosphere.gravity(0.0))
    m_nose = segment_mass_properties(nose).mass
    assert shear == pytest.approx(m_nose * g * np.cos(case.spec.launch.elevation), rel=0.03)


def test_the_bodys_drag_acts_where_its_parts_do(ascent):
    # the estimator's body C_A = friction + nose pressure + base + the rest: spread, friction
    # over the wetted area, nose pressure over the nose, base drag on the last station; the
    # force moved equals the parts' share, so the totals (and the free-body check) stay
    from flexrocket.loads.body import BodyStations, drag_shares, spread_body_load

    case, _flight, _loads = ascent
    table = case.aero_tables().body
    c = table.coefficients
    parts = c["ca_friction"] + c["ca_nose"] + c["ca_base"]
    assert np.all(parts <= c["ca"] + 1e-12) and np.all(parts > 0.5 * c["ca"])
    mach = np.array([0.5, 1.5, 2.5])
    stations = BodyStations.of(case.model(), case.vehicle)
    F = np.zeros((3, 3))
    F[:, 0] = -100.0
    spread = spread_body_load(stations, case.vehicle, F, np.zeros((3, 3)),
                              np.array([-1.0, 0.0, 0.0]), drag_shares(table, mach))
    pos, Fs = spread.positions, spread.forces()
    share = np.interp(mach, table.mach, parts / c["ca"])
    np.testing.assert_allclose(Fs[:, :, 0].sum(axis=1), -100.0 * share, rtol=1e-12)
    np.testing.assert_allclose(spread.force[:, 0], -100.0 * (1.0 - share), rtol=1e-12,
                               atol=1e-9)
    nose_len = next(s for s in case.vehicle.segments() if s.kind == "nose").s1
    base = np.interp(mach, table.mach, c["ca_base"] / c["ca"]) * -100.0
    aft = np.argmax(-pos[:, 0])
    assert np.all(Fs[:, aft, 0] <= base + 1e-9)  # the base drag (and its friction) at the end
    behind_nose = -pos[:, 0] > nose_len + 1e-9
    fric = np.interp(mach, table.mach, c["ca_friction"] / c["ca"]) * -100.0
    inner = behind_nose & (np.arange(pos.shape[0]) != aft)
    assert Fs[:, inner, 0].sum(axis=1) == pytest.approx(
        fric * 1.0, rel=0.5)  # most of the friction lies behind the nose
    assert np.all(np.abs(Fs[:, :, 1:]) == 0.0)


def _stepped_vehicle():
    # the estimator test's body (tests/test_estimator.py): a cone, a diameter step and a
    # boat tail, whose Barrowman pieces are closed forms
    from flexrocket.geometry import BoatTail, BodySection, NoseCone, Vehicle
    from flexrocket.materials import get_material

    alu = get_material("aluminium-6061-t6")
    nose = NoseCone("conical", 0.3, 0.002, alu, 0.04)
    body = (BodySection("a", 0.5, 0.08, 0.002, alu), BodySection("b", 0.8, 0.10, 0.002, alu))
    return Vehicle("steps", nose, body, boattail=BoatTail(0.1, 0.07, 0.002, alu))


def test_the_bodys_normal_force_lies_where_barrowman_puts_it(validation):
    # slender-body theory's dN/ds ∝ dS/ds: its centroid over the nose, the shoulder and the
    # boat tail is Barrowman's body centre of pressure (Barrowman 1967: cone 2/3 of its
    # length, a step at its station, a frustum L (2 r_aft + r_fore)/(3 (r_fore + r_aft)) aft of
    # its fore end, TD eq. 3.28),
    # converging as h² with the stations' spacing
    from flexrocket.loads.body import BodyStations

    v = _stepped_vehicle()
    pieces = [(0.04**2, 0.2), (0.05**2 - 0.04**2, 0.8),
              (0.035**2 - 0.05**2, 1.6 + 0.1 * (2 * 0.035 + 0.05) / (3 * (0.05 + 0.035)))]
    cp = sum(w * x for w, x in pieces) / sum(w for w, _x in pieces)
    errors = []
    for n in (17, 34, 68):  # stations on every segment end
        grid = np.concatenate([np.linspace(0.0, 0.3, n // 2 + 1), np.linspace(0.3, 0.8, n),
                               np.linspace(0.8, 1.6, n), np.linspace(1.6, 1.7, n // 4 + 1)])
        st = BodyStations.on_grid(grid, v)
        shape = st.normal_shapes()[0]
        assert shape.sum() == pytest.approx(1.0, rel=1e-12)
        errors.append(abs(float(shape @ st.stations) - cp))
    assert errors[-1] < 2e-4 * v.length
    assert errors[0] / errors[-1] > 10.0  # h²: 16 for two halvings
    validation("loads: body normal-force distribution, centroid vs Barrowman cp", "Barrowman "
               "1967 (slender-body pieces)", errors[-1] / v.length, "2e-4 of the length, h²")


def test_the_spread_body_load_keeps_the_key_nodes_force_and_moment():
    # the spread patterns carry exactly what the flight put at the key node: the same force,
    # the same moment about any point (here: about the key node and about the nose tip)
    from flexrocket.loads.body import BodyStations, spread_body_load
    from flexrocket.loads.cuts import point_load_resultants

    v = _stepped_vehicle()
    st = BodyStations.on_grid(np.linspace(0.0, v.length, 60), v)
    rng = np.random.default_rng(7)
    F, M = rng.normal(size=(5, 3)) * 50.0, rng.normal(size=(5, 3)) * 5.0
    M[:, 0] = 0.0
    key = np.array([-0.9, 0.0, 0.0])
    spread = spread_body_load(st, v, F, M, key, np.full((5, 3), 0.2))
    assert np.abs(spread.force[:, 1:]).max() == 0.0 and np.abs(spread.moment[:, 1:]).max() == 0
    for centre in (key, np.zeros(3)):
        ones = np.ones((1, st.stations.size))
        got = point_load_resultants(spread.positions, spread.forces(),
                                    np.zeros_like(spread.forces()), ones, centre[None])[:, 0]
        got += point_load_resultants(key[None], spread.force[:, None], spread.moment[:, None],
                                     np.ones((1, 1)), centre[None])[:, 0]
        want = point_load_resultants(key[None], F[:, None], M[:, None], np.ones((1, 1)),
                                     centre[None])[:, 0]
        np.testing.assert_allclose(got, want, atol=1e-9 * np.abs(want).max())


def test_the_dense_output_rates_give_the_loads_of_the_right_hand_side(ascent, validation):
    # the accelerations from the dense output's ẏ = L y + N(θ) against the right-hand side
    # at every sample: the loads agree within the step's interpolation error of N
    from flexrocket.loads.flight import flight_loads

    case, flight, loads = ascent
    exact = flight_loads(case.model(), case.body(), flight, stations=loads.stations,
                         vehicle=case.vehicle, m_prop=case.propellant_mass_matrix(),
                         guides=case.spec.launch.guides or None,
                         body_table=case.aero_tables().body, exact_rates=True)
    assert np.isnan(flight.run.rates).any(axis=1).sum() < 10  # only the events' end samples
    top = np.nanmax(np.abs(exact.loads), axis=(0, 1))
    err = np.nanmax(np.abs(loads.loads - exact.loads), axis=(0, 1))
    big = top > 1e-6 * top.max()  # the loads that are not zero by symmetry
    assert big.sum() >= 3  # axial, shear and bending in the pitch plane
    assert np.all(err[big] < 0.01 * top[big])
    env, env_x = loads.envelope(), exact.envelope()
    for name in ("axial_n", "bending_nm", "equivalent_axial_n"):
        assert env[name]["max"] == pytest.approx(env_x[name]["max"], rel=1e-4)
    validation("loads: dense-output accelerations vs the right-hand side", "the flight's "
               "f(t, y) at every sample", float(np.max(err[big] / top[big])),
               "1 % of each load's largest value")


def test_validate_reads_the_loads_table(tmp_path):
    from flexrocket.validate import check_case

    text = Path("examples/sounding_rocket.toml").read_text(encoding="utf-8").replace(
        'file = "motors/', f'file = "{Path("examples").resolve()}/motors/')
    path = tmp_path / "case.toml"
    path.write_text(text + '\n[loads]\nstations = "oops"\n', encoding="utf-8")
    problems = check_case(path)
    assert any("loads.stations" in str(p) for p in problems)


def test_a_derived_case_with_other_shapes_builds_its_own_flight_vehicle():
    # Case.derived shares the flight vehicles with the aerodynamics; they sit on the reduced
    # body, so another [flight] shapes spec gets its own
    from dataclasses import replace

    from flexrocket import load_case

    base = load_case("examples/sounding_rocket.toml")
    n0 = base.flight_vehicle().body.n_q
    spec = replace(base.spec, flight=replace(base.spec.flight, shapes="free-free:4"))
    other = base.derived(spec, structure=True, aero=True)
    assert other.flight_vehicle().body.n_q == 4 != n0
    assert base.flight_vehicle().body.n_q == n0


def test_the_allowables_come_from_the_material_and_wall_else_the_case(validation):
    # NASA SP-8007 (1968), fig. 3 design curve read-offs: γ ≈ 0.58 at R/t = 100 and ≈ 0.22 at
    # R/t = 1000; a thick aluminium tube yields before it buckles (the library's compressive
    # yield, MIL-HDBK-5's F_cy ≈ 241 MPa, times the wall area), a thin one buckles first at
    # γ E t / (R √(3 (1 − ν²))); a given allowable_axial wins; a laminate has no strength
    from dataclasses import replace

    from flexrocket.geometry import BodySection
    from flexrocket.loads.allowables import knockdown_factor, section_allowable
    from flexrocket.materials import get_material, material_from_config

    assert knockdown_factor(100.0, 1.0) == pytest.approx(0.58, abs=0.02)
    assert knockdown_factor(1000.0, 1.0) == pytest.approx(0.22, abs=0.02)
    alu = get_material("al6061")
    thick = BodySection("t", 1.0, 0.152, 0.002, alu)
    value, mode = section_allowable(thick)
    assert mode == "strength"
    assert value == pytest.approx(241e6 * np.pi * (0.076**2 - 0.074**2), rel=1e-12)
    thin = BodySection("t", 1.0, 0.152, 0.0002, alu)
    value, mode = section_allowable(thin)
    r, t = 0.076 - 0.0001, 0.0002
    gamma = 1 - 0.901 * (1 - np.exp(-np.sqrt(r / t) / 16))
    sigma = gamma * alu.E * t / (r * np.sqrt(3 * (1 - alu.nu**2)))
    assert mode == "buckling" and sigma < 241e6
    assert value == pytest.approx(sigma * 2 * np.pi * r * t, rel=1e-12)
    assert section_allowable(replace(thin, allowable_axial=5e3)) == (5e3, "given")
    assert section_allowable(BodySection("t", 1.0, 0.152, 0.002, get_material("g10")))[1] == \
        "none"
    custom = material_from_config({"E": "18 GPa", "nu": 0.12, "rho": "1850 kg/m^3",
                                   "compressive_strength": "300 MPa"}, "m")
    assert custom.compressive_strength == pytest.approx(300e6)
    validation("loads: shell buckling knockdown γ at R/t = 100", "NASA SP-8007 fig. 3",
               knockdown_factor(100.0, 1.0), "0.58 ± 0.02")


def test_the_ascent_margin_is_on_the_material_allowable(ascent):
    # the example's aluminium tubes: the margin comes from their compressive yield
    case, _flight, loads = ascent
    m = loads.summary()["margin"]
    assert m is not None and m["mode"] == "strength"
    k = int(np.argmin(np.abs(loads.stations - m["station_m"])))
    p = np.nanmax(loads.equivalent_axial[:, k])
    assert m["min"] == pytest.approx(m["allowable_n"] / p - 1.0, rel=1e-9)
    sec = next(b for b in case.vehicle.body if b.name == "motor")
    assert m["allowable_n"] <= 241e6 * np.pi * (sec.radius**2 - (sec.radius
                                                                 - sec.wall_thickness)**2) * 1.0001


def test_fly_with_loads_puts_them_in_the_flight_dataset(tmp_path, capsys):
    # `flexrocket fly --loads`: the flight's netCDF gains the loads over (time, station), the
    # JSON their summary — the numbers `flexrocket loads` gives
    import json

    from flexrocket.cli import main
    from flexrocket.netcdf import read_netcdf

    out = tmp_path / "o"
    assert main(["fly", "examples/sounding_rocket.toml", "--loads", "--out", str(out),
                 "--json"]) == 0
    fly = json.loads(capsys.readouterr().out)
    ds = read_netcdf(out / "flight.nc")
    assert ds["loads_axial_n"].dims == ("time", "station") and ds.sizes["station"] == 23
    behind_nose = ds["station"].values > 0.55  # the nose has no allowable
    assert np.isfinite(ds["loads_allowable_axial_n"].values[behind_nose]).all()
    peak = float(np.nanmax(ds["loads_equivalent_axial_n"].values))
    assert main(["loads", "examples/sounding_rocket.toml", "--json"]) == 0
    alone = json.loads(capsys.readouterr().out)
    assert peak == pytest.approx(alone["critical"]["value"], rel=1e-9)
    assert fly["loads"]["critical"] == alone["critical"]


def test_a_table_without_drag_parts_borrows_the_estimators_shares(monkeypatch):
    # DATCOM and CSV tables give the body's C_A alone: the loads spread it by the shares of
    # the estimator's parts for the same vehicle
    from dataclasses import replace

    from flexrocket import load_case

    case = load_case("examples/sounding_rocket.toml")
    aero = case.aero_tables()
    bare = replace(aero, body=replace(aero.body, coefficients={
        k: v for k, v in aero.body.coefficients.items() if not k.startswith("ca_")}))
    real = case.aero_tables
    monkeypatch.setattr(case, "aero_tables", lambda source=None, **kw: bare if source is None
                        else real(source=source, **kw))
    parts = case._drag_parts_table()
    assert "ca_friction" in parts.coefficients and parts is not bare.body


def test_a_model_without_fin_groups_has_loads_and_no_fin_roots():
    # a bare tube (no fin groups): the one operator is built without fin-root cuts, and a
    # uniform thrust acceleration gives N(x) = −T x/L (the beam's closed form above)
    from flexrocket.flexbody.reduce import reduce_model
    from flexrocket.loads.flight import LoadsSetup

    model = beam_model(n=24)
    body = reduce_model(model, "free-free:2")
    st = np.array([0.75, 1.5, 2.25])
    setup = LoadsSetup.build(model, body, _stepped_vehicle(), st,
                             key_nodes=(int(model.node_ids[0]),), component_names=("body",),
                             thrust_position=model.coords[-1])
    assert setup.fins == () and setup.centres.shape == (st.size + 1, 3)
    m, thrust = model.mass_properties().mass, 1000.0
    x = CutLoads.motion_vector([[thrust / m, 0, 0]], Z3, Z3, np.zeros((1, 2)),
                               np.zeros((1, 2)), Z3)
    thrust_loads = np.zeros((1, 6))
    thrust_loads[0, 0] = thrust
    Z = setup.inputs(x, np.zeros(1), np.zeros((1, 6)), thrust_loads, np.zeros((1, 7)))
    raw = (Z @ setup.G).reshape(1, -1, 6)
    np.testing.assert_allclose(-raw[0, :st.size, 0], -thrust * st / L, rtol=1e-9)
