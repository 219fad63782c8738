"""The stability diagram (the paper's fig. 7): σ_d contours over fin thickness × Mach for each
model, σ_d = 0 bold, and the neutral curves t_crit(M) of both models together."""

from __future__ import annotations

import numpy as np

from ..atomic import atomic_path


def plot_sweep(res, path, *, title: str | None = None) -> None:
    """One panel per model (filled contours of σ_d, clipped to ±σ_clip, the σ_d = 0 contour
    bold) and one with both models' t_crit(M); written to ``path`` atomically.

    The contours are clipped at ±max(1, the 90th percentile of |σ_d|) [1/s].

    Parameters
    ----------
    res : stability.sweep.SweepResult
        The sweep: σ_d [1/s] per model over thickness × Mach, t_crit [m] per Mach.
    path : str or path
        The image written; its suffix picks the format.
    title : str, optional
        The figure's title.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm

    models = list(res.sigma)
    t_mm = res.spec.thickness * 1e3
    mach = res.spec.mach
    fig, axes = plt.subplots(1, len(models) + 1, figsize=(5.2 * (len(models) + 1), 4.6),
                             constrained_layout=True)
    styles = {"detailed": ("C3", "-"), "planar": ("C0", "--")}
    for ax, m in zip(axes, models, strict=False):
        s = res.sigma[m]
        finite = s[np.isfinite(s)]
        clip = max(1.0, float(np.nanpercentile(np.abs(finite), 90))) if finite.size else 1.0
        sc = np.clip(s, -clip, clip)
        if mach.size > 1 and t_mm.size > 1:
            cs = ax.contourf(mach, t_mm, sc, levels=21, cmap="RdBu_r",
                             norm=TwoSlopeNorm(0.0, -clip, clip))
            ax.contour(mach, t_mm, s, levels=[0.0], colors="k", linewidths=2.2)
            fig.colorbar(cs, ax=ax, label="σ_d [1/s] (clipped)")
        tc = np.array([np.nan if v is None else v for v in res.t_crit.get(m, [])]) * 1e3
        if tc.size:
            ax.plot(mach, tc, "k.", ms=4, label="t_crit (root finding)")
            ax.legend(loc="upper right", fontsize=8)
        ax.set(xlabel="Mach", ylabel="fin thickness [mm]", title=f"{m} model: σ_d")
    ax = axes[-1]
    for m in models:
        tc = np.array([np.nan if v is None else v for v in res.t_crit.get(m, [])]) * 1e3
        color, ls = styles.get(m, ("k", "-"))
        ax.plot(mach, tc, ls, color=color, marker="o", ms=3, label=f"{m}")
    ax.set(xlabel="Mach", ylabel="critical fin thickness [mm]",
           title="neutral curves σ_d = 0 (stable above)")
    ax.set_ylim(0, max(t_mm[-1], 1e-3))
    ax.grid(alpha=0.3)
    ax.legend()
    fig.suptitle(title or "stability diagram: terminal-velocity fall")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


__all__ = ["plot_sweep"]
