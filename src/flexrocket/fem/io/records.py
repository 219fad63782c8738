"""Number records of the FE files — ``i j value`` (Matrix Market), ``node, dof, node, dof,
value`` (Abaqus), ``node x y z``, Nastran's fixed 16-column fields — proved well formed and
split in one compiled pass (optional: numba, the ``fast`` extra).

`scan_records` checks every line of a body against one grammar, byte by byte: blanks, then
``n_int`` unsigned integers and ``n_real`` reals, separated by blanks or by commas (blanks
around them allowed), then blanks and the line end. `scan_fields` does the same for fixed
columns of given lines. Both return the integers, parsed (exactly: at most 18 digits each),
and the reals' tokens copied one a line (``D`` exponents as ``E``), which fast_matrix_market's
C++ parser then reads, correctly rounded (`numbers.parse_real_lines`): the grammar is checked
here in full, exponent digits included, so nothing can be read short.

They are accelerators with a fallback, never the only path: without numba, with
``FLEXROCKET_NO_JIT`` set, for an input too small to pay (`available`) or at the first byte
that breaks the grammar they return None, and the format's NumPy path (`numbers`), then its
careful parser, which names the line, take over. A large input is scanned in two halves, in
two threads (the compiled loops release the GIL).

numba's import (~0.3 s, once per process; none when the flight kernels already loaded it) and
the loading of the cached machine code are paid back on a large read: an input of `MIN_BYTES`
or more, or of `SMALL_BYTES` once the kernels are loaded (the tables beside a model's
matrices).
"""

from __future__ import annotations

import functools
import importlib.util
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ...jit import jit_disabled

MIN_BYTES = 4 << 20  # smaller bodies: the NumPy path (no numba import for them) …
SMALL_BYTES = 16 << 10  # … unless the kernel is already loaded
SPLIT_BYTES = 1 << 20  # from this size on, two threads scan a half each
MAX_DIGITS = 18  # an unsigned integer of at most 18 digits fits an int64 exactly

_SPACE, _TAB, _CR, _LF, _COMMA = 32, 9, 13, 10, 44
_PLUS, _MINUS, _POINT = 43, 45, 46


def _real_token(u: np.ndarray, i: int, stop: int, fortran_d: bool, reals: np.ndarray,
                out: int) -> int:
    """The end of the real token at ``u[i]`` (before ``stop``), or −1 if none starts there:
    sign? (digits (. digits?)? | . digits) (exponent sign? digits)?, exponent letters
    ``e E`` (and ``d D`` when ``fortran_d``). With ``out`` ≥ 0 the token is copied to
    ``reals[out:]`` with a line end after it: a leading ``+`` dropped (fast_float refuses
    it), the exponent letter as ``E``."""
    if i < stop and u[i] == _PLUS:  # one sign at most
        i += 1
        s = i
    else:
        s = i
        if i < stop and u[i] == _MINUS:
            i += 1
    digits = 0
    while i < stop and 48 <= u[i] <= 57:
        i += 1
        digits += 1
    if i < stop and u[i] == _POINT:
        i += 1
        while i < stop and 48 <= u[i] <= 57:
            i += 1
            digits += 1
    if digits == 0:
        return -1
    mantissa_end = i
    if i < stop and (u[i] == 101 or u[i] == 69 or (fortran_d and (u[i] == 100 or u[i] == 68))):
        i += 1
        if i < stop and (u[i] == _PLUS or u[i] == _MINUS):
            i += 1
        e = i
        while i < stop and 48 <= u[i] <= 57:
            i += 1
        if i == e:
            return -1
    if out >= 0:
        for k in range(s, i):
            reals[out] = u[k]
            out += 1
        if i > mantissa_end:
            reals[out + mantissa_end - i] = 69
        reals[out] = _LF
    return i


def _scan(u: np.ndarray, start: int, stop: int, n_int: int, n_real: int, comma: bool,
          blank_lines: bool, fortran_d: bool, extract: bool, ints: np.ndarray,
          reals: np.ndarray) -> tuple[int, int, int, int, int]:
    """Scan the lines of ``u[start:stop]`` (``stop`` at a line end or the body's end), each
    ``n_int`` integers then ``n_real`` reals, into ``ints`` (rows: lines) and ``reals`` (the
    real tokens, one a line), when ``extract``. Returns (offset of the first byte that breaks
    the grammar, or −1; lines read; bytes of ``reals`` used; smallest and largest integer).
    Blanks are spaces and tabs; a line ends in LF or CRLF (a lone CR, a line break to
    `str.splitlines`, is a fault); a leading ``+`` is dropped (fast_float refuses it)."""
    i = start
    line = 0
    out = 0
    lo = np.int64(1) << 62
    hi = np.int64(-1)
    n_fields = n_int + n_real
    while i < stop:
        while i < stop and (u[i] == _SPACE or u[i] == _TAB):
            i += 1
        if i == stop:
            break
        if u[i] == _CR and i + 1 < stop and u[i + 1] == _LF:  # a CRLF line end
            i += 1
        if u[i] == _LF:
            if not blank_lines:
                return i, line, out, lo, hi
            i += 1
            continue
        for k in range(n_fields):
            if k > 0:  # the separator: blanks, or a comma with blanks around it
                s = i
                while i < stop and (u[i] == _SPACE or u[i] == _TAB):
                    i += 1
                if comma:
                    if i == stop or u[i] != _COMMA:
                        return i, line, out, lo, hi
                    i += 1
                    while i < stop and (u[i] == _SPACE or u[i] == _TAB):
                        i += 1
                elif i == s:
                    return i, line, out, lo, hi
            if k < n_int:  # an unsigned integer
                s = i
                v = 0
                while i < stop and 48 <= u[i] <= 57:
                    v = v * 10 + (u[i] - 48)
                    i += 1
                if i == s or i - s > MAX_DIGITS:
                    return s, line, out, lo, hi
                if extract:
                    ints[line, k] = v
                lo = min(lo, v)
                hi = max(hi, v)
                continue
            s = i
            i = _real_token(u, i, stop, fortran_d, reals, out if extract else -1)
            if i < 0:
                return s, line, out, lo, hi
            if extract:
                out += i - s + 1 - (u[s] == _PLUS)
        while i < stop and (u[i] == _SPACE or u[i] == _TAB):
            i += 1
        if i + 1 < stop and u[i] == _CR and u[i + 1] == _LF:
            i += 1
        if i < stop and u[i] != _LF:
            return i, line, out, lo, hi
        i += 1
        line += 1
    return -1, line, out, lo, hi


UNSIGNED, UNSIGNED_OR_BLANK, REAL = 0, 1, 2  # kinds of fixed fields (`scan_fields`)


def _scan_fields(u: np.ndarray, starts: np.ndarray, lengths: np.ndarray, offsets: np.ndarray,
                 widths: np.ndarray, kinds: np.ndarray, fortran_d: bool, ints: np.ndarray,
                 reals: np.ndarray) -> tuple[int, int]:
    """Fixed fields of the lines at ``starts`` (``lengths`` without their line ends): field
    f spans columns ``offsets[f]`` to ``offsets[f] + widths[f]`` (past the line's end:
    blanks) and holds, between blanks, an unsigned integer (``UNSIGNED``; blank as 0 for
    ``UNSIGNED_OR_BLANK``) into the next column of ``ints``, or a real copied one a line
    into ``reals``. Returns (index of the first line with a fault, or −1; bytes of ``reals``
    used)."""
    out = 0
    for n in range(starts.size):
        first = starts[n]
        line_end = first + lengths[n]
        j = 0
        for f in range(kinds.size):
            i = first + offsets[f]
            stop = min(i + widths[f], line_end)
            while i < stop and u[i] == _SPACE:
                i += 1
            if kinds[f] == REAL:
                s = i
                i = _real_token(u, i, stop, fortran_d, reals, out)
                if i < 0:
                    return n, out
                out += i - s + 1 - (u[s] == _PLUS)
            else:
                s = i
                v = 0
                while i < stop and 48 <= u[i] <= 57:
                    v = v * 10 + (u[i] - 48)
                    i += 1
                if i - s > MAX_DIGITS or (i == s and (kinds[f] == UNSIGNED or i < stop)):
                    return n, out
                ints[n, j] = v
                j += 1
            while i < stop and u[i] == _SPACE:
                i += 1
            if i < stop:
                return n, out
    return -1, out


def _mirror(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray, out_indptr: np.ndarray,
            out_indices: np.ndarray, out_data: np.ndarray) -> int:
    """The full CSR (``out_*``; ``out_indptr`` sized n + 1) of the one triangle a canonical
    CSR matrix stores (sorted rows, no duplicates): every nonzero entry (i, j), and (j, i)
    off the diagonal; explicit zeros dropped. Rows come out sorted: rows are visited in
    order, each receiving its own entries before (a lower triangle) or after (an upper one)
    the mirrored ones, in column order either way. Returns the entries written, or −1 if the
    matrix holds entries on both sides of its diagonal."""
    n = indptr.size - 1
    lower = False
    upper = False
    counts = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        for k in range(indptr[i], indptr[i + 1]):
            if data[k] == 0.0:
                continue
            j = indices[k]
            counts[i + 1] += 1
            if j != i:
                counts[j + 1] += 1
                if j < i:
                    lower = True
                else:
                    upper = True
    if lower and upper:
        return -1
    out_indptr[0] = 0
    for i in range(n):
        out_indptr[i + 1] = out_indptr[i] + counts[i + 1]
    fill = out_indptr[:n].astype(np.int64)
    for i in range(n):
        for k in range(indptr[i], indptr[i + 1]):
            v = data[k]
            if v == 0.0:
                continue
            j = indices[k]
            out_indices[fill[i]] = j
            out_data[fill[i]] = v
            fill[i] += 1
            if j != i:
                out_indices[fill[j]] = i
                out_data[fill[j]] = v
                fill[j] += 1
    return out_indptr[n]


_compiled = None
_compiled_fields = None
_compiled_mirror = None


def _kernel():
    """`_scan` compiled (once per process; the machine code is cached on disk)."""
    global _compiled, _compiled_fields, _compiled_mirror, _real_token
    if _compiled is None:
        import numba

        jit = numba.njit(cache=True, nogil=True, boundscheck=False)
        # The kernels call the compiled token grammar, inlined.
        _real_token = numba.njit(cache=True, nogil=True, boundscheck=False,
                                 inline="always")(_real_token)
        _compiled_fields = jit(_scan_fields)
        _compiled_mirror = jit(_mirror)
        _compiled = jit(_scan)
    return _compiled


def available(nbytes: int) -> bool:
    """Whether a body of ``nbytes`` takes the compiled scan: numba installed and not switched
    off by ``FLEXROCKET_NO_JIT``, and a body of `MIN_BYTES` or more — or of `SMALL_BYTES` or
    more once the kernel is loaded (the tables beside a large model's matrices).

    Parameters
    ----------
    nbytes : int
        Size of the body [bytes].

    Returns
    -------
    bool
        True when the compiled scan is to be used.
    """
    if nbytes < (SMALL_BYTES if _compiled is not None else MIN_BYTES):
        return False
    return not jit_disabled(os.environ) and _numba_installed()


@functools.cache
def _numba_installed() -> bool:
    """Whether numba can be imported (looked up once, without importing it)."""
    return importlib.util.find_spec("numba") is not None


@dataclass(frozen=True)
class Records:
    """The records of a body: ``ints`` (n, n_int) int64, their extremes ``lo`` and ``hi``,
    and ``reals``, the real tokens one a line (text for `numbers.parse_real_lines`)."""

    ints: np.ndarray
    reals: bytes
    lo: int
    hi: int

    @property
    def n(self) -> int:
        return self.ints.shape[0]


def scan_records(body: bytes | memoryview, n_int: int, n_real: int = 1, *,
                 comma: bool = False, blank_lines: bool = False, fortran_d: bool = False,
                 extract: bool = True, force: bool = False) -> Records | None:
    """The records of ``body``, each line ``n_int`` unsigned integers then ``n_real`` reals
    (module docstring), or None: numba missing or switched off, a body too small for the scan
    to pay (`available`; unless ``force``) or any line that breaks the grammar. ``comma``:
    the fields are comma-separated; ``blank_lines``: empty lines are skipped (else a fault);
    ``fortran_d``: ``D``/``d`` exponents too; not ``extract``: the grammar is only checked
    (``ints`` has no columns and ``reals`` is empty; the count and extremes are there).

    Parameters
    ----------
    body : bytes or memoryview
        The lines (LF or CRLF line ends).
    n_int : int
        Unsigned integers (at most `MAX_DIGITS` digits) at the start of each line.
    n_real : int
        Reals after them.
    comma : bool
        Fields are comma-separated (blanks around the commas allowed), else blank-separated.
    blank_lines : bool
        Skip empty lines instead of failing on them.
    fortran_d : bool
        Accept ``D``/``d`` exponents (copied as ``E``).
    extract : bool
        Return the values; False only checks the grammar.
    force : bool
        Scan even a body `available` turns down (numba must still be installed).

    Returns
    -------
    Records or None
        The parsed records, or None (also for an empty body or one without a line).
    """
    u = np.frombuffer(body, dtype=np.uint8)
    if not force and not available(u.size):
        return None
    if not u.size:
        return None
    scan = _kernel()
    cut = _half_way_line_end(u) if u.size >= SPLIT_BYTES else u.size
    halves = [(0, cut), (cut, u.size)] if 0 < cut < u.size else [(0, u.size)]
    shortest = 2 * (n_int + n_real)  # "1 1 1\n": a digit and a separator or line end each

    def run(span: tuple[int, int]):
        start, stop = span
        size = stop - start if extract else 0
        ints = np.empty((size // shortest + 1, n_int if extract else 0), dtype=np.int64)
        reals = np.empty(size + 1, dtype=np.uint8)
        fault, lines, used, lo, hi = scan(u, start, stop, n_int, n_real, comma, blank_lines,
                                          fortran_d, extract, ints, reals)
        if not extract:
            ints = np.empty((lines, 0), dtype=np.int64)
        return fault, ints[:lines], reals[:used], lo, hi

    parts = _each_half(run, halves)
    if any(p[0] >= 0 for p in parts):
        return None
    ints = parts[0][1] if len(parts) == 1 else np.concatenate([p[1] for p in parts])
    if not ints.shape[0]:
        return None
    reals = b"".join(p[2].data for p in parts)
    return Records(ints=ints, reals=reals, lo=int(min(p[3] for p in parts)),
                   hi=int(max(p[4] for p in parts)))


def scan_fields(raw: bytes, starts: np.ndarray, lengths: np.ndarray,
                layout: tuple[tuple[int, int, int], ...], *, fortran_d: bool = False,
                force: bool = False) -> tuple[np.ndarray, bytes] | None:
    """Fixed fields of the lines of ``raw`` at ``starts`` (``lengths`` without line ends):
    ``layout`` holds (first column, width, kind) per field, kinds `UNSIGNED`,
    `UNSIGNED_OR_BLANK` and `REAL`. Returns (the integer fields, (n, k) int64; the reals'
    tokens one a line, for `numbers.parse_real_lines`), or None when the scan is not taken
    (`available`, unless ``force``) or a field is anything else.

    Parameters
    ----------
    raw : bytes
        The text holding the lines.
    starts : ndarray
        Byte offset of each line in ``raw``.
    lengths : ndarray
        Length of each line without its line end [bytes].
    layout : tuple of (int, int, int)
        (0-based first column, width, kind) of each field.
    fortran_d : bool
        Accept ``D``/``d`` exponents (copied as ``E``).
    force : bool
        Scan even an input `available` turns down (numba must still be installed).

    Returns
    -------
    tuple of (ndarray, bytes) or None
        As above, one row of integers per line, or None.
    """
    if not force and not available(len(raw)):
        return None
    _kernel()
    u = np.frombuffer(raw, dtype=np.uint8)
    offsets, widths, kinds = (np.array(c, dtype=np.int64) for c in zip(*layout, strict=True))
    starts = np.asarray(starts, dtype=np.int64)
    lengths = np.asarray(lengths, dtype=np.int64)
    n = starts.size
    ints = np.empty((n, int(np.count_nonzero(kinds != REAL))), dtype=np.int64)
    width_real = int(widths[kinds == REAL].sum()) + int(np.count_nonzero(kinds == REAL))

    def run(span: tuple[int, int]):  # lines a to b into their rows of ints, own reals
        a, b = span
        reals = np.empty((b - a) * width_real + 1, dtype=np.uint8)
        fault, used = _compiled_fields(u, starts[a:b], lengths[a:b], offsets, widths, kinds,
                                       fortran_d, ints[a:b], reals)
        return fault, reals[:used]

    halves = [(0, n // 2), (n // 2, n)] if n * width_real >= SPLIT_BYTES else [(0, n)]
    parts = _each_half(run, halves)
    if any(fault >= 0 for fault, _ in parts):
        return None
    return ints, b"".join(p[1].data for p in parts)


def mirror_triangle(T: sp.csr_matrix, *, force: bool = False) -> sp.csr_matrix | None:
    """The symmetric CSR matrix of the one triangle ``T`` stores (float64, canonical: sorted
    rows, no duplicates), in one compiled pass (`_mirror`) that allocates only the result,
    or None: the kernels are not taken (`available`, unless ``force``), ``T`` is not
    canonical float64 or it holds both triangles.

    Parameters
    ----------
    T : scipy.sparse.csr_matrix
        Square matrix storing one triangle with the diagonal.
    force : bool
        Use the kernel even for a matrix `available` turns down (numba must still be installed).

    Returns
    -------
    scipy.sparse.csr_matrix or None
        Both triangles, sorted rows, explicit zeros dropped; or None.
    """
    if not force and not available(T.data.nbytes):
        return None
    if T.dtype != np.float64 or not T.has_canonical_format:
        return None
    _kernel()
    n = T.shape[0]
    big = max(2 * T.nnz, n + 1) >= np.iinfo(np.int32).max
    idx = np.int64 if big else np.int32
    indptr = np.empty(n + 1, dtype=idx)
    indices = np.empty(2 * T.nnz, dtype=idx)
    data = np.empty(2 * T.nnz)
    nnz = _compiled_mirror(T.indptr, T.indices, T.data, indptr, indices, data)
    if nnz < 0:
        return None
    A = sp.csr_matrix((data[:nnz], indices[:nnz], indptr), shape=T.shape)
    A.has_sorted_indices = True
    return A


def _each_half(run, halves: list[tuple[int, int]]) -> list:
    """``run`` over each of one or two spans, two in two threads (the kernels release the
    GIL)."""
    if len(halves) == 1:
        return [run(halves[0])]
    with ThreadPoolExecutor(2) as pool:
        return list(pool.map(run, halves))


def _half_way_line_end(u: np.ndarray) -> int:
    """Offset just past the first line end at or after the middle of ``u`` (``u.size`` if
    none): where the second half of the scan starts."""
    mid = u.size // 2
    ends = np.flatnonzero(u[mid:mid + 65536] == _LF)
    if ends.size:
        return mid + int(ends[0]) + 1
    found = u[mid:].tobytes().find(b"\n")
    return u.size if found < 0 else mid + found + 1


__all__ = ["MAX_DIGITS", "MIN_BYTES", "Records", "SMALL_BYTES", "SPLIT_BYTES", "available",
           "mirror_triangle", "scan_fields", "scan_records"]
