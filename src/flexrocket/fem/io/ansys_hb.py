"""ANSYS HBMAT output: Harwell-Boeing matrices and their ``.mapping`` files, read and
written (`fem.io.ansys` for the format)."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from ...atomic import write_text_atomic
from ...errors import ModelError
from ..model import FEModel
from .ansys_cdb import load_nodes
from .ansys_format import DOF_NAMES, FortranField, parse_fortran_format, read_fixed
from .columns import line_ends
from .common import (
    COMPONENT_CODES,
    HEAD_BYTES,
    LabelledMatrix,
    all_distinct,
    build_model,
    fail,
    format_rows,
    labelled_matrix,
    numeric_table,
    read_lines,
    read_text,
    records_table,
)
from .numbers import read_reals, read_unsigned


# ============================================================================ HBMAT
@dataclass(frozen=True)
class HBMatrix:
    """A Harwell-Boeing matrix: 0-based ``rows``/``cols``/``values`` (one triangle for
    symmetric types), its type (``RSA``, ``RUA``), title and key."""

    path: Path
    shape: tuple[int, int]
    rows: np.ndarray
    cols: np.ndarray
    values: np.ndarray
    mxtype: str
    title: str
    key: str

    @property
    def symmetric(self) -> bool:
        return self.mxtype[1] == "S"


def _hb_ints(path: Path, line: str, k: int, names: Sequence[str], need: int) -> list[int]:
    toks = line.split()
    if len(toks) < need:
        raise fail(path, k, f"expected {', '.join(names[:need])} here, got {line.strip()!r}")
    out = []
    for name, t in zip(names, toks, strict=False):
        try:
            out.append(int(t))
        except ValueError:
            raise fail(path, k, f"{name} {t!r} is not an integer") from None
    return out + [0] * (len(names) - len(out))


def _hb_formats(path: Path, line: str, k: int) -> list[str]:
    fmts = [line[0:16].strip(), line[16:32].strip(), line[32:52].strip(), line[52:72].strip()]
    if not all(f.startswith("(") and f.endswith(")") for f in fmts[:3]):
        fmts, depth, cur = [], 0, ""
        for ch in line:  # free-form: the parenthesised groups in order
            if ch == "(":
                depth += 1
            if depth:
                cur += ch
            if ch == ")":
                depth -= 1
                if depth == 0:
                    fmts.append(cur)
                    cur = ""
        if len(fmts) < 3:
            raise fail(path, k, "expected the pointer, index and value formats, e.g. "
                        f"'(16I5) (16I5) (3D25.15)', got {line.strip()!r}")
    return fmts


@dataclass(frozen=True)
class _HBHeader:
    """What the four or five header lines of a Harwell-Boeing file say."""

    title: str
    key: str
    cards: tuple[int, int, int, int]  # PTRCRD, INDCRD, VALCRD, RHSCRD
    mxtype: str
    n: int  # NROW = NCOL
    nnz: int
    fields: tuple[list[FortranField], list[FortranField], list[FortranField]]
    start: int  # 0-based index of the first data line


def _hb_header(path: Path, lines: Sequence[str]) -> _HBHeader:
    if len(lines) < 4:
        raise fail(path, len(lines), "a Harwell-Boeing file has at least 4 header lines")
    title, key = lines[0][:72].strip(), lines[0][72:80].strip()
    totcrd, ptrcrd, indcrd, valcrd, rhscrd = _hb_ints(
        path, lines[1], 2, ("TOTCRD", "PTRCRD", "INDCRD", "VALCRD", "RHSCRD"), 4)
    mxtype = lines[2][:3].upper()
    if not re.fullmatch(r"[RCP][SUHZR][AE]", mxtype):
        raise fail(path, 3, f"MXTYPE {lines[2][:3]!r} is not a Harwell-Boeing matrix type")
    if mxtype[0] != "R" or mxtype[2] != "A" or mxtype[1] not in "SU":
        raise fail(path, 3, f"MXTYPE {mxtype}: only real assembled matrices (RSA, RUA) are "
                    "read")
    nrow, ncol, nnz, _ = _hb_ints(path, lines[2][3:], 3, ("NROW", "NCOL", "NNZERO", "NELTVL"),
                                  3)
    if nrow != ncol:
        raise fail(path, 3, f"NROW {nrow} ≠ NCOL {ncol}: a mass or stiffness matrix is square")
    fmts = _hb_formats(path, lines[3], 4)
    for name, n in (("PTRCRD", ptrcrd), ("INDCRD", indcrd), ("VALCRD", valcrd),
                    ("RHSCRD", rhscrd)):
        if n < 0:
            raise fail(path, 2, f"{name} {n} is negative")
    if totcrd != ptrcrd + indcrd + valcrd + rhscrd:
        raise fail(path, 2, f"TOTCRD {totcrd} ≠ PTRCRD + INDCRD + VALCRD + RHSCRD = "
                    f"{ptrcrd + indcrd + valcrd + rhscrd}")
    parsed = []
    for name, f in zip(("pointer", "row index", "value"), fmts[:3], strict=True):
        try:
            parsed.append(parse_fortran_format(f))
        except ValueError as exc:
            raise fail(path, 4, f"{name} format {f!r}: {exc}") from None
    return _HBHeader(title=title, key=key, cards=(ptrcrd, indcrd, valcrd, rhscrd),
                     mxtype=mxtype, n=nrow, nnz=nnz, fields=tuple(parsed),
                     start=5 if rhscrd > 0 else 4)


def read_hbmat_matrix(path: str | Path) -> HBMatrix:
    """Read one Harwell-Boeing matrix file as ANSYS HBMAT writes it (``D`` exponents, any
    fixed-width Fortran formats). Assembled real matrices only (``RSA``, ``RUA``).

    Parameters
    ----------
    path : str or Path
        The Harwell-Boeing file.

    Returns
    -------
    HBMatrix
        0-based entries (a symmetric matrix's one triangle as the lower, rows ≥ columns),
        its type, title and key; units as in the file.

    Raises
    ------
    ModelError
        For a bad header, a truncated file, bad pointers or indices, or a value that is not
        a finite number.
    """
    path = Path(path)
    fast = _hbmat_fast(path)
    if fast is not None:
        return fast
    lines = read_lines(path)
    h = _hb_header(path, lines)
    if len(lines) < h.start + sum(h.cards):
        raise fail(path, len(lines), f"the header declares {sum(h.cards)} data lines after "
                    f"line {h.start}, the file has {len(lines) - h.start} (truncated?)")
    ptrcrd, indcrd, valcrd, _ = h.cards
    f_ptr, f_idx, f_val = h.fields
    ptr = read_fixed(path, lines, h.start, ptrcrd, f_ptr, h.n + 1, "column pointer", True)
    idx = read_fixed(path, lines, h.start + ptrcrd, indcrd, f_idx, h.nnz, "row index", True)
    val = read_fixed(path, lines, h.start + ptrcrd + indcrd, valcrd, f_val, h.nnz, "value",
                      False)
    return _hb_matrix(path, h, ptr, idx, val)


_PLAIN_HEADER = re.compile(rb"[^\x20-\x7e\t\r\n]")  # what could split a line as str does


def _hbmat_fast(path: Path) -> HBMatrix | None:
    """`read_hbmat_matrix` for a plainly clean file, on its bytes: the data blocks found by
    their line counts (`_line_blocks`), the pointers and indices by NumPy's integer parser,
    the values by fast_matrix_market (`numbers.read_reals`, D exponents made E). Fields
    must be blank-separated, with no X, A or P-scaled descriptors. None for anything else,
    or any fault: the careful reader then names the line."""
    try:
        raw = path.read_bytes()
    except OSError:
        return None
    raw = raw[3:] if raw.startswith(b"\xef\xbb\xbf") else raw
    head = raw[:HEAD_BYTES].split(b"\n", 5)
    if len(head) < 6 or _PLAIN_HEADER.search(b"".join(head[:5])):
        return None  # (five whole lines, or the careful reader says what is wrong)
    head = head[:5]
    try:
        h = _hb_header(path, [ln.decode("ascii").rstrip("\r") for ln in head])
    except ModelError:
        return None
    kinds = [{f.kind for f in fs} | {f.scale for f in fs} for fs in h.fields]
    if kinds[0] != {"i", 0} or kinds[1] != {"i", 0} or kinds[2] != {"r", 0}:
        return None
    if b"\r" in raw and raw.count(b"\r") != raw.count(b"\r\n"):
        return None  # a lone CR is a line break to the careful reader's str.splitlines
    begin = sum(len(ln) + 1 for ln in head[:h.start])
    bounds = _line_blocks(raw, begin, h.cards[:3])
    if bounds is None:
        return None
    blocks = [raw[a:b] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
    ptr = read_unsigned(blocks[0], h.n + 1)
    idx = read_unsigned(blocks[1], h.nnz) if ptr is not None else None
    val = read_reals(blocks[2], h.nnz, fortran_d=True) if idx is not None else None
    if val is None:
        return None
    try:
        return _hb_matrix(path, h, ptr, idx, val)
    except ModelError:
        return None


def _line_blocks(raw: bytes, begin: int, counts: Sequence[int]) -> list[int] | None:
    """Byte offsets [begin, end₁, end₂, …] of consecutive blocks of ``counts`` lines from
    ``begin`` (a line start), or None when the text has fewer lines. Each block's end is
    first guessed from its first line's length (fixed-width records make every full line
    alike) and kept when it holds the block's count of line ends; else all line ends are
    found once."""
    text = raw if raw.endswith(b"\n") else raw + b"\n"
    bounds = [begin]
    for n in counts:
        a = bounds[-1]
        if n == 0:
            bounds.append(a)
            continue
        stride = text.find(b"\n", a) + 1 - a
        if stride <= 0:
            return None
        end = text.find(b"\n", a + (n - 1) * stride) + 1
        if end <= 0 or text.count(b"\n", a, end) != n:
            break
        bounds.append(end)
    else:
        return bounds
    ends = line_ends(text) + 1
    first = int(np.searchsorted(ends, begin, side="right"))  # lines before `begin`
    at = first + np.cumsum(counts) - 1
    if at[-1] >= ends.size:
        return None
    return [begin, *ends[at].tolist()]


def _hb_matrix(path: Path, h: _HBHeader, ptr: np.ndarray, idx: np.ndarray,
               val: np.ndarray) -> HBMatrix:
    """The matrix of a file's pointers, indices and values, after their checks."""
    ptrcrd, indcrd, _, _ = h.cards
    nnz, nrow = h.nnz, h.n
    if ptr[0] != 1 or ptr[-1] != nnz + 1 or np.any(np.diff(ptr) < 0):
        raise fail(path, h.start + 1, f"column pointers must rise from 1 to NNZERO+1 = "
                    f"{nnz + 1}, they run from {ptr[0]} to {ptr[-1]}")
    bad = np.nonzero((idx < 1) | (idx > nrow))[0]
    if bad.size:
        raise fail(path, h.start + ptrcrd + 1, f"row index {int(bad[0]) + 1} is "
                    f"{idx[bad[0]]}, outside 1..{nrow}")
    if not np.all(np.isfinite(val)):
        raise fail(path, h.start + ptrcrd + indcrd + 1, "a value is not finite")
    cols = np.repeat(np.arange(h.n), np.diff(ptr))
    rows = idx - 1
    if h.mxtype[1] == "S":
        if np.any(rows < cols) and np.any(rows > cols):
            raise fail(path, h.start + ptrcrd + 1, "a symmetric (RSA) matrix stores one "
                        "triangle, this one has entries above and below the diagonal")
        rows, cols = np.maximum(rows, cols), np.minimum(rows, cols)
    return HBMatrix(path=path, shape=(h.n, h.n), rows=rows, cols=cols, values=val,
                    mxtype=h.mxtype, title=h.title, key=h.key)


def read_hbmat_mapping(path: str | Path) -> np.ndarray:
    """Read an HBMAT ``.mapping`` file (``Matrix Eqn  Node  DOF`` lines) into an (n, 2) array
    of (node id, component 1..6), indexed by equation number − 1.

    Parameters
    ----------
    path : str or Path
        The ``.mapping`` file.

    Returns
    -------
    ndarray
        (n, 2) int64 (node id, component 1..6); row i is equation i + 1.

    Raises
    ------
    ModelError
        For a bad line, equations that are not 1..n once each, or a DOF mapped twice.
    """
    path = Path(path)
    fast = _hbmat_mapping_fast(path)
    if fast is not None:
        return fast
    eqs: list[int] = []
    labels: list[tuple[int, int]] = []
    lines = read_lines(path)
    for k, raw in enumerate(lines, start=1):
        toks = raw.split()
        if not toks or not toks[0].lstrip("+-").isdigit():
            continue  # header or blank
        if len(toks) < 3:
            raise fail(path, k, f"expected 'equation node DOF', got {raw.strip()!r}")
        try:
            eq = int(toks[0])
        except ValueError:
            raise fail(path, k, f"equation {toks[0]!r} is not an integer") from None
        try:
            node = int(toks[1])
        except ValueError:
            raise fail(path, k, f"node {toks[1]!r} is not an integer") from None
        name = toks[2].upper()
        if name.lower() not in COMPONENT_CODES:
            raise fail(path, k, f"DOF {toks[2]!r} is not a structural DOF ({' '.join(DOF_NAMES)})")
        eqs.append(eq)
        labels.append((node, COMPONENT_CODES[name.lower()]))
    if not eqs:
        raise fail(path, None, "no 'equation node DOF' lines")
    n = len(eqs)
    outside = [q for q in eqs if not 1 <= q <= n]
    if outside:
        raise fail(path, None, f"equations must be 1..{n} once each; got {outside[0]}")
    e = np.asarray(eqs, dtype=np.int64)
    if not np.array_equal(np.sort(e), np.arange(1, n + 1)):
        missing = np.setdiff1d(np.arange(1, n + 1), e)
        raise fail(path, None, f"equations must be 1..{n} once each; missing "
                    f"{missing[:5].tolist()} or repeated")
    out = np.empty((e.size, 2), dtype=np.int64)
    out[e - 1] = np.asarray(labels)
    uk, counts = np.unique(out[:, 0] * 8 + out[:, 1], return_counts=True)
    if np.any(counts > 1):
        k = int(uk[counts > 1][0])
        raise fail(path, None, f"DOF {DOF_NAMES[k % 8 - 1]} of node {k // 8} is mapped twice")
    return out


def _hbmat_mapping_fast(path: Path) -> np.ndarray | None:
    """`read_hbmat_mapping` by NumPy's C parser for a clean file (a header line, then
    ``equation node DOF`` lines in equation order with ANSYS' DOF names); None otherwise."""
    text = read_text(path)
    first, _, body = text.partition("\n")
    if not first.strip() or first.split()[0].lstrip("+-").isdigit():
        return None
    for name, code in (("ROTX", "4"), ("ROTY", "5"), ("ROTZ", "6"), ("UX", "1"), ("UY", "2"),
                       ("UZ", "3")):
        body = body.replace(name, code)  # any other word stays, and the C reader refuses it
    scanned = records_table(body, 3, 0, None)
    if scanned is not None:
        out = scanned[0]
    else:
        arr = numeric_table(body, 3, None)
        if arr is None or not np.all(arr == np.round(arr)):
            return None
        out = arr.astype(np.int64)
    if not np.array_equal(out[:, 0], np.arange(1, out.shape[0] + 1)) or \
            not all_distinct(out[:, 1] * 8 + out[:, 2]):
        return None
    return out[:, 1:].copy()


def _hb_triplets(hb: HBMatrix, labels: np.ndarray, name: str, mapping: Path) -> LabelledMatrix:
    if labels.shape[0] != hb.shape[0]:
        raise ModelError(f"{hb.path}: {name} has {hb.shape[0]} equations but {mapping} maps "
                         f"{labels.shape[0]}")
    return labelled_matrix(hb.rows, hb.cols, hb.values, labels, hb.symmetric, name)


def read_hbmat(
    *,
    stiffness: str | Path,
    mass: str | Path,
    mapping: str | Path,
    nodes,
    mass_mapping: str | Path | None = None,
    units: str | None = None,
) -> FEModel:
    """Build a model from HBMAT K and M, the ``.mapping`` file(s) and nodes.

    ``nodes``: a ``.cdb`` (nodal rotations and groups applied), a node table, or
    ``(node_ids, coords)``. ``mass_mapping`` when M has its own mapping file (default: the
    same as K's). ``units`` names the files' unit system. Result: SI, basic frame.

    Parameters
    ----------
    stiffness, mass : str or Path
        The HBMAT K and M files.
    mapping : str or Path
        The ``.mapping`` file of K (and of M unless ``mass_mapping``).
    nodes : str, Path or tuple
        A ``.cdb``, a node table, or ``(node_ids, coords)`` (see `ansys_cdb.load_nodes`).
    mass_mapping : str or Path, optional
        M's own ``.mapping`` file; None: K's.
    units : str, optional
        Unit system name; None: the ``.cdb``'s ``/UNITS`` if flexrocket knows it, else SI.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame.
    """
    k_hb, m_hb = read_hbmat_matrix(stiffness), read_hbmat_matrix(mass)
    k_map = read_hbmat_mapping(mapping)
    m_map_path = Path(mass_mapping) if mass_mapping is not None else Path(mapping)
    m_map = read_hbmat_mapping(m_map_path) if mass_mapping is not None else k_map
    nd = load_nodes(nodes, units)
    meta = dict(nd.metadata)
    meta.update({"format": "ansys-hbmat", "files": [str(stiffness), str(mass), str(mapping)]})
    return build_model(
        K=_hb_triplets(k_hb, k_map, "K", Path(mapping)),
        M=_hb_triplets(m_hb, m_map, "M", m_map_path),
        node_ids=nd.node_ids, coords=nd.coords, frames=nd.frames or None, groups=nd.groups,
        element_kinds=nd.element_kinds, units=units if units is not None else nd.units,
        source=str(stiffness), metadata=meta,
    )


def _fmt_d(values: np.ndarray) -> list[str]:
    return [f"{v:25.16E}".replace("E", "D") for v in values.tolist()]


def write_hbmat_matrix(path: str | Path, A: sp.spmatrix, title: str, key: str) -> Path:
    """Write a symmetric matrix as Harwell-Boeing ``RSA`` (lower triangle by columns,
    ``D`` exponents, 17 significant digits), atomically.

    Parameters
    ----------
    path : str or Path
        The output file.
    A : scipy.sparse matrix
        Square symmetric matrix; only its lower triangle is written.
    title : str
        Title (first 72 characters kept).
    key : str
        Key (first 8 characters kept).

    Returns
    -------
    Path
        The file written.
    """
    path = Path(path)
    low = sp.tril(sp.csc_matrix(A)).tocsc()
    low.sort_indices()
    n, nnz = A.shape[0], low.nnz
    ptr = low.indptr + 1
    idx = low.indices + 1
    w_int = max(len(str(nnz + 1)), len(str(n))) + 1
    per_int = max(1, 80 // w_int)
    per_val = 3

    def cards(n_items: int, per: int) -> int:
        return -(-n_items // per)

    ptr_text = format_rows(ptr, f"%{w_int}d", per_int)
    ind_text = format_rows(idx, f"%{w_int}d", per_int)
    val_text = format_rows(low.data, "%25.16E", per_val).replace("E", "D")
    n_ptr, n_ind, n_val = cards(ptr.size, per_int), cards(idx.size, per_int), \
        cards(low.nnz, per_val)
    tot = n_ptr + n_ind + n_val
    head = [
        f"{title[:72]:<72}{key[:8]:<8}",
        f"{tot:14d}{n_ptr:14d}{n_ind:14d}{n_val:14d}{0:14d}",
        f"{'RSA':<3}{'':11}{n:14d}{n:14d}{nnz:14d}{0:14d}",
        f"{f'({per_int}I{w_int})':<16}{f'({per_int}I{w_int})':<16}{f'({per_val}D25.16)':<20}"
        f"{'':<20}",
    ]
    write_text_atomic(path, "\n".join(head) + "\n" + ptr_text + ind_text + val_text)
    return path


def write_hbmat_mapping(path: str | Path, dofs: np.ndarray) -> Path:
    """Write an HBMAT ``.mapping`` file for the DOF table (equation i+1 ↔ ``dofs[i]``).

    Parameters
    ----------
    path : str or Path
        The output file.
    dofs : ndarray
        (n, 2) (node id, component 1..6) of each equation, in order.

    Returns
    -------
    Path
        The file written.
    """
    dofs = np.asarray(dofs, dtype=np.int64).reshape(-1, 2)
    n = dofs.shape[0]
    names = np.asarray(DOF_NAMES)[dofs[:, 1] - 1].tolist()
    flat = [v for row in zip(range(1, n + 1), dofs[:, 0].tolist(), names, strict=True)
            for v in row]
    write_text_atomic(path, " Matrix Eqn   Node   DOF\n" + ("%11d%7d   %s\n" * n) % tuple(flat))
    return Path(path)



__all__ = ["HBMatrix", "read_hbmat", "read_hbmat_mapping", "read_hbmat_matrix",
           "write_hbmat_mapping", "write_hbmat_matrix"]
