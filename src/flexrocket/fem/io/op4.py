"""Nastran OUTPUT4 (OP4) matrix files, ASCII and binary, and models built from them.

An OP4 file is a sequence of matrices. Each has a header (NCOL, NROW, form, type, name and,
in ASCII, a Fortran format such as ``1P,5E16.9``) and column records ``ICOL, IROW, NW``
followed by NW words; a record with ICOL = NCOL + 1 ends the matrix.

* Dense storage (IROW > 0): the NW words are the values from row IROW on.
* Sparse storage (IROW = 0): the words are strings of consecutive non-zeros, each led by a
  string header: one word IS = IROW + 65536·(L + 1) (L = words in the string), or, for
  "BIGMAT" matrices (NROW written negative), two words L + 1 and IROW.

Types: 1 real single (1 word a value), 2 real double (2), 3 complex single (2),
4 complex double (4). Binary files are Fortran unformatted sequential records (4-byte
length markers, either byte order; 8-byte markers are accepted too).

:func:`read_op4` returns ``{name: (matrix, form)}``: a ``scipy.sparse.csc_matrix`` for
sparse storage and a numpy array for dense storage (``sparse=True/False`` forces one).
:func:`write_op4` writes ASCII or binary, sparse (optionally BIGMAT) or dense.

An OP4 file has no DOF labels or coordinates, so :func:`read_op4_model` pairs it with the
deck's grids, assuming Nastran's g-set order: grids (and scalar points) by ascending id, six
components per grid.
"""

from __future__ import annotations

import re
import struct
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from ...atomic import atomic_path
from ...errors import ModelError
from ..model import FEModel
from . import nastran_bulk, nastran_cards
from .common import MatrixTriplets

FORMATS = ("nastran-op4",)

DENSE_LIMIT = 40_000_000  # dense-storage matrices larger than this are returned sparse
MAX_STRING_WORDS = 1400  # longest string written (IS must fit an I8 field in ASCII)

_TYPES = {  # type → (numpy dtype, words per value, real dtype)
    1: (np.float32, 1, np.float32),
    2: (np.float64, 2, np.float64),
    3: (np.complex64, 2, np.float32),
    4: (np.complex128, 4, np.float64),
}


def _type_of(dtype) -> int:
    dtype = np.dtype(dtype)
    if dtype == np.float32:
        return 1
    if dtype == np.complex64:
        return 3
    if np.issubdtype(dtype, np.complexfloating):
        return 4
    return 2


class _Collector:
    """Entries of one matrix as they are read."""

    def __init__(self, name, ncol, nrow, form, typ, bigmat, where):
        self.name, self.ncol, self.nrow, self.form, self.typ = name, ncol, nrow, form, typ
        self.bigmat = bigmat
        self.where = where
        self.rows: list[np.ndarray] = []
        self.cols: list[np.ndarray] = []
        self.vals: list[np.ndarray] = []
        self.sparse_records = 0
        self.dense_records = 0

    def add(self, icol: int, irow: int, values: np.ndarray, at: str) -> None:
        n = values.size
        if irow < 1 or irow + n - 1 > self.nrow:
            raise ModelError(
                f"{at}: matrix {self.name} column {icol}: rows {irow}..{irow + n - 1} "
                f"outside 1..{self.nrow}"
            )
        self.rows.append(np.arange(irow - 1, irow - 1 + n))
        self.cols.append(np.full(n, icol - 1))
        self.vals.append(values)

    def check_column(self, icol: int, at: str) -> None:
        if not 1 <= icol <= self.ncol:
            raise ModelError(
                f"{at}: matrix {self.name}: column {icol} outside 1..{self.ncol} (and not "
                f"the closing record {self.ncol + 1})"
            )

    def finish(self, sparse: bool | None):
        dtype = _TYPES[self.typ][0]
        if self.rows:
            r = np.concatenate(self.rows)
            c = np.concatenate(self.cols)
            v = np.concatenate(self.vals).astype(dtype)
        else:
            r = c = np.zeros(0, dtype=np.int64)
            v = np.zeros(0, dtype=dtype)
        shape = (self.nrow, self.ncol)
        if sparse is None:
            sparse = self.sparse_records > 0 or self.dense_records == 0 or (
                self.nrow * self.ncol > DENSE_LIMIT)
        if sparse:
            a = sp.csc_matrix((v, (r, c)), shape=shape, dtype=dtype)
            a.sum_duplicates()
            a.eliminate_zeros()
            return a
        a = np.zeros(shape, dtype=dtype)
        np.add.at(a, (r, c), v)
        return a


# -------------------------------------------------------------------------------- ASCII
_HEADER_RE = re.compile(r"\s*(\d+)\s+(-?\d+)\s+(\d+)\s+(\d+)\s*(\S.*)$")
_FORMAT_RE = re.compile(r"(?:\d+P\s*,\s*)?(\d+)\s*[ED]\s*(\d+)\s*\.\s*(\d+)", re.I)


def _ascii_header(line: str, at: str):
    """(ncol, nrow, form, type, name, per_line, width) of an ASCII matrix header."""
    try:
        nums = [int(line[8 * k:8 * k + 8]) for k in range(4)]
        name = line[32:40].strip()
        fmt = line[40:].strip()
    except ValueError:
        m = _HEADER_RE.match(line)
        if not m:
            raise ModelError(f"{at}: not an OP4 matrix header: {line.strip()[:60]!r}") from None
        nums = [int(m.group(k)) for k in range(1, 5)]
        rest = m.group(5).split()
        name, fmt = rest[0], " ".join(rest[1:])
    f = _FORMAT_RE.search(fmt)
    if not f or not name:
        raise ModelError(
            f"{at}: OP4 header without a matrix name and Fortran format (like 1P,5E16.9): "
            f"{line.strip()[:60]!r}"
        )
    ncol, nrow, form, typ = nums
    if typ not in _TYPES:
        raise ModelError(f"{at}: matrix {name}: type {typ} is not 1-4")
    if nrow == 0 and ncol > 0:
        raise ModelError(f"{at}: matrix {name}: NROW is 0")
    return ncol, nrow, form, typ, name, int(f.group(1)), int(f.group(2))


def _ints(line: str, n: int, at: str) -> list[int]:
    parts = line.split()
    if len(parts) != n:
        parts = [line[8 * k:8 * k + 8] for k in range(n)]
    try:
        out = [int(p) for p in parts]
    except ValueError:
        raise ModelError(f"{at}: expected {n} integer(s), got {line.strip()[:60]!r}") from None
    if len(out) != n:
        raise ModelError(f"{at}: expected {n} integer(s), got {line.strip()[:60]!r}")
    return out


def _fortran_real(s: str) -> float:
    try:
        return float(s)
    except ValueError:
        return nastran_cards.parse_real(s)  # 1.0-100: Fortran drops the E of 3-digit exponents


def _read_ascii(path: Path, names, sparse) -> dict:
    lines = path.read_bytes().decode("latin-1").splitlines()
    fname = path.name
    n_lines = len(lines)
    i = 0
    out = {}

    def numbers(count: int, per: int, width: int) -> np.ndarray:
        nonlocal i
        vals = np.empty(count)
        k = 0
        while k < count:
            if i >= n_lines:
                raise ModelError(f"{fname}: the file ends inside a matrix (truncated?)")
            s = lines[i]
            take = min(per, count - k)
            if len(s.rstrip()) < take * width - (width - 1):
                raise ModelError(
                    f"{fname} line {i + 1}: expected {take} value(s) of {width} columns, "
                    f"got {s.strip()[:60]!r}"
                )
            for q in range(take):
                field = s[q * width:(q + 1) * width]
                try:
                    vals[k + q] = _fortran_real(field)
                except ValueError:
                    raise ModelError(
                        f"{fname} line {i + 1}: value {q + 1}: expected a real, got "
                        f"{field.strip()!r}"
                    ) from None
            k += take
            i += 1
        return vals

    while i < n_lines:
        if not lines[i].strip():
            i += 1
            continue
        at = f"{fname} line {i + 1}"
        ncol, nrow, form, typ, name, per, width = _ascii_header(lines[i], at)
        i += 1
        bigmat = nrow < 0
        nrow = abs(nrow)
        dtype, wpv, _ = _TYPES[typ]
        cplx = typ in (3, 4)
        dbl = typ in (2, 4)  # 2 words a printed number
        col = _Collector(name, ncol, nrow, form, typ, bigmat, at)

        def values_of(words: int, where: str, wpv=wpv, dbl=dbl, cplx=cplx, per=per,
                      width=width) -> np.ndarray:
            if words % wpv:
                raise ModelError(f"{where}: {words} words is not a whole number of values")
            nums = numbers(words // (2 if dbl else 1), per, width)
            return nums[0::2] + 1j * nums[1::2] if cplx else nums

        while True:
            if i >= n_lines:
                raise ModelError(
                    f"{fname}: matrix {name} ends before its closing record (column "
                    f"{ncol + 1}): the file is truncated"
                )
            at = f"{fname} line {i + 1}"
            icol, irow, nw = _ints(lines[i], 3, at)
            i += 1
            if icol == ncol + 1:  # closing record, with one dummy value
                if i < n_lines and lines[i].strip() and not _HEADER_RE.match(lines[i]) and (
                        "E" in lines[i].upper() or "." in lines[i]):
                    i += 1
                break
            col.check_column(icol, at)
            if irow > 0:
                col.dense_records += 1
                col.add(icol, irow, values_of(nw, at), at)
                continue
            col.sparse_records += 1
            used = 0
            while used < nw:
                if i >= n_lines:
                    raise ModelError(f"{fname}: the file ends inside matrix {name} (truncated)")
                at = f"{fname} line {i + 1}"
                if bigmat:
                    lw, r0 = _ints(lines[i], 2, at)
                    words, used = lw - 1, used + 2
                else:
                    (is_,) = _ints(lines[i], 1, at)
                    words = is_ // 65536 - 1
                    r0 = is_ - 65536 * (words + 1)
                    used += 1
                i += 1
                if words <= 0 or used + words > nw:
                    raise ModelError(
                        f"{at}: matrix {name} column {icol}: string of {words} words does not "
                        f"fit the column's {nw}"
                    )
                col.add(icol, r0, values_of(words, at), at)
                used += words
        if names is None or name in names:
            out[name] = (col.finish(sparse), form)
    return out


# ------------------------------------------------------------------------------- binary
def _binary_layout(head: bytes) -> tuple[str, int] | None:
    """(byte order, marker size) if ``head`` starts like a binary OP4 file."""
    if len(head) >= 8:
        for endian in "<>":
            if struct.unpack(endian + "i", head[:4])[0] == 24:
                return endian, 4
            if struct.unpack(endian + "q", head[:8])[0] == 24:
                return endian, 8
    return None


def _read_binary(path: Path, names, sparse) -> dict:
    data = path.read_bytes()
    fname = path.name
    layout = _binary_layout(data[:8])
    if layout is None:
        raise ModelError(f"{fname}: not a binary OP4 file (no 24-byte header record)")
    endian, ms = layout
    mfmt = endian + ("i" if ms == 4 else "q")
    size = len(data)
    pos = 0

    def record() -> tuple[bytes, int]:
        nonlocal pos
        start = pos
        if pos + ms > size:
            raise ModelError(f"{fname} byte {pos}: the file ends inside a record (truncated)")
        (n,) = struct.unpack_from(mfmt, data, pos)
        end = pos + ms + n
        if n < 0 or end + ms > size:
            raise ModelError(
                f"{fname} byte {pos}: record of {n} bytes runs past the end of the file "
                "(truncated?)"
            )
        (n2,) = struct.unpack_from(mfmt, data, end)
        if n2 != n:
            raise ModelError(
                f"{fname} byte {pos}: record length markers disagree ({n} and {n2}): not a "
                "Fortran unformatted OP4 file, or damaged"
            )
        pos = end + ms
        return data[start + ms:end], start

    i4 = np.dtype(endian + "i4")
    out = {}
    while pos < size:
        head, at_byte = record()
        if len(head) < 24:
            raise ModelError(f"{fname} byte {at_byte}: expected a matrix header record")
        ncol, nrow, form, typ = struct.unpack_from(endian + "4i", head, 0)
        name = head[16:].decode("latin-1").strip(" \0")
        if typ not in _TYPES:
            raise ModelError(f"{fname} byte {at_byte}: matrix {name!r}: type {typ} is not 1-4")
        bigmat = nrow < 0
        nrow = abs(nrow)
        dtype, wpv, real = _TYPES[typ]
        vdt = np.dtype(dtype).newbyteorder(endian)
        col = _Collector(name, ncol, nrow, form, typ, bigmat, f"{fname} byte {at_byte}")
        while True:
            if pos >= size:
                raise ModelError(
                    f"{fname}: matrix {name} ends before its closing record (column "
                    f"{ncol + 1}): the file is truncated"
                )
            rec, at_byte = record()
            at = f"{fname} byte {at_byte}"
            if len(rec) < 12:
                raise ModelError(f"{at}: matrix {name}: column record of {len(rec)} bytes")
            icol, irow, nw = struct.unpack_from(endian + "3i", rec, 0)
            if icol == ncol + 1:  # closing record
                break
            col.check_column(icol, at)
            body = rec[12:]
            if len(body) != 4 * nw:
                raise ModelError(
                    f"{at}: matrix {name} column {icol}: NW = {nw} words but the record "
                    f"holds {len(body) // 4}"
                )
            if irow > 0:
                col.dense_records += 1
                if nw % wpv:
                    raise ModelError(f"{at}: {nw} words is not a whole number of values")
                col.add(icol, irow, np.frombuffer(body, dtype=vdt).astype(dtype), at)
                continue
            col.sparse_records += 1
            words_all = np.frombuffer(body, dtype=i4)
            k = 0
            while k < nw:
                if bigmat:
                    if k + 2 > nw:
                        raise ModelError(f"{at}: matrix {name}: string header cut short")
                    words, r0 = int(words_all[k]) - 1, int(words_all[k + 1])
                    k += 2
                else:
                    is_ = int(words_all[k])
                    words = is_ // 65536 - 1
                    r0 = is_ - 65536 * (words + 1)
                    k += 1
                if words <= 0 or k + words > nw or words % wpv:
                    raise ModelError(
                        f"{at}: matrix {name} column {icol}: string of {words} words does not "
                        f"fit the record's {nw}"
                    )
                vals = np.frombuffer(body[4 * k:4 * (k + words)], dtype=vdt).astype(dtype)
                col.add(icol, r0, vals, at)
                k += words
        if names is None or name in names:
            out[name] = (col.finish(sparse), form)
    return out


# --------------------------------------------------------------------------- public read
def is_binary(path: str | Path) -> bool:
    """Whether ``path`` starts with a binary OP4 header record (24 bytes, either byte order).

    Parameters
    ----------
    path : str or Path
        The file (must be readable: an `OSError` otherwise).

    Returns
    -------
    bool
        True for a binary OP4 file, False for anything else (ASCII OP4 among them).
    """
    with open(path, "rb") as fh:
        return _binary_layout(fh.read(8)) is not None


def read_op4(path: str | Path, names: Sequence[str] | None = None, *,
             sparse: bool | None = None) -> dict[str, tuple[object, int]]:
    """``{name: (matrix, form)}`` of an OP4 file (ASCII or binary, told by its content).

    ``sparse``: None returns sparse storage as ``csc_matrix`` and dense storage as a numpy
    array; True/False forces one. ``names`` keeps only those matrices (case-sensitive).

    Parameters
    ----------
    path : str or Path
        The OP4 file.
    names : sequence of str, optional
        Matrix names to keep; None: all.
    sparse : bool, optional
        Force sparse (True) or dense (False) results; None: by storage (a dense matrix of
        more than `DENSE_LIMIT` entries, or one with no column records, comes back sparse).

    Returns
    -------
    dict of str to tuple
        Name → (``scipy.sparse.csc_matrix`` or ndarray of the file's type's dtype, form).

    Raises
    ------
    ModelError
        For a missing or malformed file, or a wanted name that is missing.
    """
    path = Path(path)
    if not path.is_file():
        raise ModelError(f"{path}: no such file")
    wanted = None if names is None else set(names)
    out = (_read_binary if is_binary(path) else _read_ascii)(path, wanted, sparse)
    if wanted is not None and wanted - set(out):
        raise ModelError(
            f"{path.name}: no matrix {', '.join(sorted(wanted - set(out)))}; it has "
            f"{', '.join(out) or 'none'}"
        )
    return out


# -------------------------------------------------------------------------------- write
def _fmt_e(x: float, width: int, digits: int) -> str:
    s = f"{x:{width}.{digits}E}"
    if len(s) > width:  # 3-digit exponent: drop the E, as Fortran does
        s = s.replace("E", "")
    return s


def _strings(rows: np.ndarray, max_values: int) -> list[tuple[int, int]]:
    """(start, end) index runs of consecutive rows, at most ``max_values`` long."""
    if rows.size == 0:
        return []
    brk = np.nonzero(np.diff(rows) != 1)[0] + 1
    starts = np.concatenate([[0], brk])
    ends = np.concatenate([brk, [rows.size]])
    out = []
    for s, e in zip(starts.tolist(), ends.tolist(), strict=True):
        for a in range(s, e, max_values):
            out.append((a, min(a + max_values, e)))
    return out


def _ascii_numbers(text: list[str], vals: np.ndarray, typ: int, per: int, width: int,
                   digits: int) -> None:
    flat = np.column_stack([vals.real, vals.imag]).ravel() if typ in (3, 4) else vals
    for k in range(0, flat.size, per):
        text.append("".join(_fmt_e(float(x), width, digits) for x in flat[k:k + per]))


def write_op4(
    path: str | Path, matrices: Mapping[str, object], *, binary: bool = False,
    sparse: bool = True, bigmat: bool | None = None, endian: str = "<",
) -> Path:
    """Write ``matrices`` (name → matrix or (matrix, form)) to an OP4 file, atomically.

    ``binary``: Fortran unformatted (``endian`` '<' or '>') instead of ASCII. ``sparse``:
    sparse (string) storage, else dense columns. ``bigmat``: the BIGMAT string headers
    (default: when NROW > 65535). The type follows the dtype (float32 → 1, float64 → 2,
    complex64 → 3, complex128 → 4); the form, if not given, is 6 for a symmetric square
    matrix, 1 for another square one, 2 otherwise.

    Parameters
    ----------
    path : str or Path
        The output file.
    matrices : Mapping[str, object]
        Name (1–8 characters) → matrix (array or sparse), or (matrix, form).
    binary : bool
        Write Fortran unformatted records (4-byte markers) instead of ASCII.
    sparse : bool
        String (sparse) storage; False: dense columns (from each column's first to last
        nonzero).
    bigmat : bool, optional
        BIGMAT string headers (sparse storage only); None: when NROW > 65535.
    endian : str
        Byte order of a binary file, ``"<"`` or ``">"``.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    ValueError
        For another ``endian``.
    ModelError
        For a name that is empty or longer than 8 characters.
    """
    if endian not in "<>" or len(endian) != 1:
        raise ValueError("endian must be '<' or '>'")
    chunks: list[bytes] = []
    text: list[str] = []

    def rec(payload: bytes) -> None:
        n = struct.pack(endian + "i", len(payload))
        chunks.append(n + payload + n)

    for name, item in matrices.items():
        mat, form = item if isinstance(item, tuple) else (item, None)
        if len(name) > 8 or not name:
            raise ModelError(f"OP4 matrix name {name!r} must be 1-8 characters")
        a = sp.csc_matrix(mat)
        nrow, ncol = a.shape
        typ = _type_of(a.dtype)
        dtype, wpv, real = _TYPES[typ]
        a = a.astype(dtype)
        a.sum_duplicates()
        a.sort_indices()
        if form is None:
            sym = nrow == ncol and (a.nnz == 0 or abs(a - a.T).max() <= 0)
            form = 6 if sym else (1 if nrow == ncol else 2)
        big = (nrow > 65535) if bigmat is None else bool(bigmat)
        if not sparse:
            big = False
        hdr_nrow = -nrow if big and sparse else nrow
        dbl = typ in (2, 4)
        width, digits, per = (23, 16, 3) if dbl else (16, 9, 5)
        if binary:
            rec(struct.pack(endian + "4i", ncol, hdr_nrow, form, typ)
                + f"{name:<8}".encode("ascii"))
        else:
            text.append(f"{ncol:8d}{hdr_nrow:8d}{form:8d}{typ:8d}{name:<8}1P,{per}E{width}."
                        f"{digits}")
        vdt = np.dtype(dtype).newbyteorder(endian)
        fmt = (typ, per, width, digits)

        for j in range(ncol):
            lo, hi = a.indptr[j], a.indptr[j + 1]
            rows = a.indices[lo:hi]
            vals = a.data[lo:hi]
            nz = vals != 0
            rows, vals = rows[nz], vals[nz]
            if rows.size == 0:
                continue
            if not sparse:
                r0, r1 = int(rows[0]), int(rows[-1])
                full = np.zeros(r1 - r0 + 1, dtype=dtype)
                full[rows - r0] = vals
                nw = full.size * wpv
                if binary:
                    rec(struct.pack(endian + "3i", j + 1, r0 + 1, nw)
                        + full.astype(vdt).tobytes())
                else:
                    text.append(f"{j + 1:8d}{r0 + 1:8d}{nw:8d}")
                    _ascii_numbers(text, full, *fmt)
                continue
            runs = _strings(rows, MAX_STRING_WORDS // wpv)
            hw = 2 if big else 1
            nw = sum(hw + (e - s) * wpv for s, e in runs)
            if binary:
                body = [struct.pack(endian + "3i", j + 1, 0, nw)]
                for s, e in runs:
                    words = (e - s) * wpv
                    if big:
                        body.append(struct.pack(endian + "2i", words + 1, int(rows[s]) + 1))
                    else:
                        body.append(struct.pack(endian + "i",
                                                int(rows[s]) + 1 + 65536 * (words + 1)))
                    body.append(vals[s:e].astype(vdt).tobytes())
                rec(b"".join(body))
            else:
                text.append(f"{j + 1:8d}{0:8d}{nw:8d}")
                for s, e in runs:
                    words = (e - s) * wpv
                    if big:
                        text.append(f"{words + 1:8d}{int(rows[s]) + 1:8d}")
                    else:
                        text.append(f"{int(rows[s]) + 1 + 65536 * (words + 1):8d}")
                    _ascii_numbers(text, vals[s:e], *fmt)
        # closing record: column NCOL + 1, one dummy value
        if binary:
            one = np.ones(1, dtype=np.dtype(real).newbyteorder(endian)).tobytes()
            rec(struct.pack(endian + "3i", ncol + 1, 1, wpv // (2 if typ in (3, 4) else 1))
                + one)
        else:
            text.append(f"{ncol + 1:8d}{1:8d}{1:8d}")
            text.append(_fmt_e(1.0, width, digits))
    path = Path(path)
    with atomic_path(path) as tmp:
        if binary:
            tmp.write_bytes(b"".join(chunks))
        else:
            tmp.write_text("\n".join(text) + "\n", encoding="ascii")
    return path


# ------------------------------------------------------------------------------ models
def _bulk_of(grids, source: str) -> nastran_bulk.NastranBulk:
    if isinstance(grids, nastran_bulk.NastranBulk):
        return grids
    if isinstance(grids, (str, Path)):
        return nastran_bulk.read_bdf_grids(grids)
    if isinstance(grids, Mapping):
        ids = np.array(list(grids.keys()), dtype=np.int64)
        xyz = np.array([grids[k] for k in grids], dtype=float).reshape(-1, 3)
        return nastran_bulk.NastranBulk.from_table(ids, xyz)
    if isinstance(grids, tuple) and len(grids) == 2:
        return nastran_bulk.NastranBulk.from_table(*grids)
    arr = np.asarray(grids, dtype=float)
    if arr.ndim == 2 and arr.shape[1] == 4:
        return nastran_bulk.NastranBulk.from_table(arr[:, 0].astype(np.int64), arr[:, 1:])
    raise ModelError(
        f"{source}: grids must be a bulk-data path, a NastranBulk, (ids, coords), an "
        "(n, 4) table [id, x, y, z] or a mapping id → (x, y, z)"
    )


class _DefaultName(str):
    """A matrix name left at its default, told apart from the same name given explicitly."""


_DEFAULT_STIFFNESS, _DEFAULT_MASS = _DefaultName("KGG"), _DefaultName("MGG")


def read_op4_model(
    op4_path: str | Path, *, stiffness: str | None = _DEFAULT_STIFFNESS,
    mass: str | None = _DEFAULT_MASS, grids, units: str | None = None,
    metadata: Mapping[str, object] | None = None,
) -> FEModel:
    """An `FEModel` from g-set stiffness and mass matrices in an OP4 file and the grids.

    ``grids``: the bulk-data deck (path or `NastranBulk`) or a node table ((ids, coords),
    (n, 4) [id, x, y, z] or {id: xyz}). The matrices must be in Nastran's g-set order —
    grids (and SPOINTs) by ascending id × six components, in each grid's CD frame. DOF with
    no stiffness and no mass (e.g. rotations of solid grids) and DOF held by PS/SPC are
    dropped; massless DOF are condensed. The matrices: KGG/MGG by default (else the file's
    one pair); one name given, its partner with it (``stiffness="KAA"``: MAA).

    Parameters
    ----------
    op4_path : str or Path
        The OP4 file.
    stiffness, mass : str, optional
        Matrix names (any case). One given and the other not (left out or None): the other
        follows by swapping the leading K/M (KAA → MAA, MAAX → KAAX). Both None: the first
        of KAAX/MAAX, KGG/MGG, KAA/MAA, … present, else the file's single K<x>/M<x> pair.
        Left out: KGG/MGG, or the choice of both None when the file lacks them.
    grids : str, Path, NastranBulk, tuple, ndarray or Mapping
        The grids, as above (a table's coordinates in basic, CD = basic).
    units : str, optional
        The files' unit system name; None: SI.
    metadata : Mapping[str, object], optional
        Further metadata for the model.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame.

    Raises
    ------
    ModelError
        For no K/M pair, a complex matrix, a size other than the grids' g-set, or bad grids.
    """
    op4_path = Path(op4_path)
    mats = read_op4(op4_path, sparse=True)
    given_k = stiffness is not None and not isinstance(stiffness, _DefaultName)
    given_m = mass is not None and not isinstance(mass, _DefaultName)
    names = list(mats)
    if given_k or given_m:  # one not given follows the other (pick_matrices swaps K/M)
        kname, mname = nastran_bulk.pick_matrices(names, stiffness if given_k else None,
                                                  mass if given_m else None, op4_path.name)
    elif stiffness is None and mass is None:
        kname, mname = nastran_bulk.pick_matrices(names, None, None, op4_path.name)
    else:  # left out: KGG/MGG, else the file's pair
        try:
            kname, mname = nastran_bulk.pick_matrices(names, "KGG", "MGG", op4_path.name)
        except ModelError:
            kname, mname = nastran_bulk.pick_matrices(names, None, None, op4_path.name)
    bulk = _bulk_of(grids, op4_path.name)
    labels = bulk.gset_labels()
    n = labels.shape[0]
    (K, kform), (M, mform) = mats[kname], mats[mname]
    for nm, a in ((kname, K), (mname, M)):
        if np.iscomplexobj(a.data):
            raise ModelError(f"{op4_path.name}: {nm} is complex; K and M must be real")
        if a.shape != (n, n):
            sp_note = f" and {bulk.spoints.size} scalar points" if bulk.spoints.size else ""
            hint = ""
            if a.shape[0] == a.shape[1] and bulk.n_grids and a.shape[0] % bulk.n_grids == 0:
                hint = (f" ({a.shape[0] // bulk.n_grids} per grid: not a g-set matrix? a-set "
                        "or f-set matrices need their DOF list — use a DMIG punch)")
            raise ModelError(
                f"{op4_path.name}: {nm} is {a.shape[0]}×{a.shape[1]} but {bulk.source} defines "
                f"{bulk.n_grids} grids{sp_note}, a g-set of {n} DOF (grids by ascending id × "
                f"6 components): the sizes do not agree{hint}"
            )
    K = sp.csr_matrix(K, dtype=float)
    M = sp.csr_matrix(M, dtype=float)
    # DOF that carry neither stiffness nor mass do not exist in the model.
    used = (abs(K).sum(axis=1).A1 + abs(K).sum(axis=0).A1 + abs(M).sum(axis=1).A1
            + abs(M).sum(axis=0).A1) > 0
    keep = np.nonzero(used)[0]
    Kk, Mk = K[keep][:, keep].tocoo(), M[keep][:, keep].tocoo()
    lab = labels[keep]
    meta = {
        "source": f"{op4_path.name} + {bulk.source}",
        "format": "nastran-op4",
        "nastran_matrices": {"stiffness": kname, "mass": mname},
        **dict(metadata or {}),
    }
    return nastran_bulk.model_from_bulk(
        MatrixTriplets(lab[Kk.row], lab[Kk.col], Kk.data, symmetric=kform == 6, name=kname),
        MatrixTriplets(lab[Mk.row], lab[Mk.col], Mk.data, symmetric=mform == 6, name=mname),
        bulk, units=units, source=str(meta["source"]), metadata=meta,
    )


def gset_matrices(model: FEModel) -> tuple[sp.csr_matrix, sp.csr_matrix, np.ndarray]:
    """(K, M, labels) of ``model`` expanded to the g-set (node ids ascending × 6
    components); DOF the model lacks get zero rows and columns.

    Parameters
    ----------
    model : fem.model.FEModel
        The model.

    Returns
    -------
    K : scipy.sparse.csr_matrix
        (6 n_nodes × 6 n_nodes) stiffness, SI.
    M : scipy.sparse.csr_matrix
        (6 n_nodes × 6 n_nodes) mass, SI.
    labels : ndarray
        (6 n_nodes, 2) (node id, component 1..6) of the rows.
    """
    ids = np.sort(model.node_ids)
    labels = np.column_stack([np.repeat(ids, 6), np.tile(np.arange(1, 7), ids.size)])
    pos = np.searchsorted(ids, model.dofs[:, 0]) * 6 + model.dofs[:, 1] - 1
    n = labels.shape[0]
    P = sp.csr_matrix((np.ones(model.n_dof), (pos, np.arange(model.n_dof))),
                      shape=(n, model.n_dof))
    return (P @ model.K @ P.T).tocsr(), (P @ model.M @ P.T).tocsr(), labels


def write(model: FEModel, path: str | Path, *, binary: bool = False) -> list[Path]:
    """Write ``model`` as KGG and MGG (g-set order, form 6) to the OP4 file ``path`` and its
    grids to a bulk-data file beside it (``.bdf``). Returns [op4, bdf].

    Parameters
    ----------
    model : fem.model.FEModel
        The model (SI, basic frame).
    path : str or Path
        The OP4 file; its suffix must not be ``.bdf``.
    binary : bool
        Write a binary OP4 file instead of ASCII.

    Returns
    -------
    list of Path
        The OP4 and the bulk-data file.
    """
    path = Path(path)
    bdf = path.with_suffix(".bdf")
    if bdf == path:
        raise ModelError(f"{path}: give the OP4 file a suffix other than .bdf")
    K, M, _ = gset_matrices(model)
    write_op4(path, {"KGG": (K, 6), "MGG": (M, 6)}, binary=binary)
    nastran_cards.write_bdf(model, bdf, matrices=f"KGG (stiffness), MGG (mass) in {path.name}, "
                           "g-set order (grids by ascending id, 6 components each)")
    return [path, bdf]


# ----------------------------------------------------------------------------- family
_ASCII_SNIFF_RE = re.compile(
    r"\A\s*\d+\s+-?\d+\s+\d+\s+[1-4]\s*\S.*?\d+\s*[ED]\s*\d+\s*\.\s*\d+", re.I)


def sniff(path: str | Path) -> str | None:
    """``nastran-op4`` if ``path`` starts like an OP4 file (binary or ASCII), else None.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    str or None
        ``"nastran-op4"`` or None.
    """
    try:
        with open(path, "rb") as fh:
            head = fh.read(4096)
    except OSError:
        return None
    layout = _binary_layout(head)
    if layout is not None:
        endian, ms = layout
        if len(head) >= ms + 24:
            ncol, nrow, form, typ = struct.unpack_from(endian + "4i", head, ms)
            name = head[ms + 16:ms + 24]
            if ncol >= 0 and typ in _TYPES and 1 <= form <= 9 and name[:1].isalnum():
                return "nastran-op4"
        return None
    if b"\0" in head:
        return None
    first = head.decode("latin-1").split("\n", 1)[0]
    return "nastran-op4" if _ASCII_SNIFF_RE.match(first) else None


def read(paths: Sequence[str | Path] | str | Path, *, units: str | None = None) -> FEModel:
    """A model from an OP4 file and the bulk-data deck with its grids (roles by content).

    Parameters
    ----------
    paths : sequence of str or Path, or str or Path
        The files: one OP4 file and one bulk-data deck (a DMIG punch or an f06 file among
        them is an error: the ``nastran`` format reads those, with an OP4 file or without).
    units : str, optional
        The files' unit system name; None: SI.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame.

    Raises
    ------
    ModelError
        For an unknown file, a DMIG punch or f06 file, or not exactly one OP4 file and one
        deck.
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    op4s, bdfs = [], []
    for p in map(Path, paths):
        if sniff(p):
            op4s.append(p)
            continue
        kind = nastran_bulk.sniff(p)
        if kind == "nastran-bdf":
            bdfs.append(p)
        elif kind is None:
            raise ModelError(f"{p}: neither an OP4 file nor a Nastran bulk-data deck")
        else:
            what = "a DMIG punch" if kind == "nastran-dmig" else "an f06 file"
            raise ModelError(
                f"{p}: {what}, which the OP4 reader does not use: it takes one OP4 file and "
                "one bulk-data deck (read DMIG punches and f06 eigenvalues with the nastran "
                "format)"
            )
    if len(op4s) != 1:
        raise ModelError(f"expected one OP4 file, got {len(op4s)}: {', '.join(map(str, op4s))}")
    if len(bdfs) != 1:
        raise ModelError(
            f"{op4s[0]}: an OP4 file holds no grids; give one bulk-data deck with it "
            f"(got {len(bdfs)})"
        )
    return read_op4_model(op4s[0], stiffness=None, mass=None, grids=bdfs[0], units=units)


__all__ = ["DENSE_LIMIT", "FORMATS", "MAX_STRING_WORDS", "gset_matrices", "is_binary", "read",
           "read_op4", "read_op4_model", "sniff", "write", "write_op4"]
