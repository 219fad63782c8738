"""Nastran bulk data as cards: its numbers (``1.5+3``, ``1.5D3``), small, large and free
fields with continuations and ``INCLUDE`` (`Deck`, `cards_of`), and the writer of bulk data
cards (`write_bdf`); `fem.io.nastran_bulk` reads a model's grids, systems and elements from
them."""

from __future__ import annotations

import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from itertools import repeat
from pathlib import Path

import numpy as np

from ...atomic import atomic_path
from ...errors import ModelError
from ..model import FEModel

MAX_INCLUDE_DEPTH = 16

# ----------------------------------------------------------------------------- numbers
_REAL_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][+-]?\d+)?\Z")
_COMPACT_RE = re.compile(r"([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d+)\Z")
INT_RE = re.compile(r"[+-]?\d+\Z")


def parse_real(text: str) -> float:
    """A Nastran real: ``1.5``, ``1.5E-3``, ``1.5D-3``, ``1.5-3``, ``-.5+2``, ``7.+10``.

    Raises ValueError for anything else (``nan``, ``1.2.3``, blanks).

    Parameters
    ----------
    text : str
        The field's text (surrounding blanks ignored).

    Returns
    -------
    float
        Its value.
    """
    s = text.strip()
    if _REAL_RE.match(s):
        return float(s.replace("D", "E").replace("d", "e"))
    m = _COMPACT_RE.match(s)
    if m:
        return float(f"{m.group(1)}E{m.group(2)}")
    raise ValueError(f"not a Nastran real: {text!r}")


def fast_real(s: str) -> float:
    """`parse_real` for bulk numbers: Python's float first, the compact forms after; the
    same texts accepted (float's extras — ``1_5``, ``nan``, ``inf`` — refused).

    Parameters
    ----------
    s : str
        The field's text.

    Returns
    -------
    float
        Its value.

    Raises
    ------
    ValueError
        For a text neither `float` (``D`` as ``E``) nor `parse_real` reads, and for
        ``nan``/``inf``.
    """
    if "_" in s:  # float reads 1_5 as 15; no Nastran real has an underscore
        return parse_real(s)
    try:
        v = float(s.replace("D", "E").replace("d", "e"))
    except ValueError:
        return parse_real(s)
    if v - v != 0.0:  # nan or inf spelled out
        raise ValueError(s)
    return v


def dof_components(text: str) -> list[int]:
    """Component digits ``126`` → [1, 2, 6]; ``0`` or blank → []. Raises ValueError.

    Parameters
    ----------
    text : str
        The component field.

    Returns
    -------
    list of int
        Sorted distinct components 1..6.
    """
    s = text.strip()
    if not s or s == "0":
        return []
    if not s.isdigit() or any(ch not in "123456" for ch in s):
        raise ValueError(s)
    return sorted({int(ch) for ch in s})


# ------------------------------------------------------------------------------- cards
@dataclass
class Card:
    """One bulk-data entry. ``fields[0]`` is the name; the data fields follow in Nastran order
    with continuation markers removed (so ``fields[3]`` is field 4 of the first line and
    ``fields[9]`` the first data field of the first continuation). ``where[i]`` is the
    (line number, field position on that line) of ``fields[i]``."""

    name: str
    fields: list[str]
    where: list[tuple[int, int]]
    file: str

    def raw(self, i: int) -> str:
        """Field ``i`` stripped; ``""`` past the card's last field.

        Parameters
        ----------
        i : int
            0-based index into ``fields`` (0 is the name).

        Returns
        -------
        str
            The field's text.
        """
        return self.fields[i].strip() if i < len(self.fields) else ""

    @property
    def line(self) -> int:
        return self.where[0][0]

    def label(self) -> str:
        """The card's name and id (its first data field), for messages.

        Returns
        -------
        str
            ``"GRID 12"``, or the name alone when the id field is blank.
        """
        ident = self.raw(1)
        return f"{self.name} {ident}" if ident else self.name

    def error(self, i: int, what: str, expected: str) -> ModelError:
        """The error for a bad or missing field ``i``, naming the file, line and field position.

        Parameters
        ----------
        i : int
            0-based index into ``fields``.
        what : str
            The field's meaning (``"grid id"`` …).
        expected : str
            What it should hold.

        Returns
        -------
        errors.ModelError
            The error (not raised).
        """
        if i < len(self.fields):
            line, pos = self.where[i]
            return ModelError(
                f"{self.file} line {line}: {self.label()} field {pos} ({what}): "
                f"expected {expected}, got {self.raw(i)!r}"
            )
        return ModelError(
            f"{self.file} line {self.where[-1][0]}: {self.label()}: field {what} is missing "
            f"(expected {expected})"
        )

    def integer(self, i: int, what: str, default: int | None = None) -> int:
        """Field ``i`` as an integer.

        Parameters
        ----------
        i : int
            0-based index into ``fields``.
        what : str
            The field's meaning, for the error.
        default : int, optional
            Value of a blank field; None: a blank field is an error.

        Returns
        -------
        int
            The value.

        Raises
        ------
        ModelError
            For a field that is not an integer, or blank without a default.
        """
        s = self.raw(i)
        if not s:
            if default is None:
                raise self.error(i, what, "an integer")
            return default
        if not INT_RE.match(s):
            raise self.error(i, what, "an integer")
        return int(s)

    def real(self, i: int, what: str, default: float | None = None) -> float:
        """Field ``i`` as a Nastran real (`parse_real`).

        Parameters
        ----------
        i : int
            0-based index into ``fields``.
        what : str
            The field's meaning, for the error.
        default : float, optional
            Value of a blank field; None: a blank field is an error.

        Returns
        -------
        float
            The value.

        Raises
        ------
        ModelError
            For a field that is not a real, or blank without a default.
        """
        s = self.raw(i)
        if not s:
            if default is None:
                raise self.error(i, what, "a real")
            return default
        try:
            return parse_real(s)
        except ValueError:
            raise self.error(i, what, "a real") from None

    def comps(self, i: int, what: str) -> list[int]:
        """Field ``i`` as component digits (`dof_components`).

        Parameters
        ----------
        i : int
            0-based index into ``fields``.
        what : str
            The field's meaning, for the error.

        Returns
        -------
        list of int
            Sorted distinct components 1..6 (empty for a blank or ``0``).

        Raises
        ------
        ModelError
            For anything but digits 1–6.
        """
        try:
            return dof_components(self.raw(i))
        except ValueError:
            raise self.error(i, what, "component digits 1-6") from None

    def ids(self, start: int, what: str) -> list[int]:
        """Integer ids from field ``start`` on, with ``A THRU B`` ranges; blanks skipped.

        Parameters
        ----------
        start : int
            0-based index of the first field.
        what : str
            The fields' meaning, for the error.

        Returns
        -------
        list of int
            The ids in card order, ranges expanded.

        Raises
        ------
        ModelError
            For a non-integer field, THRU without an id before it, or a range that runs backwards.
        """
        out: list[int] = []
        i = start
        n = len(self.fields)
        while i < n:
            s = self.raw(i).upper()
            if not s:
                i += 1
                continue
            if s == "THRU":
                if not out:
                    raise self.error(i, what, "an id before THRU")
                hi = self.integer(i + 1, what)
                if hi < out[-1]:
                    raise self.error(i + 1, what, f"an id ≥ {out[-1]} after THRU")
                out.extend(range(out[-1] + 1, hi + 1))
                i += 2
                continue
            out.append(self.integer(i, what))
            i += 1
        return out


_BEGIN_BULK_RE = re.compile(r"\s*BEGIN\s+BULK", re.I)
_ENDDATA_RE = re.compile(r"\s*ENDDATA", re.I)
_CEND_RE = re.compile(r"\s*CEND\b", re.I)
_SPC_CC_RE = re.compile(r"\s*SPC\s*=\s*(\d+)", re.I)
_INCLUDE_RE = re.compile(r"\s*INCLUDE\s+(?:'([^']*)'|\"([^\"]*)\"|(\S+))", re.I)


def read_deck_text(path: Path) -> str:
    """A deck's text, decoded as Latin-1 (every byte reads).

    Parameters
    ----------
    path : Path
        The file.

    Returns
    -------
    str
        Its text.

    Raises
    ------
    ModelError
        When the file cannot be read.
    """
    try:
        return path.read_bytes().decode("latin-1")
    except OSError as exc:
        raise ModelError(f"{path}: cannot read the file ({exc.strerror or exc})") from exc


class Deck:
    """Cards of one Nastran file (and its INCLUDEs), with what the case control selects."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.spc_selected: list[int] = []
        self.notes: list[tuple[str, int, str]] = []  # $FLEXROCKET comment lines
        self.has_bulk_section = False
        self.skip: frozenset[int] = frozenset()  # top-file lines read otherwise (1-based)

    # -- physical lines of the bulk section: (text, line number, file name)
    def _lines(self, path: Path, depth: int) -> Iterator[tuple[str, int, str]]:
        text = read_deck_text(path)
        lines = text.splitlines()
        name = path.name
        start = 0
        top = depth == 0
        if top:
            begin = next((i for i, s in enumerate(lines) if _BEGIN_BULK_RE.match(s)), None)
            if begin is not None:
                self.has_bulk_section = True
                in_case = False
                for s in lines[:begin]:
                    if _CEND_RE.match(s):
                        in_case = True
                    elif in_case and not s.lstrip().startswith("$"):
                        m = _SPC_CC_RE.match(s)
                        if m:
                            self.spc_selected.append(int(m.group(1)))
                start = begin + 1
            elif any(_CEND_RE.match(s) for s in lines):
                raise ModelError(
                    f"{name}: the deck has case control (CEND) but no BEGIN BULK: truncated?"
                )
        ended = False
        skip = self.skip if top else frozenset()
        for k in range(start, len(lines)):
            if k + 1 in skip:
                continue
            s = lines[k]
            if _ENDDATA_RE.match(s):
                ended = True
                break
            if s.startswith("$"):
                if s[:11].upper() == "$FLEXROCKET":  # written as UTF-8
                    s = s.encode("latin-1").decode("utf-8", errors="replace")
                    self.notes.append((s, k + 1, name))
                continue
            m = _INCLUDE_RE.match(s)
            if m:
                if depth >= MAX_INCLUDE_DEPTH:
                    raise ModelError(f"{name} line {k + 1}: INCLUDE nested too deeply")
                target = Path(next(g for g in m.groups() if g is not None))
                if not target.is_absolute():
                    target = path.parent / target
                if not target.is_file():
                    raise ModelError(f"{name} line {k + 1}: INCLUDE file {target} not found")
                yield from self._lines(target, depth + 1)
                continue
            yield s, k + 1, name
        if top and self.has_bulk_section and not ended:
            raise ModelError(f"{name}: BEGIN BULK without ENDDATA: the file is truncated?")
        if not ended and text and not text.endswith(("\n", "\r")):
            raise ModelError(
                f"{name} line {len(lines)}: the file ends in the middle of a line "
                "(truncated?)"
            )

    def cards(self) -> Iterator[Card]:
        """The bulk-data cards of the file and its INCLUDEs, in order (read lazily).

        Returns
        -------
        Iterator of Card
            The cards; iterating also fills ``spc_selected``, ``notes`` and ``has_bulk_section``,
            and raises `ModelError` for a truncated deck or a missing INCLUDE.
        """
        return cards_of(self._lines(self.path, 0))


_LARGE_POS = (2, 3, 4, 5)
_SMALL_POS = (2, 3, 4, 5, 6, 7, 8, 9)


def cards_of(lines: Iterator[tuple[str, int, str]]) -> Iterator[Card]:
    """The cards of bulk-data lines (text, line number, file name): small, large and
    free field, continuations joined, ``$`` comments cut.

    Parameters
    ----------
    lines : Iterator of tuple of (str, int, str)
        The physical lines: text, 1-based line number, file name.

    Yields
    ------
    Card
        Each card, once its continuations are read.

    Raises
    ------
    ModelError
        For a continuation line without a card, or a free-field line with too many fields.
    """
    card: Card | None = None
    for text, lineno, fname in lines:
        cut = text.find("$")
        if cut >= 0:
            text = text[:cut]
        if not text.strip():
            continue
        if "\t" in text:
            text = text.expandtabs(8)
        if "," in text:
            parts = text.split(",")
            head = parts[0].strip()
            cont = head == "" or head[0] in "+*"
            large = head.startswith("*") if cont else head.endswith("*")
            n = 4 if large else 8
            data = [p.strip() for p in parts[1:]]
            if any(p for p in data[n + 1:]):
                raise ModelError(
                    f"{fname} line {lineno}: {head or 'continuation'}: more than {n} "
                    "data fields on one free-field line"
                )
            data = data[:n] + [""] * (n - min(n, len(data)))
            pos = range(2, 2 + n)
        else:
            head = text[:8].strip()
            cont = head == "" or head[0] in "+*"
            large = head.startswith("*") if cont else head.endswith("*")
            if large:
                data = [text[8:24], text[24:40], text[40:56], text[56:72]]
                pos = _LARGE_POS
            else:
                data = [text[8:16], text[16:24], text[24:32], text[32:40], text[40:48],
                        text[48:56], text[56:64], text[64:72]]
                pos = _SMALL_POS
        if cont:
            if card is None:
                raise ModelError(
                    f"{fname} line {lineno}: a continuation line with no card before it"
                )
            card.fields.extend(data)
            card.where.extend(zip(repeat(lineno), pos))  # (line, field position) pairs
            continue
        if card is not None:
            yield card
        name = head.rstrip("*").upper()
        card = Card(name, [name, *data], [(lineno, 1), *zip(repeat(lineno), pos)], fname)
    if card is not None:
        yield card


# ------------------------------------------------------------------- writing bulk data
def _real16(x: float, exp: str = "D") -> str:
    """The most precise real that fits a 16-column field (``-1.234567890D+5``)."""
    x = float(x)
    if not np.isfinite(x):
        raise ModelError(f"cannot write the non-finite value {x!r}")
    if x == 0.0:
        return "0."
    for digits in range(15, 0, -1):
        mant, e = f"{x:.{digits}E}".split("E")
        s = f"{mant.rstrip('0')}{exp}{int(e):+d}"
        if len(s) <= 16:
            return s
    raise ModelError(f"cannot write {x!r} in 16 columns")  # pragma: no cover


_MANTISSA_ZEROS = re.compile(r"0+(?=E)")


def real16_array(values, exp: str = "D") -> list[str]:
    """`_real16` of every value (the same text), formatted by whole arrays: the digits that
    fit 16 columns follow from the sign and the exponent's width, each group of equal
    digits is one C-level ``%``, and the trailing zeros and exponent are tidied by regular
    expressions over the whole text; a value whose rounding changes its exponent's width is
    redone one by one.

    Parameters
    ----------
    values : array_like
        Finite values (flattened).
    exp : str
        Exponent letter, ``"D"`` or ``"E"``.

    Returns
    -------
    list of str
        One text of at most 16 characters per value.

    Raises
    ------
    ModelError
        For a non-finite value.
    """
    x = np.asarray(values, dtype=float).ravel()
    if not np.all(np.isfinite(x)):
        bad = x[~np.isfinite(x)][0]
        raise ModelError(f"cannot write the non-finite value {bad!r}")
    out = np.empty(x.size, dtype=object)
    zero = x == 0.0
    out[zero] = "0."
    nz = np.flatnonzero(~zero)
    if nz.size:
        e = np.floor(np.log10(np.abs(x[nz]))).astype(np.int64)
        e_width = 1 + np.where(np.abs(e) < 10, 1, np.where(np.abs(e) < 100, 2, 3))
        digits = np.minimum(15, 16 - (x[nz] < 0) - 2 - 1 - e_width)
        for d in np.unique(digits).tolist():
            idx = nz[digits == d]
            text = (f"%.{d}E\n" * idx.size) % tuple(x[idx].tolist())
            # "E+05" → "D+5", "E+00" → "D+0", "E-12" → "D-12" (plain replaces: a template
            # with group references is expanded in Python, match by match).
            text = (_MANTISSA_ZEROS.sub("", text).replace("E+0", exp + "+")
                    .replace("E-0", exp + "-").replace("E+", exp + "+").replace("E-", exp + "-"))
            out[idx] = text.split("\n")[:-1]
        long = [i for i in nz.tolist() if len(out[i]) > 16]
        for i in long:
            out[i] = _real16(x[i], exp)
    return out.tolist()


def _large_card(name: str, fields: Sequence[str]) -> list[str]:
    """Lines of a large-field card: 4 fields of 16 columns per line, ``*`` continuations."""
    lines = []
    for k in range(0, max(len(fields), 1), 4):
        chunk = fields[k:k + 4]
        head = f"{name}*" if k == 0 else "*"
        lines.append((f"{head:<8}" + "".join(f"{f:>16}" for f in chunk)).rstrip())
    return lines


def write_bdf(model: FEModel, path: str | Path, *, matrices: str = "") -> Path:
    """Bulk data for ``model``: large-field GRID cards in basic (PS = the components the
    model lacks at each grid), SET1 cards for its groups and ``$FLEXROCKET`` comments for
    its groups' names and its condensed DOF. ``matrices`` says, in a comment, where the
    matrices are. Written atomically.

    Parameters
    ----------
    model : fem.model.FEModel
        The model (SI, basic frame).
    path : str or Path
        The output file.
    matrices : str
        Where the matrices are written (a comment; empty: no comment).

    Returns
    -------
    Path
        The file written.
    """
    path = Path(path)
    present = np.zeros((model.n_nodes, 6), dtype=bool)
    present[model.dof_node_index, model.dofs[:, 1] - 1] = True
    lines = [
        "$ flexrocket FE model: basic coordinates, SI units (m, kg, s, N)",
        f"$ {model.n_nodes} grids, {model.n_dof} DOF",
    ]
    if matrices:
        lines.append(f"$ matrices: {matrices}")
    condensed = np.asarray(model.metadata.get("condensed_dofs", []), dtype=np.int64)
    for node, comp in condensed.reshape(-1, 2).tolist():
        lines.append(f"$FLEXROCKET CONDENSED {node} {comp}")
    for sid, (gname, members) in enumerate(model.groups.items(), start=1):
        lines.append(f"$FLEXROCKET GROUP {sid} {gname}")
        if len(members):
            lines.extend(_large_card("SET1", [str(sid), *(str(int(g)) for g in members)]))
    order = np.argsort(model.node_ids)
    xyz = np.asarray(real16_array(model.coords[order], "E"), dtype=object).reshape(-1, 3)
    for k, r in enumerate(order.tolist()):
        ps = "".join(str(c + 1) for c in range(6) if not present[r, c])
        lines.extend(_large_card("GRID", [
            str(int(model.node_ids[r])), "", xyz[k, 0], xyz[k, 1], xyz[k, 2], "", ps,
        ]))
    lines.append("ENDDATA")
    with atomic_path(path) as tmp:  # UTF-8: only group names in comments may need it
        tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


__all__ = ["Card", "Deck", "INT_RE", "MAX_INCLUDE_DEPTH", "cards_of", "dof_components", "fast_real",
           "parse_real", "read_deck_text", "real16_array", "write_bdf"]
