"""Control-design plants (`flexrocket.control`): the linear (A, B, C, D) of the flexible vehicle
with sensors and actuators on the structure.

References:
* rigid vehicle — the classical pitch-plane plant of a thrust-vector-controlled missile about
  its CG (Greensite, *Analysis and Design of Space Vehicle Flight Control Systems*, 1970,
  ch. 2; Blakelock, *Automatic Control of Aircraft and Missiles*, 2nd ed., §7.1):

      ẇ = Z_w w + (V + Z_q) q + Z_δ δ,   q̇ = M_w w + M_q q + M_δ δ,

  its derivatives written out here from the component tables (each component's C_Nα at its
  cp, the body's C_mq, the fins' C_A), the thrust T and its moment arm, and the jet damping
  −ṁ d² (Greensite §2.4); the TVC → pitch-rate transfer function follows from them;
* a rate gyro sees a structural mode in proportion to the mode's slope at the gyro (the modal
  residue c·v, Greensite ch. 3 / Bisplinghoff, Ashley & Halfman §9): the bending pole cancels
  where the slope is zero;
* the nonlinear simulation of the same model from the same trim (`dynamics.simulator`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.io import loadmat
from scipy.linalg import expm
from scipy.signal import ss2tf

from flexrocket.control.export import to_control, to_dataset, write_plant
from flexrocket.control.plant import build_plant, powered_trim
from flexrocket.control.plants import plant_at, plants_along_ascent
from flexrocket.control.signals import parse_inputs, parse_outputs
from flexrocket.dynamics.equations import FREE
from flexrocket.dynamics.simulator import Segment, Simulator, SolverOptions
from flexrocket.errors import ConfigError
from flexrocket.stability.timedomain import frozen_atmosphere

MACH, ALT = 0.6, 2000.0
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"


def _signals(sys, inputs, outputs, labels=()):
    body = sys.mass.full
    kw = dict(n_fins=4, nozzle=sys.thrust.node if sys.thrust else None,
              cg_station=float(-body.c[0] / body.mass))
    return (parse_inputs(inputs, body, **kw),
            parse_outputs(outputs, body, state_labels=labels, **kw))


@pytest.fixture(scope="module")
def rigid_plant(example_case):
    sys = example_case.flight_system(rigid=True, rail=False)
    held, trim = powered_trim(sys, mach=MACH, altitude=ALT, gamma=np.pi / 2, time=1.0)
    ins, outs = _signals(held, ["tvc", "fin:1"], ["gyro@cg", "alpha"])
    return held, build_plant(held, trim, ins, outs)


def _closed_form(held, trim):
    """The rigid pitch-plane derivatives about the CG (module docstring), from the tables."""
    fv = held.vehicle
    cs = fv.components
    S = cs.reference_area
    body = held.mass.full
    m = body.mass
    cg = body.c / m
    I_cg = body.J0 - m * (cg @ cg * np.eye(3) - np.outer(cg, cg))
    Iyy = I_cg[1, 1]
    V, rho, a = trim.speed, trim.density, trim.speed_of_sound
    M = V / a
    qbar = 0.5 * rho * V**2
    Zw = Zq = Mw = Mq = 0.0
    fin_defl = None
    for comp, node in zip(cs.components, fv.key_nodes, strict=True):
        t = comp.table
        scale = t.reference_area / S
        cna = float(t("cn_alpha", M)) * scale
        x_cp = -float(t("cp", M))
        key = body.coords[body.node_index([node])[0]]
        k = 1.0 if comp.kind == "body" else float(comp.normal[2]) ** 2
        arm = x_cp - cg[0]
        Zw += -qbar * S * cna * k / (m * V)
        Zq += qbar * S * cna * k * arm / (m * V)
        Mw += qbar * S * cna * k * arm / (Iyy * V)
        Mq += -qbar * S * cna * k * arm**2 / (Iyy * V)
        if comp.kind == "body" and t.has("cmq"):
            # The body's C_mq beyond what its normal force at the cp gives (about its x_m).
            lb = t.reference_length
            rest = float(t("cmq", M)) + 2 * float(t("cn_alpha", M)) * (
                (float(t("cp", M)) - t.moment_reference) / lb) ** 2
            Mq += qbar * t.reference_area * lb**2 * rest / (2 * V * Iyy)
        if comp.kind == "fin":
            # The panel's axial force changes with the pitch rate's u at its key node (±z).
            ca = float(t("ca", M)) * scale
            dca = float((t("ca", M + 1e-5) - t("ca", M - 1e-5)) / 2e-5) * scale
            z_cp = key[2] + comp.cp_offset[2]
            Mq += -(rho * V * S * ca + qbar * S * dca / a) * key[2] * z_cp / Iyy
        if comp.name == "fin-1":
            # Deflection δ about the span: dF/dδ = −q̄S(C_Nα − C_A) n; the cp turns with the
            # chord while the panel's axial force F₀ = −q̄ S C_A x̂ acts there.
            ca = float(t("ca", M)) * scale
            n = np.asarray(comp.normal)
            dF = -qbar * S * (cna - ca) * n
            p_cp = key + (x_cp - key[0]) * np.array([1.0, 0, 0]) + comp.cp_offset
            dp = (x_cp - key[0]) * (-n)
            F0 = -qbar * S * ca * np.array([1.0, 0, 0])
            dM = np.cross(dp, F0) + np.cross(p_cp - cg, dF)
            fin_defl = (dF[2] / m, dM[1] / Iyy)
    th = held.thrust
    T = float(th.motor.thrust(0.0))
    mdot = float(th.motor.mass_flow(0.0))
    d = th.position - cg
    Mq += -mdot * (d @ d - d[1] ** 2) / Iyy
    Zd = -T / m  # ∂e/∂δ_pitch = ŷ × x̂ = −ẑ
    Md = T * (th.position[0] - cg[0]) / Iyy
    return dict(Zw=Zw, Zq=Zq, Mw=Mw, Mq=Mq, Zd=Zd, Md=Md, fin=fin_defl, V=V, cg=cg)


def _cg_block(plant, cg):
    """The (w_cg, q) rows and columns of A and B: w_cg = w_B − q x_cg (the CG's velocity)."""
    iw, iq = plant.states.index("v_z"), plant.states.index("omega_y")
    Tm = np.eye(plant.A.shape[0])
    Tm[iw, iq] = -cg[0]
    A = Tm @ plant.A @ np.linalg.inv(Tm)
    B = Tm @ plant.B
    idx = [iw, iq]
    return A[np.ix_(idx, idx)], B[idx]


def test_rigid_tvc_plant_matches_the_closed_form_short_period(rigid_plant, validation):
    held, plant = rigid_plant
    ref = _closed_form(held, plant.point)
    A2, B2 = _cg_block(plant, ref["cg"])
    A_ref = np.array([[ref["Zw"], ref["V"] + ref["Zq"]], [ref["Mw"], ref["Mq"]]])
    B_ref = np.array([ref["Zd"], ref["Md"]])
    assert A2 == pytest.approx(A_ref, rel=1e-6)
    assert B2[:, 0] == pytest.approx(B_ref, rel=1e-6)  # tvc_pitch
    assert B2[:, 2] == pytest.approx(np.array(ref["fin"]), rel=1e-6)  # fin 1's deflection
    # The TVC → pitch-rate transfer function of the short period (Blakelock eq. 7-3):
    # q/δ = (M_δ s + M_w Z_δ − Z_w M_δ) / (s² − (Z_w + M_q) s + Z_w M_q − M_w (V + Z_q)).
    num, den = ss2tf(A2, B2[:, :1], np.array([[0.0, 1.0]]), np.zeros((1, 1)))
    Zw, Zq, Mw, Mq, Zd, Md, V = (ref[k] for k in ("Zw", "Zq", "Mw", "Mq", "Zd", "Md", "V"))
    den_ref = np.array([1.0, -(Zw + Mq), Zw * Mq - Mw * (V + Zq)])
    assert den == pytest.approx(den_ref, rel=1e-6)
    validation("TVC → pitch-rate plant, denominator", "closed-form short period (Blakelock)",
               np.max(np.abs(np.asarray(den) / den_ref - 1)), "1e-6")
    assert num[0, 1:] == pytest.approx([Md, Mw * Zd - Zw * Md], rel=1e-6)
    # The thrust moment arm turns the nose: a pitch-up gimbal (thrust toward −z at the tail)
    # gives a nose-down moment about the CG behind which the nozzle sits.
    assert ref["Md"] < 0


def test_rel_step_sets_the_step_of_a_as_of_b(rigid_plant):
    # A central difference errs by its truncation h²/6·f''' (Taylor), so the plant built with
    # a relative step h differs from the default's (h₀ = ε^{1/3} ≈ 6e-6, whose own truncation
    # ~4e-11 and round-off ε/h₀ ~ 4e-11 are negligible here) by ∝ h²: ten times the step,
    # a hundred times the difference, in A as in B; A is the stability Jacobian at that step.
    from flexrocket.stability.linear import analyse

    held, plant = rigid_plant
    ins, outs, point = plant.inputs, plant.outputs, plant.point
    diff = {}
    for h in (1e-3, 1e-2):
        p = build_plant(held, point, ins, outs, rel_step=h)
        assert np.array_equal(p.A, analyse(held, point, rel_step=h).A)
        diff[h] = [np.abs(p.A - plant.A).max() / np.abs(plant.A).max(),
                   np.abs(p.B - plant.B).max() / np.abs(plant.B).max()]
    assert diff[1e-3][0] > 1e-9  # A moves with the step (it did not: always the default)
    assert np.array(diff[1e-2]) / np.array(diff[1e-3]) == pytest.approx([100.0, 100.0], rel=0.05)


def _bending_residues(plant, shape_label: str):
    """The residue of each gyro_y output at the least-damped bending pole of the TVC
    pitch input, and that pole."""
    lam, V = np.linalg.eig(plant.A)
    W = np.linalg.inv(V)
    kinds = plant.linearization.kinds
    k = max((i for i, kd in enumerate(kinds) if kd == shape_label and lam[i].imag > 0),
            key=lambda i: lam[i].real)
    j = plant.input_names.index("tvc_pitch")
    return (plant.C @ V[:, k]) * (W[k] @ plant.B[:, j]), lam[k]


@pytest.fixture(scope="module")
def flexible_trim(example_case):
    sys = example_case.flight_system(rail=False)
    return powered_trim(sys, mach=MACH, altitude=ALT, gamma=np.pi / 2, time=1.0)


def test_gyro_residue_follows_the_bending_slope_and_cancels_where_it_is_zero(flexible_trim):
    held, trim = flexible_trim
    body = held.mass.full
    rows = body.node_index(body.groups["body"])
    rows = rows[np.argsort(body.coords[rows, 0])]
    nodes = body.node_ids[rows]
    specs = [f"gyro@node:{int(n)}" for n in nodes]
    ins, outs = _signals(held, ["tvc"], specs)
    plant = build_plant(held, trim, ins, outs)
    res, lam = _bending_residues(plant, "bending-y")
    # The pitch gyro (about y) at each node; the bending in the x–z plane turns about y.
    R = res[1::3]
    k = [i for i, lab in enumerate(body.shape_labels) if "bending" in lab]
    slope = body.node_shapes[rows][:, 4, k]  # rotation about y of each bending shape
    s = slope[:, np.argmax(np.abs(slope).max(axis=0))]
    # The residue is the eigenvector's rotation at the gyro: proportional to the slope there,
    # plus the small rigid-body rotation the aerodynamics couple into the bending mode.
    fit, *_ = np.linalg.lstsq(np.column_stack([s, np.ones_like(s)]), R, rcond=None)
    err = np.abs(R - np.column_stack([s, np.ones_like(s)]) @ fit).max()
    assert err < 0.02 * np.abs(R).max()
    assert abs(fit[1]) < 0.05 * np.abs(R).max()
    # Where the slope changes sign (the bending's displacement antinodes), the residue does too:
    # a gyro there sees no bending pole — the phase flip a control engineer places around.
    flips = np.nonzero(np.diff(np.sign(s)))[0]
    assert flips.size == 1  # the first free-free bending: one antinode between its two nodes
    i = int(flips[0])
    t = s[i] / (s[i] - s[i + 1])  # the zero of the slope between nodes i and i+1
    R0 = R[i] + t * (R[i + 1] - R[i])
    # To within the rigid rotation the aerodynamics couple into the mode (1.2 % of the largest
    # residue on the example): the pole cancels there.
    assert abs(R0) < 0.02 * np.abs(R).max()
    assert np.real(R[i - 2] * np.conj(R[i + 3])) < 0  # the residue's phase flips by 180°
    assert 40.0 < lam.imag / (2 * np.pi) < 80.0  # the first bending (56 Hz in vacuo)


@pytest.mark.parametrize("rigid", [True, False])
def test_linear_tvc_step_matches_the_nonlinear_simulation(example_case, rigid):
    sys = example_case.flight_system(rigid=rigid, rail=False)
    held, trim = powered_trim(sys, mach=MACH, altitude=ALT, gamma=np.pi / 2, time=1.0)
    frozen = frozen_atmosphere(held, trim)
    ins, outs = _signals(frozen, ["tvc"], ["gyro@station:0.5m", "alpha", "accel@cg"])
    plant = build_plant(frozen, trim, ins, outs)
    delta = np.radians(0.05)
    # Nonlinear: the gimbal stepped at t = 0 against the trim flown undisturbed (the vertical
    # climb is an equilibrium: the undisturbed run stays at the trim to round-off).
    from flexrocket.control.plant import with_inputs

    C0 = np.eye(3)  # not used by a TVC input
    stepped = with_inputs(frozen, plant.inputs, np.array([delta, 0.0]), C0)
    rate = 2000.0
    runs = []
    for s in (stepped, frozen):
        sim = Simulator(s, SolverOptions(output_rate=rate, rtol=1e-9))
        runs.append(sim.run(trim.y, 0.0, [Segment(FREE, (), t_end=1.0)]))
    t = runs[0].times
    from flexrocket.control.plant import read_outputs
    from flexrocket.stability.linear import state_map

    _, from_full, _, _, x0 = state_map(frozen, trim)

    def outputs(s, run):
        out = []
        for y in run.states:
            x = _minimal(frozen, trim, y)
            out.append(read_outputs(s, plant.outputs, x, y, None))
        return np.array(out)

    y_nl = outputs(stepped, runs[0]) - outputs(frozen, runs[1])
    # Linear: the step response x(t) = A⁻¹(e^{At} − I) B δ by the augmented exponential.
    m = plant.A.shape[0]
    aug = np.zeros((m + 1, m + 1))
    aug[:m, :m] = plant.A
    aug[:m, m] = plant.B[:, 0] * delta
    y_lin = []
    for tk in t:
        x = expm(aug * tk)[:m, m]
        y_lin.append(plant.C @ x + plant.D[:, 0] * delta)
    y_lin = np.array(y_lin)
    for name in ("gyro_y@station:0.5m", "alpha", "accel_z@cg"):
        i = plant.output_names.index(name)
        peak = np.abs(y_lin[:, i]).max()
        assert peak > 0
        assert np.abs(y_nl[:, i] - y_lin[:, i]).max() < 0.01 * peak, name


def _minimal(sys, trim, y):
    """The minimal state of a full state y (the inverse of `state_map`'s to_full)."""
    from flexrocket.vecmath import quat_log, quat_multiply

    lay = sys.layout
    Q0 = trim.y[lay.Q]
    th = quat_log(quat_multiply(np.array([Q0[0], *(-Q0[1:])]), y[lay.Q]))
    return np.concatenate([th, y[lay.v], y[lay.omega], y[lay.q], y[lay.qdot]])


def test_exports_round_trip_and_poles_are_the_stability_eigenvalues(example_case, tmp_path):
    plant = plant_at(example_case, mach=1.2, inputs=["wind", "force@station:0.3m"],
                     outputs=["gyro@cg", "accel@nozzle", "fin_tip", "state:omega_y"])
    stab = example_case.stability(mach=1.2)
    ours = sorted(plant.poles, key=lambda z: (round(z.real, 6), z.imag))
    theirs = [complex(m["real"], s * m["imag"]) for m in stab.modes
              for s in ((1, -1) if m["imag"] > 0 else (1,))]
    theirs = sorted(theirs, key=lambda z: (round(z.real, 6), z.imag))
    assert np.allclose(ours, theirs, rtol=1e-7, atol=1e-9)
    write_plant(plant, tmp_path / "p.mat")
    m = loadmat(tmp_path / "p.mat", simplify_cells=True)
    for k in "ABCD":
        assert np.array_equal(m[k], getattr(plant, k))
    assert list(m["states"]) == list(plant.states)
    assert list(m["outputs"]) == plant.output_names
    write_plant(plant, tmp_path / "p.npz")
    z = np.load(tmp_path / "p.npz")
    assert np.array_equal(z["B"], plant.B) and list(z["inputs"]) == plant.input_names
    write_plant(plant, tmp_path / "p.nc")
    import xarray as xr

    with xr.open_dataset(tmp_path / "p.nc") as ds:
        assert np.array_equal(ds["C"].values, plant.C)
        assert list(ds["output"].values) == plant.output_names
    assert to_dataset(plant).attrs["mach"] == pytest.approx(1.2, rel=1e-9)
    sysc = to_control(plant)
    assert np.allclose(np.sort_complex(sysc.poles()), np.sort_complex(plant.poles),
                       rtol=1e-9, atol=1e-9)
    assert list(sysc.input_labels) == [n.replace(".", "p") for n in plant.input_names]
    # The fin tips: four outputs, each seeing its own fin's flap.
    assert [o for o in plant.output_names if o.endswith("_tip")] == [
        "fin1_tip", "fin2_tip", "fin3_tip", "fin4_tip"]


def test_frozen_time_plant_along_the_ascent_holds_the_thrust_of_that_moment(example_case,
                                                                              example_flight):
    (p,) = plants_along_ascent(example_case, [1.0], inputs=["tvc"], outputs=["gyro@cg"],
                               flight=example_flight)
    sys = example_flight.run.system
    T = float(sys.thrust.motor.thrust(1.0))
    held_mass = float(sys.mass.mass(sys.propellant_fraction(1.0)))
    # Newton for the whole flexible body: m·∂a_cg/∂δ_pitch = T ∂e/∂δ = −T ẑ, with
    # a_cg = a_B + ω̇ × c/m + P q̈/m (the CG's elastic motion) — the gimbal's force over the
    # mass of that moment.
    body = sys.mass.at(sys.propellant_fraction(1.0))
    n = body.n_q
    lay = sys.layout
    q = p.point.y[lay.q]
    b = p.B[:, 0]
    a_cg = b[3:6] + np.cross(b[6:9], (body.c + body.P @ q) / body.mass) \
        + body.P @ b[9 + n:] / body.mass
    # (x: the nozzle's elastic trim rotation θ_n turns the gimballed line, θ_n × ∂e/∂δ ~ 1e-6)
    assert a_cg[2] == pytest.approx(-T / held_mass, rel=1e-6)
    assert np.abs(a_cg[:2]).max() < 1e-5 * T / held_mass
    assert p.time == 1.0 and p.point.kind == "flight"
    # Its speed is the ascent's at that time.
    ds = example_flight.dataset
    assert p.point.speed == pytest.approx(float(ds["airspeed_mps"].interp(time=1.0)), rel=2e-3)
    with pytest.raises(ConfigError, match="not yet in free flight"):
        plants_along_ascent(example_case, [0.05], flight=example_flight)
    with pytest.raises(ConfigError, match="outside the ascent"):
        plants_along_ascent(example_case, [1e4], flight=example_flight)


@pytest.mark.parametrize("spec, match", [
    (["gyr@cg"], "did you mean 'gyro'"),
    (["gyro"], "needs a location"),
    (["gyro@node:abc"], "integer id"),
    (["gyro@node:999999"], "not in the flexible body"),
    (["gyro@station:3kg"], "expected a length"),
    (["alpha@cg"], "takes no location"),
    (["state:omega_q"], "did you mean 'omega_y'"),
    (["alpha", "alpha"], "given twice"),
])
def test_bad_output_specs_get_clear_errors(example_case, spec, match):
    sys = example_case.drop_system()
    body = sys.mass.full
    with pytest.raises(ConfigError, match=match):
        parse_outputs(spec, body, n_fins=4, nozzle=None, cg_station=1.5,
                      state_labels=("theta_x", "omega_y"))


def test_bad_input_specs_and_unpowered_tvc(example_case):
    body = example_case.drop_system().mass.full
    kw = dict(n_fins=4, nozzle=None, cg_station=1.5)
    with pytest.raises(ConfigError, match="fin 7 does not exist"):
        parse_inputs(["fin:7"], body, **kw)
    with pytest.raises(ConfigError, match="needs thrust"):
        parse_inputs(["tvc"], body, **kw)
    with pytest.raises(ConfigError, match="needs thrust"):
        plant_at(example_case, mach=1.2, inputs=["tvc"], outputs=["alpha"]) \
            if example_case.spec.motor is None else \
            build_plant(example_case.drop_system(), example_case.stability(mach=1.2).trim,
                        parse_inputs(["tvc"], body, **{**kw, "nozzle": 1}),
                        parse_outputs(["alpha"], body, state_labels=(), **kw))


def _case_with(tmp_path, extra: str):
    import shutil

    from flexrocket.case import load_case

    shutil.copytree(EXAMPLE.parent / "motors", tmp_path / "motors")
    path = tmp_path / "case.toml"
    path.write_text(EXAMPLE.read_text() + "\n" + extra)
    return load_case(path)


def test_sensors_and_actuators_tables_are_checked_and_used(tmp_path):
    case = _case_with(tmp_path, '[sensors]\nnose_gyro = "gyro@station:0.3m"\n'
                                'tail_accel = "accel@nozzle"\n\n[actuators]\nrcs = '
                                '"force@station:0.2m"\n')
    plant = case.plant(mach=1.2)
    assert plant.input_names == ["rcs_x", "rcs_y", "rcs_z"]
    assert plant.output_names[:3] == ["nose_gyro_x", "nose_gyro_y", "nose_gyro_z"]
    # A lateral force at the nose turns the vehicle: the gyro's response has the force's
    # moment about the CG over I (no direct feedthrough to a gyro).
    assert np.all(plant.D[:3] == 0.0)
    for bad, match in (('[sensors]\ng = "gyro@statoin:1m"\n', "sensors.g: expected a location"),
                       ('[sensors]\ng = "gyros@cg"\n', "did you mean 'gyro'"),
                       ('[actuators]\nf = "force"\n', "actuators.f: 'force' needs a location"),
                       ('[sensors]\ng = 3\n', "sensors.g: expected a signal spec")):
        sub = tmp_path / f"c{abs(hash(bad))}"
        sub.mkdir()
        with pytest.raises(ConfigError, match=match):
            _case_with(sub, bad)


def test_cli_linearize_json_and_files(tmp_path, capsys):
    import json

    from flexrocket.cli import main

    rc = main(["linearize", str(EXAMPLE), "--time", "1.0,2.5", "--inputs", "tvc,wind",
               "--outputs", "gyro@station:1.2m,alpha", "--format", "npz", "--out",
               str(tmp_path), "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("states", "inputs", "outputs", "poles", "file", "plants"):
        assert key in out
    assert out["inputs"] == ["tvc_pitch", "tvc_yaw", "wind_x", "wind_y", "wind_z"]
    assert set(out["poles"][0]) >= {"real", "imag", "frequency_hz", "damping_ratio", "kind"}
    assert len(out["poles"]) == len(out["states"])
    assert [p["time_s"] for p in out["plants"]] == [1.0, 2.5]
    for p in out["plants"]:
        z = np.load(p["file"])
        assert z["A"].shape == (len(out["states"]),) * 2
    assert main(["linearize", str(EXAMPLE), "--mach", "1.2", "--time", "1"]) == 2
    assert main(["linearize", str(EXAMPLE), "--mach", "1.2", "--inputs", "tvc"]) == 2
    assert "needs thrust" in capsys.readouterr().err


def test_the_example_script_runs(tmp_path, monkeypatch, capsys):
    import runpy

    monkeypatch.chdir(tmp_path)
    runpy.run_path(str(EXAMPLE.parent / "control_plant.py"), run_name="__main__")
    out = capsys.readouterr().out
    assert "bending" in out and (tmp_path / "out" / "tvc_plant.mat").is_file()


def test_cli_linearize_bode_and_argument_errors(tmp_path, capsys):
    from flexrocket.cli import main

    rc = main(["linearize", str(EXAMPLE), "--mach", "0.6", "--altitude", "2000", "--gamma",
               "90deg", "--powered", "--outputs", "gyro@station:0.5m,alpha", "--out",
               str(tmp_path), "--bode"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "bending-y" in out and (tmp_path / "bode.png").stat().st_size > 10_000
    assert (tmp_path / "plant.mat").is_file()
    # --powered without --altitude, --time with trim options, and a bad location: exit 2.
    for argv, match in ((["--mach", "0.6", "--powered"], "needs --altitude"),
                        (["--time", "1", "--powered"], "go with --mach"),
                        (["--mach", "1.2", "--outputs", "gyro@station:1.2kg"],
                         "expected a length")):
        assert main(["linearize", str(EXAMPLE), *argv]) == 2
        assert match in capsys.readouterr().err


def test_bending_antinode_is_where_the_first_bending_slope_vanishes(example_case):
    from flexrocket.control.plants import bending_antinode_station

    body = example_case.body()
    x = bending_antinode_station(body)
    # The free-free first bending of a uniform-ish beam: its antinode near mid-length
    # (0.5 L for a uniform free-free beam, Blevins table 8-1); the example's mass
    # distribution moves it, but not out of the middle third.
    length = float(np.ptp(body.coords[:, 0]))
    assert length / 3 < x < 2 * length / 3
