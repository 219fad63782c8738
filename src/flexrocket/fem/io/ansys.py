"""ANSYS MAPDL model files: HBMAT (Harwell-Boeing) matrices, the binary ``.full`` file and the
``.cdb`` archive.

``ansys-hbmat``
    What ``HBMAT,Fname,Ext,,STIFF|MASS,ASCII,,YES`` writes: a Harwell-Boeing ``RSA`` matrix
    (lower triangle, column by column, Fortran fixed-width fields such as ``(16I5)`` and
    ``(3D25.15)`` with ``D`` exponents) and a ``.mapping`` file of ``Matrix Eqn  Node  DOF``
    lines (DOF names UX UY UZ ROTX ROTY ROTZ). Our own parser: the header's card counts, the
    pointer, index and value counts are all checked. Reader and writer.
``ansys-full``
    The binary FULL file (Fortran records of 4-byte words, little- or big-endian, records
    optionally "bsparse"/"wsparse" compressed). Read in pure numpy: the header gives the
    number of equations, the nodal equivalence table and DOF per node give each equation's
    (node, DOF) and the constraint flags, K and M are one triangle column by column. The FULL
    file holds no node coordinates: they come from a ``.cdb`` or a node table.
    DOF constrained in ANSYS (negative constraint flag) are dropped and listed in
    ``metadata["constrained_dofs"]``; they are held, so the model admits fewer rigid motions.
``ansys-cdb``
    The ASCII archive (``CDWRITE``): ``NBLOCK`` node coordinates (fields from its format line,
    optional rotation angles THXY, THYZ, THZX → nodal frames), ``CMBLOCK`` node components →
    groups, ``MPDATA``/``MP`` material properties → ``metadata["materials"]``, ``ET`` and
    ``EBLOCK`` element kinds and counts.

Units: ANSYS has none of its own; ``units=`` names the system the files are in (default: the
one the FULL file or ``/UNITS`` declares if flexrocket knows it, else SI). Matrices of ANSYS are
in the nodal coordinate systems; the frames from a ``.cdb`` rotate them to the basic frame.
Every malformed or truncated file raises :class:`~flexrocket.errors.ModelError` naming the file,
the line (or binary word offset) and the field.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from ...atomic import write_text_atomic
from ...errors import ModelError
from ..model import FEModel
from .columns import line_ends
from .common import (
    COMPONENT_CODES,
    CONSTRAINED_DIAGONAL,
    HEAD_BYTES,
    UNIT_SYSTEMS,
    LabelledMatrix,
    all_distinct,
    build_model,
    check_length_unit,
    count_tokens,
    fail,
    format_rows,
    head_text,
    labelled_matrix,
    matrix_role,
    numeric_table,
    read_head,
    read_lines,
    read_node_table,
    read_text,
    records_table,
    to_float,
)
from .numbers import read_reals, read_unsigned

FORMATS: tuple[str, ...] = ("ansys-hbmat", "ansys-full", "ansys-cdb")

#: ANSYS DOF names of the structural components 1..6.
DOF_NAMES: tuple[str, ...] = ("UX", "UY", "UZ", "ROTX", "ROTY", "ROTZ")

#: Unit-system code of the ANSYS binary standard header / ``/UNITS`` label → flexrocket name
#: (None: a system flexrocket cannot convert).
ANSYS_UNITS: dict[int, tuple[str, str | None]] = {
    0: ("USER", None), 1: ("SI", "si"), 2: ("CGS", None), 3: ("BFT", "ft-slug-s"),
    4: ("BIN", "in-lbf-s"), 5: ("MKS", "si"), 6: ("MPA", "mm-t-s"), 7: ("uMKS", None),
}

#: ANSYS element type numbers → names (for ``element_kinds``).
ELEMENT_NAMES: dict[int, str] = {
    14: "COMBIN14", 21: "MASS21", 180: "LINK180", 181: "SHELL181", 182: "PLANE182",
    183: "PLANE183", 185: "SOLID185", 186: "SOLID186", 187: "SOLID187", 188: "BEAM188",
    189: "BEAM189", 281: "SHELL281", 285: "SOLID285", 154: "SURF154", 170: "TARGE170",
    174: "CONTA174", 184: "MPC184",
}


# ============================================================================ Fortran formats
@dataclass(frozen=True)
class FortranField:
    """One edit descriptor of a record: kind ``"i"`` integer, ``"r"`` real, ``"x"`` skip,
    ``"a"`` text; ``width`` characters; ``scale`` the P scale factor (reals without exponent)."""

    kind: str
    width: int
    scale: int = 0


_ITEM_RE = re.compile(r"^(\d*)(ES|EN|[IEDFGAX])(\d*)(?:\.(\d+))?(?:E(\d+))?$", re.IGNORECASE)


def _split_top(s: str) -> list[str]:
    items, depth, cur = [], 0, ""
    for ch in s:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        if ch == "," and depth == 0:
            items.append(cur)
            cur = ""
        else:
            cur += ch
    items.append(cur)
    return [i.strip() for i in items if i.strip()]


def parse_fortran_format(fmt: str) -> list[FortranField]:
    """Expand a one-record Fortran format such as ``(16I5)``, ``(1P,3D25.15)``,
    ``(3i9,6e21.13e3)`` or ``(4(1X,E20.12))`` into its fields. ValueError if unsupported."""
    s = fmt.strip()
    if not (s.startswith("(") and s.endswith(")")):
        raise ValueError(f"a Fortran format is in parentheses, got {fmt!r}")
    return _expand(s[1:-1], [0])


def _expand(body: str, scale: list[int]) -> list[FortranField]:
    out: list[FortranField] = []
    for item in _split_top(body):
        m = re.match(r"^(-?\d+)P,?(.*)$", item, re.IGNORECASE)
        if m:
            scale[0] = int(m.group(1))
            item = m.group(2).strip()
            if not item:
                continue
        g = re.match(r"^(\d*)\((.*)\)$", item)
        if g:
            inner = _expand(g.group(2), scale)
            out.extend(inner * (int(g.group(1)) if g.group(1) else 1))
            continue
        m = _ITEM_RE.match(item)
        if not m:
            raise ValueError(f"unsupported Fortran edit descriptor {item!r}")
        rep, kind, width = m.group(1), m.group(2).upper(), m.group(3)
        if kind == "X":
            out.append(FortranField("x", int(rep) if rep else 1))
            continue
        if not width:
            raise ValueError(f"edit descriptor {item!r} has no field width")
        code = {"I": "i", "A": "a"}.get(kind, "r")
        out.extend([FortranField(code, int(width), scale[0])] * (int(rep) if rep else 1))
    return out


def _data_fields(fields: list[FortranField]) -> int:
    return sum(f.kind != "x" for f in fields)


_NUMERIC_BYTES = b"0123456789.+-Ee \n"


def _last_token_is(text: str, values: np.ndarray) -> bool:
    """The text's last token is the last value read (no unreadable token after it)."""
    tail = text.rsplit(None, 1)
    try:
        return bool(tail) and float(tail[-1]) == float(values[-1])
    except ValueError:
        return False


def _read_fixed(
    path: Path, lines: list[str], first: int, n_lines: int, fields: list[FortranField],
    n_values: int, what: str, integer: bool,
) -> np.ndarray:
    """``n_values`` numbers from ``n_lines`` lines starting at index ``first`` (0-based), each
    line a record of ``fields``. Blank trailing fields of a line are not values."""
    chunk = lines[first:first + n_lines]
    if any(f.scale for f in fields):  # a P scale divides what has no exponent: field by field
        return _read_fields(path, chunk, first, fields, n_values, what, integer)
    # Fast path: fields separated by blanks, as every writer with room to spare makes them;
    # numpy's C parser reads the whole block once the Fortran D exponents are made E.
    text = " ".join(chunk)
    if not integer:
        text = text.replace("D", "E").replace("d", "e")
    with np.errstate(all="ignore"):
        try:
            # stops at the first token it cannot read (integers as integers: faster, and
            # "1.5" in an index block stops it)
            fast = np.fromstring(text, dtype=np.int64 if integer else float, sep=" ")
        except ValueError:
            fast = np.zeros(0)
    # The C parser read exactly n_values numbers; nothing may follow them: a block of
    # digits, signs, points, exponents and blanks only has no token left over (any other
    # byte gets the full token count).
    body = text.encode("latin-1")
    if fast.size == n_values and ((not body.translate(None, _NUMERIC_BYTES)
                                   and _last_token_is(text, fast))
                                  or count_tokens(body) == n_values):
        return fast
    return _read_fields(path, chunk, first, fields, n_values, what, integer)


def _read_fields(path: Path, chunk: list[str], first: int, fields: list[FortranField],
                 n_values: int, what: str, integer: bool) -> np.ndarray:
    """`_read_fixed` field by field: the careful reader, which names the line of a fault."""
    n_lines = len(chunk)
    vals: list[float | int] = []
    for k, line in enumerate(chunk):
        pos = 0
        text = line.rstrip("\r\n")
        for f in fields:
            if f.kind == "x":
                pos += f.width
                continue
            s = text[pos:pos + f.width]
            pos += f.width
            if not s.strip():
                if not text[pos:].strip():
                    break  # the rest of the record is blank
                s = "0"
            if len(vals) == n_values:
                raise fail(path, first + k + 1, f"{what}: more values than the {n_values} the "
                            "header declares")
            try:
                if integer:
                    vals.append(int(s))
                else:
                    v = float(s.strip().replace("D", "E").replace("d", "e"))
                    if f.scale and not re.search(r"[EeDd]", s):
                        v /= 10.0 ** f.scale
                    vals.append(v)
            except ValueError:
                raise fail(path, first + k + 1, f"{what} {len(vals) + 1}: {s.strip()!r} is not "
                            f"{'an integer' if integer else 'a number'}") from None
    if len(vals) != n_values:
        raise fail(path, first + n_lines, f"{what}: the header declares {n_values} values in "
                    f"{n_lines} lines (lines {first + 1}–{first + n_lines}), found {len(vals)}")
    return np.asarray(vals, dtype=np.int64 if integer else float)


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
    fixed-width Fortran formats). Assembled real matrices only (``RSA``, ``RUA``)."""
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
    ptr = _read_fixed(path, lines, h.start, ptrcrd, f_ptr, h.n + 1, "column pointer", True)
    idx = _read_fixed(path, lines, h.start + ptrcrd, indcrd, f_idx, h.nnz, "row index", True)
    val = _read_fixed(path, lines, h.start + ptrcrd + indcrd, valcrd, f_val, h.nnz, "value",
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
    of (node id, component 1..6), indexed by equation number − 1."""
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
    ``D`` exponents, 17 significant digits), atomically."""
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
    """Write an HBMAT ``.mapping`` file for the DOF table (equation i+1 ↔ ``dofs[i]``)."""
    dofs = np.asarray(dofs, dtype=np.int64).reshape(-1, 2)
    n = dofs.shape[0]
    names = np.asarray(DOF_NAMES)[dofs[:, 1] - 1].tolist()
    flat = [v for row in zip(range(1, n + 1), dofs[:, 0].tolist(), names, strict=True)
            for v in row]
    write_text_atomic(path, " Matrix Eqn   Node   DOF\n" + ("%11d%7d   %s\n" * n) % tuple(flat))
    return Path(path)


# ============================================================================ CDB
@dataclass(frozen=True)
class CdbData:
    """What a ``.cdb`` archive holds for an FE model (file units, global frame).

    ``angles`` (n_nodes, 3): THXY, THYZ, THZX [deg]; ``frames``: node id → 3×3 matrix whose
    columns are the nodal axes in global components, for the rotated nodes only;
    ``materials``: material number → {``EX``: …, ``NUXY``: …, ``DENS``: …}; ``elements``:
    element id → (type number, material number, node ids).
    """

    path: Path
    node_ids: np.ndarray
    coords: np.ndarray
    angles: np.ndarray
    groups: dict[str, np.ndarray]
    element_components: dict[str, np.ndarray]
    materials: dict[int, dict[str, float | list[float]]]
    element_types: dict[int, str]
    elements: dict[int, tuple[int, int, np.ndarray]]
    units: str | None = None
    title: str = ""
    frames: dict[int, np.ndarray] = field(default_factory=dict)

    @property
    def element_kinds(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for etype, _, _ in self.elements.values():
            name = self.element_types.get(etype, f"TYPE{etype}")
            out[name] = out.get(name, 0) + 1
        return out

    def model_metadata(self) -> dict[str, object]:
        """The ``metadata`` entries a model built with these nodes carries."""
        meta: dict[str, object] = {
            "cdb": str(self.path),
            "materials": {k: dict(v) for k, v in self.materials.items()},
            "element_kinds": self.element_kinds,
            "element_components": {k: int(v.size) for k, v in self.element_components.items()},
        }
        if self.units:
            meta["ansys_units"] = self.units
        if self.title:
            meta["title"] = self.title
        return meta


def nodal_frame(thxy: float, thyz: float, thzx: float) -> np.ndarray:
    """ANSYS nodal axes from the rotation angles [deg]: first about Z (X toward Y) by THXY,
    then about the new X (Y toward Z) by THYZ, then about the new Y (Z toward X) by THZX.
    Columns of the result are the nodal X, Y, Z axes in global components."""
    a, b, c = np.radians([thxy, thyz, thzx])
    rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
    ry = np.array([[np.cos(c), 0, np.sin(c)], [0, 1, 0], [-np.sin(c), 0, np.cos(c)]])
    return rz @ rx @ ry


def _cmd_fields(line: str) -> list[str]:
    return [f.strip() for f in line.split("!", 1)[0].split(",")]


def _cdb_int(path: Path, k: int, text: str, what: str) -> int:
    try:
        return int(float(text)) if text.strip() else 0
    except ValueError:
        raise fail(path, k, f"{what} {text!r} is not an integer") from None


def _block_format(path: Path, lines: list[str], i: int, block: str) -> list[FortranField]:
    if i >= len(lines):
        raise fail(path, i, f"{block} has no format line (truncated?)")
    try:
        return parse_fortran_format(lines[i].strip())
    except ValueError as exc:
        raise fail(path, i + 1, f"{block} format line {lines[i].strip()!r}: {exc}") from None


def _fixed_values(path: Path, k: int, line: str, fields: list[FortranField],
                  names: Sequence[str]) -> list[float | int | None]:
    """The fields of one fixed-width record; None for a field past the end of the line."""
    out: list[float | int | None] = []
    pos = 0
    text = line.rstrip("\r\n")
    n = 0
    for f in fields:
        if f.kind == "x":
            pos += f.width
            continue
        s = text[pos:pos + f.width]
        pos += f.width
        name = names[n] if n < len(names) else f"field {n + 1}"
        n += 1
        if not s.strip():
            out.append(None)
            continue
        try:
            out.append(int(s) if f.kind == "i" else to_float(s))
        except ValueError:
            raise fail(path, k, f"{name} {s.strip()!r} is not "
                        f"{'an integer' if f.kind == 'i' else 'a number'}") from None
    return out


_NB_REALS = ("X", "Y", "Z", "THXY", "THYZ", "THZX")


def read_cdb(path: str | Path) -> CdbData:
    """Read the FE-model parts of an ANSYS ``.cdb`` archive (see the module docstring).

    Checked: each block's declared count (NBLOCK's NDSEL, EBLOCK's element count, CMBLOCK's
    item count) against what was read, and that every block ends with its terminator.
    """
    path = Path(path)
    lines = read_lines(path)
    # The nodes in chunks (an NBLOCK's arrays, an N command's row), joined at the end.
    ids: list[np.ndarray] = []
    xyz: list[np.ndarray] = []
    ang: list[np.ndarray] = []
    groups: dict[str, np.ndarray] = {}
    ecomps: dict[str, np.ndarray] = {}
    mats: dict[int, dict[str, dict[int, float]]] = {}
    etypes: dict[int, str] = {}
    elements: dict[int, tuple[int, int, np.ndarray]] = {}
    units = None
    title = ""
    i = 0
    n = len(lines)
    while i < n:
        raw = lines[i]
        up = raw.strip().upper()
        k = i + 1
        if up.startswith("NBLOCK"):
            i = _nblock(path, lines, i, ids, xyz, ang)
            continue
        if up.startswith("EBLOCK"):
            i = _eblock(path, lines, i, elements)
            continue
        if up.startswith("CMBLOCK"):
            i = _cmblock(path, lines, i, groups, ecomps)
            continue
        if up.startswith("ET,"):
            f = _cmd_fields(raw)
            if len(f) >= 3:
                num = _cdb_int(path, k, f[1], "element type number")
                kind = f[2].upper()
                etypes[num] = (ELEMENT_NAMES.get(int(kind), f"ET{int(kind)}")
                               if kind.isdigit() else kind)
        elif up.startswith("MPDATA,") or up.startswith("MP,"):
            _mp(path, k, raw, mats)
        elif up.startswith("/UNITS"):
            f = _cmd_fields(raw)
            units = f[1].upper() if len(f) > 1 and f[1] else None
        elif up.startswith("/TITLE"):
            title = raw.split(",", 1)[1].strip() if "," in raw else ""
        elif up.startswith("N,") and not up.startswith("N,R5"):
            f = _cmd_fields(raw)
            if len(f) >= 2 and f[1]:
                vals = [_cdb_float(path, k, f[j] if j < len(f) else "", nm)
                        for j, nm in zip(range(2, 8), _NB_REALS, strict=True)]
                ids.append(np.array([_cdb_int(path, k, f[1], "node number")], dtype=np.int64))
                xyz.append(np.array([vals[:3]], dtype=float))
                ang.append(np.array([vals[3:]], dtype=float))
        i += 1
    node_ids = np.concatenate(ids) if ids else np.zeros(0, dtype=np.int64)
    if not node_ids.size:
        raise fail(path, None, "no nodes (no NBLOCK or N commands)")
    uniq, counts = np.unique(node_ids, return_counts=True)
    if np.any(counts > 1):
        raise fail(path, None, f"node {int(uniq[counts > 1][0])} is defined twice")
    angles = np.concatenate(ang)
    rotated = np.nonzero(np.any(angles != 0.0, axis=1))[0]
    frames = {int(node_ids[r]): nodal_frame(*angles[r]) for r in rotated}
    materials = {m: {p: (v[min(v)] if len(v) == 1 else [v[s] for s in sorted(v)])
                     for p, v in props.items()} for m, props in mats.items()}
    return CdbData(path=path, node_ids=node_ids, coords=np.concatenate(xyz),
                   angles=angles, groups=groups, element_components=ecomps,
                   materials=materials, element_types=etypes, elements=elements, units=units,
                   title=title, frames=frames)


def _cdb_float(path: Path, k: int, text: str, what: str) -> float:
    if not text.strip():
        return 0.0
    try:
        return to_float(text)
    except ValueError:
        raise fail(path, k, f"{what} {text!r} is not a number") from None


def _is_terminator(line: str) -> bool:
    s = line.strip().upper().replace(" ", "")
    return s == "-1" or s.startswith("N,R5.3,LOC,-1") or s.startswith("N,R5.3,LOC,-1,")


def _nblock_fast(lines: list[str], first: int, n_int: int, n_real: int):
    """(ids, xyz, angles, index of the terminator) of an NBLOCK whose records are blank-
    separated numbers, every record with all of its fields or all but the three angles, by
    NumPy's C reader; None for anything else (blank lines, fields run together, a missing
    coordinate: the record-by-record parse reads those)."""
    # (a terminator, ``-1`` or ``N,R5.3,LOC,-1``, starts with "-" or "N" after its blanks)
    end = next((j for j in range(first, len(lines))
                if lines[j].lstrip()[:1] in ("-", "N", "n") and _is_terminator(lines[j])), None)
    if end is None or end == first:
        return None
    text = "\n".join(lines[first:end])
    for n_r in dict.fromkeys((n_real, 3)):
        scanned = records_table(text, n_int, n_r, None)
        if scanned is not None:
            ids, vals = scanned[0][:, 0], scanned[1]
            break
        arr = numeric_table(text, n_int + n_r, None)
        if arr is not None:
            ints = arr[:, :n_int]
            if not np.all(ints == np.round(ints)):
                return None
            ids, vals = ints[:, 0].astype(np.int64), arr[:, n_int:]
            break
    else:
        return None
    reals = np.zeros((ids.size, 6))
    reals[:, :min(vals.shape[1], 6)] = vals[:, :6]
    return ids, reals[:, :3], reals[:, 3:6], end


def _nblock(path, lines, i, ids, xyz, ang) -> int:
    head = _cmd_fields(lines[i])
    k0 = i + 1
    ndsel = _cdb_int(path, k0, head[4], "NBLOCK NDSEL") if len(head) > 4 and head[4] else None
    fields = _block_format(path, lines, i + 1, "NBLOCK")
    n_int = sum(f.kind == "i" for f in fields)
    n_real = sum(f.kind == "r" for f in fields)
    if n_int < 1 or n_real < 3:
        raise fail(path, i + 2, f"NBLOCK format {lines[i + 1].strip()!r} must give a node "
                    "number and 3 coordinates")
    names = ["node number"] + [f"integer field {j + 2}" for j in range(n_int - 1)] + list(
        _NB_REALS[:n_real])
    fast = _nblock_fast(lines, i + 2, n_int, n_real)
    if fast is not None and (ndsel is None or fast[0].size == ndsel):
        f_ids, f_xyz, f_ang, end = fast
        ids.append(f_ids)
        xyz.append(f_xyz)
        ang.append(f_ang)
        return end + 1
    j = i + 2
    count = 0
    b_ids: list[int] = []
    b_xyz: list[list[float]] = []
    b_ang: list[list[float]] = []
    while True:
        if j >= len(lines):
            raise fail(path, j, f"NBLOCK of line {k0} ends at the end of the file without its "
                        "terminator (N,R5.3,LOC,-1 or -1): truncated?")
        line = lines[j]
        if _is_terminator(line):
            break
        if not line.strip():
            j += 1
            continue
        vals = _fixed_values(path, j + 1, line, fields, names)
        if vals[0] is None:
            raise fail(path, j + 1, "node number is missing")
        reals = [0.0 if v is None else float(v) for v in vals[n_int:]]
        reals += [0.0] * (6 - len(reals))
        b_ids.append(int(vals[0]))
        b_xyz.append(reals[:3])
        b_ang.append(reals[3:6])
        count += 1
        j += 1
    if ndsel is not None and count != ndsel:
        raise fail(path, j + 1, f"NBLOCK of line {k0} declares {ndsel} nodes (NDSEL) but holds "
                    f"{count}")
    ids.append(np.array(b_ids, dtype=np.int64))
    xyz.append(np.array(b_xyz, dtype=float).reshape(-1, 3))
    ang.append(np.array(b_ang, dtype=float).reshape(-1, 3))
    return j + 1


def _eblock(path, lines, i, elements) -> int:
    head = _cmd_fields(lines[i])
    k0 = i + 1
    solid = len(head) > 2 and head[2].upper() == "SOLID"
    count_decl = None
    if len(head) > 4 and head[4]:
        count_decl = _cdb_int(path, k0, head[4], "EBLOCK element count")
    fields = _block_format(path, lines, i + 1, "EBLOCK")
    j = i + 2
    count = 0
    while True:
        if j >= len(lines):
            raise fail(path, j, f"EBLOCK of line {k0} ends at the end of the file without its "
                        "-1 terminator: truncated?")
        line = lines[j]
        if _is_terminator(line):
            break
        if not line.strip():
            j += 1
            continue
        vals = [v for v in _fixed_values(path, j + 1, line, fields, ()) if v is not None]
        vals = [int(v) for v in vals]
        if solid:
            if len(vals) < 11:
                raise fail(path, j + 1, f"EBLOCK element record has {len(vals)} fields, a "
                            "SOLID record has at least 11 (attributes and element number)")
            n_nodes = vals[8]
            nodes = vals[11:]
            while len(nodes) < n_nodes:
                j += 1
                if j >= len(lines) or _is_terminator(lines[j]):
                    raise fail(path, j + 1, f"element {vals[10]} lists {len(nodes)} of its "
                                f"{n_nodes} nodes (truncated?)")
                more = _fixed_values(path, j + 1, lines[j], fields, ())
                nodes += [int(v) for v in more if v is not None]
            elements[vals[10]] = (vals[1], vals[0], np.asarray(nodes[:n_nodes], dtype=np.int64))
        else:
            if len(vals) < 3:
                raise fail(path, j + 1, "EBLOCK element record is too short")
            # Non-SOLID records: element number, type, real, material, … (kinds and counts
            # only; their node lists are not decoded).
            elements[vals[0]] = (vals[1], vals[3] if len(vals) > 3 else 0,
                                 np.zeros(0, np.int64))
        count += 1
        j += 1
    if count_decl is not None and count != count_decl:
        raise fail(path, j + 1, f"EBLOCK of line {k0} declares {count_decl} elements but holds "
                    f"{count}")
    return j + 1


def _cmblock(path, lines, i, groups, ecomps) -> int:
    head = _cmd_fields(lines[i])
    k0 = i + 1
    if len(head) < 4:
        raise fail(path, k0, "CMBLOCK needs a name, an entity and an item count")
    name, entity = head[1].strip(), head[2].strip().upper()
    n_items = _cdb_int(path, k0, head[3], "CMBLOCK item count")
    fields = _block_format(path, lines, i + 1, "CMBLOCK")
    items: list[int] = []
    j = i + 2
    while len(items) < n_items:
        if j >= len(lines) or lines[j].strip().upper().startswith(("CMBLOCK", "NBLOCK",
                                                                    "EBLOCK", "/", "*")):
            raise fail(path, j, f"CMBLOCK {name} of line {k0} declares {n_items} items, the "
                        f"block ends after {len(items)} (truncated?)")
        vals = _fixed_values(path, j + 1, lines[j], fields, ())
        items += [int(v) for v in vals if v is not None]
        j += 1
    if len(items) != n_items:
        raise fail(path, j, f"CMBLOCK {name} of line {k0} declares {n_items} items, its lines "
                    f"hold {len(items)}")
    members: list[int] = []
    for v in items:
        if v < 0:
            if not members:
                raise fail(path, i + 3, f"CMBLOCK {name}: a range end {v} with no start")
            members.extend(range(members[-1] + 1, -v + 1))
        else:
            members.append(v)
    arr = np.unique(np.asarray(members, dtype=np.int64))
    if entity == "NODE":
        groups[name] = arr
    elif entity == "ELEM":
        ecomps[name] = arr
    return j


def _mp(path: Path, k: int, raw: str, mats) -> None:
    f = _cmd_fields(raw)
    if f[0].upper() == "MPDATA":
        if len(f) > 1 and re.fullmatch(r"R\d+(\.\d+)?", f[1].upper()):
            if len(f) < 7:
                raise fail(path, k, "MPDATA needs LENGTH, Lab, MAT, STLOC and values")
            length = _cdb_int(path, k, f[2], "MPDATA LENGTH")
            lab, mat, stloc = f[3].upper(), _cdb_int(path, k, f[4], "MPDATA MAT"), f[5]
            vals = f[6:6 + length]
        else:
            if len(f) < 5:
                raise fail(path, k, "MPDATA needs Lab, MAT, STLOC and a value")
            lab, mat, stloc = f[1].upper(), _cdb_int(path, k, f[2], "MPDATA MAT"), f[3]
            vals = [v for v in f[4:] if v]
        loc = _cdb_int(path, k, stloc, "MPDATA STLOC") if stloc else 1
        props = mats.setdefault(mat, {}).setdefault(lab, {})
        for off, v in enumerate(vals):
            props[loc + off] = _cdb_float(path, k, v, f"MPDATA {lab} value")
    else:  # MP,Lab,MAT,C0
        if len(f) < 4:
            raise fail(path, k, "MP needs Lab, MAT and a value")
        lab, mat = f[1].upper(), _cdb_int(path, k, f[2], "MP MAT")
        mats.setdefault(mat, {})[lab] = {1: _cdb_float(path, k, f[3], f"MP {lab} value")}


def _e3(v: float) -> str:
    mant, exp = f"{v:.16E}".split("E")
    return f"{mant}E{int(exp):+04d}"


def write_cdb(path: str | Path, node_ids: np.ndarray, coords: np.ndarray,
              groups: dict[str, np.ndarray] | None = None, title: str = "",
              units: str = "SI") -> Path:
    """Write nodes (NBLOCK, 17 significant digits) and node groups (CMBLOCK) as a ``.cdb``,
    atomically. Group names are written as they are (ANSYS itself upper-cases them)."""
    ids = np.asarray(node_ids, dtype=np.int64)
    w = max(len(str(int(ids.max()))) + 1, 9) if ids.size else 9
    out = [f"/COM,flexrocket node archive{(': ' + title) if title else ''}", "/PREP7",
           f"/UNITS,{units}",
           f"NBLOCK,3,,{int(ids.max()) if ids.size else 0},{ids.size}",
           f"(1i{w},3e25.16e3)"]
    out += [f"{int(i):{w}d}" + "".join(f"{_e3(c):>25}" for c in row)
            for i, row in zip(ids.tolist(), np.asarray(coords, float).tolist(), strict=True)]
    out.append("N,R5.3,LOC,       -1,")
    for name, members in (groups or {}).items():
        items: list[int] = []
        m = np.unique(np.asarray(members, dtype=np.int64))
        start = 0
        while start < m.size:  # ranges of consecutive ids: a, -b
            end = start
            while end + 1 < m.size and m[end + 1] == m[end] + 1:
                end += 1
            items.append(int(m[start]))
            if end > start:
                items.append(-int(m[end]))
            start = end + 1
        out.append(f"CMBLOCK,{name},NODE,{len(items):8d}")
        out.append("(8i10)")
        out += ["".join(f"{v:10d}" for v in items[r:r + 8]) for r in range(0, len(items), 8)]
    out.append("FINISH")
    write_text_atomic(path, "\n".join(out) + "\n")
    return Path(path)


def cdb_unit_system(cdb: CdbData) -> str | None:
    """The flexrocket unit system a ``.cdb``'s ``/UNITS`` declares (None: none declared or
    USER); a ModelError for a system flexrocket cannot convert (CGS, uMKS)."""
    if not cdb.units:
        return None
    label = cdb.units.upper()
    known = {lab.upper(): name for lab, name in ANSYS_UNITS.values()}
    if label not in known or label == "USER":
        return None
    if known[label] is None:
        raise ModelError(f"{cdb.path}: /UNITS,{cdb.units} is a system flexrocket cannot "
                         f"convert; pass units= (one of {', '.join(sorted(UNIT_SYSTEMS))})")
    return known[label]


# ============================================================================ FULL
@dataclass(frozen=True)
class FullMatrices:
    """The labelled matrices of a FULL file, every equation (constrained ones too).

    ``K``, ``M``: (neqn × neqn) symmetric CSR in the file's units and the nodal frames;
    constrained equations hold what ANSYS stored (a unit diagonal in K). ``dofs`` (neqn, 2):
    (node id, component 1..6) of each equation; ``constrained`` (neqn,) bool.
    """

    path: Path
    K: sp.csr_matrix
    M: sp.csr_matrix
    dofs: np.ndarray
    constrained: np.ndarray
    header: dict[str, int]
    version: str
    title: str
    units: str | None

    @property
    def neqn(self) -> int:
        return int(self.dofs.shape[0])

    @property
    def constrained_dofs(self) -> np.ndarray:
        return self.dofs[self.constrained]


_FULL_KEYS = {
    "fun04": 0, "neqn": 1, "nmrow": 2, "nmatrx": 3, "kan": 4, "wfmax": 5, "lenbac": 6,
    "numdof": 7, "ntermKl": 8, "ntermKh": 9, "lumpm": 10, "keyuns": 13, "extopt": 14,
    "ptrSTFl": 18, "ptrSTFh": 19, "ntermMh": 21, "ptrENDl": 22, "ptrENDh": 23, "ptrMASl": 26,
    "ptrMASh": 27, "ptrDMPl": 28, "ptrDMPh": 29, "nNodes": 32, "ntermMl": 33, "ptrDOFl": 35,
    "ptrDOFh": 36,
}


class _Words:
    """Fortran records of 4-byte words: ``[n, flags, n words, n]``."""

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            size = path.stat().st_size
        except OSError as exc:
            raise ModelError(f"{path}: cannot read ({exc.strerror or exc})") from exc
        if size < 16:
            raise ModelError(f"{path}: {size} bytes is too short for an ANSYS binary file")
        first = np.fromfile(path, dtype="<i4", count=1)[0]
        if first == 100:
            self.endian = "<"
        elif first.byteswap() == 100:
            self.endian = ">"
        else:
            raise ModelError(f"{path}: not an ANSYS binary file (the first record is not the "
                             "100-word standard header)")
        mapped = np.memmap(path, dtype=f"{self.endian}i4", mode="r", shape=(size // 4,))
        self.w = np.asarray(mapped)  # a plain ndarray view: cheaper indexing
        self.n = self.w.size

    def record(self, pos: int, what: str) -> tuple[np.ndarray, int]:
        """(values, next position) of the record at word ``pos``: int32, float64 or float32."""
        w, n = self.w, self.n
        if pos < 0 or pos + 2 > n:
            raise ModelError(f"{self.path}: {what}: the record at word {pos} lies beyond the end "
                             f"of the file ({n} words): truncated?")
        size = int(w[pos])
        if size < 0 or pos + 3 + size > n:
            raise ModelError(f"{self.path}: {what}: the record at word {pos} declares {size} "
                             f"words, past the end of the file ({n} words): truncated?")
        if int(w[pos + 2 + size]) != size:
            raise ModelError(f"{self.path}: {what}: the record at word {pos} has length {size} "
                             f"but its trailer says {int(w[pos + 2 + size])} (corrupt file)")
        flags = int(w[pos + 1]) & 0xFFFFFFFF
        fb = (flags >> 24) & 0xFF if self.endian == "<" else flags & 0xFF
        bsparse, wsparse, zlib = (fb >> 3) & 1, (fb >> 4) & 1, (fb >> 5) & 1
        prec, is_int = (fb >> 6) & 1, (fb >> 7) & 1
        if zlib:
            raise ModelError(f"{self.path}: {what}: zlib-compressed records are not supported "
                             "(write the file with /FCOMP,FULL,0)")
        dtype = {(1, 0): "i4", (0, 0): "f8", (0, 1): "f4"}.get((is_int, prec))
        if dtype is None:
            raise ModelError(f"{self.path}: {what}: 2-byte integer records are not supported")
        data = np.asarray(w[pos + 2:pos + 2 + size])
        if dtype == "f8" and not (bsparse or wsparse) and size % 2:
            raise ModelError(f"{self.path}: {what}: the double-precision record at word {pos} "
                             f"has an odd length {size} (corrupt file)")
        if bsparse or wsparse:
            vals = self._decompress(data, dtype, bool(bsparse), pos, what)
        else:
            vals = data.view(f"{self.endian}{dtype}") if dtype != "i4" else data
        return np.asarray(vals), pos + size + 3

    def _decompress(self, data: np.ndarray, dtype: str, bsparse: bool, pos: int, what: str):
        step = {"i4": 1, "f8": 2, "f4": 1}[dtype]

        def value(k: int):
            return data[k:k + step].view(f"{self.endian}{dtype}")[0]

        try:
            size = int(data[0])
            out = np.zeros(size, dtype=dtype)
            if bsparse:
                bits = int(data[1]) & 0xFFFFFFFF
                k = 2
                for loc in range(size):
                    if bits >> loc & 1:
                        out[loc] = value(k)
                        k += step
                return out
            n_win, k = int(data[1]), 2
            for _ in range(n_win):
                loc = int(data[k])
                k += 1
                if loc > 0:
                    out[loc] = value(k)
                    k += step
                    continue
                length = int(data[k])
                k += 1
                if length > 0:
                    out[-loc:-loc + length] = data[k:k + step * length].view(
                        f"{self.endian}{dtype}")
                    k += step * length
                else:
                    out[-loc:-loc - length] = value(k)
                    k += step
            return out
        except (IndexError, ValueError) as exc:
            raise ModelError(f"{self.path}: {what}: the compressed record at word {pos} is "
                             f"corrupt ({exc})") from None


def _same_units(a: str, b: str) -> bool:
    ua, ub = UNIT_SYSTEMS.get(a.strip().lower()), UNIT_SYSTEMS.get(b.strip().lower())
    return ua is not None and ub is not None and np.allclose(
        (ua.length, ua.mass, ua.time), (ub.length, ub.mass, ub.time), rtol=1e-12)


def _long(h: dict[str, int], name: str) -> int:
    return (int(h[name + "h"]) << 32) | (int(h[name + "l"]) & 0xFFFFFFFF)


def _text_words(words: np.ndarray) -> str:
    raw = b"".join(int(v).to_bytes(4, "big", signed=True) for v in words)
    return raw.decode("latin-1").strip().strip("\x00").strip()


def read_full_matrices(path: str | Path) -> FullMatrices:
    """Read K, M and the equation labels of an ANSYS FULL file (pure numpy, no extra needed).

    Checked: the file is a FULL file (file number 4) of sparse (symbolic) assembly; record
    lengths and trailers; the DOF per node add up to the number of equations; the number of
    stored terms of K and M equals the header's ``ntermK``/``ntermM``; indices in range.
    """
    path = Path(path)
    f = _Words(path)
    std, pos = f.record(0, "standard header")
    if int(std[0]) != 4:
        raise ModelError(f"{path}: ANSYS binary file number {int(std[0])} is not a FULL file (4)")
    version = _text_words(std[9:10])
    title = _text_words(std[40:60]) if std.size >= 60 else ""
    unit_code = int(std[4]) if std.size > 4 else -1
    hrec, pos = f.record(pos, "FULL header")
    h = {k: int(hrec[i]) if i < hrec.size else 0 for k, i in _FULL_KEYS.items()}
    if h["fun04"] > 0:
        raise ModelError(f"{path}: a frontal-assembly FULL file (fun04 = {h['fun04']}) is not "
                         "supported; write it with the sparse solver (EQSLV,SPARSE)")
    if h["keyuns"]:
        raise ModelError(f"{path}: unsymmetric matrices (keyuns = {h['keyuns']}) are not "
                         "supported")
    end = _long(h, "ptrEND")
    if end > f.n:
        raise ModelError(f"{path}: the FULL header says the file has {end} words, it has {f.n} "
                         "(truncated?)")
    neqn = h["neqn"]
    if neqn <= 0:
        raise ModelError(f"{path}: the FULL header gives {neqn} equations")
    curdof, pos = f.record(pos, "DOF reference record")
    neqv, pos = f.record(pos, "nodal equivalence table")
    numdof = h["numdof"]
    if curdof.size != numdof:
        raise ModelError(f"{path}: the DOF reference record holds {curdof.size} DOF, the header "
                         f"numdof = {numdof}")
    ndof, p2 = f.record(_long(h, "ptrDOF"), "DOF-per-node record")
    const, _ = f.record(p2, "constraint record")
    ndof = ndof.astype(np.int64)
    neqv = neqv.astype(np.int64)
    if ndof.size != neqv.size:
        raise ModelError(f"{path}: {ndof.size} DOF counts for {neqv.size} nodes in the nodal "
                         "equivalence table")
    if int(ndof.sum()) != neqn or const.size < neqn:
        raise ModelError(f"{path}: the DOF per node add up to {int(ndof.sum())} equations and "
                         f"the constraint record holds {const.size}, the header says {neqn}")
    const = const[:neqn].astype(np.int64)
    # Equation e: the j-th DOF of its node; its DOF label from the reference record.
    node_of = np.repeat(neqv, ndof)
    j = np.arange(neqn) - np.repeat(np.cumsum(ndof) - ndof, ndof)
    full_nodes = np.repeat(ndof == numdof, ndof)
    pos_code = np.where(full_nodes, j + 1, np.abs(const))
    if np.any((pos_code < 1) | (pos_code > numdof)):
        e = int(np.nonzero((pos_code < 1) | (pos_code > numdof))[0][0])
        raise ModelError(f"{path}: equation {e + 1} (node {node_of[e]}) has DOF index "
                         f"{pos_code[e]}, outside 1..{numdof}")
    if np.any(full_nodes & (np.abs(const) != j + 1) & (np.abs(const) != curdof[j % numdof])):
        e = int(np.nonzero(full_nodes & (np.abs(const) != j + 1))[0][0])
        raise ModelError(f"{path}: equation {e + 1}: constraint flag {const[e]} does not match "
                         "its DOF position (unknown FULL layout)")
    label = curdof.astype(np.int64)[pos_code - 1]
    if np.any((label < 1) | (label > 6)):
        bad = int(label[(label < 1) | (label > 6)][0])
        raise ModelError(f"{path}: DOF reference number {bad} is not a structural DOF "
                         f"({' '.join(DOF_NAMES)} = 1..6)")
    dofs = np.column_stack([node_of, label])
    constrained = const < 0
    K = _full_matrix(f, _long(h, "ptrSTF"), neqn, _long(h, "ntermK"), "K")
    n_m = (int(h["ntermMh"]) << 32) | (int(h["ntermMl"]) & 0xFFFFFFFF)
    if _long(h, "ptrMAS") == 0 or n_m == 0:
        raise ModelError(f"{path}: the FULL file holds no mass matrix (write it from a modal "
                         "analysis, or with WRFULL after the mass is formed)")
    M = _full_matrix(f, _long(h, "ptrMAS"), neqn, n_m, "M")
    header = {k: v for k, v in h.items() if not k.endswith(("l", "h")) or k == "lumpm"}
    header.update({"ntermK": _long(h, "ntermK"), "ntermM": n_m, "units_code": unit_code})
    units = ANSYS_UNITS.get(unit_code, (None, None))[0]
    return FullMatrices(path=path, K=K, M=M, dofs=dofs, constrained=constrained, header=header,
                        version=version, title=title, units=units)


def _full_columns_fast(f: _Words, ptr: int, neqn: int):
    """Row indices, values and column lengths of the 2·neqn plain (uncompressed) records from
    word ``ptr``, gathered with numpy; None when a record is compressed (the slow path)."""
    w, n = f.w, f.n
    starts = np.empty(2 * neqn, dtype=np.int64)
    sizes = np.empty(2 * neqn, dtype=np.int64)
    pos = ptr
    for k in range(2 * neqn):
        if pos < 0 or pos + 2 > n:
            return None
        size = int(w[pos])
        starts[k], sizes[k] = pos, size
        if size < 0 or pos + 3 + size > n:
            return None
        pos += size + 3
    flags = w[starts + 1].astype(np.int64) & 0xFFFFFFFF
    fb = (flags >> 24) & 0xFF if f.endian == "<" else flags & 0xFF
    want = np.tile([0x80, 0x00], neqn)  # an integer record, then a double one
    if np.any(fb != want) or np.any(w[starts + 2 + sizes] != sizes):
        return None
    isz, vsz = sizes[0::2], sizes[1::2]
    if np.any(vsz != 2 * isz):
        return None

    def gather(first: np.ndarray, count: np.ndarray) -> np.ndarray:
        total = int(count.sum())
        offs = np.repeat(first - np.cumsum(count) + count, count)
        return w[offs + np.arange(total)]

    rows = gather(starts[0::2] + 2, isz)
    vals = gather(starts[1::2] + 2, vsz)
    return rows, np.ascontiguousarray(vals).view(f"{f.endian}f8"), isz


def _full_matrix(f: _Words, ptr: int, neqn: int, nterm: int, name: str) -> sp.csr_matrix:
    fast = _full_columns_fast(f, ptr, neqn)
    if fast is not None:
        r_all, v_all, lens = fast
        rows, vals = [r_all], [v_all]
    else:
        rows, vals, lens = [], [], np.empty(neqn, dtype=np.int64)
        pos = ptr
        for i in range(neqn):
            r, pos = f.record(pos, f"{name} column {i + 1} indices")
            v, pos = f.record(pos, f"{name} column {i + 1} values")
            if r.dtype.kind != "i" or v.dtype.kind != "f" or r.size != v.size:
                raise ModelError(f"{f.path}: {name} column {i + 1}: expected {r.size} row "
                                 f"indices and as many values, found a {r.dtype} and a "
                                 f"{v.size}-value {v.dtype} record (word {pos})")
            rows.append(r)
            vals.append(v)
            lens[i] = r.size
    total = int(lens.sum())
    if total != nterm:
        raise ModelError(f"{f.path}: {name} holds {total} terms, the FULL header says {nterm}")
    r = np.concatenate(rows).astype(np.int64) - 1
    c = np.repeat(np.arange(neqn), lens)
    v = np.concatenate(vals).astype(float)
    if r.size and (r.min() < 0 or r.max() >= neqn):
        raise ModelError(f"{f.path}: {name} has a row index outside 1..{neqn}")
    lo, hi = np.maximum(r, c), np.minimum(r, c)
    A = sp.coo_matrix((v, (lo, hi)), shape=(neqn, neqn)).tocsr()
    if not all_distinct(lo * neqn + hi):
        raise ModelError(f"{f.path}: {name} stores an entry twice (both triangles?)")
    return (A + sp.tril(A, -1).T).tocsr()


def read_full(path: str | Path, *, nodes=None, units: str | None = None) -> FEModel:
    """Build a model from a FULL file and the node coordinates it lacks.

    ``nodes``: a ``.cdb`` (nodal rotations, groups, materials applied), a node table, or
    ``(node_ids, coords)``; required, since the rigid-body fields and the model checks need
    the geometry (:func:`read_full_matrices` returns the labelled matrices alone). DOF
    constrained in ANSYS are dropped and recorded in ``metadata["constrained_dofs"]``.
    ``units`` defaults to the system the FULL header declares when flexrocket knows it.
    Result: SI, basic frame.
    """
    path = Path(path)
    if nodes is None:
        raise ModelError(
            f"{path}: a FULL file holds no node coordinates; give nodes= (a .cdb or a "
            "node,x,y,z table) — the rigid-body fields and the model checks need them "
            "(read_full_matrices() returns the labelled matrices alone)"
        )
    fm = read_full_matrices(path)
    declared = ANSYS_UNITS.get(fm.header["units_code"], (None, None))
    if units is None and declared[0] not in (None, "USER") and declared[1] is None:
        raise ModelError(f"{path}: the FULL file declares /UNITS,{declared[0]}, a system "
                         "flexrocket cannot convert; pass units=")
    nd = load_nodes(nodes, units if units is not None else declared[1])
    if units is None:
        if nd.units and declared[1] and not _same_units(nd.units, declared[1]):
            raise ModelError(f"{path}: the FULL file declares /UNITS,{declared[0]} but "
                             f"{nodes} declares {nd.metadata.get('ansys_units')}; pass units=")
        units = declared[1] or nd.units
    elif declared[1] is not None and not _same_units(units, declared[1]):
        warnings.warn(f"{path}: the FULL file declares /UNITS,{declared[0]} but units="
                      f"{units!r} was given; using {units!r}", stacklevel=2)
    free = ~fm.constrained
    K = fm.K.tocoo()
    M = fm.M.tocoo()
    # Constrained equations: drop their couplings and give K a penalty diagonal, which
    # build_model removes and records as constrained (held) DOF.
    def lower_free(A):
        keep = (A.row >= A.col) & free[A.row] & free[A.col] & (A.data != 0.0)
        return A.row[keep], A.col[keep], A.data[keep]

    kr, kc, kv = lower_free(K)
    ci = np.nonzero(fm.constrained)[0]
    kr, kc = np.concatenate([kr, ci]), np.concatenate([kc, ci])
    kv = np.concatenate([kv, np.full(ci.size, 10 * CONSTRAINED_DIAGONAL)])
    mr, mc, mv = lower_free(M)
    meta = dict(nd.metadata)
    meta.update({"format": "ansys-full", "files": [str(path)], "ansys_version": fm.version,
                 "ansys_title": fm.title, "full_header": fm.header})
    return build_model(
        K=labelled_matrix(kr, kc, kv, fm.dofs, True, "K"),
        M=labelled_matrix(mr, mc, mv, fm.dofs, True, "M"),
        node_ids=nd.node_ids, coords=nd.coords, frames=nd.frames or None, groups=nd.groups,
        element_kinds=nd.element_kinds, units=units, source=str(path), metadata=meta,
    )


def read_full_with_extra(path: str | Path):
    """(dof_ref, K, M) from the optional ``ansys-mapdl-reader`` (``flexrocket[ansys]``), as
    ``load_km(sort=True)`` returns them; a cross-check of :func:`read_full_matrices`."""
    try:
        from ansys.mapdl import reader as pymapdl_reader  # type: ignore[import-not-found]
    except ImportError as exc:
        raise ModelError(
            "reading a FULL file with ansys-mapdl-reader needs the optional extra: "
            "pip install 'flexrocket[ansys]' (flexrocket's own read_full() needs nothing)"
        ) from exc
    return pymapdl_reader.read_binary(str(path)).load_km(sort=True)


# ============================================================================ nodes
@dataclass(frozen=True)
class _Nodes:
    node_ids: np.ndarray
    coords: np.ndarray
    frames: dict[int, np.ndarray]
    groups: dict[str, np.ndarray]
    metadata: dict[str, object]
    element_kinds: dict[str, int]
    units: str | None  # the unit system the source declares (flexrocket name), if any


def load_nodes(source, units: str | None) -> _Nodes:
    """Nodes from a node table, an ANSYS ``.cdb``, or an ``(ids, coords)`` pair.

    ``units`` is the system the caller reads in (None: not named); a length unit in a table
    header must agree with it, and a ``.cdb``'s ``/UNITS`` gives ``_Nodes.units``.
    """
    if isinstance(source, tuple) and len(source) == 2:
        ids, xyz = source
        return _Nodes(np.asarray(ids, dtype=np.int64), np.asarray(xyz, dtype=float), {}, {}, {},
                      {}, None)
    path = Path(source)
    if sniff(path) == "ansys-cdb":
        cdb = read_cdb(path)
        meta = cdb.model_metadata()
        kinds = meta.pop("element_kinds")
        return _Nodes(cdb.node_ids, cdb.coords, cdb.frames, dict(cdb.groups), meta, kinds,
                      cdb_unit_system(cdb))
    table = read_node_table(path)
    check_length_unit(path, table.length_unit, units)
    meta = {"coordinate_unit_in_file": table.length_unit} if table.length_unit else {}
    return _Nodes(table.node_ids, table.coords, {}, {}, meta, {}, None)


# ============================================================================ family
def sniff(path: str | Path) -> str | None:
    """``"ansys-full"`` (binary, file number 4), ``"ansys-cdb"`` (an archive with NBLOCK,
    /PREP7 …), ``"ansys-hbmat"`` (a Harwell-Boeing matrix or an HBMAT ``.mapping`` file), or
    None. Reads only the first few KB."""
    path = Path(path)
    raw = read_head(path)
    if len(raw) >= 16:
        for e in ("<", ">"):
            w = np.frombuffer(raw[:16], dtype=f"{e}i4")
            if w[0] == 100 and w[2] == 4:
                return "ansys-full"
    text = head_text(path)
    if not text:
        return None
    lines = text.splitlines()
    first = next((ln for ln in lines if ln.strip()), "")
    if re.match(r"\s*matrix\s+eqn\s+node\s+dof", first, re.IGNORECASE):
        return "ansys-hbmat"
    if re.search(r"^\s*(NBLOCK|EBLOCK|/PREP7|/COM,\s*ANSYS)", text, re.IGNORECASE | re.M):
        return "ansys-cdb"
    if len(lines) >= 4 and re.fullmatch(r"[RCP][SUHZR][AE]", lines[2][:3].upper()):
        toks = lines[1].split()
        if 4 <= len(toks) <= 5 and all(t.isdigit() for t in toks) and "(" in lines[3]:
            return "ansys-hbmat"
    return None


def read(paths: Sequence[str | Path], *, units: str | None = None) -> FEModel:
    """Read an ANSYS file family given in any order: a ``.full`` file with a ``.cdb`` or node
    table, or HBMAT K and M with their ``.mapping`` file(s) and a ``.cdb`` or node table.

    K vs M of HBMAT files comes from the names (``stif``/``STIF``/``K``…, ``mass``/``MASS``/
    ``M``…) or, failing that, the title line. A missing or ambiguous role is a ModelError.
    """
    full, cdb, hb, maps, tables, unsure = [], [], {"K": [], "M": []}, [], [], []
    for p in map(Path, paths):
        if not p.is_file():
            raise ModelError(f"{p}: no such file")
        kind = sniff(p)
        if kind == "ansys-full":
            full.append(p)
        elif kind == "ansys-cdb":
            cdb.append(p)
        elif kind == "ansys-hbmat":
            first = next((ln for ln in head_text(p).splitlines() if ln.strip()), "")
            if re.match(r"\s*matrix\s+eqn", first, re.IGNORECASE):
                maps.append(p)
                continue
            role = matrix_role(p, [head_text(p).splitlines()[0]])
            (hb[role] if role else unsure).append(p)
        elif head_text(p).lstrip().lower().startswith("%%matrixmarket"):
            raise ModelError(f"{p}: a Matrix Market file (ANSYS *EXPORT MMF?): read it with "
                             "flexrocket.fem.io.matrix_market")
        elif head_text(p).strip():
            tables.append(p)
        else:
            raise ModelError(f"{p}: not an ANSYS file this reader knows (FULL, CDB, HBMAT, "
                             "mapping, node table)")
    names = lambda ps: [q.name for q in ps]  # noqa: E731
    if unsure:
        raise ModelError(f"cannot tell whether HBMAT file(s) {names(unsure)} hold the stiffness "
                         "or the mass: name them with 'stif'/'K' or 'mass'/'M', or call "
                         "read_hbmat(stiffness=..., mass=...)")
    node_sources = cdb + tables
    if len(node_sources) > 1:
        raise ModelError(f"more than one node source: {names(node_sources)}")
    nodes = node_sources[0] if node_sources else None
    if full:
        if len(full) > 1 or hb["K"] or hb["M"]:
            raise ModelError(f"give one FULL file or HBMAT matrices, not {names(full)} "
                             f"{names(hb['K'] + hb['M'])}")
        return read_full(full[0], nodes=nodes, units=units)
    if not (hb["K"] or hb["M"]):
        raise ModelError(f"no matrices among the files given ({names(list(map(Path, paths)))}): "
                         "an ANSYS model needs a .full file or HBMAT K and M")
    for role, what in (("K", "stiffness"), ("M", "mass")):
        if len(hb[role]) != 1:
            raise ModelError(f"expected one HBMAT {what} matrix, found {names(hb[role])}")
    if nodes is None:
        raise ModelError("HBMAT matrices hold no node coordinates: give a .cdb or a node,x,y,z "
                         "table too")
    if not maps:
        raise ModelError("no HBMAT .mapping file (Matrix Eqn  Node  DOF) among the files given")
    k_path, m_path = hb["K"][0], hb["M"][0]
    if len(maps) == 1:
        k_map = m_map = maps[0]
    else:
        by_stem = {q.stem: q for q in maps}
        k_map, m_map = by_stem.get(k_path.stem), by_stem.get(m_path.stem)
        if k_map is None or m_map is None or len(maps) > 2:
            raise ModelError(f"cannot pair the mapping files {names(maps)} with the matrices "
                             f"{k_path.name}, {m_path.name} (same base name expected)")
    return read_hbmat(stiffness=k_path, mass=m_path, mapping=k_map,
                      mass_mapping=None if m_map == k_map else m_map, nodes=nodes, units=units)


def write(model: FEModel, path: str | Path) -> list[Path]:
    """Write the model as HBMAT files ``base_stiff.matrix`` and ``base_mass.matrix``, the
    ``base.mapping`` file and the nodes and groups as ``base.cdb`` (SI, basic frame), each
    atomically. Returns the files written."""
    base = Path(path)
    if base.suffix.lower() in (".matrix", ".mapping", ".cdb", ".hb"):
        base = base.with_suffix("")
    stem = base.name
    return [
        write_hbmat_matrix(base.with_name(f"{stem}_stiff.matrix"), model.K,
                           "flexrocket stiffness matrix K [N/m, N, N*m/rad], SI, basic frame",
                           "STIFF"),
        write_hbmat_matrix(base.with_name(f"{stem}_mass.matrix"), model.M,
                           "flexrocket mass matrix M [kg, kg*m, kg*m^2], SI, basic frame",
                           "MASS"),
        write_hbmat_mapping(base.with_name(f"{stem}.mapping"), model.dofs),
        write_cdb(base.with_name(f"{stem}.cdb"), model.node_ids, model.coords,
                  dict(model.groups), title=str(model.metadata.get("source", ""))),
    ]


write_hbmat = write

__all__ = [
    "FORMATS", "CdbData", "FullMatrices", "HBMatrix", "cdb_unit_system", "nodal_frame",
    "parse_fortran_format", "read", "read_cdb", "read_full", "read_full_matrices",
    "read_full_with_extra", "read_hbmat", "read_hbmat_mapping", "read_hbmat_matrix",
    "sniff", "write", "write_cdb", "write_hbmat", "write_hbmat_mapping",
    "write_hbmat_matrix",
]
