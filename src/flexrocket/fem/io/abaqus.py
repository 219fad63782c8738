"""Abaqus: global matrices from ``*MATRIX GENERATE`` / ``*MATRIX OUTPUT`` (``.mtx``) and the
input deck (``.inp``) for node coordinates, sets, nodal frames and materials.

Matrix files (one per matrix, ``<job>_STIF<step>.mtx`` and ``<job>_MASS<step>.mtx``)
    * labelled form (``FORMAT=MATRIX INPUT``, the default): ``row node, row dof, col node,
      col dof, value`` per line;
    * coordinate form (``FORMAT=COORDINATE``): ``row col value``, 1-based equation numbers.

    Either one triangle (the other is filled in) or both (every off-diagonal entry must then
    have its mirror). Duplicate entries, missing diagonals and a file that ends mid-line are
    errors: a truncated file is never read as a smaller model.

Coordinate form: the file has no labels, so equation numbers are mapped to (node, DOF) from
the ``.inp``, under this assumption (the one EXUDYN's reader makes for these fixtures): the
equations are the nodes that elements use, in ascending label order, each with its active DOF
in ascending order; the active DOF of a node are the union over the element types on it
(solid ``C3D*``, trusses, membranes, continuum shells and ``MASS``: 1–3; shells, 3-D beams
and connectors: 1–6; 2-D beams: 1, 2, 6; plane and axisymmetric: 1, 2; ``ROTARYI``: 4–6).
Other element types need ``element_dofs``. The equation count must equal that of the ``.inp``,
else a :class:`~flexrocket.errors.ModelError` says both. Nodes that carry DOF without an
element (reference points of couplings) break this mapping: use the labelled form for them.

Labelled form: DOF on node labels the ``.inp`` does not define (negative labels, Abaqus'
internal nodes and Lagrange multipliers, or its very large internal numbers) and DOF numbers
above 6 (warping, pressure, temperature) are condensed statically when they carry no mass and
their stiffness block is regular (recorded in ``metadata["internal_dofs_condensed"]``), else
reported. Every DOF that the ``.inp``'s elements give a node must be in the matrices, unless
a ``*Boundary`` holds it.

Nodal frames: ``*Transform`` (TYPE=R rectangular, TYPE=C cylindrical) on a node set means
that node's matrix rows and columns are in the local axes (the way Abaqus writes them); they
are rotated to the basic (global) frame. TYPE=S (spherical) is reported as unsupported.

Parts and assemblies: a deck without parts, or an assembly with a single instance (its
translation and rotation applied to the nodes and to part-level ``*Transform`` axes) is read;
the matrix labels are then the instance's node labels. Several instances with nodes, and
assembly-level nodes beside an instance, are reported as unsupported (their labels in the
matrix output are Abaqus' internal numbers): write the deck without parts and assemblies.

Keywords are case-insensitive, ``**`` starts a comment, a keyword line ending in a comma
continues on the next line, and so does an ``*Element`` data line. ``*Include`` and
``INPUT=`` on data keywords are followed. Set names become lower-case group names (node sets,
and the nodes of element sets; ``internal`` sets are not groups). ``*Material`` with
``*Density`` and ``*Elastic`` goes into ``metadata["materials"]`` (converted to SI).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ...atomic import atomic_path
from ...errors import ModelError
from ..model import COMPONENT_NAMES, FEModel
from .abaqus_inp import InpData, read_inp
from .abaqus_mtx import MtxData, read_mtx
from .common import (
    CONSTRAINED_DIAGONAL,
    LabelledMatrix,
    build_model,
    mirrored,
    unique_ints,
    unit_system,
)

FORMATS = ("abaqus-mtx", "abaqus-inp")

SNIFF_BYTES = 4096
_FLOAT = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][-+]?\d+)?"
_LABELLED_RE = re.compile(
    rf"^\s*-?\d+\s*,\s*\d+\s*,\s*-?\d+\s*,\s*\d+\s*,\s*{_FLOAT}\s*,?\s*$"
)
_COORD_RE = re.compile(rf"^\s*\d+\s+\d+\s+{_FLOAT}\s*$")
_INP_KEYWORDS = re.compile(
    r"^\*\s*(heading|node|element|part|assembly|instance|nset|elset|material|step|include|"
    r"preprint|parameter|solid section|shell section|beam section)\b",
    re.IGNORECASE | re.MULTILINE,
)


# ============================================================================ assembly
def _coordinate_labels(inp: InpData, overrides, n_eq_files: dict[str, int]) -> np.ndarray:
    """(n_eq, 2) labels of the equations of a coordinate-form file (module docstring)."""
    active, unknown = inp.node_dofs(overrides)
    if not inp.elements:
        raise ModelError(
            f"{inp.path.name}: the matrices are in coordinate form (no labels), and the deck "
            "has no elements to tell which DOF each node has"
        )
    if unknown:
        kinds = ", ".join(f"{k} ({v})" for k, v in sorted(unknown.items()))
        raise ModelError(
            f"{inp.path.name}: cannot map coordinate-form equations to nodes: the active DOF "
            f"of element type(s) {kinds} are not known; pass element_dofs={{type: [dofs]}} or "
            "write the matrices with FORMAT=MATRIX INPUT (labelled)"
        )
    nodes = sorted(active)
    labels = np.array([(n, d) for n in nodes for d in sorted(active[n])],
                      dtype=np.int64).reshape(-1, 2)
    n_eq = labels.shape[0]
    counts: dict[tuple[int, ...], int] = {}
    for n in nodes:
        key = tuple(sorted(active[n]))
        counts[key] = counts.get(key, 0) + 1
    how = " + ".join(f"{c} nodes × {len(k)} DOF" for k, c in counts.items())
    for name, n_file in n_eq_files.items():
        if n_file != n_eq:
            held = sum(len(v) for k, v in inp.boundaries.items() if k in active)
            hint = (f"; *Boundary holds {held} DOF, if Abaqus left those out the sizes would "
                    f"differ by that" if held else "")
            raise ModelError(
                f"{name}: {n_file} equations, but {inp.path.name} implies {n_eq} ({how} "
                f"— the nodes that elements use, in ascending order, with their elements' "
                f"DOF){hint}: a truncated file or a different model? (a model with reference "
                "points, internal nodes or hybrid elements needs FORMAT=MATRIX INPUT)"
            )
    return labels


def _entries(mtx: MtxData, labels_of_eq: np.ndarray | None):
    if mtx.form == "coordinate":
        assert labels_of_eq is not None
        return labels_of_eq[mtx.rows - 1], labels_of_eq[mtx.cols - 1]
    return mtx.rows, mtx.cols


def _triangle_and_dups(mtx: MtxData, ri: np.ndarray, ci: np.ndarray, n: int, what: str,
                       A: sp.csr_matrix) -> bool:
    """Check duplicates; return True if both triangles are stored, False for one triangle.
    ``A`` is the entries' CSR (duplicates summed, explicit zeros kept). The common cases are
    told by the sparsity pattern (no sort of the entries); anything else goes to the
    entry-by-entry check, which names the line."""
    if A.nnz == ri.size:
        if np.all(ri >= ci) or np.all(ri <= ci):
            return False  # one triangle, as Abaqus writes a symmetric matrix
        P = sp.csr_matrix((np.ones(A.nnz), A.indices, A.indptr), shape=A.shape)
        off = P - sp.diags(P.diagonal())
        both = off.multiply(off.T).nnz
        if both == 0:
            return False
        if both == off.nnz:
            return True
    return _triangle_and_dups_by_entry(mtx, ri, ci, n, what)


def _triangle_and_dups_by_entry(mtx: MtxData, ri: np.ndarray, ci: np.ndarray, n: int,
                                what: str) -> bool:
    key = ri * n + ci
    order = np.argsort(key, kind="stable")
    dup = np.nonzero(np.diff(key[order]) == 0)[0]
    if dup.size:
        k1, k2 = order[dup[0]], order[dup[0] + 1]
        raise ModelError(f"{mtx.path.name} line {mtx.lines[k2]}: {what} entry duplicates the "
                         f"one on line {mtx.lines[k1]}")
    off = ri != ci
    if not off.any():
        return False
    mirrored = np.isin(ci[off] * n + ri[off], key)
    if mirrored.all():
        return True
    if not mirrored.any():
        return False
    k = int(np.nonzero(off)[0][np.nonzero(~mirrored)[0][0]])
    raise ModelError(
        f"{mtx.path.name} line {mtx.lines[k]}: {what}: {int(mirrored.sum())} off-diagonal "
        f"entries have their mirror entry and {int((~mirrored).sum())} do not, so the file "
        "holds neither one triangle nor both (truncated?); this entry has no mirror"
    )


def _lab(label) -> str:
    node, comp = int(label[0]), int(label[1])
    name = COMPONENT_NAMES[comp - 1] if 1 <= comp <= 6 else f"DOF {comp}"
    return f"node {node} {name}"


def _condense_internal(Mm, Km, internal: np.ndarray, labels: np.ndarray, source: str):
    a = np.nonzero(~internal)[0]
    b = np.nonzero(internal)[0]
    mb = abs(Mm[b]).sum()
    if mb > 0:
        raise ModelError(
            f"{source}: {b.size} DOF on internal nodes or with DOF numbers above 6 (e.g. "
            f"{_lab(labels[b[0]])}) carry mass, so they cannot be condensed statically; "
            "the model cannot be represented with nodal ux..rz DOF"
        )
    Kbb = Km[b][:, b].tocsc()
    Kba = Km[b][:, a].tocsc()
    coupled = np.unique(Kba.tocoo().col)  # retained DOF the internal ones touch
    try:
        lu = spla.splu(Kbb)
        x = lu.solve(Kba[:, coupled].toarray())
        ok = bool(np.all(np.isfinite(x)))
    except RuntimeError:
        ok = False
    if not ok:
        raise ModelError(
            f"{source}: {b.size} DOF on internal nodes or with DOF numbers above 6 (e.g. "
            f"{_lab(labels[b[0]])}) have a singular stiffness block (Lagrange multipliers?), "
            "so they cannot be condensed statically; avoid hybrid elements and Lagrange "
            "multiplier constraints, or define those nodes in the deck"
        )
    corr = sp.coo_matrix(Kba[:, coupled].T @ x)  # K_ab K_bb⁻¹ K_ba on the coupled DOF
    corr = sp.csr_matrix((corr.data, (coupled[corr.row], coupled[corr.col])),
                         shape=(a.size, a.size))
    Kc = Km[a][:, a] - corr
    Kc = 0.5 * (Kc + Kc.T)
    return Mm[a][:, a].tocsr(), sp.csr_matrix(Kc), labels[a]


def _assemble(
    inp: InpData, K: MtxData, M: MtxData, *, units: str | None,
    element_dofs: Mapping[str, Sequence[int]] | None, massless_ok: bool,
) -> FEModel:
    # Read whole (over 120 lines): the assembly of the parsed keywords into one model.
    us = unit_system(units)
    if K.form != M.form:
        raise ModelError(f"{K.path.name} is in {K.form} form but {M.path.name} in {M.form} "
                         "form; write both with the same *MATRIX OUTPUT, FORMAT=")
    notes = list(inp.notes)
    eq_labels = None
    if K.form == "coordinate":
        sizes = {K.path.name: int(max(K.rows.max(), K.cols.max())),
                 M.path.name: int(max(M.rows.max(), M.cols.max()))}
        eq_labels = _coordinate_labels(inp, element_dofs, sizes)
        notes.append(
            "coordinate-form equations mapped to (node, DOF) as the nodes of the elements in "
            "ascending label order × their elements' DOF in ascending order"
        )
    k_rows, k_cols = _entries(K, eq_labels)
    m_rows, m_cols = _entries(M, eq_labels)
    every = (k_rows, k_cols, m_rows, m_cols)
    # One integer key per label (node, DOF): a 1-D unique, far faster than unique(axis=0).
    node_min = min(int(a[:, 0].min()) for a in every)
    span = max(int(a[:, 1].max()) for a in every) + 1
    codes = [(a[:, 0] - node_min) * span + a[:, 1] for a in every]
    keys = unique_ints(*codes)
    if keys[-1] < 64 * keys.size + 1024:  # compact ids: a look-up table, no sort
        lut = np.empty(int(keys[-1]) + 1, dtype=np.int64)
        lut[keys] = np.arange(keys.size)
        kr, kc, mr, mc = (lut[c] for c in codes)
    else:
        kr, kc, mr, mc = (np.searchsorted(keys, c) for c in codes)
    labels = np.column_stack([keys // span + node_min, keys % span])
    n = labels.shape[0]
    # The stored entries as CSR (duplicates summed: fewer entries than lines means some).
    k_csr = sp.coo_matrix((K.values, (kr, kc)), shape=(n, n)).tocsr()
    m_csr = sp.coo_matrix((M.values, (mr, mc)), shape=(n, n)).tocsr()
    k_both = _triangle_and_dups(K, kr, kc, n, "stiffness", k_csr)
    m_both = _triangle_and_dups(M, mr, mc, n, "mass", m_csr)

    # Internal nodes / DOF the deck does not define (condensed below).
    internal = ~np.isin(labels[:, 0], inp.node_ids) | (labels[:, 1] > 6)

    # Every nodal DOF needs a diagonal in both files (a missing one means truncation); a DOF
    # held by a penalty diagonal in K needs no mass.
    kd = kr == kc
    penalty = np.zeros(n, dtype=bool)
    penalty[kr[kd][np.abs(K.values[kd]) >= CONSTRAINED_DIAGONAL]] = True
    for mtx, r, c, what in ((K, kr, kc, "stiffness"), (M, mr, mc, "mass")):
        has = internal | penalty if what == "mass" else internal.copy()
        has[r[r == c]] = True
        if not has.all():
            miss = np.nonzero(~has)[0]
            if what == "mass" and massless_ok:
                notes.append(f"{miss.size} DOF not in the mass file taken as massless")
                continue
            raise ModelError(
                f"{mtx.path.name}: no {what} diagonal entry for {miss.size} DOF (e.g. "
                f"{_lab(labels[miss[0]])}, of {n} in the matrices): the file looks truncated"
                + (" (pass massless_ok=True if those DOF really have no mass)"
                   if what == "mass" else "")
            )

    Km = k_csr if k_both else mirrored(k_csr)
    Mm = m_csr if m_both else mirrored(m_csr)

    meta: dict[str, object] = {}
    if internal.any():
        neg = int(np.sum(labels[internal, 0] < 0))
        Mm, Km, labels = _condense_internal(Mm, Km, internal, labels, K.path.name)
        meta["internal_dofs_condensed"] = int(internal.sum())
        notes.append(
            f"{int(internal.sum())} DOF on internal nodes ({neg} on negative labels) or with "
            "DOF numbers above 6 condensed statically"
        )

    # Element coverage: DOF the elements give a node must be present (labelled form). Those
    # a *Boundary holds and the files leave out are added as penalty-constrained DOF, so the
    # model knows they are held (not free).
    held: list[tuple[int, int]] = []
    if K.form == "labelled" and inp.elements:
        active, _ = inp.node_dofs(element_dofs)
        present = {(int(a), int(b)) for a, b in labels.tolist()}
        for node in sorted(active):
            for d in sorted(active[node]):
                if (node, d) in present:
                    continue
                if d in inp.boundaries.get(node, ()):
                    held.append((node, d))
                    continue
                raise ModelError(
                    f"{K.path.name}: no entries for {_lab((node, d))}, which the elements "
                    f"of {inp.path.name} give that node: the matrix files look truncated "
                    "or belong to another model"
                )
    if held:
        notes.append(f"{len(held)} DOF held by *Boundary and absent from the matrices")

    held_lab = np.asarray(held, dtype=np.int64).reshape(-1, 2)
    if held:  # the held DOF: a penalty diagonal in K, no mass
        nh = held_lab.shape[0]
        Km = sp.block_diag([Km, sp.identity(nh) * (10.0 * CONSTRAINED_DIAGONAL)], format="csr")
        Mm = sp.block_diag([Mm, sp.csr_matrix((nh, nh))], format="csr")
        labels = np.concatenate([labels, held_lab])
    L = us.length
    materials = {}
    for name, props in inp.materials.items():
        conv = dict(props)
        if "density" in conv:
            conv["density"] = conv["density"] * us.mass / L**3
        if "elastic" in conv:
            e, nu = conv["elastic"]
            conv["elastic"] = (e * us.force / L**2, nu)
        materials[name] = conv
    meta.update({
        "format": "abaqus-mtx",
        "mtx_form": K.form,
        "stiffness_file": str(K.path),
        "mass_file": str(M.path),
        "inp_file": str(inp.path),
        "materials": materials,
        "sections": inp.sections,
        "notes": notes,
    })
    frames = {nid: f for nid, f in inp.transforms.items()}
    return build_model(
        M=LabelledMatrix(labels, Mm, "M"), K=LabelledMatrix(labels, Km, "K"),
        node_ids=inp.node_ids, coords=inp.coords, frames=frames or None,
        groups=inp.groups(), element_kinds=inp.element_kinds(), metadata=meta, units=units,
        source=f"{K.path.name} + {M.path.name} + {inp.path.name}",
    )


def read_abaqus(
    *, stiffness: str | Path, mass: str | Path, inp: str | Path, units: str | None = None,
    element_dofs: Mapping[str, Sequence[int]] | None = None, massless_ok: bool = False,
) -> FEModel:
    """Read K and M (``.mtx``, either form) with the deck ``inp`` into an `FEModel` in SI.

    ``units`` names the deck's unit system (``"mm-t-s"``, ...; None: SI). ``element_dofs``
    adds or overrides the active DOF of element types (coordinate form). ``massless_ok``
    accepts DOF without a mass diagonal (condensed as massless) instead of calling the mass
    file truncated.

    Parameters
    ----------
    stiffness, mass : str or Path
        The K and M ``.mtx`` files (the same form).
    inp : str or Path
        The input deck.
    units : str, optional
        The deck's unit system name; None: SI.
    element_dofs : Mapping[str, Sequence[int]], optional
        Element type → active DOF (1..6).
    massless_ok : bool
        Take DOF without a mass diagonal as massless.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame.
    """
    data = read_inp(inp)
    return _assemble(data, read_mtx(stiffness), read_mtx(mass), units=units,
                     element_dofs=element_dofs, massless_ok=massless_ok)


# ============================================================================ sniff / read
def sniff(path: Path) -> str | None:
    """"abaqus-inp", "abaqus-mtx" or None, from the first few KB of one file.

    Parameters
    ----------
    path : Path
        The file.

    Returns
    -------
    str or None
        ``"abaqus-inp"`` (an ``.inp`` keyword at a line's start), ``"abaqus-mtx"`` (labelled
        lines, or coordinate lines in a ``.mtx`` file) or None.
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            head = fh.read(SNIFF_BYTES).decode("latin-1")
    except OSError:
        return None
    lines = head.splitlines()
    if len(head) == SNIFF_BYTES and lines:
        lines = lines[:-1]  # the last line may be cut off
    data = [s for s in lines if s.strip() and not s.lstrip().startswith("**")]
    if not data:
        return None
    if _INP_KEYWORDS.search("\n".join(s.strip() for s in data)):
        return "abaqus-inp"
    sample = data[:20]
    if all(_LABELLED_RE.match(s) for s in sample):
        return "abaqus-mtx"
    if path.suffix.lower() == ".mtx" and all(_COORD_RE.match(s) for s in sample):
        return "abaqus-mtx"
    return None


def _role(path: Path) -> str:
    name = path.name.upper()
    stif, mass = "STIF" in name, "MASS" in name
    if stif == mass:
        raise ModelError(
            f"{path}: cannot tell whether this matrix file is the stiffness or the mass: "
            "its name should contain STIF or MASS (as Abaqus names them, <job>_STIF1.mtx)"
        )
    return "stiffness" if stif else "mass"


def _siblings(inp: Path, role: str) -> Path:
    tag = "STIF" if role == "stiffness" else "MASS"
    stem = inp.stem.upper()
    found = sorted(
        p for p in inp.parent.iterdir()
        if p.suffix.lower() == ".mtx" and p.name.upper().startswith(stem)
        and tag in p.name.upper()[len(stem):]
    )
    if len(found) != 1:
        what = "none" if not found else ", ".join(p.name for p in found)
        raise ModelError(
            f"{inp}: give the {role} matrix file: looked for {inp.stem}*{tag}*.mtx beside it "
            f"and found {what}"
        )
    return found[0]


def read(paths: Sequence[str | Path], *, units: str | None = None) -> FEModel:
    """Read a model from its files: one ``.inp`` and the ``*STIF*.mtx`` and ``*MASS*.mtx``
    matrix files (roles from content and names). Given only the ``.inp``, the matrix files
    beside it named ``<job>*STIF*.mtx`` / ``<job>*MASS*.mtx`` are used.

    Parameters
    ----------
    paths : sequence of str or Path
        The files (a single path is accepted too).
    units : str, optional
        The deck's unit system name; None: SI.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame.

    Raises
    ------
    ModelError
        For an unknown or missing file, two files of one role, no ``.inp``, or no single
        matrix file of a role beside it.
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    roles: dict[str, Path] = {}
    for p in map(Path, paths):
        kind = sniff(p)
        if kind is None:
            if not p.is_file():
                raise ModelError(f"{p}: no such file")
            if p.suffix.lower() == ".inp":
                kind = "abaqus-inp"
            elif p.suffix.lower() == ".mtx":
                kind = "abaqus-mtx"
            else:
                raise ModelError(f"{p}: neither an Abaqus input deck nor an Abaqus .mtx file")
        role = "inp" if kind == "abaqus-inp" else _role(p)
        if role in roles:
            raise ModelError(f"two {role} files given: {roles[role]} and {p}")
        roles[role] = p
    if "inp" not in roles:
        raise ModelError("an Abaqus model needs its .inp (for the node coordinates) beside "
                         "the .mtx files")
    for role in ("stiffness", "mass"):
        if role not in roles:
            roles[role] = _siblings(roles["inp"], role)
    return read_abaqus(stiffness=roles["stiffness"], mass=roles["mass"], inp=roles["inp"],
                       units=units)


# ============================================================================ write
_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_\-]*$")


def _set_name(name: str) -> str:
    if _NAME_RE.match(name):
        return name
    if '"' in name:
        raise ModelError(f"group name {name!r} cannot be written as an Abaqus set name")
    return f'"{name}"'


def _mtx_text(A: sp.csr_matrix, dofs: np.ndarray) -> str:
    c = sp.tril(A).tocoo()  # lower triangle in DOF-table order (row ≥ col)
    order = np.lexsort((c.col, c.row))
    r, k, v = c.row[order], c.col[order], c.data[order]
    # Each DOF's "node,dof" once; then one C-level % over all entries (values as repr: the
    # shortest text that reads back exactly).
    lab = np.array([f"{a},{b}" for a, b in np.asarray(dofs).tolist()], dtype=object)
    flat = np.empty(3 * v.size, dtype=object)
    flat[0::3], flat[1::3], flat[2::3] = lab[r], lab[k], v.tolist()
    return ("%s, %s, %r\n" * v.size) % tuple(flat.tolist())


def write(model: FEModel, path: str | Path) -> list[Path]:
    """Write ``model`` as ``<base>.inp`` (``*Node`` and one ``*Nset`` per group) with
    ``<base>_STIF1.mtx`` and ``<base>_MASS1.mtx`` (labelled form, lower triangle, values in
    full precision), atomically. ``path`` is the base name (a ``.inp``/``.mtx`` suffix is
    dropped). SI units, basic frame. Returns the three paths.

    Parameters
    ----------
    model : fem.model.FEModel
        The model; node labels must be positive.
    path : str or Path
        The base name.

    Returns
    -------
    list of Path
        The ``.inp``, the stiffness and the mass file.
    """
    path = Path(path)
    base = path.with_suffix("") if path.suffix.lower() in (".inp", ".mtx") else path
    if np.any(model.node_ids <= 0):
        bad = model.node_ids[model.node_ids <= 0][:5].tolist()
        raise ModelError(f"Abaqus node labels must be positive; the model has {bad}")
    inp = base.with_name(base.name + ".inp")
    stif = base.with_name(base.name + "_STIF1.mtx")
    mass = base.with_name(base.name + "_MASS1.mtx")
    out = ["*Heading", f"** flexrocket FE model: {model.n_nodes} nodes, {model.n_dof} DOF, SI "
           "units (m, kg, s), basic frame", "** matrices: "
           f"{stif.name}, {mass.name} (FORMAT=MATRIX INPUT)", "*Node"]
    out += [f"{i}, {x!r}, {y!r}, {z!r}"
            for i, (x, y, z) in zip(model.node_ids.tolist(), model.coords.tolist(), strict=True)]
    for name, ids in model.groups.items():
        out.append(f"*Nset, nset={_set_name(name)}")
        ids = ids.tolist()
        out += [", ".join(map(str, ids[k:k + 16])) for k in range(0, len(ids), 16)]
    for target, text in ((stif, _mtx_text(model.K, model.dofs)),
                         (mass, _mtx_text(model.M, model.dofs))):
        with atomic_path(target) as tmp:
            tmp.write_text(text, encoding="ascii")
    with atomic_path(inp) as tmp:
        tmp.write_text("\n".join(out) + "\n", encoding="utf-8")
    return [inp, stif, mass]


__all__ = ["FORMATS", "SNIFF_BYTES", "read", "read_abaqus", "sniff", "write"]
