"""The Monte Carlo figure: the spread of the apogee and the other summary outputs, and the
landing points with their 1-, 2-, 3-σ ellipses (`montecarlo.Dispersion`)."""

from __future__ import annotations

import math

import numpy as np

from ..atomic import atomic_path

LABELS = {"apogee_m": ("apogee [m]", 1.0), "max_speed_mps": ("max speed [m/s]", 1.0),
          "max_q_pa": ("max q [kPa]", 1e-3), "descent_rate_mps": ("descent rate [m/s]", 1.0),
          "max_alpha_deg": ("max α [deg]", 1.0),
          "max_fin_tip_deflection_m": ("max fin-tip deflection [mm]", 1e3),
          "min_flutter_margin": ("min flutter margin V_f/V", 1.0)}


def plot_dispersion(res, path, *, title: str | None = None) -> None:
    """Histograms of apogee, max speed, max q, descent rate, max α, max fin-tip deflection
    and the minimum flutter margin (with their mean and the 1st and 99th percentiles), the
    convergence of the first one's mean (95 % band) and percentiles with the number of runs,
    the landing map (east, north from the rail's foot) and, with the runs' loads, their
    per-station percentile bands; written to ``path`` atomically.

    Parameters
    ----------
    res : montecarlo.Dispersion
        The Monte Carlo result.
    path : str or path
        The image written; its suffix picks the format.
    title : str, optional
        The figure's title (default: the number of runs and the seed).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [k for k in LABELS if k in res.outputs]
    land = res.landing_ellipses()
    bands = bool(res.station_outputs)
    n_panels = len(names) + (1 if land else 0) + (1 if names else 0) + (1 if bands else 0)
    cols = min(n_panels, 3)
    rows = math.ceil(n_panels / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.8 * rows),
                             constrained_layout=True, squeeze=False)
    axes = axes.ravel()
    for ax, name in zip(axes, names, strict=False):
        label, k = LABELS[name]
        v = res.outputs[name] * k
        v = v[np.isfinite(v)]
        ax.hist(v, bins=max(5, min(40, int(np.sqrt(v.size)) + 1)), color="#4c72b0",
                alpha=0.85)
        st = res.statistics(name)
        for key, style in (("mean", "-"), ("p01", ":"), ("p99", ":")):
            ax.axvline(st[key] * k, color="k", ls=style, lw=1)
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
        ax.set_title(f"mean {st['mean'] * k:.4g}, sd {st['std'] * k:.3g} (p01, p99 dotted)",
                     fontsize=9)
    if names:
        ax = axes[len(names)]
        label, k = LABELS[names[0]]
        conv = res.convergence(names[0])
        n = conv["n"]
        ax.fill_between(n, (conv["mean"] - conv["half_width"]) * k,
                        (conv["mean"] + conv["half_width"]) * k, color="#4c72b0", alpha=0.25,
                        label="mean ± 95 %")
        ax.plot(n, conv["mean"] * k, color="#4c72b0", lw=1.2)
        ax.plot(n, conv["p01"] * k, "k:", lw=1, label="p01, p99")
        ax.plot(n, conv["p99"] * k, "k:", lw=1)
        ax.set_xlabel("runs")
        ax.set_ylabel(label)
        ax.set_title("convergence with the number of runs", fontsize=9)
        ax.legend(fontsize=7)
    if land:
        ax = axes[len(names) + 1]
        x, y = res.outputs["landing_x_m"], res.outputs["landing_y_m"]
        ax.plot(x, y, ".", ms=3, color="#4c72b0", label="landings")
        ax.plot([0], [0], "k^", label="launch")
        cx, cy = land["mean_xy_m"]
        s = np.linspace(0, 2 * np.pi, 181)
        for ell in land["ellipses"]:
            a, b = ell["semi_axes_m"]
            th = math.radians(ell["angle_deg"])
            u, w = a * np.cos(s), b * np.sin(s)
            ax.plot(cx + u * math.cos(th) - w * math.sin(th),
                    cy + u * math.sin(th) + w * math.cos(th), lw=1,
                    label=f"{ell['sigma']} σ")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("east [m]")
        ax.set_ylabel("north [m]")
        ax.legend(fontsize=7)
        ax.set_title("landing", fontsize=9)
    if bands:
        ax = axes[n_panels - 1]
        st = np.asarray(res.stations)
        twin = ax.twinx()
        for axis, key, label, k, color in (
                (ax, "equivalent_axial_n", "P_eq [kN]", 1e-3, "#4c72b0"),
                (twin, "bending_nm", "|M_b| [N m]", 1.0, "#dd8452")):
            v = res.station_outputs[key] * k
            with np.errstate(all="ignore"):
                p01, p50, p99 = (np.nanpercentile(v, q, axis=0) for q in (1, 50, 99))
            axis.fill_between(st, p01, p99, color=color, alpha=0.25)
            axis.plot(st, p50, color=color, lw=1.2, label=f"{label}: p50, p01–p99")
            axis.set_ylabel(f"largest {label} over each flight", color=color)
        ax.set_xlabel("station aft of the nose tip [m]")
        ax.set_title("structural loads over the runs", fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
        twin.legend(fontsize=7, loc="lower right")
    for ax in axes[n_panels:]:
        ax.set_visible(False)
    fig.suptitle(title or f"Monte Carlo: {res.n_runs} runs, seed {res.seed}")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)
    plt.close(fig)


__all__ = ["plot_dispersion"]
