"""Rotating beams: centrifugal stiffening of the reduced model's elastic coordinates.

References: Wright, Smith, Thresher & Wang (1982), "Vibration modes of centrifugally stiffened
beams", J. Appl. Mech. 49, 197–202, Table 1 (first flapwise frequency of a uniform cantilever
rotating about its root, hub radius 0; also reproduced by Banerjee 2000, J. Sound Vib. 233,
857–875, Table 1); Kane, Ryan & Banerjee (1987), "Dynamics of a cantilever beam attached to a
moving base", J. Guidance 10(2), 139–151: the spin-up of a beam (L = 10 m, ρA = 1.2 kg/m,
EI = 1.4e4 N·m², Ω → 6 rad/s in 15 s) stays bounded only with geometric stiffening.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.integrate import solve_ivp

from flexrocket.fem.beam import BeamSection
from flexrocket.fem.mesher import mesh_beam_line
from flexrocket.fem.modal import solve_eigen
from flexrocket.flexbody.reduce import reduce_model

L, RHO_A, EI = 10.0, 1.2, 1.4e4
E, RHO = 7e10, 2700.0
AREA, INERTIA = RHO_A / RHO, EI / E
W_REF = np.sqrt(EI / (RHO_A * L**4))

# Wright et al. (1982) Table 1: rotation parameter λ = Ω/W_REF → first flapwise ω/W_REF.
WRIGHT = {0: 3.5160, 1: 3.6817, 2: 4.1373, 3: 4.7973, 4: 5.5850, 5: 6.4495, 6: 7.3604,
          7: 8.2996, 8: 9.2568, 9: 10.2257, 10: 11.2023, 11: 12.1843, 12: 13.1702}


def rotating_beam(component: int, n_shapes: int):
    """Cantilever along +x clamped at the hub (the origin), Euler–Bernoulli, reduced to its
    first ``n_shapes`` clamped modes moving along ``component`` (2 = y in-plane, 3 = z flap)."""
    pts = np.column_stack([np.linspace(0, L, 41), np.zeros(41), np.zeros(41)])
    sec = BeamSection(area=AREA, iy=INERTIA, iz=INERTIA, j=2 * INERTIA)
    model = mesh_beam_line(pts, sec, E, E / 2.6, RHO, clamp_first=True, shear=False)
    # The two bending planes are degenerate (a circular-like section): a solve of the whole
    # beam returns an arbitrary mix of them, which depends on the solver and its start vector.
    # Each plane is decoupled from the rest for a straight beam along x, so its modes are
    # solved on its own DOF (uz & ry, or uy & rz), the others held: pure, whatever the solver.
    comp = model.dofs[:, 1]
    plane = np.flatnonzero(np.isin(comp, (3, 5) if component == 3 else (2, 6)))
    K, M = model.K[plane][:, plane], model.M[plane][:, plane]
    assert abs(model.K[plane][:, np.setdiff1d(np.arange(model.n_dof), plane)]).max() == 0.0
    _, phi_plane = solve_eigen(K, M, n_shapes)
    pick = np.zeros((model.n_dof, n_shapes))
    pick[plane] = phi_plane
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a held model: "free-flying analysis" warning
        body = reduce_model(model, vectors=pick, damping=0.0, geometric=True)
    tip = int(model.node_ids[-1])
    return model, body, tip


def test_first_flapwise_frequency_follows_wright_et_al(validation):
    _, body, _ = rotating_beam(component=3, n_shapes=5)
    assert body.frequencies_reduced_hz[0] * 2 * np.pi / W_REF == pytest.approx(3.5160, rel=2e-3)
    for lam, ref in WRIGHT.items():
        w = np.array([0.0, 0.0, lam * W_REF])
        k = body.Kq + body.geometric_stiffness(omega=w) + body.centrifugal_stiffness(w)
        mu = np.sqrt(sla.eigh(k, body.Mq, eigvals_only=True)[0]) / W_REF
        assert mu == pytest.approx(ref, rel=5e-3), f"λ = {lam}"
        validation(f"rotating cantilever, λ = {lam:g}", "Wright et al. 1982", mu / ref - 1,
                   "0.5 %")


def _spin_up(geometric: bool, t_end: float):
    _, body, tip = rotating_beam(component=2, n_shapes=4)
    ws, ts = 6.0, 15.0
    n = body.n_q

    def omega(t):
        if t < ts:
            return ws / ts * (t - ts / (2 * np.pi) * np.sin(2 * np.pi * t / ts)), \
                ws / ts * (1 - np.cos(2 * np.pi * t / ts))
        return ws, 0.0

    def rhs(t, y):
        q, qd = y[:n], y[n:]
        om, om_dot = omega(t)
        w = np.array([0.0, 0.0, om])
        f = -body.quadratic_velocity(w, q, qd)[6:] - body.elastic_force(
            q, qd, omega=w if geometric else None)
        f -= body.H(q).T @ np.array([0.0, 0.0, om_dot])  # the base's angular acceleration
        return np.concatenate([qd, np.linalg.solve(body.Mq, f)])

    def diverged(t, y):  # stop once the beam has clearly run away (|q| of 1000 m-scale)
        return np.abs(y[:n]).max() - 1e3

    diverged.terminal = True
    t = np.linspace(0, t_end, 301)
    sol = solve_ivp(rhs, (0, t_end), np.zeros(2 * n), method="DOP853", rtol=1e-9, atol=1e-12,
                    t_eval=t, events=diverged)
    tip_y = np.array([body.node_displacements(sol.y[:n, k], [tip])[0, 1]
                      for k in range(sol.t.size)])
    return sol.t, tip_y, sol.status


def test_spin_up_stays_bounded_with_geometric_stiffening_and_diverges_without():
    t, tip, status = _spin_up(geometric=True, t_end=30.0)
    assert status == 0 and t[-1] == 30.0
    # Bounded: the beam lags during spin-up by about the quasi-static deflection of a
    # cantilever under the peak angular-acceleration load ρAΩ̇x (Ω̇_max = 2·6/15 rad/s²):
    # 11 q₀L⁴/(120 EI) = 0.63 m with q₀ = ρAΩ̇L (less a little for the stiffening); after the
    # spin-up it settles to a small steady vibration.
    q0 = RHO_A * (2 * 6.0 / 15.0) * L
    w_qs = 11 * q0 * L**4 / (120 * EI)
    assert 0.6 * w_qs < np.abs(tip).max() < w_qs
    assert np.abs(tip[t > 20]).max() < 0.02
    assert tip[np.argmax(np.abs(tip))] < 0  # it lags behind the rotation
    t2, tip2, status2 = _spin_up(geometric=False, t_end=30.0)
    assert status2 == 1  # stopped by the divergence event
    # Without stiffening the spin softening beats the stiffness once Ω > ω₁ ≈ 3.8 rad/s.
    assert np.abs(tip2).max() > 10 * L
