"""Component aerodynamics on key nodes (paper §3.1.3).

References: the whole-vehicle Barrowman table (a rigid vehicle at angle of attack must get the
same total normal force and moment from the sum of its components as from the table, Barrowman
1967 / OpenRocket's component build-up); thin-airfoil kinematics (a fin plunging at ẇ sees an
extra incidence ẇ/V); and locality (an elastic twist of one fin changes only that fin's load).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from flexrocket.aero.estimator import estimate
from flexrocket.aero.interference import K_wing_body
from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.errors import ConfigError
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.flexbody.reduce import reduce_model
from flexrocket.vehicle import build_flight_vehicle

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
RHO, A_SOUND = 1.0, 330.0


@pytest.fixture(scope="module")
def setup():
    vehicle = load_vehicle(EXAMPLE)
    model = mesh_vehicle(vehicle)
    body = reduce_model(model, "free-free:2+fin-root-clamped:flap,torsion")
    aero = estimate(vehicle, np.linspace(0.05, 3.0, 60))
    fv = build_flight_vehicle(body, vehicle, aero.body, aero.fins)
    return vehicle, body, aero, fv


def _rigid_flight(fv, body, mach, alpha, roll=0.0):
    V = mach * A_SOUND
    # Velocity of the B origin at angle of attack α in a plane at roll angle `roll`.
    d = np.array([0.0, -np.sin(roll), np.cos(roll)])
    v = V * (np.cos(alpha) * np.array([1.0, 0, 0]) + np.sin(alpha) * d)
    z = np.zeros(body.n_q)
    return fv.generalized_aero_forces(v, np.zeros(3), z, z, np.zeros(3), RHO, A_SOUND), V, d


@pytest.mark.parametrize("mach", [0.3, 0.8, 1.5, 2.5])
@pytest.mark.parametrize("roll", [0.0, np.pi / 4, 0.3])
def test_component_sum_equals_the_whole_vehicle_table(setup, mach, roll):
    vehicle, body, aero, fv = setup
    alpha = np.deg2rad(0.2)
    (F, G, _), V, d = _rigid_flight(fv, body, mach, alpha, roll)
    qs = 0.5 * RHO * V**2 * aero.total.reference_area
    cn = float(aero.total("cn_alpha", mach)) * alpha
    # Normal force opposes the cross-flow (−d): magnitude C_Nα α q S.
    assert -(F @ d) == pytest.approx(qs * cn, rel=2e-3)
    # Axial force: C_A q S, pushing aft.
    assert -F[0] == pytest.approx(qs * float(aero.total("ca", mach)), rel=2e-3)
    # Moment about the CG (the table's moment reference): C_m = C_mα α (nose-up positive
    # turns the nose toward the flow); the component moments act about the B origin.
    x_cg = np.array([-aero.total.moment_reference, 0.0, 0.0])
    G_cg = G - np.cross(x_cg, F)
    # α grows as the nose turns away from the velocity (toward −d): about d × e_x.
    pitch_axis = np.cross(d, np.array([1.0, 0, 0]))
    cm = float(aero.total("cm_alpha", mach)) * alpha
    assert G_cg @ pitch_axis == pytest.approx(qs * aero.total.reference_length * cm, rel=3e-3)
    assert abs(G_cg[0]) < 1e-9 * abs(G_cg @ pitch_axis)  # no roll moment from symmetric fins


def _shape(body, label_start):
    return next(i for i, s in enumerate(body.shape_labels) if s.startswith(label_start))


def test_fin_twist_changes_only_that_fin(setup):
    vehicle, _, aero, _ = setup
    # Root-clamped fin shapes alone (free-free shapes before them would, once the basis is
    # mass-orthonormalized, add a little body motion to them).
    body = reduce_model(mesh_vehicle(vehicle), "fin-root-clamped:flap,torsion")
    fv = build_flight_vehicle(body, vehicle, aero.body, aero.fins)
    V = 0.8 * A_SOUND
    # Axial flight: at an angle of attack the fin's bending slope would turn its normal
    # into the cross-flow too (real, and part of ᾱ, but not what this checks).
    v = V * np.array([1.0, 0.0, 0.0])
    z = np.zeros(body.n_q)
    F0, M0, _ = fv.aero_loads(v, np.zeros(3), z, z, np.zeros(3), RHO, A_SOUND)
    q = z.copy()
    q[_shape(body, "fin-2 torsion")] = 2e-3
    F1, M1, _ = fv.aero_loads(v, np.zeros(3), q, z, np.zeros(3), RHO, A_SOUND)
    changed = np.linalg.norm(F1 - F0, axis=1) > 1e-9 * np.linalg.norm(F0, axis=1).max()
    assert fv.component_names[int(np.argmax(changed))] == "fin-2"
    assert changed.sum() == 1
    # The twist θ turns the panel: its normal force changes by q S C_Nα r θ_key (the key
    # node's rotation about the span; the root does not move, so all of it is the fin's own
    # deflection, which carries the slender-body deflection factors k_W(B) + k_B(W) instead of
    # K_W(B) + K_B(W): r = their ratio, NACA TR-1307).
    k = fv.component_names.index("fin-2")
    theta = body.node_displacements(q, [fv.key_nodes[k]])[0, 3:]
    e_s = np.array([0.0, 0.0, 1.0])  # fin 2 at 90°: span along +z
    qs = 0.5 * RHO * V**2 * aero.total.reference_area
    cna = float(aero.fins[0]("cn_alpha", 0.8))
    fin = vehicle.fins[0]
    tau = vehicle.fin_root_radius(0) / (vehicle.fin_root_radius(0) + fin.span)
    r = float(K_wing_body(tau)) / (1 + tau)  # subsonic: the table's K is Barrowman's 1 + τ
    assert float(aero.fins[0]("deflection_ratio", 0.8)) == pytest.approx(r, rel=1e-12)
    n = np.array([0.0, -1.0, 0.0])  # fin 2's normal
    assert abs((F1[k] - F0[k]) @ n) == pytest.approx(qs * cna * r * abs(theta @ e_s), rel=1e-2)
    # Without root nodes every fin motion carries the angle-of-attack factors.
    fv1 = build_flight_vehicle(body, vehicle, aero.body, aero.fins, root_nodes=False)
    G0, _, _ = fv1.aero_loads(v, np.zeros(3), z, z, np.zeros(3), RHO, A_SOUND)
    G1, _, _ = fv1.aero_loads(v, np.zeros(3), q, z, np.zeros(3), RHO, A_SOUND)
    assert abs((G1[k] - G0[k]) @ n) == pytest.approx(qs * cna * abs(theta @ e_s), rel=1e-2)


@pytest.mark.parametrize("roots", [False, True])
def test_fin_flapping_velocity_adds_plunge_incidence(setup, roots):
    """The flap velocity's incidence at the cp; with the fin's root node, the part the body
    section at the root gives (its motion carried rigidly to the key node) at the
    angle-of-attack factors and the fin's own at r times them."""
    vehicle, body, aero, _ = setup
    fv = build_flight_vehicle(body, vehicle, aero.body, aero.fins, root_nodes=roots)
    V = 0.5 * A_SOUND
    v = np.array([V, 0.0, 0.0])
    z = np.zeros(body.n_q)
    qd = z.copy()
    j = _shape(body, "fin-1 flap")
    qd[j] = 0.2
    F0, _, _ = fv.aero_loads(v, np.zeros(3), z, z, np.zeros(3), RHO, A_SOUND)
    F1, _, _ = fv.aero_loads(v, np.zeros(3), z, qd, np.zeros(3), RHO, A_SOUND)
    k = fv.component_names.index("fin-1")
    u = body.node_displacements(qd, [fv.key_nodes[k]])[0]
    if roots:
        root = fv.root_nodes[k]
        u_r = body.node_displacements(qd, [root])[0]
        d = body.coords[body.node_index([fv.key_nodes[k]])[0]] - body.coords[
            body.node_index([root])[0]]
        u_rk = np.concatenate([u_r[:3] + np.cross(u_r[3:], d), u_r[3:]])
        r = float(aero.fins[0]("deflection_ratio", 0.5))
        assert 0.5 < r < 1.0
        u = u_rk + r * (u - u_rk)
    # The flow is taken at the panel's cp: the key node's velocity plus its rotation rate
    # times the arm to the cp (the first-order field around the key node).
    g = fv.components.resampled
    cp = float(aero.fins[0]("cp", 0.5))
    arm = (-cp - g["key"][k, 0]) * g["axis"][k] + g["cp_off"][k]
    w_dot = (u[:3] + np.cross(u[3:], arm)) @ np.array([0, 0, 1.0])
    qs = 0.5 * RHO * V**2 * aero.total.reference_area
    cna = float(aero.fins[0]("cn_alpha", 0.5))
    # Moving along +n the panel meets air coming from +n: force along −n, ᾱ = −ẇ/V.
    assert (F1[k] - F0[k])[2] == pytest.approx(-qs * cna * w_dot / V, rel=1e-3)


def test_batch_equals_single_evaluations(setup):
    vehicle, body, aero, fv = setup
    rng = np.random.default_rng(4)
    n = 50
    v = np.column_stack([rng.uniform(50, 600, n), rng.normal(0, 5, n), rng.normal(0, 5, n)])
    w = rng.normal(0, 0.5, (n, 3))
    q = rng.normal(0, 1e-3, (n, body.n_q))
    qd = rng.normal(0, 1e-2, (n, body.n_q))
    wind = rng.normal(0, 3, (n, 3))
    rho = rng.uniform(0.3, 1.2, n)
    F, G, f = fv.generalized_aero_forces(v, w, q, qd, wind, rho, A_SOUND)
    for i in (0, 17, 49):
        Fi, Gi, fi = fv.generalized_aero_forces(v[i], w[i], q[i], qd[i], wind[i], rho[i],
                                                A_SOUND)
        assert np.allclose(F[i], Fi, rtol=1e-13) and np.allclose(G[i], Gi, rtol=1e-13)
        assert np.allclose(f[i], fi, rtol=1e-12, atol=1e-12 * np.abs(f).max())


def test_loads_without_omega_are_those_of_no_rotation(setup):
    # omega=None means no rotation: the loads equal those at ω = 0 exactly (no ω × arm
    # incidence, and the residual pitch damping C_mq,rest·ω is 0), also for a body with
    # residual cmq, which used to index np.asarray(None)
    _, _, _, fv = setup
    cs = fv.components
    assert cs.resampled["has_rest"]  # the example's body has residual cmq: the branch runs
    n = len(cs.components)
    v = np.tile([-300.0, 2.0, 10.0], (2, n, 1))
    F0, M0 = cs.loads(v, np.zeros((2, n, 3)), RHO, A_SOUND)
    F, M = cs.loads(v, None, RHO, A_SOUND)
    np.testing.assert_allclose(F, F0, rtol=0, atol=1e-12 * np.abs(F0).max())
    np.testing.assert_allclose(M, M0, rtol=0, atol=1e-12 * np.abs(M0).max())


def test_one_interpolant_per_table_gives_each_coefficient(setup):
    # `AeroTable.sample` (one PCHIP over all Mach-only coefficients) against a separate
    # scipy PCHIP per coefficient: PCHIP acts on each column alone.
    from scipy.interpolate import PchipInterpolator

    _, _, aero, _ = setup
    mach = np.linspace(0.05, 3.0, 333)
    for table in (aero.body, *aero.fins):
        names = [k for k, v in table.coefficients.items() if v.ndim == 1]
        got = table.sample(names, mach)
        for k, name in enumerate(names):
            ref = PchipInterpolator(table.mach, table.coefficients[name])(mach)
            np.testing.assert_allclose(got[k], ref, rtol=1e-14, atol=1e-14)
            np.testing.assert_array_equal(table(name, mach), got[k])
    with pytest.raises(KeyError, match="no coefficient 'nope'"):
        aero.body.sample(["ca", "nope"], mach)


@pytest.mark.parametrize("mach", [0.43, 1.0, 2.97])
def test_a_mach_window_gives_the_same_loads_inside_it(setup, mach):
    # The resampled grid of a window is the whole grid's own nodes: the loads at a Mach
    # inside it equal the whole set's (to rounding), and outside it the range error names it.
    from flexrocket.aero.table import OutOfRangeError

    vehicle, body, aero, fv = setup
    win = build_flight_vehicle(body, vehicle, aero.body, aero.fins,
                               mach_window=(mach - 0.02, mach + 0.02))
    assert win.components.resampled["n"] < fv.components.resampled["n"] / 20
    for m in (mach - 0.015, mach, mach + 0.0123):
        (F0, G0, f0), _, _ = _rigid_flight(fv, body, m, 0.05, 0.3)
        (F1, G1, f1), _, _ = _rigid_flight(win, body, m, 0.05, 0.3)
        np.testing.assert_allclose(F1, F0, rtol=1e-13, atol=1e-12 * np.abs(F0).max())
        np.testing.assert_allclose(G1, G0, rtol=1e-13, atol=1e-12 * np.abs(G0).max())
        np.testing.assert_allclose(f1, f0, rtol=1e-12, atol=1e-12 * np.abs(f0).max())
    with pytest.raises(OutOfRangeError):
        _rigid_flight(win, body, mach + 0.05, 0.05)
    with pytest.raises(ConfigError, match="Mach window"):
        build_flight_vehicle(body, vehicle, aero.body, aero.fins, mach_window=(5.0, 6.0))


def test_gravity_is_exact_for_the_consistent_mass(setup):
    vehicle, body, aero, fv = setup
    g = np.array([0.0, -9.8, 1.0])
    F, G, f = fv.gravity_forces(np.zeros(body.n_q), g)
    assert np.allclose(F, body.mass * g)
    assert np.allclose(G, np.cross(body.c, g))
    assert np.allclose(f, body.P.T @ g)


# ---------------------------------------------------------------------------------------------
# Nonlinear body: C_N(M, α), C_m(M, α) from the table
# ---------------------------------------------------------------------------------------------
ALPHAS = np.radians(np.linspace(0.0, 60.0, 61))


@pytest.fixture(scope="module")
def nonlinear(setup):
    vehicle, body, _, _ = setup
    aero = estimate(vehicle, np.linspace(0.05, 3.0, 60), alpha=ALPHAS)
    fv = build_flight_vehicle(body, vehicle, aero.body, aero.fins)
    return vehicle, body, aero, fv


def _exact_total(aero, mach, alpha):
    """The estimator's whole-vehicle C_N, C_m at (mach, α) in closed form: body
    C_Nα sin α + K sin α |sin α| at cp and x_plan (K, x_plan recovered from the table's exact
    60° node), fins C_Nα,set α at their cp."""
    b, t = aero.body, aero.total
    l_ref, xm = b.reference_length, b.moment_reference
    cna, cp = float(b("cn_alpha", mach)), float(b("cp", mach))
    s60 = np.sin(ALPHAS[-1])
    k = (float(b("cn", mach, ALPHAS[-1])) - cna * s60) / s60**2
    x_plan = xm + (-float(b("cm", mach, ALPHAS[-1])) * l_ref - cna * s60 * (cp - xm)) / (
        k * s60**2)
    s = np.sin(alpha)
    cn_f = float(t("cn_alpha", mach)) - cna  # fins: total less body, linear
    cm_f = float(t("cm_alpha", mach)) - (-cna * (cp - xm) / l_ref)
    cn = cna * s + k * s * abs(s) + cn_f * alpha
    cm = -(cna * s * (cp - xm) + k * s * abs(s) * (x_plan - xm)) / l_ref + cm_f * alpha
    return cn, cm


@pytest.mark.parametrize("mach", [0.3, 1.5])
@pytest.mark.parametrize("alpha_deg", [0.13, 7.3, 24.6, 51.9])
def test_nonlinear_component_sum_equals_the_whole_vehicle_closed_form(nonlinear, mach,
                                                                      alpha_deg):
    """A rigid vehicle at a large angle of attack: the body's C_N(M, α) at the cp its
    C_m(M, α) gives, plus the fins' linear lift, is the estimator's whole-vehicle C_N and C_m
    (Barrowman potential + Galejs body lift, fins linear) in closed form — between the
    table's 1° nodes and the resampled grid's nodes (a scan of 0.01–60° at Mach 0.3, 1.5, 2.7
    gave ≤ 4.4e-4 relative, ≤ 1e-4 at these points). The table's own 2-D PCHIP of C_N is 4e-3
    off at 0.13°; PCHIP of the secant C_N/α, which the components use, is not."""
    vehicle, body, aero, fv = nonlinear
    alpha = np.radians(alpha_deg)
    (F, G, _), V, d = _rigid_flight(fv, body, mach, alpha)
    qs = 0.5 * RHO * V**2 * aero.total.reference_area
    cn, cm = _exact_total(aero, mach, alpha)
    # The fins see arcsin(sin α) = α; normal force = everything across the axis.
    assert -(F @ d) == pytest.approx(qs * cn, rel=1e-4)
    x_cg = np.array([-aero.total.moment_reference, 0.0, 0.0])
    G_cg = G - np.cross(x_cg, F)
    pitch_axis = np.cross(d, np.array([1.0, 0, 0]))
    assert G_cg @ pitch_axis == pytest.approx(qs * aero.total.reference_length * cm, rel=1e-4)
    # and the whole-vehicle table agrees at its nodes
    if alpha_deg > 1:
        assert float(aero.total("cn", mach, alpha)) == pytest.approx(cn, rel=1e-3)


def test_nonlinear_body_is_the_linear_body_at_small_angles(setup, nonlinear):
    """At α → 0 the secant slope is the table's C_Nα: both models agree to O(α²)."""
    _, body, _, fv_lin = setup
    _, _, _, fv_nl = nonlinear
    for alpha in np.radians([1e-3, 0.05]):
        (F1, G1, _), _, _ = _rigid_flight(fv_lin, body, 0.8, alpha)
        (F2, G2, _), _, _ = _rigid_flight(fv_nl, body, 0.8, alpha)
        np.testing.assert_allclose(F2, F1, rtol=2e-3 * max(alpha / np.radians(0.05), 1e-3))
        np.testing.assert_allclose(G2, G1, rtol=2e-3)


def test_nonlinear_body_alpha_beyond_the_table(setup):
    """α past the table's last angle: an error naming the component, or — with
    out_of_range="clamp" — a warning and the last angle's secant slope and cp."""
    vehicle, body, _, _ = setup
    aero = estimate(vehicle, np.linspace(0.05, 3.0, 60), alpha=np.radians([0.0, 10.0, 20.0]))
    fv = build_flight_vehicle(body, vehicle, aero.body, aero.fins)
    from flexrocket.aero.table import OutOfRangeError

    with pytest.raises(OutOfRangeError, match=r"'body': angle of attack 30° beyond .* 20°"):
        _rigid_flight(fv, body, 0.5, np.radians(30.0))
    clamp = dataclasses.replace(aero.body, out_of_range="clamp")
    fv_c = build_flight_vehicle(body, vehicle, clamp, aero.fins)
    with pytest.warns(UserWarning, match="beyond its table's last"):
        Fk, _, _ = fv_c.aero_loads(*_state_at(body, 0.5, np.radians(30.0)))
    qs = 0.5 * RHO * (0.5 * A_SOUND) ** 2 * aero.body.reference_area
    secant = float(aero.body("cn", 0.5, np.radians(20.0))) / np.radians(20.0)
    assert -Fk[0, 2] == pytest.approx(qs * secant * np.radians(30.0), rel=1e-4)


def test_nonlinear_body_table_must_start_at_zero(setup):
    vehicle, body, _, _ = setup
    aero = estimate(vehicle, np.linspace(0.05, 3.0, 60), alpha=np.radians([2.0, 10.0, 20.0]))
    with pytest.raises(ConfigError, match="needs α from 0"):
        build_flight_vehicle(body, vehicle, aero.body, aero.fins)


def _state_at(body, mach, alpha):
    V = mach * A_SOUND
    z = np.zeros(body.n_q)
    return (V * np.array([np.cos(alpha), 0.0, np.sin(alpha)]), np.zeros(3), z, z, np.zeros(3),
            RHO, A_SOUND)
