"""Rigid flight side by side with RocketPy 1.13 (a test extra) on the example vehicle.

Both simulators fly the same mass properties (the FE model's rigid body, split into dry vehicle
and propellant), the same motor (its thrust curve, the propellant falling with the burned
impulse, its inertia with its mass), the same drag table (`[aero] drag`, C_A at α = 0 over
Mach, along the axis on π r²), the same atmosphere (flexrocket's 1976 table, given to RocketPy
as ρ, a, p, T over altitude), the same gravity law and the same rail (RocketPy's rail exit:
the forward guide passing the rail's end). RocketPy's lift comes from its own Barrowman
surfaces; the near-vertical, windless ascent hardly feels it. Apogee, time to apogee, max speed
and rail-exit speed agree within 1 % (the issue's bound); measured: 1e-4 or better, asserted
here at 0.2 %.
"""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("rocketpy", reason="RocketPy is a test extra")

from rocketpy_reference import fly_rocketpy  # noqa: E402
from rocketpy_spec import case_with_drag, rocketpy_spec  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    case, drag = case_with_drag(tmp_path_factory.mktemp("rocketpy"), EXAMPLE)
    ours = case.fly(rigid=True).summary
    ref = fly_rocketpy(rocketpy_spec(case, drag))
    return ours, ref


@pytest.mark.parametrize("ours_key, ref_key", [
    ("apogee_m", "apogee_m"), ("apogee_time_s", "t_apogee_s"),
    ("max_speed_mps", "max_speed_mps"), ("rail_exit_speed_mps", "rail_exit_speed_mps")])
def test_rigid_flight_agrees_with_rocketpy(both, ours_key, ref_key, validation):
    ours, ref = both
    assert ours[ours_key] == pytest.approx(ref[ref_key], rel=0.002)
    validation(f"rigid flight: {ours_key}", "RocketPy 1.13, same vehicle and drag",
               ours[ours_key] / ref[ref_key] - 1, "0.2 %")


# ------------------------------------------------------------------ air brakes
AB_TARGET, AB_KP, AB_RATE, AB_CD, AB_RATE_LIMIT = 8000.0, 3.0, 20.0, 1.2, 0.5


def _brake_law(burn: float):
    """The same controller logic on both sides: from burnout, the deployment aims at a
    drag-free apogee estimate's excess over the target, rate limited (RocketPy's example
    limits the level's change per call the same way)."""
    def law(t, height, vz, level):
        if t < burn:
            return 0.0
        predicted = height + max(vz, 0.0) ** 2 / (2 * 9.80665)
        want = min(max(AB_KP * (predicted - AB_TARGET) / AB_TARGET, 0.0), 1.0)
        step = AB_RATE_LIMIT / AB_RATE
        return min(max(want, level - step), level + step)

    return law


def test_air_brakes_agree_with_rocketpy(tmp_path, validation):
    """Air brakes against RocketPy 1.13's AirBrakes side by side: the same drag model (ΔC_D =
    1.2 × level on π r², along the axis), the same 20 Hz controller logic on the CG's height
    and vertical speed (GNSS here, RocketPy's state there; RocketPy with time_overshoot off,
    so its controller acts at its sample times as ours does). The brakes take the apogee from
    10.55 km to 6.9 km; both apogees within 1 % (the issue's bound; measured ~1e-4)."""
    from flexrocket.control.actuators import ActuatorModel, ActuatorSpec
    from flexrocket.control.controllers import CallableController
    from flexrocket.control.sensors import SensorSpec

    case, drag = case_with_drag(tmp_path, EXAMPLE)
    law = _brake_law(float(case.spec.motor.curve.burn_time))
    state = {"level": 0.0}

    def ours(t, readings):
        state["level"] = law(t, readings["nav_z"], readings["nav_vz"], state["level"])
        return {"brake": state["level"]}

    ctrl = CallableController(ours, AB_RATE, on_reset=lambda: state.update(level=0.0))
    flight = case.fly(rigid=True, controller=ctrl, sensors=[SensorSpec("nav", "gnss")],
                      actuators=[ActuatorSpec("brake", "airbrake",
                                              ActuatorModel(drag_coefficient=AB_CD))])
    spec = rocketpy_spec(case, drag)
    spec["air_brakes"] = {"law": law, "cd_max": AB_CD, "rate": AB_RATE}
    spec["time_overshoot"] = False
    ref = fly_rocketpy(spec)
    ours_apogee = flight.summary["apogee_m"]
    assert ours_apogee < 0.8 * 10_550  # the brakes did deploy
    assert flight.summary["control"]["max_position"]["brake"] == pytest.approx(1.0)
    assert ours_apogee == pytest.approx(ref["apogee_m"], rel=0.01)
    validation("air brakes: apogee", "RocketPy 1.13 AirBrakes, same controller logic and drag",
               ours_apogee / ref["apogee_m"] - 1, "1 %")
