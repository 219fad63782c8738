"""Figures of controllers flying: a controlled flight's sensors, commands and actuators, and
the control–structure interaction study's time histories and loop gains
(`control.csi.csi_study`)."""

from __future__ import annotations

import numpy as np

from ..atomic import atomic_path

CSI_COLORS = {"rigid": "C0", "flexible": "C3", "notch": "C2", "moved": "C1"}


def plot_control_flight(flight, path, *, title: str | None = None) -> None:
    """A controlled flight's record (its dataset's ``control_time`` variables): the readings
    (top), the commands and the actuators' positions with the samples at a limit shaded
    (middle), the elastic part of each gyro's reading (bottom); written atomically.

    Parameters
    ----------
    flight : results.flight.Flight
        A flight with a controller's record (`Flight.with_control`).
    path : str or path
        The image written; its suffix picks the format.
    title : str, optional
        The figure's title.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ds = flight.dataset
    t = ds["control_time"].values
    names = list(ds.data_vars)
    readings = [n for n in names if n.startswith("reading_")]
    commands = [n for n in names if n.startswith("command_")]
    elastic = [n for n in names if n.startswith("elastic_")]
    rows = 3 if elastic else 2
    fig, axes = plt.subplots(rows, 1, figsize=(10, 2.6 * rows + 0.6), sharex=True,
                             constrained_layout=True)
    ax = axes[0]
    for n in readings[:8]:
        ax.plot(t, ds[n].values, lw=0.8, label=f"{n[8:]} [{ds[n].attrs.get('units', '')}]")
    ax.set_ylabel("readings")
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    ax = axes[1]
    for n in commands:
        name = n[8:]
        (line,) = ax.plot(t, ds[n].values, lw=0.8, ls="--", label=f"{name} command")
        ax.plot(t, ds[f"actuator_{name}"].values, lw=1.0, color=line.get_color(),
                label=f"{name} position")
        sat = ds[f"saturated_{name}"].values > 0
        if np.any(sat):
            ax.fill_between(t, 0, 1, where=sat, color=line.get_color(), alpha=0.12,
                            transform=ax.get_xaxis_transform(), lw=0)
    ax.set_ylabel("actuators (shaded: at a limit)")
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    if elastic:
        ax = axes[2]
        for n in elastic[:6]:
            ax.plot(t, ds[n].values, lw=0.7, label=n[8:])
        ax.set_ylabel("elastic part of the gyros [rad/s]")
        ax.legend(fontsize=7, ncol=3, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    ctl = flight.summary.get("control", {})
    fig.suptitle(title or f"controller {ctl.get('controller', '?')} at "
                 f"{ctl.get('rate_hz', 0):g} Hz")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


def plot_csi_study(study, path, *, title: str | None = None) -> None:
    """The control–structure interaction study (`control.csi.CSIStudy`): the pitch gyro's
    elastic part after a rate kick in each configuration (left), the loop gain's magnitude
    and phase over frequency (right) with the first bending frequency marked; atomically.

    Parameters
    ----------
    study : control.csi.CSIStudy
        The study (flown: the configurations carry their time histories).
    path : str or path
        The image written.
    title : str, optional
        The figure's title.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(12, 6.5), constrained_layout=True)
    grid = fig.add_gridspec(2, 2)
    ax_t = fig.add_subplot(grid[:, 0])
    ax_m = fig.add_subplot(grid[0, 1])
    ax_p = fig.add_subplot(grid[1, 1], sharex=ax_m)
    f = study.frequency_hz
    labels = {"rigid": "rigid", "flexible": "flexible, gyro at {st:.2f} m",
              "notch": "flexible + notch at {nf:.1f} Hz", "moved": "flexible, gyro moved to "
              "{st:.2f} m"}
    for name, cfg in study.configs.items():
        text = labels[name].format(st=cfg.station, nf=cfg.notch_hz or 0.0)
        pole = cfg.elastic_pole
        if pole is not None:
            text += f" (σ = {pole.real:+.2f} 1/s)"
        color = CSI_COLORS.get(name)
        if cfg.time is not None and name != "rigid":
            ax_t.plot(cfg.time, cfg.elastic, lw=0.8, label=text, color=color)
        L = cfg.loop
        ax_m.semilogy(f, np.abs(L), lw=1.0, label=text, color=color)
        ax_p.plot(f, np.degrees(np.angle(L)), lw=1.0, color=color)
    for ax in (ax_m, ax_p):
        ax.axvline(study.bending_hz, color="k", lw=0.6, ls=":")
    ax_m.axhline(1.0, color="k", lw=0.6)
    ax_p.axhline(-180.0, color="k", lw=0.6)
    ax_p.axhline(180.0, color="k", lw=0.6)
    ax_t.set_xlabel("time after the kick [s]")
    ax_t.set_ylabel("elastic part of the pitch gyro [rad/s]")
    ax_t.legend(fontsize=8)
    ax_m.set_ylabel("|L| (loop gain at the gimbal)")
    ax_m.legend(fontsize=7)
    ax_p.set_ylabel("phase of L [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    fig.suptitle(title or f"TVC rate loop (kp {study.kp:g}, ki {study.ki:g}, "
                 f"{study.rate:g} Hz) designed rigid: phase margin "
                 f"{study.phase_margin_deg:.0f}° at {study.crossover_hz:.1f} Hz; first "
                 f"bending {study.bending_hz:.1f} Hz")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


__all__ = ["plot_control_flight", "plot_csi_study"]
