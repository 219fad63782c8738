"""Benchmark: the example's ascent to apogee — flexible (all its shapes, 5 aerodynamic
components) and rigid — against RocketPy's rigid `Flight` of the same rocket, in the same run.

Both fly the same mass properties, motor, drag table, atmosphere, gravity and rail (the set-up
of tests/test_flight_rocketpy.py). The machine's speed varies several-fold from day to day, so
only the ratios of one run count; each time is the best of REPEAT interleaved runs, after a
warm-up (numba's compiled kernels loaded from their cache, RocketPy's imports). Also printed:
the number of right-hand-side calls, the load evaluations of the linearizations, steps, and
the cost per call.

Run: ``python benchmarks/bench_flight.py [REPEAT]``.
"""

from __future__ import annotations

import sys
import tempfile
import time
import warnings
from pathlib import Path

from record import record  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the RocketPy adapter lives with the tests

from rocketpy_reference import build_rocketpy_objects  # noqa: E402
from rocketpy_spec import case_with_drag, rocketpy_spec  # noqa: E402


def rocketpy_flight(spec):
    from rocketpy import Flight

    env, rocket, motor, fkw = build_rocketpy_objects(spec)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        flight = Flight(rocket=rocket, environment=env, **fkw)
        return time.perf_counter() - t0, flight


def main() -> None:
    repeat = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    from flexrocket.dynamics import kernel

    case, drag = case_with_drag(Path(tempfile.mkdtemp()), ROOT / "examples/sounding_rocket.toml")
    spec = rocketpy_spec(case, drag)
    loop = case.solver_options(compiled_loop=True)  # the segment loop compiled as well
    for rigid in (False, True):
        case.fly(rigid=rigid)
        case.fly(rigid=rigid, options=loop)
    rocketpy_flight(spec)
    keys = ("flexible", "rigid", "flexible, compiled loop", "rigid, compiled loop")
    best = {k: 1e9 for k in (*keys, "rocketpy")}
    runs = {}
    for _ in range(repeat):
        for key in keys:
            f = case.fly(rigid=key.startswith("rigid"),
                         options=loop if "loop" in key else None)
            best[key] = min(best[key], f.run.wall_s)
            runs[key] = f
        wall, flight = rocketpy_flight(spec)
        best["rocketpy"] = min(best["rocketpy"], wall)
    n_rp = sum(fe for fe, nxt in zip(flight.function_evaluations,
                                     flight.function_evaluations[1:] + [0], strict=True)
               if nxt <= fe)
    print(f"compiled kernel: {kernel.ENABLED}; best of {repeat} runs")
    print(f"{'':>34} {'time [s]':>9} {'/RocketPy':>9} {'rhs':>6} {'loads':>7} {'steps':>6} "
          f"{'µs/rhs':>7} {'apogee [m]':>11}")
    print(f"{'RocketPy 1.13 (rigid)':>34} {best['rocketpy']:9.3f} {1.0:9.2f} {n_rp:6d} "
          f"{'':>7} {len(flight.solution) - 1:6d} {1e6 * best['rocketpy'] / n_rp:7.1f} "
          f"{flight.apogee - spec['elevation']:11.2f}")
    for key in keys:
        st = runs[key].run.stats
        s = runs[key].summary
        print(f"{'flexrocket ' + key:>34} {best[key]:9.3f} {best[key] / best['rocketpy']:9.2f} "
              f"{st.n_rhs:6d} {st.n_loads:7d} {st.n_steps:6d} "
              f"{1e6 * best[key] / (st.n_rhs + st.n_loads / 4):7.1f} {s['apogee_m']:11.2f}")
    print("(µs/rhs for flexrocket counts a load evaluation of the linearization as 1/4 of a "
          "right-hand side, its measured share)")
    record("flight", "RocketPy 1.13 rigid ascent (baseline)", best["rocketpy"])
    for key in keys:
        record("flight", f"flexrocket {key} ascent", best[key],
               vs_rocketpy=best[key] / best["rocketpy"])
    print(f"ratio flexible/RocketPy = {best['flexible'] / best['rocketpy']:.2f} "
          f"(must < 1, aim < 0.5); rigid/RocketPy = {best['rigid'] / best['rocketpy']:.2f} "
          "(aim < 0.3)")


if __name__ == "__main__":
    main()
