"""The calibrated planar fin (`stability.fincalibration`, issue #31) against references it does
not compute itself:

- the FE fin's root-clamped modes from the full model (`fem.modal.fin_root_clamped_modes`:
  the whole model's matrices, the fin's DOF freed, its own eigen-solve and mode
  identification): the plate on its calibrated spring, body held, vibrates at the FE fin's
  torsion and flap frequencies, at the model's thickness and at two others (the thickness
  split against a model thickened in place);
- an independent derivation of the planar equations in the FE mode's own coordinate q (not δ):
  Lagrange's equations for the displacement field u = x T_x + z T_n + θ R_cg + q φ on the
  full FE mass matrix (M_ij = B_iᵀ M B_j, exact for linear fields), the fin's strain energy
  ½ ω² q², and the aerodynamic point forces' virtual work with the fin's rigid-chord motion
  read from the mode by its least-squares line along the MAC (numpy's polyfit on the
  module's sampling). The eigenvalues do not depend on how q is scaled, so they must equal
  the calibrated planar model's, δ = b q.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexrocket.aeroelastic.finmodel import fin_frame, planform_displacement
from flexrocket.fem.modal import fin_root_clamped_modes
from flexrocket.stability.fincalibration import calibrated_plate, fin_calibration
from flexrocket.stability.planar import (
    planar_aero,
    planar_fin_kind,
    planar_model,
    planar_sigma,
)
from flexrocket.stability.trim import terminal_trim


@pytest.fixture(scope="module")
def calibration(example_case):
    return fin_calibration(example_case.model(), example_case.vehicle)


@pytest.mark.parametrize("thickness", [None, 0.0015, 0.005])
@pytest.mark.parametrize("dof", ["torsion", "flap"])
def test_the_plate_vibrates_at_the_fe_fins_frequency(example_case, calibration, dof,
                                                     thickness, validation):
    model = example_case.model()
    v = example_case.vehicle
    if thickness is not None:
        model = model.with_fin_thickness(thickness)
    ref = fin_root_clamped_modes(model, 4)["fin-1"]
    f_ref = ref.frequencies_hz[ref.kinds.index(f"fin-{dof}")]
    plate = calibrated_plate(calibration, v, model.mass_properties().cg_station,
                             thickness, dof=dof)
    f = np.sqrt(plate.spring / plate.second) / (2 * np.pi)
    # the same matrices' dense solve agrees with itself to ~2e-8 (it differs so with the
    # number of pairs asked for: the fin's drilling stiffness makes the pencil ill-conditioned)
    assert f == pytest.approx(f_ref, rel=1e-7)
    if thickness is None:
        validation(f"calibrated planar fin: {dof} frequency", "the FE fin's root-clamped "
                   "modes (full model)", abs(f / f_ref - 1), "1e-7")


def test_the_calibrated_spring_is_stiffer_than_st_venants(example_case, calibration):
    # issue #31's starting point: the strip's St-Venant torsion is several times too soft
    from flexrocket.stability.planar import fin_plate

    v = example_case.vehicle
    cg = example_case.model().mass_properties().cg_station
    strip, fe = fin_plate(v, cg), calibrated_plate(calibration, v, cg)
    assert fe.spring / fe.second > 4.0 * strip.spring / strip.second  # ω² ratio (f: > 2 ×)
    assert planar_fin_kind("calibrated") == ("torsion", True)
    assert planar_fin_kind("calibrated-flap") == ("flap", True)
    assert planar_fin_kind("flap") == ("flap", False)


def _independent_eigenvalues(case, dof: str, mach: float):
    """The planar system in (x, z, θ, q) from the full FE model (module docstring)."""
    model, v = case.model(), case.vehicle
    mp = model.mass_properties()
    cg = mp.cg_station
    sys = case.drop_system(rigid=True)
    from flexrocket.dynamics.equations import FREE
    from flexrocket.dynamics.simulator import Simulator, SolverOptions

    trim = terminal_trim(sys, mach=mach, f_free=Simulator(sys, SolverOptions()).f(FREE))
    aero = planar_aero(sys.vehicle, cg, trim.mach)
    # the mode, from the full model's own solve
    ref = fin_root_clamped_modes(model, 4)["fin-1"]
    k = ref.kinds.index(f"fin-{dof}")
    phi, w2 = ref.shapes[:, k], ref.eigenvalues[k]
    # rigid fields: along the fin normal, about x̂ × normal through the CG, axial
    _, e_t = fin_frame(model.coords[model.node_rows(model.groups["fin-1"])])
    R = model.rigid_body_fields()
    T_n = R[:, :3] @ e_t
    R_cg = R[:, 3:] @ np.cross([1.0, 0.0, 0.0], e_t) + cg * T_n  # about x_cg = −cg
    T_x = R[:, 0]
    B = np.column_stack([T_x, T_n, R_cg, phi])
    M = B.T @ (model.M @ B)
    # the fin's rigid-chord motion along the MAC: the least-squares line of the module's
    # definition (21 points from 2 to 98 % of the chord), by numpy.polyfit
    fs = v.fins[0]
    lam = fs.tip_chord / fs.root_chord
    y_mac = fs.span / 3 * (1 + 2 * lam) / (1 + lam)
    c_mac = 2 / 3 * fs.root_chord * (1 + lam + lam**2) / (1 + lam)
    le = fs.position + fs.sweep * y_mac / fs.span
    st = le + np.linspace(0.02, 0.98, 21) * c_mac
    w = planform_displacement(model, v, 0, "fin-1", phi[:, None], st,
                              np.full(st.size, v.fin_root_radius(0) + y_mac))[:, 0]
    xi = cg - st  # ahead of the CG
    slope, intercept = np.polyfit(xi, w, 1)
    lever = intercept + slope * aero.xi_fin if dof == "torsion" else \
        np.mean(w) * (aero.cp_span if np.isfinite(aero.cp_span) else y_mac) / y_mac
    incidence = slope if dof == "torsion" else 0.0
    # point forces: body and fins at their cp, local angles from the points' motion
    V, q = trim.speed, 0.5 * trim.density * trim.speed**2
    S, N, r = aero.area, 2.0, aero.deflection_ratio  # "+": two fins in the pitch plane
    eb = np.array([0.0, 1.0, aero.xi_body, 0.0])
    ef = np.array([0.0, 1.0, aero.xi_fin, lever])
    cb, cf = q * S * aero.cna_body, q * S * N * aero.cna_fin
    K = -(cb * np.outer(eb, [0, 0, 1, 0]) + cf * np.outer(ef, [0, 0, 1, r * incidence]))
    C = (cb / V) * np.outer(eb, eb) + (cf / V) * np.outer(ef, ef * [1, 1, 1, r])
    K[1, 2] += trim.drag
    # the N pitch-plane fins move together: N times the one fin's modal mass and stiffness
    M[3, :3] *= N
    M[:3, 3] *= N
    M[3, 3] *= N
    K[3, 3] += N * w2
    C[2, 2] -= q * S * aero.length**2 * aero.cmq_rest / (2 * V)
    C[0, 0] = 2 * trim.drag / V + q * aero.dca_s_dmach / trim.speed_of_sound
    A = np.block([[np.zeros((4, 4)), np.eye(4)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    return np.linalg.eigvals(A), trim, aero, cg, mp


@pytest.mark.parametrize("dof", ["torsion", "flap"])
def test_calibrated_planar_eigenvalues_equal_an_independent_derivation(example_case,
                                                                         calibration, dof,
                                                                         validation):
    mach = 1.5
    ref, trim, aero, cg, mp = _independent_eigenvalues(example_case, dof, mach)
    plate = calibrated_plate(calibration, example_case.vehicle, cg, dof=dof)
    pm = planar_model(trim, aero, plate, mp.mass, float(mp.inertia_cg[1, 1]))
    ours = pm.eigenvalues()
    # pair each eigenvalue with the nearest of the reference
    err = max(np.min(np.abs(ref - lam)) / max(abs(lam), 1.0) for lam in ours)
    assert err < 1e-6
    # the fin mode itself: its frequency and its damping, a small difference of large terms
    fin = max(ours, key=lambda z: abs(z.imag))
    near = ref[np.argmin(np.abs(ref - fin))]
    assert fin.imag == pytest.approx(near.imag, rel=1e-8)
    assert fin.real == pytest.approx(near.real, rel=1e-5)
    # and the whole case's trim is the strip planar model's (the plate does not enter it)
    res = example_case.stability(mach=mach, model="planar", planar_dof=f"calibrated-{dof}")
    assert res.trim.altitude == pytest.approx(trim.altitude, rel=1e-9)
    assert res.sigma_d == pytest.approx(planar_sigma(pm), rel=1e-9, abs=1e-12)
    validation(f"calibrated planar model eigenvalues ({dof})", "an independent derivation on "
               "the full FE mass matrix in the mode's own coordinate", err, "1e-6")


def test_the_sweep_and_the_one_point_analysis_agree(example_case):
    # the sweep's workers carry the FinCalibration; the one-point analysis builds its own
    ts = np.array([1.0e-3, 1.3e-3])
    res = example_case.sweep(ts, [1.5], models=("planar",), planar_dof="calibrated",
                             check_basis=False)
    for i, t in enumerate(ts):
        one = example_case.with_fin_thickness(t).stability(mach=1.5, model="planar",
                                                           planar_dof="calibrated")
        assert res.sigma["planar"][i, 0] == pytest.approx(one.sigma_d, rel=1e-6, abs=1e-9)
