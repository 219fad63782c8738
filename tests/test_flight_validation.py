"""The 3-D flight against closed forms and conservation laws (issue "3-D flight" validation).

References, each named in its test: the ballistic parabola in vacuum under constant gravity;
the closed-form terminal-velocity fall v(t) = V_t tanh(g t/V_t), V_t = √(2mg/(ρ S C_A))
(e.g. Anderson, *Introduction to Flight*, §6.7); the two-state short-period model of a missile
(Etkin & Reid, *Dynamics of Flight*, §10.4; Zipfel, *Modeling and Simulation of Aerospace
Vehicle Dynamics*, §8.2); conservation of linear and angular momentum and of energy in a
force-free coast; the rigid limit of a very stiff structure.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from flexrocket.aero.table import AeroTable
from flexrocket.dynamics.environment import AtmosphereTable
from flexrocket.dynamics.equations import FREE
from flexrocket.dynamics.scenarios import ascent, attitude_from_axes
from flexrocket.dynamics.simulator import Segment, Simulator, SolverOptions
from flexrocket.dynamics.tables import UniformTable
from flexrocket.dynamics.wind import WindModel
from flexrocket.flexbody.motion import invariants
from flexrocket.vecmath import quat_to_matrix
from flexrocket.vehicle import with_drag


def constant_air(density: float, speed_of_sound: float = 340.0, g: float = 9.80665):
    """An atmosphere of constant ρ and a, and a constant gravity (an Earth radius of 1e30 m)."""
    ln_rho = np.log(density) if density > 0 else -800.0  # exp(−800) = 0: vacuum
    vals = np.array([[ln_rho, speed_of_sound], [ln_rho, speed_of_sound]])
    return AtmosphereTable(UniformTable(-1e5, 1e6, vals, np.zeros_like(vals)), g0=g, r0=1e30)


def free_system(case, *, rigid: bool, density: float, g: float, drag: float | None):
    sys = case.flight_system(rigid=rigid, rail=False, wind=WindModel())
    fv = sys.vehicle
    if drag is not None:
        v = case.vehicle
        table = AeroTable("drag", np.array([0.0, 5.0]), {"ca": np.array([drag, drag])},
                          v.reference_area, v.reference_diameter, source="constant")
        fv = with_drag(fv, table)
    return replace(sys, vehicle=fv, vehicle_on=None, thrust=None,
                   atmosphere=constant_air(density, g=g),
                   mass=replace(sys.mass, propellant=None))


def fly_free(sys, y0, t_end, **opts):
    sim = Simulator(sys, SolverOptions(**{"output_rate": 100.0, **opts}))
    return sim, sim.run(y0, 0.0, [Segment(FREE, (), t_end=t_end)])


@pytest.mark.parametrize("rigid", [False, True])
def test_ballistic_path_in_vacuum(example_case, rigid, validation):
    """No air, constant g: the CG follows r₀ + v₀t − ½gt²ẑ (the elastic coordinates stay at
    rest: a uniform field does not deform a free body)."""
    sys = free_system(example_case, rigid=rigid, density=0.0, g=9.80665, drag=None)
    lay = sys.layout
    d = np.array([np.cos(np.radians(50)), 0.0, np.sin(np.radians(50))])
    Q0 = attitude_from_axes(d, np.array([0.0, 1.0, 0.0]))
    cg = sys.mass.cg(1.0, np.zeros(lay.n))
    y0 = lay.assemble(R=np.array([0, 0, 2000.0]) - quat_to_matrix(Q0) @ cg, Q=Q0,
                      v=[300.0, 0, 0])
    sim, run = fly_free(sys, y0, 20.0)
    t = run.times
    r = np.array([sim.cg_state(tt, yy)[0] for tt, yy in zip(t, run.states, strict=True)])
    ref = np.array([0, 0, 2000.0]) + np.outer(t, 300.0 * d) - 0.5 * 9.80665 * np.outer(
        t**2, [0, 0, 1])
    scale = 300.0 * t[-1]
    assert np.max(np.abs(r - ref)) < 1e-6 * scale
    validation(f"flight, ballistic path in vacuum ({'rigid' if rigid else 'flexible'})",
               "closed-form parabola", np.max(np.abs(r - ref)) / scale, "1e-6 of the range")
    if lay.n:
        assert np.abs(run.states[:, lay.q]).max() < 1e-12


def test_vertical_fall_approaches_terminal_velocity(example_case, validation):
    rho, ca, g = 1.0, 0.5, 9.80665
    sys = free_system(example_case, rigid=False, density=rho, g=g, drag=ca)
    lay = sys.layout
    m = sys.mass.full.mass
    S = example_case.vehicle.reference_area
    vt = np.sqrt(2 * m * g / (rho * S * ca))
    Q0 = attitude_from_axes([0, 0, -1.0], [0, 1.0, 0])
    y0 = lay.assemble(R=[0, 0, 50_000.0], Q=Q0)
    sim, run = fly_free(sys, y0, 150.0)
    speed = np.array([np.linalg.norm(sim.cg_state(t, y)[1]) for t, y in
                      zip(run.times, run.states, strict=True)])
    ref = vt * np.tanh(g * run.times / vt)
    assert np.max(np.abs(speed - ref)) < 1e-5 * vt
    validation("flight, vertical fall with constant drag", "V_t tanh(g t / V_t), closed form",
               np.max(np.abs(speed - ref)) / vt, "1e-5 of V_t")
    assert speed[-1] == pytest.approx(vt, rel=1e-3)  # tanh(g·150 s/V_t) = 0.9998


@pytest.mark.parametrize("rigid", [True, False])
def test_pitch_oscillation_matches_the_short_period_model(example_case, rigid):
    """Released at 3° angle of attack at 200 m/s in still air (ρ = 1, no gravity, no drag):
    the pitch oscillation's frequency and damping against the two-state model from the whole
    vehicle's C_Nα, C_mα (the static margin) and C_mq at the same dynamic pressure."""
    rho, a, V = 1.0, 340.0, 200.0
    sys = free_system(example_case, rigid=rigid, density=rho, g=0.0, drag=0.0)
    lay = sys.layout
    a0 = np.radians(3.0)
    y0 = lay.assemble(R=[0, 0, 1000.0], v=V * np.array([np.cos(a0), 0.0, np.sin(a0)]))
    sim, run = fly_free(sys, y0, 1.2, output_rate=2000.0)
    t = run.times
    v_cg = np.array([sim.cg_state(tt, yy)[1] for tt, yy in zip(t, run.states, strict=True)])
    C = np.array([quat_to_matrix(y[lay.Q]) for y in run.states])
    vb = np.einsum("kji,kj->ki", C, v_cg)
    alpha = np.arctan2(vb[:, 2], vb[:, 0])
    aero = example_case.aero_set
    body = sys.mass.full
    mach = V / a
    qbar, S, l = 0.5 * rho * V**2, aero.total.reference_area, aero.total.reference_length
    model = example_case.model()
    iyy = model.mass_properties().inertia_cg[1, 1]
    z_a = qbar * S * float(aero.total("cn_alpha", mach)) / (body.mass * V)
    cg = model.mass_properties().cg_station
    # The table's moment reference is its own; move C_mα to the CG with the normal force.
    cma = float(aero.total("cm_alpha", mach)) + float(aero.total("cn_alpha", mach)) * (
        (aero.total.moment_reference - cg) / l)
    m_a = qbar * S * l * cma / iyy
    m_q = qbar * S * l**2 * float(aero.total("cmq", mach)) / (2 * V * iyy)
    lam = np.linalg.eigvals(np.array([[-z_a, 1.0], [m_a, m_q]]))
    sigma_ref, omega_ref = lam.real.max(), np.abs(lam.imag).max()
    crossings = t[np.nonzero(np.diff(np.sign(alpha)))[0]]
    omega = np.pi / np.mean(np.diff(crossings))
    extrema = [np.abs(alpha[(t >= c0) & (t < c1)]).max()
               for c0, c1 in zip(crossings[:-1], crossings[1:], strict=True)]
    sigma = np.polyfit(0.5 * (crossings[:-1] + crossings[1:]), np.log(extrema), 1)[0]
    assert omega == pytest.approx(omega_ref, rel=0.05)
    assert sigma == pytest.approx(sigma_ref, rel=0.05)


def test_force_free_coast_conserves_momentum_and_energy(example_case):
    """A tumbling body with its elastic shapes excited, no air, no gravity, no thrust: p, h
    (about the inertial origin) and the total energy stay constant (modal damping set to zero)."""
    sys = free_system(example_case, rigid=False, density=0.0, g=0.0, drag=None)
    body = replace(sys.mass.full, Dq=np.zeros_like(sys.mass.full.Dq))
    sys = replace(sys, mass=replace(sys.mass, full=body))
    lay = sys.layout
    rng = np.random.default_rng(2)
    y0 = lay.assemble(R=[0, 0, 1000.0], Q=[1, 0.2, -0.1, 0.3], v=[20.0, 3.0, -2.0],
                      omega=[0.6, 0.4, -0.3], q=rng.normal(size=lay.n) * 3e-3,
                      qdot=rng.normal(size=lay.n) * 0.5)
    sim, run = fly_free(sys, y0, 2.0, rtol=1e-10)
    inv0 = invariants(body, run.states[0, :-1])
    for y in run.states[:: max(1, run.states.shape[0] // 20)]:
        inv = invariants(body, y[:-1])
        assert np.allclose(inv["linear_momentum"], inv0["linear_momentum"], rtol=1e-7,
                           atol=1e-7 * np.linalg.norm(inv0["linear_momentum"]))
        assert np.allclose(inv["angular_momentum"], inv0["angular_momentum"], rtol=1e-7,
                           atol=1e-7 * np.linalg.norm(inv0["angular_momentum"]))
        assert inv["energy"] == pytest.approx(inv0["energy"], rel=1e-7)


def test_a_very_stiff_structure_flies_as_the_rigid_vehicle(example_case, example_rigid_flight):
    """K × 10⁴ (D × 10², the same damping ratios): the flexible simulator's ascent equals the
    rigid mode's to 1e-4."""
    sys = example_case.flight_system()
    body = sys.mass.full
    stiff = replace(body, Kq=1e4 * body.Kq, Dq=1e2 * body.Dq)
    sys = replace(sys, mass=replace(sys.mass, full=stiff))
    sim = Simulator(sys, example_case.solver_options())
    y0, plan = ascent(sys, sim)
    run = sim.run(y0, 0.0, plan)
    from flexrocket.results.flight import flight_result

    flex = flight_result(run, example_case.vehicle, kind="ascent", rigid=False).summary
    rigid = example_rigid_flight.summary
    for key in ("apogee_m", "max_speed_mps", "rail_exit_speed_mps", "apogee_time_s"):
        assert flex[key] == pytest.approx(rigid[key], rel=1e-4), key


def test_default_settings_against_a_tight_reference(example_case, example_flight):
    """The default integrator against the same equations at rtol 1e-10: apogee within 1e-4,
    the fin-tip deflection within 1 % of its peak over the whole ascent."""
    tight = example_case.fly(options=example_case.solver_options(rtol=1e-10))
    a, b = example_flight.summary, tight.summary
    assert a["apogee_m"] == pytest.approx(b["apogee_m"], rel=1e-4)
    assert a["apogee_time_s"] == pytest.approx(b["apogee_time_s"], rel=1e-4)
    ta = example_flight.dataset["time"].values
    tb = tight.dataset["time"].values
    fa = example_flight.dataset["fin_tip_deflection_m"].values
    fb = tight.dataset["fin_tip_deflection_m"].values
    common = np.intersect1d(np.round(ta, 9), np.round(tb, 9))
    ia = np.searchsorted(np.round(ta, 9), common)
    ib = np.searchsorted(np.round(tb, 9), common)
    peak = np.abs(fb).max()
    assert peak > 0
    assert np.abs(fa[ia] - fb[ib]).max() < 0.01 * peak


def test_exponential_integrator_against_dop853(example_case):
    """The first 0.8 s of the ascent (lift-off, the rail, the thrust's rise, the first
    oscillations off the rail) by the exponential integrator at its default tolerance and by
    SciPy's DOP853 at rtol 1e-10 on the same right-hand side, which has to resolve the
    343 Hz modes explicitly: the same state, the fin-tip deflection within 1 % of its peak."""
    sys = example_case.flight_system()
    res = []
    for opts in (example_case.solver_options(max_time=0.8, output_rate=500.0),
                 example_case.solver_options(max_time=0.8, output_rate=500.0, method="DOP853",
                                             rtol=1e-10)):
        sim = Simulator(sys, opts)
        y0, plan = ascent(sys, sim)
        res.append(sim.run(y0, 0.0, plan))
    a, b = res
    lay = sys.layout
    n = min(a.times.size, b.times.size)
    assert np.allclose(a.times[:n], b.times[:n], atol=1e-9)
    from flexrocket.vehicle import structural_probes

    probes = structural_probes(sys.mass.full, example_case.vehicle)
    da = a.states[:n, lay.q] @ probes.fin_tip_deflection.T
    db = b.states[:n, lay.q] @ probes.fin_tip_deflection.T
    assert np.abs(da - db).max() < 0.01 * np.abs(db).max()
    ra, rb = a.states[n - 1, lay.R], b.states[n - 1, lay.R]
    assert np.linalg.norm(ra - rb) < 1e-6 * np.linalg.norm(rb)
    assert a.events["rail_exit"] == pytest.approx(b.events["rail_exit"], rel=1e-5)


def test_force_schedule_gives_its_impulse(example_case):
    """A custom flight with a force schedule: a trapezoidal axial push at the nose node of the
    free vehicle (no air, no gravity), whose line passes through the CG, changes the CG
    velocity by exactly its impulse over the mass and turns nothing."""
    from flexrocket.dynamics.equations import LoadSchedule
    from flexrocket.dynamics.scenarios import custom

    sys = free_system(example_case, rigid=False, density=0.0, g=0.0, drag=None)
    body = sys.mass.full
    nose = int(body.node_ids[np.argmax(body.coords[:, 0])])
    push = LoadSchedule.at_node(body, nose, [0.1, 0.2, 0.5, 0.6],
                                [[0, 0, 0], [-800.0, 0, 0], [-800.0, 0, 0], [0, 0, 0]])
    sys = replace(sys, loads=(push,))
    y0, plan = custom(sys, sys.layout.assemble(R=[0, 0, 1000.0]), duration=1.0, ground=False)
    sim = Simulator(sys, SolverOptions(output_rate=100.0))
    run = sim.run(y0, 0.0, plan)
    impulse = -800.0 * (0.3 + 0.5) / 2  # the trapezoid's area [N s]
    v_end = sim.cg_state(run.times[-1], run.states[-1])[1]
    assert v_end[0] == pytest.approx(impulse / body.mass, rel=1e-9)
    assert np.abs(run.states[-1, sys.layout.omega]).max() < 1e-9
    # The kernel and the reference agree with the schedule on.
    from flexrocket.dynamics import equations as eq

    y = run.states[run.states.shape[0] // 3]
    ref = eq.rhs(sys, 0.3, y, FREE)
    assert np.allclose(sim.f(FREE)(0.3, y), ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
