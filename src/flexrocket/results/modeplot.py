"""Drawings of mode shapes (matplotlib, written atomically)."""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from ..atomic import atomic_path
from ..fem.modal import ModalResult
from ..fem.model import FEModel


def node_displacements(model: FEModel, shape: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(n_nodes, 3) translations and (n_nodes, 3) rotations of one DOF vector.

    Parameters
    ----------
    model : fem.model.FEModel
        The model whose DOF table maps the vector to its nodes.
    shape : ndarray
        The DOF vector (n_dof,), e.g. a mode shape.

    Returns
    -------
    translations : ndarray
        (n_nodes, 3) along x, y, z (the model's axes; zero where a node lacks the DOF).
    rotations : ndarray
        (n_nodes, 3) about x, y, z.
    """
    u = np.zeros((model.n_nodes, 6))
    u[model.dof_node_index, model.dofs[:, 1] - 1] = shape
    return u[:, :3], u[:, 3:]


@dataclass(frozen=True)
class _FinLayout:
    """What drawing one meshed fin needs, mode after mode: its node positions, its unique
    quadrilateral edges as node indices, and where its free and root nodes' displacements
    come from (model rows; the root nodes follow their body masters by the rigid links)."""

    coords: np.ndarray
    edges: np.ndarray
    free_at: np.ndarray
    free_rows: np.ndarray
    root_at: np.ndarray
    master_rows: np.ndarray
    offsets: np.ndarray


def _fin_layouts(model: FEModel) -> list[_FinLayout]:
    out = []
    for f in model.metadata.get("fins") or ():
        def at(ids, node_ids=f.node_ids):  # index of each id in the fin's node list
            order = np.argsort(node_ids)
            return order[np.searchsorted(node_ids[order], ids)]

        free = np.setdiff1d(f.node_ids, f.root_ids)
        quad = at(f.quads)
        edges = np.stack([quad, np.roll(quad, -1, axis=1)], axis=-1).reshape(-1, 2)
        masters = model.node_rows(f.root_masters)
        root_at = at(f.root_ids)
        out.append(_FinLayout(
            f.coords, np.unique(np.sort(edges, axis=1), axis=0),  # each shared edge once
            at(free), model.node_rows(free), root_at, masters,
            f.coords[root_at] - model.coords[masters]))
    return out


def _fin_meshes(layouts: list[_FinLayout], trans: np.ndarray, rot: np.ndarray):
    """(edges (e, 2, 3) of each fin's quadrilaterals, their displacements) in one mode."""
    out = []
    for L in layouts:
        disp = np.zeros_like(L.coords)
        disp[L.free_at] = trans[L.free_rows]
        m = L.master_rows
        disp[L.root_at] = trans[m] + np.cross(rot[m], L.offsets)
        out.append((L.coords[L.edges], disp[L.edges]))
    return out


def plot_modes(
    model: FEModel, modes: ModalResult, path: str | os.PathLike, *, max_modes: int = 12,
    skip_rigid: bool = True, frequencies: bool = True,
) -> None:
    """Draw undeformed (grey) and deformed (colour) shapes, one 3-D panel per mode.

    Each shape is scaled so that its largest translation is 6 % of the model's length.

    Parameters
    ----------
    model : fem.model.FEModel
        The model the modes are of (its body group and meshed fins drawn as lines).
    modes : fem.modal.ModalResult
        The modes.
    path : str or path
        The image written (atomically); its suffix picks the format.
    max_modes : int
        At most this many modes drawn, lowest first.
    skip_rigid : bool
        Leave out the rigid-body modes.
    frequencies : bool
        Put each mode's frequency [Hz] in its panel's title.

    Raises
    ------
    ValueError
        When no mode is left to draw.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    idx = [j for j in range(modes.shapes.shape[1]) if not (skip_rigid and j < modes.n_rigid)]
    idx = idx[:max_modes]
    if not idx:
        raise ValueError("no modes to draw")
    ncol = min(4, len(idx))
    nrow = int(np.ceil(len(idx) / ncol))
    fig = plt.figure(figsize=(4.8 * ncol, 4.0 * nrow))
    length = float(np.ptp(model.coords[:, 0])) or 1.0
    body = model.node_rows(model.groups["body"]) if "body" in model.groups else None
    freqs = modes.frequencies_hz
    layouts = _fin_layouts(model)
    for panel, j in enumerate(idx):
        ax = fig.add_subplot(nrow, ncol, panel + 1, projection="3d")
        trans, rot = node_displacements(model, modes.shapes[:, j])
        scale = 0.06 * length / max(float(np.abs(trans).max()), 1e-300)
        if body is not None:
            order = body[np.argsort(model.coords[body, 0])]
            x0 = model.coords[order]
            x1 = x0 + scale * trans[order]
            ax.plot(x0[:, 0], x0[:, 1], x0[:, 2], color="0.7", lw=1)
            ax.plot(x1[:, 0], x1[:, 1], x1[:, 2], color="C0", lw=2)
        grids = _fin_meshes(layouts, trans, rot)
        for xyz, disp in grids:
            for segments, color in ((xyz, "0.75"), (xyz + scale * disp, "C3")):
                ax.add_collection3d(Line3DCollection(segments, colors=color, linewidths=0.6))
        if grids:  # collections do not widen the axes: take the fins' extent in
            ext = np.vstack([np.vstack([x.reshape(-1, 3), (x + scale * d).reshape(-1, 3)])
                             for x, d in grids])
            if body is not None:
                ext = np.vstack([ext, model.coords[body],
                                 model.coords[body] + scale * trans[body]])
            ax.auto_scale_xyz(ext[:, 0], ext[:, 1], ext[:, 2])
        if body is None and not grids:
            x1 = model.coords + scale * trans
            ax.scatter(*model.coords.T, s=2, color="0.7")
            ax.scatter(*x1.T, s=3, color="C0")
        fin = modes.fins[j]
        head = f"{j + 1}: {freqs[j]:.2f} Hz\n" if frequencies else f"{j + 1}: "
        ax.set_title(f"{head}{modes.kinds[j]}{'' if fin is None else f' (fin {fin})'}",
                     fontsize=9)
        ax.set_xlabel("x [m]", fontsize=7)
        ax.tick_params(labelsize=6)
        if grids:
            # Lateral axes stretched (not to scale) so that fins and bending both read.
            ax.set_box_aspect((2.5, 1.0, 1.0))
        else:  # an imported model: its own proportions (thin directions kept visible)
            ext = np.ptp(model.coords, axis=0)
            ax.set_box_aspect(tuple(np.maximum(ext, 0.2 * ext.max()) / ext.max()))
        ax.view_init(elev=22, azim=-58)
    fig.suptitle(f"{modes.label} modes", fontsize=11)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


__all__ = ["node_displacements", "plot_modes"]
