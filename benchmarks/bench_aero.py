"""Benchmark: the cost of the aerodynamics — component loads on the flexible example vehicle
(`FlightVehicle.generalized_aero_forces`, body + 4 fins) for one state — compiled (numba, the
``fast`` extra) and on the numpy path — and for a vectorized batch, the US 1976 atmosphere, and
the semi-empirical estimator. The first compiled call's time (numba's JIT compile, or the load of
its on-disk cache) is printed once. The estimator rows include its first call on a new vehicle
object, which also integrates the vehicle's mass properties for the CG (the default moment
reference; ``tests/test_estimator.py`` checks that this happens once per vehicle object).

Run: ``PYTHONPATH=src python3 benchmarks/bench_aero.py [CONFIG]`` (default the example vehicle).
Each row is the best of ``REPEAT`` timeit runs, divided by the number of calls in a run.
"""

from __future__ import annotations

import sys
import timeit
from pathlib import Path

import numpy as np

from flexrocket.aero import kernels
from flexrocket.aero.atmosphere import standard_atmosphere
from flexrocket.aero.estimator import estimate
from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.flexbody.reduce import reduce_model
from flexrocket.vehicle import build_flight_vehicle
from record import record  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SPEC = "free-free:2+fin-root-clamped:flap,torsion"
REPEAT = 5
N_BATCH = 10_000


def best(stmt: str, g: dict, number: int) -> float:
    """Best time of one call [s] over ``REPEAT`` runs of ``number`` calls."""
    return min(timeit.repeat(stmt, globals=g, number=number, repeat=REPEAT)) / number


def main() -> None:
    config = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "examples/sounding_rocket.toml"
    vehicle = load_vehicle(config)
    body = reduce_model(mesh_vehicle(vehicle), SPEC)
    mach60 = np.linspace(0.05, 3.0, 60)
    aero = estimate(vehicle, mach60)
    fv = build_flight_vehicle(body, vehicle, aero.body, aero.fins)
    n_fins = sum(fs.count for fs in vehicle.fins)
    print(f"vehicle: {config.name}, body + {n_fins} fins ({len(fv.component_names)} "
          f"components), {body.n_q} shapes ({SPEC})")

    rng = np.random.default_rng(1)
    a_sound = 330.0
    # one state: Mach 0.9, α ≈ 2°, small rates, elastic deflections and wind
    v1 = np.array([297.0, 3.0, 10.0])
    w1 = np.array([0.5, 0.05, -0.03])
    q1 = 1e-3 * rng.standard_normal(body.n_q)
    qd1 = 1e-2 * rng.standard_normal(body.n_q)
    wind1 = np.array([0.0, 2.0, -1.0])
    # a batch of N_BATCH states over Mach 0.15–1.8
    n = N_BATCH
    vb = np.column_stack([rng.uniform(50, 600, n), rng.normal(0, 5, n), rng.normal(0, 5, n)])
    wb = rng.normal(0, 0.5, (n, 3))
    qb = rng.normal(0, 1e-3, (n, body.n_q))
    qdb = rng.normal(0, 1e-2, (n, body.n_q))
    windb = rng.normal(0, 3, (n, 3))
    rhob = rng.uniform(0.3, 1.2, n)
    g = {"fv": fv, "v1": v1, "w1": w1, "q1": q1, "qd1": qd1, "wind1": wind1, "a": a_sound,
         "vb": vb, "wb": wb, "qb": qb, "qdb": qdb, "windb": windb, "rhob": rhob,
         "standard_atmosphere": standard_atmosphere, "estimate": estimate,
         "vehicle": vehicle, "mach60": mach60,
         "z": np.linspace(0.0, 80_000.0, 10_000)}

    one = "fv.generalized_aero_forces(v1, w1, q1, qd1, wind1, 1.0, a)"
    t_jit = None
    if kernels.ENABLED:
        t0 = timeit.default_timer()
        fv.generalized_aero_forces(v1, w1, q1, qd1, wind1, 1.0, a_sound)  # compile or load
        t_first = timeit.default_timer() - t0
        stats = kernels.generalized_forces.stats
        how = "loaded from cache" if sum(stats.cache_hits.values()) else "compiled"
        print(f"first compiled call: {t_first * 1e3:.0f} ms ({how})")
        t_jit = best(one, g, 20_000)
        # the same with the body's nonlinear C_N(M, α), C_m(M, α) table (0–40°)
        aero_nl = estimate(vehicle, mach60, alpha=np.radians(np.linspace(0.0, 40.0, 21)))
        g["fv_nl"] = build_flight_vehicle(body, vehicle, aero_nl.body, aero_nl.fins)
        t_jit_nl = best(one.replace("fv.", "fv_nl."), g, 20_000)
    else:
        print("compiled kernel off (numba missing or FLEXROCKET_NO_JIT set)")
    enabled, kernels.ENABLED = kernels.ENABLED, False
    try:
        t_one = best(one, g, 2000)
    finally:
        kernels.ENABLED = enabled
    t_batch = best("fv.generalized_aero_forces(vb, wb, qb, qdb, windb, rhob, a)", g, 10)
    t_atm = best("standard_atmosphere(z)", g, 50)
    estimate(vehicle, mach60)  # the CG (moment reference) is computed once per vehicle object
    t_est = best("estimate(vehicle, mach60)", g, 50)
    t_est_ref = best("estimate(vehicle, mach60, moment_reference=2.0)", g, 50)
    # the first call on a new vehicle object integrates its mass properties for the CG
    g["load_vehicle"], g["config"] = load_vehicle, config
    t_est_first = min(timeit.repeat("estimate(v, mach60)", setup="v = load_vehicle(config)",
                                    globals=g, number=1, repeat=REPEAT))

    rows = [("(a) generalized_aero_forces, 1 state, numpy", t_one, "", "")]
    if t_jit is not None:
        rows.append(("(a) generalized_aero_forces, 1 state, compiled", t_jit, "",
                     f"{t_one / t_jit:.0f}× faster than numpy"))
        rows.append(("(a) … compiled, nonlinear body C_N(M, α)", t_jit_nl, "", ""))
    rows += [
        (f"(b) generalized_aero_forces, {n} states", t_batch, f"{t_batch / n * 1e6:.3f}",
         f"{t_one / (t_batch / n):.0f}× cheaper per state than (a) numpy"),
        ("(c) standard_atmosphere, 10⁴ altitudes 0–80 km", t_atm, f"{t_atm / 1e4 * 1e6:.4f}",
         ""),
        ("(d) estimate(vehicle, 60 Mach numbers)", t_est, f"{t_est / 60 * 1e6:.2f}",
         "CG cached"),
        ("(d) … moment_reference given", t_est_ref, f"{t_est_ref / 60 * 1e6:.2f}", "no CG"),
        ("(d) … first call on a new vehicle object", t_est_first,
         f"{t_est_first / 60 * 1e6:.2f}", "CG computed (mass_properties)"),
    ]
    print(f"{'case':<50} {'per call [µs]':>14} {'per item [µs]':>14}  note")
    for name, t, per, note in rows:
        print(f"{name:<50} {t * 1e6:14.2f} {per:>14}  {note}")
        record("aero", name, t)


if __name__ == "__main__":
    main()
