"""`FEModel`: the detailed finite-element model and its construction checks (DESIGN §5).

A model is a pair of sparse symmetric matrices M and K over a table of DOF labels
``(node id, component)``, the undeformed node coordinates in body axes B (m, origin at the nose
tip, x forward), named node groups and free-form metadata. Components are 1–6 =
ux, uy, uz, rx, ry, rz (Nastran's convention) in B axes.

Construction checks (each failure is a :class:`~flexrocket.errors.ModelError` that names what and
where): sizes agree, DOF labels unique and on known nodes, M and K symmetric, M has a positive
diagonal (massless DOF are condensed statically on request), K is connected, and the rigid-body
fields of the node geometry cost no strain energy (K·R ≈ 0), up to the rigid motions the DOF set
admits.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
import scipy.sparse.linalg as spla

from ..errors import ModelError

if TYPE_CHECKING:
    from .stress_stiffness import ElementData

COMPONENT_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")
RIGID_MOTION_NAMES = ("tx", "ty", "tz", "rx", "ry", "rz")

SYMMETRY_RTOL = 1e-8
# K·R relative to each row's scale; loose enough for matrices printed to 10 digits (Nastran
# punch files) and rotated from nodal frames, tight against a wrong node or a grounded spring.
RIGID_RESIDUAL_RTOL = 1e-4


def dof_label(node: int, component: int) -> str:
    """Readable label of one DOF, e.g. ``node 1042 uz``.

    Parameters
    ----------
    node : int
        Node id.
    component : int
        DOF component 1..6 (ux, uy, uz, rx, ry, rz).

    Returns
    -------
    str
        ``node <id> <component name>``.
    """
    return f"node {int(node)} {COMPONENT_NAMES[int(component) - 1]}"


def rigid_body_fields(
    coords: np.ndarray, node_index: np.ndarray, components: np.ndarray
) -> np.ndarray:
    """Rigid-body displacement fields R (n_dof × 6) of the DOF set, about the B origin.

    Columns 0–2 translate along x, y, z; columns 3–5 rotate by a small angle about x, y, z
    through the origin: translation DOF get (e_a × x)_c, rotation DOF get δ_ac.

    Parameters
    ----------
    coords : ndarray
        (n_nodes, 3) node positions in B [m].
    node_index : ndarray
        (n_dof,) row of ``coords`` of each DOF's node.
    components : ndarray
        (n_dof,) DOF component of each DOF, 1..6.

    Returns
    -------
    ndarray
        R, (n_dof, 6): displacement per unit translation [m/m] (columns 0–2) and per unit
        small rotation [m/rad on translations, rad/rad on rotations] (columns 3–5).
    """
    comp = np.asarray(components) - 1
    rf = np.zeros((comp.size, 6))
    rows = np.flatnonzero(comp < 3)
    c = comp[rows]
    x = coords[np.asarray(node_index)[rows]]
    k = np.arange(rows.size)
    rf[rows, c] = 1.0
    # (e_a × x)_c at each translation DOF's node (e_x × x = (0, −z, y), e_y × x = (z, 0, −x),
    # e_z × x = (−y, x, 0)): +x_{c+2} for a = c+1 and −x_{c+1} for a = c+2 (indices mod 3),
    # zero for a = c.
    rf[rows, 3 + (c + 1) % 3] = x[k, (c + 2) % 3]
    rf[rows, 3 + (c + 2) % 3] = -x[k, (c + 1) % 3]
    rot_rows = np.flatnonzero(comp >= 3)
    rf[rot_rows, comp[rot_rows]] = 1.0
    return rf


@dataclass(frozen=True)
class MassProperties:
    """Rigid-body mass properties from the mass matrix (B axes).

    mass [kg]; cg [m] position in B (x = −station); inertia_cg [kg·m²] about the CG.
    """

    mass: float
    cg: np.ndarray
    inertia_cg: np.ndarray

    @property
    def cg_station(self) -> float:
        """CG station, m aft of the nose tip."""
        return float(-self.cg[0])


@dataclass(frozen=True)
class ThicknessPart:
    """One fin set's share of the matrices, split by powers of its plate thickness ``t`` [m]:
    its contribution to K is t·K1 + t³·K3 and to M is t·M1 + t³·M3."""

    name: str
    thickness: float
    K1: sp.csr_matrix
    K3: sp.csr_matrix
    M1: sp.csr_matrix
    M3: sp.csr_matrix


@dataclass(frozen=True)
class ThicknessSplit:
    """K(t) = K0 + Σ_parts (t·K1 + t³·K3), likewise M: a new fin thickness is a sparse add."""

    K0: sp.csr_matrix
    M0: sp.csr_matrix
    parts: tuple[ThicknessPart, ...]

    def matrices(self, thickness: Mapping[str, float]) -> tuple[sp.csr_matrix, sp.csr_matrix]:
        """(M, K) with the named parts at the given thicknesses (others at their own).

        Parameters
        ----------
        thickness : Mapping of str to float
            Part (fin set) name → plate thickness [m]; parts not named keep their own.

        Returns
        -------
        M : scipy.sparse.csr_matrix
            Mass matrix (n_dof, n_dof) at those thicknesses.
        K : scipy.sparse.csr_matrix
            Stiffness matrix (n_dof, n_dof) at those thicknesses.
        """
        M = self.M0.copy()
        K = self.K0.copy()
        for p in self.parts:
            t = float(thickness.get(p.name, p.thickness))
            K = K + t * p.K1 + t**3 * p.K3
            M = M + t * p.M1 + t**3 * p.M3
        return M.tocsr(), K.tocsr()


@dataclass(frozen=True)
class FEModel:
    """Detailed FE model: sparse M [kg, kg·m, kg·m²] and K [N/m, N, N·m/rad] in B axes.

    Attributes
    ----------
    M, K
        (n_dof × n_dof) symmetric CSR matrices (float64 CSR ones are kept as given, not
        copied, as the arrays are).
    node_ids
        (n_nodes,) integer node ids.
    coords
        (n_nodes, 3) undeformed node positions in B, m.
    dofs
        (n_dof, 2) integer table: row i is (node id, component 1..6) of DOF i.
    groups
        name → sorted array of node ids (``body``, ``fin-1``, …).
    element_kinds
        element kind → count, where known.
    metadata
        free-form provenance (source file, units, condensed DOF, ...).
    thickness_split
        for meshed models, the fin matrices split by thickness power.
    elements
        for meshed models, the element data that geometric stiffening needs
        (`fem.stress_stiffness.ElementData`).
    """

    M: sp.csr_matrix
    K: sp.csr_matrix
    node_ids: np.ndarray
    coords: np.ndarray
    dofs: np.ndarray
    groups: Mapping[str, np.ndarray] = field(default_factory=dict)
    element_kinds: Mapping[str, int] = field(default_factory=dict)
    metadata: Mapping[str, object] = field(default_factory=dict)
    thickness_split: ThicknessSplit | None = None
    elements: ElementData | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "M", _as_csr(self.M))
        object.__setattr__(self, "K", _as_csr(self.K))
        object.__setattr__(self, "node_ids", np.asarray(self.node_ids, dtype=np.int64))
        object.__setattr__(self, "coords", np.asarray(self.coords, dtype=float))
        object.__setattr__(self, "dofs", np.asarray(self.dofs, dtype=np.int64).reshape(-1, 2))
        object.__setattr__(
            self,
            "groups",
            {k: np.unique(np.asarray(v, dtype=np.int64)) for k, v in dict(self.groups).items()},
        )
        object.__setattr__(self, "element_kinds", dict(self.element_kinds))
        object.__setattr__(self, "metadata", dict(self.metadata))
        _check_tables(self)
        _check_matrices(self)
        _check_connected(self)
        _check_rigid_residual(self)

    # ----------------------------------------------------------------- tables
    @property
    def n_nodes(self) -> int:
        return int(self.node_ids.size)

    @property
    def n_dof(self) -> int:
        return int(self.dofs.shape[0])

    def node_rows(self, ids: np.ndarray) -> np.ndarray:
        """Rows of ``coords`` (and ``node_ids``) of the given node ids.

        Parameters
        ----------
        ids : ndarray
            Node ids (any shape).

        Returns
        -------
        ndarray
            Integer rows, same shape as ``ids``.

        Raises
        ------
        KeyError
            When an id is not a node of the model.
        """
        ids = np.asarray(ids, dtype=np.int64)
        order = np.argsort(self.node_ids)
        pos = np.clip(np.searchsorted(self.node_ids[order], ids), 0, max(self.n_nodes - 1, 0))
        rows = order[pos]
        if ids.size and not np.array_equal(self.node_ids[rows], ids):
            bad = ids[self.node_ids[rows] != ids][:5]
            raise KeyError(f"unknown node ids {bad.tolist()}")
        return rows

    @cached_property
    def dof_node_index(self) -> np.ndarray:
        """(n_dof,) row of ``coords`` of each DOF's node (computed once: the model is
        frozen)."""
        return self.node_rows(self.dofs[:, 0])

    def dof_mask(self, nodes: np.ndarray | None = None, components=None) -> np.ndarray:
        """Boolean (n_dof,) mask of the DOF on ``nodes`` (ids) with ``components`` (1..6).

        Parameters
        ----------
        nodes : ndarray, optional
            Node ids; None for all nodes.
        components : array_like of int, optional
            Components 1..6; None for all.

        Returns
        -------
        ndarray
            (n_dof,) bool, True on the DOF selected by both.
        """
        mask = np.ones(self.n_dof, dtype=bool)
        if nodes is not None:
            mask &= np.isin(self.dofs[:, 0], np.asarray(nodes))
        if components is not None:
            mask &= np.isin(self.dofs[:, 1], np.asarray(components))
        return mask

    def group_dof_mask(self, name: str) -> np.ndarray:
        """DOF of the nodes in group ``name``.

        Parameters
        ----------
        name : str
            Group name (``body``, ``fin-1``, …).

        Returns
        -------
        ndarray
            (n_dof,) bool mask of all components of the group's nodes.

        Raises
        ------
        KeyError
            When the model has no such group.
        """
        if name not in self.groups:
            raise KeyError(f"no group {name!r}; groups are {sorted(self.groups)}")
        return self.dof_mask(self.groups[name])

    @property
    def fin_groups(self) -> list[str]:
        """Names of the fin groups (``fin-1``, ``fin-2``, …) in fin order."""
        fins = [g for g in self.groups if g.startswith("fin-")]
        return sorted(fins, key=lambda g: int(g.split("-")[1]) if g.split("-")[1].isdigit() else 0)

    # ------------------------------------------------------------ rigid body
    def rigid_body_fields(self) -> np.ndarray:
        """R (n_dof × 6): rigid translations and small rotations about the B origin (a
        copy of the fields computed once).

        Returns
        -------
        ndarray
            (n_dof, 6): columns tx, ty, tz, rx, ry, rz, see `rigid_body_fields`.
        """
        return self._rigid_fields.copy()

    @cached_property
    def _rigid_fields(self) -> np.ndarray:
        return rigid_body_fields(self.coords, self.dof_node_index, self.dofs[:, 1])

    def admissible_rigid_motions(self) -> tuple[np.ndarray, list[str]]:
        """Basis (6 × n_adm) of the rigid motions the DOF set allows, and their names (see
        `_admissible`; computed once: the model is frozen).

        Returns
        -------
        basis : ndarray
            (6, n_adm) orthonormal combinations of the six rigid motions (tx … rz) allowed.
        names : list of str
            Name of each column (``tx`` … ``rz``, or ``combined``).
        """
        basis, names = self._admissible
        return basis.copy(), list(names)

    @cached_property
    def _admissible(self) -> tuple[np.ndarray, list[str]]:
        """Basis (6 × n_adm) of the rigid motions the DOF set allows, and their names.

        A node that carries any rotation DOF is taken to have six; a node with translations
        only (solid elements) three. A rigid motion is admissible when it moves none of the
        DOF that such nodes lack (Nastran GRDSET/SPC, planar decks, constrained DOF). DOF
        listed in ``metadata["condensed_dofs"]`` were condensed, not held, and count as present.
        """
        node_index = self.dof_node_index
        has_rot = np.zeros(self.n_nodes, dtype=bool)
        has_rot[node_index[self.dofs[:, 1] > 3]] = True
        present = np.zeros((self.n_nodes, 6), dtype=bool)
        present[node_index, self.dofs[:, 1] - 1] = True
        # DOF condensed statically are not held at zero: they follow the others.
        condensed = np.asarray(self.metadata.get("condensed_dofs", []), dtype=np.int64)
        if condensed.size:
            condensed = condensed.reshape(-1, 2)
            known = np.isin(condensed[:, 0], self.node_ids)
            present[self.node_rows(condensed[known, 0]), condensed[known, 1] - 1] = True
        expected = np.ones((self.n_nodes, 6), dtype=bool)
        expected[~has_rot, 3:] = False
        # Nodes with no DOF at all count only where DOF of theirs were constrained (held).
        active = present.any(axis=1)
        held = np.asarray(self.metadata.get("constrained_dofs", []), dtype=np.int64)
        if held.size:
            held = held.reshape(-1, 2)
            held = held[np.isin(held[:, 0], self.node_ids)]
            rows = self.node_rows(held[:, 0])
            active[rows] = True
            expected[rows, held[:, 1] - 1] = True
        expected[~active] = False
        missing_nodes, missing_comp = np.nonzero(expected & ~present)
        missing_comp = missing_comp + 1
        if missing_nodes.size == 0:
            return np.eye(6), list(RIGID_MOTION_NAMES)
        r_abs = rigid_body_fields(self.coords, missing_nodes, missing_comp)
        # Null space of the missing DOF's rigid fields via the 6×6 Gram matrix (no n×n SVD).
        gram = r_abs.T @ r_abs
        w, v = np.linalg.eigh(gram)
        basis = v[:, w <= 1e-10 * float(w.max())]
        names = []
        for col in basis.T:
            k = int(np.argmax(np.abs(col)))
            names.append(RIGID_MOTION_NAMES[k] if np.abs(col[k]) > 0.99 else "combined")
        return basis, names

    def mass_properties(self) -> MassProperties:
        """Mass, CG and inertia about the CG from Rᵀ M R (B axes).

        For a model whose DOF set admits only some rigid motions (planar or beam-only decks),
        the entries that need an inadmissible motion are NaN: such a model does not say them.

        Returns
        -------
        MassProperties
            Mass [kg], CG position in B [m] and the inertia tensor about the CG [kg·m²].

        Raises
        ------
        ModelError
            When M gives no positive rigid-body mass.
        """
        rf = self.rigid_body_fields()
        mr = rf.T @ (self.M @ rf)
        basis, names = self.admissible_rigid_motions()
        # A held model (no rigid motion admitted) reports its free DOF's inertia as it is.
        full = basis.shape[1] in (0, 6)
        ok_t = np.array([full or f"t{a}" in names for a in "xyz"])
        ok_r = np.array([full or f"r{a}" in names for a in "xyz"])
        if basis.shape[1] == 0:
            ok_t &= np.diag(mr)[:3] > 0
        mass = float(np.mean(np.diag(mr)[:3][ok_t])) if ok_t.any() else 0.0
        if not mass > 0:
            raise ModelError("the mass matrix gives no positive rigid-body mass")
        # S = Tᵀ M Rθ = −m[c]ˣ: S[i, a] needs translation i and rotation a.
        s = np.where(ok_t[:, None] & ok_r[None, :], mr[:3, 3:], np.nan)
        cg = np.array([
            _first_finite(s[1, 2], -s[2, 1]), _first_finite(s[2, 0], -s[0, 2]),
            _first_finite(s[0, 1], -s[1, 0]),
        ]) / mass
        cg_known = np.where(np.isfinite(cg), cg, 0.0)
        j_o = np.where(ok_r[:, None] & ok_r[None, :], mr[3:, 3:], np.nan)
        j_cg = j_o - mass * (cg_known @ cg_known * np.eye(3) - np.outer(cg_known, cg_known))
        if not np.all(np.isfinite(cg)):
            # The parallel-axis shift needs the unknown CG components: keep what is defined.
            j_cg = np.where(np.isfinite(j_cg), j_cg, np.nan)
        return MassProperties(mass=mass, cg=cg, inertia_cg=0.5 * (j_cg + j_cg.T))

    # ------------------------------------------------------------ variants
    def with_fin_thickness(self, thickness: float | Mapping[str, float]) -> FEModel:
        """A copy with fin plates of a new thickness [m], by a sparse add (no re-mesh).

        Parameters
        ----------
        thickness : float or Mapping of str to float
            One thickness [m] for every fin set, or fin set name → thickness [m] (sets not
            named keep theirs). Each must be > 0.

        Returns
        -------
        FEModel
            The model with the new M, K and thickness split (other fields shared).

        Raises
        ------
        ModelError
            When the model has no thickness split (not meshed) or a thickness is not > 0.
        """
        if self.thickness_split is None:
            raise ModelError(
                "this model has no thickness split (only meshed models do): re-mesh instead"
            )
        if not isinstance(thickness, Mapping):
            thickness = {p.name: float(thickness) for p in self.thickness_split.parts}
        for name, t in thickness.items():
            if not t > 0:
                raise ModelError(f"fin thickness for {name!r} must be > 0 m, got {t!r}")
        M, K = self.thickness_split.matrices(thickness)
        parts = tuple(
            dataclasses.replace(p, thickness=float(thickness.get(p.name, p.thickness)))
            for p in self.thickness_split.parts
        )
        split = dataclasses.replace(self.thickness_split, parts=parts)
        return dataclasses.replace(self, M=M, K=K, thickness_split=split)

    def summary(self) -> dict:
        """The `flexrocket model --json` dictionary (DESIGN §10).

        Returns
        -------
        dict
            ``mass_kg`` [kg], ``cg_m`` (CG station [m] aft of the nose tip, None when the DOF
            set does not define it), ``inertia_cg_kgm2`` (3×3 nested lists [kg·m²] about the
            CG, B axes, None entries where undefined), ``n_nodes``, ``n_dof`` and ``groups``
            (name → node count).
        """
        mp = self.mass_properties()

        def clean(x):  # JSON has no NaN: what the DOF set does not define is null
            return None if not np.isfinite(x) else float(x)

        return {
            "mass_kg": mp.mass,
            "cg_m": clean(mp.cg_station),
            "inertia_cg_kgm2": [[clean(v) for v in row] for row in mp.inertia_cg],
            "n_nodes": self.n_nodes,
            "n_dof": self.n_dof,
            "groups": {k: int(v.size) for k, v in self.groups.items()},
        }

    def text(self, name: str) -> str:
        """The `flexrocket model` report of the model read from ``name``: size, mass, CG [m from
        the nose tip], inertia about the CG [kg·m², B axes] and groups.

        Parameters
        ----------
        name : str
            Where the model came from (file name), printed on the first line.

        Returns
        -------
        str
            The multi-line report.
        """
        out = self.summary()
        lines = [f"model      {name}"]
        lines += [f"note       {note}" for note in self.metadata.get("notes", [])]
        cg = "not defined by the DOF set" if out["cg_m"] is None else f"{out['cg_m']:.4f} m"
        lines += [f"nodes      {out['n_nodes']}", f"DOF        {out['n_dof']}",
                  f"mass       {out['mass_kg']:.4f} kg", f"CG         {cg} from the nose tip",
                  "inertia about the CG, B axes [kg·m²] (— where the DOF set does not define "
                  "it):"]
        lines += ["   " + "  ".join("           —" if v is None else f"{v:12.5g}" for v in row)
                  for row in out["inertia_cg_kgm2"]]
        lines.append("groups     " + ", ".join(f"{k} ({v} nodes)"
                                               for k, v in out["groups"].items()))
        return "\n".join(lines)


# ---------------------------------------------------------------------------- checks
def _first_finite(*values: float) -> float:
    for v in values:
        if np.isfinite(v):
            return float(v)
    return float("nan")


def _check_tables(model: FEModel) -> None:
    n_nodes = model.node_ids.size
    if model.coords.shape != (n_nodes, 3):
        raise ModelError(
            f"coords has shape {model.coords.shape}, expected ({n_nodes}, 3) for {n_nodes} nodes"
        )
    if not np.all(np.isfinite(model.coords)):
        bad = model.node_ids[~np.all(np.isfinite(model.coords), axis=1)][:5]
        raise ModelError(f"non-finite coordinates at nodes {bad.tolist()}")
    uniq, counts = np.unique(model.node_ids, return_counts=True)
    if np.any(counts > 1):
        raise ModelError(f"duplicate node ids: {uniq[counts > 1][:10].tolist()}")
    n_dof = model.dofs.shape[0]
    for name, mat in (("M", model.M), ("K", model.K)):
        if mat.shape != (n_dof, n_dof):
            raise ModelError(f"{name} is {mat.shape[0]}×{mat.shape[1]}, the DOF table has {n_dof}")
    comp = model.dofs[:, 1]
    if np.any((comp < 1) | (comp > 6)):
        i = int(np.nonzero((comp < 1) | (comp > 6))[0][0])
        raise ModelError(f"DOF {i}: component {comp[i]} is not in 1..6 (ux..rz)")
    known = np.isin(model.dofs[:, 0], model.node_ids)
    if not np.all(known):
        i = int(np.nonzero(~known)[0][0])
        raise ModelError(f"DOF {i} is on node {model.dofs[i, 0]}, which has no coordinates")
    keys = model.dofs[:, 0] * 8 + model.dofs[:, 1]
    uk, ci = np.unique(keys, return_counts=True)
    if np.any(ci > 1):
        k = int(uk[ci > 1][0])
        raise ModelError(f"duplicate DOF {dof_label(k // 8, k % 8)}")
    for g, nodes in model.groups.items():
        unknown = nodes[~np.isin(nodes, model.node_ids)]
        if unknown.size:
            raise ModelError(f"group {g!r} names unknown nodes {unknown[:5].tolist()}")


def _as_csr(A) -> sp.csr_matrix:
    """``A`` as a float64 CSR matrix: itself when it is one (not copied, as ``np.asarray``
    keeps an array), else converted."""
    if isinstance(A, sp.csr_matrix) and A.dtype == np.float64:
        return A
    return sp.csr_matrix(A, dtype=float)


def _check_matrices(model: FEModel) -> None:
    for name, mat in (("M", model.M), ("K", model.K)):
        # The extremes say both: max and min propagate a NaN, and an inf is one of them.
        hi, lo = (float(mat.data.max()), float(mat.data.min())) if mat.nnz else (0.0, 0.0)
        if not (np.isfinite(hi) and np.isfinite(lo)):
            raise ModelError(f"{name} has non-finite entries")
        scale = max(hi, -lo)
        if _built_symmetric(mat) or _exactly_symmetric(mat):
            continue
        asym = (mat - mat.T).tocoo()
        if asym.nnz:
            k = int(np.argmax(np.abs(asym.data)))
            if abs(asym.data[k]) > SYMMETRY_RTOL * scale:
                i, j = int(asym.row[k]), int(asym.col[k])
                raise ModelError(
                    f"{name} is not symmetric: {name}[{_lab(model, i)}, {_lab(model, j)}] − "
                    f"{name}[{_lab(model, j)}, {_lab(model, i)}] = {asym.data[k]:.3e} "
                    f"(largest entry {scale:.3e})"
                )
    dm = model.M.diagonal()
    bad = np.nonzero(~(dm > 0))[0]
    if bad.size:
        i = int(bad[0])
        what = "zero" if dm[i] == 0 else f"negative ({dm[i]:.3e})"
        more = f" and {bad.size - 1} more DOF" if bad.size > 1 else ""
        raise ModelError(
            f"node {model.dofs[i, 0]}: {what} mass on DOF {COMPONENT_NAMES[model.dofs[i, 1] - 1]}"
            f"{more} (massless DOF can be condensed statically with condense_massless())"
        )
    dk = model.K.diagonal()
    neg = np.nonzero(dk < 0)[0]
    if neg.size:
        i = int(neg[0])
        raise ModelError(f"K has a negative diagonal at {_lab(model, i)}: {dk[i]:.3e}")


# The arrays (data, indices, indptr) of the matrices a reader built symmetric entry for entry
# (`symmetric_by_construction`), while it constructs its model.
_BUILT_SYMMETRIC: ContextVar[tuple[tuple[np.ndarray, ...], ...]] = ContextVar(
    "flexrocket_built_symmetric", default=())


@contextmanager
def symmetric_by_construction(*matrices: sp.csr_matrix) -> Iterator[None]:
    """Within the block, the models constructed take ``matrices`` (CSR, by their very arrays)
    as symmetric without the check's transpose: for a reader whose matrices `mirrored` built
    from one triangle (exact and symmetric entry for entry by construction) and that nothing
    has touched since. Any other matrix, or these once changed into new arrays, is checked.

    Parameters
    ----------
    *matrices : scipy.sparse.csr_matrix
        The matrices known symmetric, identified by their ``data``, ``indices`` and
        ``indptr`` arrays.

    Yields
    ------
    None
        Control to the block, with the matrices registered (unregistered on exit).
    """
    token = _BUILT_SYMMETRIC.set(tuple((m.data, m.indices, m.indptr) for m in matrices))
    try:
        yield
    finally:
        _BUILT_SYMMETRIC.reset(token)


def _built_symmetric(A: sp.csr_matrix) -> bool:
    return any(A.data is d and A.indices is i and A.indptr is p
               for d, i, p in _BUILT_SYMMETRIC.get())


def _exactly_symmetric(A: sp.csr_matrix) -> bool:
    """A == Aᵀ entry for entry (the common case, e.g. a matrix built from one triangle), by
    comparing A's CSR arrays with those of its transpose — cheaper than forming A − Aᵀ."""
    At = A.T.tocsr()
    a = A if A.has_sorted_indices else A.sorted_indices()
    At.sort_indices()
    return (np.array_equal(a.indptr, At.indptr) and np.array_equal(a.indices, At.indices)
            and np.array_equal(a.data, At.data))


def _lab(model: FEModel, i: int) -> str:
    return dof_label(*model.dofs[i])


def _node_groups(model: FEModel, nodes: np.ndarray) -> str:
    names = [g for g, members in model.groups.items() if np.isin(nodes, members).any()]
    return ", ".join(names) if names else "no named group"


def _check_connected(model: FEModel) -> None:
    """The stiffness graph over nodes must be one piece, or a part flies away unrestrained."""
    node_index = model.dof_node_index
    if model.n_dof:
        # Most models: the DOF graph of K is already one piece (so are its nodes). A search
        # along K's rows from DOF 0 that reaches every DOF proves it without the transpose
        # an undirected component count builds (K is symmetric, checked before; a pattern
        # that is not falls through to the count below).
        reached = csgraph.breadth_first_order(model.K, 0, directed=True,
                                              return_predecessors=False)
        if reached.size == model.n_dof:
            return
        n_dof_parts, _ = csgraph.connected_components(model.K, directed=False)
        if n_dof_parts == 1:
            return
    k = model.K.tocoo()
    graph = sp.coo_matrix(
        (np.ones(k.nnz), (node_index[k.row], node_index[k.col])),
        shape=(model.n_nodes, model.n_nodes),
    )
    n_parts, labels = csgraph.connected_components(graph, directed=False)
    has_dof = np.zeros(model.n_nodes, dtype=bool)
    has_dof[node_index] = True  # nodes without DOF (fully held) are not pieces
    pieces = np.unique(labels[has_dof])
    if pieces.size <= 1:
        return
    n_parts = int(pieces.size)
    sizes = np.bincount(labels[has_dof], minlength=labels.max() + 1)
    main = int(np.argmax(sizes))
    desc = []
    for p in pieces:
        if p == main:
            continue
        nodes = model.node_ids[labels == p]
        desc.append(
            f"{nodes.size} node(s) {nodes[:4].tolist()}{'…' if nodes.size > 4 else ''} "
            f"({_node_groups(model, nodes)})"
        )
        if len(desc) == 4:
            break
    raise ModelError(
        f"K falls apart into {n_parts} unconnected pieces, so the model has "
        f"{6 * (n_parts - 1)} or more extra zero-energy modes: not connected to the rest: "
        + "; ".join(desc)
    )


def _check_rigid_residual(model: FEModel) -> None:
    """K·R ≈ 0 for each admissible rigid motion, relative to Σ|K_ij||R_j| row by row."""
    basis, names = model.admissible_rigid_motions()
    if basis.shape[1] == 0:
        return
    rf = model._rigid_fields
    if basis.shape != (6, 6) or not np.array_equal(basis, np.eye(6)):
        rf = rf @ basis
    K = model.K
    resid = K @ rf
    k_max = max(float(K.data.max()), -float(K.data.min())) if K.nnz else 0.0
    # Every row's denominator below is at least the last floor term: residuals within the
    # tolerance of it pass whatever their row scale (a sound model, round-off only), and
    # the |K|·|R| product is needed only when some are not.
    sure = RIGID_RESIDUAL_RTOL * 1e-4 * k_max * np.maximum(rf.max(axis=0), -rf.min(axis=0))
    if np.all((resid <= sure) & (resid >= -sure)):
        return
    rf_abs = np.abs(rf)
    K_abs = sp.csr_matrix((np.abs(K.data), K.indices, K.indptr), shape=K.shape)  # shares K's index
    scale = K_abs @ rf_abs
    # Rows whose scale is itself round-off (a DOF the motion barely reaches, or a motion that
    # reaches only one kind of row: spin about the axis of a beam on the axis moves rotations
    # only) are measured against the motion's largest row scale; round-off of the largest
    # entries (e.g. after rotating nodal frames) sets the last floor. One value per motion.
    floor = np.maximum(1e-9 * scale.max(axis=0), 1e-4 * k_max * rf_abs.max(axis=0)) + 1e-300
    rel = np.abs(resid, out=resid) / np.maximum(scale, floor, out=scale)
    worst = np.unravel_index(int(np.argmax(rel)), rel.shape)
    if rel[worst] > RIGID_RESIDUAL_RTOL:
        i, c = worst
        raise ModelError(
            f"rigid motion {names[c]} strains the model: (K·R) at {_lab(model, int(i))} is "
            f"{rel[worst]:.2e} of the row's scale (element with wrong coordinates or a "
            f"grounded spring?)"
        )


def rigid_residual(model: FEModel) -> float:
    """‖K·R‖_F / (‖K‖_F ‖R‖_F) for the admissible rigid motions (a single summary number).

    Parameters
    ----------
    model : FEModel
        The model.

    Returns
    -------
    float
        The relative residual (0 when K strains no admissible rigid motion).
    """
    basis, _ = model.admissible_rigid_motions()
    rf = model.rigid_body_fields() @ basis
    return float(
        np.linalg.norm(model.K @ rf) / (spla.norm(model.K) * np.linalg.norm(rf))
    )


CONDENSE_LIMIT = 2e8  # entries of the dense blocks K_bb⁻¹ K_ba a condensation may hold


def condense_massless(
    M: sp.spmatrix, K: sp.spmatrix, dofs: np.ndarray
) -> tuple[sp.csr_matrix, sp.csr_matrix, np.ndarray, np.ndarray]:
    """Statically condense the DOF with zero mass (Guyan): K ← K_aa − K_ab K_bb⁻¹ K_ba.

    A zero diagonal of a positive semi-definite M means its whole row is zero, so M_aa is kept
    as it is. K_bb⁻¹ is block diagonal over the connected sets of massless DOF (the graph of
    K_bb), so each set is condensed onto the DOF it couples to, and the result stays sparse
    where the sets are small (springs, links, offsets). A set whose dense block would exceed
    `CONDENSE_LIMIT` entries (e.g. every rotation of a lumped-mass shell model, which K_bb
    couples into one set) is refused, saying so. Returns (M_aa, K_aa_condensed, dofs_kept,
    dofs_condensed).

    Parameters
    ----------
    M, K : scipy.sparse.spmatrix
        Symmetric mass and stiffness matrices (n_dof, n_dof), M positive semi-definite.
    dofs : ndarray
        (n_dof, 2) DOF table (node id, component 1..6) of their rows.

    Returns
    -------
    M_aa : scipy.sparse.csr_matrix
        Mass matrix of the kept DOF (those with a positive mass diagonal).
    K_aa : scipy.sparse.csr_matrix
        Condensed, symmetrized stiffness matrix of the kept DOF (K itself when none is
        massless).
    dofs_kept : ndarray
        (n_a, 2) DOF table of the kept DOF.
    dofs_condensed : ndarray
        (n_b, 2) DOF table of the condensed (massless) DOF; empty when there are none.

    Raises
    ------
    ModelError
        When the massless DOF form a mechanism or a set exceeds `CONDENSE_LIMIT`.
    """
    from scipy.sparse.csgraph import connected_components

    M = sp.csr_matrix(M, dtype=float)
    K = sp.csr_matrix(K, dtype=float)
    dofs = np.asarray(dofs)
    massless = ~(M.diagonal() > 0)
    if not massless.any():
        return M, K, dofs, dofs[:0]
    a = np.nonzero(~massless)[0]
    b = np.nonzero(massless)[0]
    kbb = K[b][:, b].tocsr()
    kba = K[b][:, a].tocsr()
    n_sets, label = connected_components(kbb, directed=False)
    order = np.argsort(label, kind="stable")
    starts = np.searchsorted(label[order], np.arange(n_sets + 1))
    sizes = np.diff(starts)
    single = order[starts[:-1][sizes == 1]]  # sets of one DOF: K_bb⁻¹ is a diagonal there
    kii = kbb.diagonal()[single]
    if np.any(~(kii > 0)):
        i = single[~(kii > 0)][0]
        raise ModelError(f"cannot condense {b.size} massless DOF (e.g. {dof_label(*dofs[b[i]])}"
                         "): their stiffness block is singular — they form a mechanism")
    ks = kba[single]
    kaa = K[a][:, a] - (ks.T @ sp.diags(1.0 / kii) @ ks)
    rows, cols, vals = [], [], []
    for c in np.nonzero(sizes > 1)[0]:
        idx = order[starts[c]:starts[c + 1]]
        block = kba[idx]
        coupled = np.unique(block.indices)
        if coupled.size == 0:
            continue
        if idx.size * coupled.size > CONDENSE_LIMIT:
            raise ModelError(
                f"cannot condense {b.size} massless DOF: {idx.size} of them (e.g. "
                f"{dof_label(*dofs[b[idx[0]]])}) form one connected set coupled to "
                f"{coupled.size} DOF, a dense block of {idx.size * coupled.size:.2g} entries; "
                "give those DOF their inertia (a consistent mass matrix, or rotational "
                "inertia) in the export")
        try:
            x = sla.solve(kbb[idx][:, idx].toarray(), block[:, coupled].toarray(),
                          assume_a="sym")
        except (np.linalg.LinAlgError, sla.LinAlgError) as exc:
            raise ModelError(
                f"cannot condense {b.size} massless DOF (e.g. {dof_label(*dofs[b[idx[0]]])}): "
                "their stiffness block is singular — they form a mechanism") from exc
        if not np.all(np.isfinite(x)):
            raise ModelError(
                f"cannot condense {b.size} massless DOF (e.g. {dof_label(*dofs[b[idx[0]]])}): "
                "their stiffness block is singular — they form a mechanism")
        corr = block[:, coupled].T @ x  # K_ab K_bb⁻¹ K_ba on the coupled DOF of this set
        rows.append(np.repeat(coupled, coupled.size))
        cols.append(np.tile(coupled, coupled.size))
        vals.append(np.asarray(corr).ravel())
    if rows:
        correction = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                           np.concatenate(cols))),
                                   shape=kaa.shape)
        kaa = kaa - correction
    kc = 0.5 * (kaa + kaa.T)
    return M[a][:, a].tocsr(), sp.csr_matrix(kc), dofs[a], dofs[b]


__all__ = ["COMPONENT_NAMES", "CONDENSE_LIMIT", "FEModel", "MassProperties", "RIGID_MOTION_NAMES",
           "RIGID_RESIDUAL_RTOL", "SYMMETRY_RTOL", "ThicknessPart", "ThicknessSplit",
           "condense_massless", "dof_label", "rigid_body_fields", "rigid_residual",
           "symmetric_by_construction"]
