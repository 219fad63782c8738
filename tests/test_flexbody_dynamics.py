"""Free-flying flexible body: conservation laws, the rigid limit and energy dissipation.

References: Newton–Euler conservation of linear and angular momentum and of energy for a free
body (ζ = 0); Euler's equations of a rigid body, whose spin about the intermediate axis is
unstable with growth rate λ = ω₂√((I₂−I₁)(I₃−I₂)/(I₁I₃)) (e.g. Landau & Lifshitz, Mechanics
§37; Ashbaugh, Chicone & Cushman 1991); the Explorer 1 result (Bracewell & Garriott 1958,
Nature 182) that energy dissipation turns a spin about the minor axis into one about the major
axis with the angular momentum kept.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.integrate import solve_ivp

from flexrocket.casefile.vehicle import load_vehicle, vehicle_from_dict
from flexrocket.errors import ConfigError
from flexrocket.fem.assembly import assemble, rotate_element_matrices
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.fem.model import FEModel
from flexrocket.fem.shell import local_frame, shell_matrices
from flexrocket.flexbody.motion import initial_state, invariants, make_rhs
from flexrocket.flexbody.reduce import reduce_model
from flexrocket.vecmath import quat_to_matrix

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"


def soft_vehicle(scale_body: float, scale_fins: float):
    """The example vehicle with its Young's moduli scaled (lower frequencies, so that the
    time histories integrate quickly; the physics tested does not depend on the scale)."""
    v = load_vehicle(EXAMPLE)

    def soft(mat, s):
        return dataclasses.replace(mat, E=mat.E * s)

    nose = dataclasses.replace(v.nose, material=soft(v.nose.material, scale_body))
    body = tuple(dataclasses.replace(b, material=soft(b.material, scale_body)) for b in v.body)
    fins = tuple(dataclasses.replace(f, material=soft(f.material, scale_fins)) for f in v.fins)
    mesh = dataclasses.replace(v.mesh, body_element_length=0.06, fin_chordwise=6, fin_spanwise=4)
    return dataclasses.replace(v, nose=nose, body=body, fins=fins, mesh=mesh)


def plate_model(a=1.0, b=0.6, nx=6, ny=4, t=0.01, E=5e9, nu=0.3, rho=2700.0) -> FEModel:
    """Free rectangular plate in the x–y plane, centred on the origin (flat shells)."""
    xs, ys = np.linspace(-a / 2, a / 2, nx + 1), np.linspace(-b / 2, b / 2, ny + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    coords = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    ids = np.arange(X.size).reshape(nx + 1, ny + 1)
    quads = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], -1).reshape(-1, 4)
    rot, xy = local_frame(coords[quads])
    sm = shell_matrices(xy, E, nu, rho)
    edof = (6 * quads[:, :, None] + np.arange(6)).reshape(-1, 24)
    n = 6 * coords.shape[0]
    K = assemble(n, edof, rotate_element_matrices(sm.stiffness(t), rot))
    M = assemble(n, edof, rotate_element_matrices(sm.mass(t), rot))
    node_ids = np.arange(1, coords.shape[0] + 1)
    dofs = np.column_stack([np.repeat(node_ids, 6), np.tile(np.arange(1, 7), node_ids.size)])
    return FEModel(M=sp.csr_matrix(M), K=sp.csr_matrix(K), node_ids=node_ids, coords=coords,
                   dofs=dofs, groups={"body": node_ids})


def test_force_free_motion_conserves_momentum_and_energy():
    model = mesh_vehicle(soft_vehicle(1e-3, 1e-3))
    body = reduce_model(model, "free-free:4+fin-root-clamped:flap", damping=0.0)
    rng = np.random.default_rng(1)
    y0 = initial_state(body, v=(3.0, -1.0, 0.5), omega=(6.0, 0.4, -0.3),
                       q=1e-3 * rng.standard_normal(body.n_q),
                       qdot=2e-2 * rng.standard_normal(body.n_q))
    rhs = make_rhs(body)
    sol = solve_ivp(rhs, (0.0, 10.0), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                    dense_output=False, t_eval=np.linspace(0, 10, 21))
    assert sol.success
    inv = [invariants(body, sol.y[:, k]) for k in range(sol.t.size)]
    p0, h0, e0 = inv[0]["linear_momentum"], inv[0]["angular_momentum"], inv[0]["energy"]
    for d in inv[1:]:
        assert np.linalg.norm(d["linear_momentum"] - p0) < 1e-7 * np.linalg.norm(p0)
        assert np.linalg.norm(d["angular_momentum"] - h0) < 1e-7 * np.linalg.norm(h0)
        assert abs(d["energy"] - e0) < 1e-7 * e0
    # The body did vibrate and tumble: the test is not trivially satisfied.
    q = sol.y[13:13 + body.n_q]
    assert np.ptp(q, axis=1).max() > 1e-3
    C_end = quat_to_matrix(sol.y[3:7, -1])
    assert np.linalg.norm(C_end - np.eye(3)) > 0.5


@pytest.mark.parametrize("with_loads", [False, True])
def test_the_compiled_right_hand_side_is_the_numpy_one(with_loads):
    # `flexbody.compiled.free_rhs_flat` (make_rhs's compiled path) against the numpy
    # equations (FlexibleBody.generalized_mass, quadratic_velocity, elastic_force) at random
    # tumbling, deforming states, with and without external loads: to round-off.
    pytest.importorskip("numba")
    model = mesh_vehicle(soft_vehicle(1e-3, 1e-3))
    body = reduce_model(model, "free-free:4+fin-root-clamped:flap,torsion", damping=0.02)
    n = body.n_q
    rng = np.random.default_rng(7)

    def loads(t, y):
        return np.array([1.0, -2.0, 3.0]) * t, np.array([0.2, 0.1, -0.3]), np.linspace(-1, 1, n)

    ld = loads if with_loads else None
    f_np, f_c = make_rhs(body, ld, compiled=False), make_rhs(body, ld, compiled=True)
    for k in range(6):
        y = initial_state(body, R=rng.normal(size=3), Q=rng.normal(size=4),
                          v=50 * rng.normal(size=3), omega=5 * rng.normal(size=3),
                          q=1e-3 * rng.normal(size=n), qdot=0.1 * rng.normal(size=n))
        a, b = f_np(0.1 * k, y), f_c(0.1 * k, y)
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.abs(a).max())
    with pytest.raises(ConfigError, match="compiled"):
        make_rhs(body, geometric=True, compiled=True)


def test_intermediate_axis_spin_is_unstable_at_eulers_rate():
    model = plate_model()
    body = reduce_model(model, "free-free:2", damping=0.0)
    J = body.J0  # about the plate centre = the CG
    I1, I2, I3 = J[0, 0], J[1, 1], J[2, 2]
    assert I1 < I2 < I3
    w2 = 2.0  # rad/s about y, the intermediate axis; first elastic mode ≈ 30× faster
    assert 2 * np.pi * body.frequencies_reduced_hz[0] > 25 * w2
    lam = w2 * np.sqrt((I2 - I1) * (I3 - I2) / (I1 * I3))
    y0 = initial_state(body, omega=(1e-7, w2, 1e-7))
    t = np.linspace(0, 8.0, 161)
    sol = solve_ivp(make_rhs(body), (0, t[-1]), y0, method="DOP853", rtol=1e-11, atol=1e-14,
                    t_eval=t)
    assert sol.success
    perturb = np.hypot(sol.y[10], sol.y[12])
    fit = (t > 3.0) & (perturb < 1e-2 * w2)  # linear phase
    rate = np.polyfit(t[fit], np.log(perturb[fit]), 1)[0]
    assert rate == pytest.approx(lam, rel=0.02)


def prolate_vehicle(fin_modulus: str):
    """A prolate body (spin axis = minor axis of inertia) with four soft, damped fins: an
    Explorer-1-like satellite with flexible appendages."""
    mat = {"E": "1 GPa", "nu": 0.3, "rho": "2700 kg/m^3"}
    return vehicle_from_dict({
        "vehicle": {"name": "explorer"},
        "nose": {"shape": "conical", "length": "0.2 m", "wall_thickness": "3 mm",
                 "material": mat},
        "body": [{"name": "tube", "length": "0.8 m", "outer_diameter": "0.2 m",
                  "wall_thickness": "3 mm", "material": mat}],
        "fins": {"count": 4, "root_chord": "0.1 m", "tip_chord": "0.1 m", "span": "0.35 m",
                 "sweep": "0 m", "thickness": "3 mm", "position": "0.3 m",
                 "roll_offset": "0 deg",
                 "material": {"E": fin_modulus, "nu": 0.3, "rho": "2700 kg/m^3"}},
        "mesh": {"body_element_length": "8 cm", "fin_chordwise": 2, "fin_spanwise": 5},
    })


def _nutation_run(zeta: float, t_end: float):
    # Fin flapping tuned near the nutation frequency seen in the spinning body, so that the
    # dissipation acts within a short simulation: √(ω_f² − ω_x²) ≈ λ = ω_x (I_t − I_x)/I_t.
    model = mesh_vehicle(prolate_vehicle("0.054 GPa"))
    body = reduce_model(model, "fin-root-clamped:flap", damping=zeta)
    inertia = np.diag(model.mass_properties().inertia_cg)
    w0, tilt = 3.0, np.deg2rad(20.0)
    y0 = initial_state(body, omega=(w0, w0 * np.tan(tilt) * inertia[0] / inertia[1], 0.0))
    y0[7:10] = -np.cross(y0[10:13], body.c / body.mass)  # zero linear momentum
    t = np.linspace(0.0, t_end, 13)
    sol = solve_ivp(make_rhs(body), (0.0, t_end), y0, method="LSODA", rtol=1e-8, atol=1e-10,
                    t_eval=t)
    assert sol.success
    inv = [invariants(body, sol.y[:, k]) for k in range(t.size)]
    # Nutation angle: between the angular momentum and the body axis (about the CG; the
    # linear momentum is zero, so h is the same about every point).
    nut = []
    for k in range(t.size):
        C = quat_to_matrix(sol.y[3:7, k])
        h_b = C.T @ inv[k]["angular_momentum"]
        nut.append(np.degrees(np.arccos(abs(h_b[0]) / np.linalg.norm(h_b))))
    return body, inertia, inv, np.array(nut)


def test_damped_spin_about_the_minor_axis_drifts_to_the_major_axis():
    body, inertia, inv, nut = _nutation_run(0.1, 600.0)
    h = [np.linalg.norm(d["angular_momentum"]) for d in inv]
    e = np.array([d["energy"] for d in inv])
    assert np.ptp(h) < 1e-5 * h[0]  # angular momentum kept
    assert np.all(np.diff(e) < 0)  # energy only decreases
    assert np.all(np.diff(nut) > 0)  # the nutation angle only grows
    assert nut[0] == pytest.approx(20.0, abs=1.0) and nut[-1] > 45.0
    # The energy heads to the flat spin's h²/(2 I_t), which it cannot pass.
    e_flat = h[0] ** 2 / (2 * inertia[1])
    assert e_flat < e[-1] < e_flat + 0.25 * (e[0] - e_flat)
    # Without damping the nutation only oscillates by the fins' elastic exchange (a few
    # degrees) about where it was: the growth is the dissipation's.
    _, _, _, nut_undamped = _nutation_run(0.0, 300.0)
    assert nut_undamped.max() < 25.0
