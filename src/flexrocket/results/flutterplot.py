"""Fin-flutter figures: V–g and V–f of a fin set, the margins along a flight, and the flutter
speed over fin thickness beside the stability sweep's t_crit."""

from __future__ import annotations

import numpy as np

from ..atomic import atomic_path


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_vg(result, path, *, title: str | None = None) -> None:
    """V–g (damping ratio) and V–f of every branch of ``result`` (`analysis.FinFlutter`), the
    flutter and divergence speeds and TN 4197's estimate marked; written atomically.

    Parameters
    ----------
    result : aeroelastic.analysis.FinFlutter
        One fin set's flutter, with its p–k sweep.
    path : str or path
        The image written; its suffix picks the format (PNG, SVG, PDF, …).
    title : str, optional
        The figure's title (default: the fin set).
    """
    plt = _plt()
    sw = result.sweep
    fig, (ax_g, ax_f) = plt.subplots(2, 1, figsize=(8, 7), sharex=True, constrained_layout=True)
    for r, name in enumerate(sw.names):
        ax_g.plot(sw.speeds, sw.damping_ratio[:, r], lw=1.2, label=name)
        ax_f.plot(sw.speeds, sw.frequency_hz[:, r], lw=1.2)
    ax_g.axhline(0.0, color="k", lw=0.8)
    marks = [(result.tn4197_speed, "TN 4197", "C7", ":")]
    if sw.flutter is not None:
        marks.append((sw.flutter.speed, f"flutter {sw.flutter.speed:.0f} m/s, "
                                        f"{sw.flutter.frequency_hz:.0f} Hz", "r", "--"))
    if sw.divergence_speed is not None:
        marks.append((sw.divergence_speed, "divergence", "m", "-."))
    for v, lab, col, ls in marks:
        for ax in (ax_g, ax_f):
            ax.axvline(v, color=col, ls=ls, lw=1.2, label=lab if ax is ax_g else None)
    a = result.speed_of_sound
    for m in (0.8, 1.0, 1.2):
        ax_f.axvline(m * a, color="0.85", lw=0.8, zorder=0)
    lim = np.nanmax(np.abs(sw.damping_ratio[:, :]))
    ax_g.set(ylabel="damping ratio ζ (−Re p/|p|)", ylim=(-min(lim, 0.3), min(lim, 0.3)))
    ax_f.set(xlabel=f"airspeed [m/s] (altitude {result.altitude:g} m; grey: Mach 0.8, 1, 1.2)",
             ylabel="frequency [Hz]")
    ax_g.legend(fontsize=8, ncol=2)
    ax_g.set_title(title or f"fin set {result.fin.fin_set}: V–g and V–f (p–k)")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)
    plt.close(fig)


def plot_margins(margins, path, *, title: str | None = None) -> None:
    """Flutter margin V_f/V over the flight, per fin set and method; written atomically.

    Parameters
    ----------
    margins : sequence of aeroelastic.analysis.FlightMargins
        Per fin set: the margins over time per method.
    path : str or path
        The image written; its suffix picks the format (PNG, SVG, PDF, …).
    title : str, optional
        The figure's title.
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    styles = {"modal": "-", "tn4197": "--"}
    for k, fm in enumerate(margins):
        for method, m in fm.margins.items():
            ax.plot(fm.time, m, styles.get(method, "-"), color=f"C{k}",
                    label=f"fin set {fm.fin_set}, {method}")
    ax.axhline(1.0, color="r", lw=1.0)
    ax.set(xlabel="time [s]", ylabel="flutter margin V_f / V", yscale="log")
    ax.legend(fontsize=8)
    ax.set_title(title or "fin flutter margin along the ascent")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)
    plt.close(fig)


def plot_thickness(study, path, *, t_crit: dict | None = None, title: str | None = None) -> None:
    """Flutter speed over fin thickness (modal and TN 4197), the flight's max airspeed, and the
    stability sweep's t_crit range per model (``t_crit``: model → [m]) as bands.

    Parameters
    ----------
    study : aeroelastic.study.ThicknessStudy
        Flutter speeds [m/s] per fin set × thickness [m].
    path : str or path
        The image written; its suffix picks the format (PNG, SVG, PDF, …).
    t_crit : dict of str to sequence of float, optional
        Model → t_crit [m] per Mach (None entries skipped), drawn as the band of their range.
    title : str, optional
        The figure's title.
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4.8), constrained_layout=True)
    t_mm = 1e3 * study.thickness
    for k in range(study.tn4197.shape[0]):
        if study.modal is not None:
            ax.plot(t_mm, study.modal[k], "o-", color=f"C{k}",
                    label=f"fin set {k + 1}: modal p–k")
            none = ~np.isfinite(study.modal[k])
            if none.any() and study.speed_checked is not None:
                ax.plot(t_mm[none], np.full(none.sum(), study.speed_checked), "^", color=f"C{k}",
                        label=f"fin set {k + 1}: modal, none up to {study.speed_checked:.0f} m/s")
        ax.plot(t_mm, study.tn4197[k], "s--", color=f"C{k}", alpha=0.7,
                label=f"fin set {k + 1}: TN 4197")
    if study.max_airspeed is not None:
        ax.axhline(study.max_airspeed, color="k", lw=1.0, label="flight's max airspeed")
    for j, (model, vals) in enumerate((t_crit or {}).items()):
        vals = [v for v in vals if v is not None]
        if vals:
            ax.axvspan(1e3 * min(vals), 1e3 * max(vals), color=f"C{j + 4}", alpha=0.15,
                       label=f"t_crit ({model}), over Mach")
    ax.set(xlabel="fin thickness [mm]", ylabel=f"flutter speed at {study.altitude:g} m [m/s]")
    ax.legend(fontsize=8)
    ax.set_title(title or "how thick must the fin be?")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)
    plt.close(fig)


__all__ = ["plot_margins", "plot_thickness", "plot_vg"]
