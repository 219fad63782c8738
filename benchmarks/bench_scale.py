"""Benchmark: FE models at industrial size — a ladder of generated Tet4 solid blocks
(`scale_models.block_for_dof`), each step in a fresh process (its peak memory its own):
write and read back as Matrix Market (`fem.io`), 20 and then 30 free-free modes (one kept
factorization of K − σM, `fem.modal.shifted_factorization`), and the reduction to 10 of those
modes (`flexbody.reduce.reduce_model`, which quotes the full model's frequencies without a
second solve). Each size runs on the default back end (PARDISO where the ``scale`` extra is
installed), on SuperLU, on the iterative path (LOBPCG with smoothed aggregation) and, where
PETSc is found, on SLEPc's MPI ranks (`fem.slepc`, its peak the largest rank's added); at the
smaller sizes also SciPy's own shift-invert ``eigsh`` (SuperLU with COLAMD ordering: what
flexrocket did before), the baseline. The frequencies of every path are compared with the
first's.

With ``--rocket``, the same ladder on the example rocket instead (`examples/
sounding_rocket.toml` with its fins meshed finer: shell fins, beam body): meshed, written as
Matrix Market, then a case that imports those files (``[fe_model]``) is read, its 30 free-free
modes solved, reduced to the case's shapes and flown (the whole ascent), on the default back
end — what a team with a 10⁶-DOF export meets.

Run: ``python benchmarks/bench_scale.py [MAX_DOF] [--rocket]`` (default 140 000; 1 000 000
takes minutes and ~10 GB). Prints per size and path: seconds per stage, peak memory, the ratio
to the baseline, and the growth exponent of the 30-mode solve fitted over the ladder.
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from record import record  # noqa: E402

HERE = Path(__file__).resolve().parent
LADDER = (10_000, 40_000, 130_000, 300_000, 1_000_000)
BASELINE_UP_TO = 45_000  # SciPy's own eigsh (COLAMD) only here: at 131 k it takes minutes


def one(target: int, solver: str, tmp: str) -> dict:
    """One size on one path, in this process (the child of `main`)."""
    import scipy.sparse.linalg as spla

    from flexrocket.fem.io import read_model, write_model
    from flexrocket.fem.modal import free_free_modes
    from flexrocket.flexbody.reduce import reduce_model
    from scale_models import block_for_dof

    out: dict = {"solver": solver}
    t0 = time.perf_counter()
    model = block_for_dof(target)
    out["build_s"] = time.perf_counter() - t0
    out["dof"], out["nnz"] = model.n_dof, int(model.K.nnz)
    if solver != "scipy-eigsh":
        files = write_model(model, Path(tmp) / f"block{target}.mtx")
        t0 = time.perf_counter()
        model = read_model(files)
        out["read_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if solver == "scipy-eigsh":
        from flexrocket.fem.modal import _shift

        sigma = _shift(model.K, model.M)
        v0 = np.random.default_rng(0).standard_normal(model.n_dof)
        lam = spla.eigsh(model.K.tocsc(), k=26, M=model.M.tocsc(), sigma=sigma, which="LM",
                         v0=v0, tol=1e-12, return_eigenvectors=False)
        f = np.sqrt(np.abs(np.sort(lam)[6:26])) / (2 * np.pi)
        out["modes20_s"] = time.perf_counter() - t0
    else:
        res = free_free_modes(model, 20, solver=solver)
        out["modes20_s"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        res = free_free_modes(model, 30, solver=solver)
        out["modes30_s"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        body = reduce_model(model, "free-free:10")
        out["reduce_s"] = time.perf_counter() - t0
        f = res.frequencies_hz[res.n_rigid:res.n_rigid + 20]
        out["reduced_hz"] = body.frequencies_reduced_hz.tolist()
    out["frequencies_hz"] = np.asarray(f).tolist()
    # kB on Linux; the SLEPc path's MPI ranks are children: the largest rank's peak added
    out["peak_gb"] = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss + (
        resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss if solver == "slepc" else 0)
    ) / 1e6
    return out


def rocket(target: int, solver: str, tmp: str) -> dict:
    """The example rocket with about ``target`` DOF (module docstring), in this process."""
    import re

    from flexrocket.case import load_case
    from flexrocket.fem.io import write_model

    example = HERE.parent / "examples" / "sounding_rocket.toml"
    text = example.read_text()
    per_fin = target / 6.0 / 4.0  # nodes per fin: (chordwise + 1)(spanwise + 1), 2 : 1
    span = max(2, round(np.sqrt(per_fin / 2.0)) - 1)
    chord = max(2, round(per_fin / (span + 1)) - 1)
    text = re.sub(r"fin_chordwise = \d+", f"fin_chordwise = {chord}", text)
    text = re.sub(r"fin_spanwise = \d+", f"fin_spanwise = {span}", text)
    text = text.replace('file = "motors/', f'file = "{example.parent}/motors/')
    # An imported model takes the motor's masses from the motor (case.Case.model): leave them
    # out of the meshed vehicle, and let the motor add them to both.
    for name in ("motor-case", "propellant"):
        text = re.sub(r'\[\[point_mass\]\]\nname = "' + name + r'".*?\n\n', "", text,
                      flags=re.S)
    text = re.sub(r"point_masses = \[[^\]]*\].*\n", "", text)
    meshed = Path(tmp) / "meshed.toml"
    meshed.write_text(text)
    out: dict = {"solver": solver}
    t0 = time.perf_counter()
    model = load_case(meshed).model()
    out["build_s"] = time.perf_counter() - t0
    out["dof"], out["nnz"] = model.n_dof, int(model.K.nnz)
    files = write_model(model, Path(tmp) / "rocket.mtx")
    mass = model.mass_properties().mass
    del model
    listed = ", ".join(f'"{f.name}"' for f in files if f.suffix in (".mtx", ".csv"))
    imported = Path(tmp) / "imported.toml"
    imported.write_text(text + f"\n[fe_model]\nfiles = [{listed}]\n")
    case = load_case(imported)
    motor_mass = sum(pm.mass for pm in case.spec.motor.added_point_masses())
    t0 = time.perf_counter()
    model = case.model()
    out["read_s"] = time.perf_counter() - t0
    out["mass_error"] = abs(model.mass_properties().mass / (mass + motor_mass) - 1.0)
    t0 = time.perf_counter()
    res = case.modes(30)
    out["modes30_s"] = out["modes20_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    body = case.body()
    out["reduce_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    flight = case.fly()
    out["fly_s"] = time.perf_counter() - t0
    out["apogee_m"] = flight.summary["apogee_m"]
    out["frequencies_hz"] = res.frequencies_hz[res.n_rigid:res.n_rigid + 20].tolist()
    out["reduced_hz"] = body.frequencies_reduced_hz.tolist()
    out["peak_gb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6
    return out


def run(target: int, solver: str, kind: str = "one") -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        code = (f"import sys, json; sys.path[:0] = [{str(HERE)!r}]; import bench_scale as b; "
                f"print(json.dumps(b.{kind}({target}, {solver!r}, {tmp!r})))")
        env_solver = {"FLEXROCKET_SPARSE_SOLVER": solver} if solver in (
            "pardiso", "superlu", "iterative", "slepc") else {}
        import os

        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              env={**os.environ, **env_solver})
        if proc.returncode != 0:
            return {"solver": solver, "error": proc.stderr.strip().splitlines()[-1]}
        return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    from flexrocket.fem.linsolve import have_pardiso, have_pyamg
    from flexrocket.fem.slepc import default_ranks, unavailable_reason

    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    top = int(args[0]) if args else 140_000
    if "--rocket" in sys.argv:
        print(f"{'DOF':>9} {'nnz(K)':>8} {'mesh':>6} {'read':>6} {'30 modes':>9} {'reduce':>7} "
              f"{'ascent':>7} {'peak GB':>8} {'apogee m':>9}")
        done = []
        for target in [t for t in LADDER if t <= top]:
            r = run(target, "auto", "rocket")
            if "error" in r:
                print(f"{target:>9} failed: {r['error']}")
                continue
            done.append(r)
            print(f"{r['dof']:>9} {r['nnz'] / 1e6:7.2f}M {r['build_s']:6.1f} {r['read_s']:6.1f} "
                  f"{r['modes30_s']:9.1f} {r['reduce_s']:7.1f} {r['fly_s']:7.1f} "
                  f"{r['peak_gb']:8.2f} {r['apogee_m']:9.1f}  (mass read back to "
                  f"{r['mass_error']:.0e})")
            record("scale", f"rocket {r['dof']} DOF: read + modes + reduce + ascent",
                   r["read_s"] + r["modes30_s"] + r["reduce_s"] + r["fly_s"],
                   peak_gb=r["peak_gb"], dof=r["dof"])
        if len(done) >= 2:
            k = np.polyfit(np.log([r["dof"] for r in done]),
                           np.log([r["modes30_s"] for r in done]), 1)[0]
            print(f"the 30-mode solve grows as DOF^{k:.2f} over the ladder (issue 26 asks ≤ 1.5)")
        return
    paths = (["pardiso"] if have_pardiso() else []) + ["superlu"] + (
        ["iterative"] if have_pyamg() else []) + (
        ["slepc"] if unavailable_reason() is None else [])
    if "slepc" in paths:
        print(f"slepc: SLEPc/MUMPS on {default_ranks()} MPI ranks (FLEXROCKET_MPI_RANKS)")
    else:
        print(f"slepc: not run ({unavailable_reason()})")
    rows = []
    print(f"{'DOF':>9} {'nnz(K)':>8} {'path':>12} {'read':>6} {'20 modes':>9} {'30 modes':>9} "
          f"{'reduce':>7} {'peak GB':>8} {'Δf/f':>8}")
    for target in [t for t in LADDER if t <= top]:
        runs = [run(target, p) for p in paths]
        if target <= BASELINE_UP_TO:
            runs.append(run(target, "scipy-eigsh"))
        ref = next((r for r in runs if "error" not in r), None)
        for r in runs:
            if "error" in r:
                print(f"{target:>9} {'':>8} {r['solver']:>12} failed: {r['error']}")
                continue
            df = np.max(np.abs(np.array(r["frequencies_hz"]) / ref["frequencies_hz"] - 1))
            print(f"{r['dof']:>9} {r['nnz'] / 1e6:7.2f}M {r['solver']:>12} "
                  f"{r.get('read_s', np.nan):6.2f} {r['modes20_s']:9.2f} "
                  f"{r.get('modes30_s', np.nan):9.2f} {r.get('reduce_s', np.nan):7.2f} "
                  f"{r['peak_gb']:8.2f} {df:8.1e}")
            record("scale", f"{r['dof']} DOF, {r['solver']}: 20 modes", r["modes20_s"],
                   peak_gb=r["peak_gb"], dof=r["dof"])
            rows.append(r)
    for solver in paths:
        pts = [(r["dof"], r["modes30_s"]) for r in rows if r["solver"] == solver]
        if len(pts) >= 2:
            x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
            k = np.polyfit(x, y, 1)[0]
            print(f"{solver}: the 30-mode solve grows as DOF^{k:.2f} over the ladder "
                  "(issue 26 asks ≤ 1.5)")
            record("scale", f"{solver}: growth exponent of the 30-mode solve", None,
                   exponent=float(k))
    base = {r["dof"]: r["modes20_s"] for r in rows if r["solver"] == "scipy-eigsh"}
    for r in rows:
        if r["dof"] in base and r["solver"] != "scipy-eigsh":
            print(f"{r['dof']} DOF, {r['solver']}: 20 modes {base[r['dof']] / r['modes20_s']:.1f}"
                  " × faster than SciPy's shift-invert eigsh (the baseline, same machine)")


if __name__ == "__main__":
    main()
