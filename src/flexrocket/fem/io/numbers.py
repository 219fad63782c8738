"""Bulk numbers of a text, read by fast_matrix_market's C++ parser — only when every token is
provably read whole.

The FE formats' fast paths hand blocks of white-space separated numbers to a C parser, which
is 5–8× faster than NumPy's (``np.fromstring``, ``np.loadtxt``, ``astype``) but reads some
malformed tokens *short* without a word: ``1.5.3`` as 1.5, Fortran's ``1.5-03`` as 1.5,
``1e5e3`` as 1e5. So a block is parsed only after its *skeleton* — the block without its
digits — shows that every token is a number (`numbers_well_formed`); anything else returns
None, and the format's careful parser then reads the file and names the line of the fault.

One hole is left, as in SciPy's own reader: a token that lost its exponent digits inside a
block (``1.5e``) reads as its mantissa (its skeleton is that of ``1.5e3``). Only the block's
last token is checked for that (the trace of a truncated file). The compiled scan
(`records`), which proves a large block when numba is there, checks every token in full and
has no such hole.
"""

from __future__ import annotations

import io

import numpy as np

from . import records

DIGITS = b"0123456789"

# The skeleton's classes — white space 0, sign 1, point 2, exponent letter 3 — as bytes.
_CLASS_OF = bytes(1 if ch in b"+-" else 2 if ch == ord(".") else 3 if ch in b"eE" else 0
                  for ch in range(256))
_CLASS_OF_D = bytes(3 if ch in b"Dd" else c for ch, c in enumerate(_CLASS_OF))
_BAD_PAIRS = {(1, 1), (2, 2), (2, 1), (3, 2), (3, 3)}  # ss pp ps ep ee


def _triple_is_good(a: int, b: int, c: int) -> bool:
    return (a, b) not in _BAD_PAIRS and (b, c) not in _BAD_PAIRS and \
        not (a == 3 and b == 1 and c in (2, 3))  # esp, ese


_GOOD_TRIPLES = bytes(a << 4 | b << 2 | c for a in range(4) for b in range(4) for c in range(4)
                      if _triple_is_good(a, b, c))


def numbers_well_formed(skeleton: bytes, body: bytes | memoryview, *,
                        fortran_d: bool = False) -> bool:
    """Whether every token of a clean ``body`` (digits, signs, points, exponent letters and
    white space only) is a well-placed number, judged on its ``skeleton`` (the body without
    its digits: signs s, points p, exponent letters e, white space; ``fortran_d``: ``D``/``d``
    are exponent letters too) and, where it has signs, on the body's bytes before them.

    A number's skeleton is ``s? p? (e s?)?`` (``-1.5e+03`` → ``-.e+``); this holds exactly
    when no ``ss pp ps ep ee`` pair and no ``esp ese`` triple occurs. What a C parser reads
    short without a word — ``1.5.3``, ``1e5e3``, ``1e-5.3`` — breaks one. Every triple of
    classes is coded in one byte and the good codes are deleted (C passes, no mask per
    pattern); what is left is bad. The skeleton cannot see digits before a sign (``5-3``,
    ``5-e3``, ``1e5-3``, Fortran's ``1.5-03`` where the point is gone): no sign may follow
    a digit in the body (`_digit_before_sign`).

    Parameters
    ----------
    skeleton : bytes
        ``body`` with its digits deleted.
    body : bytes or memoryview
        The clean block itself (consulted for a digit before a sign).
    fortran_d : bool
        ``D``/``d`` count as exponent letters.

    Returns
    -------
    bool
        True when every token is a well-placed number.
    """
    classes = b"\0" + skeleton.translate(_CLASS_OF_D if fortran_d else _CLASS_OF) + b"\0"
    c = np.frombuffer(classes, dtype=np.uint8)
    chunk = SCAN_BLOCK
    triple = np.empty(chunk, dtype=np.uint8)
    work = np.empty(chunk, dtype=np.uint8)
    for s in range(0, c.size - 2, chunk):  # (block by block: see `_digit_before_sign`)
        k = min(chunk, c.size - 2 - s)
        np.left_shift(c[s:s + k], 4, out=triple[:k])
        np.left_shift(c[s + 1:s + 1 + k], 2, out=work[:k])
        triple[:k] |= work[:k]
        triple[:k] |= c[s + 2:s + 2 + k]
        if triple[:k].tobytes().translate(None, _GOOD_TRIPLES):
            return False
    has_sign = b"-" in skeleton or b"+" in skeleton
    return not (has_sign and _digit_before_sign(body))


SCAN_BLOCK = 1 << 16  # bytes a block of the scans: reused buffers that stay in cache


def _digit_before_sign(body: bytes | memoryview) -> bool:
    """Whether a sign follows a digit anywhere in ``body`` (which holds no ``)*/`` bytes).
    Block by block through small reused buffers: masks over the whole body would cost
    more in fresh pages than in arithmetic (40 ms against 10 ms for 31 MB here)."""
    u = np.frombuffer(body, dtype=np.uint8)
    chunk = SCAN_BLOCK
    a = np.empty(chunk, dtype=np.uint8)
    digit = np.empty(chunk, dtype=bool)
    sign = np.empty(chunk, dtype=bool)
    for s in range(1, u.size, chunk):
        e = min(s + chunk, u.size)
        k = e - s
        np.subtract(u[s - 1:e - 1], np.uint8(48), out=a[:k])
        np.less(a[:k], 10, out=digit[:k])
        np.bitwise_or(u[s:e], np.uint8(6), out=a[:k])  # '+' 43 and '-' 45 (and )*/) → 47
        np.equal(a[:k], 47, out=sign[:k])
        np.logical_and(digit[:k], sign[:k], out=digit[:k])
        if digit[:k].any():
            return True
    return False


_NUMBER_BYTES = b" \n\t\r.eE+-"
_TO_LINES = bytes.maketrans(b" \t\r", b"\n\n\n")
_TO_LINES_D = bytes.maketrans(b" \t\rDd", b"\n\n\nEE")


def read_reals(text: bytes, count: int, *, fortran_d: bool = False,
               one_a_line: bool = False) -> np.ndarray | None:
    """Exactly ``count`` floats from the white-space separated numbers of ``text`` (``D``/``d``
    exponents too when ``fortran_d``), correctly rounded; None when a token is not plainly a
    number, the count differs, a value is not finite or SciPy has no fast_matrix_market.

    The tokens go to fast_matrix_market as a one-column ``array`` body, one token per line
    (it reads only the first token of a line; blank lines it skips). A large text is proved
    by the compiled scan (`records`), token by token in full; any other by its skeleton.
    ``one_a_line``: the text is already one token a line, blanks around it (`field_lines`).

    Parameters
    ----------
    text : bytes
        White-space separated numbers.
    count : int
        Values expected; ≤ 0 gives None.
    fortran_d : bool
        Accept ``D``/``d`` exponents.
    one_a_line : bool
        ``text`` is already one token a line (only used on the compiled-scan path).

    Returns
    -------
    ndarray or None
        (count,) float64 values, or None (then a careful parser reads the text).
    """
    if count <= 0:
        return None
    if records.available(len(text)):
        lines = text if one_a_line else text.translate(_TO_LINES_D if fortran_d else _TO_LINES)
        recs = records.scan_records(lines, 0, blank_lines=True, fortran_d=fortran_d)
        return parse_real_lines(recs.reals, count) if recs is not None and recs.n == count \
            else None
    skeleton = text.translate(None, DIGITS)
    allowed = _NUMBER_BYTES + b"Dd" if fortran_d else _NUMBER_BYTES
    if skeleton.translate(None, allowed) or \
            not numbers_well_formed(skeleton, text, fortran_d=fortran_d):
        return None
    lines = text.translate(_TO_LINES_D if fortran_d else _TO_LINES)
    vals = parse_real_lines(lines, count)
    if vals is None or not _last_token_reads(lines, float(vals[-1])):
        return None
    return vals


def parse_real_lines(lines: bytes, count: int) -> np.ndarray | None:
    """Exactly ``count`` finite floats from ``lines``, one proved-whole token a line (blank
    lines skipped), by fast_matrix_market's ``array`` reader, correctly rounded; None for
    another count, a value that is not finite or without fast_matrix_market.

    Parameters
    ----------
    lines : bytes
        One number a line, already proved whole.
    count : int
        Values expected.

    Returns
    -------
    ndarray or None
        (count,) float64 values, or None.
    """
    try:
        import fast_matrix_market as fmm
    except ImportError:  # not installed: the careful parsers read everything
        return None
    head = b"%%%%MatrixMarket matrix array real general\n%d 1\n" % count
    try:
        vals = fmm.read_array(io.BytesIO(head + lines)).ravel()
    except (ValueError, RuntimeError, OverflowError):
        return None
    if vals.size != count or not np.isfinite(vals).all():
        return None
    return vals


def _last_token_reads(lines: bytes, value: float) -> bool:
    """Whether the last token of one-token-a-line ``lines`` reads, by Python's own parser,
    as ``value`` (a block cut inside its last exponent, ``1.234e``, would else be read as
    its mantissa)."""
    tail = lines[-64:].rstrip().rsplit(b"\n", 1)[-1]
    try:
        return float(tail) == value
    except ValueError:
        return False


def read_unsigned(text: bytes, count: int) -> np.ndarray | None:
    """Exactly ``count`` integers (int64) from white-space separated unsigned decimal tokens
    (indices, labels), by NumPy's integer parser, which refuses a token it cannot read to its
    end; None for any other byte, another count or an overflow. A large text goes through
    the compiled scan (`records`), one token a line.

    Parameters
    ----------
    text : bytes
        White-space separated unsigned decimal integers.
    count : int
        Values expected.

    Returns
    -------
    ndarray or None
        (count,) int64 values, or None.
    """
    if records.available(len(text)):
        recs = records.scan_records(text.translate(_TO_LINES), 1, 0, blank_lines=True)
        return recs.ints[:, 0] if recs is not None and recs.n == count else None
    if text.translate(None, DIGITS + b" \n\t\r"):
        return None
    try:
        vals = np.fromstring(text, dtype=np.int64, sep=" ")
    except (ValueError, OverflowError):
        return None
    if vals.size != count or (count and vals.max() == np.iinfo(np.int64).max):
        return None  # (a token past int64 saturates, without a word)
    return vals


def unsigned_fields(fields: np.ndarray) -> np.ndarray | None:
    """Unsigned integers of fixed-width fields (a 1-D ``S<w>`` array): right-justified ones
    (as Nastran punches grid ids) word by word, any other layout by NumPy's parser; None if
    a field is not an unsigned integer.

    Parameters
    ----------
    fields : ndarray
        1-D ``S<w>`` array of fixed-width fields.

    Returns
    -------
    ndarray or None
        (fields.size,) int64 values, or None.
    """
    vals = right_justified_unsigned(fields)
    return vals if vals is not None else read_unsigned(field_lines(fields), fields.size)


def field_lines(fields: np.ndarray) -> bytes:
    """Fixed-width byte fields, a 1-D ``S<w>`` array, as text of one field a line (fields
    that touch, e.g. ``1`` then ``2.5E+03`` in 16-column Nastran fields, come apart). One
    copy per field: a record of the field and its line end. (A field must not hold NUL
    bytes of its own: they become blanks, as NumPy's padding of shorter values.)

    Parameters
    ----------
    fields : ndarray
        1-D ``S<w>`` array of fixed-width fields.

    Returns
    -------
    bytes
        Each field (NUL bytes as blanks) followed by ``\\n``.
    """
    out = np.empty(fields.shape[0], dtype=np.dtype([("f", fields.dtype), ("nl", np.uint8)]))
    out["f"] = fields
    out["nl"] = 10
    text = out.tobytes()
    # NumPy pads a shorter string with NUL bytes (``S`` values end at the first): blanks.
    return text.translate(_NUL_TO_BLANK) if b"\0" in text else text


_NUL_TO_BLANK = bytes.maketrans(b"\0", b" ")


_BLANKS = np.uint64(0x2020202020202020)


def right_justified_unsigned(fields: np.ndarray) -> np.ndarray | None:
    """Integers of fixed-width fields (a 1-D ``S<w>`` array, w a multiple of 8) that hold
    1 to 8 decimal digits right-justified after blanks, as Nastran punches grid ids; None
    for any other field. Eight bytes are read as one word and combined in three
    multiply-shift steps (the SWAR digit parse of simdjson), not byte by byte; block by
    block (see `_digit_before_sign`).

    Parameters
    ----------
    fields : ndarray
        1-D ``S<w>`` array of fixed-width fields.

    Returns
    -------
    ndarray or None
        (fields.size,) int64 values, or None (also for a width not a multiple of 8 or no fields).
    """
    w = fields.dtype.itemsize
    if w % 8 or not fields.size:
        return None
    words = np.ascontiguousarray(fields).view(np.uint64).reshape(fields.size, w // 8)
    if w > 8 and not np.all(words[:, :-1] == _BLANKS):
        return None
    out = np.empty(fields.size, dtype=np.int64)
    step = SCAN_BLOCK // 8
    for s in range(0, fields.size, step):
        x = words[s:s + step, -1].copy()  # (worked in place) a field's first byte is the low one
        if not _digits_after_blanks(x):
            return None
        x |= np.uint64(0x1010101010101010)  # blank 0x20 → '0' 0x30; digits keep
        x &= np.uint64(0x0F0F0F0F0F0F0F0F)
        x *= np.uint64(2561)
        x >>= np.uint64(8)
        x &= np.uint64(0x00FF00FF00FF00FF)
        x *= np.uint64(6553601)
        x >>= np.uint64(16)
        x &= np.uint64(0x0000FFFF0000FFFF)
        x *= np.uint64(42949672960001)
        x >>= np.uint64(32)
        out[s:s + step] = x
    return out


def _digits_after_blanks(x: np.ndarray) -> bool:
    """Whether each 8-byte word holds digits after blanks only, and at least one digit: the
    blank mask (a byte 1 per blank, the first byte lowest) times 255 must be 2^(8k) − 1,
    k < 8."""
    b = x.view(np.uint8).reshape(-1, 8)
    blank = b == 32
    digit = (b - np.uint8(48)) < 10
    lead = blank.view(np.uint64).ravel() * np.uint64(255)
    return bool(np.all(digit | blank) and np.all(lead < np.uint64(1 << 56))
                and not np.any(lead & (lead + np.uint64(1))))


__all__ = ["DIGITS", "SCAN_BLOCK", "field_lines", "numbers_well_formed", "parse_real_lines",
           "read_reals", "read_unsigned", "right_justified_unsigned", "unsigned_fields"]
