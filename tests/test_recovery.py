"""Recovery (dynamics.recovery): the descent on parachutes and streamers.

References: the closed-form terminal velocity of a point mass under a drag area at constant
density, v = √(2 m g/(ρ C_D S)), and its drift in a uniform wind (the wind times the descent
time); RocketPy 1.13 (a test extra) flying the example vehicle with the same parachute and
trigger, side by side (its parachute phase is the same 3-DOF point mass, with its canopy's
added mass in the transient).
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from flexrocket.dynamics.recovery import RecoveryDevice, descend
from flexrocket.errors import ConfigError

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
RHO, G = 1.2, 9.81


def _fall(devices, *, wind=(0.0, 0.0, 0.0), v0=(0.0, 0.0, 0.0), z0=1500.0, events=None,
          **kw):
    w = np.asarray(wind, dtype=float)
    return descend(0.0, [0.0, 0.0, z0], list(v0), 12.0, tuple(devices),
                   density=lambda z: RHO, gravity=lambda z: G, wind=lambda h: w,
                   events={"apogee": 0.0} if events is None else events, **kw)


def test_terminal_velocity_and_drift_follow_the_closed_form():
    # 12 kg on 1.8 m² at ρ = 1.2: v = √(2 m g/(ρ C_D S)) = 10.44 m/s; released moving with a
    # uniform 6 m/s wind it drifts the wind times the descent time
    d = _fall([RecoveryDevice("main", 1.8)], wind=(6.0, -2.0, 0.0), v0=(6.0, -2.0, 0.0))
    vt = math.sqrt(2 * 12.0 * G / (RHO * 1.8))
    assert -d.velocity[-1, 2] == pytest.approx(vt, rel=1e-6)
    assert d.summary()["descent_rate_mps"] == pytest.approx(vt, rel=1e-6)
    assert d.landing == pytest.approx((6.0 * d.landing_time, -2.0 * d.landing_time), rel=1e-6)
    assert d.position[-1, 2] == pytest.approx(0.0, abs=1e-6)


def test_triggers_lag_and_inflation():
    # a drogue at apogee after a 1 s lag, a main at 600 m above the site inflating over 2 s,
    # a streamer 5 s after the main opens
    drogue = RecoveryDevice("drogue", 0.3, lag=1.0)
    main = RecoveryDevice("main", 3.0, trigger="altitude", altitude=600.0, lag=0.5,
                          inflation=2.0)
    tail = RecoveryDevice("tail", 0.1, kind="streamer", trigger="time", after="main",
                          delay=5.0)
    d = _fall([drogue, main, tail], z0=1500.0)
    assert d.opened["drogue"] == pytest.approx(1.0)
    i = np.searchsorted(d.time, d.opened["main"] - 0.5)
    assert d.position[i, 2] == pytest.approx(600.0, abs=1.0)  # triggered at 600 m
    assert d.opened["tail"] == pytest.approx(d.opened["main"] + 5.0)
    # the main's drag area grows linearly over its inflation
    mid = d.opened["main"] + 1.0
    j = np.argmin(np.abs(d.time - mid))
    assert d.drag_area[j] == pytest.approx(0.3 + 3.0 * (d.time[j] - d.opened["main"]) / 2.0,
                                           rel=1e-9)
    # its opening shock: the largest ½ρ|v|² C_D S while it inflates, from the drogue's speed
    v_drogue = math.sqrt(2 * 12.0 * G / (RHO * 0.3))
    assert d.opening_shock["main"] < 0.5 * RHO * v_drogue**2 * 3.0
    assert d.opening_shock["main"] > 0.5 * RHO * (0.5 * v_drogue) ** 2 * 1.0
    with pytest.raises(ConfigError, match="recovery 'x'.after: expected one of"):
        _fall([RecoveryDevice("x", 1.0, trigger="time", after="nothing")])
    with pytest.raises(ConfigError, match="an altitude trigger needs an altitude"):
        RecoveryDevice("x", 1.0, trigger="altitude")


def test_the_case_file_table(tmp_path):
    from flexrocket.casefile import parse_recovery

    (chute, streamer) = parse_recovery([
        {"name": "main", "cd": 1.5, "diameter": "2 m", "trigger": "altitude",
         "altitude": "450 m", "lag": "0.5 s"},
        {"name": "s", "kind": "streamer", "cd": 0.3, "area": "0.2 m^2"}])
    assert chute.cd_s == pytest.approx(1.5 * math.pi, rel=1e-12)
    assert (chute.trigger, chute.altitude, chute.lag) == ("altitude", 450.0, 0.5)
    assert streamer.cd_s == pytest.approx(0.06)
    with pytest.raises(ConfigError, match=r"recovery\[0\]: give its drag area as cd_s"):
        parse_recovery([{"name": "x", "cd": 1.0}])
    # the schema: cd goes "with diameter or area"; with cd_s it would be silently unused
    with pytest.raises(ConfigError, match=r"recovery\[0\]: cd goes with diameter or area"):
        parse_recovery([{"name": "x", "cd": 1.5, "cd_s": 6.0}])
    with pytest.raises(ConfigError, match="unknown key"):
        parse_recovery([{"name": "x", "cd_s": 1.0, "trigger_alt": 3}])


@pytest.fixture(scope="module")
def side_by_side(tmp_path_factory):
    pytest.importorskip("rocketpy", reason="RocketPy is a test extra")
    from flexrocket import load_case
    from rocketpy_reference import build_rocketpy_objects
    from rocketpy_spec import case_with_drag, rocketpy_spec

    tmp = tmp_path_factory.mktemp("recovery")
    case, drag = case_with_drag(tmp, EXAMPLE)
    text = case.path.read_text(encoding="utf-8")
    cd_s, lag = 4.0, 1.5
    path = tmp / "chute.toml"
    path.write_text(text + f'\n[[recovery]]\nname = "main"\ncd_s = {cd_s}\ntrigger = "apogee"\n'
                    f"lag = {lag}\n", encoding="utf-8")
    ours = load_case(path).fly(rigid=True)
    env, rocket, _motor, fkw = build_rocketpy_objects(rocketpy_spec(case, drag))
    rocket.add_parachute("main", cd_s=cd_s, trigger="apogee", sampling_rate=100, lag=lag)
    fkw["terminate_on_apogee"] = False
    fkw["max_time"] = 2000.0  # (RocketPy 1.13 returns an empty solution at 3600 s here)
    from rocketpy import Flight

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = Flight(rocket=rocket, environment=env, **fkw)
    sol = np.asarray(ref.solution)
    return ours, sol


def test_descent_against_rocketpy(side_by_side, validation):
    # landing point within 2 % of the range, descent rate within 1 % (issue #28's bounds)
    ours, sol = side_by_side
    s = ours.summary
    x_ref, y_ref = sol[-1, 1], sol[-1, 2]
    rate_ref = -sol[-1, 6]
    rng = math.hypot(x_ref, y_ref)
    miss = math.hypot(s["landing_xy_m"][0] - x_ref, s["landing_xy_m"][1] - y_ref)
    assert miss <= 0.02 * rng
    assert s["descent_rate_mps"] == pytest.approx(rate_ref, rel=0.01)
    assert s["landing_time_s"] == pytest.approx(sol[-1, 0], rel=0.01)
    validation("recovery: landing point", "RocketPy 1.13, same parachute and trigger",
               miss / rng, "2 % of the range")
    validation("recovery: descent rate", "RocketPy 1.13, same parachute and trigger",
               s["descent_rate_mps"] / rate_ref - 1, "1 %")


def test_sampled_triggers_a_predicate_and_a_noisy_barometer():
    # a predicate (the API's) read at 100 Hz fires on the first sample that satisfies it: the
    # same opening as the exact altitude trigger, to a sample; a barometer with noise (seeded)
    # repeats itself, and with no noise it is the exact trigger to a sample
    exact = _fall([RecoveryDevice("d", 0.3), RecoveryDevice("m", 3.0, trigger="altitude",
                                                             altitude=700.0)])
    pred = _fall([RecoveryDevice("d", 0.3), RecoveryDevice(
        "m", 3.0, trigger="predicate", predicate=lambda t, r, v: r[2] <= 700.0)])
    assert pred.opened["m"] == pytest.approx(exact.opened["m"], abs=0.0101)
    calm = _fall([RecoveryDevice("d", 0.3), RecoveryDevice(
        "m", 3.0, trigger="altitude", altitude=700.0, noise=1e-9)])
    assert calm.opened["m"] == pytest.approx(exact.opened["m"], abs=0.0101)
    noisy = [_fall([RecoveryDevice("d", 0.3), RecoveryDevice(
        "m", 3.0, trigger="altitude", altitude=700.0, noise=60.0, seed=s)]).opened["m"]
        for s in (1, 1, 2)]
    assert noisy[0] == noisy[1] != noisy[2]
    # 60 Pa is ~5 m of altitude at ρ g ≈ 11.8 Pa/m: the first of ~50 noisy readings to fall
    # below 700 m comes early, by a few σ of a descent at the drogue's 18 m/s
    assert 0.0 < exact.opened["m"] - noisy[0] < 1.5
    with pytest.raises(ConfigError, match="a predicate trigger needs a callable"):
        RecoveryDevice("p", 1.0, trigger="predicate")
