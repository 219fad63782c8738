"""Missile DATCOM results: the printed listing (``for006.dat``), the data file written by the
``WRITE`` cards (``for004.dat``) and the CSV file of newer releases (``for042.csv``).

Every reader gives the numbers as DATCOM wrote them (file length unit, DATCOM derivative unit,
DATCOM names such as ``CN``, ``CNA``, ``CMQ``); :func:`to_aero_table` converts one configuration
to an SI :class:`~flexrocket.aero.table.AeroTable`.

Conventions (checked on the REV 3/99 listing in the shared fixtures)
--------------------------------------------------------------------
* Stations (``XCG``, ``X0``, ``XLE``) are lengths along the body axis, positive aft; the nose tip
  is at ``X0`` ($AXIBOD, 0 unless given).
* ``CN`` is positive "up" (towards the lift side at positive α), ``CM`` positive nose-up about
  the moment centre, which is ``XCG`` ($REFQ; printed as ``MOMENT CENTER``).
* ``X-C.P.`` is printed in reference lengths from the moment centre, positive forward ("NEG. AFT
  OF MOMENT CENTER"): ``XCP = CM/CN``. Example, Mach 2, α = 5°: CM/CN = −3.555/1.065 = −3.338,
  printed −3.339; at α = 0 the listing prints CMA/CNA = −43.1029/10.6321 = −4.054.
* The AeroTable ``cp`` is a station from the nose tip, positive aft:
  ``cp = (XCG − X0) − (CMα/CNα)·LREF``, i.e. ``moment_reference − XCP·LREF``.
* Rate derivatives are made dimensionless with q·LREF/(2V) (pitch) and p·LATREF/(2V),
  r·LATREF/(2V) (roll, yaw); rolling and yawing moments use LATREF.
* for004 ``SB1`` derivatives (CNA … CLLB) are per degree whatever the DERIV card says (the
  fixture's CNA(α=0) = 0.185566/deg equals the listing's 10.6321/rad); ``DB1`` (dynamic) values
  agree with the listing's per-radian values.
"""

from __future__ import annotations

import csv
import io
import math
import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

from ..errors import ConfigError
from .table import AeroTable

__all__ = [
    "DYNAMIC_NAMES",
    "DatcomCase",
    "DatcomOutput",
    "DatcomReference",
    "case_from_for004",
    "read_for004",
    "read_for006",
    "read_for042",
    "to_aero_table",
    "vehicle_from_case",
]

_LENGTH_TO_M = {"FT": 0.3048, "IN": 0.0254, "M": 1.0, "CM": 0.01}
_UNIT_WORDS = {
    "FT": "FT", "FEET": "FT", "FOOT": "FT", "IN": "IN", "INCH": "IN", "INCHES": "IN",
    "M": "M", "METER": "M", "METERS": "M", "METRE": "M", "METRES": "M",
    "CM": "CM", "CENTIMETER": "CM", "CENTIMETERS": "CM",
}
_DEG = math.pi / 180.0

#: DATCOM names of the dynamic (rate) derivatives.
DYNAMIC_NAMES = frozenset({
    "CNQ", "CMQ", "CAQ", "CYQ", "CLNQ", "CLLQ", "CNR", "CMR", "CAR", "CYR", "CLNR", "CLLR",
    "CNP", "CMP", "CAP", "CYP", "CLNP", "CLLP", "CNAD", "CMAD",
})
#: Static columns that are derivatives (converted per degree → per radian when needed).
_STATIC_DERIVATIVES = frozenset({"CNA", "CMA", "CYB", "CLNB", "CLLB"})

# for004 layouts (0-based offsets in each block)
_SB1_NAMES = ("CN", "CM", "CA", "CY", "CLN", "CLL", "CNA", "CMA", "CYB", "CLNB", "CLLB")
_DB1_NAMES = ("CNQ", "CMQ", "CAQ", "CYQ", "CLNQ", "CLLQ", "CNR", "CMR", "CAR", "CYR", "CLNR",
              "CLLR", "CNP", "CMP", "CAP", "CYP", "CLNP", "CLLP", "CNAD", "CMAD")

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][-+]?\d+)?"
_TOKEN = re.compile(r"\*+|NDM|N/A|NA|" + _NUM)
_NUM_RE = re.compile(rf"^{_NUM}$")
_MISSING = ("NDM", "NA", "N/A")


# ---------------------------------------------------------------------------------------------
# data classes


@dataclass(frozen=True)
class DatcomReference:
    """Reference quantities in the file's length unit: area ``sref``, lengths ``lref`` (pitch)
    and ``latref`` (roll/yaw), and the moment centre station ``xcg``."""

    sref: float
    lref: float
    latref: float
    xcg: float


@dataclass(frozen=True, eq=False)
class DatcomCase:
    """One configuration of one DATCOM case, as printed (file units, DATCOM names).

    Attributes
    ----------
    configuration
        ``"body"``, ``"body-fin-1"``, ``"body-fin-1-2"``, … (``"total"`` from for004/for042
        unless named).
    mach, alpha_deg
        (n_m,) increasing Mach numbers and (n_a,) increasing angles of attack [deg].
    static
        DATCOM name (``CN``, ``CM``, ``CA``, ``CY``, ``CLN``, ``CLL``, ``CL``, ``CD``, ``CL/CD``,
        ``XCP``, ``CNA``, ``CMA``, ``CYB``, ``CLNB``, ``CLLB``, …) → (n_m, n_a) array. Missing
        values (``*****``, ``NDM``, ``NA``, blank) are NaN.
    dynamic
        ``CNQ``, ``CMQ``, ``CAQ``, ``CNAD``, ``CMAD``, ``CYR``, ``CLNR``, ``CLLR``, ``CYP``,
        ``CLNP``, ``CLLP``, … → (n_m, n_a) (or (n_m,)) array.
    reference
        :class:`DatcomReference` in ``units[0]``, or None when the source has none.
    units
        (length unit ``"FT"``/``"IN"``/``"M"``/``"CM"``, derivative unit ``"RAD"``/``"DEG"``).
    number, case_id
        DATCOM case number and CASEID text.
    nose_station
        station of the nose tip (``X0``) in ``units[0]``.
    inputs
        echoed namelists: name → variable → list of values (numbers or names).
    source
        file the case was read from.
    interference
        fin set (1, 2, …) → ``K-W(B)``, ``K-B(W)``, ``KK-W(B)``, ``KK-B(W)`` → (n_m,) at α = 0
        on ``mach``: the "CARRYOVER INTERFERENCE FACTORS - FIN SET n" pages of the case (the
        angle-of-attack factors and the slender-body deflection factors); empty when the
        listing has none.
    """

    configuration: str
    mach: np.ndarray
    alpha_deg: np.ndarray
    static: Mapping[str, np.ndarray]
    dynamic: Mapping[str, np.ndarray]
    reference: DatcomReference | None
    units: tuple[str, str]
    number: int = 1
    case_id: str = ""
    nose_station: float = 0.0
    inputs: Mapping[str, Mapping[str, list]] = field(default_factory=dict)
    source: str = ""
    interference: Mapping[int, Mapping[str, np.ndarray]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "mach", np.asarray(self.mach, dtype=float))
        object.__setattr__(self, "alpha_deg", np.asarray(self.alpha_deg, dtype=float))

    def has(self, name: str) -> bool:
        return name.upper() in self.static or name.upper() in self.dynamic

    def coefficient(self, name: str) -> np.ndarray:
        """Static or dynamic column ``name`` (DATCOM spelling, any case)."""
        key = name.upper()
        if key in self.static:
            return self.static[key]
        if key in self.dynamic:
            return self.dynamic[key]
        raise KeyError(f"DATCOM case {self.number} {self.configuration!r} has no {name!r}; it "
                       f"has {sorted(self.static) + sorted(self.dynamic)}")


@dataclass(frozen=True, eq=False)
class DatcomOutput:
    """All configurations read from one DATCOM output file."""

    path: str
    cases: tuple[DatcomCase, ...]

    @property
    def configurations(self) -> list[str]:
        return list(dict.fromkeys(c.configuration for c in self.cases))

    def case(self, name: str, number: int | None = None) -> DatcomCase:
        """Configuration ``name`` (``"body-fin-1"``, …) of DATCOM case ``number`` (needed only
        when the file holds several cases with that configuration)."""
        key = name.strip().lower()
        found = [c for c in self.cases
                 if c.configuration == key and (number is None or c.number == number)]
        if not found:
            have = sorted({f"{c.configuration} (case {c.number})" for c in self.cases})
            raise ConfigError(f"{self.path}: no configuration {name!r}"
                              + ("" if number is None else f" in case {number}")
                              + f"; the file has {have}")
        if len(found) > 1:
            raise ConfigError(f"{self.path}: configuration {name!r} is in cases "
                              f"{[c.number for c in found]}; give number=")
        return found[0]


# ---------------------------------------------------------------------------------------------
# small helpers


def _to_float(text: str) -> float:
    """Fortran number (``4.``, ``.5``, ``0.7E6``, ``1.0D+01``); missing markers → NaN."""
    t = text.strip()
    if not t or t.startswith("*") or t.upper() in _MISSING:
        return math.nan
    return float(t.replace("D", "E").replace("d", "e"))


def _is_number(text: str) -> bool:
    return bool(_NUM_RE.match(text.strip()))


def _read_lines(path: Path) -> list[str]:
    try:
        text = path.read_text(encoding="utf-8-sig", errors="replace")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read DATCOM file: {exc}") from None
    return text.splitlines()


def _config_name(title: str) -> str:
    """``BODY ALONE`` → ``body``; ``BODY-FIN SET 1 AND 2`` / ``BODY + 2 FIN SETS`` →
    ``body-fin-1-2``; ``FIN SET 1`` → ``fin-1``."""
    t = " ".join(title.upper().split())
    if t in ("BODY ALONE", "BODY"):
        return "body"
    m = re.fullmatch(r"BODY\s*\+\s*(\d+)\s+FIN SETS?", t)
    if m:
        return "body-fin-" + "-".join(str(i) for i in range(1, int(m.group(1)) + 1))
    m = re.fullmatch(r"(BODY-)?FIN SETS?\s+([\d ,AND]+)", t)
    if m:
        nums = sorted({int(n) for n in re.findall(r"\d+", m.group(2))})
        return ("body-fin-" if m.group(1) else "fin-") + "-".join(map(str, nums))
    return re.sub(r"[^a-z0-9+]+", "-", t.lower()).strip("-")


def _column_name(token: str) -> str:
    t = token.strip().strip("'\"").upper()
    if t.replace(".", "").replace("-", "") == "XCP":
        return "XCP"
    return t


def _snap(values: list[float], grid: list[float] | None, tol: float) -> list[float]:
    """Replace printed (rounded) values by the nearest input value within ``tol``."""
    if not grid:
        return values
    out = []
    for v in values:
        best = min(grid, key=lambda g: abs(g - v))
        out.append(best if abs(best - v) <= tol else v)
    return out


# ---------------------------------------------------------------------------------------------
# echoed input cards


def _parse_values(text: str) -> list:
    out: list = []
    for tok in re.split(r"[,\s]+", text.strip()):
        if not tok:
            continue
        m = re.fullmatch(r"(\d+)\*(.+)", tok)
        count, tok = (int(m.group(1)), m.group(2)) if m else (1, tok)
        val: object = _to_float(tok) if _is_number(tok) else tok.strip("'\"")
        out.extend([val] * count)
    return out


def _parse_namelist(text: str) -> tuple[str, dict[str, list]]:
    m = re.match(r"[$&]\s*([A-Za-z][A-Za-z0-9]*)(.*)", text, re.S)
    if not m:
        raise ValueError(f"not a namelist: {text!r}")
    name, body = m.group(1).upper(), m.group(2)
    body = re.split(r"\$|&END|&", body, maxsplit=1, flags=re.I)[0].rstrip().rstrip("/")
    parts = re.split(r"([A-Za-z][A-Za-z0-9]*)\s*(?:\(\s*(\d+)\s*\))?\s*=", body)
    if parts[0].strip(" ,"):
        raise ValueError(f"unexpected text {parts[0].strip()!r} in ${name}")
    values: dict[str, list] = {}
    for k in range(1, len(parts) - 2, 3):
        var, idx, vals = parts[k].upper(), parts[k + 1], _parse_values(parts[k + 2])
        start = int(idx) - 1 if idx else 0
        cur = values.setdefault(var, [])
        cur.extend([None] * (start + len(vals) - len(cur)))
        cur[start:start + len(vals)] = vals
    return name, values


def _merge_namelists(into: dict, name: str, values: dict[str, list]) -> None:
    nl = into.setdefault(name, {})
    for var, vals in values.items():
        cur = list(nl.get(var, []))
        for i, v in enumerate(vals):
            if v is None:
                continue
            if i >= len(cur):
                cur.extend([None] * (i + 1 - len(cur)))
            cur[i] = v
        nl[var] = cur


@dataclass
class _Cards:
    namelists: dict = field(default_factory=dict)
    dim: str | None = None
    deriv: str | None = None
    case_id: str = ""
    save: bool = False


def _parse_cards(lines: list[tuple[int, str]], where) -> _Cards:
    cards = _Cards()
    buf: list[str] | None = None
    start = 0
    for lineno, raw in lines:
        s = raw.strip()
        if buf is not None:
            buf.append(s)
            if "$" in s or re.search(r"&END|/\s*$", s, re.I):
                _finish_namelist(cards, " ".join(buf), where, start)
                buf = None
            continue
        if not s or s.startswith("*"):
            continue
        up = s.upper()
        if s[0] in "$&":
            buf, start = [s], lineno
            rest = re.sub(r"^[$&]\s*[A-Za-z][A-Za-z0-9]*", "", s)
            if "$" in rest or re.search(r"&END|/\s*$", rest, re.I):
                _finish_namelist(cards, s, where, lineno)
                buf = None
        elif m := re.match(r"CASEID\s*(.*)$", s, re.I):
            cards.case_id = m.group(1).strip()
        elif m := re.match(r"DIM\s+(\w+)", up):
            cards.dim = _UNIT_WORDS.get(m.group(1), m.group(1))
        elif m := re.match(r"DERIV\s+(\w+)", up):
            cards.deriv = "RAD" if m.group(1).startswith("RAD") else "DEG"
        elif up.startswith("SAVE"):
            cards.save = True
    if buf is not None:
        _finish_namelist(cards, " ".join(buf), where, start)
    return cards


def _finish_namelist(cards: _Cards, text: str, where, lineno: int) -> None:
    try:
        name, values = _parse_namelist(text)
    except ValueError as exc:
        raise ConfigError(f"{where(lineno)}: cannot read the echoed namelist: {exc}") from None
    _merge_namelists(cards.namelists, name, values)


def _nl_numbers(namelists: dict, name: str, var: str) -> list[float] | None:
    vals = namelists.get(name, {}).get(var)
    if not vals:
        return None
    out = [v for v in vals if isinstance(v, float)]
    return out or None


def _nl_number(namelists: dict, name: str, var: str) -> float | None:
    vals = _nl_numbers(namelists, name, var)
    return vals[0] if vals else None


# ---------------------------------------------------------------------------------------------
# for006 listing


_STATIC_TITLE = re.compile(r"^\s*STATIC AERODYNAMICS FOR\s+(.+?)\s*$")
_INTERFERENCE_TITLE = re.compile(r"^\s*CARRYOVER INTERFERENCE FACTORS\s*-\s*FIN SET\s+(\d+)")
_DYNAMIC_TITLE = re.compile(r"^\s*([A-Z][A-Z0-9 +\-,]*?)\s+DYNAMIC DERIVATIVES\s*$")
_FC = {
    "mach": re.compile(rf"MACH NO\.?\s*=\s*({_NUM})"),
    "sref": re.compile(rf"REF AREA\s*=\s*({_NUM})\s*([A-Z]*)"),
    "xcg": re.compile(rf"MOMENT CENTER\s*=\s*({_NUM})\s*([A-Z]*)"),
    "lref": re.compile(rf"(?<!LAT )REF LENGTH\s*=\s*({_NUM})\s*([A-Z]*)"),
    "latref": re.compile(rf"LAT REF LENGTH\s*=\s*({_NUM})\s*([A-Z]*)"),
}
_PER = re.compile(r"\(PER (RADIAN|DEGREE)\)")


@dataclass
class _Page:
    start: int              # index of the first line
    end: int                # index past the last line
    number: int | None      # printed page number
    case: int | None        # printed case number
    ordinal: int

    @property
    def label(self) -> str:
        if self.number is not None:
            return f"page {self.number}"
        return f"page #{self.ordinal} (unnumbered)"


@dataclass
class _Table:
    columns: list[str]
    bounds: list[float]     # right boundary of each column (for blank-field rows)
    page: _Page
    line: int               # 1-based line of the header


@dataclass
class _Block:
    """Values of one (case, configuration, kind): mach → column → alpha → value."""

    title: str
    data: dict = field(default_factory=dict)
    locations: list = field(default_factory=list)    # (page label, line) per table
    deriv_units: set = field(default_factory=set)


class _For006:
    def __init__(self, path: Path, require_end: bool = True) -> None:
        self.path = path
        self.require_end = require_end
        self.lines = _read_lines(path)
        self.pages = self._split_pages()
        self.cards: dict[int, _Cards] = {}
        self.blocks: dict[tuple[int, str, str], _Block] = {}
        self.printed: dict[int, dict] = {}        # case → printed reference quantities
        self.units_line: dict[int, str] = {}      # case → "THE INPUT UNITS ARE IN …"
        self.scale: dict[int, float] = {}
        self.interference: dict[int, dict[int, dict[float, dict[str, float]]]] = {}

    # -- locations
    def page_of(self, idx: int) -> _Page | None:
        for p in self.pages:
            if p.start <= idx < p.end:
                return p
        return None

    def where(self, idx: int) -> str:
        p = self.page_of(idx)
        page = f"{p.label}, " if p else ""
        return f"{self.path}: {page}line {idx + 1}"

    def _split_pages(self) -> list[_Page]:
        starts = [i for i, s in enumerate(self.lines)
                  if "MISSILE DATCOM" in s.upper() and "*****" in s]
        if not starts or starts[0] != 0:
            starts = [0, *starts]
        pages = []
        for k, i in enumerate(starts):
            end = starts[k + 1] if k + 1 < len(starts) else len(self.lines)
            head = " ".join(self.lines[i:min(i + 2, end)])
            pm = re.search(r"PAGE\s+(\d+)", head)
            cm = re.search(r"CASE\s+(\d+)", self.lines[i]) if i < len(self.lines) else None
            pages.append(_Page(i, end, int(pm.group(1)) if pm else None,
                               int(cm.group(1)) if cm else None, k + 1))
        return pages

    # -- driver
    def parse(self) -> DatcomOutput:
        if not self.lines:
            raise ConfigError(f"{self.path}: empty file, not a Missile DATCOM listing")
        if not any("DATCOM" in s.upper() for s in self.lines[:5]):
            raise ConfigError(f"{self.path}: line 1: not a Missile DATCOM for006 listing (no "
                              f"'MISSILE DATCOM' banner)")
        case_no = 1
        pending: dict | None = None
        for page in self.pages:
            if page.case is not None:
                case_no = page.case
            pending = self._page(page, case_no, pending)
        if self.require_end and not any("END OF JOB" in s.upper() for s in self.lines[-5:]):
            last = len(self.lines) - 1
            raise ConfigError(f"{self.where(last)}: the listing ends without '*** END OF JOB "
                              f"***' (file truncated? require_end=False reads it anyway)")
        cases = self._build()
        if not cases:
            raise ConfigError(f"{self.path}: no 'STATIC AERODYNAMICS FOR …' or '… DYNAMIC "
                              f"DERIVATIVES' block in {len(self.pages)} pages (did the run "
                              f"fail? see its error messages)")
        return DatcomOutput(str(self.path), tuple(cases))

    def _page(self, page: _Page, case_no: int, pending: dict | None) -> dict | None:
        lines = self.lines
        body = range(page.start, page.end)
        for i in body:
            up = lines[i].upper()
            if m := re.search(r"INPUT UNITS ARE IN (\w+)", up):
                self.units_line[case_no] = _UNIT_WORDS.get(m.group(1), m.group(1))
                if s := re.search(rf"SCALE FACTOR IS\s*({_NUM})", up):
                    self.scale[case_no] = float(s.group(1))
        for i in body:
            if "FOLLOWING ARE THE CARDS INPUT FOR THIS CASE" in lines[i].upper():
                self._echo(i + 1, page, case_no)
                return None
        for i in body:
            if m := _INTERFERENCE_TITLE.match(lines[i].upper()):
                self._interference_page(page, case_no, int(m.group(1)), i)
                return None
        title = kind = None
        for i in range(page.start + 1, min(page.start + 7, page.end)):
            s = lines[i].upper()
            if m := _STATIC_TITLE.match(s):
                title, kind = m.group(1), "static"
                break
            if m := _DYNAMIC_TITLE.match(s):
                title, kind = m.group(1), "dynamic"
                break
        if kind is None:
            return None
        return self._block_page(page, case_no, kind, title, pending)

    def _interference_page(self, page: _Page, case_no: int, fin_set: int, title: int) -> None:
        """The α = 0 row of a carry-over interference factor table (module `DatcomCase`)."""
        mach = None
        for i in range(page.start, title):
            if m := _FC["mach"].search(self.lines[i].upper()):
                mach = _to_float(m.group(1))
        if mach is None:
            raise ConfigError(f"{self.where(title)}: interference factors of fin set {fin_set} "
                              f"(case {case_no}) without a 'MACH NO =' line above them")
        cols = None
        for i in range(title + 1, page.end):
            toks = self.lines[i].split()
            if cols is None:
                if toks and toks[0].upper() == "ALPHA":
                    cols = [t.upper() for t in toks]
                continue
            if not toks:
                continue
            if not all(_is_number(t) for t in toks):
                break
            if len(toks) != len(cols):
                raise ConfigError(f"{self.where(i)}: interference row {self.lines[i].strip()!r} "
                                  f"has {len(toks)} values for the columns {cols}")
            row = dict(zip(cols, (_to_float(t) for t in toks), strict=True))
            if abs(row["ALPHA"]) < 1e-9:
                want = ("K-W(B)", "K-B(W)", "KK-W(B)", "KK-B(W)")
                if not set(want) <= set(row):
                    raise ConfigError(f"{self.where(i)}: interference table without the "
                                      f"columns {list(want)} (it has {cols})")
                self.interference.setdefault(case_no, {}).setdefault(fin_set, {})[mach] = {
                    k: row[k] for k in want}
                return

    def _echo(self, i: int, page: _Page, case_no: int) -> None:
        lines: list[tuple[int, str]] = []
        while i < page.end:
            s = self.lines[i]
            up = s.strip().upper()
            if re.match(r"THE (BOUNDARY LAYER|INPUT UNITS)", up):
                break
            lines.append((i, s))
            i += 1
            if up.startswith("NEXT CASE"):
                break
        cards = _parse_cards(lines, self.where)
        prev = self.cards.get(case_no - 1)
        if prev is not None and prev.save:
            merged: dict = {}
            for name, vals in prev.namelists.items():
                _merge_namelists(merged, name, vals)
            for name, vals in cards.namelists.items():
                _merge_namelists(merged, name, vals)
            cards.namelists = merged
            cards.dim = cards.dim or prev.dim
            cards.deriv = cards.deriv or prev.deriv
        self.cards[case_no] = cards

    def _block_page(self, page: _Page, case_no: int, kind: str, title: str,
                    pending: dict | None) -> dict | None:
        config = _config_name(title)
        block = self.blocks.setdefault((case_no, config, kind), _Block(title))
        lines = self.lines
        fc: dict[str, tuple[float, str]] = {}
        per = None
        for i in range(page.start, page.end):
            s = lines[i].upper()
            for key, rx in _FC.items():
                if key not in fc and (m := rx.search(s)):
                    fc[key] = (_to_float(m.group(1)), m.group(2) if m.lastindex > 1 else "")
            if per is None and (m := _PER.search(s)):
                per = "RAD" if m.group(1) == "RADIAN" else "DEG"
        if "mach" in fc:
            mach = fc["mach"][0]
        elif pending and pending["key"] == (case_no, config, kind):
            mach = pending["mach"]
        else:
            raise ConfigError(f"{self.where(page.start)}: {kind} block '{title}' (case "
                              f"{case_no}) has no 'MACH NO =' line: cannot tell its Mach number")
        if per:
            block.deriv_units.add(per)
        pr = self.printed.setdefault(case_no, {})
        for key in ("sref", "lref", "latref", "xcg"):
            if key in fc and key not in pr:
                pr[key] = fc[key]
        mach_data = block.data.setdefault(mach, {})

        table: _Table | None = None
        if pending and pending["key"] == (case_no, config, kind) and pending["table"]:
            table = pending["table"]       # a table cut by the page break may continue here
        n_tables = 0
        open_table = None
        i = page.start + 2
        while i < page.end:
            s = lines[i]
            toks = s.split()
            if toks and toks[0].upper() == "ALPHA" and len(toks) >= 2 and all(
                    re.search(r"[A-Za-z]", t) for t in toks):
                table = self._header(s, page, i)
                n_tables += 1
                block.locations.append((page.label, i + 1))
                rows = 0
                i += 1
                # blank lines and sub-header lines may precede the first row
                while i < page.end and not self._is_row(lines[i]):
                    if lines[i].strip() and self._header_like(lines[i]):
                        break
                    i += 1
                    if i - table.line > 4:
                        break
                while i < page.end and self._is_row(lines[i]):
                    self._row(lines[i], i, table, mach_data, block, kind, case_no)
                    rows += 1
                    i += 1
                if rows == 0:
                    raise ConfigError(f"{self.where(table.line - 1)}: table '{' '.join(toks)}' "
                                      f"of {kind} block '{title}' (case {case_no}, Mach "
                                      f"{mach:g}) has no rows")
                open_table = table if i >= page.end else None
                continue
            if table is not None and n_tables == 0 and self._is_row(s):
                # rows continued from the previous page without a repeated header
                while i < page.end and self._is_row(lines[i]):
                    self._row(lines[i], i, table, mach_data, block, kind, case_no)
                    i += 1
                n_tables += 1
                open_table = table if i >= page.end else None
                continue
            i += 1
        if n_tables == 0:
            raise ConfigError(f"{self.where(page.start)}: {kind} block '{title}' (case "
                              f"{case_no}, Mach {mach:g}) has no 'ALPHA …' table (file "
                              f"truncated or layout not recognised)")
        return {"key": (case_no, config, kind), "mach": mach, "table": open_table}

    @staticmethod
    def _header_like(s: str) -> bool:
        toks = s.split()
        return bool(toks) and toks[0].upper() == "ALPHA"

    @staticmethod
    def _is_row(s: str) -> bool:
        toks = s.split()
        return bool(toks) and _is_number(toks[0])

    def _header(self, s: str, page: _Page, i: int) -> _Table:
        spans = [(m.start(), m.end(), m.group()) for m in re.finditer(r"\S+", s)]
        names: list[str] = []
        for _, _, tok in spans:
            name = _column_name(tok)
            base, k = name, 2
            while name in names:
                name, k = f"{base}_{k}", k + 1
            names.append(name)
        names[0] = "ALPHA"
        bounds = [(spans[k][1] + spans[k + 1][0]) / 2 for k in range(len(spans) - 1)]
        bounds.append(math.inf)
        return _Table(names, bounds, page, i + 1)

    def _row(self, s: str, i: int, table: _Table, mach_data: dict, block: _Block, kind: str,
             case_no: int) -> None:
        toks = list(_TOKEN.finditer(s))
        rest = _TOKEN.sub(" ", s)
        if rest.strip():
            raise ConfigError(f"{self.where(i)}: cannot read table row {s.strip()!r} "
                              f"(unexpected text {rest.strip()!r})")
        ncol = len(table.columns)
        values = [math.nan] * ncol
        if len(toks) == ncol:
            values = [_to_float(t.group()) for t in toks]
        elif len(toks) < ncol:
            taken = set()
            for t in toks:
                col = next(k for k, b in enumerate(table.bounds) if t.end() <= b + 0.5)
                if col in taken:
                    raise ConfigError(f"{self.where(i)}: cannot read table row {s.strip()!r}: "
                                      f"two values under column {table.columns[col]}")
                taken.add(col)
                values[col] = _to_float(t.group())
        else:
            raise ConfigError(f"{self.where(i)}: table row {s.strip()!r} has {len(toks)} values "
                              f"for {ncol} columns {table.columns}")
        alpha = values[0]
        if not math.isfinite(alpha):
            raise ConfigError(f"{self.where(i)}: table row {s.strip()!r} has no angle of attack")
        for name, v in zip(table.columns[1:], values[1:], strict=True):
            col = mach_data.setdefault(name, {})
            old = col.get(alpha)
            if old is not None and not (old[0] == v or (math.isnan(old[0]) and math.isnan(v))):
                raise ConfigError(f"{self.where(i)}: {name} at α = {alpha:g}° is printed twice "
                                  f"with different values ({old[0]:g} at line {old[1]}, {v:g}) "
                                  f"in {kind} block '{block.title}' of case {case_no}")
            col[alpha] = (v, i + 1)

    # -- assembling the cases
    def _build(self) -> list[DatcomCase]:
        cases: list[DatcomCase] = []
        configs: dict[tuple[int, str], dict[str, _Block]] = {}
        for (case_no, config, kind), block in self.blocks.items():
            configs.setdefault((case_no, config), {})[kind] = block
        for (case_no, config), kinds in configs.items():
            cards = self.cards.get(case_no, _Cards())
            nl = cards.namelists
            want_mach = _nl_numbers(nl, "FLTCON", "MACH")
            nmach = _nl_number(nl, "FLTCON", "NMACH")
            if want_mach and nmach:
                want_mach = want_mach[:int(nmach)]
            want_alpha = _nl_numbers(nl, "FLTCON", "ALPHA")
            nalpha = _nl_number(nl, "FLTCON", "NALPHA")
            if want_alpha and nalpha:
                want_alpha = want_alpha[:int(nalpha)]
            arrays: dict[str, dict[str, np.ndarray]] = {}
            mach_grid = alpha_grid = None
            for kind in ("static", "dynamic"):
                block = kinds.get(kind)
                if block is None:
                    continue
                m, a, cols = self._grid(block, case_no, config, kind, want_mach, want_alpha)
                if mach_grid is None:
                    mach_grid, alpha_grid = m, a
                elif not (np.allclose(m, mach_grid) and np.allclose(a, alpha_grid)):
                    loc = block.locations[-1]
                    raise ConfigError(f"{self.path}: {loc[0]}, line {loc[1]}: dynamic block of "
                                      f"{config!r} (case {case_no}) covers Mach {list(m)} α "
                                      f"{list(a)}, the static block Mach {list(mach_grid)} α "
                                      f"{list(alpha_grid)}")
                arrays[kind] = cols
            derivs = set().union(*(b.deriv_units for b in kinds.values()))
            if len(derivs) > 1:
                raise ConfigError(f"{self.path}: case {case_no} {config!r}: derivatives printed "
                                  f"both per radian and per degree")
            deriv = derivs.pop() if derivs else (cards.deriv or "DEG")
            length = self._length_unit(case_no, cards)
            cases.append(DatcomCase(
                configuration=config, mach=mach_grid, alpha_deg=alpha_grid,
                static=arrays.get("static", {}), dynamic=arrays.get("dynamic", {}),
                reference=self._reference(case_no, nl), units=(length, deriv), number=case_no,
                case_id=cards.case_id, nose_station=_nl_number(nl, "AXIBOD", "X0") or 0.0,
                inputs=nl, source=str(self.path),
                interference=self._interference_on(case_no, mach_grid)))
        return cases

    def _interference_on(self, case_no: int, mach: np.ndarray) -> dict:
        """fin set → factor → (n_m,) on the case's Mach grid (a set printed at other Mach
        numbers than the coefficients is an error)."""
        out = {}
        for fin_set, by_mach in sorted(self.interference.get(case_no, {}).items()):
            printed = sorted(by_mach)
            snapped = _snap(printed, list(mach), 0.0051)
            if sorted(snapped) != sorted(float(m) for m in mach):
                raise ConfigError(f"{self.path}: case {case_no}: interference factors of fin "
                                  f"set {fin_set} at Mach {printed}, coefficients at "
                                  f"{list(mach)}")
            at = dict(zip(snapped, printed, strict=True))
            out[fin_set] = {k: np.array([by_mach[at[float(m)]][k] for m in mach])
                            for k in ("K-W(B)", "K-B(W)", "KK-W(B)", "KK-B(W)")}
        return out

    def _grid(self, block: _Block, case_no: int, config: str, kind: str,
              want_mach: list[float] | None, want_alpha: list[float] | None):
        loc = block.locations[-1] if block.locations else ("?", 0)
        here = f"{self.path}: {loc[0]}, line {loc[1]}"
        printed_m = list(block.data)
        machs = _snap(printed_m, want_mach, 0.0051)
        if want_mach and len(set(machs)) < len(want_mach):
            missing = [m for m in want_mach if m not in machs]
            raise ConfigError(f"{here}: {kind} block '{block.title}' of case {case_no} stops "
                              f"after Mach {printed_m[-1]:g}: $FLTCON lists Mach {want_mach}, "
                              f"no block for {missing} (file truncated?)")
        order = np.argsort(machs)
        mach_sorted = [machs[k] for k in order]
        if any(b <= a for a, b in zip(mach_sorted, mach_sorted[1:], strict=False)):
            raise ConfigError(f"{here}: case {case_no} {config!r}: Mach numbers {machs} repeat")
        alphas_printed = sorted({a for md in block.data.values() for col in md.values()
                                 for a in col})
        alphas = _snap(alphas_printed, want_alpha, 0.0051)
        if want_alpha and len(alphas) < len(want_alpha):
            raise ConfigError(f"{here}: {kind} block '{block.title}' of case {case_no} has α "
                              f"{alphas} but $FLTCON lists {want_alpha} (file truncated?)")
        amap = dict(zip(alphas_printed, alphas, strict=True))
        alpha_sorted = sorted(alphas)
        names = list(dict.fromkeys(n for md in block.data.values() for n in md))
        out: dict[str, np.ndarray] = {}
        for name in names:
            arr = np.full((len(mach_sorted), len(alpha_sorted)), np.nan)
            for im, k in enumerate(order):
                md = block.data[printed_m[k]]
                col = md.get(name)
                if col is None:
                    raise ConfigError(f"{here}: {kind} block '{block.title}' of case {case_no}: "
                                      f"column {name} is missing at Mach {printed_m[k]:g} "
                                      f"(present at other Mach numbers; file truncated?)")
                got = {amap[a]: v for a, (v, _) in col.items()}
                for ia, a in enumerate(alpha_sorted):
                    if a not in got:
                        last = max(ln for _, ln in col.values())
                        raise ConfigError(f"{self.where(last - 1)}: {kind} block "
                                          f"'{block.title}' of case {case_no}, Mach "
                                          f"{printed_m[k]:g}: column {name} has no row for α = "
                                          f"{a:g}° (table cut short; file truncated?)")
                    arr[im, ia] = got[a]
            out[name] = arr
        return np.array(mach_sorted), np.array(alpha_sorted), out

    def _length_unit(self, case_no: int, cards: _Cards) -> str:
        for key in ("sref", "lref", "xcg"):
            unit = self.printed.get(case_no, {}).get(key, (0, ""))[1]
            if unit in _UNIT_WORDS:
                return _UNIT_WORDS[unit]
        return cards.dim or self.units_line.get(case_no) or "FT"

    def _reference(self, case_no: int, nl: dict) -> DatcomReference | None:
        pr = self.printed.get(case_no, {})
        scaled = abs(self.scale.get(case_no, 1.0) - 1.0) > 1e-12
        vals = {}
        for key, var in (("sref", "SREF"), ("lref", "LREF"), ("latref", "LATREF"),
                         ("xcg", "XCG")):
            echo = None if scaled else _nl_number(nl, "REFQ", var)
            if key == "xcg" and not scaled:
                echo = _nl_number(nl, "REFQ", "XMRP") or echo
            printed = pr.get(key, (None,))[0]
            vals[key] = echo if echo is not None else printed
        if vals["latref"] is None:
            vals["latref"] = vals["lref"]
        if vals["xcg"] is None:
            vals["xcg"] = 0.0
        if vals["sref"] is None or vals["lref"] is None:
            return None
        return DatcomReference(**vals)


def read_for006(path: str | Path, *, require_end: bool = True) -> DatcomOutput:
    """Read a Missile DATCOM printed listing (``for006.dat``).

    Every "STATIC AERODYNAMICS FOR …" and "… DYNAMIC DERIVATIVES" block of every case is read
    (all tables starting with an ``ALPHA`` header: CN CM CA CY CLN CLL, CL CD CL/CD X-C.P., CNA
    CMA CYB CLNB CLLB, CNQ CMQ CAQ CNAD CMAD, CYR CLNR CLLR CYP CLNP CLLP, …), at each Mach
    number, across page breaks. Reference quantities come from the echoed $REFQ (more digits
    than the printed ones), Mach and α values from the echoed $FLTCON when printed rounded.

    Raises
    ------
    ConfigError
        naming the file, page and line, for a block that cannot be read, a table cut short,
        a Mach number missing against $FLTCON, or (with ``require_end``) a listing whose last
        lines lack "*** END OF JOB ***" (truncated).
    """
    return _For006(Path(path), require_end).parse()


# ---------------------------------------------------------------------------------------------
# for004 data file


_CONTENTS = re.compile(r"CONTENTS\s*OF\s+(\w+)\s*,\s*(\d+)\s*,\s*FROM\s*(\d+)\s*TO\s*(\d+)", re.I)


def read_for004(path: str | Path, *, decode: bool = True, db1_unit: str = "RAD") -> dict:
    """Read a Missile DATCOM ``for004.dat`` (output of ``WRITE FLC/SB1/DB1`` cards).

    Returns a dict with

    ``blocks``
        list (one entry per repetition, DATCOM writes one per Mach number) of dicts
        ``{"FLC": array, "SB1": array, "DB1": array, …}`` of the raw values.
    and, when ``decode`` is true (needs FLC and SB1 blocks, one repetition per Mach):
    ``nalpha``, ``alpha_deg`` (n_a,), ``beta``, ``phi``, ``nmach``, ``mach`` (n_m,),
    ``altitude``, ``reynolds``, ``velocity``, ``temperature``, ``pressure`` (n_m,) (FLC slots
    [0], [1:21], [21], [22], [23], [24:44], [44:64], [64:84], [84:104], [104:124], [124:144]);
    ``static``: CN CM CA CY CLN CLL CNA CMA CYB CLNB CLLB → (n_m, n_a) from the 20-slot arrays of
    SB1 (the five derivatives converted from SB1's per degree to per radian); ``dynamic``:
    CNQ CMQ CAQ CYQ CLNQ CLLQ CNR CMR CAR CYR CLNR CLLR CNP CMP CAP CYP CLNP CLLP CNAD CMAD →
    (n_m, n_a) from DB1 (``db1_unit``: the unit DB1 is stored in, converted to per radian);
    ``source``.
    """
    path = Path(path)
    lines = _read_lines(path)
    blocks: list[dict[str, np.ndarray]] = []
    cur: dict[str, np.ndarray] = {}
    name = None
    values: list[float] = []
    declared = 0
    head_line = 0

    def close(at: int) -> None:
        nonlocal name
        if name is None:
            return
        if not (declared - 1 <= len(values) <= declared):
            raise ConfigError(f"{path}: line {head_line}: block {name} declares {declared} "
                              f"values, {len(values)} found before line {at} (file truncated "
                              f"or damaged?)")
        if name in cur:
            blocks.append(dict(cur))
            cur.clear()
        cur[name] = np.array(values)
        name = None

    for k, s in enumerate(lines, start=1):
        if not s.strip():
            continue
        m = _CONTENTS.search(s)
        if m:
            close(k)
            name, declared, head_line = m.group(1).upper(), int(m.group(4)) - int(m.group(3)) + 1, k
            values = []
            continue
        if name is None:
            raise ConfigError(f"{path}: line {k}: data before any 'CONTENTS OF' header; not a "
                              f"for004 file")
        for tok in s.split():
            try:
                values.append(_to_float(tok))
            except ValueError:
                raise ConfigError(f"{path}: line {k}: cannot read value {tok!r} of block "
                                  f"{name}") from None
    close(len(lines) + 1)
    if cur:
        blocks.append(dict(cur))
    if not blocks:
        raise ConfigError(f"{path}: no 'CONTENTS OF' blocks; not a for004 file")
    out: dict = {"source": str(path), "blocks": blocks}
    if decode:
        out.update(_decode_for004(path, blocks, db1_unit))
    return out


def _decode_for004(path: Path, blocks: list[dict], db1_unit: str) -> dict:
    if db1_unit.upper() not in ("RAD", "DEG"):
        raise ConfigError("read_for004: db1_unit must be 'RAD' or 'DEG'")
    for k, b in enumerate(blocks):
        for need, size in (("FLC", 144), ("SB1", 220)):
            if need not in b or b[need].size < size:
                raise ConfigError(f"{path}: repetition {k + 1} has no complete {need} block "
                                  f"(write FLC,1,145 and SB1,1,220)")
    flc = blocks[0]["FLC"]
    nalpha, nmach = flc[0], flc[23]
    for what, n in (("NALPHA", nalpha), ("NMACH", nmach)):
        if not (n == int(n) and 1 <= n <= 20):
            raise ConfigError(f"{path}: FLC {what} = {n:g} is not an integer in 1..20; not a "
                              f"decodable for004 file (use decode=False for the raw blocks)")
    na, nm = int(nalpha), int(nmach)
    if len(blocks) != nm:
        raise ConfigError(f"{path}: {len(blocks)} FLC/SB1 repetitions but NMACH = {nm} (one "
                          f"per Mach number expected; file truncated?)")
    mach = flc[24:24 + nm]
    if np.any(np.diff(mach) <= 0):
        raise ConfigError(f"{path}: FLC Mach numbers {list(mach)} are not increasing")
    out = {
        "nalpha": na, "alpha_deg": flc[1:1 + na].copy(), "beta": float(flc[21]),
        "phi": float(flc[22]), "nmach": nm, "mach": mach.copy(),
        "altitude": flc[44:44 + nm].copy(), "reynolds": flc[64:64 + nm].copy(),
        "velocity": flc[84:84 + nm].copy(), "temperature": flc[104:104 + nm].copy(),
        "pressure": flc[124:124 + nm].copy(),
    }
    static = {}
    for j, nm_ in enumerate(_SB1_NAMES):
        arr = np.array([b["SB1"][20 * j:20 * j + na] for b in blocks])
        static[nm_] = arr / _DEG if nm_ in _STATIC_DERIVATIVES else arr
    out["static"] = static
    dyn = {}
    if all("DB1" in b and b["DB1"].size >= 400 for b in blocks):
        scale = 1.0 / _DEG if db1_unit.upper() == "DEG" else 1.0
        for j, nm_ in enumerate(_DB1_NAMES):
            dyn[nm_] = np.array([b["DB1"][20 * j:20 * j + na] for b in blocks]) * scale
    out["dynamic"] = dyn
    return out


def case_from_for004(data: Mapping, *, sref: float, lref: float, xcg: float,
                     latref: float | None = None, length_unit: str = "FT",
                     nose_station: float = 0.0, configuration: str = "total") -> DatcomCase:
    """A :class:`DatcomCase` from decoded :func:`read_for004` data (for004 has no reference
    quantities: give them in ``length_unit``, as in $REFQ)."""
    if "static" not in data:
        raise ConfigError("case_from_for004: give the decoded read_for004(...) result")
    unit = _UNIT_WORDS.get(length_unit.upper())
    if unit is None:
        raise ConfigError(f"case_from_for004: unknown length unit {length_unit!r}")
    alpha = np.asarray(data["alpha_deg"], dtype=float)
    order = np.argsort(alpha)
    if np.any(np.diff(alpha[order]) <= 0):
        raise ConfigError(f"{data.get('source', 'for004')}: α values {list(alpha)} repeat")

    def sort(d: Mapping) -> dict:
        return {k: np.asarray(v)[:, order] for k, v in d.items()}

    return DatcomCase(
        configuration=configuration, mach=data["mach"], alpha_deg=alpha[order],
        static=sort(data["static"]), dynamic=sort(data.get("dynamic", {})),
        reference=DatcomReference(sref, lref, lref if latref is None else latref, xcg),
        units=(unit, "RAD"), nose_station=nose_station, source=str(data.get("source", "")))


# ---------------------------------------------------------------------------------------------
# for042.csv


_META_042 = frozenset({"CASE", "MACH", "ALPHA", "RE", "REN", "ALT", "Q", "BETA", "PHI", "SREF",
                       "XCG", "XMRP", "LREF", "LATREF", "RAD?", "TRIM?", "V", "VINF", "P", "T"})


def _flag(text: str) -> float:
    t = text.strip().strip("'\"").upper().strip(".")
    if t in ("T", "TRUE", "Y", "YES"):
        return 1.0
    if t in ("F", "FALSE", "N", "NO"):
        return 0.0
    return float(t)


def read_for042(path: str | Path, *, length_unit: str = "FT", deriv_unit: str | None = None,
                configuration: str = "total") -> DatcomOutput:
    """Read the ``for042.csv`` of Missile DATCOM 2008/2011: one row per (case, Mach, α).

    Column names are matched without regard to case, quotes or order (``'MACH'``, ``mach``);
    ``X-C.P.`` becomes ``XCP``; ``SIZES`` lines and repeated header lines are skipped; empty
    cells are NaN. Rows are grouped by the ``CASE`` column (all one case without it). The
    derivative unit comes from the ``RAD?`` column when present, else ``deriv_unit`` (DATCOM's
    default ``"DEG"`` when None); lengths (SREF, LREF, LATREF, XCG/XMRP) are in ``length_unit``.
    """
    path = Path(path)
    unit = _UNIT_WORDS.get(length_unit.upper())
    if unit is None:
        raise ConfigError(f"read_for042: unknown length unit {length_unit!r}")
    try:
        text = path.read_text(encoding="utf-8-sig", errors="replace")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read: {exc}") from None
    header: list[str] | None = None
    rows: dict[str, list[tuple[int, dict[str, float]]]] = {}
    for k, cells in enumerate(csv.reader(io.StringIO(text), skipinitialspace=True), start=1):
        cells = [c.strip().strip("'\"").strip() for c in cells]
        while cells and not cells[-1]:
            cells.pop()
        if not cells or cells[0].startswith("#"):
            continue
        if cells[0].upper() == "SIZES":
            continue
        names = [_column_name(c) for c in cells]
        if "MACH" in names and "ALPHA" in names:
            header = names
            continue
        if header is None:
            raise ConfigError(f"{path}: line {k}: data before a header line naming MACH and "
                              f"ALPHA")
        if len(cells) > len(header):
            raise ConfigError(f"{path}: line {k}: {len(cells)} cells for {len(header)} columns")
        row: dict[str, float] = {}
        for col, cell in zip(header, cells + [""] * (len(header) - len(cells)), strict=True):
            if col == "CASE":
                continue
            try:
                row[col] = _flag(cell) if col.endswith("?") else _to_float(cell)
            except ValueError:
                raise ConfigError(f"{path}: line {k}, column {col}: not a number: "
                                  f"{cell!r}") from None
        case_key = cells[header.index("CASE")] if "CASE" in header else "1"
        rows.setdefault(case_key, []).append((k, row))
    if not rows:
        raise ConfigError(f"{path}: no data rows (expected a header with MACH and ALPHA)")
    cases = []
    for ordinal, (case_key, case_rows) in enumerate(rows.items(), start=1):
        cases.append(_case_from_rows(path, case_key, ordinal, case_rows, unit, deriv_unit,
                                     configuration.strip().lower()))
    return DatcomOutput(str(path), tuple(cases))


def _case_from_rows(path: Path, case_key: str, ordinal: int, rows, unit: str,
                    deriv_unit: str | None, configuration: str) -> DatcomCase:
    try:
        number = int(float(case_key))
    except ValueError:
        number = ordinal
    for k, r in rows:
        if not (math.isfinite(r.get("MACH", math.nan)) and math.isfinite(r.get("ALPHA",
                                                                                math.nan))):
            raise ConfigError(f"{path}: line {k}: MACH and ALPHA must be numbers")
    machs = sorted({r["MACH"] for _, r in rows})
    alphas = sorted({r["ALPHA"] for _, r in rows})
    seen: dict[tuple[float, float], int] = {}
    for k, r in rows:
        key = (r["MACH"], r["ALPHA"])
        if key in seen:
            raise ConfigError(f"{path}: line {k}: case {case_key}: Mach {key[0]:g}, α "
                              f"{key[1]:g} already given on line {seen[key]} (several "
                              f"deflection blocks? split the file)")
        seen[key] = k
    for m in machs:
        for a in alphas:
            if (m, a) not in seen:
                raise ConfigError(f"{path}: case {case_key}: no row for Mach {m:g}, α {a:g} "
                                  f"(incomplete grid; rows on lines {rows[0][0]}–{rows[-1][0]})")
    names = list(dict.fromkeys(n for _, r in rows for n in r if n not in _META_042))
    static: dict[str, np.ndarray] = {}
    dynamic: dict[str, np.ndarray] = {}
    for n in names:
        arr = np.full((len(machs), len(alphas)), np.nan)
        for _, r in rows:
            arr[machs.index(r["MACH"]), alphas.index(r["ALPHA"])] = r.get(n, math.nan)
        (dynamic if n in DYNAMIC_NAMES else static)[n] = arr
    first = rows[0][1]
    flags = {r.get("RAD?") for _, r in rows if "RAD?" in r}
    if flags and len(flags) == 1 and math.isfinite(next(iter(flags))):
        deriv = "RAD" if next(iter(flags)) else "DEG"
    else:
        deriv = (deriv_unit or "DEG").upper()
        if deriv not in ("RAD", "DEG"):
            raise ConfigError("read_for042: deriv_unit must be 'RAD' or 'DEG'")

    def ref(name: str) -> float | None:
        v = first.get(name)
        return v if v is not None and math.isfinite(v) else None

    sref, lref = ref("SREF"), ref("LREF")
    reference = None
    if sref is not None and lref is not None:
        xcg = ref("XMRP") if ref("XMRP") is not None else (ref("XCG") or 0.0)
        reference = DatcomReference(sref, lref, ref("LATREF") or lref, xcg)
    return DatcomCase(configuration=configuration, mach=np.array(machs),
                      alpha_deg=np.array(alphas), static=static, dynamic=dynamic,
                      reference=reference, units=(unit, deriv), number=number,
                      case_id="" if case_key == str(number) else case_key, source=str(path))


# ---------------------------------------------------------------------------------------------
# conversion to AeroTable


_DYNAMIC_TO_TABLE = {"CNQ": "cnq", "CMQ": "cmq", "CNAD": "cn_alphadot", "CMAD": "cm_alphadot",
                     "CLLP": "clp"}


def _at_zero(values: np.ndarray, alpha_rad: np.ndarray, what: str, where: str) -> np.ndarray:
    """Value of each row at α = 0 (the α = 0 column, else PCHIP interpolation)."""
    hit = np.flatnonzero(np.isclose(alpha_rad, 0.0, atol=1e-12))
    if hit.size:
        return values[:, hit[0]]
    if not (alpha_rad[0] < 0.0 < alpha_rad[-1]):
        raise ConfigError(f"{where}: α = 0 is outside the α range "
                          f"[{np.degrees(alpha_rad[0]):g}°, {np.degrees(alpha_rad[-1]):g}°]: "
                          f"cannot evaluate {what} at α = 0")
    return PchipInterpolator(alpha_rad, values, axis=1)(0.0)


def _slope_at_zero(values: np.ndarray, alpha_rad: np.ndarray, what: str, where: str):
    if alpha_rad.size < 2 or not (alpha_rad[0] <= 0.0 <= alpha_rad[-1]):
        raise ConfigError(f"{where}: cannot take the slope of {what} at α = 0 from α = "
                          f"{list(np.degrees(alpha_rad))}°")
    if alpha_rad.size == 2:
        return (values[:, 1] - values[:, 0]) / (alpha_rad[1] - alpha_rad[0])
    return PchipInterpolator(alpha_rad, values, axis=1).derivative()(0.0)


def to_aero_table(case: DatcomCase, *, nose_station: float | None = None,
                  out_of_range: str = "error", alpha_axis: bool = True, missing: str = "error",
                  name: str | None = None) -> AeroTable:
    """Convert one DATCOM configuration to an SI :class:`AeroTable`.

    Parameters
    ----------
    case
        from :func:`read_for006`, :func:`read_for042` or :func:`case_from_for004`.
    nose_station
        station of the nose tip in the DATCOM axes, in the file's length unit; default the
        case's ``X0`` ($AXIBOD, 0 when not given).
    out_of_range
        the table's policy, ``"error"`` or ``"clamp"``.
    alpha_axis
        give ``cn``, ``cm``, ``ca`` over (Mach, α) (when the case has ≥ 2 α values); otherwise
        a Mach-only table with ``ca`` at α = 0.
    missing
        what to do with NaN (``*****``, ``NDM``…) among the values used: ``"error"``;
        ``"drop_alpha"``: drop the α columns where ``cn``/``cm``/``ca`` have a NaN;
        ``"drop_coefficient"``: leave out every coefficient with a NaN.
    name
        table name, default the configuration name.

    Returns a table with (all per radian, lengths in m, stations from the nose tip):
    ``cn_alpha``, ``cm_alpha`` (CNA, CMA at α = 0, or the slope of CN, CM when the listing has
    no derivative table), ``cp`` = (XCG − X0) − (CMα/CNα)·LREF, ``ca`` (α = 0 or 2-D), ``cn``,
    ``cm`` (2-D), and when present ``cnq``, ``cmq``, ``cn_alphadot``, ``cm_alphadot`` (CNQ,
    CMQ, CNAD, CMAD at α = 0) and ``clp`` (CLLP at α = 0, rescaled by (LATREF/LREF)² to the
    table's single reference length). Moments are about ``moment_reference`` = XCG − X0.
    """
    # Read whole (over 120 lines): the DATCOM case's columns mapped to the table's, one
    # coefficient after another.
    if missing not in ("error", "drop_alpha", "drop_coefficient"):
        raise ConfigError("to_aero_table: missing must be 'error', 'drop_alpha' or "
                          "'drop_coefficient'")
    where = f"{case.source or 'DATCOM'}: case {case.number} {case.configuration!r}"
    if case.reference is None:
        raise ConfigError(f"{where}: no reference area/length (give them to the reader)")
    if not case.static:
        raise ConfigError(f"{where}: no static coefficients (only "
                          f"{sorted(case.dynamic)}); pick a configuration with a 'STATIC "
                          f"AERODYNAMICS' block")
    length, deriv = case.units
    try:
        f = _LENGTH_TO_M[length]
    except KeyError:
        raise ConfigError(f"{where}: unknown length unit {length!r}") from None
    per_rad = 1.0 if deriv == "RAD" else 1.0 / _DEG
    ref = case.reference
    x0 = case.nose_station if nose_station is None else float(nose_station)
    alpha = np.radians(case.alpha_deg)
    st = case.static

    grid = {k: st[k] for k in ("CN", "CM", "CA") if k in st}
    keep = np.ones(alpha.size, dtype=bool)
    if missing == "drop_alpha" and grid:
        for arr in grid.values():
            keep &= np.all(np.isfinite(arr), axis=0)
        if not keep.any():
            raise ConfigError(f"{where}: every α column has a missing CN/CM/CA value")
    alpha_k = alpha[keep]

    coefs: dict[str, np.ndarray] = {}
    problems: list[str] = []

    def put(key: str, arr: np.ndarray, what: str) -> None:
        arr = np.asarray(arr, dtype=float)
        if np.all(np.isfinite(arr)):
            coefs[key] = arr
        elif missing == "drop_coefficient":
            return
        else:
            bad = np.argwhere(~np.isfinite(arr))[0]
            at = f"Mach {case.mach[bad[0]]:g}" + (
                f", α {np.degrees(alpha_k[bad[1]]):g}°" if arr.ndim == 2 else "")
            problems.append(f"{key} ({what}) is missing at {at}")

    def sub(arr: np.ndarray) -> np.ndarray:
        return arr[:, keep]

    # normal-force and moment slopes at α = 0
    slopes = {}
    for key, col, base in (("cn_alpha", "CNA", "CN"), ("cm_alpha", "CMA", "CM")):
        if col in st:
            slopes[key] = _at_zero(sub(st[col]), alpha_k, col, where) * per_rad
        elif base in st:
            slopes[key] = _slope_at_zero(sub(st[base]), alpha_k, base, where)
        else:
            raise ConfigError(f"{where}: neither {col} nor {base} is in the case")
        put(key, slopes[key], col if col in st else f"slope of {base}")
    xref = (ref.xcg - x0) * f
    lref = ref.lref * f
    if "cn_alpha" in coefs and "cm_alpha" in coefs:
        with np.errstate(divide="ignore", invalid="ignore"):
            cp = xref - coefs["cm_alpha"] / coefs["cn_alpha"] * lref
        put("cp", cp, "−CMα/CNα·LREF from the moment centre")
    two_d = alpha_axis and alpha_k.size >= 2
    if "CA" in st:
        put("ca", sub(st["CA"]) if two_d else _at_zero(sub(st["CA"]), alpha_k, "CA", where),
            "CA")
    if two_d:
        for key, col in (("cn", "CN"), ("cm", "CM")):
            if col in st:
                put(key, sub(st[col]), col)
    lat = (ref.latref / ref.lref) ** 2
    for col, key in _DYNAMIC_TO_TABLE.items():
        if col in case.dynamic:
            arr = np.asarray(case.dynamic[col], dtype=float)
            val = arr if arr.ndim == 1 else _at_zero(arr[:, keep], alpha_k, col, where)
            put(key, val * per_rad * (lat if col == "CLLP" else 1.0), col)
    if problems:
        raise ConfigError(f"{where}: " + "; ".join(problems)
                          + " (missing='drop_alpha' or 'drop_coefficient' to leave them out)")
    if missing == "drop_alpha" and not keep.all():
        warnings.warn(f"{where}: dropped α = {list(case.alpha_deg[~keep])}° (missing values)",
                      stacklevel=2)
    return AeroTable(
        name=name or case.configuration, mach=case.mach, coefficients=coefs,
        reference_area=ref.sref * f * f, reference_length=lref, moment_reference=xref,
        alpha=alpha_k if two_d else None, out_of_range=out_of_range,
        source=f"Missile DATCOM {case.source} case {case.number}"
               + (f" ({case.case_id})" if case.case_id else "") + f" {case.configuration}",
    )


_NOSE_SHAPES = {1: "tangent-ogive", 0: "conical"}  # DATCOM TNOSE: 0 = cone, 1 = ogive


def vehicle_from_case(case: DatcomCase, *, material=None, wall_thickness: float = 0.003,
                      name: str | None = None):
    """The parametric `Vehicle` (SI) of a DATCOM case, from its echoed ``$AXIBOD`` and
    ``$FINSET1`` namelists: a conical (TNOSE = 0) or tangent-ogive (TNOSE = 1) nose of LNOSE ×
    DNOSE, one centre body LCENTR × DCENTR, and one fin set of NPANEL trapezoidal panels (root and
    tip CHORD, exposed span from SSPAN, leading-edge SWEEP, root leading edge XLE, thickness
    2·ZUPPER × the mean aerodynamic chord, roll PHIF of the first panel).

    The structure (``material``, default aluminium 6061-T6, and ``wall_thickness`` [m]) is not
    in a DATCOM input; give it when the vehicle is meshed. Other body forms (afterbodies,
    boat tails, several fin sets, non-trapezoidal panels) raise a ConfigError naming the input.
    """
    import math

    from ..geometry import BodySection, FinSet, NoseCone, Vehicle
    from ..materials import LIBRARY

    where = f"{case.source or 'DATCOM case'} ({case.configuration})"
    mat = material if material is not None else LIBRARY["aluminium-6061-t6"]
    ax = case.inputs.get("AXIBOD")
    fs = case.inputs.get("FINSET1")
    if not ax or not fs:
        raise ConfigError(f"{where}: the case echoes no $AXIBOD and $FINSET1 namelists")
    if ax.get("LAFT") and any(float(v) > 0 for v in ax["LAFT"]):
        raise ConfigError(f"{where}: $AXIBOD LAFT: afterbodies are not supported here")
    if any(k.startswith("FINSET") and k != "FINSET1" for k in case.inputs):
        raise ConfigError(f"{where}: several fin sets are not supported here")
    f = _LENGTH_TO_M[case.units[0]]

    def one(nl, key, nl_name):
        vals = nl.get(key)
        if not vals:
            raise ConfigError(f"{where}: ${nl_name} {key} is missing")
        return float(vals[0])

    tnose = int(one(ax, "TNOSE", "AXIBOD")) if ax.get("TNOSE") else 1
    if tnose not in _NOSE_SHAPES:
        raise ConfigError(f"{where}: $AXIBOD TNOSE = {tnose}: only 0 (cone) and 1 (ogive)")
    r = one(ax, "DNOSE", "AXIBOD") / 2 * f
    nose = NoseCone(_NOSE_SHAPES[tnose], one(ax, "LNOSE", "AXIBOD") * f, wall_thickness, mat, r)
    body = (BodySection("centre", one(ax, "LCENTR", "AXIBOD") * f,
                        one(ax, "DCENTR", "AXIBOD") * f, wall_thickness, mat),)
    chord = fs.get("CHORD") or []
    sspan = fs.get("SSPAN") or []
    if len(chord) != 2 or len(sspan) != 2:
        raise ConfigError(f"{where}: $FINSET1 must give two CHORD and two SSPAN values "
                          "(a trapezoidal panel)")
    cr, ct = (float(x) * f for x in chord)
    span = (float(sspan[1]) - float(sspan[0])) * f
    sweep = span * math.tan(math.radians(one(fs, "SWEEP", "FINSET1"))) if fs.get("SWEEP") else 0.0
    mac = 2.0 / 3.0 * (cr * cr + cr * ct + ct * ct) / (cr + ct)
    t_over_c = 2.0 * float(fs["ZUPPER"][0]) if fs.get("ZUPPER") else 0.02
    roll = math.radians(float(fs["PHIF"][0])) if fs.get("PHIF") else 0.0
    fin = FinSet(int(one(fs, "NPANEL", "FINSET1")), cr, ct, span, sweep, t_over_c * mac,
                 one(fs, "XLE", "FINSET1") * f, roll, mat)
    return Vehicle(name or f"datcom-{case.configuration}", nose, body, fins=(fin,))
