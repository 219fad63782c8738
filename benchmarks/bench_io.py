"""Benchmark: FE model readers and writers (``flexrocket.fem.io``).

1. Read time (best of N) of each reader on the largest fixture of its format in ``tests/data``
   (see ``tests/data/SOURCES.md``), with the files' size, the DOF count and the share spent in
   the `FEModel` construction checks (tables, symmetry, connectivity, K·R ≈ 0), which every
   reader runs once on its result.
2. A generated 100 002-DOF model (a straight 3-D Timoshenko beam line, 16 667 nodes × 6 DOF,
   on a skew axis so the element blocks are full) written to every format in a temporary
   folder and read back: write and read time and MB/s, a round-trip check, and the
   construction checks timed one by one. The reads go round-robin (every format, with and
   without the compiled record scan, and SciPy's ``mmread`` of K and M in each round; best
   of the rounds), so that the ratios compare reads made in the same minutes.

Run: ``python benchmarks/bench_io.py [--repeat N] [--big-repeat N] [--profile]``.
``--profile`` adds short cProfile listings (the two slowest fixture reads and each read of the
generated model). Progress goes to stderr; the whole run takes about a minute on 2 cores.
"""

from __future__ import annotations

import argparse
import contextlib
import cProfile
import dataclasses
import io
import os
import pstats
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from record import record  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
try:
    import flexrocket  # noqa: F401
except ImportError:  # a checkout without an installed package: use its src/
    sys.path.insert(0, str(ROOT / "src"))

from flexrocket.errors import ModelError  # noqa: E402
from flexrocket.fem import model as fem_model  # noqa: E402
from flexrocket.fem.beam import BeamSection  # noqa: E402
from flexrocket.fem.io import abaqus, ansys, ansys_full, nastran, native, op4, records  # noqa: E402
from flexrocket.fem.io import matrix_market as mmio  # noqa: E402
from flexrocket.fem.mesher import mesh_beam_line  # noqa: E402
from flexrocket.fem.model import FEModel  # noqa: E402

FIXTURES = ROOT / "tests" / "data"
N_NODES = 16_667  # × 6 DOF = 100 002 DOF
MB = 1e6


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def best_of(fn: Callable[[], object], repeat: int) -> tuple[float, object]:
    """(shortest wall time of ``repeat`` calls, the last result). Warnings are silenced: the
    fixtures warn by design (e.g. the HexBeam FULL/CDB density mismatch)."""
    best, out = float("inf"), None
    for _ in range(repeat):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            out = fn()
            best = min(best, time.perf_counter() - t0)
    return best, out


def size_of(paths: Sequence[Path]) -> int:
    return sum(Path(p).stat().st_size for p in paths)


@contextlib.contextmanager
def numpy_paths():
    """The readers without the compiled record scan (``FLEXROCKET_NO_JIT=1``, as without
    numba)."""
    saved = os.environ.get("FLEXROCKET_NO_JIT")
    os.environ["FLEXROCKET_NO_JIT"] = "1"
    try:
        yield
    finally:
        if saved is None:
            del os.environ["FLEXROCKET_NO_JIT"]
        else:
            os.environ["FLEXROCKET_NO_JIT"] = saved


def check_time(model: FEModel, repeat: int) -> float:
    """Time of the `FEModel` construction checks alone: rebuild the model from its own fields
    (``dataclasses.replace`` runs ``__post_init__``, i.e. every check, again)."""
    return best_of(lambda: dataclasses.replace(model), repeat)[0]


# ----------------------------------------------------------------------------- part 1
def fixture_cases() -> list[tuple[str, str, list[Path], Callable[[], object]]]:
    """(format, reader call, files, call) for each format's largest fixture."""
    f = FIXTURES
    a_dir, rot = f / "acceptance" / "ansys", f / "exudyn-rotor"
    hex_files = [a_dir / "file.full", a_dir / "HexBeam.cdb"]
    rotor_nodes = rot / "rotorAnsysNodalCoordinates.txt"
    mmf = [rot / n for n in ("rotorAnsysStiffnessMatrixSparse.txt",
                             "rotorAnsysMassMatrixSparse.txt",
                             "rotorAnsysMatrixDofMappingVector.txt",
                             "rotorAnsysNodalCoordinates.txt")]
    block = [f / "acceptance" / "abaqus" / n
             for n in ("blockC3D4.inp", "blockC3D4_STIF1.mtx", "blockC3D4_MASS1.mtx")]
    swept = [f / "nastran" / n for n in ("sol103_swept_plane.pch1", "sol103_swept_plane.bdf")]
    kgg_b, kgg_a = f / "nastran" / "testplate_kgg.op4", f / "nastran" / "testplate_kgg_ascii.op4"
    sparse_full = f / "ansys" / "sparse.full"
    return [
        ("ANSYS FULL+CDB", "ansys.read", hex_files, lambda: ansys.read(hex_files)),
        ("ANSYS FULL", "ansys_full.read_full_matrices", hex_files[:1],
         lambda: ansys_full.read_full_matrices(hex_files[0])),
        ("ANSYS FULL+nodes", "ansys_full.read_full", [sparse_full, rotor_nodes],
         lambda: ansys_full.read_full(sparse_full, nodes=rotor_nodes)),
        ("ANSYS FULL", "ansys_full.read_full_matrices", [sparse_full],
         lambda: ansys_full.read_full_matrices(sparse_full)),
        ("ANSYS MMF", "matrix_market.read", mmf, lambda: mmio.read(mmf)),
        ("Abaqus inp+mtx", "abaqus.read", block, lambda: abaqus.read(block)),
        ("Nastran DMIG+BDF", "nastran.read", swept, lambda: nastran.read(swept)),
        ("OP4 binary", "op4.read_op4", [kgg_b], lambda: op4.read_op4(kgg_b)),
        ("OP4 ASCII", "op4.read_op4", [kgg_a], lambda: op4.read_op4(kgg_a)),
    ]


def n_dof_of(result: object) -> int:
    if isinstance(result, FEModel):
        return result.n_dof
    if isinstance(result, ansys_full.FullMatrices):
        return result.neqn
    if isinstance(result, dict):  # read_op4: name → (matrix, form)
        return sum(int(m.shape[0]) for m, _ in result.values())
    raise TypeError(type(result))


def part1(repeat: int, profile: bool) -> None:
    cases = fixture_cases()
    missing = [p for _, _, files, _ in cases for p in files if not p.is_file()]
    if missing:
        raise SystemExit(f"fixtures not found: {', '.join(map(str, missing))}")
    rows = []
    for fmt, call, files, fn in cases:
        log(f"[1] {call}({', '.join(p.name for p in files)}) ...")
        try:
            t, res = best_of(fn, repeat)
        except ModelError as exc:  # a reader broken by work in progress: say so, go on
            log(f"[1]   FAILED: {exc}")
            rows.append((fmt, call, files, None, str(exc), None, fn))
            continue
        chk = check_time(res, repeat) if isinstance(res, FEModel) else None
        rows.append((fmt, call, files, t, n_dof_of(res), chk, fn))
    print(f"\n(1) Fixture reads, best of {repeat}\n")
    head = (f"{'format':<17} {'reader':<25} {'files':<46} {'size kB':>8} {'DOF':>5} "
            f"{'read ms':>8} {'MB/s':>6} {'checks ms':>9} {'checks %':>8}")
    print(head)
    print("-" * len(head))
    for fmt, call, files, t, ndof, chk, _ in rows:
        names = " + ".join(p.name for p in files)
        if len(names) > 46:
            names = names[:43] + "..."
        size = size_of(files)
        if t is None:
            print(f"{fmt:<17} {call:<25} {names:<46} {size / 1e3:8.1f} FAILED: {ndof}")
            continue
        chk_ms = f"{1e3 * chk:9.1f}" if chk is not None else f"{'-':>9}"
        chk_pc = f"{100 * chk / t:8.0f}" if chk is not None else f"{'-':>8}"
        print(f"{fmt:<17} {call:<25} {names:<46} {size / 1e3:8.1f} {ndof:5d} {1e3 * t:8.1f} "
              f"{size / MB / t:6.2f} {chk_ms} {chk_pc}")
    print("checks = FEModel construction checks (rebuilt from the read model); OP4 fixture: "
          "KGG only (no MGG, no grids), so the matrix reader alone.")
    if profile:
        slowest = sorted((r for r in rows if r[3] is not None), key=lambda r: -r[3])[:2]
        for _, call, files, *_, fn in slowest:
            log(f"[1] profiling {call} ...")
            print(f"\ncProfile of {call} on {' + '.join(p.name for p in files)} (top by own "
                  f"time):\n{profile_top(fn, 6)}")


# ----------------------------------------------------------------------------- part 2
def beam_line_model(n_nodes: int = N_NODES) -> FEModel:
    """A free-free steel tube (Ø100 × 5 mm), Timoshenko elements of 1 cm ± 20 % (so no two
    element matrices are alike and the .npz does not compress unrealistically well) on a skew
    straight axis (full 12 × 12 element blocks after rotation)."""
    axis = np.array([1.0, 0.3, 0.2]) / np.linalg.norm([1.0, 0.3, 0.2])
    steps = 0.01 * np.random.default_rng(1).uniform(0.8, 1.2, n_nodes - 1)
    points = np.concatenate([[0.0], np.cumsum(steps)])[:, None] * axis
    ro, ri = 0.05, 0.045
    area = np.pi * (ro**2 - ri**2)
    i_b = np.pi / 4 * (ro**4 - ri**4)
    return mesh_beam_line(points, BeamSection(area, i_b, i_b, 2 * i_b), 2.1e11, 8.1e10, 7850.0)


def plain(model: FEModel) -> FEModel:
    """The model as a file can hold it: no element data (so the checks match a read)."""
    return dataclasses.replace(model, elements=None, thickness_split=None)


def matrix_bytes(model: FEModel) -> int:
    """In-memory size of K and M as CSR (data + indices + indptr): one yardstick for every
    format, whatever its files weigh."""
    return sum(m.data.nbytes + m.indices.nbytes + m.indptr.nbytes for m in (model.K, model.M))


def round_trip_error(a: FEModel, b: FEModel) -> float:
    """Largest relative difference of K and M by DOF label (and the DOF tables must agree)."""
    oa = np.lexsort((a.dofs[:, 1], a.dofs[:, 0]))
    ob = np.lexsort((b.dofs[:, 1], b.dofs[:, 0]))
    if not np.array_equal(a.dofs[oa], b.dofs[ob]):
        return float("inf")
    err = 0.0
    for x, y in ((a.K, b.K), (a.M, b.M)):
        xa, yb = x[oa][:, oa], y[ob][:, ob]
        err = max(err, float(abs(xa - yb).max()) / float(abs(xa).max()))
    return err


def _mm_write(model: FEModel, d: Path) -> list[Path]:
    return mmio.write(model, d / "beam")


def _hb_write(model: FEModel, d: Path) -> list[Path]:
    return ansys.write(model, d / "beam")


def _dmig_write(model: FEModel, d: Path) -> list[Path]:
    return nastran.write(model, d / "beam.pch")


def _abaqus_write(model: FEModel, d: Path) -> list[Path]:
    return abaqus.write(model, d / "beam")


def _npz_write(model: FEModel, d: Path) -> list[Path]:
    path = d / "beam.npz"
    native.save_npz(model, path)
    return [path]


WRITERS: list[tuple[str, str, Callable, Callable]] = [
    ("Matrix Market", "matrix_market.write / .read", _mm_write, mmio.read),
    ("ANSYS HBMAT+CDB", "ansys.write / .read", _hb_write, ansys.read),
    ("Nastran DMIG+BDF", "nastran.write / .read", _dmig_write, nastran.read),
    ("Abaqus inp+mtx", "abaqus.write / .read", _abaqus_write, abaqus.read),
    ("native .npz", "native.save_npz / .load_npz", _npz_write, lambda p: native.load_npz(p[0])),
]


def profile_top(fn: Callable[[], object], n: int = 8) -> str:
    prof = cProfile.Profile()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        prof.enable()
        fn()
        prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).strip_dirs().sort_stats("tottime").print_stats(n)
    lines = out.getvalue().splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.lstrip().startswith("ncalls"))
    return "\n".join(lines[start:start + n + 1])


def part2(repeat: int, profile: bool) -> None:
    log(f"[2] generating the {6 * N_NODES}-DOF beam line ...")
    t_gen, model = best_of(beam_line_model, 1)
    model = plain(model)
    log(f"[2] {model.n_dof} DOF, K nnz {model.K.nnz}, M nnz {model.M.nnz} ({t_gen:.2f} s)")
    checks = {}
    for name in ("_check_tables", "_check_matrices", "_check_connected",
                 "_check_rigid_residual"):
        check = getattr(fem_model, name)
        checks[name] = best_of(lambda f=check: f(model), repeat)[0]
    t_all = check_time(model, repeat)
    rows, profiles = [], []
    with tempfile.TemporaryDirectory(prefix="flexrocket-bench-io-") as tmp:
        written = []
        for fmt, call, write, read in WRITERS:
            d = Path(tmp) / fmt.split()[0].lower()
            d.mkdir()
            log(f"[2] {fmt}: write ...")
            t_w, files = best_of(lambda w=write, d=d: w(model, d), repeat)
            written.append((fmt, call, read, files, t_w))
        # SciPy side by side in the same run: mmwrite and mmread of K and M (symmetric).
        import scipy.io

        sd = Path(tmp) / "scipy"
        sd.mkdir()
        log("[2] scipy.io.mmwrite of K and M ...")
        t_sw = best_of(lambda: [scipy.io.mmwrite(sd / f"{k}.mtx", m, symmetry="symmetric")
                                for k, m in (("K", model.K), ("M", model.M))], repeat)[0]
        # The reads round-robin — every format, on both paths, and SciPy's mmread in each
        # round — so that a slow minute of the machine weighs on all of them alike (a
        # format's reads one after another would catch it alone); best of the rounds.
        reads = {"scipy": lambda: [scipy.io.mmread(sd / f"{k}.mtx") for k in "KM"]}
        for fmt, _, read, files, _ in written:
            reads[fmt] = lambda r=read, f=files: r(f)
        best: dict[tuple[str, bool], float] = {}
        out: dict[tuple[str, bool], object] = {}
        for k in range(repeat):
            log(f"[2] reads, round {k + 1} of {repeat} ...")
            for name, fn in reads.items():
                for on_numpy in (False, True) if name != "scipy" else (False,):
                    with numpy_paths() if on_numpy else contextlib.nullcontext():
                        t, out[name, on_numpy] = best_of(fn, 1)
                    best[name, on_numpy] = min(best.get((name, on_numpy), float("inf")), t)
        t_sr = best["scipy", False]
        for fmt, call, read, files, t_w in written:
            back, back_np = out[fmt, False], out[fmt, True]
            t_r, t_np = best[fmt, False], best[fmt, True]
            log(f"[2] {fmt}: read in {t_r:.2f} s ({t_np:.2f} s on the NumPy paths)")
            rows.append((fmt, call, len(files), size_of(files), t_w, t_r, back.n_dof,
                         max(round_trip_error(model, back), round_trip_error(model, back_np)),
                         t_r - t_all, t_np))
            if profile:
                log(f"[2] {fmt}: profiling the read ...")
                profiles.append((fmt, profile_top(lambda r=read, f=files: r(f))))
    mem = matrix_bytes(model)
    print(f"\n(2) Generated beam line: {model.n_dof} DOF ({N_NODES} nodes × 6), "
          f"K/M nnz {model.K.nnz}/{model.M.nnz} ({mem / MB:.1f} MB as CSR), built in "
          f"{t_gen:.2f} s; best of {repeat}\n")
    head = (f"{'format':<16} {'calls':<29} {'files':>5} {'size MB':>8} {'write s':>8} "
            f"{'MB/s':>6} {'read s':>7} {'MB/s':>6} {'NumPy s':>7} {'CSR MB/s w/r':>12} "
            f"{'read-checks s':>13} {'DOF':>7} {'max rel err':>11}")
    print(head)
    print("-" * len(head))
    for fmt, call, n_files, size, t_w, t_r, ndof, err, t_parse, t_np in rows:
        record("io", f"read {fmt}, {ndof} DOF", t_r, file_mb_per_s=size / MB / t_r,
               numpy_paths_s=t_np)
        record("io", f"write {fmt}, {ndof} DOF", t_w, file_mb_per_s=size / MB / t_w)
        print(f"{fmt:<16} {call:<29} {n_files:5d} {size / MB:8.2f} {t_w:8.2f} "
              f"{size / MB / t_w:6.1f} {t_r:7.2f} {size / MB / t_r:6.1f} {t_np:7.2f} "
              f"{f'{mem / MB / t_w:.0f}/{mem / MB / t_r:.0f}':>12} {t_parse:13.2f} {ndof:7d} "
              f"{err:11.1e}")
    print("MB/s: file bytes per second; NumPy s: the read with FLEXROCKET_NO_JIT=1 (no "
          "compiled record scan, as without numba); CSR MB/s: the model's in-memory K and M "
          "per second (the same yardstick for every format); read-checks: read time less the "
          "construction checks below; max rel err: K and M read back vs written, by DOF "
          "label (both paths).")
    print(f"compiled record scan: {'on' if records.available(records.MIN_BYTES) else 'off'} "
          "(numba, the fast extra)")
    mm = next(r for r in rows if r[0] == "Matrix Market")
    mm_rate = mm[3] / MB / mm[5]
    print(f"\nSide by side with SciPy {__import__('scipy').__version__} (fast_matrix_market), "
          "the same run:")
    record("io", "scipy.io.mmread K + M (baseline)", t_sr)
    record("io", "Matrix Market whole-model read vs scipy mmread", mm[5], vs_scipy=mm[5] / t_sr)
    record("io", "Matrix Market write vs scipy mmwrite", mm[4], vs_scipy=mm[4] / t_sw)
    print(f"  scipy.io.mmread  K + M   {t_sr:7.3f} s;  matrix_market.read (whole model, "
          f"checks included) {mm[5]:.3f} s = {mm[5] / t_sr:.2f} × (aim ≤ 3 ×); "
          f"NumPy paths {mm[9]:.3f} s = {mm[9] / t_sr:.2f} ×")
    print(f"  scipy.io.mmwrite K + M   {t_sw:7.3f} s;  matrix_market.write (K, M, tables) "
          f"{mm[4]:.3f} s = {mm[4] / t_sw:.2f} × (aim ≤ 3 ×)")
    mm_np_rate = mm[3] / MB / mm[9]
    print(f"  read MB/s against the Matrix Market path's {mm_rate:.1f} MB/s (aim ≥ 50 %; "
          f"NumPy paths: against its {mm_np_rate:.1f} MB/s):")
    for fmt, _, _, size, _, t_r, *_, t_np in rows:
        if fmt in ("ANSYS HBMAT+CDB", "Nastran DMIG+BDF", "Abaqus inp+mtx"):
            rate, np_rate = size / MB / t_r, size / MB / t_np
            print(f"    {fmt:<18} {rate:6.1f} MB/s = {100 * rate / mm_rate:5.0f} %;  NumPy "
                  f"paths {np_rate:6.1f} MB/s = {100 * np_rate / mm_np_rate:5.0f} %")
    print(f"\nFEModel construction checks on the {model.n_dof}-DOF model (run once per read):")
    for name, t in checks.items():
        print(f"  {name:<22} {t:7.3f} s")
    print(f"  {'all (FEModel(...))':<22} {t_all:7.3f} s")
    for fmt, text in profiles:
        print(f"\ncProfile of the {fmt} read (top functions by own time):\n{text}")


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="repeats of each fixture read")
    ap.add_argument("--big-repeat", type=int, default=2,
                    help="repeats of each write/read of the generated model")
    ap.add_argument("--profile", action="store_true",
                    help="cProfile the 2 slowest fixture reads and each read of the "
                    "generated model")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    part1(max(1, args.repeat), args.profile)
    part2(max(1, args.big_repeat), args.profile)
    log(f"done in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
