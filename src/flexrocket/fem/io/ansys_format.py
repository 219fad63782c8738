"""ANSYS's shared vocabulary: DOF names, unit-system and element codes, and the Fortran
edit descriptors of its fixed-width records (`parse_fortran_format`, `read_fields`), for
the HBMAT and ``.cdb`` readers (`fem.io.ansys`)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .common import (
    count_tokens,
    fail,
)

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
    ``(3i9,6e21.13e3)`` or ``(4(1X,E20.12))`` into its fields. ValueError if unsupported.

    Parameters
    ----------
    fmt : str
        The format in parentheses; ``I``, ``E``/``ES``/``EN``/``D``/``F``/``G``, ``A``, ``X``
        and ``kP`` descriptors, repeat counts and nested groups.

    Returns
    -------
    list of FortranField
        One entry per field of the record, in order (``X`` as one skip field of its width).

    Raises
    ------
    ValueError
        For a format without parentheses, an unsupported descriptor or one without a width.
    """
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


def read_fixed(
    path: Path, lines: list[str], first: int, n_lines: int, fields: list[FortranField],
    n_values: int, what: str, integer: bool,
) -> np.ndarray:
    """``n_values`` numbers from ``n_lines`` lines starting at index ``first`` (0-based), each
    line a record of ``fields``. Blank trailing fields of a line are not values.

    Parameters
    ----------
    path : Path
        The file, for messages.
    lines : list of str
        All lines of the file.
    first : int
        0-based index of the block's first line.
    n_lines : int
        Lines in the block.
    fields : list of FortranField
        The record's layout (`parse_fortran_format`).
    n_values : int
        Values the header declares.
    what : str
        Name of the block, for messages.
    integer : bool
        Read integers (int64) instead of reals.

    Returns
    -------
    ndarray
        (n_values,) int64 or float64.

    Raises
    ------
    ModelError
        From `read_fields`, naming the line of a bad field or a count that differs.
    """
    chunk = lines[first:first + n_lines]
    if any(f.scale for f in fields):  # a P scale divides what has no exponent: field by field
        return read_fields(path, chunk, first, fields, n_values, what, integer)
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
    return read_fields(path, chunk, first, fields, n_values, what, integer)


def read_fields(path: Path, chunk: list[str], first: int, fields: list[FortranField],
                 n_values: int, what: str, integer: bool) -> np.ndarray:
    """`read_fixed` field by field: the careful reader, which names the line of a fault.

    Parameters
    ----------
    path : Path
        The file, for messages.
    chunk : list of str
        The block's lines.
    first : int
        0-based index of the block's first line in the file (for line numbers).
    fields : list of FortranField
        The record's layout.
    n_values : int
        Values the header declares.
    what : str
        Name of the block, for messages.
    integer : bool
        Read integers (int64) instead of reals.

    Returns
    -------
    ndarray
        (n_values,) int64 or float64; a blank field before non-blank ones reads as 0, a ``kP``
        scale divides reals written without exponent by 10**k.

    Raises
    ------
    ModelError
        For a field that is not a number, or another count than ``n_values``.
    """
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



__all__ = ["ANSYS_UNITS", "DOF_NAMES", "ELEMENT_NAMES", "FortranField", "parse_fortran_format",
           "read_fields", "read_fixed"]
