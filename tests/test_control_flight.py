"""Controllers flying the flexible vehicle (`control.closedloop`, `control.loop`,
`control.csi`), against references nobody here wrote:

* the sampled-data closed loop's poles from the exported plant and python-control (its
  ``c2d`` and ``feedback``) against the poles fitted from the nonlinear closed-loop flight
  (matrix pencil): within 2 % (the issue's bound);
* the classic control–structure interaction demonstration (a rate loop designed rigid, the
  gyro where the bending slope is large) in the linear loop and in the flight, agreeing on the
  frequency that goes unstable;
* the compiled path's in-place inputs against the numpy reference's rebuilt systems.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from flexrocket.control.actuators import ActuatorModel, ActuatorSpec
from flexrocket.control.controllers import CallableController, PIDController, PIDLoop
from flexrocket.control.loop import actuator_system, closed_loop_poles, loop_gain
from flexrocket.control.sensors import SensorSpec
from flexrocket.errors import ConfigError

MACH, ALTITUDE, RATE = 0.4, 1000.0, 200.0
SERVO = ActuatorModel(frequency=25.0, damping=0.7)


def _pid(sensor: str, kp: float, ki: float, rate: float = RATE, notch=None) -> PIDController:
    return PIDController(tuple(PIDLoop(f"{sensor}_{ax}", f"gim_{c}", kp=kp, ki=ki,
                                       notch_hz=notch)
                               for ax, c in (("y", "pitch"), ("z", "yaw"))), rate)


@pytest.fixture(scope="module")
def plants(example_case):
    from flexrocket.control.plants import plant_at

    kw = dict(mach=MACH, altitude=ALTITUDE, gamma=np.pi / 2, powered=True,
              inputs={"gim": "tvc"}, outputs={"g": "gyro@station:1.0m"})
    return {rigid: plant_at(example_case, rigid=rigid, **kw) for rigid in (True, False)}


def _python_control_poles(plant, ctrl, act) -> np.ndarray:
    """The same loop assembled by python-control: the plant sampled by its c2d (zero-order
    hold), the PID's and the servos' difference equations as discrete state spaces, closed by
    its feedback (positive: the controller's sign is in its gains)."""
    control = pytest.importorskip("control")
    from flexrocket.control.loop import controller_system

    T = 1.0 / ctrl.rate
    G = control.c2d(control.ss(plant.A, plant.B, plant.C, plant.D), T, "zoh")
    K = controller_system(ctrl, plant.output_names, plant.input_names)
    Kd = control.ss(K.A, K.B, K.C, K.D, T)
    Ad = control.ss(act.A, act.B, act.C, act.D, T)
    forward = control.series(Ad, G)  # command → actuator → plant → readings
    cl = control.feedback(forward, Kd, sign=+1)
    z = np.asarray(cl.poles(), dtype=complex)
    return np.log(z[np.abs(z) > 1e-8]) / T  # the delay states' z = 0 left out


def _dominant(poles: np.ndarray, lo: float = 1.0, hi: float = 100.0) -> complex:
    """The least damped oscillatory pole with lo < |Im| < hi [rad/s]."""
    p = poles[(np.abs(poles.imag) > lo) & (np.abs(poles.imag) < hi) & (poles.imag > 0)]
    return complex(p[np.argmax(p.real)])


@pytest.mark.parametrize("rigid", [True, False], ids=["rigid", "flexible"])
def test_the_nonlinear_closed_loop_has_the_poles_of_the_plant_and_controller(
        example_case, plants, rigid, validation):
    """A pitch-rate kick from a powered vertical-climb trim, flown with the PI rate loop and
    the servos; the attitude mode fitted from the gyro's reading against python-control's
    closed loop of the exported plant, the same controller and servos: frequency and damping
    within 2 % (the issue's bound; measured ~1e-4)."""
    from flexrocket.control.flown import controlled_simulator
    from flexrocket.control.plant import powered_trim
    from flexrocket.dynamics.equations import FREE
    from flexrocket.dynamics.simulator import Segment, SolverOptions
    from flexrocket.stability.timedomain import frozen_atmosphere, matrix_pencil

    plant = plants[rigid]
    ctrl = _pid("g", -0.1, -0.5)
    act = actuator_system([SERVO, SERVO], ["tvc", "tvc"], 1.0 / RATE)
    ref = _dominant(_python_control_poles(plant, ctrl, act))
    ours = _dominant(closed_loop_poles(plant, ctrl, act))
    assert abs(ours - ref) < 1e-6 * abs(ref)  # the package's own assembly: the same loop

    sys = example_case.flight_system(rigid=rigid, rail=False)
    sys, trim = powered_trim(sys, mach=MACH, altitude=ALTITUDE, gamma=np.pi / 2)
    sys = frozen_atmosphere(sys, trim)
    opts = SolverOptions(rtol=1e-8, output_rate=RATE, max_time=5.0)
    sim, loop = controlled_simulator(example_case, sys, opts, ctrl,
                                     sensors=[SensorSpec("g", "gyro@station:1.0m")],
                                     actuators=[ActuatorSpec("gim", "tvc", SERVO)])
    y0 = trim.y.copy()
    y0[sim.layout.omega.start + 1] += 0.01
    run = sim.run(y0, 0.0, [Segment(FREE, (), t_end=4.0)])
    assert run.reason == "end time"
    a = loop.record.arrays()
    keep = a["time"] > 0.3
    fit = _dominant(matrix_pencil(a["time"][keep], a["reading_g_y"][keep], order=3))
    w_ref, w_fit = abs(ref), abs(fit)
    z_ref, z_fit = -ref.real / w_ref, -fit.real / w_fit
    assert w_fit == pytest.approx(w_ref, rel=0.02)
    assert z_fit == pytest.approx(z_ref, rel=0.02)
    label = "rigid" if rigid else "flexible"
    validation(f"closed loop ({label}): attitude-mode frequency", "python-control closed loop "
               "of the exported plant", w_fit / w_ref - 1, "2 %")
    validation(f"closed loop ({label}): attitude-mode damping", "python-control closed loop "
               "of the exported plant", z_fit / z_ref - 1, "2 %")


LONG = Path(__file__).resolve().parents[1] / "examples" / "long_tvc_rocket.toml"


@pytest.fixture(scope="module", params=["example", "long"])
def csi(request, example_case):
    """The study on the example (first bending 56.6 Hz) and on its longer, more flexible
    variant (`examples/long_tvc_rocket.toml`, 21.6 Hz), with the same rigid-designed gains."""
    from flexrocket.case import load_case
    from flexrocket.control.csi import csi_study

    case = example_case if request.param == "example" else load_case(LONG)
    return csi_study(case)


def test_a_rate_loop_designed_rigid_goes_unstable_on_the_bending_mode(csi, validation):
    """The classic demonstration on the example and its long variant: stable rigid (a sound
    design: phase margin ≥ 45°), unstable flexible with the gyro near the tail where the first
    bending mode's slope is large, restored by a notch at the bending frequency or by the gyro
    moved to the mode's slope node. The flights' fitted elastic poles agree with the linear
    loop's (growth rate within 5 % of the frequency's scale, frequency within 0.5 %)."""
    c = csi.configs
    assert csi.phase_margin_deg > 45
    assert c["rigid"].stable
    assert not c["flexible"].stable
    assert c["notch"].stable and c["moved"].stable
    bend = 2 * np.pi * csi.bending_hz
    p = c["flexible"].elastic_pole
    # the first bending's branch: the loop stiffens it (+0.6 % on the example, +18 % on the
    # long variant), far from the next elastic mode (135 Hz and up)
    assert p.real > 0 and abs(p.imag) == pytest.approx(bend, rel=0.25)
    for name in ("flexible", "notch", "moved"):
        lin, fit = c[name].elastic_pole, c[name].fitted_pole
        assert abs(fit.imag) == pytest.approx(abs(lin.imag), rel=0.005)
        assert fit.real == pytest.approx(lin.real, abs=0.05 * max(abs(lin.real), 1.0))
    assert c["flexible"].fitted_pole.real > 0 > c["notch"].fitted_pole.real
    validation(f"CSI ({csi.bending_hz:.1f} Hz bending): unstable pole, flight vs linear loop",
               "the sampled-data closed loop of the exported plant",
               c["flexible"].fitted_pole.real / p.real - 1, "5 %")


def test_the_loop_gain_and_the_poles_agree_on_the_frequency_that_goes_unstable(csi):
    """Nyquist on the flexible loop gain: near the bending frequency its phase crosses ±180°
    with |L| > 1 (a gain margin below 1: unstable, as the poles say), while the rigid, notched
    and moved loops stay below 1 there. At the critical gain (the law scaled by the margin)
    the closed loop's bending pole sits on the imaginary axis at that phase crossover's
    frequency, within 2 %."""
    from flexrocket.control.csi import rate_loop

    f = csi.frequency_hz
    c = csi.configs
    band = (f > 0.5 * csi.bending_hz) & (f < 2.0 * csi.bending_hz)
    L = c["flexible"].loop
    phase = np.angle(L)
    # the phase crossover: Im L changes sign where Re L < 0
    k = np.nonzero(band[:-1] & (np.sign(L.imag[:-1]) != np.sign(L.imag[1:]))
                   & (L.real[:-1] < 0))[0]
    assert k.size
    k = k[np.argmax(np.abs(L[k]))]
    w = abs(L.imag[k]) / (abs(L.imag[k]) + abs(L.imag[k + 1]))
    f180 = f[k] + w * (f[k + 1] - f[k])
    gain = abs(L[k] + w * (L[k + 1] - L[k]))
    assert gain > 1.0 and abs(abs(np.degrees(phase[k])) - 180) < 5
    for name in ("rigid", "notch", "moved"):
        assert np.abs(c[name].loop[band]).max() < 1.0
    scale = 1.0 / gain
    ctrl = rate_loop("gyro", csi.kp * scale, csi.ki * scale, csi.rate)
    poles = closed_loop_poles(csi.plants[False], ctrl, csi.actuators)
    el = poles[(np.abs(poles.imag) > np.pi * csi.bending_hz) & (poles.imag > 0)]
    p = el[np.argmax(el.real)]
    assert abs(p.real) < 0.01 * abs(p.imag)
    assert abs(p.imag) / (2 * np.pi) == pytest.approx(f180, rel=0.02)


def test_the_compiled_inputs_are_the_numpy_reference_systems(example_case):
    """TVC, a fin deflection, air brakes and a node force driven by an open-loop schedule:
    the compiled kernel's arrays changed in place fly the same ascent as the numpy path's
    rebuilt systems (`control.plant.with_inputs`), to the integration's tolerance."""
    from flexrocket.control.flown import controlled_simulator
    from flexrocket.dynamics.scenarios import ascent
    from flexrocket.dynamics.simulator import SolverOptions

    acts = [ActuatorSpec("gim", "tvc", ActuatorModel(frequency=20.0)),
            ActuatorSpec("fin", "fin:2"), ActuatorSpec("ab", "airbrake",
                                                        ActuatorModel(drag_coefficient=0.8)),
            ActuatorSpec("push", "force@station:1.0m")]

    def schedule(t, readings):
        return {"gim_pitch": 0.01 * np.sin(5 * t), "gim_yaw": 0.005, "fin": 0.02 * t,
                "ab": min(t, 1.0), "push_y": 20.0 * np.cos(3 * t)}

    ends = {}
    for compiled in (True, False):
        sys = example_case.flight_system(rigid=False)
        opts = SolverOptions(compiled=compiled, max_time=0.6, rtol=1e-8)
        sim, loop = controlled_simulator(example_case, sys, opts,
                                         CallableController(schedule, 50.0),
                                         sensors=[SensorSpec("g", "gyro@cg")], actuators=acts)
        y0, plan = ascent(sim.sys, sim, to_ground=False)
        run = sim.run(y0, 0.0, plan)
        assert run.reason == "max_time"
        ends[compiled] = (run.states[-1], loop.record.arrays())
    (y_c, rec_c), (y_n, rec_n) = ends[True], ends[False]
    lay = example_case.flight_system().layout
    for part in (lay.R, lay.v, lay.omega):
        scale = np.abs(y_n[part]).max()
        assert np.abs(y_c[part] - y_n[part]).max() < 1e-5 * scale
    assert np.abs(rec_c["reading_g_x"] - rec_n["reading_g_x"]).max() < 1e-4
    assert np.array_equal(rec_c["actuator_ab"], rec_n["actuator_ab"])


def test_the_servo_follows_a_step_as_the_second_order_system_and_keeps_its_limits():
    """The exact discretization against the closed form x(t) = 1 − e^{−ζωt}(cos ω_d t +
    ζ/√(1−ζ²) sin ω_d t); the mean over each interval against its integral; the rate and
    position limits."""
    from flexrocket.control.actuators import ActuatorChannel

    wn, z, dt = 2 * np.pi * 10.0, 0.5, 1e-3
    ch = ActuatorChannel(ActuatorModel(frequency=10.0, damping=z), dt, (-np.inf, np.inf))
    wd = wn * np.sqrt(1 - z * z)

    def exact(t):
        return 1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z)
                                          * np.sin(wd * t))

    means = [ch.update(1.0) for _ in range(200)]
    t = np.arange(1, 201) * dt
    assert ch.x == pytest.approx(exact(t[-1]), abs=1e-12)
    fine = np.linspace(t[-2], t[-1], 2001)
    assert means[-1] == pytest.approx(np.trapezoid(exact(fine), fine) / dt, abs=1e-9)
    lim = ActuatorChannel(ActuatorModel(frequency=10.0, limit=0.1, rate_limit=2.0), dt,
                          (-0.1, 0.1))
    xs = []
    for _ in range(300):
        lim.update(1.0)
        xs.append(lim.x)
    assert np.max(np.diff([0.0, *xs])) <= 2.0 * dt + 1e-15
    assert max(xs) == pytest.approx(0.1) and lim.limited


def test_the_pid_runs_its_own_state_space():
    """`control.loop.pid_system` (the loop the poles are computed from) against the PID as it
    runs, on a random measurement: the same commands, filters included."""
    from flexrocket.control.controllers import PIDLoopState
    from flexrocket.control.loop import pid_system

    rng = np.random.default_rng(0)
    loop = PIDLoop("m", "c", kp=1.3, ki=0.7, kd=0.05, notch_hz=30.0, lowpass_hz=60.0,
                   derivative_hz=40.0)
    run = PIDLoopState(loop, 400.0)
    ss = pid_system(loop, 400.0)
    x = np.zeros(ss.A.shape[0])
    y = rng.standard_normal(500)
    # compare from a common start: both at rest and e_prev = 0, fed zero then y
    run.reset()
    run.update(0.0)
    x[:] = 0.0
    u_run, u_ss = [], []
    for yk in y:
        u_run.append(run.update(yk))
        u_ss.append(float((ss.C @ x)[0] + ss.D[0, 0] * yk))
        x = ss.A @ x + ss.B[:, 0] * yk
    assert np.allclose(u_run, u_ss, rtol=1e-10, atol=1e-12)


def test_a_notch_and_a_low_pass_have_their_analogue_gains_at_their_frequencies():
    """Prewarped bilinear transforms: the notch's gain at its centre is its depth (0), the
    Butterworth low-pass's −3 dB (1/√2) at its corner, both exact there."""
    from flexrocket.control.controllers import lowpass, notch

    rate = 400.0
    for f, filt, gain in ((56.6, notch(56.6, rate), 0.0), (80.0, lowpass(80.0, rate),
                                                           1 / np.sqrt(2))):
        z = np.exp(2j * np.pi * f / rate)
        b, a = filt.b, filt.a
        H = (b[0] + b[1] / z + b[2] / z**2) / (a[0] + a[1] / z + a[2] / z**2)
        assert abs(H) == pytest.approx(gain, abs=1e-12)
    with pytest.raises(ConfigError, match="Nyquist"):
        notch(250.0, rate)


def test_bad_controllers_and_names_are_clear_errors(example_case):
    from flexrocket.control.flown import make_controller

    with pytest.raises(ConfigError, match="module:function"):
        make_controller(example_case, "nonsense")
    with pytest.raises(ConfigError, match=r"\[\[control.loop\]\]"):
        make_controller(example_case, "pid")
    with pytest.raises(ConfigError, match="cannot import"):
        make_controller(example_case, "no_such_module_xyz:make")
    with pytest.raises(ConfigError, match="which no actuator takes"):
        example_case.fly(rigid=True, controller=CallableController(lambda t, r: {"x": 1}, 10),
                         actuators=[ActuatorSpec("gim", "tvc")],
                         options=example_case.solver_options(max_time=0.5))
    with pytest.raises(ConfigError, match="which no sensor gives"):
        example_case.fly(rigid=True, controller=_pid("nope", 1.0, 0.0),
                         actuators=[ActuatorSpec("gim", "tvc")],
                         options=example_case.solver_options(max_time=0.5))
    with pytest.raises(ConfigError, match="drag_coefficient"):
        example_case.fly(rigid=True, controller=CallableController(lambda t, r: {}, 10),
                         actuators=[ActuatorSpec("ab", "airbrake")],
                         options=example_case.solver_options(max_time=0.5))
    with pytest.raises(ConfigError, match="cannot be flown"):
        example_case.fly(rigid=True, controller=CallableController(lambda t, r: {}, 10),
                         sensors=[SensorSpec("a", "attitude")],
                         actuators=[ActuatorSpec("gim", "tvc")],
                         options=example_case.solver_options(max_time=0.5))


def test_loop_gain_and_poles_need_a_linear_controller(plants):
    act = actuator_system([SERVO, SERVO], ["tvc", "tvc"], 1.0 / RATE)
    with pytest.raises(ConfigError, match="built-in PID"):
        closed_loop_poles(plants[True], CallableController(lambda t, r: {}, RATE), act)
    with pytest.raises(ConfigError, match="not a plant output"):
        loop_gain(plants[True], _pid("x", 1.0, 0.0), act, [1.0])


@pytest.mark.parametrize("rigid", [True, False], ids=["rigid", "flexible"])
def test_an_lqr_designed_on_the_exported_plant_flies_its_closed_loop_poles(
        example_case, plants, rigid, validation):
    """A discrete LQR (`control.controllers.lqr_controller`) on the plant's pitch and yaw
    states (and, flexible, every elastic one), fed the true state: its gain against
    python-control's ``dlqr`` of the same sampled plant, and the nonlinear flight's attitude
    pole against dlqr's closed-loop eigenvalues within 2 % (measured ~1e-4)."""
    control = pytest.importorskip("control")
    from flexrocket.control.controllers import lqr_controller
    from flexrocket.control.flown import controlled_simulator
    from flexrocket.control.plant import powered_trim
    from flexrocket.control.sensors import state_sensors
    from flexrocket.dynamics.equations import FREE
    from flexrocket.dynamics.simulator import Segment, SolverOptions
    from flexrocket.stability.timedomain import frozen_atmosphere, matrix_pencil

    plant = plants[rigid]
    states = ["theta_y", "theta_z", "v_y", "v_z", "omega_y", "omega_z"] + \
        [s for s in plant.states if s.startswith("q")]
    idx = [plant.states.index(s) for s in states]
    Q = np.diag([10.0, 10.0, 0.01, 0.01, 1.0, 1.0] + [1.0] * (len(states) - 6))
    R = 10.0 * np.eye(2)
    rate = 100.0
    ctrl = lqr_controller(plant, Q, R, rate, states=states)
    G = control.c2d(control.ss(plant.A[np.ix_(idx, idx)], plant.B[idx], np.eye(len(idx)), 0),
                    1 / rate)
    K, _, E = control.dlqr(G.A, G.B, Q, R)
    assert np.abs(K - ctrl.gain).max() < 1e-8 * np.abs(K).max()
    ref = _dominant(np.log(E.astype(complex)) * rate, hi=30.0)

    sys = example_case.flight_system(rigid=rigid, rail=False)
    sys, trim = powered_trim(sys, mach=MACH, altitude=ALTITUDE, gamma=np.pi / 2)
    sys = frozen_atmosphere(sys, trim)
    opts = SolverOptions(rtol=1e-8, output_rate=rate, max_time=5.0)
    sim, loop = controlled_simulator(example_case, sys, opts, ctrl,
                                     sensors=state_sensors(states),
                                     actuators=[ActuatorSpec("gim", "tvc")], reference=trim)
    y0 = trim.y.copy()
    y0[sim.layout.omega.start + 1] += 0.01
    sim.run(y0, 0.0, [Segment(FREE, (), t_end=4.0)])
    a = loop.record.arrays()
    keep = a["time"] > 0.2
    fit = _dominant(matrix_pencil(a["time"][keep], a["reading_omega_y"][keep], order=3))
    assert abs(fit) == pytest.approx(abs(ref), rel=0.02)
    assert -fit.real / abs(fit) == pytest.approx(-ref.real / abs(ref), rel=0.02)
    validation(f"LQR closed loop ({'rigid' if rigid else 'flexible'}): attitude pole",
               "python-control dlqr on the exported plant", abs(fit - ref) / abs(ref), "2 %")


def test_a_linear_controller_is_the_pid_it_was_written_from(plants):
    """`LinearController` (what a python-control design becomes) built from the PID loops'
    own state spaces closes the same loop: the same poles; a continuous state space is
    refused."""
    from scipy.linalg import block_diag

    from flexrocket.control.controllers import LinearController, from_statespace
    from flexrocket.control.loop import pid_system

    pid = _pid("g", -0.1, -0.5)
    parts = [pid_system(lp, RATE) for lp in pid.loops]
    lin = LinearController(block_diag(*[p.A for p in parts]), block_diag(*[p.B for p in parts]),
                           block_diag(*[p.C for p in parts]), block_diag(*[p.D for p in parts]),
                           ("g_y", "g_z"), ("gim_pitch", "gim_yaw"), RATE)
    act = actuator_system([SERVO, SERVO], ["tvc", "tvc"], 1.0 / RATE)
    a = np.sort_complex(closed_loop_poles(plants[False], pid, act))
    b = np.sort_complex(closed_loop_poles(plants[False], lin, act))
    assert np.allclose(a, b, rtol=1e-9, atol=1e-9)
    # its running law is the same as the PID's
    rng = np.random.default_rng(1)
    for _ in range(50):
        r = {"g_y": rng.standard_normal(), "g_z": rng.standard_normal()}
        u1, u2 = pid.update(0.0, r), lin.update(0.0, r)
        assert u1 == pytest.approx(u2, rel=1e-12, abs=1e-14)

    class Continuous:
        A, B, C, D, dt = np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)), 0
    with pytest.raises(ConfigError, match="dt > 0"):
        from_statespace(Continuous(), ["g_y"], ["gim_pitch"])


def test_the_apogee_controller_brings_the_apogee_to_its_target(tmp_path):
    """The built-in apogee controller (`[control.apogee]`): air brakes of ΔC_D 1.2 on the
    reference area, a 20 Hz GNSS, aiming at 8.5 km where the ascent reaches 10.55 km without
    them. Its prediction (a vertical coast with the vehicle's C_D over Mach in the
    atmosphere's density) is checked against the uncontrolled flight first: from the state
    at 4 s it predicts that flight's apogee within 0.5 % (the coast is not vertical: the
    flight leans 6°). Flown, the apogee is the target within 0.5 %, the brakes half-way out."""
    from flexrocket.case import load_case
    from flexrocket.control.flown import make_controller
    from rocketpy_spec import case_with_drag

    base, _ = case_with_drag(tmp_path, Path(__file__).resolve().parents[1] / "examples"
                             / "sounding_rocket.toml")
    text = base.path.read_text() + '''
[sensors.nav]
signal = "gnss"
rate = "20 Hz"

[actuators.brake]
signal = "airbrake"
drag_coefficient = 1.2
rate_limit = 0.5

[control]
controller = "apogee"
rate = "20 Hz"

[control.apogee]
target = "8500 m"
command = "brake"
height = "nav_z"
vertical_speed = "nav_vz"
'''
    path = tmp_path / "brakes.toml"
    path.write_text(text)
    case = load_case(path)
    free = case.fly(rigid=True, controller="none")
    ds = free.dataset
    k = int(np.searchsorted(ds["time"].values, 4.0))
    ctrl = make_controller(case, "apogee")
    predicted = ctrl.predicted_apogee(float(ds["height_m"][k]), float(ds["velocity_mps"][k, 2]))
    assert predicted == pytest.approx(free.summary["apogee_m"], rel=0.005)
    flight = case.fly(rigid=True)
    assert flight.summary["apogee_m"] == pytest.approx(8500.0, rel=0.005)
    t = flight.dataset["control_time"].values
    level = flight.dataset["actuator_brake"].values
    coast = (t > 6.0) & (t < 25.0)
    assert 0.05 < level[coast].min() <= level[coast].max() < 0.5
    with pytest.raises(ConfigError, match="not an air-brake actuator"):
        make_controller(case.derived(replace(case.spec, actuator_specs=())), "apogee")


def test_a_roll_loop_on_the_fins_flies_its_closed_loop_pole(example_case, validation):
    """Active fins: the four fins deflected together (a roll moment) by a PI roll-rate loop on
    a gyro, from a steady powered climb with a roll-rate kick. The flight's roll pole against
    the sampled-data loop's of the exported plant (its fin inputs from the rebuilt systems of
    `control.plant.with_inputs`, the flight's from the kernel's arrays changed in place):
    within 2 %."""
    from flexrocket.control.flown import controlled_simulator
    from flexrocket.control.plant import powered_trim
    from flexrocket.control.plants import plant_at
    from flexrocket.dynamics.equations import FREE
    from flexrocket.dynamics.simulator import Segment, SolverOptions
    from flexrocket.stability.timedomain import frozen_atmosphere, matrix_pencil

    mach, altitude, rate = 0.8, 1000.0, 100.0
    plant = plant_at(example_case, mach=mach, altitude=altitude, gamma=np.pi / 2,
                     powered=True, rigid=True, inputs={"fin": "fins"},
                     outputs={"g": "gyro@cg"})
    fins = plant.input_names
    ctrl = PIDController(tuple(PIDLoop("g_x", name, kp=-0.002, ki=-0.01) for name in fins),
                         rate)
    act = actuator_system([ActuatorModel()] * len(fins), ["fin"] * len(fins), 1 / rate)
    poles = closed_loop_poles(plant, ctrl, act)
    # the roll poles: real, between the free heading and the fast ones (the weathercock
    # pair stays where it was: pitch and yaw do not see the roll loop)
    roll = poles[(np.abs(poles.imag) < 1e-9) & (np.abs(poles) > 0.5) & (np.abs(poles) < 60)]
    ref = roll[np.argmax(roll.real)]  # the slow one (−4.6 1/s; the roll damping's −5.9)

    sys = example_case.flight_system(rigid=True, rail=False)
    sys, trim = powered_trim(sys, mach=mach, altitude=altitude, gamma=np.pi / 2)
    sys = frozen_atmosphere(sys, trim)
    sim, loop = controlled_simulator(example_case, sys,
                                     SolverOptions(rtol=1e-8, output_rate=rate, max_time=4.0),
                                     ctrl, sensors=[SensorSpec("g", "gyro@cg")],
                                     actuators=[ActuatorSpec("fin", "fins")])
    y0 = trim.y.copy()
    y0[sim.layout.omega.start] += 0.5  # a roll-rate kick [rad/s]
    sim.run(y0, 0.0, [Segment(FREE, (), t_end=3.0)])
    a = loop.record.arrays()
    keep = a["time"] > 0.05
    fit = matrix_pencil(a["time"][keep], a["reading_g_x"][keep], order=2)
    got = fit[np.argmin(np.abs(fit - ref))]
    assert abs(ref.real + 5.878) > 0.5  # the loop did move the roll mode
    assert abs(got - ref) < 0.02 * abs(ref)
    assert np.abs(a["actuator_fin_fin1_deflection"]).max() > 0
    validation("roll loop on the fins: closed-loop roll pole", "the sampled-data loop of the "
               "exported plant (fin inputs)", abs(got - ref) / abs(ref), "2 %")
