"""The built-in semi-empirical estimator against closed forms, OpenRocket's unit tests, RocketPy
and the Missile DATCOM fixture.

References: TD = S. Niskanen, OpenRocket technical documentation (13.05, 2013); OpenRocket's
``FinSetCalcTest.java`` and ``BarrowmanCalculatorTest.java`` (Estes Alpha III numbers);
RocketPy 1.13 (``Rocket.total_lift_coeff_der``, ``Rocket.cp_position``); the DATCOM REV 3/99
listing in ``tests/data/datcom`` (see ``tests/data/SOURCES.md``).
"""

from __future__ import annotations

import math
import re
import warnings
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from rocketpy import Rocket
from scipy import integrate

from flexrocket.aero import estimator
from flexrocket.aero.atmosphere import standard_atmosphere
from flexrocket.aero.datcom import read_for006
from flexrocket.aero.datcom_convert import to_aero_table, vehicle_from_case
from flexrocket.aero.drag import (
    base_drag_coefficient,
    nose_pressure_drag,
    skin_friction_coefficient,
    stagnation_drag_coefficient,
)
from flexrocket.aero.estimator import (
    MACH_BLEND,
    body_carryover,
    estimate,
    fin_cn_alpha,
    fin_cp_fraction,
    fin_geometry,
    nose_properties,
)
from flexrocket.aero.table import AeroTable
from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.errors import ConfigError
from flexrocket.geometry import BodySection, FinSet, NoseCone, Vehicle, mass_properties
from flexrocket.materials import LIBRARY

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
SEA_LEVEL = {"density": 1.225, "dynamic_viscosity": 1.789e-5, "speed_of_sound": 340.294}
BALSA = LIBRARY["balsa"]
ALU = LIBRARY["aluminium-6061-t6"]


@pytest.fixture(scope="module")
def example() -> Vehicle:
    return load_vehicle(EXAMPLE)


def alpha_iii(n_fins: int = 3) -> Vehicle:
    """OpenRocket's TestRockets.makeEstesAlphaIII as far as aerodynamics goes: 0.07 m ogive on a
    0.024 m tube, trapezoidal fins (root 0.05, tip 0.03, sweep 0.02, span 0.05) at 0.22 m."""
    nose = NoseCone("tangent-ogive", 0.07, 0.001, BALSA, 0.012)
    body = (BodySection("tube", 0.20, 0.024, 0.0005, BALSA),)
    fins = (FinSet(n_fins, 0.05, 0.03, 0.05, 0.02, 0.003, 0.22, 0.0, BALSA),)
    return Vehicle("estes-alpha-iii", nose, body, fins=fins)


# ---------------------------------------------------------------------------------------------
# Barrowman / OpenRocket exact numbers
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("n_fins, expected", [(3, 24.146933), (4, 32.195911)])
def test_alpha_iii_fin_set_cn_alpha_matches_openrocket(n_fins, expected, validation):
    # OpenRocket FinSetCalcTest.test3Fin/test4Fin at Mach 0.3, A_ref = π·0.012²: TD eq. 3.40
    # with β = √(1 − 0.3²), the classical interference 1 + r/(s + r) at r = 0.012 m (TD eq. 3.56)
    # and N/2 (TD eq. 3.53); N ≤ 4 so no fin-fin factor.
    v = alpha_iii(n_fins)
    e = estimate(v, [0.3], moment_reference=0.15, **SEA_LEVEL)
    assert e.total.reference_area == pytest.approx(math.pi * 0.012**2, rel=1e-15)
    cna_set = float(e.fins[0]("cn_alpha", 0.3)) * n_fins / 2
    assert cna_set == pytest.approx(expected, rel=1e-7)
    validation(f"estimator: Estes Alpha III {n_fins}-fin C_Nα", "OpenRocket FinSetCalcTest",
               cna_set / expected - 1, "1e-7")
    # the total adds the nose's 2 (the tube carries no potential lift, Barrowman)
    assert float(e.total("cn_alpha", 0.3)) == pytest.approx(expected + 2.0, rel=1e-7)


def test_alpha_iii_fin_cp_exact_and_openrocket_strips():
    fin = alpha_iii().fins[0]
    exact = fin_geometry(fin, 0.012)
    # Barrowman's closed form (TD eq. 3.34): (0.02/3)(0.11/0.08) + (1/6)(0.0049/0.08)
    assert exact.barrowman_cp == pytest.approx(0.019375, rel=1e-12)
    # OpenRocket's FinSetCalcTest value 0.0193484 m is its 48-strip rectangle-rule MAC
    strips = fin_geometry(fin, 0.012, divisions=48)
    assert strips.barrowman_cp == pytest.approx(0.0193484, abs=5e-8)
    # the estimator uses the closed form: cp station = 0.22 + 0.019375 at Mach 0.3 (< 0.5)
    e = estimate(alpha_iii(), [0.3], moment_reference=0.15, **SEA_LEVEL)
    assert float(e.fins[0]("cp", 0.3)) == pytest.approx(0.239375, rel=1e-12)


def test_alpha_iii_nose_and_total_cp():
    v = alpha_iii()
    e = estimate(v, [0.3], moment_reference=0.15, **SEA_LEVEL)
    assert float(e.body("cn_alpha", 0.3)) == pytest.approx(2.0, rel=1e-14)
    # tangent ogive L = 0.07, R = 0.012: x_cp = L − V/A_base with the closed-form volume
    cp_nose = float(e.body("cp", 0.3))
    assert cp_nose == pytest.approx(0.03235471646, rel=1e-9)
    assert cp_nose == pytest.approx(0.03235, abs=5e-6)  # OpenRocket's test prints 4 digits
    # whole vehicle (TD eq. 3.29): (2·0.0323547 + 24.1469337·0.239375)/26.1469337
    cp_total = float(e.total("cp", 0.3))
    assert cp_total == pytest.approx(0.22353985194, rel=1e-9)
    # OpenRocket's BarrowmanCalculatorTest.testCPSimpleDry expects the same sum with its
    # 48-strip fin cp 0.0193484; the 2.66e-5 m fin-cp difference moves the total by 2.5e-5 m.
    or_cp = (2 * 0.03235 + 24.146933 * (0.22 + 0.0193484)) / (2 + 24.146933)
    assert cp_total == pytest.approx(or_cp, abs=3e-5)


NOSE_CASES = [
    ("conical", None, lambda L: 2.0 * L / 3.0),
    ("tangent-ogive", None, None),
    ("von-karman", None, lambda L: L / 2.0),
    ("haack", 1.0 / 3.0, lambda L: 7.0 * L / 16.0),
    ("elliptical", None, lambda L: L / 3.0),
]


@pytest.mark.parametrize("shape, c, closed", NOSE_CASES)
def test_nose_cp_and_volume_closed_forms(shape, c, closed):
    L, R = 0.55, 0.076
    nose = NoseCone(shape, L, 0.002, ALU, R, shape_parameter=c)
    props = nose_properties(nose)
    v_num, _ = integrate.quad(lambda x: math.pi * float(nose.outer_radius(x)) ** 2, 0.0, L,
                              epsabs=0.0, epsrel=1e-13, limit=500)  # fmt: skip
    assert props.volume == pytest.approx(v_num, rel=1e-9)
    assert props.cp == pytest.approx(L - v_num / (math.pi * R * R), rel=1e-9)  # TD eq. 3.28
    if closed is not None:
        assert props.cp == pytest.approx(closed(L), rel=1e-12)
    # nose C_Nα = 2 A_base/A_ref (TD eq. 3.19) on a vehicle whose reference is the nose base
    v = Vehicle("n", nose, (BodySection("b", 1.0, 2 * R, 0.002, ALU),))
    e = estimate(v, [0.5], moment_reference=0.5, **SEA_LEVEL)
    assert float(e.body("cn_alpha", 0.5)) == pytest.approx(2.0, rel=1e-14)
    assert float(e.body("cp", 0.5)) == pytest.approx(props.cp, rel=1e-14)


def test_nose_base_smaller_than_reference_and_boat_tail():
    # C_Nα = 2 (A_aft − A_fore)/A_ref for each piece (TD eq. 3.19); a diameter step is a
    # zero-length transition; a conical boat tail's cp is L(2r₂ + r₁)/(3(r₁ + r₂)) aft of its
    # fore end (TD eq. 3.28 for a frustum).
    from flexrocket.geometry import BoatTail

    nose = NoseCone("conical", 0.3, 0.002, ALU, 0.04)
    body = (BodySection("a", 0.5, 0.08, 0.002, ALU), BodySection("b", 0.8, 0.10, 0.002, ALU))
    bt = BoatTail(0.1, 0.07, 0.002, ALU)
    v = Vehicle("steps", nose, body, boattail=bt)
    e = estimate(v, [0.3], moment_reference=0.8, **SEA_LEVEL)
    a_ref = math.pi * 0.05**2
    pieces = [
        (2 * math.pi * 0.04**2 / a_ref, 0.2),
        (2 * math.pi * (0.05**2 - 0.04**2) / a_ref, 0.8),
        (2 * math.pi * (0.035**2 - 0.05**2) / a_ref, 1.6 + 0.1 * (2 * 0.035 + 0.05)
         / (3 * (0.05 + 0.035))),
    ]  # fmt: skip
    cna = sum(p[0] for p in pieces)
    cp = sum(p[0] * p[1] for p in pieces) / cna
    assert float(e.body("cn_alpha", 0.3)) == pytest.approx(cna, rel=1e-12)
    assert float(e.body("cp", 0.3)) == pytest.approx(cp, rel=1e-12)


# ---------------------------------------------------------------------------------------------
# Supersonic and transonic fin normal force
# ---------------------------------------------------------------------------------------------
def test_supersonic_fin_tends_to_ackeret_for_high_aspect_ratio():
    # a 10 m × 0.1 m plate (two-panel aspect ratio 200), referenced to its own area
    fin = FinSet(4, 0.1, 0.1, 10.0, 0.0, 0.001, 0.0, 0.0, ALU)
    g = fin_geometry(fin, 0.05)
    for mach in (1.5, 2.0, 3.0, 5.0):
        beta = math.sqrt(mach * mach - 1.0)
        cna = float(fin_cn_alpha(g, mach, g.area))
        # linear theory with the tip Mach-cone loss, exactly
        assert cna == pytest.approx(4.0 / beta * (1.0 - 1.0 / (2.0 * beta * 200.0)), rel=1e-12)
        assert cna == pytest.approx(4.0 / beta, rel=5e-3)  # → 4/β per unit planform area


def test_fin_cn_alpha_subsonic_high_aspect_ratio_is_prandtl_glauert_2pi():
    fin = FinSet(4, 0.1, 0.1, 10.0, 0.0, 0.001, 0.0, 0.0, ALU)
    g = fin_geometry(fin, 0.05)
    ar = 200.0
    for mach in (0.0, 0.5, 0.8):
        beta = math.sqrt(1.0 - mach * mach)
        cna = float(fin_cn_alpha(g, mach, g.area))
        # TD eq. 3.40 in Diederich's form for an unswept rectangle, 2πA/(2 + √(4 + (βA)²)) …
        assert cna == pytest.approx(2 * math.pi * ar / (2 + math.sqrt(4 + (beta * ar) ** 2)),
                                    rel=1e-12)
        # … → 2π/β per unit area as A → ∞ (here within 2/(βA) ≤ 1.7 %)
        assert cna == pytest.approx(2 * math.pi / beta, rel=2.0 / (beta * ar))


@pytest.mark.parametrize("span", [0.15, 0.05, 0.4])
def test_transonic_blend_is_continuous_in_value_and_slope(example, span):
    f0 = example.fins[0]
    fin = FinSet(4, f0.root_chord, f0.tip_chord, span, f0.sweep, f0.thickness, f0.position,
                 0.0, ALU)  # fmt: skip
    g = fin_geometry(fin, 0.076)
    a_ref = example.reference_area

    def f(m):
        return float(fin_cn_alpha(g, m, a_ref))

    h = 1e-6
    for m0 in MACH_BLEND:
        left, right = f(m0 - 1e-12), f(m0 + 1e-12)
        assert right == pytest.approx(left, rel=1e-9, abs=1e-12)
        d_left = (f(m0) - f(m0 - h)) / h
        d_right = (f(m0 + h) - f(m0)) / h
        assert d_right == pytest.approx(d_left, rel=1e-3, abs=1e-4)
    # no kink anywhere: the slope on a fine grid changes smoothly, and β stays finite
    mach = np.linspace(0.5, 2.5, 20001)
    y = fin_cn_alpha(g, mach, a_ref)
    assert np.all(np.isfinite(y)) and np.all(y > 0)
    slope = np.diff(y) / np.diff(mach)
    assert np.max(np.abs(np.diff(slope))) < 0.05 * np.max(np.abs(slope))


def test_fin_cp_fraction_blend_matches_openrocket_polynomial():
    # TD eqs. 3.35–3.36: 25 % MAC below M 0.5, Fleeman above M 2, quintic between; OpenRocket's
    # FinSetCalc.calculatePoly hard-codes the quintic's coefficients (rounded), reproduced here.
    for ar in (1.0, 1.4286, 2.0, 4.0):
        denom = (1 - 3.4641 * ar) ** 2
        poly = np.array([
            9.16049 * (-0.588838 + ar) * (-0.20624 + ar),
            -31.6049 * (-0.705375 + ar) * (-0.198476 + ar),
            55.3086 * (-0.711482 + ar) * (-0.196772 + ar),
            -39.5062 * (-0.72074 + ar) * (-0.194245 + ar),
            12.8395 * (-0.725688 + ar) * (-0.19292 + ar),
            -1.58025 * (-0.728769 + ar) * (-0.192105 + ar),
        ]) / denom  # fmt: skip
        mach = np.linspace(0.5, 2.0, 31)
        ours = fin_cp_fraction(ar, mach)
        np.testing.assert_allclose(ours, np.polyval(poly[::-1], mach), atol=5e-5)
        assert np.all(fin_cp_fraction(ar, [0.1, 0.3, 0.5]) == 0.25)
        beta = math.sqrt(3.0**2 - 1.0)
        assert float(fin_cp_fraction(ar, 3.0)) == pytest.approx(
            (ar * beta - 0.67) / (2 * ar * beta - 1), rel=1e-12)
        for m0 in (0.5, 2.0):
            h = 1e-6
            a, b, c = fin_cp_fraction(ar, [m0 - h, m0, m0 + h])
            assert (b - a) / h == pytest.approx((c - b) / h, abs=1e-4)  # C¹ at both joins


def test_fin_count_over_four_uses_the_interference_factor(example):
    f0 = example.fins[0]
    e4 = estimate(example, [0.5], moment_reference=2.0, **SEA_LEVEL)
    six = FinSet(6, f0.root_chord, f0.tip_chord, f0.span, f0.sweep, f0.thickness, f0.position,
                 0.0, ALU)  # fmt: skip
    v6 = Vehicle("six", example.nose, example.body, fins=(six,))
    e6 = estimate(v6, [0.5], moment_reference=2.0, **SEA_LEVEL)
    p4, p6 = float(e4.fins[0]("cn_alpha", 0.5)), float(e6.fins[0]("cn_alpha", 0.5))
    assert p6 == pytest.approx(0.913 * p4, rel=1e-12)  # TD eq. 3.54, N_tot = 6
    body = float(e6.body("cn_alpha", 0.5))
    assert float(e6.total("cn_alpha", 0.5)) == pytest.approx(body + 3 * p6, rel=1e-12)


# ---------------------------------------------------------------------------------------------
# Side by side with RocketPy (Barrowman as RocketPy implements it)
# ---------------------------------------------------------------------------------------------
def rocketpy_rocket(v: Vehicle) -> Rocket:
    fin = v.fins[0]
    r = Rocket(radius=v.reference_diameter / 2, mass=20.0, inertia=(10.0, 10.0, 0.1),
               power_off_drag=0.4, power_on_drag=0.4, center_of_mass_without_motor=2.0,
               coordinate_system_orientation="nose_to_tail")  # fmt: skip
    r.add_nose(length=v.nose.length, kind="von karman", position=0.0)
    r.add_trapezoidal_fins(n=fin.count, root_chord=fin.root_chord, tip_chord=fin.tip_chord,
                           span=fin.span, position=fin.position, sweep_length=fin.sweep)
    r.evaluate_center_of_pressure()
    return r


def test_side_by_side_with_rocketpy(example, validation):
    assert example.nose.shape == "von-karman"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rp = rocketpy_rocket(example)
    mach = np.linspace(0.1, 0.8, 8)
    e = estimate(example, mach, moment_reference=2.0, **SEA_LEVEL)
    rows = []
    for m in mach:
        cna_rp = rp.total_lift_coeff_der.get_value(m)
        cp_rp = rp.cp_position.get_value(m)
        cna, cp = float(e.total("cn_alpha", m)), float(e.total("cp", m))
        rows.append((m, cna / cna_rp - 1.0, cp / cp_rp - 1.0))
    err = np.array(rows)
    # Required: within 5 %. Both codes use the same nose (2, cp at L/2 for von Kármán), the same
    # Diederich/Barrowman fin slope (RocketPy's Diederich form is algebraically TD eq. 3.40), the
    # same 1 + r/(s + r) and N/2, so C_Nα agrees to round-off over Mach 0.1–0.8. The cp agrees
    # exactly up to Mach 0.5 and then moves apart by +0.05 % (M 0.6), +0.19 % (0.7), +0.36 %
    # (0.8): RocketPy keeps the fin cp at Barrowman's quarter-MAC for all Mach, the estimator
    # follows OpenRocket's aft migration above Mach 0.5 (TD eq. 3.36). No difference exceeds 2 %.
    assert np.max(np.abs(err[:, 1])) < 1e-9
    validation("estimator: total C_Nα, Mach 0.1–0.8", "RocketPy 1.13, same vehicle",
               np.max(np.abs(err[:, 1])), "1e-9")
    validation("estimator: cp, Mach 0.1–0.8", "RocketPy 1.13, same vehicle",
               np.max(np.abs(err[:, 2])), "2 %")
    assert np.max(np.abs(err[:, 2])) < 0.02
    assert np.max(np.abs(err[mach <= 0.5, 2])) < 1e-9


# ---------------------------------------------------------------------------------------------
# Against Missile DATCOM (body-tail case of the fixture, Mach 2–4)
# ---------------------------------------------------------------------------------------------
FT = 0.3048


def datcom_vehicle(case) -> Vehicle:
    """The DATCOM geometry from the echoed namelists, in SI
    (`aero.datcom_convert.vehicle_from_case`): ogive nose LNOSE × DNOSE, centre body LCENTR ×
    DCENTR, FINSET1 with SSPAN from the root — exposed span 0.5 ft; DATCOM's printed panel
    area 0.2499 ft² and aspect ratio 1.000 confirm it — root/tip CHORD, leading-edge SWEEP,
    XLE; thickness 2·ZUPPER × MAC, which only enters drag."""
    ax, fs = case.inputs["AXIBOD"], case.inputs["FINSET1"]
    assert ax["TNOSE"] == [1.0] and fs["NPANEL"] == [4.0] and fs["SSPAN"][0] == 0.0
    return vehicle_from_case(case, material=ALU, name="datcom-body-tail")

@pytest.fixture(scope="module")
def datcom(fixtures):
    path = fixtures / "datcom" / "benchmarkDataForMissileDatcomData.dat"
    case = read_for006(path).case("body-fin-1")
    table = to_aero_table(case)
    v = datcom_vehicle(case)
    est = estimate(v, case.mach, moment_reference=table.moment_reference, **SEA_LEVEL)
    # DATCOM's SREF = 0.1963 ft² is π·0.25² rounded; compare forces on DATCOM's area
    scale = est.total.reference_area / table.reference_area
    return case, table, est, scale, path


# Measured (estimator vs DATCOM, α = 0): C_Nα −11.1 %, −5.8 %, −3.3 %, −5.2 % at Mach 2, 3,
# 3.5, 4. What remains is the body (slender-body 2.0 against DATCOM's second-order
# shock-expansion ≈ 2.69) and K_W(B) (Barrowman 1.333 against 1.387); see
# test_datcom_interference_factors.
@pytest.mark.parametrize("i_mach", [0, 1, 2, 3])
def test_datcom_cn_alpha_within_15_percent(datcom, i_mach):
    case, table, est, scale, _ = datcom
    m = case.mach[i_mach]
    ours = float(est.total("cn_alpha", m)) * scale
    ref = float(table("cn_alpha", m))
    assert ours == pytest.approx(ref, rel=0.15)
    assert ours < ref  # the body's slender-body lift is the known low side


@pytest.mark.parametrize("i_mach", [0, 1, 2, 3])
def test_datcom_cp_within_15_percent(datcom, i_mach):
    case, table, est, _, _ = datcom
    m = case.mach[i_mach]
    # cp stations from the nose tip: ours 1.902, 1.714, 1.638, 1.570 m against 1.837, 1.644,
    # 1.567, 1.489 m (3.5–5.4 %, 0.42–0.53 calibres aft: the body's slender-body lift, 2.0
    # against DATCOM's ≈ 2.69, puts too little load forward)
    assert float(est.total("cp", m)) == pytest.approx(float(table("cp", m)), rel=0.15)
    assert 0.0 < float(est.total("cp", m)) - float(table("cp", m)) < 0.6 * 0.1524


def _listing_factors(text: str) -> np.ndarray:
    """K_W(B), K_B(W), XCP-B(W) [calibres from the CG] at α = 0 from each Mach's
    "CARRYOVER INTERFERENCE FACTORS" table of the for006 listing."""
    rows = re.findall(r"CARRYOVER INTERFERENCE FACTORS - FIN SET 1\s+ALPHA.*?\n\s*\n"
                      r"\s*0\.00\s+(\S+)\s+(\S+)\s+\S+\s+\S+\s+\S+\s+(\S+)", text)
    return np.array(rows, dtype=float)


def test_datcom_interference_factors(datcom):
    """The fin panel alone agrees with DATCOM's printed single-panel slope within 3 %, and the
    body carry-over K_B(W) (NACA TR-1307 supersonic planar theory, no afterbody) and its centre
    of pressure agree with the factors the listing prints; K_W(B) is Barrowman's."""
    case, _, est, scale, path = datcom
    text = path.read_text()
    panel = np.radians(1.0) ** -1 * np.array(
        [float(x) for x in re.findall(r"CNA =\s*([0-9.]+)/DEG \(1 PANEL\)", text)])
    assert panel.size == case.mach.size
    v = datcom_vehicle(case)
    fin = v.fins[0]
    g = fin_geometry(fin, v.fin_root_radius(0))
    a_ref = est.total.reference_area
    alone = fin_cn_alpha(g, case.mach, a_ref) * scale
    np.testing.assert_allclose(alone, panel, rtol=0.03)  # −3.0, −2.5, −2.3, −2.0 %
    factors = _listing_factors(text)
    assert factors.shape == (case.mach.size, 3)
    np.testing.assert_allclose(factors[:, 0], 1.3874)
    carry, cp = body_carryover(g, v.length - fin.position, case.mach, a_ref)
    k_bw = carry / fin_cn_alpha(g, case.mach, a_ref)
    # ours 0.1473, 0.0928, 0.0790, 0.0689 against 0.1444, 0.0914, 0.0779, 0.0682
    np.testing.assert_allclose(k_bw, factors[:, 1], rtol=0.025)
    ref = case.reference
    x_cp = (ref.xcg + factors[:, 2] * ref.lref) * FT  # DATCOM: calibres aft of XCG, in ft
    # ours 2c_r/3 (unswept trailing edge); DATCOM's 0.670 c_r also covers the fixture's 1 mm
    # of body behind the root trailing edge (the strip taken to the body end gives 0.66996 c_r)
    np.testing.assert_allclose(fin.position + cp, x_cp, atol=1e-3)
    k_wb = float(est.fins[0]("cn_alpha", 3.0)) / float(fin_cn_alpha(g, 3.0, a_ref)) - k_bw[1]
    assert k_wb == pytest.approx(1 + 0.25 / 0.75, rel=1e-9)  # DATCOM 1.3874


def test_datcom_damping_derivatives(datcom):
    """Pitch damping (quasi-steady fins + slender-body body) and roll damping against DATCOM
    (both about XCG, per q·LREF/2V). Totals: C_Nq +7.3, +0.9, +1.1, −0.7 %; C_mq +6.7, −0.0,
    +0.0, −1.9 %; C_lp +4.9, +4.4, +4.2, +4.6 % at Mach 2, 3, 3.5, 4. The split differs: the
    fins' part (total less DATCOM's printed body-alone C_mq) is −2.5 % at Mach 2 and −18 to
    −24 % at Mach 3–4, and slender-body theory gives the body 1.7–2.3 × DATCOM's; the sum
    agrees better than either part. The α̇ terms are not compared: the estimator's body-only
    apparent-mass values (C_Nα̇ 58.5, C_mα̇ −39.7) differ from DATCOM's 44–48 and −104 to −107,
    which include the fins' downwash lag."""
    case, table, est, scale, _ = datcom
    for name in ("cnq", "cmq", "clp"):
        np.testing.assert_allclose(est.total(name, case.mach) * scale, table(name, case.mach),
                                   rtol=0.08, err_msg=name)


# ---------------------------------------------------------------------------------------------
# Axial force
# ---------------------------------------------------------------------------------------------
def test_axial_force_of_the_example_vehicle(example):
    mach = np.linspace(0.1, 2.0, 96)
    e = estimate(example, mach, moment_reference=2.0, altitude=0.0)
    ca = e.total("ca", mach)
    sub = mach <= 0.8
    # OpenRocket-like subsonic C_A of a smooth 3 m, 0.152 m rocket with a full base
    assert np.all((ca[sub] > 0.3) & (ca[sub] < 0.6))
    # drag rise: the transonic peak is well above the subsonic level, near Mach 1
    peak = mach[np.argmax(ca)]
    assert 0.95 <= peak <= 1.25
    assert ca.max() > 1.2 * float(e.total("ca", 0.5))
    # build-up adds up; each piece is non-negative
    parts = ("friction_body", "friction_fins", "nose_pressure", "base", "steps", "boattail",
             "fin_pressure", "fin_wave")  # fmt: skip
    np.testing.assert_allclose(sum(e.breakdown[p] for p in parts), ca, rtol=1e-12)
    assert all(np.all(e.breakdown[p] >= 0) for p in parts)
    # components sum to the total: body + 4 panels
    np.testing.assert_allclose(e.body("ca", mach) + 4 * e.fins[0]("ca", mach), ca, rtol=1e-12)


def test_skin_friction_trend_and_values():
    re_ = np.logspace(4, 9, 60)
    for mach in (0.0, 0.5, 2.0):
        cf = skin_friction_coefficient(re_, mach)
        assert np.all(np.diff(cf) < 0)  # monotone decreasing with Reynolds number
    # TD eq. 3.78 at Re = 1e7, and the compressibility factors (TD eqs. 3.82–3.83)
    cf0 = 1.0 / (1.5 * math.log(1e7) - 5.6) ** 2
    assert float(skin_friction_coefficient(1e7, 0.0)) == pytest.approx(cf0, rel=1e-14)
    assert float(skin_friction_coefficient(1e7, 0.5)) == pytest.approx(cf0 * 0.975, rel=1e-14)
    assert float(skin_friction_coefficient(1e7, 2.0)) == pytest.approx(
        cf0 / 1.6**0.58, rel=1e-14)
    assert float(skin_friction_coefficient(5e3, 0.0)) == pytest.approx(1.48e-2, rel=1e-14)
    # roughness limit (TD eq. 3.80): 0.032 (ε/L)^0.2 once above the smooth value
    rough = float(skin_friction_coefficient(1e9, 0.0, roughness=60e-6, length=3.0))
    assert rough == pytest.approx(0.032 * (60e-6 / 3.0) ** 0.2, rel=1e-14)
    # through the estimator: a rough surface raises friction drag, higher altitude (lower Re)
    # raises C_f
    v = load_vehicle(EXAMPLE)
    smooth = estimate(v, [0.5], moment_reference=2.0).breakdown["friction_body"][0]
    rougher = estimate(v, [0.5], moment_reference=2.0, roughness=100e-6)
    assert rougher.breakdown["friction_body"][0] > smooth
    high = estimate(v, [0.5], moment_reference=2.0, altitude=15000.0)
    assert high.breakdown["cf"][0] > estimate(v, [0.5], moment_reference=2.0).breakdown["cf"][0]


def test_base_and_stagnation_drag_formulas(example):
    # TD eq. 3.94 (Fleeman): 0.12 + 0.13 M² up to Mach 1, 0.25/M above — continuous at 1
    np.testing.assert_allclose(base_drag_coefficient([0.0, 0.5, 1.0, 2.0, 4.0]),
                               [0.12, 0.1525, 0.25, 0.125, 0.0625], rtol=1e-14)
    assert float(base_drag_coefficient(1.0 + 1e-12)) == pytest.approx(0.25, rel=1e-9)
    # TD eqs. B.1–B.2: 0.85 q_stag/q
    assert float(stagnation_drag_coefficient(0.0)) == pytest.approx(0.85, rel=1e-14)
    assert float(stagnation_drag_coefficient(1.0)) == pytest.approx(
        0.85 * (1 + 0.25 + 0.025), rel=1e-14)
    # in the estimator: full base (aft radius = reference radius) → C_A,base = base coefficient;
    # power on with the default exit (the whole base) removes it
    mach = np.array([0.3, 0.9, 1.5, 2.5])
    e = estimate(example, mach, moment_reference=2.0, power_on=True, **SEA_LEVEL)
    np.testing.assert_allclose(e.breakdown["base"], base_drag_coefficient(mach), rtol=1e-12)
    np.testing.assert_allclose(e.total("ca", mach) - e.total("ca_on", mach),
                               base_drag_coefficient(mach), rtol=1e-12)
    half = estimate(example, mach, moment_reference=2.0, power_on=True,
                    exit_area=0.5 * example.reference_area, **SEA_LEVEL)
    np.testing.assert_allclose(half.total("ca", mach) - half.total("ca_on", mach),
                               0.5 * base_drag_coefficient(mach), rtol=1e-12)
    assert not estimate(example, mach, moment_reference=2.0, **SEA_LEVEL).total.has("ca_on")


def test_nose_wave_drag_against_its_sources():
    # cone of fineness 2: Hoerner's supersonic formula (TD eq. B.4) above Mach 1.3, sin ε at
    # Mach 1 (B.6), continuous through the cubic between
    cone = NoseCone("conical", 0.4, 0.002, ALU, 0.1)
    sin_e = 1.0 / math.sqrt(1.0 + 16.0)
    for m in (1.5, 2.0, 3.0):
        expected = 2.1 * sin_e**2 + 0.5 * sin_e / math.sqrt(m * m - 1.0)
        assert float(nose_pressure_drag(cone, m)) == pytest.approx(expected, rel=1e-14)
    assert float(nose_pressure_drag(cone, 1.0)) == pytest.approx(sin_e, rel=1e-14)
    for m0 in (1.0, 1.3):
        a, b = nose_pressure_drag(cone, [m0 - 1e-9, m0 + 1e-9])
        assert a == pytest.approx(b, rel=1e-6)
    # TD eq. 3.86: 0.8 sin²φ at Mach 0 for the cone's joint angle
    assert float(nose_pressure_drag(cone, 0.0)) == pytest.approx(0.8 * sin_e**2, rel=1e-14)
    # von Kármán of fineness 3 reproduces Stoney's data points unchanged (TD eq. B.7 exponent 1)
    vk = NoseCone("von-karman", 0.6, 0.002, ALU, 0.1)
    np.testing.assert_allclose(nose_pressure_drag(vk, [0.8, 1.0, 1.2, 2.0, 3.0, 4.0]),
                               [0.0, 0.027, 0.081, 0.091, 0.083, 0.083], rtol=1e-12)
    # tangent ogive: the cone of equal length and diameter (TD App. B.4), not zero
    og = NoseCone("tangent-ogive", 0.6, 0.002, ALU, 0.1)
    cone3 = NoseCone("conical", 0.6, 0.002, ALU, 0.1)
    assert float(nose_pressure_drag(og, 2.0)) == pytest.approx(
        float(nose_pressure_drag(cone3, 2.0)), rel=1e-14)
    assert float(nose_pressure_drag(og, 0.0)) == 0.0


# ---------------------------------------------------------------------------------------------
# API, tables, damping, atmosphere, speed
# ---------------------------------------------------------------------------------------------
def test_tables_alpha_axis_and_static_margin(example):
    mach = np.linspace(0.1, 3.0, 30)
    alpha = np.radians(np.linspace(-10.0, 10.0, 21))
    e = estimate(example, mach, alpha=alpha, moment_reference=2.0, **SEA_LEVEL)
    assert isinstance(e.body, AeroTable) and isinstance(e.total, AeroTable)
    assert len(e.fins) == 1 and isinstance(e.fins[0], AeroTable)
    for t in (e.body, e.total, *e.fins):
        assert t.moment_reference == 2.0
        assert t.reference_length == pytest.approx(0.152)
    cn = e.total.coefficients["cn"]
    assert cn.shape == (30, 21)
    np.testing.assert_allclose(cn, -cn[:, ::-1], atol=1e-12)  # odd in α
    # small-α slope equals cn_alpha; body lift adds a sin²α term (TD eq. 3.26)
    small = estimate(example, mach, alpha=[-1e-9, 1e-9], moment_reference=2.0, **SEA_LEVEL)
    slope = small.total.coefficients["cn"][:, 1] / 1e-9
    np.testing.assert_allclose(slope, e.total("cn_alpha", mach), rtol=1e-6)
    a10 = math.radians(10.0)
    body_lift = float(e.body("cn", 0.5, a10)) - float(e.body("cn_alpha", 0.5)) * math.sin(a10)
    nose = nose_properties(example.nose)
    a_plan = nose.planform_area + 0.152 * 2.45
    assert body_lift == pytest.approx(1.1 * a_plan / example.reference_area * math.sin(a10)**2,
                                      rel=1e-9)
    # C_m = −C_N (x_cp − x_m)/d at α → 0
    np.testing.assert_allclose(e.total("cm_alpha", mach),
                               -e.total("cn_alpha", mach) * (e.total("cp", mach) - 2.0) / 0.152,
                               rtol=1e-12)
    sm = e.static_margin(2.0)
    np.testing.assert_allclose(sm, (e.total("cp", mach) - 2.0) / 0.152, rtol=1e-12)
    assert np.all(sm > 1.0)  # the example is statically stable everywhere
    # the default moment reference is the CG of the geometry
    d = estimate(example, [0.5], **SEA_LEVEL)
    assert d.total.moment_reference == pytest.approx(mass_properties(example).cg_station)


def test_damping_derivatives_formulas(example):
    mach = np.array([0.3, 2.0])
    xm, d = 2.0, 0.152
    e = estimate(example, mach, moment_reference=xm, **SEA_LEVEL)
    panel, cp = e.fins[0]("cn_alpha", mach), e.fins[0]("cp", mach)
    cna_set = 2.0 * panel
    dx = (cp - xm) / d
    body = e.body
    np.testing.assert_allclose(e.total("cmq", mach) - body("cmq", mach), -2 * cna_set * dx**2,
                               rtol=1e-12)
    np.testing.assert_allclose(e.total("cnq", mach) - body("cnq", mach), 2 * cna_set * dx,
                               rtol=1e-12)
    # slender body: C_Nq = 4 (A_b/A_ref)(x_b − x_m)/d with a full base at 3.0 m
    np.testing.assert_allclose(body("cnq", mach), 4 * (3.0 - xm) / d, rtol=1e-12)
    assert np.all(e.total("cmq", mach) < 0) and np.all(e.total("clp", mach) < 0)
    # roll damping: four panels, each −2 a ∫c(r+y)² dy/(A_ref d²) with a the panel's own slope
    g = fin_geometry(example.fins[0], 0.076)
    a = fin_cn_alpha(g, mach, example.reference_area) * example.reference_area / g.area
    clp = -2 * a * g.roll_integral / (example.reference_area * d * d)
    np.testing.assert_allclose(e.fins[0]("clp", mach), clp, rtol=1e-12)
    np.testing.assert_allclose(e.total("clp", mach), 4 * clp, rtol=1e-12)
    r, s, cr, ct = 0.076, 0.15, 0.30, 0.12
    integral = (cr + ct) / 2 * r * r * s + (cr + 2 * ct) / 3 * r * s * s + (cr + 3 * ct) / 12 * s**3
    assert g.roll_integral == pytest.approx(integral, rel=1e-14)  # TD eq. 3.70


def test_atmosphere_and_explicit_flow_condition(example):
    st = standard_atmosphere(10000.0)
    mach = np.array([0.5, 1.5])
    e = estimate(example, mach, altitude=10000.0, moment_reference=2.0)
    re_expected = float(st.density) * mach * float(st.speed_of_sound) * 3.0 / float(
        st.dynamic_viscosity)
    np.testing.assert_allclose(e.breakdown["reynolds"], re_expected, rtol=1e-12)
    same = estimate(example, mach, moment_reference=2.0, density=float(st.density),
                    dynamic_viscosity=float(st.dynamic_viscosity),
                    speed_of_sound=float(st.speed_of_sound))
    np.testing.assert_allclose(same.total("ca", mach), e.total("ca", mach), rtol=1e-14)
    with pytest.raises(ConfigError, match="all of density"):
        estimate(example, mach, density=1.0)
    with pytest.raises(ConfigError, match="strictly increasing"):
        estimate(example, [0.5, 0.4], moment_reference=2.0, **SEA_LEVEL)
    with pytest.raises(ConfigError, match="fin_profile"):
        estimate(example, mach, fin_profile="diamond", moment_reference=2.0, **SEA_LEVEL)


def _counting(monkeypatch, names: tuple[str, ...]) -> Counter:
    """Wrap the estimator module's functions ``names`` so that each call is counted."""
    counts: Counter = Counter()

    def wrap(name, fn):
        def counted(*args, **kwargs):
            counts[name] += 1
            return fn(*args, **kwargs)

        return counted

    for name in names:
        monkeypatch.setattr(estimator, name, wrap(name, getattr(estimator, name)))
    return counts


def test_estimate_computes_the_cg_once_per_vehicle(monkeypatch):
    # The default moment reference is the CG, an integration over the whole vehicle (the slow
    # part of a first call, see benchmarks/bench_aero.py): once per vehicle object, then
    # remembered; never when the moment reference is given.
    mach = np.linspace(0.1, 3.0, 60)
    counts = _counting(monkeypatch, ("mass_properties",))
    fresh = load_vehicle(EXAMPLE)
    first = estimate(fresh, mach)
    assert counts["mass_properties"] == 1
    again = estimate(fresh, mach)
    assert counts["mass_properties"] == 1  # the cache answered
    cg = float(mass_properties(fresh).cg_station)
    assert first.total.moment_reference == again.total.moment_reference == pytest.approx(cg)
    assert np.array_equal(again.total.coefficients["cm_alpha"],
                          first.total.coefficients["cm_alpha"])
    other = load_vehicle(EXAMPLE)  # another object: its own first call
    estimate(other, mach)
    assert counts["mass_properties"] == 2
    estimate(load_vehicle(EXAMPLE), mach, moment_reference=2.0)
    assert counts["mass_properties"] == 2


def test_estimate_is_vectorized_over_mach(example, monkeypatch):
    # The per-component formulas run once per estimate (per fin set for the fin ones) on the
    # whole Mach array, so 600 Mach numbers cost the same number of calls as 6: a loop over
    # Mach numbers coming back would multiply them.
    names = ("fin_geometry", "fin_cn_alpha", "fin_cp_fraction", "body_carryover",
             "supersonic_carryover", "skin_friction_coefficient", "nose_pressure_drag",
             "base_drag_coefficient", "stagnation_drag_coefficient")
    counts = _counting(monkeypatch, names)
    calls = {}
    for n in (6, 600):
        counts.clear()
        aero = estimate(example, np.linspace(0.1, 3.0, n), moment_reference=2.0)
        assert aero.total.mach.size == n
        calls[n] = dict(counts)
    assert calls[6] == calls[600]
    n_sets = len(example.fins)
    assert calls[6]["body_carryover"] == calls[6]["supersonic_carryover"] == n_sets
    assert calls[6]["skin_friction_coefficient"] == 1
