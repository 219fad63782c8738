"""``make bench``: every benchmark in turn (their own output as they run), then one table of
the headline figures, also written to ``out/bench.json``.

Each script records its figures through `record.record` into a file this runner names
(``FLEXROCKET_BENCH_RECORD``); a script that fails is reported in the table and does not stop
the others. Figures are wall times on this machine: compare the ratios to the baselines each
script runs beside them (RocketPy, SciPy, Exudyn, a fixed eigenvalue workload), not seconds
across machines.

Run: ``python benchmarks/run_all.py [--only NAME,…] [--out out/bench.json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SCRIPTS = ("fem", "flexbody", "io", "aero", "exudyn", "flight", "stability", "control",
           "closedloop", "flutter", "loads", "demo")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=None, help="comma-separated subset, e.g. flight,io")
    ap.add_argument("--out", default=str(ROOT / "out" / "bench.json"))
    args = ap.parse_args(argv)
    names = SCRIPTS if args.only is None else tuple(args.only.split(","))
    fd, rec = tempfile.mkstemp(prefix="flexrocket-bench-", suffix=".jsonl")
    os.close(fd)
    status = {}
    env = {**os.environ, "FLEXROCKET_BENCH_RECORD": rec}
    for name in names:
        script = HERE / f"bench_{name}.py"
        print(f"\n===== {script.name} =====", flush=True)
        status[name] = subprocess.run([sys.executable, str(script)], cwd=ROOT, env=env).returncode
    rows = [json.loads(line) for line in Path(rec).read_text().splitlines() if line.strip()]
    os.unlink(rec)
    print("\n===== summary =====")
    print(f"{'bench':<10} {'item':<66} {'time [s]':>10}  ratio")
    for r in rows:
        extra = ", ".join(f"{k} {v:.3g}" for k, v in r.items()
                          if k not in ("bench", "item", "seconds") and v is not None)
        t = "" if r["seconds"] is None else f"{r['seconds']:10.4g}"
        print(f"{r['bench']:<10} {r['item'][:66]:<66} {t:>10}  {extra}")
    for name, rc in status.items():
        if rc != 0:
            print(f"{name:<10} FAILED (exit {rc})")
    out = Path(args.out)
    sys.path.insert(0, str(ROOT / "src"))
    from flexrocket.atomic import write_text_atomic

    write_text_atomic(out, json.dumps({"machine": platform.platform(),
                                       "python": platform.python_version(),
                                       "status": status, "rows": rows}, indent=1))
    print(f"written: {out}")
    return 0 if all(rc == 0 for rc in status.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
