"""Mode identification by content: which part moves, and how.

Each mass-normalized shape φ is split by its kinetic-energy density e = φ ∘ (M φ), which sums
to 1. A mode whose energy lies mostly in one fin group is a fin mode; its out-of-plane motion
w over the fin (in the fin's own plane, found from its node cloud) is fitted by a flapping part
(polynomial in span) and a twisting part (chordwise slope × polynomial in span), and the larger
names it. Otherwise it is a body mode, named by the body DOF that carry the energy: ux → axial,
uy & rz → ``bending-y`` (lateral motion along y, bending in the x–y plane), uz & ry →
``bending-z``, rx → torsion — for a body along x as in B axes; an imported model lying along
another coordinate axis gets the same names relative to that axis (e.g. ``bending-x`` for a
beam along z). Works on meshed and imported models alike; a model without groups is treated
as all body.

A fin mode whose kinetic energy lies mostly in the drilling rotations (the nodal rotations
about the fin's normal) is not a plate mode: a plate has no inertia in that field (its in-plane
rotary inertia is carried by the in-plane translations), so such a mode is an artefact of the
shell formulation (a drilling inertia too large for its drilling stiffness, as in shells with
the slab's ρt³/12 on θz) and is named ``spurious``, not given a physical name.
"""

from __future__ import annotations

import numpy as np

from .model import FEModel

DEGENERATE_RTOL = 1e-4
SPURIOUS_DRILLING_SHARE = 0.5
"""A fin mode with more than this share of its fin's kinetic energy in the drilling rotations
is ``spurious`` (module docstring)."""


def body_axis(model: FEModel) -> int:
    """Index (0, 1, 2) of the coordinate axis the body lies along: x for a vehicle in B axes
    (DESIGN §4); for an imported model in other axes, the axis of its longest extent.

    Parameters
    ----------
    model : FEModel
        The model; its ``body`` group's nodes are measured (all nodes if it has none).

    Returns
    -------
    int
        0, 1 or 2: x (kept unless another extent is longer by more than 0.1 %), y or z.
    """
    nodes = model.groups.get("body", model.node_ids)
    extent = np.ptp(model.coords[model.node_rows(nodes)], axis=0)
    return 0 if extent[0] >= 0.999 * extent.max() else int(np.argmax(extent))


def _bending_components(axis: int) -> dict[str, tuple[int, int]]:
    """Kind name → (translation, rotation) components of bending in each lateral direction:
    displacement along lateral axis j comes with rotation about the third axis."""
    names = "xyz"
    lateral = [j for j in range(3) if j != axis]
    out = {}
    for j in lateral:
        k = 3 - axis - j  # the remaining axis
        out[f"bending-{names[j]}"] = (j + 1, k + 4)
    return out


def _kinetic_shares(model: FEModel, shapes: np.ndarray,
                    Mshapes: np.ndarray | None = None) -> np.ndarray:
    e = shapes * (model.M @ shapes if Mshapes is None else Mshapes)
    return e / np.maximum(e.sum(axis=0), 1e-300)


def _fin_frame(coords: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, ...]:
    """Fin plane from its nodes: centroid, normal n, span direction e_s, chord direction e_c,
    and each node's (span η from the root, chordwise ξ) coordinates."""
    w = weights / weights.sum()
    c = w @ coords
    d = coords - c
    _, _, vt = np.linalg.svd(d * np.sqrt(w)[:, None], full_matrices=False)
    n = vt[2]
    radial = np.array([0.0, c[1], c[2]])
    radial -= (radial @ n) * n
    if np.linalg.norm(radial) < 1e-12:
        radial = vt[1]
    e_s = radial / np.linalg.norm(radial)
    e_c = np.cross(e_s, n)
    eta = d @ e_s
    eta -= eta.min()
    xi = d @ e_c
    return n, e_s, e_c, eta, xi


def _fin_kind(model: FEModel, phi: np.ndarray, nodes: np.ndarray) -> str:
    """fin-flap, fin-torsion or fin-inplane from the fin's translations."""
    idx = {int(n): i for i, n in enumerate(nodes)}
    mask = model.dof_mask(nodes, components=[1, 2, 3])
    rows = np.nonzero(mask)[0]
    u = np.zeros((nodes.size, 3))
    node_pos = np.array([idx[int(n)] for n in model.dofs[rows, 0]])
    u[node_pos, model.dofs[rows, 1] - 1] = phi[rows]
    mdiag = np.zeros(nodes.size)
    np.add.at(mdiag, node_pos, model.M.diagonal()[rows])
    coords = model.coords[model.node_rows(nodes)]
    if nodes.size < 4:
        return "fin-flap"
    n, e_s, e_c, eta, xi = _fin_frame(coords, np.maximum(mdiag, 1e-300))
    w = u @ n
    inplane = u - np.outer(w, n)
    e_out = np.sum(mdiag * w**2)
    e_in = np.sum(mdiag * np.sum(inplane**2, axis=1))
    if e_in > e_out:
        return "fin-inplane"
    span = max(float(eta.max()), 1e-12)
    s = eta / span
    # Chordwise coordinate about the local mid-chord line ξ_mid(η) = a + bη (weighted fit).
    A = np.column_stack([np.ones_like(s), s])
    sw = np.sqrt(mdiag)
    coef, *_ = np.linalg.lstsq(A * sw[:, None], xi * sw, rcond=None)
    x = xi - A @ coef
    x /= max(float(np.abs(x).max()), 1e-12)
    flap = np.column_stack([s**k for k in range(5)])
    twist = np.column_stack([x * s**k for k in range(4)])
    basis = np.hstack([flap, twist]) * sw[:, None]
    a, *_ = np.linalg.lstsq(basis, w * sw, rcond=None)
    e_flap = np.sum((flap @ a[:5]) ** 2 * mdiag)
    e_twist = np.sum((twist @ a[5:]) ** 2 * mdiag)
    return "fin-torsion" if e_twist > e_flap else "fin-flap"


class _DrillingField:
    """The drilling rotations of one fin, built once per fin: the rows of its rotation DOF,
    each row's component of the fin's normal n (found from its node cloud), each row's node
    within the fin, and the mass matrix restricted to those rows."""

    def __init__(self, model: FEModel, fin: str):
        nodes = model.groups[fin]
        self.mask = np.isin(model.dofs[:, 0], nodes)
        self.rows = np.flatnonzero(self.mask & (model.dofs[:, 1] > 3))
        self.empty = self.rows.size == 0 or nodes.size < 3
        if self.empty:
            return
        n = _fin_frame(model.coords[model.node_rows(nodes)], np.ones(nodes.size))[0]
        self.direction = n[model.dofs[self.rows, 1] - 4]
        _, self.node = np.unique(model.dof_node_index[self.rows], return_inverse=True)
        self.M = model.M[self.rows][:, self.rows]

    def energy(self, phi: np.ndarray) -> float:
        """φ_nᵀ M φ_n of the part of ``phi`` along the normal rotations."""
        if self.empty:
            return 0.0
        along = np.bincount(self.node, phi[self.rows] * self.direction)
        phi_n = along[self.node] * self.direction
        return float(phi_n @ (self.M @ phi_n))


def drilling_share(model: FEModel, phi: np.ndarray, fin: str, *,
                   field: _DrillingField | None = None, Mphi: np.ndarray | None = None) -> float:
    """Share of fin ``fin``'s kinetic energy in ``phi`` carried by the drilling rotations: the
    nodal rotation components along the fin's normal (found from its node cloud). For a flat
    fin the shell's rotary mass has the normal as a principal axis, so the drilling part's
    energy ``φ_nᵀ M φ_n`` separates from the rest exactly. ``field`` (the fin's
    `_DrillingField`) and ``Mphi`` (M φ) may be given when already at hand.

    Parameters
    ----------
    model : FEModel
        The model.
    phi : ndarray
        (n_dof,) mode shape.
    fin : str
        Fin group name (``fin-1``, …).
    field : _DrillingField, optional
        The fin's drilling field, built here when None.
    Mphi : ndarray, optional
        (n_dof,) product M φ, computed here when None.

    Returns
    -------
    float
        Share 0..1 of the fin's kinetic energy φᵀMφ in the drilling rotations (0 when the fin
        does not move).
    """
    field = field or _DrillingField(model, fin)
    Mphi = model.M @ phi if Mphi is None else Mphi
    fin_energy = float(phi[field.mask] @ Mphi[field.mask])
    if not fin_energy > 0:
        return 0.0
    return field.energy(phi) / fin_energy


class _Sections:
    """Body motion by cross-section: the body nodes are binned into slabs along its axis; in
    each slab the mass-weighted mean translation (axial, and lateral → bending) and mean twist
    about the axis (Σ m (r × u)·e / Σ m r²) carry the energies, plus the nodal rotation DOF of
    beam models. Works alike for beams (one node per slab) and solids (many)."""

    def __init__(self, model: FEModel, body_dofs: np.ndarray):
        self.model = model
        self.axis = axis = body_axis(model)
        self.bending = _bending_components(axis)
        comp = model.dofs[:, 1]
        rows = np.nonzero(body_dofs)[0]
        node_row = model.dof_node_index[rows]
        self.rows, self.comp, self.node_row = rows, comp[rows], node_row
        mdiag = model.M.diagonal()[rows]
        nodes = np.unique(node_row[self.comp <= 3])
        self.nodes = nodes
        m_node = np.zeros(model.n_nodes)
        np.add.at(m_node, node_row[self.comp <= 3], mdiag[self.comp <= 3] / 3.0)
        self.m = m_node[nodes]
        x = model.coords[nodes]
        xi = x[:, axis]
        n_slab = int(min(40, max(1, np.unique(np.round(xi, 9)).size)))
        edges = np.linspace(xi.min(), xi.max() + 1e-12, n_slab + 1)
        self.slab = np.clip(np.searchsorted(edges, xi, side="right") - 1, 0, n_slab - 1)
        self.n_slab = n_slab
        msum = np.bincount(self.slab, self.m, n_slab)
        self.ms = msum
        centre = np.stack([np.bincount(self.slab, self.m * x[:, k], n_slab) for k in range(3)],
                          axis=1) / np.maximum(msum, 1e-300)[:, None]
        r = x - centre[self.slab]
        r[:, axis] = 0.0
        self.r = r
        self.js = np.bincount(self.slab, self.m * np.sum(r * r, axis=1), n_slab)
        self.rot_diag = mdiag

    def energies(self, phi: np.ndarray) -> dict[str, float]:
        a = self.axis
        u = np.zeros((self.model.n_nodes, 6))
        u[self.node_row, self.comp - 1] = phi[self.rows]
        ut = u[self.nodes, :3]
        mean = np.stack([np.bincount(self.slab, self.m * ut[:, k], self.n_slab)
                         for k in range(3)], axis=1) / np.maximum(self.ms, 1e-300)[:, None]
        twist_num = np.bincount(self.slab, self.m * np.cross(self.r, ut)[:, a], self.n_slab)
        twist = np.where(self.js > 0, twist_num / np.maximum(self.js, 1e-300), 0.0)
        out = {"axial": float(self.ms @ mean[:, a] ** 2),
               "torsion": float(self.js @ twist**2)}
        rot = self.comp > 3
        e_rot = np.zeros(6)
        np.add.at(e_rot, self.comp[rot] - 1, self.rot_diag[rot] * phi[self.rows[rot]] ** 2)
        out["torsion"] += float(e_rot[a + 3])
        for kind, (ct, cr) in self.bending.items():
            out[kind] = float(self.ms @ mean[:, ct - 1] ** 2 + e_rot[cr - 1])
        return out


def identify_modes(
    model: FEModel, shapes: np.ndarray, n_rigid: int = 0
) -> tuple[list[str], list[int | None]]:
    """Kind and fin index (1-based, or None) of each column of ``shapes``.

    Parameters
    ----------
    model : FEModel
        The model the shapes are on.
    shapes : ndarray
        (n_dof, k) mass-normalized mode shapes.
    n_rigid : int
        The first ``n_rigid`` columns are rigid-body modes, named ``rigid`` unexamined.

    Returns
    -------
    kinds : list of str
        Per column: ``rigid``, ``axial``, ``torsion``, ``bending-y``, ``bending-z`` (lateral
        axes named for the body axis), ``fin-flap``, ``fin-torsion``, ``fin-inplane`` or
        ``spurious`` (module docstring).
    fins : list of int or None
        Per column: the fin number of a mode in one fin, None for body, rigid and modes spread
        over several fins.
    """
    Mshapes = model.M @ shapes
    shares = _kinetic_shares(model, shapes, Mshapes)
    fin_names = model.fin_groups
    drilling: dict[str, _DrillingField] = {}  # built once per fin, when a fin mode needs it
    fin_masks = [np.isin(model.dofs[:, 0], model.groups[f]) for f in fin_names]
    if "body" in model.groups:
        body = np.isin(model.dofs[:, 0], model.groups["body"])
    else:
        body = ~np.any(fin_masks, axis=0) if fin_masks else np.ones(model.n_dof, dtype=bool)
    sections = _Sections(model, body)
    kinds: list[str] = []
    fins: list[int | None] = []
    for j in range(shapes.shape[1]):
        if j < n_rigid:
            kinds.append("rigid")
            fins.append(None)
            continue
        e = shares[:, j]
        fin_share = [float(e[m].sum()) for m in fin_masks]
        if fin_share and max(fin_share) > max(0.5, float(e[body].sum())):
            k = int(np.argmax(fin_share))
            name = fin_names[k]
            if name not in drilling:
                drilling[name] = _DrillingField(model, name)
            if drilling_share(model, shapes[:, j], name, field=drilling[name],
                              Mphi=Mshapes[:, j]) > SPURIOUS_DRILLING_SHARE:
                kinds.append("spurious")
            else:
                kinds.append(_fin_kind(model, shapes[:, j], model.groups[name]))
            fins.append(int(name.split("-")[1]) if name.split("-")[1].isdigit() else k + 1)
            continue
        eb = e * body
        if sum(fin_share) > float(eb.sum()):
            # Fins carry most energy, spread over several: a coupled fin mode of the vehicle.
            k = int(np.argmax(fin_share))
            kinds.append(_fin_kind(model, shapes[:, j], model.groups[fin_names[k]]))
            fins.append(None)
            continue
        parts = sections.energies(shapes[:, j])
        kinds.append(max(parts, key=parts.get))
        fins.append(None)
    return kinds, fins


def align_degenerate(
    model: FEModel, eigenvalues: np.ndarray, shapes: np.ndarray, n_rigid: int = 0
) -> np.ndarray:
    """Rotate each pair of (nearly) equal-frequency elastic modes within their plane so that
    the first moves along y and the second along z (axisymmetric bodies give such pairs, and
    the solver returns an arbitrary orientation). Mass-orthonormality is kept.

    For a body along another axis, "y" is the first lateral axis of `body_axis`. Each rotated
    shape's largest entry is made positive.

    Parameters
    ----------
    model : FEModel
        The model the shapes are on.
    eigenvalues : ndarray
        (k,) eigenvalues ω² [rad²/s²], ascending; neighbours within `DEGENERATE_RTOL`
        (relative) form a pair.
    shapes : ndarray
        (n_dof, k) mass-normalized shapes (not changed).
    n_rigid : int
        Leading rigid-body columns, left as they are.

    Returns
    -------
    ndarray
        (n_dof, k) copy of ``shapes`` with the pairs rotated.
    """
    shapes = shapes.copy()
    lam = np.asarray(eigenvalues)
    comp = model.dofs[:, 1]
    first_lateral = next(iter(_bending_components(body_axis(model)).values()))
    ymask = np.isin(comp, first_lateral).astype(float)
    j = n_rigid
    while j < lam.size - 1:
        if abs(lam[j + 1] - lam[j]) <= DEGENERATE_RTOL * max(abs(lam[j]), 1e-300):
            pair = shapes[:, j : j + 2]
            my = pair.T @ (model.M @ (pair * ymask[:, None]))  # y-energy quadratic form
            _, vec = np.linalg.eigh(0.5 * (my + my.T))
            rot = vec[:, ::-1]  # most y-energy first
            rotated = pair @ rot
            for c in range(2):  # sign convention: largest entry positive
                col = rotated[:, c]
                if col[np.argmax(np.abs(col))] < 0:
                    rotated[:, c] = -col
            shapes[:, j : j + 2] = rotated
            j += 2
        else:
            j += 1
    return shapes


__all__ = ["DEGENERATE_RTOL", "SPURIOUS_DRILLING_SHARE", "align_degenerate", "body_axis",
           "drilling_share", "identify_modes"]
