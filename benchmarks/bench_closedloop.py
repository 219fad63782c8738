"""Benchmark (issue 33): a 30 s flexible ascent of the example flown under a 100 Hz built-in
controller (a PI rate loop on a gyro driving the TVC gimbal through a servo) with two
sensors (the gyro and an accelerometer), against the same ascent without control, in the same
run; the same at 400 Hz; and the 100 Hz loop ended at burnout (`until`: a TVC loop has nothing
to do in the coast), after which the flight steps freely.

A controller's samples are breakpoints of the integrator: the flight takes at least one step
per sample (3000 at 100 Hz over 30 s, where the free ascent needs a few hundred), and each
sample reads the sensors (the accelerometer one more right-hand side), runs the controller and
writes the actuators into the kernel's arrays. The script prints the ratio, the steps, and
the time per sample spent in the loop itself (sensors, controller, actuators) beside the
integrator's per step. Each time is the best of REPEAT interleaved runs after a warm-up.

Run: ``python benchmarks/bench_closedloop.py [REPEAT]``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from record import record  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
try:
    import flexrocket  # noqa: F401
except ImportError:  # a checkout without an installed package: use its src/
    sys.path.insert(0, str(ROOT / "src"))

from flexrocket import load_case  # noqa: E402
from flexrocket.control.actuators import ActuatorModel, ActuatorSpec  # noqa: E402
from flexrocket.control.closedloop import ControlLoop  # noqa: E402
from flexrocket.control.controllers import PIDController, PIDLoop  # noqa: E402
from flexrocket.control.sensors import SensorModel, SensorSpec  # noqa: E402

EXAMPLE = ROOT / "examples" / "sounding_rocket.toml"
DURATION = 30.0


def controller(rate: float, until: float = float("inf")) -> PIDController:
    # gains for the burn's thrust (the CSI study's, scaled from its trim thrust); the
    # commands are zero after burnout (no thrust to gimbal), but the loop keeps sampling
    # unless `until` ends it
    return PIDController(tuple(PIDLoop(f"gyro_{ax}", f"gimbal_{c}", kp=-0.1, ki=-0.5)
                               for ax, c in (("y", "pitch"), ("z", "yaw"))), rate,
                         until=until)


SENSORS = [SensorSpec("gyro", "gyro@station:1.5m", SensorModel(noise_density=1e-4)),
           SensorSpec("acc", "accel@cg", SensorModel(noise_density=1e-3))]
ACTUATORS = [ActuatorSpec("gimbal", "tvc", ActuatorModel(frequency=25.0, limit=0.1))]


def timed_sampler():
    """Patch ControlLoop.__call__ to add up its own time (the loop's share)."""
    spent = {"s": 0.0, "n": 0}
    original = ControlLoop.__call__

    def call(self, t, y, phase):
        t0 = time.perf_counter()
        out = original(self, t, y, phase)
        spent["s"] += time.perf_counter() - t0
        spent["n"] += 1
        return out

    ControlLoop.__call__ = call
    return spent, original


def main() -> None:
    repeat = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    case = load_case(EXAMPLE)
    opts = case.solver_options(max_time=DURATION)
    burn = float(case.spec.motor.curve.burn_time)
    kinds = {"no control": None, "100 Hz controller": (100.0, np.inf),
             "400 Hz controller": (400.0, np.inf), "100 Hz, burn only": (100.0, burn)}

    def fly(kind):
        if kind is None:
            return case.fly(options=opts, to_ground=False)
        return case.fly(options=opts, to_ground=False, controller=controller(*kind),
                        sensors=SENSORS, actuators=ACTUATORS)

    for rate in kinds.values():  # warm-up: model, body, aerodynamics, kernels
        fly(rate)
    best = dict.fromkeys(kinds, np.inf)
    runs = {}
    for _ in range(repeat):
        for name, rate in kinds.items():
            f = fly(rate)
            if f.run.wall_s < best[name]:
                best[name], runs[name] = f.run.wall_s, f
    spent, original = timed_sampler()
    fly((100.0, np.inf))
    ControlLoop.__call__ = original
    base = best["no control"]
    print(f"30 s flexible ascent of the example (best of {repeat}); the controller samples the "
          f"whole flight, or ('burn only') ends at burnout, {burn:g} s:")
    print(f"{'':<20} {'wall s':>8} {'÷ none':>7} {'steps':>6} {'rhs':>7} {'samples':>8}")
    for name in kinds:
        f = runs[name]
        n = f.summary.get("control", {}).get("samples", 0)
        print(f"{name:<20} {best[name]:8.3f} {best[name] / base:7.2f} {f.run.stats.n_steps:6d} "
              f"{f.run.stats.n_rhs:7d} {n:8d}")
        record("closedloop", name, best[name], vs_uncontrolled=best[name] / base,
               steps=f.run.stats.n_steps, samples=n)
    f = runs["100 Hz controller"]
    per_step = (best["100 Hz controller"] - spent["s"]) / f.run.stats.n_steps
    print(f"\nat 100 Hz: the loop itself {spent['s'] / max(spent['n'], 1) * 1e6:.0f} µs per call "
          f"({spent['n']} calls, {spent['s']:.3f} s), the integrator {per_step * 1e6:.0f} µs "
          f"per step; target ≤ 1.5 × the uncontrolled ascent")


if __name__ == "__main__":
    main()
