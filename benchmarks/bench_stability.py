"""Benchmark: a thickness × Mach sweep of both models on the example (issue 10's figure: 40 × 40,
serial, 2 local processes, a 2-worker Dask `LocalCluster`), and the time per grid point split
into re-reduction (the thickness basis' body at t, with the vehicle and its aerodynamics at t),
trim, linearization and eigen-solve.

The machine's speed varies several-fold from day to day, so the script also times a fixed
dense-eigenvalue workload (the machine's own baseline) and prints the sweep in units of it.
Times are single runs after a warm-up (numba's kernels loaded from their cache, the spawned
workers' imports paid by a first small sweep).

Run: ``python benchmarks/bench_stability.py [N_THICKNESS [N_MACH]]`` (default 40 40).
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path

import numpy as np

from record import record  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "sounding_rocket.toml"


def baseline() -> float:
    """Seconds for 50 eigen-solves of a fixed 60 × 60 matrix (the size of a linearization)."""
    A = np.random.default_rng(0).standard_normal((60, 60))
    t0 = time.perf_counter()
    for _ in range(50):
        np.linalg.eig(A)
    return time.perf_counter() - t0


def _fixed_work(_) -> float:
    """A fixed CPU-bound task (interpreter loop and small eigen-solves): seconds it took."""
    t0 = time.perf_counter()
    s = 0.0
    for i in range(2_000_000):
        s += (i % 7) * 0.5
    A = np.random.default_rng(0).standard_normal((60, 60))
    for _ in range(100):
        np.linalg.eig(A)
    return time.perf_counter() - t0


def parallel_capacity(executor, n: int = 4) -> float:
    """What this machine gives two workers at all: the serial time of ``n`` fixed tasks over
    their time on ``executor`` (the ideal is its worker count; shared virtual cores give
    less, and vary)."""
    list(executor.map_unordered(_fixed_work, range(2)))
    t0 = time.perf_counter()
    for k in range(n):
        _fixed_work(k)
    serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    list(executor.map_unordered(_fixed_work, range(n)))
    return serial / (time.perf_counter() - t0)


def split(case, spec) -> dict:
    """Mean seconds per point of each phase, over one thickness row of ``spec``."""
    from flexrocket.dynamics.equations import FREE
    from flexrocket.dynamics.simulator import Simulator, SolverOptions
    from flexrocket.stability.linear import jacobian
    from flexrocket.stability.planar import fin_plate, planar_aero, planar_model
    from flexrocket.stability.sweep import _mass_props, _system_at, sweep_context
    from flexrocket.stability.trim import terminal_trim

    ctx = sweep_context(case, spec)
    t = float(spec.thickness[spec.thickness.size // 2])
    out = {"re-reduction": 0.0, "trim": 0.0, "linearization": 0.0, "eigen-solve": 0.0,
           "planar model": 0.0}
    t0 = time.perf_counter()
    sys_, vt = _system_at(ctx, t)
    sim = Simulator(sys_, SolverOptions())
    out["re-reduction"] = (time.perf_counter() - t0) / spec.mach.size  # once per row
    f = sim.f(FREE)
    for mach in spec.mach:
        t0 = time.perf_counter()
        tr = terminal_trim(sys_, mach=float(mach), f_free=f, elastic=True)
        t1 = time.perf_counter()
        A, _, _ = jacobian(sys_, tr, f, kernel=sim)
        t2 = time.perf_counter()
        np.linalg.eig(A)
        t3 = time.perf_counter()
        mass, cg, iyy = _mass_props(sys_.mass.full)
        pm = planar_model(tr, planar_aero(sys_.vehicle, cg, tr.mach), fin_plate(vt, cg), mass,
                          iyy)
        np.linalg.eigvals(pm.state_matrix())
        t4 = time.perf_counter()
        out["trim"] += (t1 - t0) / spec.mach.size
        out["linearization"] += (t2 - t1) / spec.mach.size
        out["eigen-solve"] += (t3 - t2) / spec.mach.size
        out["planar model"] += (t4 - t3) / spec.mach.size
    return out


def main() -> None:
    from flexrocket.case import load_case
    from flexrocket.parallel import get_executor
    from flexrocket.stability.sweep import SweepSpec, run_sweep, sweep_context

    nt = int(sys.argv[1]) if len(sys.argv) > 1 else 40
    nm = int(sys.argv[2]) if len(sys.argv) > 2 else 40
    warnings.simplefilter("ignore")
    case = load_case(EXAMPLE)
    case.model()  # the FE model is the case's, not the sweep's: built once before timing
    spec = SweepSpec(thickness=np.linspace(0.5e-3, 6e-3, nt), mach=np.linspace(0.8, 3.0, nm))
    small = SweepSpec(thickness=spec.thickness[[0, -1]], mach=spec.mach[[0, -1]])
    base = baseline()
    print(f"machine baseline: {base * 1e3:.1f} ms (50 eigen-solves of a 60 × 60 matrix)")
    run_sweep(case, small, check_basis=False)  # warm-up: kernels from the cache
    t0 = time.perf_counter()
    sweep_context(case, spec)
    t_basis = time.perf_counter() - t0
    print(f"thickness basis (3 sample reductions, once per sweep): {t_basis:.2f} s")
    record("stability", "thickness basis (once per sweep)", t_basis)
    parts = split(case, spec)
    per_point = sum(parts.values())
    print(f"per grid point, {per_point * 1e3:.1f} ms:")
    for k, v in parts.items():
        print(f"  {k:14s} {v * 1e3:8.2f} ms  ({100 * v / per_point:4.1f} %)")
    times, capacity = {}, {}
    for name in ("serial", "processes:2", "dask-local:2"):
        try:
            ex = get_executor(name)
        except Exception as exc:  # dask not installed: say so and go on
            print(f"{name}: skipped ({exc})")
            continue
        with ex:
            if name != "serial":
                capacity[name] = parallel_capacity(ex)
            run_sweep(case, small, executor=ex, check_basis=False)  # the workers' imports
            t0 = time.perf_counter()
            res = run_sweep(case, spec, executor=ex, check_basis=False)
            times[name] = time.perf_counter() - t0
        n_root = sum(t is not None for m in res.t_crit for t in res.t_crit[m])
        print(f"{name:13s} {nt} × {nm} sweep, both models, t_crit at {n_root} (model, Mach): "
              f"{times[name]:6.2f} s  = {times[name] / base:6.0f} baselines")
        record("stability", f"{nt} × {nm} sweep, both models, {name}", times[name],
               vs_baseline=times[name] / base,
               speed_up=times["serial"] / times[name] if "serial" in times else None,
               machine_capacity=capacity.get(name))
    if "serial" in times:
        for name, t in times.items():
            if name != "serial":
                print(f"speed-up of {name}: {times['serial'] / t:.2f} (the machine's own for "
                      f"fixed CPU-bound tasks on it: {capacity[name]:.2f})")
        print(f"targets: serial < 60 s (must), < 10 s (aim): {times['serial']:.1f} s; "
              "parallel speed-up ≥ 1.8 on 2 cores (aim)")


if __name__ == "__main__":
    main()
