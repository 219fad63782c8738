"""Plots of a flight: trajectory, altitude and speed, Mach and dynamic pressure, angles of
attack, the fins' tip deflection and twist — flexible against rigid when both are given."""

from __future__ import annotations

import numpy as np

from ..atomic import atomic_path


def plot_flight(flight, path, *, rigid=None, title: str | None = None) -> None:
    """Six panels of ``flight`` (a `results.flight.Flight`), the ``rigid`` run dashed over it,
    written to ``path`` atomically.

    Parameters
    ----------
    flight : results.flight.Flight
        The flight drawn (labelled ``flexible``).
    path : str or path
        The image written; its suffix picks the format.
    rigid : results.flight.Flight, optional
        A rigid-body run of the same flight, dashed in the trajectory, height, Mach and angle
        panels.
    title : str, optional
        The figure's title (default the dataset's ``title`` attribute).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ds = flight.dataset
    t = ds["time"].values
    fig, ax = plt.subplots(2, 3, figsize=(15, 8.5), constrained_layout=True)
    runs = [(ds, "flexible", "-")]
    if rigid is not None:
        runs.append((rigid.dataset, "rigid", "--"))
    for d, label, ls in runs:
        tt = d["time"].values
        pos = d["position_m"].values
        ground = np.hypot(pos[:, 0] - pos[0, 0], pos[:, 1] - pos[0, 1])
        ax[0, 0].plot(ground / 1e3, d["height_m"].values / 1e3, ls, label=label)
        ax[0, 1].plot(tt, d["height_m"].values / 1e3, ls, color="C0", label=f"height ({label})")
        ax[0, 2].plot(tt, d["mach"].values, ls, color="C0", label=f"Mach ({label})")
        ax[1, 0].plot(tt, d["alpha_deg"].values, ls, color="C0", label=f"α ({label})")
        ax[1, 0].plot(tt, d["beta_deg"].values, ls, color="C1", label=f"β ({label})")
    ax[0, 0].set(xlabel="ground range [km]", ylabel="height above the site [km]",
                 title="trajectory")
    ax[0, 0].legend()
    ax[0, 1].set(xlabel="t [s]", ylabel="height [km]", title="height and speed")
    sp = ax[0, 1].twinx()
    sp.plot(t, ds["speed_mps"].values, color="C3")
    sp.set_ylabel("speed [m/s]", color="C3")
    ax[0, 2].set(xlabel="t [s]", ylabel="Mach", title="Mach and dynamic pressure")
    qq = ax[0, 2].twinx()
    qq.plot(t, ds["dynamic_pressure_pa"].values / 1e3, color="C3")
    qq.set_ylabel("q̄ [kPa]", color="C3")
    ax[1, 0].set(xlabel="t [s]", ylabel="[deg]", title="angle of attack and sideslip (CG)")
    ax[1, 0].legend(fontsize=8)
    fin = ds["fin_tip_deflection_m"].values
    if fin.size:
        for k in range(fin.shape[1]):
            ax[1, 1].plot(t, fin[:, k] * 1e3, lw=0.8, label=f"fin {k + 1}")
        ax[1, 1].legend(fontsize=8)
        tw = ds["fin_tip_twist_deg"].values
        for k in range(tw.shape[1]):
            ax[1, 2].plot(t, tw[:, k], lw=0.8, label=f"fin {k + 1}")
        ax[1, 2].legend(fontsize=8)
    else:
        for a in (ax[1, 1], ax[1, 2]):
            a.text(0.5, 0.5, "rigid: no elastic shapes", ha="center", va="center",
                   transform=a.transAxes)
    ax[1, 1].set(xlabel="t [s]", ylabel="[mm]", title="fin-tip deflection (rel. to the root)")
    ax[1, 2].set(xlabel="t [s]", ylabel="[deg]", title="fin-tip twist")
    events = flight.summary.get("events", {})
    for a in (ax[0, 1], ax[0, 2], ax[1, 0], ax[1, 1], ax[1, 2]):
        for name, te in events.items():
            if name in ("rail_exit", "burnout", "max_q", "gust", "apogee"):
                a.axvline(te, color="0.7", lw=0.6)
    fig.suptitle(title or ds.attrs.get("title", "flight"))
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


__all__ = ["plot_flight"]
