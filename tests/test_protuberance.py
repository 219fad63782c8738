"""Launch-lug and rail-button drag (aero.protuberance), against the formulas they follow.

References: the stagnation pressure of a blunt face, 0.85 q_stag/q with q_stag/q = 1 + M²/4 +
M⁴/40 below Mach 1 (Hoerner, *Fluid-Dynamic Drag*, 1965, ch. 16; OpenRocket TD eq. B.1–B.2);
the Colebrook–White friction factor of a pipe, solved here by fixed-point iteration (the
module uses Haaland's explicit form, within 2 % of it: Haaland, J. Fluids Eng. 105, 1983);
OpenRocket's RailButtonCalc table of a button's C_D over its local Mach number.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from flexrocket.aero.protuberance import Protuberance, protuberance_drag
from flexrocket.errors import ConfigError

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"

A_REF = math.pi * 0.05**2
RHO, MU, A_SOUND = 1.225, 1.789e-5, 340.3


def _cd(parts, mach, roughness=None):
    m = np.atleast_1d(np.asarray(mach, dtype=float))
    stag = 0.85 * (1 + m * m / 4 + m**4 / 40)
    base = 0.12 + 0.13 * m * m
    return protuberance_drag(parts, m, stag, base, A_SOUND, MU / RHO, A_REF, roughness)


def _colebrook(re: float, rel_roughness: float) -> float:
    f = 0.02
    for _ in range(100):
        f = (-2.0 * math.log10(rel_roughness / 3.7 + 2.51 / (re * math.sqrt(f)))) ** -2
    return f


def test_a_solid_lug_is_its_annulus_at_the_stagnation_and_base_pressures():
    lug = Protuberance("launch-lug", 1.0, outer_diameter=0.02, length=0.05)
    m = 0.5
    stag, base = 0.85 * (1 + m * m / 4 + m**4 / 40), 0.12 + 0.13 * m * m
    want = 0.7 * (stag + base) * math.pi * 0.01**2 / A_REF
    assert _cd([lug], m)[0] == pytest.approx(want, rel=1e-12)
    two = Protuberance("launch-lug", 1.0, outer_diameter=0.02, length=0.05, count=2)
    assert _cd([two], m)[0] == pytest.approx(2 * want, rel=1e-12)


def test_a_hollow_lug_adds_the_pipe_flow_loss_of_its_bore():
    # bore 8 mm, 60 mm long, at Mach 0.3: f L/d on the bore area; f from Haaland within 2 % of
    # Colebrook-White at this Reynolds number
    d, D, L, m = 0.008, 0.012, 0.06, 0.3
    lug = Protuberance("launch-lug", 1.0, outer_diameter=D, inner_diameter=d, length=L)
    stag, base = 0.85 * (1 + m * m / 4 + m**4 / 40), 0.12 + 0.13 * m * m
    annulus = 0.7 * (stag + base) * math.pi * (D * D - d * d) / 4
    re = m * A_SOUND * d / (MU / RHO)
    f = _colebrook(re, 0.0)
    bore = (_cd([lug], m)[0] * A_REF - annulus) / (math.pi * d * d / 4)
    assert bore == pytest.approx(f * L / d, rel=0.02)
    # a rough bore loses more
    assert _cd([lug], m, roughness=60e-6)[0] > _cd([lug], m)[0]


def test_a_rail_button_in_and_out_of_the_boundary_layer():
    # a 10 mm button 0.1 m aft of the nose tip stands out of the layer (δ ≈ 2.6 mm at Mach
    # 0.5); 3 m aft it is inside a ~45 mm layer and sees half its height's share of the Mach
    m = 0.5
    stag = 0.85 * (1 + m * m / 4 + m**4 / 40)
    area = 0.01 * 0.012 - (0.012 - 0.008) * 0.004
    for x in (0.1, 3.0):
        b = Protuberance("rail-button", x, outer_diameter=0.012, inner_diameter=0.008,
                         height=0.01, inner_height=0.004)
        re_x = m * A_SOUND * x / (MU / RHO)
        delta = 0.37 * x / re_x**0.2
        local = (0.01 - delta / 2) / 0.01 * m if 0.01 > delta else 0.005 / delta * m
        table = np.interp(local, [0.0, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 1.0, 1.6, 2.0, 2.8, 100.0],
                          [1.2, 1.22, 1.25, 1.3, 1.4, 1.5, 1.6, 2.1, 1.5, 1.45, 1.33, 1.33])
        want = stag * table * (local / m) ** 2 * area / A_REF
        assert _cd([b], m)[0] == pytest.approx(want, rel=1e-12)
    near = Protuberance("rail-button", 0.1, outer_diameter=0.012, height=0.01)
    far = Protuberance("rail-button", 3.0, outer_diameter=0.012, height=0.01)
    assert _cd([far], m)[0] < 0.5 * _cd([near], m)[0]  # sheltered by the layer


def test_bad_protuberances_are_refused_naming_the_field():
    with pytest.raises(ConfigError, match="kind: expected one of launch-lug, rail-button, tube"):
        Protuberance("camera", 1.0, outer_diameter=0.02)
    with pytest.raises(ConfigError, match="inner_diameter: expected at most the outer"):
        Protuberance("launch-lug", 1.0, outer_diameter=0.02, inner_diameter=0.03, length=0.1)
    with pytest.raises(ConfigError, match="a launch-lug needs its length"):
        Protuberance("launch-lug", 1.0, outer_diameter=0.02)
    with pytest.raises(ConfigError, match="count: expected an integer >= 1"):
        Protuberance("rail-button", 1.0, outer_diameter=0.02, height=0.01, count=0)


def test_the_case_file_and_the_estimator_carry_them(tmp_path):
    # [[aero.protuberance]] rows reach the estimator's axial force as their own breakdown term
    from flexrocket import load_case
    from flexrocket.aero.estimator import estimate

    text = EXAMPLE.read_text(encoding="utf-8").replace('file = "motors/',
                                                       f'file = "{EXAMPLE.parent}/motors/')
    case_text = text + ('\n[[aero.protuberance]]\nkind = "launch-lug"\nstation = 1.0\n'
                        'outer_diameter = "20 mm"\nlength = "50 mm"\ncount = 2\n')
    path = tmp_path / "lugs.toml"
    path.write_text(case_text, encoding="utf-8")
    case = load_case(path)
    (lug,) = case.spec.aero.protuberances
    assert (lug.kind, lug.outer_diameter, lug.count) == ("launch-lug", 0.02, 2)
    kw = dict(moment_reference=1.0, density=RHO, dynamic_viscosity=MU, speed_of_sound=A_SOUND)
    with_ = estimate(case.vehicle, [0.5], protuberances=(lug,), **kw)
    without = estimate(case.vehicle, [0.5], **kw)
    extra = with_.total.coefficients["ca"][0] - without.total.coefficients["ca"][0]
    assert extra == pytest.approx(float(with_.breakdown["protuberances"][0]), rel=1e-12)
    assert extra == pytest.approx(_cd([lug], 0.5)[0] * A_REF / case.vehicle.reference_area,
                                  rel=1e-12)
    bad = tmp_path / "bad.toml"
    bad.write_text(text + '\n[[aero.protuberance]]\nkind = "lug"\nstation = 1.0\n'
                   'outer_diameter = 0.02\n', encoding="utf-8")
    with pytest.raises(ConfigError, match=r"aero\.protuberance\[0\]"):
        load_case(bad)


def test_tube_fins_lift_like_ring_wings_and_their_geometry():
    # OpenRocket's TubeFinSetCalc: C_Nα = 2 (A'/(1+A')) π² r_i c per tube, A = 2 r_i/c,
    # A' = 2A/π, for every tube whatever its roll angle; cp c/4 aft of the fore end subsonic
    from flexrocket.aero.estimator import fin_cp_fraction
    from flexrocket.aero.protuberance import _tube_geometry, tube_fin_lift, tube_fin_moment2

    tubes = Protuberance("tube-fins", 2.0, outer_diameter=0.05, inner_diameter=0.046,
                         length=0.2, count=6)
    ri, c = 0.023, 0.2
    a = 2 * ri / c
    ap = 2 * a / math.pi
    one = 2 * ap / (1 + ap) * math.pi**2 * ri * c / A_REF
    cna, mom = tube_fin_lift([tubes], np.array([0.3, 3.0]), A_REF, fin_cp_fraction)
    assert cna == pytest.approx([6 * one, 6 * one], rel=1e-12)
    assert mom[0] / cna[0] == pytest.approx(2.0 + 0.25 * c, rel=1e-12)
    # Fleeman's supersonic cp (A β − 0.67)/(2 A β − 1), A β floored at 1 as for the fins
    # (OpenRocket TD eq. 3.36; unfloored, this short tube's cp would lie ahead of its lip)
    ab = max(a * math.sqrt(3.0**2 - 1), 1.0)
    assert mom[1] / cna[1] == pytest.approx(2.0 + c * (ab - 0.67) / (2 * ab - 1), rel=1e-9)
    assert tube_fin_moment2([tubes], np.array([0.3]), A_REF, 1.0, fin_cp_fraction)[0] == \
        pytest.approx(6 * one * (1.0 + 0.25 * c) ** 2, rel=1e-12)
    # the interstice: on each side of the line through the body's centre O and a tube's centre
    # C, the triangle O–T–C (T where the tangent from O touches the tube) less the tube's and
    # the body's sectors in it; against a grid count of that region (one side, 2 M points)
    R, ro = 0.05, 0.025
    wetted, interstice = _tube_geometry(tubes, R)
    d = math.sqrt((R + ro) ** 2 - ro**2)
    th2 = math.asin(ro / (R + ro))  # the angle at O between OC and OT
    O, C = np.array([0.0, 0.0]), np.array([0.0, R + ro])
    T = d * np.array([math.sin(th2), math.cos(th2)])
    xs, ys = np.meshgrid(np.linspace(0, T[0], 1400), np.linspace(0, R + ro, 1400))

    def side(p, q):  # > 0 left of p→q
        return (q[0] - p[0]) * (ys - p[1]) - (q[1] - p[1]) * (xs - p[0])

    tri = (side(O, T) >= 0) & (side(T, C) >= 0) & (side(C, O) >= 0)  # O→T→C anticlockwise
    gap = tri & (np.hypot(xs, ys) > R) & (np.hypot(xs - C[0], ys - C[1]) > ro)
    cell = T[0] / 1399 * (R + ro) / 1399
    assert interstice == pytest.approx(2 * gap.sum() * cell, rel=0.02)
    # wetted: the tube's outside less the arc the body masks
    th1 = 0.5 * math.pi - th2
    assert wetted == pytest.approx(c * 2 * (math.pi - th1) * ro - c * 2 * th2 * R, rel=1e-12)


def test_solid_tube_fins_have_the_ring_wings_zero_bore_limit(tmp_path):
    # inner_diameter = 0 (the schema default): Ribner's ring wing (J. Aeronaut. Sci. 14(9),
    # 1947, eq. 5, as in OpenRocket's TubeFinSetCalc), C_Nα = 2 (A'/(1+A')) π² r_i c with
    # A' = 2A/π = 4 r_i/(π c), is 8π r_i²/(1 + A') → 0 as r_i → 0 while the cp stays within
    # the tube; so the set's C_Nα (cp − x_m)² and its pitch-damping share are 0, not 0/0
    from flexrocket import load_case
    from flexrocket.aero.estimator import estimate, fin_cp_fraction
    from flexrocket.aero.protuberance import tube_fin_moment2

    solid = Protuberance("tube-fins", 2.0, outer_diameter=0.05, length=0.2, count=6)
    m = np.array([0.3, 3.0])
    np.testing.assert_allclose(tube_fin_moment2([solid], m, A_REF, 1.0, fin_cp_fraction),
                               [0.0, 0.0], atol=1e-15)
    # continuous with a bored tube as its bore closes: 6 · 8π r_i²/(1+A') (1 + c/4)² / A_REF
    ri, c = 1e-6, 0.2
    thin = Protuberance("tube-fins", 2.0, outer_diameter=0.05, inner_diameter=2 * ri,
                        length=c, count=6)
    limit = 6 * 8 * math.pi * ri**2 / (1 + 4 * ri / (math.pi * c)) * (1.0 + 0.25 * c) ** 2
    assert tube_fin_moment2([thin], m[:1], A_REF, 1.0, fin_cp_fraction)[0] == \
        pytest.approx(limit / A_REF, rel=1e-9)
    # and alongside a bored set, the sum of the two sets' shares: the bored one's alone
    bored = Protuberance("tube-fins", 2.0, outer_diameter=0.05, inner_diameter=0.046,
                         length=0.2, count=6)
    np.testing.assert_allclose(tube_fin_moment2([solid, bored], m, A_REF, 1.0, fin_cp_fraction),
                               tube_fin_moment2([bored], m, A_REF, 1.0, fin_cp_fraction),
                               rtol=1e-14)
    # in the estimator the body's cmq is finite, the one without the (lift-less) tubes
    text = EXAMPLE.read_text(encoding="utf-8").replace('file = "motors/',
                                                       f'file = "{EXAMPLE.parent}/motors/')
    path = tmp_path / "solid_tubes.toml"
    path.write_text(text + '\n[[aero.protuberance]]\nkind = "tube-fins"\nstation = 2.0\n'
                    'outer_diameter = 0.05\nlength = 0.2\ncount = 6\n', encoding="utf-8")
    case = load_case(path)
    kw = dict(moment_reference=1.0, density=RHO, dynamic_viscosity=MU, speed_of_sound=A_SOUND)
    with_ = estimate(case.vehicle, [0.3, 1.5], protuberances=case.spec.aero.protuberances, **kw)
    without = estimate(case.vehicle, [0.3, 1.5], **kw)
    np.testing.assert_allclose(with_.body.coefficients["cmq"],
                               without.body.coefficients["cmq"], rtol=1e-12)


def test_tube_fins_in_the_estimator(tmp_path):
    # a six-tube set on the example: the body component's C_Nα grows by their lift and its cp
    # moves toward them; the axial force by their drag
    from flexrocket import load_case
    from flexrocket.aero.estimator import estimate

    text = EXAMPLE.read_text(encoding="utf-8").replace('file = "motors/',
                                                       f'file = "{EXAMPLE.parent}/motors/')
    path = tmp_path / "tubes.toml"
    path.write_text(text + '\n[[aero.protuberance]]\nkind = "tube-fins"\nstation = 2.0\n'
                    'outer_diameter = 0.05\ninner_diameter = 0.046\nlength = 0.2\ncount = 6\n',
                    encoding="utf-8")
    case = load_case(path)
    kw = dict(moment_reference=1.0, density=RHO, dynamic_viscosity=MU, speed_of_sound=A_SOUND)
    tubes = case.spec.aero.protuberances
    with_ = estimate(case.vehicle, [0.3, 1.5], protuberances=tubes, **kw)
    without = estimate(case.vehicle, [0.3, 1.5], **kw)
    from flexrocket.aero.estimator import fin_cp_fraction
    from flexrocket.aero.protuberance import tube_fin_lift

    cna_t, mom_t = tube_fin_lift(tubes, np.array([0.3, 1.5]), case.vehicle.reference_area,
                                 fin_cp_fraction)
    b1, b0 = with_.body.coefficients, without.body.coefficients
    np.testing.assert_allclose(b1["cn_alpha"] - b0["cn_alpha"], cna_t, rtol=1e-12)
    np.testing.assert_allclose(b1["cn_alpha"] * b1["cp"] - b0["cn_alpha"] * b0["cp"], mom_t,
                               rtol=1e-9)
    assert np.all(with_.breakdown["protuberances"] > 0)
    assert np.all(with_.total.coefficients["ca"] > without.total.coefficients["ca"])
    s = case.fly(rigid=True).summary  # and the case flies with them
    assert s["reason"] == "apogee"
