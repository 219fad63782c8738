"""Matrix Market M and K with a DOF map and a node table, and ANSYS' ``*EXPORT`` MMF variant.

Two ways of saying which (node, component) each matrix row is:

``matrix-market``
    ``base_K.mtx`` and ``base_M.mtx`` (``coordinate`` or ``array``, ``general`` or
    ``symmetric``, 1-based), a DOF-map CSV ``base_dofs.csv`` (columns ``node,component``, one
    row per matrix row; component 1..6 or ux uy uz rx ry rz / UX UY UZ ROTX ROTY ROTZ), a node
    table ``base_nodes.csv`` (``node,x,y,z``) and, optionally, ``base_groups.csv``
    (``group,node``).
``ansys-mmf``
    what APDL's ``*EXPORT,...,MMF`` writes from a FULL file: K and M as Matrix Market
    (``% Creator: ANSYS Inc``), the ``DofMappingVector`` as an ``array integer`` n×1 Matrix
    Market file (the node number of each block of 3 or 6 rows: UX UY UZ [ROTX ROTY ROTZ]),
    and the node list as exported from the GUI: tab-separated, a header such as
    ``Knotennummer  X-Position (m) ...`` or ``Node Number  X Location (mm) ...``, possibly
    with decimal commas (``0,15``).

Coordinates are in the files' unit system, basic (global) frame; matrices in the same system
(``units=`` names it; the default is SI). A length unit written in a node-table header, e.g.
``(mm)``, must agree with ``units``. :func:`flexrocket.fem.io.common.build_model` aligns M and K
by label, converts units and runs the `FEModel` checks.

Every malformed or truncated file raises :class:`~flexrocket.errors.ModelError` naming the file,
the line and the field.
"""

from __future__ import annotations

import io
import mmap
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from ...atomic import atomic_path, write_text_atomic
from ...errors import ModelError
from ..model import FEModel
from . import records
from .ansys import sniff as ansys_sniff
from .ansys_cdb import load_nodes
from .common import (
    HEAD_BYTES,
    LabelledMatrix,
    all_distinct,
    build_model,
    component_code,
    fail,
    head_text,
    labelled_matrix,
    matrix_role,
    numeric_table,
    read_lines,
    read_text,
    records_table,
    split_fields,
    split_header,
    to_float,
    tokens_per_line,
)
from .numbers import DIGITS, numbers_well_formed

FORMATS: tuple[str, ...] = ("matrix-market", "ansys-mmf")


# ----------------------------------------------------------------------------- Matrix Market
@dataclass(frozen=True)
class MMFile:
    """One Matrix Market file as read.

    ``rows``/``cols`` are 0-based; for ``symmetric`` files only the lower triangle
    (row ≥ col) is returned. ``values`` is float (or int for ``integer`` fields).
    """

    path: Path
    shape: tuple[int, int]
    rows: np.ndarray
    cols: np.ndarray
    values: np.ndarray
    layout: str  # "coordinate" | "array"
    field: str  # "real" | "integer" | "pattern"
    symmetry: str  # "general" | "symmetric"
    comments: tuple[str, ...]

    @property
    def creator_is_ansys(self) -> bool:
        return any("ansys" in c.lower() for c in self.comments)

    def dense_vector(self) -> np.ndarray:
        """An n×1 array file as a 1-D array.

        Returns
        -------
        ndarray
            The values in column-major order, (rows × columns,); entries not stored are 0.
        """
        out = np.zeros(self.shape[0] * self.shape[1], dtype=self.values.dtype)
        out[self.rows + self.cols * self.shape[0]] = self.values
        return out


def _mm_banner(line: str, path: Path) -> tuple[str, str, str]:
    parts = line.split()
    if len(parts) < 5 or parts[0].lower() != "%%matrixmarket":
        raise fail(path, 1, "not a Matrix Market file (first line must be "
                    "'%%MatrixMarket matrix <coordinate|array> <field> <symmetry>')")
    obj, layout, fld, sym = (p.lower() for p in parts[1:5])
    if obj != "matrix":
        raise fail(path, 1, f"Matrix Market object {parts[1]!r} is not 'matrix'")
    if layout not in ("coordinate", "array"):
        raise fail(path, 1, f"Matrix Market format {parts[2]!r} is not coordinate or array")
    if fld == "double":
        fld = "real"
    if fld not in ("real", "integer", "pattern"):
        raise fail(path, 1, f"Matrix Market field {parts[3]!r} is not supported "
                    "(real, double, integer or pattern)")
    if sym not in ("general", "symmetric"):
        raise fail(path, 1, f"Matrix Market symmetry {parts[4]!r} is not supported "
                    "(general or symmetric; a mass or stiffness matrix is never skew or complex)")
    if layout == "array" and fld == "pattern":
        raise fail(path, 1, "a Matrix Market array cannot be of field 'pattern'")
    return layout, fld, sym


def read_mm(path: str | Path) -> MMFile:
    """Read a Matrix Market file: SciPy's fast_matrix_market (C++) for a clean coordinate
    body, and our own parser, which names the line of every fault, for anything else
    (`_fmm_coordinate` says what "clean" is).

    The size line's counts are checked against the entries read: a truncated file is an error,
    never a smaller matrix.

    Parameters
    ----------
    path : str or Path
        The Matrix Market file (``coordinate`` or ``array``; ``real``, ``double``, ``integer``
        or ``pattern``; ``general`` or ``symmetric``).

    Returns
    -------
    MMFile
        0-based entries (a symmetric file's as the lower triangle), values as stored (no unit
        conversion), layout, field, symmetry and the header comments.

    Raises
    ------
    ModelError
        For a bad banner or size line, a bad entry, or a count that differs from the size line.
    """
    path = Path(path)
    fast = _fmm_coordinate(path)
    if fast is not None:
        return fast
    return _read_mm_careful(path)


def _last_entry_parses(raw: bytes, pos: int) -> bool:
    """Whether the body's last line reads as three numbers by Python's own parsers (a file
    cut inside its last exponent, ``1.234e``, would otherwise be read as its mantissa)."""
    tail = raw[max(pos, len(raw) - 512):].rstrip().rsplit(b"\n", 1)[-1].split()
    try:
        int(tail[0]), int(tail[1]), float(tail[2])
    except (ValueError, IndexError):
        return False
    return len(tail) == 3


def _fmm_coordinate(path: Path) -> MMFile | None:
    """A ``coordinate`` ``real``/``integer`` file read by fast_matrix_market, or None when
    the file is not plainly well-formed: its header must pass our checks, its body hold only
    numbers and white space, exactly three tokens per entry on the size line's count of
    lines, finite values and (symmetric) one triangle. fast_matrix_market alone would read
    ``1.5D+03`` as 1.5 and drop a fourth field, so those are ruled out first."""
    try:
        import fast_matrix_market  # noqa: F401
    except ImportError:  # not installed: the careful parser reads everything
        return None
    try:
        size = path.stat().st_size
        if size and records.available(size):
            # The compiled proof reads the file's pages in place: no copy of them.
            with open(path, "rb") as f, mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as m:
                return _fmm_of(path, m)
        return _fmm_of(path, path.read_bytes())
    except (OSError, ValueError):  # (an empty or vanished file: mmap's ValueError)
        return None


def _fmm_of(path: Path, raw: bytes | mmap.mmap) -> MMFile | None:
    """`_fmm_coordinate` of the file's contents ``raw`` (its bytes, or a map of them for the
    compiled proof)."""
    if b"\x00" in raw[:HEAD_BYTES]:
        return None
    # Header: the banner, comments and the size line (our checks and messages).
    pos, comments, size_line = 0, [], None
    banner = None
    while pos < len(raw):
        end = raw.find(b"\n", pos)
        end = len(raw) if end < 0 else end
        line = raw[pos:end].decode("latin-1")
        pos = end + 1
        if banner is None:
            banner = line
            continue
        if not line.strip() or line.lstrip().startswith("%"):
            if line.lstrip().startswith("%"):
                comments.append(line.lstrip()[1:].strip())
            continue
        size_line = line
        break
    if banner is None or size_line is None:
        return None
    try:
        layout, fld, sym = _mm_banner(banner, path)
    except ModelError:
        return None
    tok = size_line.split()
    if layout != "coordinate" or fld not in ("real", "integer") or len(tok) != 3 or \
            not all(t.isdigit() for t in tok):
        return None
    nr, nc, nnz = (int(t) for t in tok)
    if sym == "symmetric" and nr != nc:
        return None
    if nnz == 0:
        return None
    if not _body_proved(raw, pos, nnz):
        return None
    entries = _fmm_entries(path, (nr, nc), nnz, fld)
    if entries is None:
        return None
    rows, cols, vals = entries
    if sym == "symmetric":
        upper = rows < cols
        if upper.any():
            if (rows > cols).any():
                return None  # mixed triangles: the careful parser says which entry
            rows, cols = cols, rows
    return MMFile(path=path, shape=(nr, nc), rows=rows, cols=cols,
                  values=np.asarray(vals, dtype=float if fld == "real" else np.int64),
                  layout=layout, field=fld, symmetry=sym, comments=tuple(comments))


def _body_proved(raw: bytes | mmap.mmap, pos: int, nnz: int) -> bool:
    """Whether the body of ``raw`` (from offset ``pos``) is ``nnz`` lines of three whole
    numbers (blank lines aside), each of which fast_matrix_market reads to its end: by the
    compiled record scan (`records`) for a large body, else by the body's skeleton (the
    bytes that are not digits, one pass): any byte outside the clean set, or a number whose
    signs, point and exponent are out of place, sends the file to the careful parser, which
    names the line."""
    mapped = not isinstance(raw, bytes)  # (mapped for the compiled proof: see the caller)
    recs = records.scan_records(memoryview(raw)[pos:], 2, blank_lines=True, extract=False,
                                force=mapped)
    if recs is not None:
        return recs.n == nnz
    if mapped:
        return False  # (a fault the compiled proof found: the careful parser names it)
    skeleton = raw.translate(None, DIGITS)
    body_skeleton = skeleton[len(raw[:pos].translate(None, DIGITS)):]
    rest = body_skeleton.translate(None, b" \n.eE+-")
    plain = not rest
    if not plain and rest.translate(None, b"\t\r"):
        return False
    if not numbers_well_formed(body_skeleton, memoryview(raw)[pos:]) or \
            not _last_entry_parses(raw, pos):
        return False
    # Single-spaced: exactly 2·nnz spaces leave no room for a fourth token on any line once
    # every entry holds three (fast_matrix_market refuses fewer, and more lines or fewer
    # than nnz); blank lines are harmless. Tabs or CRs: counted line by line.
    if not plain or body_skeleton.count(b" ") != 2 * nnz:
        counts = tokens_per_line(raw[pos:])
        if np.count_nonzero(counts) != nnz or not np.all((counts == 3) | (counts == 0)):
            return False
    return True


def _fmm_entries(path: Path, shape: tuple[int, int], nnz: int, fld: str):
    """(rows, cols, values) of a proved body (`_body_proved`) by fast_matrix_market's
    coordinate reader; None for anything else."""
    import fast_matrix_market as fmm

    try:
        (vals, (rows, cols)), got = fmm.read_coo(str(path), generalize_symmetry=False)
    except (ValueError, RuntimeError, OverflowError):
        return None
    rows, cols = rows.astype(np.int64, copy=False), cols.astype(np.int64, copy=False)
    # (fast_matrix_market checks every index against the size line itself.)
    if tuple(got) != shape or vals.size != nnz or (fld == "real" and
                                                    not np.all(np.isfinite(vals))):
        return None
    return rows, cols, vals


def _read_mm_careful(path: Path) -> MMFile:
    """`read_mm` by our own parser: every fault named by its line."""
    lines = read_lines(path)
    if not lines:
        raise fail(path, None, "empty file")
    layout, fld, sym = _mm_banner(lines[0], path)
    comments: list[str] = []
    i = 1
    while i < len(lines) and (not lines[i].strip() or lines[i].lstrip().startswith("%")):
        if lines[i].lstrip().startswith("%"):
            comments.append(lines[i].lstrip()[1:].strip())
        i += 1
    if i == len(lines):
        raise fail(path, len(lines), "the file ends before the size line")
    size_line = i + 1
    size_tokens = lines[i].split()
    want = 3 if layout == "coordinate" else 2
    if len(size_tokens) != want or not all(t.isdigit() for t in size_tokens):
        names = "rows columns entries" if want == 3 else "rows columns"
        raise fail(path, size_line, f"size line must hold {want} integers ({names}), got "
                    f"{lines[i].strip()!r}")
    nr, nc = int(size_tokens[0]), int(size_tokens[1])
    if sym == "symmetric" and nr != nc:
        raise fail(path, size_line, f"a symmetric matrix must be square, the size line says "
                    f"{nr}×{nc}")
    # Body: non-blank, non-comment lines with their 1-based line numbers.
    body = [(k + 1, ln) for k, ln in enumerate(lines[i + 1:], start=i + 1)
            if ln.strip() and not ln.lstrip().startswith("%")]
    if layout == "coordinate":
        nnz = int(size_tokens[2])
        per = 2 if fld == "pattern" else 3
        if len(body) != nnz:
            if len(body) < nnz:
                last = body[-1][0] if body else size_line
                raise fail(path, last, f"the size line (line {size_line}) declares {nnz} "
                            f"entries but the file ends after {len(body)} (truncated?)")
            raise fail(path, body[nnz][0], f"entry {nnz + 1}: more entries than the {nnz} the "
                        f"size line (line {size_line}) declares")
        tokens = [ln.split() for _, ln in body]
        bad = [k for k, t in enumerate(tokens) if len(t) != per]
        if bad:
            k = bad[0]
            raise fail(path, body[k][0], f"entry {k + 1}: expected {per} fields (row, column"
                        f"{', value' if per == 3 else ''}), got {len(tokens[k])}")
        idx = _ints([t[0] for t in tokens], body, path, "row index")
        jdx = _ints([t[1] for t in tokens], body, path, "column index")
        for name, arr, lim in (("row index", idx, nr), ("column index", jdx, nc)):
            out = np.nonzero((arr < 1) | (arr > lim))[0]
            if out.size:
                k = int(out[0])
                raise fail(path, body[k][0], f"entry {k + 1}: {name} {arr[k]} is outside "
                            f"1..{lim}")
        if fld == "pattern":
            vals = np.ones(nnz)
        elif fld == "integer":
            vals = _ints([t[2] for t in tokens], body, path, "value")
        else:
            vals = _floats([t[2] for t in tokens], body, path, "value")
        rows, cols = idx - 1, jdx - 1
        if sym == "symmetric":
            upper = rows < cols
            if upper.any() and (rows > cols).any():
                k = int(np.nonzero(upper)[0][0])
                raise fail(path, body[k][0], f"entry {k + 1}: a symmetric file stores one "
                            f"triangle, but this entry ({idx[k]}, {jdx[k]}) is above the "
                            "diagonal while others are below it")
            rows, cols = np.maximum(rows, cols), np.minimum(rows, cols)
    else:
        n_expected = nr * (nr + 1) // 2 if sym == "symmetric" else nr * nc
        tokens = [(ln_no, t) for ln_no, ln in body for t in ln.split()]
        if len(tokens) != n_expected:
            if len(tokens) < n_expected:
                last = body[-1][0] if body else size_line
                raise fail(path, last, f"the size line (line {size_line}) declares "
                            f"{n_expected} array values but the file ends after {len(tokens)} "
                            "(truncated?)")
            raise fail(path, tokens[n_expected][0], f"value {n_expected + 1}: more values "
                        f"than the {n_expected} the size line (line {size_line}) declares")
        pseudo = [(ln_no, "") for ln_no, _ in tokens]
        conv = _ints if fld == "integer" else _floats
        vals = conv([t for _, t in tokens], pseudo, path, "value")
        if sym == "symmetric":
            cols_l, rows_l = [], []
            for j in range(nc):
                rows_l.append(np.arange(j, nr))
                cols_l.append(np.full(nr - j, j))
            rows = np.concatenate(rows_l) if rows_l else np.zeros(0, np.int64)
            cols = np.concatenate(cols_l) if cols_l else np.zeros(0, np.int64)
        else:
            rows = np.tile(np.arange(nr), nc)
            cols = np.repeat(np.arange(nc), nr)
    return MMFile(path=path, shape=(nr, nc), rows=rows.astype(np.int64),
                  cols=cols.astype(np.int64), values=vals, layout=layout, field=fld,
                  symmetry=sym, comments=tuple(comments))


def _ints(tokens: list[str], body, path: Path, what: str) -> np.ndarray:
    try:
        return np.array([int(t) for t in tokens], dtype=np.int64)
    except (ValueError, OverflowError):
        for k, t in enumerate(tokens):
            try:
                np.int64(int(t))
            except ValueError:
                raise fail(path, body[k][0], f"{what} {t!r} is not an integer") from None
            except OverflowError:
                raise fail(path, body[k][0], f"{what} {t!r} is too large") from None
        raise


def _floats(tokens: list[str], body, path: Path, what: str) -> np.ndarray:
    try:
        vals = np.array(tokens, dtype=float)
    except ValueError:
        vals = np.empty(len(tokens))
        for k, t in enumerate(tokens):
            try:
                vals[k] = to_float(t)
            except ValueError:
                raise fail(path, body[k][0], f"{what} {t!r} is not a number") from None
    bad = np.nonzero(~np.isfinite(vals))[0]
    if bad.size:
        k = int(bad[0])
        raise fail(path, body[k][0], f"{what} {tokens[k]!r} is not finite")
    return vals


def write_mm(path: str | Path, A: sp.spmatrix, comments: Sequence[str] = ()) -> Path:
    """Write a symmetric matrix as ``coordinate real symmetric`` (lower triangle, 1-based,
    column by column, each value in the shortest form that reads back exactly), atomically —
    by SciPy's fast_matrix_market.

    Parameters
    ----------
    path : str or Path
        The output file.
    A : scipy.sparse matrix
        Square symmetric matrix; only its lower triangle is written.
    comments : sequence of str
        Comment lines written after the banner (each as ``% text``).

    Returns
    -------
    Path
        The file written.
    """
    from scipy.io import mmwrite

    path = Path(path)
    low = sp.tril(sp.csr_matrix(A)).tocsc()  # column by column, as ANSYS and scipy write
    low.sort_indices()
    with atomic_path(path) as tmp:
        mmwrite(tmp, low, comment="\n".join(f" {c}" for c in comments), field="real",
                symmetry="symmetric")
    return path


# ----------------------------------------------------------------------------- tables
def read_dof_table(path: str | Path) -> np.ndarray:
    """Read a DOF map: one ``node,component`` row per matrix row (header optional).

    Components are 1..6 or names (ux uy uz rx ry rz, UX UY UZ ROTX ROTY ROTZ).
    Returns an (n, 2) int array of (node id, component).

    Parameters
    ----------
    path : str or Path
        The DOF-map CSV (comma, tab, semicolon or blank separated; ``#``, ``!``, ``%`` comment
        lines).

    Returns
    -------
    ndarray
        (n, 2) int64 (node id, component 1..6), row i for matrix row i.

    Raises
    ------
    ModelError
        For a bad row, a DOF listed twice or no rows.
    """
    path = Path(path)
    body, delim, _ = split_header(read_text(path))
    scanned = records_table(body, 2, 0, delim)
    if scanned is not None:
        table = scanned[0]
    else:
        arr = numeric_table(body, 2, delim)
        table = arr.astype(np.int64) if arr is not None and np.all(arr == np.round(arr)) \
            else None
    if table is not None:
        comp = table[:, 1]
        if np.all((comp >= 1) & (comp <= 6)) and \
                all_distinct(table[:, 0] * 8 + comp):
            return table
    lines = read_lines(path)
    out: list[tuple[int, int]] = []
    seen: dict[tuple[int, int], int] = {}
    delim: str | None = None
    started = False
    for k, raw in enumerate(lines, start=1):
        s = raw.strip()
        if not s or s[0] in "#!%":
            continue
        if not started:
            delim = "," if "," in raw else ("\t" if "\t" in raw else
                                             (";" if ";" in raw else None))
            started = True
            f0 = split_fields(raw, delim)
            if not f0[0].lstrip("+-").isdigit():
                continue  # header
        fields = split_fields(raw, delim)
        if len(fields) < 2:
            raise fail(path, k, f"expected 2 fields (node, component), got {len(fields)}")
        try:
            node = int(fields[0])
        except ValueError:
            raise fail(path, k, f"node {fields[0]!r} is not an integer") from None
        try:
            comp = component_code(fields[1])
        except (ValueError, KeyError):
            raise fail(path, k, f"component {fields[1]!r} is not 1..6 or one of "
                        "ux uy uz rx ry rz / UX UY UZ ROTX ROTY ROTZ") from None
        if (node, comp) in seen:
            raise fail(path, k, f"DOF (node {node}, component {comp}) is listed twice "
                        f"(first at line {seen[(node, comp)]})")
        seen[(node, comp)] = k
        out.append((node, comp))
    if not out:
        raise fail(path, None, "no DOF rows (expected node, component)")
    return np.asarray(out, dtype=np.int64)


def _group_table_fast(path: Path) -> dict[str, np.ndarray] | None:
    """The plain case of a group table — the ``group,node`` header, then ``name,id`` on every
    line, nothing else — split by NumPy's C reader; None for anything else (the careful
    parser then names the line)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    head, sep, body = text.partition("\n")
    if head.strip().replace(" ", "").lower() != "group,node" or not sep:
        return None
    body = body.strip("\r\n")
    if not body or "\n\n" in body or any(c in body for c in "#!%\"\r\t"):
        return None
    try:
        arr = np.loadtxt(io.StringIO(body), delimiter=",", dtype=str, ndmin=2, comments=None)
    except ValueError:
        return None
    if arr.shape[1] != 2:
        return None
    names, ids = np.char.strip(arr[:, 0]), np.char.strip(arr[:, 1])
    if not np.all(np.char.isdigit(ids)) or np.any(np.char.str_len(names) == 0) or \
            np.any(np.char.str_len(ids) > 18):
        return None
    nodes = ids.astype(np.int64)
    uniq, first, inv = np.unique(names, return_index=True, return_inverse=True)
    order = np.argsort(first)  # groups in the file's order, as the careful parser keeps them
    return {str(uniq[g]): nodes[inv == g] for g in order}


def read_group_table(path: str | Path) -> dict[str, np.ndarray]:
    """Read ``group,node`` rows (header ``group,node``) into name → node ids.

    Parameters
    ----------
    path : str or Path
        The groups CSV.

    Returns
    -------
    dict of str to ndarray
        Group name → int64 node ids in file order, groups in the order of first appearance.

    Raises
    ------
    ModelError
        For a row without exactly two fields or a node id that is not an integer.
    """
    path = Path(path)
    fast = _group_table_fast(path)
    if fast is not None:
        return fast
    groups: dict[str, list[int]] = {}
    for k, raw in enumerate(read_lines(path), start=1):
        s = raw.strip()
        if not s or s[0] in "#!%":
            continue
        fields = [f.strip() for f in s.split(",")]
        if len(fields) != 2:
            raise fail(path, k, f"expected 2 fields (group, node), got {len(fields)}")
        if fields[0].lower() == "group" and fields[1].lower() == "node":
            continue
        try:
            groups.setdefault(fields[0], []).append(int(np.int64(int(fields[1]))))
        except (ValueError, OverflowError):
            raise fail(path, k, f"node {fields[1]!r} is not an integer node id") from None
    return {g: np.asarray(v, dtype=np.int64) for g, v in groups.items()}


# ----------------------------------------------------------------------------- DOF labels
def labels_from_mapping_vector(mapping: MMFile, n_rows: int) -> np.ndarray:
    """(node, component) of each matrix row from ANSYS' DofMappingVector: row r is component
    ``r % k + 1`` of node ``vector[r // k]``, with k = rows / nodes (3: UX UY UZ, 6: + ROTX
    ROTY ROTZ).

    Parameters
    ----------
    mapping : MMFile
        The DofMappingVector (``array integer``, n_nodes × 1).
    n_rows : int
        Rows of the matrix it labels.

    Returns
    -------
    ndarray
        (n_rows, 2) int64 (node id, component 1..k).

    Raises
    ------
    ModelError
        For a file that is not n × 1 integer, a row count not 3 or 6 per node, or a node
        listed twice.
    """
    if mapping.shape[1] != 1 or mapping.field != "integer":
        raise ModelError(f"{mapping.path}: a DOF mapping vector must be an 'array integer' "
                         f"n×1 Matrix Market file, this one is {mapping.layout} {mapping.field} "
                         f"{mapping.shape[0]}×{mapping.shape[1]}")
    nodes = mapping.dense_vector().astype(np.int64)
    if n_rows % nodes.size:
        raise ModelError(f"{mapping.path}: {nodes.size} nodes do not divide the matrices' "
                         f"{n_rows} rows into equal DOF blocks")
    k = n_rows // nodes.size
    if k not in (3, 6):
        raise ModelError(f"{mapping.path}: {k} DOF per node ({n_rows} rows / {nodes.size} "
                         "nodes); only blocks of 3 (UX UY UZ) or 6 (… ROTX ROTY ROTZ) are known")
    uniq, counts = np.unique(nodes, return_counts=True)
    if np.any(counts > 1):
        raise ModelError(f"{mapping.path}: node {int(uniq[counts > 1][0])} appears twice in "
                         "the DOF mapping vector")
    return np.column_stack([np.repeat(nodes, k), np.tile(np.arange(1, k + 1), nodes.size)])


def _triplets(mm: MMFile, labels: np.ndarray, name: str) -> LabelledMatrix:
    n = mm.shape[0]
    if mm.shape[0] != mm.shape[1]:
        raise ModelError(f"{mm.path}: {name} must be square, it is {mm.shape[0]}×{mm.shape[1]}")
    if labels.shape[0] != n:
        raise ModelError(f"{mm.path}: {name} has {n} rows but the DOF map lists "
                         f"{labels.shape[0]} DOF")
    if mm.field == "pattern":
        raise ModelError(f"{mm.path}: {name} is a 'pattern' matrix (no values)")
    return labelled_matrix(mm.rows, mm.cols, mm.values, labels, mm.symmetry == "symmetric", name)


# ----------------------------------------------------------------------------- element tables
def read_element_table(path: str | Path) -> dict[str, int]:
    """Element kinds and counts from an element list export (``Elementnummer  Elementtyp
    Knoten…`` or ``Element Number  Element Type  Nodes…``): the second column's values.

    Parameters
    ----------
    path : str or Path
        The element list (tab or blank separated; header lines before the first element are
        skipped).

    Returns
    -------
    dict of str to int
        Element type → number of elements.

    Raises
    ------
    ModelError
        For a non-integer element number after the first element, or a missing type.
    """
    path = Path(path)
    kinds: dict[str, int] = {}
    for k, raw in enumerate(read_lines(path), start=1):
        fields = raw.split("\t") if "\t" in raw else raw.split()
        if not fields or not fields[0].strip():
            continue
        if not fields[0].strip().isdigit():
            if k == 1 or not kinds:
                continue  # header
            raise fail(path, k, f"element number {fields[0]!r} is not an integer")
        if len(fields) < 2 or not fields[1].strip():
            raise fail(path, k, "element type is missing")
        kinds[fields[1].strip()] = kinds.get(fields[1].strip(), 0) + 1
    return kinds


# ----------------------------------------------------------------------------- readers
def read_matrix_market(
    *,
    stiffness: str | Path,
    mass: str | Path,
    dofs: str | Path,
    nodes,
    groups: str | Path | None = None,
    elements: str | Path | None = None,
    units: str | None = None,
) -> FEModel:
    """Build a model from Matrix Market K and M, a DOF map and nodes.

    ``dofs`` is a ``node,component`` CSV or an ANSYS DofMappingVector (``array integer``);
    ``nodes`` a node table, an ANSYS ``.cdb`` (its nodal rotations are applied) or a pair
    ``(node_ids, coords)``; ``groups`` an optional ``group,node`` CSV; ``elements`` an optional
    element list export (kinds and counts only). ``units`` names the
    files' unit system (default SI). Units of the result: SI, basic frame.

    Parameters
    ----------
    stiffness, mass : str or Path
        The K and M Matrix Market files.
    dofs : str or Path
        The DOF map.
    nodes : str, Path or tuple
        The node source (see `ansys_cdb.load_nodes`).
    groups : str or Path, optional
        The ``group,node`` CSV; its groups replace a ``.cdb``'s of the same name.
    elements : str or Path, optional
        The element list export.
    units : str, optional
        Unit system name; None: the ``.cdb``'s ``/UNITS`` if flexrocket knows it, else SI.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame.
    """
    k_mm, m_mm = read_mm(stiffness), read_mm(mass)
    dofs_path = Path(dofs)
    if head_text(dofs_path).lstrip().lower().startswith("%%matrixmarket"):
        mapping = read_mm(dofs_path)
        k_labels = labels_from_mapping_vector(mapping, k_mm.shape[0])
        m_labels = labels_from_mapping_vector(mapping, m_mm.shape[0])
        fmt = "ansys-mmf"
    else:
        k_labels = m_labels = read_dof_table(dofs_path)
        fmt = "ansys-mmf" if k_mm.creator_is_ansys else "matrix-market"
    nd = load_nodes(nodes, units)
    grp = dict(nd.groups)
    if groups is not None:
        grp.update(read_group_table(groups))
    kinds = dict(nd.element_kinds)
    if elements is not None:
        kinds.update(read_element_table(elements))
    meta = dict(nd.metadata)
    meta.update({"format": fmt, "files": [str(stiffness), str(mass), str(dofs)]
                 + ([str(nodes)] if not isinstance(nodes, tuple) else [])})
    return build_model(
        M=_triplets(m_mm, m_labels, "M"), K=_triplets(k_mm, k_labels, "K"),
        node_ids=nd.node_ids, coords=nd.coords, frames=nd.frames or None, groups=grp,
        element_kinds=kinds, units=units if units is not None else nd.units,
        source=str(stiffness), metadata=meta,
    )


def read_ansys_mmf(
    *,
    stiffness: str | Path,
    mass: str | Path,
    mapping: str | Path,
    nodes,
    elements: str | Path | None = None,
    units: str | None = None,
) -> FEModel:
    """ANSYS ``*EXPORT`` MMF: K, M, the DofMappingVector and the node list (or a ``.cdb``).

    Rows are blocks of 3 (UX UY UZ) or 6 DOF per node in mapping-vector order; M may be the
    lumped (diagonal) mass. Result in SI, basic frame (nodal rotations from a ``.cdb``).

    Parameters
    ----------
    stiffness, mass : str or Path
        The K and M Matrix Market files.
    mapping : str or Path
        The DofMappingVector file (a ``node,component`` CSV is accepted too).
    nodes : str, Path or tuple
        The node list, a ``.cdb`` or ``(node_ids, coords)`` (see `ansys_cdb.load_nodes`).
    elements : str or Path, optional
        The element list export.
    units : str, optional
        Unit system name; None: the ``.cdb``'s ``/UNITS`` if flexrocket knows it, else SI.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame.
    """
    return read_matrix_market(stiffness=stiffness, mass=mass, dofs=mapping, nodes=nodes,
                              elements=elements, units=units)


# ----------------------------------------------------------------------------- family
def sniff(path: str | Path) -> str | None:
    """``"ansys-mmf"`` for a Matrix Market file written by ANSYS (or an ``array integer``
    DOF mapping vector), ``"matrix-market"`` for any other Matrix Market file or a
    ``node,component`` DOF map; None otherwise (node tables are shared by several formats).
    Reads only the first few KB.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    str or None
        One of `FORMATS`, or None.
    """
    text = head_text(Path(path))
    if not text:
        return None
    first = text.lstrip().split("\n", 1)[0].lower()
    if first.startswith("%%matrixmarket"):
        if "creator: ansys" in text.lower() or ("array" in first and "integer" in first):
            return "ansys-mmf"
        return "matrix-market"
    fields = [f.strip().lower() for f in re.split(r"[,;\t]", first)]
    if len(fields) >= 2 and fields[0] == "node" and fields[1] in ("component", "dof"):
        return "matrix-market"
    return None


def _file_kind(path: Path) -> str:
    text = head_text(path)
    first = text.lstrip().split("\n", 1)[0]
    low = first.lower()
    if low.startswith("%%matrixmarket"):
        return "mapping" if ("array" in low and "integer" in low) else "matrix"
    if ansys_sniff(path) == "ansys-cdb":
        return "nodes"
    fields = [f.strip().lower() for f in re.split(r"[,;\t]", low)]
    if len(fields) >= 2 and fields[0] == "node" and fields[1] in ("component", "dof"):
        return "dofs"
    if len(fields) >= 2 and fields[0] == "group" and fields[1] == "node":
        return "groups"
    if fields and fields[0].startswith("element"):
        return "elements"
    if text.strip():
        return "nodes"
    return "unknown"


def read(paths: Sequence[str | Path], *, units: str | None = None) -> FEModel:
    """Read a Matrix Market / ANSYS MMF file family given in any order.

    Roles come from content (Matrix Market matrix, ``array integer`` mapping vector,
    ``node,component`` DOF map, ``group,node`` groups, node table or ``.cdb``) and, for K vs M,
    from the names (``stif``/``STIF``/``K`` … and ``mass``/``MASS``/``M`` …) or header
    comments; an element list export adds element kinds. A missing or ambiguous role is a
    ModelError that lists what was found.

    Parameters
    ----------
    paths : sequence of str or Path
        The files.
    units : str, optional
        Unit system name; None: the ``.cdb``'s ``/UNITS`` if flexrocket knows it, else SI.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame.
    """
    roles: dict[str, list[Path]] = {"K": [], "M": [], "dofs": [], "nodes": [], "groups": [],
                                    "elements": [], "unknown": []}
    unsure: list[Path] = []
    for p in map(Path, paths):
        if not p.is_file():
            raise ModelError(f"{p}: no such file")
        kind = _file_kind(p)
        if kind == "matrix":
            hints = [ln for ln in head_text(p).splitlines()[1:20] if ln.startswith("%")]
            role = matrix_role(p, hints)
            (roles[role] if role else unsure).append(p)
        elif kind == "mapping":
            roles["dofs"].append(p)
        else:
            roles[kind].append(p)
    found = ", ".join(f"{r}: {[q.name for q in v]}" for r, v in roles.items() if v)
    if unsure:
        raise ModelError(
            f"cannot tell whether {[q.name for q in unsure]} is the stiffness or the mass "
            "matrix: name it with 'stif'/'K' or 'mass'/'M', or call read_matrix_market("
            f"stiffness=..., mass=...) (found {found or 'nothing else'})"
        )
    if roles["unknown"]:
        raise ModelError(f"unrecognised file(s) {[q.name for q in roles['unknown']]}")
    for role, what in (("K", "stiffness matrix"), ("M", "mass matrix"),
                       ("dofs", "DOF map (node,component CSV or DofMappingVector)"),
                       ("nodes", "node table or .cdb (coordinates are needed)")):
        if not roles[role]:
            raise ModelError(f"no {what} among the files given ({found or 'none'})")
        if len(roles[role]) > 1:
            raise ModelError(f"more than one {what}: {[q.name for q in roles[role]]}")
    for role in ("groups", "elements"):
        if len(roles[role]) > 1:
            raise ModelError(f"more than one {role} table: {[q.name for q in roles[role]]}")
    return read_matrix_market(
        stiffness=roles["K"][0], mass=roles["M"][0], dofs=roles["dofs"][0],
        nodes=roles["nodes"][0], groups=roles["groups"][0] if roles["groups"] else None,
        elements=roles["elements"][0] if roles["elements"] else None, units=units,
    )


# ----------------------------------------------------------------------------- writer
def _base(path: str | Path) -> Path:
    p = Path(path)
    if p.suffix.lower() in (".mtx", ".mm", ".csv"):
        p = p.with_suffix("")
    return p


def write(model: FEModel, path: str | Path) -> list[Path]:
    """Write ``base_K.mtx``, ``base_M.mtx``, ``base_dofs.csv``, ``base_nodes.csv`` and, when
    the model has groups, ``base_groups.csv`` (SI, basic frame), each atomically.

    ``path`` is the base name (a ``.mtx`` suffix is dropped). Returns the files written.

    Parameters
    ----------
    model : fem.model.FEModel
        The model (SI, basic frame).
    path : str or Path
        The base name; a ``.mtx``, ``.mm`` or ``.csv`` suffix is dropped.

    Returns
    -------
    list of Path
        The K and M files, the DOF map, the node table and, with groups, the group table.
    """
    base = _base(path)
    stem = base.name
    out: list[Path] = []
    n = model.n_dof
    for key, mat, what, unit in (("K", model.K, "stiffness", "N/m, N, N*m/rad"),
                                 ("M", model.M, "mass", "kg, kg*m, kg*m^2")):
        out.append(write_mm(base.with_name(f"{stem}_{key}.mtx"), mat, comments=(
            f"flexrocket FE model {what} matrix {key} [{unit}], SI, basic frame",
            f"rows/columns: the {n} DOF of {stem}_dofs.csv in order",
        )))
    dofs = base.with_name(f"{stem}_dofs.csv")
    write_text_atomic(dofs, "node,component\n" + "".join(
        f"{int(a)},{int(c)}\n" for a, c in model.dofs))
    out.append(dofs)
    nodes = base.with_name(f"{stem}_nodes.csv")
    write_text_atomic(nodes, "node,x,y,z\n" + "".join(
        f"{int(i)},{x!r},{y!r},{z!r}\n"
        for i, (x, y, z) in zip(model.node_ids.tolist(), model.coords.tolist(), strict=True)))
    out.append(nodes)
    if model.groups:
        groups = base.with_name(f"{stem}_groups.csv")
        write_text_atomic(groups, "group,node\n" + "".join(
            f"{g},{int(i)}\n" for g, ids in model.groups.items() for i in ids))
        out.append(groups)
    return out


def labelled_matrices(mm: MMFile, labels: np.ndarray) -> tuple[np.ndarray, sp.csr_matrix]:
    """(labels, full symmetric CSR) of one matrix file with its row labels (a helper for
    comparing files by label)."""
    A = sp.coo_matrix((np.asarray(mm.values, float), (mm.rows, mm.cols)), shape=mm.shape)
    A = A.tocsr()
    if mm.symmetry == "symmetric":
        A = (A + sp.tril(A, -1).T).tocsr()
    return labels, A


__all__ = [
    "FORMATS", "MMFile", "read", "read_ansys_mmf", "read_dof_table",
    "read_element_table", "read_group_table", "read_matrix_market", "read_mm",
    "sniff", "write", "write_mm", "labels_from_mapping_vector",
]
