"""Benchmark: mesh + assembly + first 20 free-free modes of the example vehicle, at the default
mesh density and at about 4× the DOF; prints times and how they grow.

Run: ``python benchmarks/bench_fem.py [CONFIG]`` (or ``make bench``).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.fem.modal import free_free_modes
from record import record  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def run(vehicle, repeat: int = 3) -> dict:
    best = {"mesh_s": float("inf"), "modes_s": float("inf")}
    for _ in range(repeat):
        t0 = time.perf_counter()
        model = mesh_vehicle(vehicle)
        t1 = time.perf_counter()
        free_free_modes(model, 20, identify=False)
        t2 = time.perf_counter()
        best["mesh_s"] = min(best["mesh_s"], t1 - t0)
        best["modes_s"] = min(best["modes_s"], t2 - t1)
    best["n_dof"] = model.n_dof
    return best


def main() -> None:
    config = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "examples/sounding_rocket.toml"
    base = load_vehicle(config)
    m = base.mesh
    fine = dataclasses.replace(
        base,
        mesh=dataclasses.replace(
            m, body_element_length=m.body_element_length / 4,
            fin_chordwise=2 * m.fin_chordwise, fin_spanwise=2 * m.fin_spanwise,
        ),
    )
    rows = [("default", run(base)), ("refined", run(fine))]
    print(f"{'mesh':>8} {'DOF':>7} {'mesh+assembly [s]':>18} {'20 modes [s]':>13} "
          f"{'total [s]':>10}")
    for name, r in rows:
        print(f"{name:>8} {r['n_dof']:7d} {r['mesh_s']:18.3f} {r['modes_s']:13.3f} "
              f"{r['mesh_s'] + r['modes_s']:10.3f}")
    (_, a), (_, b) = rows
    ratio_dof = b["n_dof"] / a["n_dof"]
    ratio_t = (b["mesh_s"] + b["modes_s"]) / (a["mesh_s"] + a["modes_s"])
    for name, r in rows:
        record("fem", f"mesh + 20 modes, {name} mesh ({r['n_dof']} DOF)",
               r["mesh_s"] + r["modes_s"])
    print(f"DOF ×{ratio_dof:.2f} → time ×{ratio_t:.2f} "
          f"(mesh ×{b['mesh_s'] / a['mesh_s']:.2f}, modes ×{b['modes_s'] / a['modes_s']:.2f})")


if __name__ == "__main__":
    main()
