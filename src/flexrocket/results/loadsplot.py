"""The loads figure (`loads.flight.FlightLoads`): the envelopes of the axial load, the shear and
the bending moment along the body; the load diagrams at the critical instant (the largest
equivalent axial load); and the fin-root loads over time."""

from __future__ import annotations

import numpy as np

from ..atomic import atomic_path


def plot_loads(loads, path, *, title: str | None = None) -> None:
    """Four panels, written to ``path`` atomically: the axial load's envelope (max and min
    over the flight at each station, kN, tension positive); the resultant shear's and the
    resultant bending moment's largest magnitudes; the diagrams at the critical instant; the
    fin-root bending moments over time.

    Parameters
    ----------
    loads : loads.flight.FlightLoads
        The loads of one flight.
    path : str or path
        The image written; its suffix picks the format.
    title : str, optional
        The figure's title.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = loads.stations
    L = loads.loads
    shear = np.hypot(L[..., 1], L[..., 2])
    bend = np.hypot(L[..., 4], L[..., 5])
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), constrained_layout=True)
    ax = axes[0, 0]
    with np.errstate(all="ignore"):
        hi, lo = np.nanmax(L[..., 0], axis=0), np.nanmin(L[..., 0], axis=0)
    ax.fill_between(s, lo / 1e3, hi / 1e3, color="#4c72b0", alpha=0.3, label="envelope")
    ax.plot(s, hi / 1e3, color="#4c72b0", lw=1)
    ax.plot(s, lo / 1e3, color="#4c72b0", lw=1)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("station aft of the nose tip [m]")
    ax.set_ylabel("axial load N [kN] (tension +)")
    ax.set_title("axial load over the flight", fontsize=9)
    ax = axes[0, 1]
    ax.plot(s, np.nanmax(shear, axis=0), "o-", ms=3, label="|V| max [N]")
    ax2 = ax.twinx()
    ax2.plot(s, np.nanmax(bend, axis=0), "s-", ms=3, color="#dd8452", label="|M_b| max [N m]")
    ax.set_xlabel("station aft of the nose tip [m]")
    ax.set_ylabel("largest shear |V| [N]")
    ax2.set_ylabel("largest bending moment |M_b| [N m]", color="#dd8452")
    ax.set_title("shear and bending: largest over the flight", fontsize=9)
    ax = axes[1, 0]
    crit = loads.critical()
    if crit is not None:
        k = int(np.argmin(np.abs(loads.time - crit["time_s"])))
        ax.plot(s, L[k, :, 0] / 1e3, "o-", ms=3, label="N [kN]")
        ax.plot(s, shear[k] / 1e3, "s-", ms=3, label="|V| [kN]")
        ax.plot(s, bend[k] / 1e3, "^-", ms=3, label="|M_b| [kN m]")
        ax.axvline(crit["station_m"], color="k", ls=":", lw=1)
        ax.set_title(f"at the critical instant, t = {crit['time_s']:.2f} s (largest P_eq "
                     f"{crit['value'] / 1e3:.3g} kN at {crit['station_m']:.2f} m)", fontsize=9)
        ax.legend(fontsize=7)
    ax.set_xlabel("station aft of the nose tip [m]")
    ax = axes[1, 1]
    for i, fin in enumerate(loads.fins):
        ax.plot(loads.time, loads.fin_root[:, i, 1], lw=1, label=f"{fin} bending")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("fin-root bending moment [N m]")
    ax.set_title("fin roots", fontsize=9)
    if loads.fins:
        ax.legend(fontsize=7)
    fig.suptitle(title or "structural loads (force summation)")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


__all__ = ["plot_loads"]
