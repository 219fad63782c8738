"""The flight's equations: the compiled kernel against the numpy reference, the structured
Jacobian against differences of the full loads, the compiled ETD step against the numpy one,
and the variable-mass body against a reduction of the vehicle with less propellant.

The reference (`dynamics.equations`) is built from the library objects that earlier tests
check against outside references (FlexibleBody against Exudyn, the component aerodynamics
against Barrowman/DATCOM); here the compiled path must reproduce it to round-off.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from flexrocket.dynamics import equations as eq
from flexrocket.dynamics.etd import LinearPart, etd4_step
from flexrocket.dynamics.integrate import Stats, elastic_jacobian
from flexrocket.dynamics.simulator import Simulator, SolverOptions
from flexrocket.dynamics.wind import DrydenTurbulence, Gust, WindModel, WindProfile
from flexrocket.jit import HAVE_NUMBA

pytestmark = pytest.mark.skipif(not HAVE_NUMBA, reason="the compiled kernel needs numba "
                                "(the 'fast' extra), which the test extra installs")


@pytest.fixture(scope="module")
def windy(example_case):
    wind = WindModel(WindProfile("power-law", speed=8.0, direction=np.radians(250.0)),
                     (Gust(10.0, 50.0, 1.0, (1.0, 0.5, 0.0)),),
                     DrydenTurbulence((1.0, 1.5, 2.0), seed=3, max_path=20_000.0))
    return example_case.flight_system(wind=wind)


def _states(sys, count=5, seed=0):
    lay = sys.layout
    rng = np.random.default_rng(seed)
    for k in range(count):
        yield 0.4 * k + 0.1, lay.assemble(
            R=[30.0, -20.0, 800.0 + 100 * k], Q=rng.normal(size=4),
            v=rng.normal(size=3) * 30 + [250.0, 0, 0], omega=rng.normal(size=3) * 0.5,
            q=rng.normal(size=lay.n) * 1e-3, qdot=rng.normal(size=lay.n) * 0.3,
            s=1500.0 + 10 * k)


def test_compiled_rhs_equals_the_reference(windy):
    sim = Simulator(windy, SolverOptions(compiled=True))
    sim.gusts[0, 2] = 1480.0  # the gust met at an air path of 1480 m
    worst = 0.0
    for t, y in _states(windy):
        for phase in (eq.FREE, eq.RAIL, eq.HOLD):
            ref = eq.rhs(windy, t, y, phase, sim.gusts[:, 2])
            out = sim.f(phase)(t, y)
            worst = max(worst, np.abs(out - ref).max() / np.abs(ref).max())
    assert worst < 1e-12


def test_cg_state_kernel_equals_the_reference(windy):
    ref = Simulator(windy, SolverOptions(compiled=False))
    sim = Simulator(windy, SolverOptions(compiled=True))
    for t, y in _states(windy, 3):
        for a, b in zip(sim.cg_state(t, y), ref.cg_state(t, y), strict=True):
            assert np.allclose(a, b, rtol=1e-12, atol=1e-12)


def test_structured_jacobian_is_the_jacobian(windy):
    """∂ẏ/∂(q, q̇) from the differenced loads and the analytic inertia terms against forward
    differences of the whole right-hand side. It leaves out the inertia terms small with q̇
    (zero here, at q̇ = 0); the linear part of the integrator needs only to be close to the
    Jacobian (N = f − L y takes the rest exactly), but the closer, the slower N."""
    sim = Simulator(windy, SolverOptions(compiled=True))
    lay = windy.layout
    for t, y in _states(windy, 3, seed=4):
        y = y.copy()
        y[lay.qdot] = 0.0
        for phase in (eq.FREE, eq.RAIL):
            stepper = sim.stepper(phase, Stats())
            lin, _ = stepper.linearize(t, y)
            f = sim.f(phase)
            A, C = elastic_jacobian(f, t, y, f(t, y), lay.elastic, sim.elastic_scale)
            scale = np.abs(A).max()
            # the terms it leaves out measure 6e-8 to 1.3e-6 of the scale over these states
            # (the same for forward-difference steps 1 to 0.01 × the default: not the
            # differences' error); how much depends on the mix of the two degenerate bending
            # planes in the solver's shapes
            assert np.abs(lin.A - A).max() < 3e-6 * scale
            assert np.abs(lin.C - C).max() < 1e-4 * max(np.abs(C).max(), 1.0)


def test_compiled_step_equals_the_numpy_step(windy):
    sim = Simulator(windy, SolverOptions(compiled=True))
    lay = windy.layout
    for t, y in _states(windy, 2, seed=5):
        stepper = sim.stepper(eq.FREE, Stats())
        lin, f0 = stepper.linearize(t, y)
        ref_lin = LinearPart.from_blocks(lin.A, lin.C, lay.elastic)
        f = sim.f(eq.FREE)
        for h in (1e-3, 0.02):
            y1, err, dense = stepper.step(t, y, h, f0, lin)
            y1r, _, errr, denser = etd4_step(f, t, y, h, f0, ref_lin)
            scale = np.maximum(np.abs(y1r), 1e-6)
            assert np.max(np.abs(y1 - y1r) / scale) < 1e-9
            assert np.allclose(err, errr, rtol=1e-6, atol=1e-14)
            ts = np.array([t + 0.3 * h, t + 0.77 * h])
            from flexrocket.dynamics.etd import dense_output

            assert np.allclose(stepper.dense(lin, dense, ts),
                               dense_output(ref_lin, denser, ts, y.size), rtol=1e-9, atol=1e-13)
            from flexrocket.dynamics.etd import dense_rates

            ys, rs = stepper.dense_rates(lin, dense, ts)
            ysr, rsr = dense_rates(ref_lin, denser, ts, y.size)
            assert np.allclose(ys, ysr, rtol=1e-9, atol=1e-13)
            assert np.allclose(rs, rsr, rtol=1e-8, atol=1e-10 * np.abs(rsr).max())


def test_the_dense_output_rates_are_the_right_hand_side_to_the_steps_order(windy):
    """ẏ = L y + N(θ) of the dense output against f(t, y) at the dense state inside a step:
    they differ by the step quadratic's interpolation error of N, O(h³) (N smooth; the
    structural loads read these rates, `loads.flight`)."""
    from flexrocket.dynamics.etd import dense_rates

    sim = Simulator(windy, SolverOptions(compiled=False))
    lay = windy.layout
    f = sim.f(eq.FREE)
    t, y = next(iter(_states(windy, 1, seed=6)))
    stepper = sim.stepper(eq.FREE, Stats())
    lin, f0 = stepper.linearize(t, y)
    errors = []
    for h in (2e-3, 1e-3, 5e-4):
        _y1, _err, dense = stepper.step(t, y, h, f0, lin)
        ts = t + np.array([0.3, 0.77]) * h
        ys, rs = dense_rates(lin, dense, ts, y.size)
        exact = np.stack([f(tt, yy) for tt, yy in zip(ts, ys, strict=True)])
        rows = np.r_[lay.v, lay.omega, lay.qdot]
        errors.append(np.abs(rs[:, rows] - exact[:, rows]).max() /
                      np.abs(exact[:, rows]).max())
    # these states move their shapes fast (q̇ 0.3): N follows the elastic motion, which the
    # quadratic resolves below a few milliseconds (0.09 % at 2 ms, 2e-5 at 0.5 ms)
    assert errors[-1] < 5e-5
    assert errors[0] / errors[1] > 4.5 and errors[1] / errors[2] > 4.5  # h³: 8


def test_propellant_split_is_exact(example_case):
    """body(f) = body(1) − (1 − f)·propellant equals the reduction of the vehicle with the
    fraction f of its propellant, on the same shapes (every inertia term is linear in M)."""
    from flexrocket.dynamics.massmodel import MASS_FIELDS, VariableMassBody
    from flexrocket.fem.masses import point_mass_matrix, with_added_mass
    from flexrocket.flexbody.reduce import body_from_shapes, shape_matrix

    body = example_case.body()
    model = example_case.model()
    vm = VariableMassBody(body, example_case.propellant_terms(body))
    pm = next(p for p in example_case.vehicle.point_masses if p.name == "propellant")
    f = 0.37
    Mp = point_mass_matrix(model, [-pm.station, 0, 0], pm.mass, pm.inertia,
                           nodes=model.groups["body"])
    less = with_added_mass(model, -(1 - f) * Mp, "less propellant")
    ref = body_from_shapes(less, shape_matrix(body, model), body.shape_labels,
                           full_modes=None)
    got = vm.at(f)
    assert got.mass == pytest.approx(ref.mass, rel=1e-13)
    assert vm.mass(f) == pytest.approx(ref.mass, rel=1e-13)
    for k in MASS_FIELDS:
        a, b = getattr(got, k), getattr(ref, k)
        assert np.allclose(a, b, rtol=1e-10, atol=1e-10 * np.abs(b).max()), k
    assert np.allclose(vm.cg(f, np.zeros(body.n_q)), ref.c / ref.mass, rtol=1e-12)


def test_numpy_path_flies_like_the_compiled_path(example_case):
    """The same short flight (rail and the first second of the burn) by both paths."""
    sys = example_case.flight_system()
    from flexrocket.dynamics.scenarios import ascent

    runs = []
    for compiled in (True, False):
        sim = Simulator(sys, SolverOptions(compiled=compiled, max_time=0.6, output_rate=50.0))
        y0, plan = ascent(sys, sim)
        runs.append(sim.run(y0, 0.0, plan))
    a, b = runs
    lay = sys.layout
    # Different linear parts, hence different steps: equal to the integrator's tolerance.
    assert a.events["rail_exit"] == pytest.approx(b.events["rail_exit"], rel=1e-7)
    ya, yb = a.states[-1], b.states[-1]
    for part, tol in ((lay.R, 1e-4), (lay.v, 1e-4), (lay.omega, 1e-5)):  # 10 × their atol
        assert np.allclose(ya[part], yb[part], rtol=1e-6, atol=tol)
    q_scale = np.abs(a.states[:, lay.q]).max()
    assert np.abs(ya[lay.q] - yb[lay.q]).max() < 1e-3 * q_scale


def test_gravity_uses_the_current_mass(example_case):
    sys = example_case.flight_system()
    lay = sys.layout
    y = lay.assemble(R=[0, 0, 500.0], v=[100.0, 0, 0])
    t = 2.0
    F, G, f, info = eq.generalized_loads(replace(sys, vehicle_on=None), t, y)
    body = info["body"]
    assert body.mass == pytest.approx(sys.mass.mass(sys.propellant_fraction(t)))
    assert body.mass < sys.mass.full.mass - 5.0


def test_solver_options_docstring_gives_the_absolute_tolerances_used(example_case):
    # SolverOptions' docstring: atol = rtol × 1000 m (position), × 1 (quaternion), × 10 m/s
    # (velocity), × 0.1 rad/s (rates), × 1000 m (air path s); at rtol = 1e-6 by hand:
    # 1e-3 m, 1e-6, 1e-5 m/s, 1e-7 rad/s, 1e-3 m. The simulator must use these figures.
    sys = example_case.flight_system(rigid=True)
    sim = Simulator(sys, SolverOptions(rtol=1e-6, compiled=False))
    lay = sys.layout
    for part, value in ((lay.R, 1e-3), (lay.Q, 1e-6), (lay.v, 1e-5), (lay.omega, 1e-7),
                        (lay.s, 1e-3)):
        np.testing.assert_allclose(sim.atol[part], value, rtol=1e-12)
    doc = " ".join(SolverOptions.__doc__.split())
    for figure in ("(1000 m) for the position", "× 1 for the quaternion",
                   "(10 m/s) for the velocity", "(0.1 rad/s) for the rates",
                   "(1000 m) for the air path s"):
        assert figure in doc
