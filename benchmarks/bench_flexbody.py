"""Benchmark: reduction of the example vehicle (FE model → FlexibleBody), and the cost of one
evaluation of generalized mass + quadratic velocity + elastic force for 6, 12 and 24 shapes.

Run: ``python benchmarks/bench_flexbody.py [CONFIG]``.
"""

from __future__ import annotations

import sys
import time
import timeit
from pathlib import Path

import numpy as np

from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.flexbody.reduce import reduce_model
from record import record  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SPECS = {
    6: "free-free:6",
    12: "free-free:4+fin-root-clamped:flap,torsion",
    24: "free-free:4+fin-root-clamped:5",
}


def main() -> None:
    config = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "examples/sounding_rocket.toml"
    model = mesh_vehicle(load_vehicle(config))
    print(f"model: {model.n_nodes} nodes, {model.n_dof} DOF")
    print(f"{'shapes':>6} {'reduce [s]':>11} {'M(q) [µs]':>10} {'Q(ω,q,q̇) [µs]':>15} "
          f"{'f_el [µs]':>10} {'all three [µs]':>15}")
    rng = np.random.default_rng(0)
    for n, spec in SPECS.items():
        t0 = time.perf_counter()
        body = reduce_model(model, spec)
        t_red = time.perf_counter() - t0
        q = 1e-3 * rng.standard_normal(body.n_q)
        qd = 1e-2 * rng.standard_normal(body.n_q)
        w = np.array([3.0, 0.2, -0.1])
        reps = 20000
        g = {"b": body, "q": q, "qd": qd, "w": w}
        tm = min(timeit.repeat("b.generalized_mass(q)", globals=g, number=reps, repeat=3))
        tq = min(timeit.repeat("b.quadratic_velocity(w, q, qd)", globals=g, number=reps,
                               repeat=3))
        te = min(timeit.repeat("b.elastic_force(q, qd)", globals=g, number=reps, repeat=3))
        us = 1e6 / reps
        print(f"{body.n_q:6d} {t_red:11.3f} {tm * us:10.1f} {tq * us:15.1f} {te * us:10.1f} "
              f"{(tm + tq + te) * us:15.1f}")
        record("flexbody", f"reduction to {body.n_q} shapes", t_red)
        record("flexbody", f"RHS terms M(q) + Q + f_el, {body.n_q} shapes (per call)",
               (tm + tq + te) / reps)
        if body.n_q != n:
            print(f"  (asked for {n} shapes, {body.n_q} kept: {body.notes})")


if __name__ == "__main__":
    main()
