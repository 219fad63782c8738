"""Mesher: parametric `Vehicle` → detailed `FEModel` (DESIGN §5).

* Body (nose, tube sections, boat tail): 3-D Timoshenko beam elements with consistent mass along
  the axis (B frame: station s at x = −s), section properties of the wall — an annulus between
  r_o(s) and max(r_o(s) − t, 0) — averaged over each element by 3-point Gauss quadrature, so the
  element mass is that of the wall it stands for.
* Fins: flat 4-node shells (membrane + Mindlin plate with MITC4 shear + drilling penalty, 6 DOF
  per node) over the exact planform (`fin_mesh`): a structured chordwise × spanwise grid where
  every span station is one chord, else (or on request, ``[mesh] fin_mesh``) quadrilaterals
  cut from a boundary-conforming triangulation of the outline; in the fin plane spanned by
  the axis and e_r = (0, cos φ, sin φ).
* Each fin's root row of nodes is tied to the body beam by rigid links (exact multipoint
  constraints u_s = u_m + θ_m × d, θ_s = θ_m, eliminated by the transformation T, so that
  K = Tᵀ K_full T). Body nodes are placed at the fin-root node stations, so d is radial.
* Point masses and inertias lumped at body nodes placed at their stations.
* The fin matrices are kept split by thickness power (K = K0 + t·K1 + t³·K3, same for M).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import ConfigError
from ..geometry import FinSet, MeshSettings, Vehicle
from ..laminate import Laminate
from ..vecmath import skew
from .assembly import assemble, rotate_element_matrices
from .beam import BeamSection, beam_frame, beam_matrices, cowper_kappa_hollow_circle
from .fin_mesh import (
    PlanformMesh,
    element_size,
    structured_planform_mesh,
    unstructured_planform_mesh,
)
from .model import FEModel, ThicknessPart, ThicknessSplit
from .shell import local_frame, shell_matrices
from .stress_stiffness import BeamElements, ElementData, ShellElements

_GAUSS3_X = np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)])
_GAUSS3_W = np.array([5.0, 8.0, 5.0]) / 9.0
MIN_TIP_CHORD = 0.02  # fraction of the root chord below which a fin tip counts as pointed


@dataclass(frozen=True)
class FinMesh:
    """Drawing/lookup data of one meshed fin: its node ids and positions, its shell
    quadrilaterals and its root nodes (eliminated by the rigid links, kept here for drawing)
    with the body node each is tied to. ``grid`` is the (n_span+1, n_chord+1) array of node
    ids of a structured mesh (row 0 the root), None for an unstructured one."""

    name: str
    node_ids: np.ndarray  # (n,)
    coords: np.ndarray  # (n, 3) m, B frame
    quads: np.ndarray  # (m, 4) node ids
    root_ids: np.ndarray  # (k,) node ids on the root, fore to aft
    root_masters: np.ndarray  # (k,) body node id tied to each root node
    roll_angle: float
    grid: np.ndarray | None = None


def offset_mass_block(mass: float, inertia, dx: float) -> np.ndarray:
    """The 6 × 6 mass block, on a beam node's (u, θ) DOF, of a point mass ``mass`` [kg] with
    principal ``inertia`` (Ixx, Iyy, Izz) [kg·m²] whose CG lies ``dx`` [m] from the node along
    the body x axis (x = −station): u_p = u + θ × d, so M = Tᵀ diag(m, m, m) T + the
    inertia, T = [I, −[d]×]. ``dx = 0`` gives the diagonal block.

    Parameters
    ----------
    mass : float
        Point mass [kg].
    inertia : array_like
        (Ixx, Iyy, Izz) about the mass's own CG, B axes [kg·m²].
    dx : float
        B-axis x of the CG minus that of the node [m] (node station − mass station).

    Returns
    -------
    ndarray
        (6, 6) symmetric mass block on (ux, uy, uz, rx, ry, rz) [kg, kg·m, kg·m²].
    """
    d = np.array([dx, 0.0, 0.0])
    skew = np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])
    T = np.hstack([np.eye(3), -skew])
    block = mass * T.T @ T
    block[3:, 3:] += np.diag(np.asarray(inertia, dtype=float))
    return block


def _body_stations(vehicle: Vehicle, fin_roots: list[np.ndarray]) -> np.ndarray:
    """Stations of the body nodes: segment ends, point masses, the fin-root node stations
    ``fin_roots`` [m], and uniform subdivision to the requested element length."""
    h = vehicle.mesh.body_element_length
    segments = vehicle.segments()
    # Segment ends are always nodes (an element lies in one segment: one section, one
    # material); the other stations (point masses, fin roots) are merged into a kept one
    # closer than a tenth of an element.
    ends = np.unique(np.round([seg.s0 for seg in segments] + [segments[-1].s1], 12))
    others = [min(pm.station, segments[-1].s1) for pm in vehicle.point_masses]
    for stations in fin_roots:
        others += list(stations)
    kept = list(ends)
    for s in np.unique(np.round(np.asarray(others, dtype=float), 12)):
        if np.min(np.abs(np.asarray(kept) - s)) > 0.1 * h:
            kept.append(float(s))
    keep = sorted(kept)
    out = [keep[0]]
    for a, b in zip(keep[:-1], keep[1:], strict=True):
        n = max(1, int(np.ceil((b - a) / h - 1e-9)))
        out.extend(a + (b - a) * np.arange(1, n + 1) / n)
    return np.asarray(out)


def _segment_of(vehicle: Vehicle, s_mid: np.ndarray) -> np.ndarray:
    ends = np.array([seg.s1 for seg in vehicle.segments()])
    return np.minimum(np.searchsorted(ends, s_mid), len(ends) - 1)


def laminate_section(material, rot: np.ndarray) -> dict:
    """The shell section of a laminate in each element's axes (`laminate.Laminate`): its
    0° direction is the body axis, its angles about each element's normal; an empty dict for
    an isotropic material.

    Parameters
    ----------
    material : materials.Material or laminate.Laminate
        The fin's material.
    rot : ndarray
        ``(n_el, 3, 3)`` the elements' local axes (rows e1, e2, e3 in B; `shell.local_frame`).

    Returns
    -------
    dict
        ``membrane``, ``bending`` (n_el, 3, 3) and ``shear_modulus`` for `shell_matrices`, or
        nothing.
    """
    if not isinstance(material, Laminate):
        return {}
    ref = np.array([1.0, 0.0, 0.0])  # the body axis
    # the reference direction's angle in each element's (e1, e2): the plies turn with it
    psi = np.arctan2(rot[:, 1] @ ref, rot[:, 0] @ ref)
    membrane, bending = material.membrane(-psi), material.bending(-psi)  # (n_el, 3, 3)
    return {"membrane": membrane, "bending": bending,
            "shear_modulus": material.transverse_shear_modulus}


def _body_elements(vehicle: Vehicle, stations: np.ndarray):
    """Local K, M of the body beam elements (per element) and their rotations."""
    s0, s1 = stations[:-1], stations[1:]
    seg_idx = _segment_of(vehicle, 0.5 * (s0 + s1))
    segments = vehicle.segments()
    n_el = s0.size
    area = np.zeros(n_el)
    inertia = np.zeros(n_el)
    ro_mid = np.zeros(n_el)
    ri_mid = np.zeros(n_el)
    E = np.zeros(n_el)
    G = np.zeros(n_el)
    rho = np.zeros(n_el)
    nu = np.zeros(n_el)
    for k, seg in enumerate(segments):
        sel = seg_idx == k
        if not sel.any():
            continue
        a, b = s0[sel], s1[sel]
        sq = 0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * _GAUSS3_X[None, :]
        ro = np.asarray(seg.outer_radius(sq), dtype=float)
        ri = np.maximum(ro - seg.wall_thickness, 0.0)
        area[sel] = (np.pi * (ro**2 - ri**2)) @ _GAUSS3_W / 2.0
        inertia[sel] = (0.25 * np.pi * (ro**4 - ri**4)) @ _GAUSS3_W / 2.0
        ro_mid[sel] = ro[:, 1]
        ri_mid[sel] = ri[:, 1]
        E[sel] = seg.material.E
        G[sel] = seg.material.G
        rho[sel] = seg.material.rho
        nu[sel] = seg.material.nu
    kappa = cowper_kappa_hollow_circle(ri_mid / ro_mid, nu)
    # Thin-walled circular section: J = I_p = 2I (exact for an annulus).
    section = BeamSection(area=area, iy=inertia, iz=inertia, j=2 * inertia,
                          kappa_y=kappa, kappa_z=kappa)
    ke, me = beam_matrices(s1 - s0, section, E, G, rho)
    x = np.zeros((stations.size, 3))
    x[:, 0] = -stations
    rot = beam_frame(x[:-1], x[1:])
    beams = BeamElements(
        nodes=np.column_stack([np.arange(n_el), np.arange(1, n_el + 1)]), E=E, area=area,
        iy=inertia, iz=inertia, length=s1 - s0, frame=rot,
    )
    return rotate_element_matrices(ke, rot), rotate_element_matrices(me, rot), beams


def planform_mesh(fs: FinSet, mesh: MeshSettings) -> tuple[PlanformMesh, str | None]:
    """The shell mesh of one fin of ``fs`` in its planform coordinates (`fin_mesh`), and a note
    when the mesh leaves part of the planform out (a pointed tip).

    Parameters
    ----------
    fs : geometry.FinSet
        The fin set (one fin's planform, thickness, material).
    mesh : geometry.MeshSettings
        Mesh settings: ``fin_chordwise`` × ``fin_spanwise`` elements and ``fin_mesh``
        (``auto``, ``structured`` or ``unstructured``).

    Returns
    -------
    mesh : PlanformMesh
        Nodes [m] in planform coordinates (x aft of the root leading edge, y along the span).
    note : str or None
        What a pointed tip's structured mesh leaves out, else None.

    Raises
    ------
    ConfigError
        When a structured mesh is asked for an outline whose span stations are not one chord.
    """
    shape = fs.shape()
    nc, ns = mesh.fin_chordwise, mesh.fin_spanwise
    kind = mesh.fin_mesh
    if kind == "auto":
        kind = "structured" if shape.single_chord else "unstructured"
    if kind == "unstructured":
        area = shape.integrals(0.0).area
        return unstructured_planform_mesh(shape.outline(), element_size(area, nc * ns)), None
    if not shape.single_chord:
        raise ConfigError("mesh.fin_mesh: a structured fin mesh needs every span station to be "
                          "one chord; this free-form outline is not (use 'unstructured' or "
                          "'auto')")
    # A pointed (delta) tip would collapse the last row of quads: mesh the panel up to
    # where its chord is MIN_TIP_CHORD of the root's, leaving out a tip sliver of
    # MIN_TIP_CHORD² of the panel's area.
    eta_max, note = 1.0, None
    if fs.planform == "trapezoid" and fs.tip_chord < MIN_TIP_CHORD * fs.root_chord:
        eta_max = (1 - MIN_TIP_CHORD) * fs.root_chord / (fs.root_chord - fs.tip_chord)
    elif fs.planform != "trapezoid" and float(shape.chord(1.0)) < MIN_TIP_CHORD * fs.root_chord:
        lo, hi = 0.0, 1.0  # where the chord falls to MIN_TIP_CHORD of the root's
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if float(shape.chord(mid)) > MIN_TIP_CHORD * \
                fs.root_chord else (lo, mid)
        eta_max = lo
    if eta_max < 1.0:
        note = (f"pointed tip meshed to {100 * eta_max:.2f} % of the span (the rest, under "
                "0.1 % of the panel area, left out)")
    eta = np.linspace(0.0, eta_max, ns + 1)
    if fs.planform == "trapezoid":
        lead, chord = fs.sweep * eta, fs.root_chord + (fs.tip_chord - fs.root_chord) * eta
    else:
        lead, chord = shape.leading_edge(eta), shape.chord(eta)
    return structured_planform_mesh(lead, chord, eta, fs.span, nc), note


def mesh_vehicle(vehicle: Vehicle) -> FEModel:
    """Build the detailed FE model of ``vehicle`` at its mesh settings.

    Parameters
    ----------
    vehicle : geometry.Vehicle
        The parametric vehicle (body segments, fin sets, point masses, ``mesh`` settings).

    Returns
    -------
    FEModel
        Beam body nodes (ids 1..n_body, on the axis at x = −station) and fin shell nodes (fin
        roots eliminated by rigid links), 6 DOF per node, groups ``body`` and ``fin-1``, …,
        the thickness split, element data for geometric stiffening and metadata (body
        stations [m], `FinMesh` list ``fins``, ``rigid_links``, notes).
    """
    # Read whole (over 120 lines): the mesher's one pass: body, fins, links, masses, groups.
    plans, notes = [], []
    for set_no, fs in enumerate(vehicle.fins, start=1):
        pm, note = planform_mesh(fs, vehicle.mesh)
        plans.append(pm)
        if note:
            notes.append(f"fin set {set_no}: {note}")
    stations = _body_stations(vehicle, [fs.position + pm.xy[pm.root, 0]
                                        for fs, pm in zip(vehicle.fins, plans, strict=True)])
    nb = stations.size
    body_ids = np.arange(1, nb + 1)
    body_xyz = np.zeros((nb, 3))
    body_xyz[:, 0] = -stations

    # --- fins: each fin set's planform mesh placed at every roll angle -------------------
    fins: list[FinMesh] = []
    next_id = nb + 1
    fin_index = 0
    for fs, pm in zip(vehicle.fins, plans, strict=True):
        radius = float(vehicle.body_radius_at(fs.position + 0.5 * fs.root_chord))
        s = fs.position + pm.xy[:, 0]
        r = radius + pm.xy[:, 1]
        root = pm.root
        # every fin of the set: its root nodes on the body nodes at their stations
        masters = body_ids[np.argmin(np.abs(stations[None, :] - s[root][:, None]), axis=1)]
        for phi in fs.roll_angles():
            fin_index += 1
            ids = next_id + np.arange(len(pm.xy))
            next_id += ids.size
            xyz = np.column_stack([-s, r * np.cos(phi), r * np.sin(phi)])
            fins.append(FinMesh(f"fin-{fin_index}", ids, xyz, ids[pm.quads], ids[root],
                                masters, float(phi),
                                None if pm.grid is None else ids[pm.grid]))

    all_ids = np.concatenate([body_ids] + [f.node_ids for f in fins])
    all_xyz = np.concatenate([body_xyz] + [f.coords for f in fins])
    n_full = 6 * all_ids.size
    row_of = {int(i): k for k, i in enumerate(all_ids)}

    # --- constraint transformation T: full DOF → independent DOF -------------------------
    slave = np.zeros(all_ids.size, dtype=bool)
    for f in fins:
        slave[[row_of[int(i)] for i in f.root_ids]] = True
    indep_rows = np.nonzero(~slave)[0]
    indep_index = -np.ones(all_ids.size, dtype=np.int64)
    indep_index[indep_rows] = np.arange(indep_rows.size)
    n_ind = 6 * indep_rows.size
    t_rows, t_cols, t_vals = [], [], []
    for k in indep_rows:  # identity on independent nodes
        base_f, base_i = 6 * k, 6 * indep_index[k]
        t_rows.extend(range(base_f, base_f + 6))
        t_cols.extend(range(base_i, base_i + 6))
        t_vals.extend([1.0] * 6)
    for f in fins:
        for node, master in zip(f.root_ids, f.root_masters, strict=True):
            ks, km = row_of[int(node)], row_of[int(master)]
            d = all_xyz[ks] - all_xyz[km]
            block = np.eye(6)
            block[:3, 3:] = -skew(d)  # u_s = u_m + θ × d = u_m − [d]ˣ θ
            rr, cc = np.nonzero(block)
            t_rows.extend(6 * ks + rr)
            t_cols.extend(6 * indep_index[km] + cc)
            t_vals.extend(block[rr, cc])
    T = sp.csr_matrix((t_vals, (t_rows, t_cols)), shape=(n_full, n_ind))

    # --- body beams and point masses (assembled on the full numbering, body rows first) --
    kb, mb, beam_data = _body_elements(vehicle, stations)
    edofs = np.stack([np.r_[6 * e : 6 * e + 12] for e in range(nb - 1)])
    K0 = assemble(n_full, edofs, kb)
    M0 = assemble(n_full, edofs, mb)
    pm_rows, pm_cols, pm_vals = [], [], []
    for pm in vehicle.point_masses:
        k = int(np.argmin(np.abs(stations - pm.station)))
        block = offset_mass_block(pm.mass, pm.inertia, stations[k] - pm.station)
        r, c = np.nonzero(block)
        pm_rows.extend(6 * k + r)
        pm_cols.extend(6 * k + c)
        pm_vals.extend(block[r, c])
    if pm_rows:
        M0 = M0 + sp.csr_matrix((pm_vals, (pm_rows, pm_cols)), shape=(n_full, n_full))

    # --- fin shells, split by thickness power, per fin set ------------------------------
    parts = []
    shell_data = []
    n_shell = 0
    fin_iter = iter(fins)
    for set_no, fs in enumerate(vehicle.fins, start=1):
        mats = [sp.csr_matrix((n_full, n_full)) for _ in range(4)]
        for _ in range(fs.count):
            f = next(fin_iter)
            rows = np.vectorize(row_of.get)(f.quads)
            xyz = all_xyz[rows]
            rot, xy = local_frame(xyz)
            mat = fs.material
            e_mod, nu = mat.penalty_constants if isinstance(mat, Laminate) else (mat.E, mat.nu)
            sm = shell_matrices(xy, e_mod, nu, mat.rho, **laminate_section(mat, rot))
            # the geometric stiffness takes an isotropic equivalent of a laminate
            shell_data.append(ShellElements(nodes=rows, xy=xy, frame=rot, E=e_mod,
                                            nu=nu, thickness=fs.thickness,
                                            part=f"finset-{set_no}"))
            edof = (6 * rows[:, :, None] + np.arange(6)[None, None, :]).reshape(-1, 24)
            for i, local in enumerate((sm.K1, sm.K3, sm.M1, sm.M3)):
                mats[i] = mats[i] + assemble(n_full, edof, rotate_element_matrices(local, rot))
            n_shell += f.quads.shape[0]
        k1, k3, m1, m3 = (_project(T, m) for m in mats)
        parts.append(
            ThicknessPart(
                name=f"finset-{set_no}", thickness=float(fs.thickness),
                K1=k1, K3=k3, M1=m1, M3=m3,
            )
        )
    split = ThicknessSplit(K0=_project(T, K0), M0=_project(T, M0), parts=tuple(parts))
    M, K = split.matrices({})

    ind_ids = all_ids[indep_rows]
    dofs = np.column_stack([np.repeat(ind_ids, 6), np.tile(np.arange(1, 7), ind_ids.size)])
    groups = {"body": body_ids}
    for f in fins:
        groups[f.name] = np.setdiff1d(f.node_ids, f.root_ids)
    links = [(int(n), int(m)) for f in fins for n, m in zip(f.root_ids, f.root_masters,
                                                           strict=True)]
    return FEModel(
        M=M, K=K, node_ids=ind_ids, coords=all_xyz[indep_rows], dofs=dofs, groups=groups,
        element_kinds={
            "beam-timoshenko": nb - 1, "shell-mitc4": n_shell,
            "rigid-link": len(links), "point-mass": len(vehicle.point_masses),
        },
        metadata={
            "source": f"flexrocket mesher: {vehicle.name}",
            "units": "SI (m, kg, s)",
            "body_stations_m": stations,
            "fins": tuple(fins),
            "rigid_links": links,
            "notes": notes,
        },
        thickness_split=split,
        elements=ElementData(coords=all_xyz, T=T, beams=(beam_data,), shells=tuple(shell_data)),
    )


def _project(T: sp.csr_matrix, A: sp.spmatrix) -> sp.csr_matrix:
    out = (T.T @ A @ T).tocsr()
    out = 0.5 * (out + out.T)
    out.eliminate_zeros()
    return out.tocsr()


def mesh_beam_line(
    points: np.ndarray, section: BeamSection, E: float, G: float, rho: float, *,
    clamp_first: bool = False, shear: bool = True,
) -> FEModel:
    """A straight or polygonal line of 3-D Timoshenko beams through ``points`` (n+1, 3) [m],
    uniform section and material; with ``clamp_first`` the first node is held (its DOF
    left out and recorded as constrained). Keeps element data for geometric stiffening.

    Parameters
    ----------
    points : ndarray
        (n+1, 3) node positions [m]; node ids are 1..n+1 in this order.
    section : BeamSection
        Cross-section properties (scalars, or ``(n,)`` arrays per element).
    E, G : float
        Young's and shear moduli [Pa].
    rho : float
        Density [kg/m³].
    clamp_first : bool
        Hold the first node (a cantilever); else the line is free-free.
    shear : bool
        Timoshenko shear deformation; False for Euler–Bernoulli beams.

    Returns
    -------
    FEModel
        The beam-line model, all nodes in group ``body``.
    """
    pts = np.asarray(points, dtype=float)
    n_el = pts.shape[0] - 1
    length = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    ke, me = beam_matrices(length, section, E, G, rho, shear=shear)
    rot = beam_frame(pts[:-1], pts[1:])
    ke, me = rotate_element_matrices(ke, rot), rotate_element_matrices(me, rot)
    n_full = 6 * pts.shape[0]
    edofs = (6 * np.arange(n_el)[:, None] + np.arange(12)[None, :])
    K = assemble(n_full, edofs, ke)
    M = assemble(n_full, edofs, me)
    ids = np.arange(1, pts.shape[0] + 1)
    dofs = np.column_stack([np.repeat(ids, 6), np.tile(np.arange(1, 7), ids.size)])
    keep = np.arange(n_full) if not clamp_first else np.arange(6, n_full)
    T = sp.identity(n_full, format="csr")[:, keep]
    beams = BeamElements(
        nodes=np.column_stack([np.arange(n_el), np.arange(1, n_el + 1)]),
        E=np.full(n_el, float(E)), area=np.broadcast_to(section.area, (n_el,)).astype(float),
        iy=np.broadcast_to(section.iy, (n_el,)).astype(float),
        iz=np.broadcast_to(section.iz, (n_el,)).astype(float), length=length, frame=rot,
    )
    meta = {"source": "flexrocket beam line"}
    if clamp_first:
        meta["constrained_dofs"] = dofs[:6]
    return FEModel(
        M=M[keep][:, keep], K=K[keep][:, keep], node_ids=ids, coords=pts, dofs=dofs[keep],
        groups={"body": ids}, element_kinds={"beam-timoshenko": n_el}, metadata=meta,
        elements=ElementData(coords=pts, T=T, beams=(beams,), shells=()),
    )


__all__ = ["FinMesh", "MIN_TIP_CHORD", "laminate_section", "mesh_beam_line", "mesh_vehicle",
           "offset_mass_block", "planform_mesh"]
