"""Drawing of the aerodynamic summary (`flexrocket aero --plot`), matplotlib, written atomically."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..atomic import atomic_path


def _values(v) -> np.ndarray:
    """List with nulls → float array with NaN."""
    return np.array([np.nan if x is None else float(x) for x in v], dtype=float)


def _component_groups(components: Mapping[str, Mapping]) -> list[tuple[str, str, Mapping, bool]]:
    """(name, label, entry, is_fin) per body and per group of consecutive identical fins."""
    groups: list[tuple[list[str], Mapping]] = []
    for name, entry in components.items():
        if (groups and name.startswith("fin-") and groups[-1][0][0].startswith("fin-")
                and groups[-1][1] == entry):
            groups[-1][0].append(name)
        else:
            groups.append(([name], entry))
    out = []
    for names, entry in groups:
        fin = names[0].startswith("fin-")
        name = names[0] if len(names) == 1 else f"{names[0]}…{names[-1]}"
        label = name + ((" (one panel each)" if len(names) > 1 else " (one panel)") if fin
                        else "")
        out.append((name, label, entry, fin))
    return out


def plot_aero(summary: Mapping[str, Any], path: str | os.PathLike, *, dpi: int = 120) -> None:
    """Draw :func:`flexrocket.aero.summary.aero_summary`'s object to ``path`` (PNG, PDF, SVG…
    from the suffix), atomically: C_Nα over Mach (total and per component), centre-of-pressure
    and CG stations, C_A, and the static margin in calibres.

    Parameters
    ----------
    summary : mapping
        The JSON-like summary: ``mach``, ``total`` and ``components`` (``cn_alpha_per_rad``,
        ``cp_m``, ``ca`` per Mach; None entries are gaps), ``cg_m``, ``static_margin_cal``,
        the reference area [m²] and length or diameter [m], ``source``, optional ``vehicle``
        and ``notes``.
    path : str or path
        The image written; its suffix picks the format.
    dpi : int
        Resolution [dots per inch].
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mach = _values(summary["mach"])
    order = np.argsort(mach)
    mach = mach[order]
    few = mach.size <= 12
    mk = {"marker": "o", "ms": 4} if few else {}
    total = summary["total"]
    groups = _component_groups(summary.get("components", {}))
    colours = [f"C{i}" for i in range(10)]

    fig, axs = plt.subplots(2, 2, figsize=(12.5, 8.6), sharex=True)
    ax_cn, ax_cp, ax_ca, ax_sm = axs[0, 0], axs[0, 1], axs[1, 0], axs[1, 1]

    def line(ax, entry, key, colour, label, style="-", lw=1.5):
        y = _values(entry[key])[order]
        if np.all(np.isnan(y)):
            return
        ax.plot(mach, y, style, color=colour, lw=lw, label=label, **mk)

    line(ax_cn, total, "cn_alpha_per_rad", "k", "total", lw=2.2)
    line(ax_cp, total, "cp_m", "k", "total cp", lw=2.2)
    line(ax_ca, total, "ca", "k", "total", lw=2.2)
    for i, (name, label, entry, fin) in enumerate(groups):
        c = colours[i % len(colours)]
        style = "--" if fin else "-"
        line(ax_cn, entry, "cn_alpha_per_rad", c, label, style)
        line(ax_cp, entry, "cp_m", c, f"{name} cp", style)
        line(ax_ca, entry, "ca", c, label, style)

    cg = float(summary["cg_m"])
    ax_cp.axhline(cg, color="C3", lw=1.6, ls="-.", label=f"CG {cg:.3f} m")
    sm = _values(summary["static_margin_cal"])[order]
    ax_sm.plot(mach, sm, "-", color="C2", lw=2.2, label="(cp − CG) / d_ref", **mk)
    ax_sm.axhline(0.0, color="0.4", lw=1.0, ls=":")
    lo, hi = ax_sm.get_ylim()
    lo, hi = min(lo, -0.12 * (hi - lo)), max(hi, 0.5)
    ax_sm.axhspan(lo, 0.0, color="C3", alpha=0.08, zorder=0)
    ax_sm.set_ylim(lo, hi)
    ax_sm.text(0.02, 0.5 * lo, "statically unstable", transform=ax_sm.get_yaxis_transform(),
               fontsize=8, color="C3", va="center")

    d_ref = summary.get("reference_diameter_m", summary["reference_length_m"])
    s_ref = summary["reference_area_m2"]
    ax_cn.set(ylabel=r"$C_{N_\alpha}$ [1/rad]",
              title=f"Normal-force slope at α = 0 (S_ref = {s_ref * 1e4:.4g} cm²)")
    ax_cp.set(ylabel="station from the nose tip [m]", title="Centre of pressure and CG")
    ax_ca.set(ylabel=r"$C_A$ at α = 0 [–]", title="Axial force at α = 0, power off",
              xlabel="Mach")
    ax_sm.set(ylabel="static margin [calibres]", xlabel="Mach",
              title=f"Static margin (d_ref = {d_ref * 1e3:.4g} mm)")
    for ax in axs.flat:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    vehicle = summary.get("vehicle")
    head = f"{vehicle} — " if vehicle else ""
    fig.suptitle(f"{head}aerodynamics from {summary['source']}", fontsize=11)
    notes = summary.get("notes") or []
    if notes:
        fig.text(0.01, 0.005, "note: " + "; ".join(notes), fontsize=7, color="0.35",
                 wrap=True)
    fig.tight_layout(rect=(0, 0.03 if notes else 0, 1, 1))
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi)
    plt.close(fig)


__all__ = ["plot_aero"]
