"""Benchmark: the demo as a new user meets it — cold (numba compiles every kernel it uses, into
an empty cache) and warm (the kernels loaded from that cache) — beside RocketPy's rigid flight
of the same rocket in the same run, the machine's own baseline (these machines vary several-
fold from day to day: compare the ratios).

The cold demo runs twice: as it runs by default (half the first compilation in a child
process on the second core, `dynamics.warmup`) and with ``FLEXROCKET_NO_BACKGROUND_COMPILE=1``
(all of it in the demo's process); on a machine whose second core is busy the two agree.
Two CPU-bound loops, one alone and two side by side, say how much of a second core there was.

Each demo runs ``flexrocket demo`` in a fresh process, its numba cache in a temporary folder
(``NUMBA_CACHE_DIR``), so the package's own cache is neither used nor touched. With
``--fresh``, also what a new user meets: a ``git clone`` of this repository's HEAD into a
temporary folder and ``make demo`` there twice (the first creates ``.venv``, installs from
PyPI and compiles; the second is warm), each timed whole.

Run: ``python benchmarks/bench_demo.py [WARM_REPEAT] [--fresh]``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from record import record  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))


def demo_wall(cache: str, out: str, **extra: str) -> float:
    env = {**os.environ, "NUMBA_CACHE_DIR": cache, **extra}
    env.pop("FLEXROCKET_NO_JIT", None)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "flexrocket.cli", "demo", "--out", out], env=env,
                   check=True, capture_output=True, cwd=ROOT)
    return time.perf_counter() - t0


SPIN = "s = 0\nfor i in range(15_000_000):\n    s += i"


def second_core() -> float:
    """Throughput of two CPU-bound processes side by side over one alone: 2 with two free
    cores, 1 when the second is taken."""
    def wall(k: int) -> float:
        t0 = time.perf_counter()
        procs = [subprocess.Popen([sys.executable, "-c", SPIN]) for _ in range(k)]
        for p in procs:
            p.wait()
        return time.perf_counter() - t0
    return 2.0 * min(wall(1) for _ in range(2)) / min(wall(2) for _ in range(2))


def fresh_clone_walls(tmp: Path) -> tuple[float, float]:
    """(first, second) wall time [s] of ``make demo`` in a fresh clone of HEAD."""
    clone = tmp / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "VIRTUAL_ENV")}
    walls = []
    for _ in range(2):
        t0 = time.perf_counter()
        subprocess.run(["make", "demo"], cwd=clone, env=env, check=True, capture_output=True)
        walls.append(time.perf_counter() - t0)
    return walls[0], walls[1]


def main() -> None:
    args = [a for a in sys.argv[1:] if a != "--fresh"]
    fresh = "--fresh" in sys.argv[1:]
    repeat = int(args[0]) if args else 2
    from bench_flight import rocketpy_flight
    from rocketpy_spec import case_with_drag, rocketpy_spec

    case, drag = case_with_drag(Path(tempfile.mkdtemp()), ROOT / "examples/sounding_rocket.toml")
    spec = rocketpy_spec(case, drag)
    rocketpy_flight(spec)
    base = min(rocketpy_flight(spec)[0] for _ in range(3))
    with tempfile.TemporaryDirectory() as tmp:
        cache = str(Path(tmp) / "numba-cache")
        cold = demo_wall(cache, str(Path(tmp) / "cold"))
        alone = demo_wall(str(Path(tmp) / "numba-cache-alone"), str(Path(tmp) / "alone"),
                          FLEXROCKET_NO_BACKGROUND_COMPILE="1")
        warm = min(demo_wall(cache, str(Path(tmp) / f"warm{i}")) for i in range(repeat))
        first, second = fresh_clone_walls(Path(tmp)) if fresh else (None, None)
    cores = second_core()
    print(f"two CPU-bound processes side by side: {cores:.2f} × the throughput of one")
    print(f"{'':>24} {'wall [s]':>9} {'/ RocketPy':>11}")
    print(f"{'RocketPy rigid flight':>24} {base:9.3f} {1.0:11.1f}")
    print(f"{'demo, cold (compiles)':>24} {cold:9.2f} {cold / base:11.1f}")
    print(f"{'  without the child':>24} {alone:9.2f} {alone / base:11.1f}")
    print(f"{'demo, warm':>24} {warm:9.2f} {warm / base:11.1f}")
    if first is not None:
        print(f"{'fresh clone: make demo':>24} {first:9.2f} {first / base:11.1f}")
        print(f"{'  and make demo again':>24} {second:9.2f} {second / base:11.1f}")
        record("demo", "fresh clone, first make demo", first, vs_rocketpy=first / base)
        record("demo", "fresh clone, second make demo", second, vs_rocketpy=second / base)
    print(f"compilation ≈ {cold - warm:.1f} s; aims (issue 24, on the day's machine): cold "
          "demo + install ≤ 120 s (aim 60 s), warm ≤ 25 s")
    record("demo", "RocketPy rigid ascent (baseline)", base)
    record("demo", "two processes' throughput over one's", throughput_ratio=cores)
    record("demo", "demo, cold numba cache", cold, vs_rocketpy=cold / base)
    record("demo", "demo, cold, compiling on one core", alone, vs_rocketpy=alone / base)
    record("demo", "demo, warm", warm, vs_rocketpy=warm / base)


if __name__ == "__main__":
    main()
