"""Fin flutter (`aeroelastic`): TN 4197, Theodorsen strip theory, piston theory, the p–k
solver, the FE fin's flutter model and the `flutter` command. Each test names its reference."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from numpy.polynomial.legendre import leggauss
from scipy.optimize import brentq, fsolve

from flexrocket.aeroelastic.analysis import flutter_at_altitude, required_thickness, thickness_grid
from flexrocket.aeroelastic.finmodel import fin_flutter_model
from flexrocket.aeroelastic.pk import ModalStructure, pk_sweep
from flexrocket.aeroelastic.strips import rigid_strips
from flexrocket.aeroelastic.tn4197 import (
    K_TN4197,
    FinPlanform,
    flutter_parameter,
    tn4197_flutter_speed,
)
from flexrocket.aeroelastic.unsteady import PistonStrips, TheodorsenStrips, theodorsen
from flexrocket.cli import main
from flexrocket.errors import ConfigError, FlexrocketError
from flexrocket.fem.mesher import mesh_vehicle

# ------------------------------------------------------------------------------ TN 4197


def test_tn4197_reproduces_a_hand_calculation(validation):
    # NACA TN 4197 (Martin 1958) eq. 1 solved for V_f, written out by hand for a fin of
    # c_r = 0.30 m, c_t = 0.12 m, s = 0.15 m, t = 3 mm, aluminium (G = 68.9e9 / 2.66 Pa) at sea
    # level (p = 101 325 Pa, a = 340.294 m/s, US Standard Atmosphere 1976):
    #   S = 0.063 m², A = 0.0225 / 0.063 = 0.357143 · 2 = 0.714286, λ = 0.4, t/c = 0.01
    #   39.3 psi / 14.7 psi = 24 · 0.25 · 1.4 / π = 2.67380
    #   D = 2.67380 · A³ / ((t/c)³ (A + 2)) · (λ + 1)/2,  V_f = a √(G / (D p)) ≈ 343.2 m/s
    A = 0.15**2 / (0.5 * (0.30 + 0.12) * 0.15)
    assert A == pytest.approx(0.714286, rel=1e-6)
    assert K_TN4197 == pytest.approx(39.3 / 14.7, rel=2e-4)  # TN 4197's constant in psi
    D = 2.673803 * A**3 / (1e-6 * (A + 2.0)) * 0.7
    G = 68.9e9 / (2 * 1.33)
    v_hand = 340.294 * math.sqrt(G / (D * 101325.0))
    fin = FinPlanform(0.30, 0.12, 0.15, 0.003)
    assert flutter_parameter(fin) == pytest.approx(D, rel=1e-6)
    assert tn4197_flutter_speed(fin, G, 101325.0, 340.294) == pytest.approx(v_hand, rel=1e-6)
    assert v_hand == pytest.approx(343.2, rel=1e-3)
    validation("TN 4197 flutter speed", "hand calculation (NACA TN 4197 eq. 1)",
               abs(tn4197_flutter_speed(fin, G, 101325.0, 340.294) / v_hand - 1), "1e-6")
    # the Peak-of-Flight/RocketPy variant halves D: √2 faster
    assert tn4197_flutter_speed(fin, G, 101325.0, 340.294, variant="apogee") == pytest.approx(
        math.sqrt(2) * tn4197_flutter_speed(fin, G, 101325.0, 340.294), rel=1e-12)


def test_tn4197_apogee_variant_matches_rocketpy_side_by_side(validation):
    # RocketPy 1.x `utilities._flutter_mach_number` (Peak of Flight #291 form), run here
    rocketpy = pytest.importorskip("rocketpy")
    from rocketpy.utilities import _flutter_mach_number

    class FlightStub:
        pressure = rocketpy.Function(lambda t: 54019.9)

    fin = FinPlanform(0.2, 0.05, 0.11, 0.0025)
    G = 3.0e9
    m_rp = _flutter_mach_number(fin.thickness, G, FlightStub(), fin.root_chord,
                                fin.aspect_ratio, fin.taper_ratio)(0.0)
    ours = tn4197_flutter_speed(fin, G, 54019.9, 1.0, variant="apogee")
    assert ours == pytest.approx(m_rp, rel=2e-4)  # RocketPy rounds 24·0.25·1.4/(2π) to 1.337
    validation("TN 4197, Peak-of-Flight variant", "RocketPy _flutter_mach_number, same run",
               abs(ours / m_rp - 1), "2e-4")


def test_tn4197_bad_input():
    with pytest.raises(ConfigError, match="thickness"):
        FinPlanform(0.3, 0.1, 0.1, 0.0)
    fin = FinPlanform(0.3, 0.1, 0.1, 0.003)
    with pytest.raises(ConfigError, match="shear modulus"):
        tn4197_flutter_speed(fin, -1.0, 1e5, 340.0)
    with pytest.raises(ConfigError, match="pressure"):
        tn4197_flutter_speed(fin, 1e9, np.nan, 340.0)
    with pytest.raises(ConfigError, match="variant"):
        flutter_parameter(fin, variant="nasa")


# ------------------------------------------------------------------------------ Theodorsen


def test_theodorsen_function_against_its_table():
    # C(k) = F + iG, Bisplinghoff, Ashley & Halfman (1955) table 5-1 / Theodorsen (1935)
    table = {0.1: (0.8319, -0.1723), 0.5: (0.5979, -0.1507), 1.0: (0.5394, -0.1003)}
    for k, (F, G) in table.items():
        c = theodorsen(np.array([k]))[0]
        assert c.real == pytest.approx(F, abs=2e-4)
        assert c.imag == pytest.approx(G, abs=2e-4)
    assert theodorsen(np.array([0.0]))[0] == 1.0
    assert theodorsen(np.array([200.0]))[0].real == pytest.approx(0.5, abs=1e-3)


def _typical_section(a=-0.2, e=-0.1, mu=20.0, r2=6 / 25, sigma=0.4):
    """Hodges & Pierce (2011) §5.3 typical section (problem 5.5 values), b = ρ = ω_θ = 1."""
    m = mu * np.pi
    S, I = m * (e - a), m * r2
    M = np.array([[m, S], [S, I]])
    K = np.diag([m * sigma**2, I])
    strips = rigid_strips([1.0], [1.0], [[1.0, -a]], [[0.0, 1.0]])
    return ModalStructure(M, K, np.zeros((2, 2)), ("plunge", "pitch")), strips


def test_typical_section_divergence_is_the_closed_form(validation):
    # Hodges & Pierce eq. 5.15: U_D / (b ω_θ) = r √(μ / (1 + 2a))
    s, strips = _typical_section()
    th = TheodorsenStrips(strips)
    res = pk_sweep(s, lambda w, V: th.gaf(w, V, 1.0), np.linspace(0.05, 3.2, 80), density=1.0)
    exact = math.sqrt(6 / 25 * 20 / 0.6)
    assert res.divergence_speed == pytest.approx(exact, rel=1e-7)
    validation("typical section divergence", "closed form r√(μ/(1+2a))",
               abs(res.divergence_speed / exact - 1), "1e-7")


def test_typical_section_flutter_is_the_harmonic_solution(validation):
    # At flutter the p–k root is harmonic, so (V_F, ω_F) must solve Theodorsen's flutter
    # determinant det(−ω² M + K − Q(ω, V)) = 0 exactly (Theodorsen 1935); solve it directly.
    s, strips = _typical_section()
    th = TheodorsenStrips(strips)
    res = pk_sweep(s, lambda w, V: th.gaf(w, V, 1.0), np.linspace(0.05, 3.0, 60), density=1.0)
    f = res.flutter
    wf = 2 * np.pi * f.frequency_hz

    def det(x):
        V, w = x
        d = np.linalg.det(-w**2 * s.mass + s.stiffness - th.gaf(w, V, 1.0))
        return [d.real, d.imag]

    V_exact, w_exact = fsolve(det, [1.03 * f.speed, 0.97 * wf], xtol=1e-13)
    assert f.speed == pytest.approx(V_exact, rel=1e-6)
    assert wf == pytest.approx(w_exact, rel=1e-6)
    validation("typical section flutter (Theodorsen)", "harmonic flutter determinant solved",
               abs(f.speed / V_exact - 1), "1e-6")
    # Hodges & Pierce fig. 5.19 (p–k, Theodorsen): U_F ≈ 2.2 b ω_θ, ω_F ≈ 0.65 ω_θ (read from
    # the figure); 2.165 with Peters' finite-state aerodynamics (AeroBeams.jl HP-1 example)
    assert f.speed == pytest.approx(2.184, abs=0.02)
    assert wf == pytest.approx(0.649, abs=0.01)
    assert set(f.modes) == {"plunge", "pitch"}


def test_a_branch_unstable_at_the_first_speed_is_flutter_at_or_below_it():
    # The typical section flutters at V_F = 2.184 b ω_θ (the harmonic solution of the test
    # above; Hodges & Pierce fig. 5.19) and diverges at r√(μ/(1+2a)) = √8 = 2.828 (eq. 5.15).
    # A sweep that starts at 2.5 > V_F finds the flutter branch unstable at its first speed:
    # that is flutter at or below 2.5, not the divergence root's crossing at 2.828.
    s, strips = _typical_section()
    th = TheodorsenStrips(strips)
    res = pk_sweep(s, lambda w, V: th.gaf(w, V, 1.0), np.linspace(2.5, 3.0, 11), density=1.0)
    f = res.flutter
    assert f is not None and f.below_first_speed
    assert f.speed == pytest.approx(2.5, rel=1e-12)
    assert f.dynamic_pressure == pytest.approx(0.5 * 1.0 * 2.5**2, rel=1e-12)
    assert res.eigenvalues[0, f.branch].real > 0 and f.frequency_hz > 0
    assert set(f.modes) == {"plunge", "pitch"}
    assert res.divergence_speed == pytest.approx(math.sqrt(8.0), rel=1e-7)
    # a sweep from below V_F still refines the crossing, and says it is inside the range
    below = pk_sweep(s, lambda w, V: th.gaf(w, V, 1.0), np.linspace(0.05, 3.0, 60),
                     density=1.0).flutter
    assert not below.below_first_speed and below.speed == pytest.approx(2.184, abs=0.02)


def test_a_stiffness_lost_at_the_first_speed_is_divergence_at_or_below_it():
    # The typical section diverges at r√(μ/(1+2a)) = √8 = 2.828 b ω_θ (Hodges & Pierce eq.
    # 5.15): a sweep from 3.0 up finds det(K − Q(0)) of the wrong sign at its first speed and
    # reports the divergence there (an upper bound, said so); one from below refines √8.
    s, strips = _typical_section()
    th = TheodorsenStrips(strips)
    above = pk_sweep(s, lambda w, V: th.gaf(w, V, 1.0), np.linspace(3.0, 3.5, 6), density=1.0)
    assert above.divergence_below_first_speed
    assert above.divergence_speed == pytest.approx(3.0, rel=1e-12)
    below = pk_sweep(s, lambda w, V: th.gaf(w, V, 1.0), np.linspace(2.5, 3.0, 11), density=1.0)
    assert not below.divergence_below_first_speed
    assert below.divergence_speed == pytest.approx(math.sqrt(8.0), rel=1e-7)


def test_thickness_study_frequency_belongs_to_the_instability_it_reports(monkeypatch):
    # Two typical sections (b = ρ = ω_θ = 1) as the "fins" of a thickness study:
    # - a = 0.1, e = 0.2 with modal damping ζ = 0.2: divergence at r√(μ/(1+2a)) =
    #   √(0.24·20/1.2) = 2.0 (Hodges & Pierce eq. 5.15), before the damped flutter (≈ 2.3);
    # - a = −0.2, e = −0.1 undamped: flutter at 2.184 (the harmonic solution above), before
    #   the divergence at √8.
    # The study's speed is the lower one; its frequency must be that instability's: 0 Hz for
    # the static divergence, the flutter point's for flutter.
    from types import SimpleNamespace

    from flexrocket.aeroelastic import study
    from flexrocket.aeroelastic.analysis import FinFlutter

    def sweep(a, e, zeta):
        s, strips = _typical_section(a=a, e=e)
        c = 2 * zeta * np.sqrt(np.diag(s.stiffness) * np.diag(s.mass))
        th = TheodorsenStrips(strips)
        return pk_sweep(replace(s, damping=np.diag(c)), lambda w, V: th.gaf(w, V, 1.0),
                        np.linspace(0.05, 4.0, 80), density=1.0)

    sweeps = {1.0: sweep(0.1, 0.2, 0.2), 2.0: sweep(-0.2, -0.1, 0.0)}
    assert sweeps[1.0].flutter.speed > 2.2 and sweeps[1.0].flutter.frequency_hz > 0.05

    def fake_flutter_of_case(c, altitude, *, method, options):
        return [FinFlutter(None, altitude, sweeps[c.t], 1.0, 1.0, np.inf)]

    monkeypatch.setattr(study, "flutter_of_case", fake_flutter_of_case)
    case = SimpleNamespace(vehicle=SimpleNamespace(fins=(None,)),
                           with_fin_thickness=lambda t: SimpleNamespace(t=t))
    res = study.thickness_study(case, [1.0, 2.0], method="modal")
    np.testing.assert_allclose(res.modal[0], [2.0, 2.184], atol=0.02)
    assert res.modal[0, 0] == pytest.approx(2.0, rel=1e-7)
    assert res.frequency_hz[0, 0] == 0.0  # divergence: a static instability
    assert res.frequency_hz[0, 1] == pytest.approx(sweeps[2.0].flutter.frequency_hz, rel=1e-12)
    assert list(res.instability[0]) == ["divergence", "flutter"]
    assert res.as_dict()["modal_instability"] == [["divergence", "flutter"]]


def _goland(n_bend: int, n_tors: int, n_strips: int, rho: float = 1.02):
    """The Goland wing (Goland 1945; data as in Patil, Hodges & Cesnik 2001): clamped uniform
    beam, L = 6.096 m, c = 1.8288 m, EA at 33 % chord, CG at 43 %, m = 35.71 kg/m,
    I_cg = 8.64 kg·m, EI = 9.77e6 N·m², GJ = 0.987e6 N·m², by Rayleigh–Ritz on the uncoupled
    cantilever bending and torsion modes."""
    L, c, m, Icg, EI, GJ = 6.096, 1.8288, 35.71, 8.64, 9.77e6, 0.987e6
    b, d = c / 2, 0.10 * c
    Iea, a = Icg + m * d * d, (0.33 - 0.5) * 2

    def beta(k):
        f = lambda x: np.cos(x) * np.cosh(x) + 1  # noqa: E731
        return brentq(f, (k - 0.5) * np.pi - 0.3, (k - 0.5) * np.pi + 0.6) / L

    bl = np.array([beta(k) for k in range(1, n_bend + 1)])
    gam = (2 * np.arange(1, n_tors + 1) - 1) * np.pi / (2 * L)

    def phi(y, bb, der=0):
        s = (np.cosh(bb * L) + np.cos(bb * L)) / (np.sinh(bb * L) + np.sin(bb * L))
        if der == 0:
            return np.cosh(bb * y) - np.cos(bb * y) - s * (np.sinh(bb * y) - np.sin(bb * y))
        return bb**2 * (np.cosh(bb * y) + np.cos(bb * y) - s * (np.sinh(bb * y) + np.sin(bb * y)))

    x, w = leggauss(120)
    y, w = (x + 1) * L / 2, w * L / 2
    H = np.hstack([np.array([phi(y, bb) for bb in bl]).T, np.zeros((y.size, n_tors))])
    A = np.hstack([np.zeros((y.size, n_bend)), np.sin(np.outer(y, gam))])
    H2 = np.array([phi(y, bb, 2) for bb in bl]).T
    T1 = np.cos(np.outer(y, gam)) * gam
    M = (H.T * w) @ (m * H) + (H.T * w) @ (m * d * A) + (A.T * w) @ (m * d * H) \
        + (A.T * w) @ (Iea * A)
    n = n_bend + n_tors
    K = np.zeros((n, n))
    K[:n_bend, :n_bend] = (H2.T * w) @ (EI * H2)
    K[n_bend:, n_bend:] = (T1.T * w) @ (GJ * T1)
    ys = (np.arange(n_strips) + 0.5) * L / n_strips
    Hs = np.hstack([np.array([phi(ys, bb) for bb in bl]).T, np.zeros((n_strips, n_tors))])
    As = np.hstack([np.zeros((n_strips, n_bend)), np.sin(np.outer(ys, gam))])
    strips = rigid_strips(np.full(n_strips, L / n_strips), np.full(n_strips, b), Hs - a * b * As,
                          As)
    names = tuple(f"bending-{i + 1}" for i in range(n_bend)) + tuple(
        f"torsion-{i + 1}" for i in range(n_tors))
    th = TheodorsenStrips(strips)
    s = ModalStructure(M, K, np.zeros((n, n)), names)
    return pk_sweep(s, lambda om, V: th.gaf(om, V, rho), np.linspace(20, 200, 50), density=rho)


def test_goland_wing_flutter_speed(validation):
    # Goland (1945), exact solution with Theodorsen strip aerodynamics at ρ = 1.02 kg/m³:
    # V_F = 137.2 m/s, ω_F = 70.7 rad/s (as quoted by Patil, Hodges & Cesnik 2001, who get
    # 135.6 m/s, 70.2 rad/s with finite-state aerodynamics).
    res = _goland(3, 3, 40)
    f = res.flutter
    assert f.speed == pytest.approx(137.2, rel=0.01)
    validation("Goland wing flutter speed", "Goland 1945: 137.2 m/s", f.speed / 137.2 - 1,
               "1 %")
    validation("Goland wing flutter frequency", "Goland 1945: 70.7 rad/s",
               2 * np.pi * f.frequency_hz / 70.7 - 1, "4 %")
    # Our Ritz solution's frequency is 68.2 rad/s, 3.6 % under Goland's: the published
    # frequencies scatter this much (69.1–70.7 rad/s) with the inertia convention used.
    assert 2 * np.pi * f.frequency_hz == pytest.approx(70.7, rel=0.04)
    assert set(f.modes) == {"bending-1", "torsion-1"}
    assert res.divergence_speed is None  # 250 m/s for the Goland wing, beyond the range


def test_goland_converges_with_modes_and_strips():
    v = [_goland(nb, nt, ns).flutter.speed for nb, nt, ns in ((2, 2, 20), (3, 3, 40),
                                                              (4, 4, 80))]
    assert abs(v[1] - v[2]) < abs(v[0] - v[2]) + 1e-9
    assert v[1] == pytest.approx(v[2], rel=2e-4)


# ------------------------------------------------------------------------------ piston theory


def test_piston_matrices_of_a_typical_section_by_hand():
    # Piston theory on a rigid chord, plunge h and pitch θ about x = ab (Ashley & Zartarian
    # 1956): with w = −h − (ξ − ab)θ the integrals over [−b, b] are, by hand,
    #   ∫ w_i ∂w_j/∂ξ = [[0, 2b], [0, −2ab²]],  ∫ w_i w_j = [[2b, −2ab²], [−2ab², 2b³/3 + 2a²b³]]
    a, b = -0.3, 0.7
    strips = rigid_strips([1.0], [b], [[1.0, -a * b]], [[0.0, 1.0]])
    ps = PistonStrips(strips)
    np.testing.assert_allclose(ps.A_slope, [[0, 2 * b], [0, -2 * a * b * b]], atol=1e-14)
    np.testing.assert_allclose(ps.A_disp, [[2 * b, -2 * a * b * b],
                                           [-2 * a * b * b, 2 * b**3 / 3 + 2 * a * a * b**3]],
                               atol=1e-14)
    Q = ps.gaf(3.0, 500.0, 0.4, 2.0)
    q = 0.5 * 0.4 * 500.0**2
    np.testing.assert_allclose(Q, -(4 * q / 2.0) * (ps.A_slope + 3j / 500.0 * ps.A_disp))


def test_piston_typical_section_flutter_is_the_routh_hurwitz_boundary(validation):
    # Quasi-steady piston theory makes the typical section a constant-coefficient system
    # M q̈ + C(V) q̇ + K(V) q = 0. Its characteristic quartic a4 p⁴ + … + a0 loses stability
    # where the Hurwitz determinant a3 a2 a1 − a4 a1² − a0 a3² vanishes (Routh 1877): the
    # closed-form flutter boundary, independent of the eigen-solver and its branch tracking.
    s, _ = _typical_section(a=-0.2, e=0.1, mu=50.0, r2=0.25, sigma=0.5)
    strips = rigid_strips([1.0], [1.0], [[1.0, 0.2]], [[0.0, 1.0]])
    ps = PistonStrips(strips)
    mach, rho = 3.0, 1.0

    def hurwitz(V):
        Q0 = ps.gaf(0.0, V, rho, mach).real
        C = -(ps.gaf(1.0, V, rho, mach).imag)
        K = s.stiffness - Q0
        P = [[np.array([s.mass[i, j], C[i, j], K[i, j]]) for j in range(2)] for i in range(2)]
        c = np.polysub(np.polymul(P[0][0], P[1][1]), np.polymul(P[0][1], P[1][0]))
        a4, a3, a2, a1, a0 = c
        return a3 * a2 * a1 - a4 * a1**2 - a0 * a3**2

    V = np.linspace(0.2, 30.0, 150)
    res = pk_sweep(s, lambda w, v: ps.gaf(w, v, rho, mach), V, density=rho)
    h = np.array([hurwitz(v) for v in V])
    i = int(np.argmax(h <= 0))
    assert i > 0
    v_rh = brentq(hurwitz, V[i - 1], V[i], xtol=1e-12)
    assert res.flutter.speed == pytest.approx(v_rh, rel=1e-6)
    validation("piston-theory typical section flutter", "Routh–Hurwitz boundary",
               abs(res.flutter.speed / v_rh - 1), "1e-6")


def test_rigid_chord_fit_is_exact_for_linear_modes():
    h = np.array([[0.3, -1.0], [0.1, 0.5]])
    al = np.array([[0.02, 0.4], [-0.1, 0.0]])
    st = rigid_strips([0.5, 0.5], [0.2, 0.1], h, al, n_gauss=6)
    hh, aa = st.rigid_chord()
    np.testing.assert_allclose(hh, h, atol=1e-14)
    np.testing.assert_allclose(aa, al, atol=1e-14)


def test_bad_inputs_of_the_aerodynamics_and_solver():
    _, strips = _typical_section()
    with pytest.raises(ConfigError, match="subsonic"):
        TheodorsenStrips(strips).gaf(1.0, 1.0, 1.0, 1.2)
    with pytest.raises(ConfigError, match="Mach > 1"):
        PistonStrips(strips, "van-dyke").gaf(1.0, 1.0, 1.0, 0.9)
    with pytest.raises(ConfigError, match="form"):
        PistonStrips(strips, "third-order")
    s, _ = _typical_section()
    with pytest.raises(ConfigError, match="ascending"):
        pk_sweep(s, lambda w, v: np.zeros((2, 2)), [2.0, 1.0], density=1.0)
    with pytest.raises(ConfigError, match="START:STOP:COUNT"):  # the sweep's grammar
        thickness_grid("2mm:3mm")
    with pytest.raises(ConfigError, match="positive, increasing"):
        thickness_grid("3mm:2mm:4")
    np.testing.assert_allclose(thickness_grid("1mm,2mm"), [1e-3, 2e-3])
    np.testing.assert_allclose(thickness_grid("1 mm:3 mm:3"), [1e-3, 2e-3, 3e-3])
    assert required_thickness([1, 2, 3], [10, 20, 30], 25.0) == pytest.approx(2.5)
    assert required_thickness([1, 2, 3], [10, 20, 30], 40.0) is None
    assert required_thickness([1, 2, 3], [10, 20, np.inf], 25.0) == 3.0  # no closer bracket


def test_in_vacuo_refuses_a_stiffness_that_is_not_positive_semidefinite():
    # M = I, K = diag(4, −9): M⁻¹K has ω² = 4 and −9 rad²/s²; the second is no mode at all
    # (√|−9| = 3 rad/s would hide it)
    bad = ModalStructure(np.eye(2), np.diag([4.0, -9.0]), np.zeros((2, 2)), ("flap", "torsion"))
    with pytest.raises(ConfigError, match=r"ModalStructure\.stiffness: not positive "
                                          r"semi-definite: .*ω² = -9 rad²/s² < 0"):
        bad.in_vacuo()
    with pytest.raises(ConfigError, match="not positive semi-definite"):
        pk_sweep(bad, lambda w, v: np.zeros((2, 2)), [1.0, 2.0], density=1.0)
    # round-off about a rigid mode (|ω²| ≤ 1e-8 of the largest) is 0 rad/s; M = diag(2, 1),
    # K = diag(8, 9) gives ω = √(8/2), √9 = 2, 3 rad/s
    rigid = ModalStructure(np.eye(2), np.diag([-1e-12, 4.0]), np.zeros((2, 2)), ("r", "f"))
    np.testing.assert_allclose(rigid.in_vacuo(), [0.0, 2.0], atol=1e-15)
    ok = ModalStructure(np.diag([2.0, 1.0]), np.diag([8.0, 9.0]), np.zeros((2, 2)), ("a", "b"))
    np.testing.assert_allclose(ok.in_vacuo(), [2.0, 3.0], rtol=1e-14)


# ------------------------------------------------------------------------------ the FE fin


@pytest.fixture(scope="module")
def case():
    from flexrocket import load_case

    return load_case("examples/sounding_rocket.toml")


def test_fin_strips_carry_the_fe_modes(case):
    model = case.model()
    fm = fin_flutter_model(model, case.vehicle, 0, n_modes=4)
    # the first mode is the fin's flap, the second its torsion (identified from the FE shapes)
    assert fm.structure.names[0].endswith("fin-flap")
    assert fm.structure.names[1].endswith("fin-torsion")
    np.testing.assert_allclose(np.diag(fm.structure.stiffness),
                               (2 * np.pi * fm.frequencies_hz) ** 2)
    h, alpha = fm.strips.rigid_chord()
    # flap: plunge grows from root to tip; w at the root strip is small against the tip's
    assert abs(h[-1, 0]) > 5 * abs(h[0, 0])
    # the strips' w at the tip strip's Gauss points agrees with the nearest FE node there
    fins = model.metadata["fins"][0]
    tip = fins.coords[np.searchsorted(fins.node_ids, fins.grid[-1])]  # the tip row
    e_t = np.array([0.0, 0.0, 1.0])  # fin 1 along +y: normal +z
    rows = [np.nonzero((model.dofs[:, 0] == n) & (model.dofs[:, 1] == 3))[0][0]
            for n in fins.grid[-1]]
    from flexrocket.fem.modal import clamped_modes, fin_root_dofs

    modes = clamped_modes(model, ~fin_root_dofs(model, "fin-1"), 4)
    w_tip_nodes = modes.shapes[rows, 0] * e_t[2]
    sign = np.sign(w_tip_nodes[np.argmax(np.abs(w_tip_nodes))])
    assert sign * np.max(np.abs(fm.strips.w[-1, :, 0])) == pytest.approx(
        sign * np.max(np.abs(w_tip_nodes)), rel=0.15)  # the last strip's centre is 1/48 inboard
    assert tip.shape[1] == 3


def test_fin_flutter_converges_with_modes(case):
    model = case.with_fin_thickness(2e-3).model()
    v = [flutter_at_altitude(fin_flutter_model(model, case.vehicle, 0, n_modes=n), 0.0,
                             method="modal").sweep.flutter.speed for n in (2, 4, 6)]
    assert v[1] == pytest.approx(v[2], rel=0.01)
    assert v[0] == pytest.approx(v[2], rel=0.03)


def test_fin_flutter_converges_with_the_mesh(case):
    # fin meshes of 8×4, 12×8 and 16×10 shells: flutter speed of the 2 mm fin at sea level
    v = []
    for nc, ns in ((8, 4), (12, 8), (16, 10)):
        veh = replace(case.vehicle, fins=tuple(replace(f, thickness=2e-3)
                                               for f in case.vehicle.fins),
                      mesh=replace(case.vehicle.mesh, fin_chordwise=nc, fin_spanwise=ns))
        fm = fin_flutter_model(mesh_vehicle(veh), veh, 0, n_modes=4)
        v.append(flutter_at_altitude(fm, 0.0, method="modal").sweep.flutter.speed)
    assert abs(v[2] - v[1]) < abs(v[1] - v[0])
    assert v[1] == pytest.approx(v[2], rel=0.03)


def test_fin_flutter_trends(case):
    thin = case.with_fin_thickness(1.5e-3).flutter(method="both")[0]
    thick = case.with_fin_thickness(2.0e-3).flutter(method="both")[0]
    assert thin.modal_speed < thick.modal_speed
    assert thin.tn4197_speed < thick.tn4197_speed
    # TN 4197 scales as t^{3/2} exactly
    assert thick.tn4197_speed / thin.tn4197_speed == pytest.approx((2 / 1.5) ** 1.5, rel=1e-9)
    hi = case.with_fin_thickness(1.5e-3).flutter(method="modal", altitude=6000.0)[0]
    assert hi.sweep.flutter.dynamic_pressure < thin.sweep.flutter.dynamic_pressure * 1.2


def test_flutter_cli_json_keys(case, capsys, tmp_path):
    rc = main(["flutter", "examples/sounding_rocket.toml", "--thickness", "1.5mm:2.5mm:3",
               "--out", str(tmp_path), "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    e = out["fin_sets"][0]
    for k in ("flutter_speed_mps", "flutter_q_pa", "flutter_frequency_hz",
              "divergence_speed_mps"):
        assert k in e and k in e["modal"] and k in e["tn4197"]
    assert e["tn4197"]["flutter_speed_mps"] == pytest.approx(343.2, rel=2e-3)
    th = out["thickness"]
    assert len(th["thickness_m"]) == 3 and th["modal_flutter_speed_mps"][0][0] > 0
    assert (tmp_path / "flutter.nc").exists() and (tmp_path / "flutter_vg_set1.png").exists()
    assert (tmp_path / "flutter_thickness.png").stat().st_size > 0
    assert main(["flutter", "examples/sounding_rocket.toml", "--altitude", "0",
                 "--along-flight"]) == 2
    assert main(["flutter", "examples/sounding_rocket.toml", "--thickness", "x"]) == 2


def test_flutter_margins_along_the_ascent(case):
    from flexrocket.aeroelastic.study import governing_minimum

    flight = case.fly()
    margins = case.flutter_margins(flight, method="tn4197")
    best = governing_minimum(margins)
    ds = flight.dataset
    v = np.asarray(ds["airspeed_mps"])
    i = int(np.nanargmin(margins[0].margins["tn4197"]))
    # the margin is V_f(h(t)) / V(t) with TN 4197 at the flight's own pressure and a
    from flexrocket.aero.atmosphere import standard_atmosphere

    atm = standard_atmosphere(float(ds["altitude_m"][i]))
    fin = FinPlanform(0.30, 0.12, 0.15, 0.003)
    vf = tn4197_flutter_speed(fin, case.vehicle.fins[0].material.G, float(atm.pressure),
                              float(atm.speed_of_sound))
    assert best["value"] == pytest.approx(vf / v[i], rel=1e-9)
    assert best["time_s"] == pytest.approx(float(ds["time"][i]))
    assert best["mach"] > 1.0
    assert best["flutter_q_pa"] / best["q_pa"] == pytest.approx(best["value"] ** 2, rel=1e-9)


def test_margins_along_a_flight_refuse_an_unknown_method(case):
    # a misspelt method gave no margins at all (silently); it must name the allowed ones
    from flexrocket.aeroelastic.analysis import margins_along_flight
    from flexrocket.aeroelastic.finmodel import tn4197_fin_model

    fm = tn4197_fin_model(case.vehicle, 0)
    with pytest.raises(ConfigError, match=r"flutter method: expected one of \('tn4197', "
                                          r"'modal', 'both'\), got 'modl'"):
        margins_along_flight(fm, [0.0, 1.0], [0.0, 10.0], [100.0, 200.0], method="modl")
    ok = margins_along_flight(fm, [0.0, 1.0], [0.0, 10.0], [100.0, 200.0], method="tn4197")
    assert set(ok.margins) == {"tn4197"}


def test_flutter_of_a_model_whose_fins_disagree_with_the_vehicle(case):
    model = case.model()
    veh = replace(case.vehicle, fins=tuple(replace(f, span=0.05) for f in case.vehicle.fins))
    with pytest.raises(FlexrocketError, match="disagree"):
        fin_flutter_model(model, veh, 0)


def test_transonic_models_are_flagged(case):
    from flexrocket.aeroelastic.study import FlutterOptions

    c = case.with_fin_thickness(2.5e-3)
    strip = c.flutter(method="modal")[0].as_dict()["modal"]
    blend = c.flutter(method="modal", options=FlutterOptions(transonic="blend"))[0]
    assert strip["transonic"] is True and 0.8 <= strip["flutter_mach"] <= 1.2
    # strip theory through the band (quarter-chord lift) flutters before the blend does
    assert blend.modal_speed is None or blend.modal_speed > strip["flutter_speed_mps"]
    with pytest.raises(ConfigError, match="transonic"):
        c.flutter(method="modal", options=FlutterOptions(transonic="cfd"))


def _k_method_flutter(structure, theodorsen_strips, rho):
    """The k (V–g) method (Smilg & Wasserman 1942; Bisplinghoff, Ashley & Halfman §9-6): for
    harmonic motion at reduced frequency k, Q = ρ ω² Ã(k), so K(1 + ig) q = ω² (M + ρÃ) q is
    one eigenproblem per k; flutter is where a root's g changes sign. Independent of the p–k
    iteration and of its branch tracking; exact where g = 0."""
    b = float(theodorsen_strips.strips.semichord.mean())
    K, M = structure.stiffness, structure.mass
    V, g = [], []
    for k in np.geomspace(0.01, 5.0, 1500):
        lam = np.linalg.eigvals(np.linalg.solve(K, M + theodorsen_strips.gaf(1.0, b / k, rho)))
        lam = lam[np.argsort(-lam.real)]
        with np.errstate(invalid="ignore"):
            V.append(b / k / np.sqrt(lam.real))
        g.append(lam.imag / lam.real)
    V, g = np.array(V), np.array(g)
    cross = np.nonzero(np.sign(g[:-1]) != np.sign(g[1:]))
    v = V[cross] + (V[cross[0] + 1, cross[1]] - V[cross]) * (-g[cross]) / (
        g[cross[0] + 1, cross[1]] - g[cross])
    return float(np.nanmin(v))


@pytest.mark.parametrize("thickness", [0.5e-3, 2e-3])
def test_fe_fin_pk_agrees_with_the_k_method(case, thickness, validation):
    fm = fin_flutter_model(case.with_fin_thickness(thickness).model(), case.vehicle, 0,
                           damping_ratio=0.0)
    th = TheodorsenStrips(fm.strips)
    res = pk_sweep(fm.structure, lambda w, v: th.gaf(w, v, 1.225), np.linspace(5, 600, 200),
                   density=1.225)
    vk = _k_method_flutter(fm.structure, th, 1.225)
    assert res.flutter.speed == pytest.approx(vk, rel=1e-4)
    validation(f"FE fin flutter, p–k, {thickness * 1e3:g} mm", "k (V–g) method, same fin",
               abs(res.flutter.speed / vk - 1), "1e-4")


def test_flutter_figures_take_their_format_from_the_suffix(case, tmp_path):
    # The file signatures: SVG is XML with an <svg> root (W3C SVG 1.1 §5.1), PDF opens with
    # "%PDF-" (ISO 32000-1 §7.5.2), PNG with the 8 bytes 89 50 4E 47 0D 0A 1A 0A (RFC 2083 §3.1).
    from flexrocket.aeroelastic.analysis import FlightMargins
    from flexrocket.results.flutterplot import plot_margins, plot_thickness, plot_vg

    r = case.flutter(method="modal")[0]
    study = case.flutter_thickness([1.5e-3, 2.5e-3], method="tn4197")
    t = np.array([0.0, 1.0, 2.0])
    margins = [FlightMargins(fin_set=1, time=t, altitude=100 * t, airspeed=100 + t, mach=0.3 + t,
                             margins={"tn4197": np.array([3.0, 2.0, 1.5])},
                             flutter_speed={"tn4197": np.full(3, 300.0)})]
    plot_vg(r, tmp_path / "vg.svg")
    plot_margins(margins, tmp_path / "margins.pdf")
    plot_thickness(study, tmp_path / "thickness.svg")
    plot_thickness(study, tmp_path / "thickness.png")
    assert b"<svg" in (tmp_path / "vg.svg").read_bytes()[:500]
    assert (tmp_path / "margins.pdf").read_bytes()[:5] == b"%PDF-"
    assert b"<svg" in (tmp_path / "thickness.svg").read_bytes()[:500]
    assert (tmp_path / "thickness.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_flutter_dataset_margins_share_one_time_axis():
    # flight_margins evaluates every fin set on the flight's own samples, so the sets share
    # time, altitude, airspeed and q = ½ρV² (here ½ · 1.2 · 100² = 6000 Pa at t = 0); margins of
    # different flights cannot go on one ``time`` axis and are refused, naming the field.
    from flexrocket.aeroelastic.analysis import FlightMargins
    from flexrocket.results.flutterdata import flutter_dataset

    def margins(k, t, margin):
        return FlightMargins(fin_set=k, time=t, altitude=100 * t, airspeed=100 + t,
                             mach=0.3 + 0 * t, margins={"tn4197": margin + 0 * t},
                             flutter_speed={"tn4197": 300 + 0 * t}, density=1.2 + 0 * t)

    t = np.array([0.0, 1.0, 2.0])
    ds = flutter_dataset([], [margins(1, t, 3.0), margins(2, t, 2.0)])
    np.testing.assert_allclose(ds["time"], t, rtol=0, atol=0)
    np.testing.assert_allclose(ds["dynamic_pressure_pa"][0], 6000.0, rtol=1e-12)
    np.testing.assert_allclose(ds["margin_tn4197_set1"], 3.0, rtol=1e-12)
    np.testing.assert_allclose(ds["margin_tn4197_set2"], 2.0, rtol=1e-12)
    with pytest.raises(ConfigError, match="fin set 2's time differs from fin set 1's"):
        flutter_dataset([], [margins(1, t, 3.0), margins(2, t + 0.5, 2.0)])
    with pytest.raises(ConfigError, match="fin set 2's time differs"):
        flutter_dataset([], [margins(1, t, 3.0), margins(2, t[:2], 2.0)])
