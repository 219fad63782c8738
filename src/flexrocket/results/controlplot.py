"""Bode plots of control-design plants: gyro and accelerometer over the TVC gimbal, rigid against
flexible, with the structural poles marked (`control.plants.bode_study`)."""

from __future__ import annotations

import numpy as np

from ..atomic import atomic_path

STRUCTURAL = ("bending", "fin", "torsion")


def plot_bode(study: dict, path, *, title: str | None = None,
              frequency_hz: np.ndarray | None = None) -> None:
    """Magnitude and phase of gyro_fwd_y, gyro_aft_y (left) and accel_fwd_z, accel_aft_z
    (right) over tvc_pitch, flexible (solid) and rigid (dashed), the flexible plant's
    bending and fin poles as vertical lines; written to ``path`` atomically.

    Parameters
    ----------
    study : dict
        `control.plants.bode_study`'s: ``flexible`` and ``rigid`` (`control.plant.Plant`
        with the ``tvc_pitch`` input and those outputs), ``stations`` (fwd, aft) [m] and
        ``antinode`` [m].
    path : str or path
        The image written; its suffix picks the format.
    title : str, optional
        The figure's title (default: the flight point and the antinode).
    frequency_hz : ndarray, optional
        The frequencies [Hz] drawn (default 1500 log-spaced from 0.1 to 500 Hz).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = np.logspace(-1, np.log10(500.0), 1500) if frequency_hz is None else frequency_hz
    flex, rigid = study["flexible"], study["rigid"]
    fwd, aft = study["stations"]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True, constrained_layout=True)
    panels = (("gyro", "y", "pitch gyro / TVC [(rad/s)/rad]"),
              ("accel", "z", "normal accelerometer / TVC [(m/s²)/rad]"))
    for col, (kind, axis, label) in enumerate(panels):
        for where, station, color in (("fwd", fwd, "C0"), ("aft", aft, "C3")):
            name = f"{kind}_{where}_{axis}"
            for plant, style, tag in ((flex, "-", "flexible"), (rigid, "--", "rigid")):
                G = plant.frequency_response(name, "tvc_pitch", f)
                lab = f"{tag}, station {station:.2f} m"
                axes[0, col].loglog(f, np.abs(G), style, color=color, lw=1.2, label=lab)
                axes[1, col].semilogx(f, np.degrees(np.unwrap(np.angle(G))), style,
                                      color=color, lw=1.2)
        axes[0, col].set_title(label)
        axes[1, col].set(xlabel="frequency [Hz]", ylabel="phase [deg]")
        axes[0, col].set_ylabel("magnitude")
        axes[0, col].legend(fontsize=7, loc="lower left")
    marked = set()
    for p in flex.pole_table():
        if p["imag"] <= 0 or not any(k in p["kind"] for k in STRUCTURAL):
            continue
        fr = p["frequency_hz"]
        group = f"fin {p['kind'].split()[-1]}" if p["kind"].startswith("fin") else p["kind"]
        if fr > f[-1]:
            continue
        for ax in axes.ravel():
            ax.axvline(fr, color="0.6", lw=0.6, ls=":")
        if group in marked:  # one label per kind: the fins' poles cluster
            continue
        marked.add(group)
        axes[0, 0].annotate(f"{group} {fr:.0f} Hz", (fr, 1.0), xycoords=("data",
                            "axes fraction"), rotation=90, va="top", ha="right", fontsize=6,
                            color="0.4")
    fig.suptitle(title or f"TVC plant at Mach {flex.point.mach:.2f}, "
                 f"{flex.point.altitude / 1e3:.1f} km (bending antinode at station "
                 f"{study['antinode']:.2f} m)")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=130)
    plt.close(fig)


__all__ = ["plot_bode"]
