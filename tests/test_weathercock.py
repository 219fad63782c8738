"""Structure, inertia and component aerodynamics together: the weathercock short period.

A statically stable rocket released at an angle of attack (no gravity, constant air) pitches
back and forth about its CG at the short-period frequency and decays. Reference: the classical
two-state short-period model of a missile at constant speed (e.g. Etkin & Reid, *Dynamics of
Flight*, §10.4; Zipfel, *Modeling and Simulation of Aerospace Vehicle Dynamics*, §8.2),

    α̇ = q − Z_α α,   q̇ = M_α α + M_q q,
    Z_α = q̄ S C_Nα / (m V),  M_α = q̄ S l C_mα / I_yy,  M_q = q̄ S l² C_mq / (2 V I_yy),

with the whole-vehicle table's derivatives about the CG. The simulation uses none of these: it
flies the reduced flexible body with the body and fin components on their key nodes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flexrocket.aero.estimator import estimate
from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.flexbody.motion import initial_state, make_rhs
from flexrocket.flexbody.reduce import reduce_model
from flexrocket.vehicle import build_flight_vehicle

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"


def test_short_period_frequency_and_damping_match_the_two_state_model():
    vehicle = load_vehicle(EXAMPLE)
    model = mesh_vehicle(vehicle)
    body = reduce_model(model, "free-free:2")
    aero = estimate(vehicle, np.linspace(0.05, 3.0, 120))
    fv = build_flight_vehicle(body, vehicle, aero.body, aero.fins)
    rho, a, V = 1.0, 340.0, 200.0
    n = body.n_q

    def loads(t, y):
        return fv.generalized_aero_forces(y[7:10], y[10:13], y[13:13 + n], y[13 + n:],
                                          np.zeros(3), rho, a)

    alpha0 = np.deg2rad(3.0)
    y0 = initial_state(body, v=V * np.array([np.cos(alpha0), 0.0, np.sin(alpha0)]))
    t = np.linspace(0.0, 1.2, 2401)
    sol = solve_ivp(make_rhs(body, loads), (0.0, t[-1]), y0, method="DOP853", rtol=1e-9,
                    atol=1e-10, t_eval=t)
    assert sol.success
    c = body.c / body.mass
    v_cg = sol.y[7:10].T + np.cross(sol.y[10:13].T, c)
    alpha = np.arctan2(v_cg[:, 2], v_cg[:, 0])

    # The two-state model from the table (about the CG, at this Mach).
    mach = V / a
    qbar, S, l = 0.5 * rho * V**2, aero.total.reference_area, aero.total.reference_length
    iyy = model.mass_properties().inertia_cg[1, 1]
    z_a = qbar * S * float(aero.total("cn_alpha", mach)) / (body.mass * V)
    m_a = qbar * S * l * float(aero.total("cm_alpha", mach)) / iyy
    m_q = qbar * S * l**2 * float(aero.total("cmq", mach)) / (2 * V * iyy)
    lam = np.linalg.eigvals(np.array([[-z_a, 1.0], [m_a, m_q]]))
    sigma_ref, omega_ref = lam.real.max(), np.abs(lam.imag).max()

    # Measured: the period from the sign changes of α, the decay from its successive extrema.
    crossings = t[np.nonzero(np.diff(np.sign(alpha)))[0]]
    omega = np.pi / np.mean(np.diff(crossings))
    extrema = [np.abs(alpha[(t >= a0) & (t < a1)]).max()
               for a0, a1 in zip(crossings[:-1], crossings[1:], strict=True)]
    mid = 0.5 * (crossings[:-1] + crossings[1:])
    sigma = np.polyfit(mid, np.log(extrema), 1)[0]
    assert omega == pytest.approx(omega_ref, rel=0.03)
    assert sigma == pytest.approx(sigma_ref, rel=0.10)
    assert sigma < 0  # statically and dynamically stable: the oscillation decays
