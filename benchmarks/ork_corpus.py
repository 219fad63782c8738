"""The OpenRocket corpus table of docs/openrocket.md: every design of
tests/data/openrocket/corpus imported, weighed and flown (flexible body) with the stored drag and
with flexrocket's own estimator, each against the flight OpenRocket stored in the file.

    .venv/bin/python benchmarks/ork_corpus.py [--markdown]

Prints one row per design (mass, CG, apogee, max speed, time to apogee: relative differences to
the stored simulation) and the median and worst of each column; refused designs with their
one-line reason.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
import warnings
from pathlib import Path

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "openrocket"
KEYS = (("apogee_m", "maxaltitude"), ("max_speed_mps", "maxvelocity"),
        ("apogee_time_s", "timetoapogee"))


def _own_drag(path: Path) -> Path:
    """The case without its stored drag table: flexrocket's estimator flies it."""
    text = path.read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if not ln.startswith("drag = ")]
    own = path.with_name(path.stem + "_own.toml")
    own.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return own


def survey(files: list[Path]) -> list[dict]:
    from flexrocket import load_case
    from flexrocket.openrocket.convert import import_ork
    from flexrocket.openrocket.reader import OrkError, read_ork
    from flexrocket.openrocket.selection import select_flight
    from flexrocket.openrocket.storedsim import liftoff_mass_cg

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for ork in files:
            t0 = time.perf_counter()
            row = {"design": ork.stem}
            try:
                path, _ = import_ork(ork, Path(tmp) / f"{ork.stem}.toml")
            except OrkError as exc:
                row["refused"] = str(exc).split(": ", 1)[-1]
                rows.append(row)
                continue
            design = read_ork(ork)
            sim = select_flight(design).simulation
            row["creator"] = design.creator.replace("OpenRocket ", "")
            m_ref, cg_ref = liftoff_mass_cg(sim)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                case = load_case(path)
                mp = case.model().mass_properties()
                row["mass"] = mp.mass / m_ref - 1
                row["cg"] = mp.cg_station / cg_ref - 1
                for label, p in (("stored", path), ("own", _own_drag(path))):
                    s = load_case(p).fly().summary
                    for key, ref in KEYS:
                        row[f"{label}:{key}"] = s[key] / sim.summary[ref] - 1
            row["seconds"] = time.perf_counter() - t0
            rows.append(row)
    return rows


def _pct(x: float) -> str:
    return f"{100 * x:+.1f} %"


def table(rows: list[dict]) -> str:
    cols = ["mass", "cg"] + [f"{d}:{k}" for d in ("stored", "own") for k, _ in KEYS]
    head = ["design", "OpenRocket", "mass", "CG", "apogee", "max speed", "t apogee",
            "apogee (own drag)", "max speed (own)", "t apogee (own)"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    flown = [r for r in rows if "refused" not in r]
    for r in flown:
        out.append(f"| {r['design']} | {r['creator']} | "
                   + " | ".join(_pct(r[c]) for c in cols) + " |")
    for name, fn in (("median |·|", statistics.median), ("worst |·|", max)):
        out.append(f"| **{name}** | | " + " | ".join(
            f"{100 * fn(abs(r[c]) for r in flown):.1f} %" for c in cols) + " |")
    refused = [r for r in rows if "refused" in r]
    if refused:
        out += ["", "| refused at import | reason |", "|---|---|"]
        out += [f"| {r['design']} | {r['refused']} |" for r in refused]
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="*", type=Path,
                    help="designs (default: the corpus and the first fixture)")
    args = ap.parse_args()
    files = args.files or (sorted((DATA / "corpus").glob("*.ork"))
                           + [DATA / "rocket_with_elliptical_fins.ork"])
    t0 = time.perf_counter()
    rows = survey(files)
    print(table(rows))
    print(f"\n{len(files)} designs in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
