"""Plot the built-in estimator against the Missile DATCOM fixture: ``docs/estimator_vs_datcom.png``.

The geometry is the DATCOM body-tail case (tests/data/datcom, REV 3/99 listing) read from
its echoed input namelists and converted to SI; DATCOM's numbers come from
:func:`flexrocket.aero.datcom.read_for006`. Run from the repository root::

    PYTHONPATH=src python3 docs/make_estimator_plot.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from flexrocket.aero.datcom import read_for006  # noqa: E402
from flexrocket.aero.datcom_convert import to_aero_table, vehicle_from_case  # noqa: E402
from flexrocket.aero.estimator import estimate, fin_cn_alpha, fin_geometry  # noqa: E402
from flexrocket.geometry import Vehicle  # noqa: E402
from flexrocket.materials import LIBRARY  # noqa: E402

FIXTURE = ROOT / "tests" / "data" / "datcom" / "benchmarkDataForMissileDatcomData.dat"
FT = 0.3048
ALU = LIBRARY["aluminium-6061-t6"]


def datcom_vehicle(case) -> Vehicle:
    """Same construction as tests/test_estimator.py::datcom_vehicle."""
    return vehicle_from_case(case, material=ALU, name="datcom-body-tail")

def main() -> None:
    case = read_for006(FIXTURE).case("body-fin-1")
    table = to_aero_table(case)
    v = datcom_vehicle(case)
    xm = table.moment_reference
    scale = v.reference_area / table.reference_area  # DATCOM's SREF 0.1963 ft² is rounded
    sea = {"density": 1.225, "speed_of_sound": 340.294}
    re_per_m = case.inputs["FLTCON"]["REN"][0] / FT  # DATCOM's Reynolds number per unit length

    mach = np.linspace(0.1, 4.5, 441)
    est = estimate(v, mach, moment_reference=xm, dynamic_viscosity=1.789e-5, **sea)
    g = fin_geometry(v.fins[0], v.fin_root_radius(0))
    fin_set = 2.0 * est.fins[0]("cn_alpha", mach) * scale
    # axial force at DATCOM's Reynolds number per length, Mach by Mach
    ca_line = np.array([
        float(estimate(v, [m], moment_reference=xm, fin_profile="wedge",
                       dynamic_viscosity=1.225 * m * 340.294 / re_per_m, **sea)
              .total("ca", m)) * scale
        for m in mach
    ])  # fmt: skip

    dm = case.mach
    d_cna, d_cp = table("cn_alpha", dm), table("cp", dm)
    d_ca = table("ca", dm, 0.0)
    e_cna = est.total("cn_alpha", dm) * scale
    e_cp = est.total("cp", dm)

    fig, axs = plt.subplots(1, 3, figsize=(15, 4.6))
    ax = axs[0]
    ax.plot(mach, est.total("cn_alpha", mach) * scale, "C0-", label="estimator, total")
    ax.plot(mach, fin_set, "C0--", lw=1, label="estimator, fin set (4 panels, K_T(B) + K_B(W))")
    ax.plot(mach, est.body("cn_alpha", mach) * scale, "C0:", lw=1, label="estimator, body")
    ax.plot(mach, 2 * fin_cn_alpha(g, mach, v.reference_area) * scale, "C2-.", lw=1,
            label="estimator, 2 isolated panels")
    ax.plot(dm, d_cna, "C3o", label="Missile DATCOM, total")
    for m, e, d in zip(dm, e_cna, d_cna, strict=True):
        ax.annotate(f"{100 * (e / d - 1):+.1f} %", (m, d), textcoords="offset points",
                    xytext=(4, 6), fontsize=8, color="C3")
    ax.axvspan(0.9, 1.2, color="0.9", zorder=0)
    ax.set(xlabel="Mach", ylabel="C_Nα [1/rad] (S_ref = 0.1963 ft²)",
           title="Normal-force slope at α = 0")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)

    ax = axs[1]
    ax.plot(mach, est.total("cp", mach), "C0-", label="estimator")
    ax.plot(dm, d_cp, "C3o", label="Missile DATCOM")
    for m, e, d in zip(dm, e_cp, d_cp, strict=True):
        ax.annotate(f"{100 * (e / d - 1):+.1f} %", (m, d), textcoords="offset points",
                    xytext=(4, -12), fontsize=8, color="C3")
    ax.axhline(xm, color="0.5", lw=0.8, ls="--")
    ax.text(0.15, xm + 0.01, "moment centre XCG = 4 ft", fontsize=7, color="0.4")
    ax.axvspan(0.9, 1.2, color="0.9", zorder=0)
    ax.set(xlabel="Mach", ylabel="centre of pressure [m from nose tip]",
           title="Centre of pressure at α = 0")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)

    ax = axs[2]
    ax.plot(mach, ca_line, "C0-", label="estimator (wedge fins, Re/L as DATCOM)")
    ax.plot(dm, d_ca, "C3o", label="Missile DATCOM")
    ax.axvspan(0.9, 1.2, color="0.9", zorder=0)
    ax.set(xlabel="Mach", ylabel="C_A at α = 0", title="Axial force, power off")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.suptitle("flexrocket estimator vs Missile DATCOM REV 3/99 — body-tail case of the "
                 "fixture (ogive L/D = 3, body L/D = 16, 4 fins)", fontsize=10)
    fig.tight_layout()
    out = ROOT / "docs" / "estimator_vs_datcom.png"
    fig.savefig(out, dpi=130)
    print(f"wrote {out}")
    for m, e, d, ep, dp in zip(dm, e_cna, d_cna, e_cp, d_cp, strict=True):
        print(f"M {m:.1f}: C_Na {e:.3f} vs {d:.3f} ({100 * (e / d - 1):+.1f} %), "
              f"cp {ep:.4f} vs {dp:.4f} m ({100 * (ep / dp - 1):+.1f} %)")


if __name__ == "__main__":
    main()
