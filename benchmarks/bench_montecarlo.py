"""Benchmark: Monte Carlo flights to landing — flexrocket's (flexible and rigid, serial and in
2 processes) against RocketPy's rigid `Flight` with the same parachute, in the same run.

Each flight: the example's ascent to apogee, then the descent on one parachute (C_D·S 6 m²,
at apogee + 1 s) to the ground, the rail's elevation and the wind drawn per run. RocketPy
flies the same rocket (the set-up of tests/test_flight_rocketpy.py) with the same draws, one
`Flight` per run (what its `MonteCarlo` runs per simulation). The machine's speed varies
several-fold from day to day: the ratios of one run count.

Run: ``python benchmarks/bench_montecarlo.py [N]`` (default 20 runs).
"""

from __future__ import annotations

import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from record import record  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the RocketPy adapter lives with the tests

from rocketpy_reference import build_rocketpy_objects  # noqa: E402
from rocketpy_spec import case_with_drag, rocketpy_spec  # noqa: E402

DISPERSION = ('\n[[recovery]]\nname = "main"\ncd_s = 6.0\ntrigger = "apogee"\nlag = 1.0\n'
              '\n[dispersion]\nseed = 1\nelevation = {normal = ["84 deg", "1 deg"]}\n'
              'wind_speed = {uniform = [0, 6]}\nwind_direction = {uniform = ["0 deg", '
              '"360 deg"]}\n')


def rocketpy_runs(case, drag, draws) -> float:
    """Seconds per RocketPy flight to landing with the same draws."""
    from rocketpy import Flight

    total = 0.0
    for d in draws:
        spec = rocketpy_spec(case, drag)
        spec["inclination"] = float(np.degrees(d["elevation"]))
        env, rocket, _m, fkw = build_rocketpy_objects(spec)
        speed, frm = d["wind_speed"], d["wind_direction"]
        env.set_atmospheric_model(type="custom_atmosphere", pressure=None, temperature=None,
                                  wind_u=-speed * np.sin(frm), wind_v=-speed * np.cos(frm))
        rocket.add_parachute("main", cd_s=6.0, trigger="apogee", sampling_rate=100, lag=1.0)
        fkw.update(terminate_on_apogee=False, max_time=2000.0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            Flight(rocket=rocket, environment=env, **fkw)
            total += time.perf_counter() - t0
    return total / len(draws)


def main() -> None:
    from flexrocket.dispersion import draw, parse_dispersion
    from flexrocket.montecarlo import montecarlo

    n = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    tmp = Path(tempfile.mkdtemp())
    case, drag = case_with_drag(tmp, ROOT / "examples" / "sounding_rocket.toml")
    path = tmp / "mc.toml"
    path.write_text(case.path.read_text(encoding="utf-8") + DISPERSION, encoding="utf-8")
    import tomllib

    seed, dists = parse_dispersion(tomllib.loads(path.read_text())["dispersion"])
    draws = [draw(dists, seed, k) for k in range(n)]
    montecarlo(path, 2, rigid=True)  # warm-up: imports, compiled kernels, the structure
    montecarlo(path, 2)
    times = {}
    for label, kw in (("flexible, serial", {}), ("rigid, serial", {"rigid": True}),
                      ("flexible, 2 processes", {"executor": "processes:2"})):
        t0 = time.perf_counter()
        res = montecarlo(path, n, **kw)
        times[label] = (time.perf_counter() - t0) / n
        assert not any(res.errors), res.errors
    t_rp = rocketpy_runs(case, drag, draws)
    print(f"{n} runs to landing; seconds per run:")
    print(f"  RocketPy 1.13 rigid Flight (serial):  {t_rp:.3f}")
    for label, t in times.items():
        print(f"  flexrocket {label:24s} {t:.3f}  ({t / t_rp:.2f} × RocketPy)")
    speedup = times["flexible, serial"] / times["flexible, 2 processes"]
    print(f"  2-process speed-up (flexible): {speedup:.2f}")
    record("bench_montecarlo", "flexible flight to landing, serial", times["flexible, serial"],
           n=n, rocketpy_s=t_rp, rigid_s=times["rigid, serial"],
           two_process_s=times["flexible, 2 processes"], speedup_2proc=speedup)


if __name__ == "__main__":
    main()
