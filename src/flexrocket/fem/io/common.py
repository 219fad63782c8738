"""What every FE reader shares: label alignment, nodal frames, constraints, massless DOF,
unit systems and the final `FEModel`.

Readers parse their files into plain arrays — matrix triplets over (node, component) labels,
node coordinates, optional nodal frames and groups — and call :func:`build_model`, which:

1. aligns M and K by (node, component) label, never by position;
2. drops constrained DOF (a diagonal ≥ 1e30, Abaqus' and ANSYS' penalty for a fixed DOF), and
   records them in ``metadata["constrained_dofs"]``;
3. rotates nodal coordinate systems to the basic frame (T K Tᵀ per node triplet);
4. converts a named unit system to SI (energy-consistent scaling of every entry);
5. condenses massless DOF statically (Guyan), recorded in ``metadata["condensed_dofs"]``;
6. builds the `FEModel`, whose construction checks then run.

It also holds the text-file pieces that several readers use (so that no format module has to
import another one that imports it back): reading a text file or its first bytes, numbers in
Fortran-ish text, DOF component names, node tables and their length unit, labelled triplets
from a stored triangle, and telling K from M by a file's name.
"""

from __future__ import annotations

import io
import re
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from ...errors import ModelError
from ..model import FEModel, condense_massless, symmetric_by_construction
from . import records
from .numbers import DIGITS, parse_real_lines, read_reals

CONSTRAINED_DIAGONAL = 1e30


@dataclass(frozen=True)
class UnitSystem:
    """A consistent unit system: SI value = value × factor.

    length [m], mass [kg], time [s]; force = mass·length/time².
    """

    name: str
    length: float
    mass: float
    time: float

    @property
    def force(self) -> float:
        return self.mass * self.length / self.time**2


UNIT_SYSTEMS = {
    "si": UnitSystem("si", 1.0, 1.0, 1.0),
    "m-kg-s": UnitSystem("m-kg-s", 1.0, 1.0, 1.0),
    "mm-t-s": UnitSystem("mm-t-s", 1e-3, 1e3, 1.0),
    "mm-kg-ms": UnitSystem("mm-kg-ms", 1e-3, 1.0, 1e-3),
    "mm-g-ms": UnitSystem("mm-g-ms", 1e-3, 1e-3, 1e-3),
    "in-lbf-s": UnitSystem("in-lbf-s", 0.0254, 4.4482216152605 / 0.0254, 1.0),
    "ft-slug-s": UnitSystem("ft-slug-s", 0.3048, 14.593902937, 1.0),
}


def unit_system(name: str | None) -> UnitSystem:
    """Look up a unit system by name (None → SI).

    Parameters
    ----------
    name : str, optional
        A key of `UNIT_SYSTEMS` (``"si"``, ``"mm-t-s"``, ``"in-lbf-s"`` …; case and surrounding
        blanks ignored); None means SI.

    Returns
    -------
    UnitSystem
        The unit system.

    Raises
    ------
    ModelError
        For an unknown name.
    """
    if name is None:
        return UNIT_SYSTEMS["si"]
    key = name.strip().lower()
    if key not in UNIT_SYSTEMS:
        raise ModelError(
            f"unknown unit system {name!r}; expected one of {', '.join(sorted(UNIT_SYSTEMS))}"
        )
    return UNIT_SYSTEMS[key]


@dataclass(frozen=True)
class MatrixTriplets:
    """A sparse symmetric matrix as (row label, column label, value) triplets.

    ``rows`` and ``cols`` are (n, 2) arrays of (node id, component 1..6). ``symmetric``:
    only one triangle is stored (the other is filled in); both triangles present are
    accepted too (and checked by the model)."""

    rows: np.ndarray
    cols: np.ndarray
    values: np.ndarray
    symmetric: bool = True
    name: str = "matrix"


def _compact_span(*arrays: np.ndarray) -> tuple[int, int] | None:
    """(min, max) of integer arrays whose values span little more than their size (DOF
    keys of a numbered model), so that a table over the span is cheap; None otherwise."""
    full = [a for a in arrays if a.size]
    if not full:
        return None
    lo = min(int(a.min()) for a in full)
    hi = max(int(a.max()) for a in full)
    return (lo, hi) if hi - lo < 4 * sum(a.size for a in full) + (1 << 20) else None


def _compact_offset(a: np.ndarray) -> int | None:
    span = _compact_span(a)
    return None if span is None else span[0]


def unique_ints(*arrays: np.ndarray) -> np.ndarray:
    """Sorted unique values of one or more integer arrays (of their union): by a table over
    the values' span when it is compact, else by a sort (NumPy 2's hash-based ``np.unique``
    is many times slower on millions of distinct integers).

    Parameters
    ----------
    *arrays : ndarray
        Integer arrays of any shape (flattened).

    Returns
    -------
    ndarray
        1-D sorted distinct values of all of them.
    """
    arrays = [np.asarray(a).ravel() for a in arrays]
    span = _compact_span(*arrays)
    if span is not None:
        lo, hi = span
        seen = np.zeros(hi - lo + 1, dtype=bool)
        for a in arrays:
            seen[a - lo] = True
        return (np.flatnonzero(seen) + lo).astype(np.result_type(*arrays), copy=False)
    a = np.concatenate(arrays) if len(arrays) > 1 else arrays[0]
    s = np.sort(a)
    if s.size:
        s = s[np.concatenate([[True], s[1:] != s[:-1]])]
    return s


def all_distinct(a: np.ndarray) -> bool:
    """True if no value of the integer array repeats (a count over a compact span, else a
    sort; no hash).

    Parameters
    ----------
    a : ndarray
        Integer array of any shape (flattened).

    Returns
    -------
    bool
        True when every value occurs once.
    """
    a = np.asarray(a).ravel()
    lo = _compact_offset(a)
    if lo is not None:
        return not bool(np.any(np.bincount(a - lo) > 1))
    s = np.sort(a)
    return not bool(np.any(s[1:] == s[:-1]))


@dataclass(frozen=True)
class LabelledMatrix:
    """A sparse symmetric matrix over its own DOF labels: ``labels`` (n, 2) of (node id,
    component 1..6), one per row and column, and ``matrix`` the n × n CSR with both triangles
    (what a reader with a DOF table builds directly, without expanding the labels per entry).
    """

    labels: np.ndarray
    matrix: sp.csr_matrix
    name: str = "matrix"


def labelled_matrix(rows: np.ndarray, cols: np.ndarray, values: np.ndarray, labels: np.ndarray,
                    symmetric: bool, name: str) -> LabelledMatrix:
    """The `LabelledMatrix` of 0-based (row, col, value) entries over ``labels``: duplicates
    summed (as a coordinate file means them), zeros dropped, and a symmetric file's stored
    triangle mirrored (``symmetric``; the entries must all be on one side, as the readers
    check).

    Parameters
    ----------
    rows, cols : ndarray
        0-based row and column positions (into ``labels``) of the entries.
    values : ndarray
        The entries' values.
    labels : ndarray
        (n, 2) (node id, component 1..6) of each row and column.
    symmetric : bool
        The entries are one stored triangle of a symmetric matrix (mirrored here).
    name : str
        The matrix's name, for messages.

    Returns
    -------
    LabelledMatrix
        The n × n CSR matrix (both triangles) over ``labels``.
    """
    n = labels.shape[0]
    vals = np.asarray(values, dtype=float)
    A = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))  # duplicates summed
    if symmetric:  # one triangle (either) stored; the sparse sums drop explicit zeros
        A = mirrored(A)
    else:
        A.eliminate_zeros()
    return LabelledMatrix(labels=np.asarray(labels, dtype=np.int64), matrix=A, name=name)


def mirrored(T: sp.csr_matrix) -> sp.csr_matrix:
    """The symmetric matrix of one stored triangle ``T`` (either; duplicates summed): T +
    (T − D)ᵀ, D its diagonal. Every entry is exact — nothing is added to a nonzero — and
    the result is symmetric entry for entry. One compiled pass when the kernels are on
    (`records.mirror_triangle`: only the result is allocated), else sparse sums of sorted
    rows (about a third of the time of one COO → CSR conversion of the mirrored entries,
    which sorts every row); entry for entry the same matrix.

    Parameters
    ----------
    T : scipy.sparse.csr_matrix
        Square matrix holding one triangle (upper or lower, with the diagonal).

    Returns
    -------
    scipy.sparse.csr_matrix
        The full symmetric matrix, marked as mirrored for `build_model`.
    """
    A = records.mirror_triangle(T)  # (one compiled pass when the kernels are on)
    if A is None:
        off = T - sp.diags(T.diagonal(), format="csr")
        A = (T + off.T).tocsr()
    A._flexrocket_mirrored = True  # (for `build_model`: see `symmetric_by_construction`)
    return A


def _aligned(mats: Sequence[LabelledMatrix]) -> tuple[np.ndarray, list[sp.csr_matrix]]:
    """(sorted label keys of all, each matrix over them): a matrix whose labels are already
    those keys in order is passed through; the others are permuted (and padded)."""
    keys = [_label_key(m.labels) for m in mats]
    if all(np.array_equal(k, keys[0]) for k in keys[1:]) and bool(np.all(np.diff(keys[0]) > 0)):
        return keys[0], [m.matrix for m in mats]
    union = unique_ints(np.concatenate(keys))
    out = []
    for m, k in zip(mats, keys, strict=True):
        if np.array_equal(k, union):
            out.append(m.matrix)
            continue
        pos = np.searchsorted(union, k)
        coo = m.matrix.tocoo()
        out.append(sp.csr_matrix((coo.data, (pos[coo.row], pos[coo.col])),
                                 shape=(union.size, union.size)))
    return union, out


def _scaled(A: sp.csr_matrix, d: np.ndarray, factor: float) -> sp.csr_matrix:
    """factor · diag(d) A diag(d) (CSR, in place on a copy of the data)."""
    A = A.tocsr(copy=True)
    rows = np.repeat(np.arange(A.shape[0]), np.diff(A.indptr))
    A.data *= factor * d[rows] * d[A.indices]
    return A


def _label_key(labels: np.ndarray) -> np.ndarray:
    labels = np.asarray(labels, dtype=np.int64).reshape(-1, 2)
    return labels[:, 0] * 8 + labels[:, 1]


def _positions(keys: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Index of each of ``values`` in the sorted ``keys`` (all present): a look-up table when
    the keys are compact (node ids from a mesher or a numbered deck), else a binary search."""
    if keys.size and 0 <= keys[0] and keys[-1] < 16 * keys.size + 4096:
        lut = np.empty(int(keys[-1]) + 1, dtype=np.int64)
        lut[keys] = np.arange(keys.size)
        return lut[values]
    return np.searchsorted(keys, values)


def triplets_to_matrix(t: MatrixTriplets, keys: np.ndarray, source: str) -> sp.csr_matrix:
    """Sparse matrix over the sorted label keys. With ``symmetric``, the stored entries may be
    one triangle in any label order (mirrored here) or both triangles (taken as they are).

    Parameters
    ----------
    t : MatrixTriplets
        The labelled entries.
    keys : ndarray
        Sorted label keys (node id × 8 + component) of the rows and columns; must hold every
        label of ``t``.
    source : str
        The file name, for messages.

    Returns
    -------
    scipy.sparse.csr_matrix
        (keys.size × keys.size) matrix, duplicates summed.

    Raises
    ------
    ModelError
        When a symmetric matrix has some pairs in both triangles and others in one only.
    """
    pos_r = _positions(keys, _label_key(t.rows))
    pos_c = _positions(keys, _label_key(t.cols))
    n = keys.size
    vals = np.asarray(t.values, dtype=float)
    m = sp.coo_matrix((vals, (pos_r, pos_c)), shape=(n, n)).tocsr()
    if not t.symmetric:
        return m
    if np.all(pos_r >= pos_c) or np.all(pos_r <= pos_c):
        return mirrored(m)  # one triangle in label order (no pattern products)
    off = m - sp.diags(m.diagonal())
    pattern = (off != 0).astype(np.int8)
    both = pattern.multiply(pattern.T).nnz
    if both == 0:  # one triangle per pair: mirror it
        return mirrored(m)
    if both == pattern.nnz:  # every entry has its mirror: both triangles given
        return m
    raise ModelError(
        f"{source}: {t.name} is stored as symmetric but {both // 2} of its "
        f"{(pattern.nnz + both) // 2} off-diagonal pairs appear in both triangles and the "
        "others in one only (a truncated or mixed file?)"
    )


def rotation_to_basic(labels: np.ndarray, frames: Mapping[int, np.ndarray]) -> sp.csr_matrix:
    """T (n_dof × n_dof) with u_basic = T u_local: per node, the 3×3 frame Λ (columns = the
    nodal axes in basic components) on its translation and on its rotation triplet.

    Parameters
    ----------
    labels : ndarray
        (n_dof, 2) (node id, component 1..6) of each DOF.
    frames : Mapping[int, ndarray]
        Node id → 3×3 nodal frame Λ (columns = nodal axes in basic components); nodes not in
        ``labels`` and identity frames are skipped.

    Returns
    -------
    scipy.sparse.csr_matrix
        T (n_dof × n_dof), identity on the DOF of unrotated nodes.

    Raises
    ------
    ModelError
        When a rotated node has only part of its translation or rotation triplet.
    """
    labels = np.asarray(labels, dtype=np.int64)
    n = labels.shape[0]
    by_node: dict[int, dict[int, int]] = {}
    for i, (node, comp) in enumerate(labels.tolist()):
        by_node.setdefault(node, {})[comp] = i
    rotated = np.zeros(n, dtype=bool)
    rows, cols, vals = [], [], []
    for node, lam in frames.items():
        lam = np.asarray(lam, dtype=float)
        if node not in by_node or np.allclose(lam, np.eye(3), rtol=0, atol=1e-15):
            continue
        comps = by_node[node]
        for base in (1, 4):
            trip = [comps.get(base + k) for k in range(3)]
            if all(t is None for t in trip):
                continue
            if any(t is None for t in trip):
                have = [base + k for k in range(3) if trip[k] is not None]
                raise ModelError(
                    f"node {node}: its DOF are in a rotated nodal frame but only components "
                    f"{have} of {base}–{base + 2} are present, so they cannot be rotated to basic"
                )
            idx = np.array(trip)
            rotated[idx] = True
            rr, cc = np.meshgrid(idx, idx, indexing="ij")
            rows.append(rr.ravel())
            cols.append(cc.ravel())
            vals.append(lam.ravel())
    plain = np.nonzero(~rotated)[0]
    rows.append(plain)
    cols.append(plain)
    vals.append(np.ones(plain.size))
    return sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    )


def build_model(
    *,
    M: MatrixTriplets | LabelledMatrix,
    K: MatrixTriplets | LabelledMatrix,
    node_ids: np.ndarray,
    coords: np.ndarray,
    frames: Mapping[int, np.ndarray] | None = None,
    groups: Mapping[str, np.ndarray] | None = None,
    element_kinds: Mapping[str, int] | None = None,
    metadata: Mapping[str, object] | None = None,
    units: str | None = None,
    source: str = "<memory>",
    condense: bool = True,
) -> FEModel:
    """Assemble an `FEModel` from labelled triplets (see the module docstring for the steps).

    ``coords`` are in the file's unit system, basic frame. ``frames`` maps node id → 3×3
    matrix whose columns are that node's displacement axes in basic components.

    Parameters
    ----------
    M, K : MatrixTriplets or LabelledMatrix
        Mass and stiffness matrices in the file's unit system and nodal frames (when both are
        `LabelledMatrix` they are aligned by label directly; DOF with no entry are dropped).
    node_ids : ndarray
        (n_nodes,) integer node ids; every DOF's node must be among them.
    coords : ndarray
        (n_nodes, 3) node coordinates, file length unit, basic frame.
    frames : Mapping[int, ndarray], optional
        Node id → 3×3 nodal frame (columns = nodal axes in basic components); None: all basic.
    groups : Mapping[str, ndarray], optional
        Group name → node ids (kept only for the nodes the model keeps).
    element_kinds : Mapping[str, int], optional
        Element kind → count, where known.
    metadata : Mapping[str, object], optional
        Provenance stored on the model (``source``, ``units``, ``constrained_dofs``,
        ``condensed_dofs`` and ``notes`` are added).
    units : str, optional
        Name of the file's unit system (see `unit_system`); None means SI.
    source : str
        The file name, for messages and ``metadata["source"]``.
    condense : bool
        Condense DOF without positive mass diagonal statically (Guyan).

    Returns
    -------
    fem.model.FEModel
        The model in SI units and the basic frame, without constrained (and condensed) DOF.
    """
    us = unit_system(units)
    if isinstance(M, LabelledMatrix) and isinstance(K, LabelledMatrix):
        labels, (Mm, Km) = _aligned([M, K])
        # A DOF without a single entry in either matrix is not part of the model (as with
        # triplets, whose labels come from the entries).
        used = (np.diff(Mm.indptr) > 0) | (np.diff(Km.indptr) > 0)
        if not used.all():
            keep = np.nonzero(used)[0]
            labels, Mm, Km = labels[keep], Mm[keep][:, keep], Km[keep][:, keep]
    else:
        labels = unique_ints(
            np.concatenate([_label_key(M.rows), _label_key(M.cols), _label_key(K.rows),
                            _label_key(K.cols)])
        )
        Mm = triplets_to_matrix(M, labels, source)
        Km = triplets_to_matrix(K, labels, source)
    dofs = np.column_stack([labels // 8, labels % 8])
    node_ids = np.asarray(node_ids, dtype=np.int64)
    missing = np.setdiff1d(dofs[:, 0], node_ids)
    if missing.size:
        raise ModelError(
            f"{source}: the matrices have DOF on node(s) {missing[:8].tolist()} that have no "
            "coordinates"
        )

    meta = dict(metadata or {})
    meta.setdefault("source", source)
    meta["units"] = f"SI (converted from {us.name})" if us.name not in ("si", "m-kg-s") else "SI"

    # 1. constrained DOF (penalty diagonals).
    m_diag = Mm.diagonal()
    con = (np.abs(Km.diagonal()) >= CONSTRAINED_DIAGONAL) | (np.abs(m_diag) >= CONSTRAINED_DIAGONAL)
    if con.any():
        keep = np.nonzero(~con)[0]
        meta["constrained_dofs"] = dofs[con]
        Mm, Km, dofs, m_diag = Mm[keep][:, keep], Km[keep][:, keep], dofs[keep], m_diag[keep]

    # 2. nodal frames → basic.
    if frames:
        T = rotation_to_basic(dofs, frames)
        Mm = (T @ Mm @ T.T).tocsr()
        Km = (T @ Km @ T.T).tocsr()
        m_diag = Mm.diagonal()

    # 3. units: SI entry = entry × F·L / (s_i s_j), s = L for translations, 1 for rotations.
    energy = us.force * us.length
    if (us.length, energy, us.time) != (1.0, 1.0, 1.0):
        inv = 1.0 / np.where(dofs[:, 1] <= 3, us.length, 1.0)
        Km = _scaled(Km, inv, energy)
        Mm = _scaled(Mm, inv, energy * us.time**2)
    xyz = np.asarray(coords, dtype=float) * us.length

    # 4. massless DOF (positive scaling keeps a diagonal's sign).
    if condense and np.any(~(m_diag > 0)):
        Mm, Km, dofs, dropped = condense_massless(Mm, Km, dofs)
        meta["condensed_dofs"] = dropped
        notes = list(meta.get("notes", []))
        notes.append(f"{dropped.shape[0]} massless DOF condensed statically (Guyan)")
        meta["notes"] = notes

    used = np.isin(node_ids, dofs[:, 0])
    if "constrained_dofs" in meta or "condensed_dofs" in meta:
        used |= np.isin(node_ids, np.asarray(meta.get("constrained_dofs", np.zeros((0, 2))))[:, 0])
    grp = {k: np.intersect1d(np.asarray(v, dtype=np.int64), node_ids[used])
           for k, v in (groups or {}).items()}
    # Matrices that `mirrored` built and nothing changed since are symmetric by
    # construction; the mark is used once, here.
    built = [m for m in (Mm, Km) if m.__dict__.pop("_flexrocket_mirrored", False)]
    with symmetric_by_construction(*built):
        model = FEModel(
            M=Mm, K=Km, node_ids=node_ids[used], coords=xyz[used], dofs=dofs, groups=grp,
            element_kinds=dict(element_kinds or {}), metadata=meta,
        )
    check_units_sane(model, us, source)
    return model


def check_units_sane(model: FEModel, us: UnitSystem, source: str) -> None:
    """Warn when the mean density (mass over the bounding box) says the unit guess is off.

    Parameters
    ----------
    model : fem.model.FEModel
        The built model (SI).
    us : UnitSystem
        The unit system it was read in (for the hint).
    source : str
        The file name, for the warning.
    """
    mp = model.mass_properties()
    extent = np.ptp(model.coords, axis=0)
    extent = extent[extent > 0]
    if extent.size == 0 or not mp.mass > 0:
        return
    # Volume of the box, taking thin directions as 1 % of the largest extent.
    big = float(extent.max())
    vol = float(np.prod(np.maximum(extent, 0.01 * big))) * (big * 0.01) ** (3 - extent.size)
    density = mp.mass / vol
    if density < 1e-3 or density > 1e6:
        hint = (
            " (a model in mm–t–s read as SI? name its units, e.g. units='mm-t-s')"
            if density < 1e-3 and us.name in ("si", "m-kg-s") else ""
        )
        warnings.warn(
            f"{source}: rigid-body mass {mp.mass:.4g} kg over a {big:.4g} m model gives a mean "
            f"density of {density:.3g} kg/m³, unlikely for a structure in {us.name} units{hint}",
            stacklevel=3,
        )


# ----------------------------------------------------------------------------- text files
HEAD_BYTES = 4096


def fail(path: Path | str, line: int | None, msg: str) -> ModelError:
    """The error to raise for bad input: ``msg`` at ``path`` (and ``line``, 1-based).

    Parameters
    ----------
    path : Path or str
        The file.
    line : int or None
        1-based line number; None: the file as a whole.
    msg : str
        What is wrong.

    Returns
    -------
    errors.ModelError
        The error (not raised).
    """
    where = f"{path}, line {line}" if line is not None else f"{path}"
    return ModelError(f"{where}: {msg}")


def read_lines(path: Path) -> list[str]:
    """The file's lines (UTF-8, else Latin-1: ANSYS on Windows writes ANSI text).

    Parameters
    ----------
    path : Path
        The text file.

    Returns
    -------
    list of str
        Its lines without line ends.

    Raises
    ------
    ModelError
        When the file cannot be read or is binary.
    """
    return read_text(path).splitlines()


def read_text(path: Path) -> str:
    """The file's text (UTF-8, else Latin-1: ANSYS on Windows writes ANSI text).

    Parameters
    ----------
    path : Path
        The text file.

    Returns
    -------
    str
        Its text (a UTF-8 byte-order mark removed).

    Raises
    ------
    ModelError
        When the file cannot be read or has a NUL byte in its first `HEAD_BYTES`.
    """
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ModelError(f"{path}: cannot read ({exc.strerror or exc})") from exc
    if b"\x00" in raw[:HEAD_BYTES]:
        raise ModelError(f"{path}: binary data where a text file was expected")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def count_tokens(text: bytes) -> int:
    """The number of white-space separated tokens in ``text`` (vectorized: no token list).

    Parameters
    ----------
    text : bytes
        ASCII-compatible text; bytes ≤ 32 (blank, tab, line ends) separate tokens.

    Returns
    -------
    int
        The token count.
    """
    b = np.frombuffer(text, dtype=np.uint8)
    if not b.size:
        return 0
    word = b > 32
    return int(np.count_nonzero(word[1:] & ~word[:-1])) + int(word[0])


def format_rows(values, item: str, per_line: int) -> str:
    """Lines of ``per_line`` values each (the last one shorter), every value formatted by
    the printf-style ``item`` (``"%25.16E"``, ``"%8d"``): one C-level ``%`` over the whole
    array instead of a Python call per value.

    Parameters
    ----------
    values : array_like
        The values, flattened in order.
    item : str
        Printf-style format of one value.
    per_line : int
        Values per line.

    Returns
    -------
    str
        The lines, each ended by ``\\n`` (empty for no values).
    """
    vals = np.asarray(values).tolist()
    full, rest = divmod(len(vals), per_line)
    fmt = (item * per_line + "\n") * full + (item * rest + "\n" if rest else "")
    return fmt % tuple(vals)


def tokens_per_line(body: bytes) -> np.ndarray:
    """The number of white-space separated tokens on each ``\\n``-ended line of ``body``
    (vectorized over the token starts and line ends, not over every byte).

    Parameters
    ----------
    body : bytes
        ASCII-compatible text; bytes ≤ 32 separate tokens.

    Returns
    -------
    ndarray
        (n_lines,) int64 token count per line (an unterminated last line counts).
    """
    b = np.frombuffer(body, dtype=np.uint8)
    n_lines = int(np.count_nonzero(b == 10)) + int(not body.endswith(b"\n"))
    if not b.size:
        return np.zeros(n_lines, dtype=np.int64)
    word = b > 32
    starts = np.flatnonzero(word[1:] & ~word[:-1]) + 1
    if word[0]:
        starts = np.concatenate([[0], starts])
    ends = np.flatnonzero(b == 10)
    return np.bincount(np.searchsorted(ends, starts), minlength=n_lines)


def split_header(text: str, delim_of=None) -> tuple[str, str | None, str | None]:
    """(body, delimiter, header line or None) of a table's text: its first line that is
    neither blank nor a comment (``#``, ``!``, ``%``) sets the delimiter (tab, semicolon,
    comma or white space; ``delim_of`` overrides the choice) and is a header when its first
    field is not a number; the body is everything after it (or from it).

    Parameters
    ----------
    text : str
        The table's whole text.
    delim_of : callable, optional
        ``line → delimiter or None`` (None: white space); None: comma if the line has one,
        else tab, else semicolon, else white space.

    Returns
    -------
    body : str
        The text after the header line, or from the first data line when there is no header.
    delimiter : str or None
        The delimiter (None: white space).
    header : str or None
        The header line, None when the first line is data (or the text has no data line).
    """
    pos = 0
    while pos < len(text):
        end = text.find("\n", pos)
        end = len(text) if end < 0 else end
        line = text[pos:end]
        s = line.strip()
        if s and s[0] not in "#!%":
            delim = delim_of(line) if delim_of else (
                "," if "," in line else ("\t" if "\t" in line else (";" if ";" in line
                                                                     else None)))
            first = split_fields(line, delim)[0]
            if _is_number(first):
                return text[pos:], delim, None
            return text[end + 1:], delim, line
        pos = end + 1
    return "", None, None


def numeric_table(body: str, ncols: int, delim: str | None) -> np.ndarray | None:
    """The rows of a clean numeric table body — ``ncols`` numbers on every line, separated by
    ``delim`` (None: white space), no blank or comment lines — as an (n, ncols) float array
    by NumPy's C reader (`numpy.loadtxt`, which checks the column count of every row); None
    when the body is anything else, so that the careful line-by-line parser names the fault
    (a Fortran ``D`` exponent, a decimal comma, a missing field, ``nan`` …).

    Parameters
    ----------
    body : str
        The table body (no header).
    ncols : int
        Numbers expected on each line.
    delim : str or None
        Field separator; None: white space.

    Returns
    -------
    ndarray or None
        (n, ncols) float array of finite values, or None.
    """
    body = body.strip("\r\n")
    if not body or body.isspace() or "\n\n" in body or "\n\r\n" in body:
        return None
    if delim == ",":
        fast = _comma_table(body, ncols)
        if fast is not None:
            return fast
    return _loadtxt(io.StringIO(body), ncols, delim)


def records_table(body: str, n_int: int, n_real: int,
                  delim: str | None) -> tuple[np.ndarray, np.ndarray] | None:
    """(ints (n, n_int), reals (n, n_real)) of a clean table body — unsigned integers, then
    reals, on every line, comma- or blank-separated, no blank lines — by the compiled record
    scan (`records`), or None: the scan is not taken or a line is anything else (then
    `numeric_table` and the careful parsers read the body).

    Parameters
    ----------
    body : str
        The table body (no header).
    n_int : int
        Unsigned integer fields at the start of each line.
    n_real : int
        Real fields after them.
    delim : str or None
        ``","``, ``"\\t"`` or None (white space); any other delimiter is not scanned.

    Returns
    -------
    tuple of (ndarray, ndarray) or None
        (n, n_int) int64 and (n, n_real) float arrays, or None.
    """
    if delim not in (",", None, "\t") or not body.isascii():
        return None
    recs = records.scan_records(body.strip("\r\n").encode("ascii"), n_int, n_real,
                                comma=delim == ",")
    if recs is None:
        return None
    if not n_real:
        return recs.ints, np.zeros((recs.n, 0))
    reals = parse_real_lines(recs.reals, recs.n * n_real)
    return None if reals is None else (recs.ints, reals.reshape(recs.n, n_real))


_TABLE_NUMBER_BYTES = DIGITS + b".eE+-"
_COMMA_TO_LINE = bytes.maketrans(b",", b"\n")


def _comma_table(body: str, ncols: int) -> np.ndarray | None:
    """`numeric_table` of a comma-separated body without blanks, by `numbers.read_reals`
    (faster than `numpy.loadtxt` and as exact): every line must hold ncols − 1 commas and
    no empty field, so that its tokens are its fields; None otherwise."""
    if not body.isascii():
        return None
    raw = body.encode("ascii") + b"\n"
    n_rows = raw.count(b"\n")
    if raw.translate(None, _TABLE_NUMBER_BYTES) != (b"," * (ncols - 1) + b"\n") * n_rows:
        return None  # another byte (a blank, a letter), or another count of commas
    if b",," in raw or b",\n" in raw or b"\n," in raw or raw.startswith(b","):
        return None
    vals = read_reals(raw.translate(_COMMA_TO_LINE), n_rows * ncols)
    return None if vals is None else vals.reshape(n_rows, ncols)


def _loadtxt(source, ncols: int, delim: str | None) -> np.ndarray | None:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # an empty input warns: not a table
            arr = np.loadtxt(source, delimiter=delim, dtype=float, ndmin=2, comments=None,
                             encoding="latin-1")
    except (ValueError, UserWarning):
        return None
    if arr.shape[1] != ncols or not np.all(np.isfinite(arr)):
        return None
    return arr


def read_head(path: Path, n: int = HEAD_BYTES) -> bytes:
    """The first ``n`` bytes of a file (empty when it cannot be read).

    Parameters
    ----------
    path : Path
        The file.
    n : int
        Bytes to read at most.

    Returns
    -------
    bytes
        Up to ``n`` bytes; ``b""`` on an `OSError`.
    """
    try:
        with open(path, "rb") as f:
            return f.read(n)
    except OSError:
        return b""


def head_text(path: Path) -> str:
    """The first `HEAD_BYTES` of a file as Latin-1 text (empty when unreadable or binary).

    Parameters
    ----------
    path : Path
        The file.

    Returns
    -------
    str
        The decoded head, or ``""`` when it holds a NUL byte or cannot be read.
    """
    raw = read_head(path)
    if b"\x00" in raw:
        return ""
    return raw.decode("latin-1")


def to_float(token: str) -> float:
    """A float from Fortran-ish text: ``1.5D+03``, ``1.5d3`` and ``1,5`` are all accepted.

    Parameters
    ----------
    token : str
        The number's text (surrounding blanks ignored).

    Returns
    -------
    float
        Its value.

    Raises
    ------
    ValueError
        When the token is no number.
    """
    t = token.strip()
    try:
        return float(t)
    except ValueError:
        return float(t.replace("D", "E").replace("d", "e").replace(",", "."))


def _is_number(token: str) -> bool:
    try:
        to_float(token)
    except ValueError:
        return False
    return True


# ----------------------------------------------------------------------------- DOF components
#: Component names accepted in DOF tables and mapping files → 1..6.
COMPONENT_CODES: dict[str, int] = {
    "ux": 1, "uy": 2, "uz": 3, "rx": 4, "ry": 5, "rz": 6,
    "rotx": 4, "roty": 5, "rotz": 6, "tx": 1, "ty": 2, "tz": 3,
}


def component_code(token: str) -> int:
    """1..6 from ``3``, ``uz``, ``UZ``, ``ROTZ`` …; ValueError or KeyError otherwise.

    Parameters
    ----------
    token : str
        A component number 1..6 or a name of `COMPONENT_CODES` (any case).

    Returns
    -------
    int
        The component 1..6 (1–3 translations, 4–6 rotations).

    Raises
    ------
    ValueError
        For a number outside 1..6.
    KeyError
        For an unknown name.
    """
    t = token.strip()
    if t.lstrip("+").isdigit():
        c = int(t)
        if 1 <= c <= 6:
            return c
        raise ValueError(t)
    return COMPONENT_CODES[t.lower()]


# ----------------------------------------------------------------------------- node tables
#: Length units that may appear in a node-table header, in metres.
LENGTH_UNITS: dict[str, float] = {
    "m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "µm": 1e-6, "in": 0.0254, "ft": 0.3048,
}


def split_fields(line: str, delim: str | None) -> list[str]:
    """The fields of a line: split at ``delim`` and stripped, or at white space for None.

    Parameters
    ----------
    line : str
        One line (a trailing line end is dropped).
    delim : str or None
        Field separator; None: white space.

    Returns
    -------
    list of str
        The fields.
    """
    if delim is None:
        return line.split()
    return [f.strip() for f in line.rstrip("\r\n").split(delim)]


def _pick_delimiter(sample: str) -> tuple[str | None, bool]:
    """(delimiter, decimal commas allowed) from a header or data line: tab, semicolon, comma
    (never with decimal commas) or white space (decimal commas allowed, ``1 0,15 0,2 0,3``)."""
    if "\t" in sample:
        return "\t", True
    if ";" in sample:
        return ";", True
    if "," in sample:
        spaced = sample.split()
        if len(spaced) > 1 and all(_is_number(t) for t in spaced):
            return None, True  # "1 0,15 0,2": decimal commas between spaces
        return ",", False
    return None, True


@dataclass(frozen=True)
class NodeTable:
    """Node ids and coordinates (file units, basic frame) from a node table."""

    path: Path
    node_ids: np.ndarray
    coords: np.ndarray
    length_unit: str | None  # as written in the header, e.g. "m", "mm"


_UNIT_RE = re.compile(r"[\(\[]\s*(mm|cm|um|µm|m|in|ft)\s*[\)\]]", re.IGNORECASE)


def read_node_table(path: str | Path) -> NodeTable:
    """Read a node table: ``node,x,y,z`` CSV, or tab/semicolon/space separated text with an
    optional header (any language) and decimal commas, as ANSYS' node list export writes it.

    The first column is the node id, the next three x, y, z; further columns are ignored.

    Parameters
    ----------
    path : str or Path
        The node table file.

    Returns
    -------
    NodeTable
        Node ids, (n, 3) coordinates in the file's units and the length unit named in the
        header (None if none).

    Raises
    ------
    ModelError
        For no rows, a bad row or a repeated node id.
    """
    path = Path(path)
    fast = _node_table_fast(path)
    if fast is not None:
        return fast
    lines = read_lines(path)
    rows: list[tuple[int, list[str]]] = []
    header: list[str] | None = None
    delim: str | None = None
    dec_comma = False
    for k, raw in enumerate(lines, start=1):
        s = raw.strip()
        if not s or s[0] in "#!%":
            continue
        if not rows and header is None:
            delim, dec_comma = _pick_delimiter(raw)
            fields = split_fields(raw, delim)
            if not _is_number(fields[0]):
                header = fields
                continue
        fields = split_fields(raw, delim)
        rows.append((k, fields))
    if not rows:
        raise fail(path, None, "no node rows (expected node, x, y, z)")
    names = ("node id", "x", "y", "z")
    ids = np.empty(len(rows), dtype=np.int64)
    xyz = np.empty((len(rows), 3))
    for r, (k, fields) in enumerate(rows):
        if len(fields) < 4:
            raise fail(path, k, f"expected 4 fields (node, x, y, z), got {len(fields)}")
        try:
            ids[r] = int(fields[0])
        except ValueError:
            raise fail(path, k, f"node id {fields[0]!r} is not an integer") from None
        for c in range(3):
            t = fields[1 + c]
            try:
                xyz[r, c] = to_float(t) if dec_comma else float(t)
            except ValueError:
                raise fail(path, k, f"{names[1 + c]} {t!r} is not a number") from None
    uniq, first, counts = np.unique(ids, return_index=True, return_counts=True)
    if np.any(counts > 1):
        dup = int(uniq[counts > 1][0])
        again = [k for (k, f) in rows if int(f[0]) == dup][1]
        raise fail(path, again, f"node {dup} is listed twice")
    return NodeTable(path=path, node_ids=ids, coords=xyz, length_unit=_header_unit(header))


def _header_unit(header: Sequence[str] | None) -> str | None:
    if header is not None:
        for h in header[1:4]:
            m = _UNIT_RE.search(h)
            if m:
                return m.group(1).lower()
    return None


def _node_table_fast(path: Path) -> NodeTable | None:
    """`read_node_table` by NumPy's C parser for a clean table of exactly four columns with
    unique integer ids; None for anything else (the careful parser reads it)."""
    body, delim, header = split_header(read_text(path),
                                       lambda ln: _pick_delimiter(ln)[0])
    if delim is None and header is None and "," in body.split("\n", 1)[0]:
        return None  # "1 0,15 0,2 0,3": decimal commas
    scanned = records_table(body, 1, 3, delim)
    if scanned is not None:
        ids, coords = scanned[0][:, 0], scanned[1]
    else:
        arr = numeric_table(body, 4, delim)
        if arr is None or not np.all(arr[:, 0] == np.round(arr[:, 0])):
            return None
        ids, coords = arr[:, 0].astype(np.int64), arr[:, 1:4].copy()
    if not all_distinct(ids):
        return None
    return NodeTable(path=path, node_ids=ids, coords=coords,
                     length_unit=_header_unit(None if header is None
                                              else split_fields(header, delim)))


def check_length_unit(path: Path, unit: str | None, units: str | None) -> None:
    """A length unit named in a file must agree with the unit system the model is read in.

    Parameters
    ----------
    path : Path
        The file, for the message.
    unit : str or None
        Length unit named in the file, a key of `LENGTH_UNITS`; None: nothing to check.
    units : str or None
        The unit system the model is read in (None: SI).

    Raises
    ------
    ModelError
        When the two length units differ.
    """
    if unit is None:
        return
    us = unit_system(units)
    if not np.isclose(LENGTH_UNITS[unit], us.length, rtol=1e-9):
        raise ModelError(
            f"{path}: coordinates are in {unit} (header) but the model is read in "
            f"{us.name} (length unit {us.length:g} m); pass units= to match the files"
        )


# ----------------------------------------------------------------------------- matrices
def full_triplets(rows: np.ndarray, cols: np.ndarray, values: np.ndarray, labels: np.ndarray,
                  symmetric: bool, name: str) -> MatrixTriplets:
    """Labelled triplets with both triangles written out.

    A triangle in file order is not a triangle in label order once rows are relabelled, so a
    symmetric file's stored triangle is mirrored here (off-diagonal entries twice) and handed
    on as a general matrix; the model's symmetry check then sees exactly what the file says.
    Zero entries are dropped.

    Parameters
    ----------
    rows, cols : ndarray
        0-based row and column positions (into ``labels``) of the entries.
    values : ndarray
        The entries' values.
    labels : ndarray
        (n, 2) (node id, component 1..6) of each position.
    symmetric : bool
        The entries are one stored triangle (mirrored here).
    name : str
        The matrix's name.

    Returns
    -------
    MatrixTriplets
        Labelled triplets with ``symmetric=False``.
    """
    rows, cols = np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64)
    vals = np.asarray(values, dtype=float)
    keep = vals != 0.0
    rows, cols, vals = rows[keep], cols[keep], vals[keep]
    if symmetric:
        off = rows != cols
        rows, cols = np.concatenate([rows, cols[off]]), np.concatenate([cols, rows[off]])
        vals = np.concatenate([vals, vals[off]])
    return MatrixTriplets(rows=labels[rows], cols=labels[cols], values=vals, symmetric=False,
                          name=name)


_K_TOKENS = {"k", "kaa", "kgg", "kff", "kmat", "kk", "stiff", "stiffness"}
_M_TOKENS = {"m", "maa", "mgg", "mff", "mmat", "mm", "mass"}


def name_tokens(path: Path) -> list[str]:
    """Lower-case words of a file name: ``rotorAnsysStiffnessMatrix`` → rotor, ansys, …

    Parameters
    ----------
    path : Path
        The file; only the name before its first dot counts.

    Returns
    -------
    list of str
        Camel-case and digit words, then the words between non-alphanumeric separators.
    """
    stem = path.name.split(".")[0]
    words = re.findall(r"[A-Z]+(?![a-z])|[A-Z]?[a-z]+|\d+", stem)
    return [w.lower() for w in words] + [w.lower() for w in re.split(r"[^A-Za-z0-9]+", stem)
                                         if w]


def matrix_role(path: Path, text_hints: Sequence[str] = ()) -> str | None:
    """``"K"``, ``"M"`` or None from a file's name (stif/STIF/K…, mass/MASS/M…), then from
    hints such as header comments or a title.

    Parameters
    ----------
    path : Path
        The matrix file.
    text_hints : sequence of str
        Further text (header comments, a title) looked at when the name tells nothing.

    Returns
    -------
    str or None
        ``"K"`` or ``"M"``; None when undecided (neither or both).
    """
    def role_of(words) -> str | None:
        k = any(w.startswith("stif") or w in _K_TOKENS for w in words)
        m = any(w.startswith("mass") or w in _M_TOKENS for w in words)
        return "K" if k and not m else ("M" if m and not k else None)

    role = role_of(name_tokens(path))
    if role is None:  # in free text only whole words count: stiffness/STIFF, mass/MASS
        words = [w.lower() for h in text_hints for w in re.findall(r"[A-Za-z]{4,}", h)]
        role = role_of(words)
    return role


__all__ = ["COMPONENT_CODES", "CONSTRAINED_DIAGONAL", "HEAD_BYTES", "LENGTH_UNITS",
           "LabelledMatrix", "MatrixTriplets", "NodeTable", "UNIT_SYSTEMS", "UnitSystem",
           "all_distinct", "build_model", "check_length_unit", "check_units_sane", "component_code",
           "count_tokens", "fail", "format_rows", "full_triplets", "head_text", "labelled_matrix",
           "matrix_role", "mirrored", "name_tokens", "numeric_table", "read_head", "read_lines",
           "read_node_table", "read_text", "records_table", "rotation_to_basic", "split_fields",
           "split_header", "to_float", "tokens_per_line", "triplets_to_matrix", "unique_ints",
           "unit_system"]
