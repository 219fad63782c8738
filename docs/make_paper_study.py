"""The figures of ``docs/paper-study.md`` (issue #31): the paper's stability study on the example
and on a family of vehicles, with the three models side by side.

Run from the repository root (a few minutes on 2 cores)::

    python docs/make_paper_study.py [--write-family] [--executor processes:2]

``--write-family`` (re)writes the family's case files in ``examples/family/`` first. Then, for
the example and each member: the free-free first bending and the root-clamped fin frequencies;
the sweep of σ_d over fin thickness × Mach for the detailed model (its shapes reduced afresh at
each thickness, ``--basis fresh``: the model ``stability`` analyses) and the planar model with
its fin calibrated on the FE fin (``--planar-fin calibrated``), for the planar model with the
strip formulas' spring, and for the detailed model on the sweep's fast union basis; t_crit of
each and the ratios; the mode that goes unstable just below each t_crit (its kind and
frequency); and the drop test at points beside t_crit
(`stability.timedomain.gust_response_check`). Writes ``docs/paper_study.json`` and
``docs/paper_family.png`` and prints the tables the page quotes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FAMILY_DIR = ROOT / "examples" / "family"
MACH = (0.8, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0)
THICKNESS = "0.3mm:4mm:38"
CHECK_MACH = (1.0, 2.5)  # the drop tests: at these Mach numbers, 0.9 and 1.1 × t_crit
D = 0.152  # the family's diameter [m], the example's

# (file stem, L/D, wall [mm], what the member stands for)
FAMILY = (
    ("ld10", 10, 2.5, "short and stiff: the body's first bending above the fins' flutter "
     "frequency, and a static margin that runs out at Mach 2.5-3"),
    ("ld15", 15, 2.0, "the body's first bending near the fins' flutter frequency (0.8 of it)"),
    ("ld25", 25, 1.5, "longer, thinner walls: the first bending a third of the fins' flutter "
     "frequency"),
    ("ld30", 30, 1.5, "slender: the first bending a quarter of the fins' flutter frequency"),
    ("ld40", 40, 1.2, "very slender and light: the first bending at 15 Hz, a sixth of the "
     "fins' flutter frequency"),
)


def member_toml(stem: str, ld: float, wall_mm: float, about: str) -> str:
    """A family member's case file: the example's fins, nose, diameter and point masses on an
    airframe of L/D ``ld`` with ``wall_mm`` aluminium walls."""
    nose, length = 0.55, ld * D
    body = length - nose
    shares = (("payload", 0.70 / 2.45), ("recovery-avionics", 0.45 / 2.45),
              ("motor", 1.30 / 2.45))  # the example's three sections, in proportion
    masses = (("payload", 0.90, 4.0, (0.012, 0.05, 0.05)),
              ("recovery", 1.38, 3.0, (0.008, 0.02, 0.02)),
              ("avionics", 1.60, 2.5, (0.006, 0.008, 0.008)),
              ("motor-case", 2.32, 8.0, (0.039, 0.98, 0.98)),
              ("propellant", 2.32, 17.0, (0.047, 1.74, 1.74)),
              ("nozzle-aft-closure", 2.93, 2.0, (0.004, 0.004, 0.004)))
    import textwrap

    head = textwrap.wrap(f"The paper-study family, L/D = {ld:g}: {about}.", 94)
    out = ["\n".join(f"# {line}" for line in head) + f"""
#
# docs/paper-study.md (issue #31) runs the paper's stability study on this family: the
# example's fins (four 0.30 / 0.12 m trapezoids, 0.15 m span, 45 deg leading-edge sweep,
# aluminium), nose (0.55 m von Karman, G10) and 0.152 m diameter, on an airframe {length:.3f} m
# long with {wall_mm:g} mm aluminium walls. The point masses are the example's (payload,
# recovery, avionics, motor case, propellant, nozzle), their stations scaled with the body
# length, so the mass distribution keeps its shape while the airframe's first bending moves
# past the fins' flutter frequency. A drop-test and stability case (no [motor]): flexrocket
# modes / drop / stability / sweep. Written by docs/make_paper_study.py --write-family.

[vehicle]
name = "paper-study-family-ld{ld:g}"

[nose]
shape = "von-karman"
length = "0.55 m"
wall_thickness = "2.5 mm"
material = "g10"
"""]
    for name, share in shares:
        out.append(f"""[[body]]
name = "{name}"
length = "{body * share:.4f} m"
outer_diameter = "0.152 m"
wall_thickness = "{wall_mm:g} mm"
material = "aluminium-6061-t6"
""")
    out.append(f"""[fins]
count = 4
root_chord = "0.30 m"
tip_chord = "0.12 m"
span = "0.15 m"
sweep = "0.15 m"
thickness = "3 mm"
position = "{length - 0.32:.4f} m"              # root TE 2 cm ahead of the aft end
roll_offset = "0 deg"
material = "aluminium-6061-t6"
""")
    for name, station, mass, inertia in masses:
        s = nose + (station - nose) * body / 2.45
        out.append(f"""[[point_mass]]
name = "{name}"
station = "{s:.4f} m"
mass = "{mass:g} kg"
inertia = ["{inertia[0]:g} kg*m^2", "{inertia[1]:g} kg*m^2", "{inertia[2]:g} kg*m^2"]
""")
    out.append(f"""[mesh]
body_element_length = "3 cm"
fin_chordwise = 10
fin_spanwise = 6

[aero]
source = "estimator"

[drop]
altitude = "10 km"
[drop.gust]
speed = "10 m/s"
length = "100 m"
time = "35 s"
direction = "270 deg"

[sweep]
thickness = "{THICKNESS}"
mach = "{','.join(f'{m:g}' for m in MACH)}"
model = "both"
planar_fin = "calibrated"
""")
    return "\n".join(out)


def write_family() -> None:
    from flexrocket.atomic import write_text_atomic

    FAMILY_DIR.mkdir(parents=True, exist_ok=True)
    for stem, ld, wall, about in FAMILY:
        write_text_atomic(FAMILY_DIR / f"{stem}.toml", member_toml(stem, ld, wall, about))


def _below(res, model: str, j: int, t_crit: float | None) -> dict | None:
    """The mode with the largest real part at the grid thickness just below ``t_crit``."""
    if t_crit is None:
        return None
    ts = res.spec.thickness
    i = int(np.searchsorted(ts, t_crit)) - 1
    if i < 0:
        return None
    lam = res.eigen[model][i, j, 0]  # the leading eigenvalue there (largest real part)
    if not np.isfinite(lam):
        return None
    return {"thickness_m": float(ts[i]), "kind": str(res.kinds[model][i, j]),
            "real": float(lam.real), "frequency_hz": abs(float(lam.imag)) / (2 * np.pi)}


def study(path: Path, executor: str) -> dict:
    from flexrocket import load_case
    from flexrocket.fem.modal import fin_root_clamped_modes

    case = load_case(path)
    modes = case.modes(4)
    f_el = modes.frequencies_hz[modes.n_rigid:]
    kinds = modes.kinds[modes.n_rigid:]
    bending = float(f_el[[k.startswith("bending") for k in kinds].index(True)])
    fin = fin_root_clamped_modes(case.model(), 4)["fin-1"]
    out = {"case": str(path.relative_to(ROOT)), "length_m": case.vehicle.length,
           "mass_kg": case.model().mass_properties().mass, "first_bending_hz": bending,
           "fin_flap_hz": float(fin.frequencies_hz[fin.kinds.index("fin-flap")]),
           "fin_torsion_hz": float(fin.frequencies_hz[fin.kinds.index("fin-torsion")]),
           "mach": list(MACH)}
    # the detailed model as `stability` analyses it: the case's shapes at each thickness
    both = case.sweep(THICKNESS, list(MACH), models=("detailed", "planar"),
                      planar_dof="calibrated", executor=executor, progress=True,
                      check_basis=False, basis="fresh")
    union = case.sweep(THICKNESS, list(MACH), models=("detailed",), executor=executor,
                       progress=True, check_basis=False, basis="union")
    strip = case.sweep(THICKNESS, list(MACH), models=("planar",), planar_dof="torsion",
                       executor=executor, progress=True, check_basis=False)
    tc = {"detailed": both.t_crit["detailed"], "calibrated": both.t_crit["planar"],
          "strip": strip.t_crit["planar"], "detailed_union": union.t_crit["detailed"]}
    out["t_crit_m"] = tc
    out["ratio_calibrated"] = [None if a is None or b is None else a / b
                               for a, b in zip(tc["detailed"], tc["calibrated"], strict=True)]
    out["ratio_strip"] = [None if a is None or b is None else a / b
                          for a, b in zip(tc["detailed"], tc["strip"], strict=True)]
    out["mechanism"] = {
        "detailed": [_below(both, "detailed", j, t) for j, t in enumerate(tc["detailed"])],
        "calibrated": [_below(both, "planar", j, t) for j, t in enumerate(tc["calibrated"])],
        "strip": [_below(strip, "planar", j, t) for j, t in enumerate(tc["strip"])]}
    out["drop_tests"] = drop_tests(case, tc["detailed"])
    return out


def drop_tests(case, t_crit: list) -> list[dict]:
    """The drop test at 0.9 and 1.1 × the detailed t_crit at the `CHECK_MACH` numbers."""
    from flexrocket.dynamics.equations import FREE
    from flexrocket.dynamics.simulator import Simulator, SolverOptions
    from flexrocket.stability.timedomain import gust_response_check
    from flexrocket.stability.trim import terminal_trim

    checks = []
    for mach in CHECK_MACH:
        t0 = t_crit[MACH.index(mach)]
        if t0 is None:
            continue
        for factor in (0.9, 1.1):
            sys = case.with_fin_thickness(factor * t0).drop_system()
            trim = terminal_trim(sys, mach=mach,
                                 f_free=Simulator(sys, SolverOptions()).f(FREE))
            r = gust_response_check(sys, trim)
            checks.append({"thickness_m": factor * t0, **r})
    return checks


def plot(results: list[dict], target: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(results)
    fig, axes = plt.subplots(1, n, figsize=(2.6 * n, 3.4), sharey=True, layout="constrained")
    for ax, r in zip(np.atleast_1d(axes), results, strict=True):
        for key, style, label in (("detailed", "-o", "detailed"),
                                  ("calibrated", "--s", "planar, calibrated fin"),
                                  ("strip", ":^", "planar, strip spring")):
            t = [np.nan if v is None else 1e3 * v for v in r["t_crit_m"][key]]
            ax.plot(r["mach"], t, style, ms=3, label=label)
        ax.set_title(f"L/D {r['length_m'] / D:.0f}: bending {r['first_bending_hz']:.0f} Hz",
                     fontsize=9)
        ax.set_xlabel("Mach")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("t_crit [mm] (unstable below)")
    np.atleast_1d(axes)[0].legend(fontsize=7)
    fig.savefig(target, dpi=130)


def tables(results: list[dict]) -> str:
    lines = ["| vehicle | L [m] | 1st bending [Hz] | fin flap / torsion [Hz] | "
             + " | ".join(f"M {m:g}" for m in MACH) + " |",
             "|---|---:|---:|---:|" + "---:|" * len(MACH)]
    for r in results:
        cells = [f"{a:.2f}" if a is not None else "—" for a in r["ratio_calibrated"]]
        lines.append(f"| {Path(r['case']).stem} | {r['length_m']:.2f} | "
                     f"{r['first_bending_hz']:.1f} | {r['fin_flap_hz']:.0f} / "
                     f"{r['fin_torsion_hz']:.0f} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--write-family", action="store_true")
    p.add_argument("--executor", default="processes:2")
    p.add_argument("--only", nargs="*", help="case stems to run (default all)")
    p.add_argument("--drop-tests-only", action="store_true",
                   help="redo only the drop tests, at the t_crit of docs/paper_study.json")
    args = p.parse_args()
    if args.write_family:
        write_family()
    if args.drop_tests_only:
        from flexrocket import load_case
        from flexrocket.atomic import write_text_atomic

        path = ROOT / "docs" / "paper_study.json"
        results = json.loads(path.read_text(encoding="utf-8"))
        for r in results:
            print(f"== {r['case']}", file=sys.stderr)
            r["drop_tests"] = drop_tests(load_case(ROOT / r["case"]), r["t_crit_m"]["detailed"])
        write_text_atomic(path, json.dumps(results, indent=1))
        return 0
    cases = [ROOT / "examples" / "sounding_rocket.toml"] + [
        FAMILY_DIR / f"{stem}.toml" for stem, *_ in FAMILY]
    if args.only:
        cases = [c for c in cases if c.stem in args.only]
    results = []
    for c in cases:
        print(f"== {c.name}", file=sys.stderr)
        results.append(study(c, args.executor))
    results.sort(key=lambda r: r["length_m"])
    from flexrocket.atomic import write_text_atomic

    write_text_atomic(ROOT / "docs" / "paper_study.json", json.dumps(results, indent=1))
    plot(results, ROOT / "docs" / "paper_family.png")
    print(tables(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
