"""Benchmark: Monte Carlo flights to landing — flexrocket's (flexible and rigid, serial and in
2 processes) against RocketPy's rigid `Flight` with the same parachute, in the same run.

Each flight: the example's ascent to apogee, then the descent on one parachute (C_D·S 6 m²,
at apogee + 1 s) to the ground, the rail's elevation and the wind drawn per run. RocketPy
flies the same rocket (the set-up of tests/test_flight_rocketpy.py) with the same draws, one
`Flight` per run (what its `MonteCarlo` runs per simulation). The machine's speed varies
several-fold from day to day: the ratios of one run count.

Run: ``python benchmarks/bench_montecarlo.py [N]`` (default 20 runs): N flexible flights
serial, in 2 processes and on a 2-worker Dask LocalCluster (when dask is installed); the rigid
flights and RocketPy's on min(N, 100) of the same draws (their per-flight times do not depend
on N). The issue's figures are for N = 1 000: at small N the workers' start (imports, the
structure built once per process) dominates the parallel times.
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


def _spin(_=None) -> int:
    """Pure-Python CPU work (~0.3 s): the machine's own parallel baseline."""
    s = 0
    for i in range(3_000_000):
        s += i * i % 7
    return s


def machine_speedup(jobs: int = 8, repeats: int = 3) -> float:
    """The speed-up this machine gives right now to ``jobs`` independent CPU-bound tasks in 2
    spawned processes over one, the median of ``repeats`` serial/parallel pairs taken in
    turn: the ceiling for the Monte Carlo's (2 cores shared with whatever else runs)."""
    import multiprocessing as mp

    ratios = []
    with mp.get_context("spawn").Pool(2) as pool:
        pool.map(_spin, range(2))  # started
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(jobs):
                _spin()
            serial = time.perf_counter() - t0
            t0 = time.perf_counter()
            pool.map(_spin, range(jobs))
            ratios.append(serial / (time.perf_counter() - t0))
    return float(np.median(ratios))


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
    n_small = min(n, 100)
    montecarlo(path, 2, rigid=True)  # warm-up: imports, compiled kernels, the structure
    montecarlo(path, 2)
    runs = [("flexible, serial", n, {}), ("rigid, serial", n_small, {"rigid": True}),
            ("flexible, 2 processes", n, {"executor": "processes:2"})]
    try:
        import dask.distributed  # noqa: F401

        runs.append(("flexible, 2 Dask workers", n, {"executor": "dask-local:2"}))
    except ImportError:
        print("(dask not installed: no Dask figure)")
    ceiling = [machine_speedup()]
    times = {}
    for label, count, kw in runs:
        t0 = time.perf_counter()
        res = montecarlo(path, count, **kw)
        times[label] = (time.perf_counter() - t0) / count
        assert not any(res.errors), res.errors
    ceiling.append(machine_speedup())
    t_rp = rocketpy_runs(case, drag, draws[:n_small])
    print(f"{n} flexible runs to landing ({n_small} rigid and RocketPy); seconds per run:")
    print(f"  RocketPy 1.13 rigid Flight (serial):  {t_rp:.3f}")
    for label, t in times.items():
        print(f"  flexrocket {label:27s} {t:.3f}  ({t / t_rp:.2f} × RocketPy)")
    serial = times["flexible, serial"]
    speedups = {label: serial / t for label, t in times.items() if "2 " in label}
    for label, s in speedups.items():
        print(f"  speed-up, {label}: {s:.2f}")
    print(f"  the machine's own 2-process speed-up (pure-Python CPU work), before and after: "
          f"{ceiling[0]:.2f}, {ceiling[1]:.2f}")
    record("bench_montecarlo", "flexible flight to landing, serial", serial,
           n=n, rocketpy_s=t_rp, rigid_s=times["rigid, serial"],
           two_process_s=times["flexible, 2 processes"],
           speedup_2proc=speedups["flexible, 2 processes"],
           speedup_dask=speedups.get("flexible, 2 Dask workers"),
           machine_speedup=min(ceiling))


if __name__ == "__main__":
    main()
