"""Thrust curves against the reference facts of the test data (tests/data/SOURCES.md,
"motors/*.eng": totals by the trapezoid rule with a (0, 0) point prepended, as RASP does)."""

from __future__ import annotations

import numpy as np
import pytest

from flexrocket.errors import ConfigError
from flexrocket.propulsion import Motor, ThrustCurve, read_eng, read_thrust_csv


def test_cesaroni_m1670_header_and_totals(fixtures):
    c = read_eng(fixtures / "motors" / "Cesaroni_M1670.eng")
    assert c.designation == "M1670-BS" and c.manufacturer == "CTI"
    assert c.diameter == pytest.approx(0.075) and c.length == pytest.approx(0.757)
    assert c.propellant_mass == pytest.approx(3.101) and c.loaded_mass == pytest.approx(5.231)
    assert c.time.size == 16 and c.time[0] == 0.0  # 15 points and the prepended (0, 0)
    assert c.burn_time == pytest.approx(3.9)
    assert c.max_thrust == pytest.approx(2200.0)
    assert c.total_impulse == pytest.approx(6026.35, abs=0.01)
    assert c.average_thrust == pytest.approx(1545.22, abs=0.01)


def test_aerotech_k828_with_comment_lines(fixtures):
    c = read_eng(fixtures / "motors" / "AeroTech_K828FJ.eng")
    assert c.designation == "K828FJ" and c.delays == "6-10-14-18"
    assert c.time.size == 28 and c.burn_time == pytest.approx(2.5)
    assert c.max_thrust == pytest.approx(1303.79)
    assert c.total_impulse == pytest.approx(2072.10, abs=0.01)
    assert c.average_thrust == pytest.approx(828.84, abs=0.01)


def test_burned_impulse_is_exact_on_the_piecewise_linear_curve(fixtures):
    c = read_eng(fixtures / "motors" / "Cesaroni_M1670.eng")
    t = np.linspace(0, 4.5, 2001)
    # Reference: fine trapezoid integration of the interpolated curve.
    fine = np.linspace(0, 4.5, 450001)
    cum = np.concatenate([[0], np.cumsum(0.5 * np.diff(fine) * (c(fine)[1:] + c(fine)[:-1]))])
    assert np.max(np.abs(c.impulse(t) - np.interp(t, fine, cum))) < 1e-4
    assert c.burned_fraction(0.0) == 0.0 and c.burned_fraction(10.0) == pytest.approx(1.0)
    m = Motor(c, 1.0, propellant_mass=3.101, propellant_station=0.6,
              propellant_inertia=(0.002, 0.15, 0.15))
    # The propellant mass leaving: ∫ ṁ dt = m_p0 (constant effective exhaust velocity).
    flow = m.mass_flow(fine)
    assert np.sum(0.5 * np.diff(fine) * (flow[1:] + flow[:-1])) == pytest.approx(3.101, rel=1e-6)
    assert m.propellant_fraction(c.burn_time) == pytest.approx(0.0, abs=1e-12)


def test_csv_thrust_curve(fixtures):
    c = read_thrust_csv(fixtures / "openrocket" / "rocket_with_elliptical_fins.thrust_source.csv")
    assert c.time[0] == 0.0 and c.total_impulse > 0
    assert np.isnan(c.propellant_mass)


@pytest.mark.parametrize("text, match", [
    ("M1 75 757\n0.1 10\n", r"line 1: expected the RASP header"),
    ("M1 75 757 0 3 5 CTI\n0.1 10\n0.1 20\n", r"line 3: time 0.1 s does not increase"),
    ("M1 75 757 0 3 5 CTI\n0.1 10\nx 20\n", r"line 3: expected two numbers"),
    ("M1 75 757 0 6 5 CTI\n0.1 10\n", r"line 1: header values out of range"),
    ("; only comments\n", r"no RASP header"),
    ("M1 75 757 0 3 5 CTI\n0.1 -10\n0.2 0\n", r"negative thrust"),
])
def test_bad_eng_files_name_the_line(tmp_path, text, match):
    p = tmp_path / "bad.eng"
    p.write_text(text)
    with pytest.raises(ConfigError, match=match) as exc:
        read_eng(p)
    assert "bad.eng" in str(exc.value)


def test_one_data_line_is_a_curve_with_the_implied_start(tmp_path):
    # RASP format (thrustcurve.org/info/raspformat.html): "an implicit first point at 0,0 is
    # assumed", so one line "1.0 10" is the curve (0, 0)-(1 s, 10 N): a triangle of impulse
    # ½·1 s·10 N = 5 N·s, burn time 1 s, average thrust 5 N.
    p = tmp_path / "one.eng"
    p.write_text("M1 75 757 0 3 5 CTI\n1.0 10\n")
    c = read_eng(p)
    np.testing.assert_allclose(c.time, [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(c.thrust, [0.0, 10.0], atol=1e-12)
    assert c.total_impulse == pytest.approx(5.0, abs=1e-12)
    assert c.burn_time == pytest.approx(1.0) and c.average_thrust == pytest.approx(5.0)
    # a lone point at t = 0 has no burn time: an error naming the file
    p.write_text("M1 75 757 0 3 5 CTI\n0 10\n")
    with pytest.raises(ConfigError, match=r"one\.eng: a thrust curve needs at least two"):
        read_eng(p)


def test_curve_checks():
    with pytest.raises(ConfigError, match="at least two"):
        ThrustCurve(np.array([0.0]), np.array([1.0]))
    with pytest.raises(ConfigError, match="at least one"):
        ThrustCurve(np.array([]), np.array([]))
    with pytest.raises(ConfigError, match="zero everywhere"):
        ThrustCurve(np.array([0.0, 1.0]), np.array([0.0, 0.0]))
