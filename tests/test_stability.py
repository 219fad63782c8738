"""Trim, linearization and eigen-analysis of the detailed model (DESIGN §9).

References: drag = weight at the terminal fall (its definition); the two-state short-period
model of a missile (Etkin & Reid, *Dynamics of Flight*, §10.4; Zipfel §8.2) with the lift slope
C_Lα = C_Nα − C_A (the axial force turning with the axis); the analytic structural block of the
Jacobian, −𝕄⁻¹[0; 0; K_q] in vacuum; the time domain's own decay of a disturbance (the paper's
cross-check, §4.2) fitted by the matrix pencil method (Hua & Sarkar, IEEE Trans. ASSP 38, 1990).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from flexrocket.dynamics.environment import AtmosphereTable
from flexrocket.dynamics.equations import FREE
from flexrocket.dynamics.simulator import Simulator, SolverOptions
from flexrocket.dynamics.tables import UniformTable
from flexrocket.errors import ConfigError
from flexrocket.stability.linear import analyse, jacobian
from flexrocket.stability.planar import fin_plate, planar_aero, planar_model
from flexrocket.stability.timedomain import matrix_pencil, time_domain_check
from flexrocket.stability.trim import steady_trim, terminal_mach, terminal_trim


def constant_air(rho: float, a: float, g: float) -> AtmosphereTable:
    ln = np.log(rho) if rho > 0 else -800.0
    vals = np.array([[ln, a], [ln, a]])
    return AtmosphereTable(UniformTable(-1e5, 1e6, vals, np.zeros_like(vals)), g0=g, r0=1e30)


@pytest.fixture(scope="module")
def drop(example_case):
    sys = example_case.drop_system()
    sim = Simulator(sys, SolverOptions())
    return sys, sim


def test_terminal_trim_balances_drag_and_weight(drop):
    sys, sim = drop
    tr = terminal_trim(sys, mach=1.5, f_free=sim.f(FREE))
    assert tr.drag == pytest.approx(tr.weight, rel=1e-9)
    assert tr.mach == pytest.approx(1.5, rel=1e-12)
    # The same fall found from its altitude.
    tr2 = terminal_trim(sys, altitude=tr.altitude, f_free=sim.f(FREE))
    assert tr2.mach == pytest.approx(1.5, rel=1e-9)
    # At trim the vehicle neither accelerates nor deforms further.
    ydot = sim.f(FREE)(0.0, tr.y)
    lay = sys.layout
    assert np.abs(ydot[lay.v]).max() < 1e-6 * 9.81
    assert np.abs(ydot[lay.qdot]).max() < 1e-6


def test_unreachable_trim_names_the_range(drop):
    sys, _ = drop
    low = terminal_mach(sys, -4999.0)
    with pytest.raises(ConfigError, match=r"Mach 0.3 is not a terminal speed at any altitude"
                                          r".*falls at Mach 0\.\d+ \(at -5\.0 km\)"):
        terminal_trim(sys, mach=0.3)
    assert 0.5 < low < 1.0


def test_jacobian_step_independence_and_the_analytic_structural_block(example_case):
    """In vacuum only the structure and the inertia act: the elastic columns of A are
    −𝕄⁻¹[0; 0; K_q] (and D_q for q̇) through the full mass matrix, and two difference steps
    agree."""
    sys = replace(example_case.drop_system(), atmosphere=constant_air(0.0, 300.0, 9.81))
    sim = Simulator(sys, SolverOptions())
    tr = steady_trim(sys, mach=1.0, altitude=5000.0, gamma=np.radians(60.0),
                     f_free=sim.f(FREE))
    A1, labels, scales = jacobian(sys, tr, sim.f(FREE), kernel=sim)  # at rest: the split
    A2, _, _ = jacobian(sys, tr, sim.f(FREE), kernel=sim, rel_step=1e-4)
    A3, _, _ = jacobian(sys, tr, sim.f(FREE))  # the numpy loop over whole right-hand sides
    assert np.abs(A1 - A2).max() < 1e-6 * np.abs(A1).max()
    # The split differs from whole-rhs differences by their O(h²) truncation only.
    assert np.abs(A1 - A3).max() < 1e-9 * np.abs(A1).max()
    # The compiled whole-rhs loop is the numpy loop's arithmetic.
    from flexrocket.dynamics import etd_kernel

    A4 = np.empty_like(A1)
    etd_kernel.minimal_jacobian(tr.y, sim.P, scales, np.finfo(float).eps ** (1 / 3), A4)
    assert np.abs(A4 - A3).max() < 1e-12 * np.abs(A1).max()
    body = sys.mass.full
    n = body.n_q
    Minv = np.linalg.inv(body.generalized_mass(tr.y[sys.layout.q]))
    rows = np.r_[3:9, 9 + n:9 + 2 * n]  # v̇, ω̇, q̈
    acc_rows = np.r_[0:6, 6:6 + n]
    dq = -Minv[np.ix_(acc_rows, np.arange(6, 6 + n))] @ body.Kq
    dqd = -Minv[np.ix_(acc_rows, np.arange(6, 6 + n))] @ body.Dq
    assert np.allclose(A1[np.ix_(rows, np.arange(9, 9 + n))], dq, rtol=1e-6,
                       atol=1e-7 * np.abs(dq).max())
    assert np.allclose(A1[np.ix_(rows, np.arange(9 + n, 9 + 2 * n))], dqd, rtol=1e-6,
                       atol=1e-7 * np.abs(dqd).max())
    assert np.allclose(A1[0:3, 6:9], np.eye(3)) and labels[:3] == ("theta_x", "theta_y",
                                                                  "theta_z")


@pytest.mark.parametrize("mach", [0.9, 1.5, 2.8])
def test_the_split_jacobian_at_rest_is_the_whole_rhs_difference(drop, mach):
    """With the air on (terminal fall of the example, shapes, fins, aerodynamic stiffness and
    damping): the split Jacobian at rest (`etd_kernel.minimal_jacobian_at_rest`: external
    loads differenced, inertia and structure exact) against central differences of whole
    right-hand sides (the reference arithmetic): entries to 1e-8 of their column's scale,
    eigenvalues to 1e-9. Away from rest (ω ≠ 0) `jacobian` takes the whole-rhs loop, the
    numpy path's arithmetic to 1e-12."""
    from flexrocket.dynamics import etd_kernel

    sys, sim = drop
    tr = terminal_trim(sys, mach=mach, f_free=sim.f(FREE))
    A, _, scales = jacobian(sys, tr, sim.f(FREE), kernel=sim)
    ref = np.empty_like(A)
    etd_kernel.minimal_jacobian(tr.y, sim.P, scales, np.finfo(float).eps ** (1 / 3), ref)
    col = np.abs(ref).max(axis=0)
    assert np.all(np.abs(A - ref) <= 1e-8 * np.maximum(col, 1e-12 * col.max()))
    lam, lam_ref = np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(np.linalg.eigvals(ref))
    assert np.abs(lam - lam_ref).max() < 1e-9 * np.abs(lam_ref).max()
    lay = sys.layout
    y = tr.y.copy()
    y[lay.omega] = [0.3, -0.2, 0.1]
    spun = replace(tr, y=y)
    A_spun, _, _ = jacobian(sys, spun, sim.f(FREE), kernel=sim)
    A_np, _, _ = jacobian(sys, spun, sim.f(FREE))
    assert np.abs(A_spun - A_np).max() < 1e-12 * np.abs(A_np).max()


@pytest.mark.parametrize("stiff", [True, False])
def test_rigid_weathercock_matches_the_two_state_model(example_case, stiff, validation):
    """The rigid vehicle's weathercock mode at the Mach 1.5 terminal fall against the two-state
    model from the whole vehicle's table (C_Nα, C_mα about the CG, C_mq, C_A) at the trim's q̄:
    frequency and damping within 2 %. The rigid vehicle is the rigid mode (no shapes) or the
    flexible one with its structure 10⁴ × stiffer; the planar model with its fin held gives the
    same."""
    if stiff:
        base = example_case.drop_system()
        body = base.mass.full
        sys = replace(base, mass=replace(base.mass, full=replace(
            body, Kq=1e4 * body.Kq, Dq=1e2 * body.Dq)))
    else:
        sys = example_case.drop_system(rigid=True)
    sim = Simulator(sys, SolverOptions())
    tr = terminal_trim(sys, mach=1.5, f_free=sim.f(FREE))
    lin = analyse(sys, tr, sim.f(FREE), kernel=sim)
    wc = lin.mode("weathercock")
    aero = example_case.aero_set.total
    mp = example_case.model().mass_properties()
    V, M = tr.speed, tr.mach
    qbar, S, l = 0.5 * tr.density * V**2, aero.reference_area, aero.reference_length
    cna = float(aero("cn_alpha", M))
    cma = float(aero("cm_alpha", M)) + cna * (aero.moment_reference - mp.cg_station) / l
    z_a = qbar * S * (cna - float(aero("ca", M))) / (mp.mass * V)
    iyy = float(mp.inertia_cg[1, 1])
    m_a = qbar * S * l * cma / iyy
    m_q = qbar * S * l**2 * float(aero("cmq", M)) / (2 * V * iyy)
    lam = np.linalg.eigvals(np.array([[-z_a, 1.0], [m_a, m_q]]))
    ref = lam[np.argmax(lam.imag)]
    assert wc["imag"] == pytest.approx(ref.imag, rel=0.02)
    assert wc["real"] == pytest.approx(ref.real, rel=0.02)
    tag = "10⁴ × stiffer" if stiff else "rigid mode"
    validation(f"stability: weathercock frequency ({tag})", "two-state model from the tables",
               wc["imag"] / ref.imag - 1, "2 %")
    validation(f"stability: weathercock damping ({tag})", "two-state model from the tables",
               wc["real"] / ref.real - 1, "2 %")
    if stiff:
        return
    # The planar model with δ held (its rigid vehicle) at the same trim gives the same.
    pm = planar_model(tr, planar_aero(sys.vehicle, mp.cg_station, M),
                      fin_plate(example_case.vehicle, mp.cg_station), mp.mass, iyy, fix_fin=True)
    lam_p = pm.eigenvalues()
    wp = lam_p[np.argmax(lam_p.imag)]
    assert wp.imag == pytest.approx(ref.imag, rel=0.02)
    assert wp.real == pytest.approx(ref.real, rel=0.02)


def test_matrix_pencil_recovers_known_poles():
    """Two damped sinusoids and a decaying exponential, sampled: the pencil returns their
    poles (the method is exact for noise-free sums of exponentials, Hua & Sarkar 1990)."""
    t = np.arange(2000) / 400.0
    poles = np.array([-0.8 + 19.0j, -3.0 + 55.0j, -6.0])
    y = (np.exp(poles[0] * t) * 1.0 + np.exp(poles[1] * t) * 0.3).real + 0.2 * np.exp(
        poles[2].real * t)
    got = matrix_pencil(t, y, order=5)
    for p in poles:
        assert np.min(np.abs(got - p)) < 1e-6 * abs(p)


def test_time_domain_drop_matches_the_eigenvalue(example_case):
    """The paper's own check (§4.2): at the Mach 1.5 terminal fall, in the atmosphere of the
    trim altitude held fixed (as the linearization holds it), a small side-slip disturbance
    dies out as the weathercock eigenvalue says: its decay rate within 5 % (or 0.02 1/s) and
    its frequency within 1 %."""
    base = example_case.drop_system()
    sim0 = Simulator(base, SolverOptions())
    tr = terminal_trim(base, mach=1.5, f_free=sim0.f(FREE))
    chk = time_domain_check(base, tr)
    (er, ei), (fr, fi) = chk["eigen"], chk["fit"]
    assert fi == pytest.approx(ei, rel=0.01)
    assert abs(fr - er) < max(0.05 * abs(er), 0.02)


def test_steady_climb_has_the_gravity_turn_divergence(example_case):
    """Steady flight held frozen at γ = 60° climbing: a small change δγ of the path grows as
    d(δγ)/dt = (g sin γ / V) δγ (the gravity turn, from V γ̇ = −g cos γ linearized; e.g.
    Zipfel §10.1), the real path mode; the weathercock stays stable. Through the CLI's path."""
    res = example_case.stability(mach=1.5, altitude=5000.0, gamma=np.radians(60.0))
    d = res.as_dict()
    t = d["trim"]
    assert t["kind"] == "steady" and t["gamma_deg"] == pytest.approx(60.0)
    g = float(example_case.drop_system().atmosphere.gravity(5000.0))
    ref = g * np.sin(np.radians(60.0)) / t["speed_mps"]
    path = max(e["real"] for e in d["eigenvalues"] if e["kind"] in ("path", "axial"))
    assert path == pytest.approx(ref, rel=0.02)
    wc = [e for e in d["eigenvalues"] if e["kind"] == "weathercock"]
    assert wc and wc[0]["real"] < 0
    with pytest.raises(ConfigError, match="gamma: needs both"):
        example_case.stability(mach=1.5, gamma=0.3)
