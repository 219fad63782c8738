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

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError

LENGTH_TO_M = {"FT": 0.3048, "IN": 0.0254, "M": 1.0, "CM": 0.01}
UNIT_WORDS = {
    "FT": "FT", "FEET": "FT", "FOOT": "FT", "IN": "IN", "INCH": "IN", "INCHES": "IN",
    "M": "M", "METER": "M", "METERS": "M", "METRE": "M", "METRES": "M",
    "CM": "CM", "CENTIMETER": "CM", "CENTIMETERS": "CM",
}
DEG = math.pi / 180.0

#: DATCOM names of the dynamic (rate) derivatives.
DYNAMIC_NAMES = frozenset({
    "CNQ", "CMQ", "CAQ", "CYQ", "CLNQ", "CLLQ", "CNR", "CMR", "CAR", "CYR", "CLNR", "CLLR",
    "CNP", "CMP", "CAP", "CYP", "CLNP", "CLLP", "CNAD", "CMAD",
})
#: Static columns that are derivatives (converted per degree → per radian when needed).
STATIC_DERIVATIVES = frozenset({"CNA", "CMA", "CYB", "CLNB", "CLLB"})

# for004 layouts (0-based offsets in each block)
SB1_NAMES = ("CN", "CM", "CA", "CY", "CLN", "CLL", "CNA", "CMA", "CYB", "CLNB", "CLLB")
DB1_NAMES = ("CNQ", "CMQ", "CAQ", "CYQ", "CLNQ", "CLLQ", "CNR", "CMR", "CAR", "CYR", "CLNR",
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
        """Whether the case has static or dynamic column ``name``.

        Parameters
        ----------
        name : str
            DATCOM column name (``"CNA"``, ``"CMQ"``, …), any case.

        Returns
        -------
        bool
            True if ``name`` is in `static` or `dynamic`.
        """
        return name.upper() in self.static or name.upper() in self.dynamic

    def coefficient(self, name: str) -> np.ndarray:
        """Static or dynamic column ``name`` (DATCOM spelling, any case).

        Parameters
        ----------
        name : str
            DATCOM column name (``"CN"``, ``"CMQ"``, …), any case.

        Returns
        -------
        ndarray
            The values as printed (file units, DATCOM derivative unit), shape ``(n_m, n_a)`` (or
            ``(n_m,)`` for some dynamic columns); missing values NaN.

        Raises
        ------
        KeyError
            If the case has no such column.
        """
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
        when the file holds several cases with that configuration).

        Parameters
        ----------
        name : str
            Configuration name (``"body"``, ``"body-fin-1"``, ``"total"``, …), any case.
        number : int, optional
            DATCOM case number; None: any case (then the configuration must be in only one).

        Returns
        -------
        DatcomCase
            The one matching configuration.

        Raises
        ------
        ConfigError
            If no case, or more than one, matches.
        """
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


def datcom_float(text: str) -> float:
    """Fortran number (``4.``, ``.5``, ``0.7E6``, ``1.0D+01``); missing markers → NaN.

    Parameters
    ----------
    text : str
        One printed number.

    Returns
    -------
    float
        Its value; NaN for a blank, ``*…`` overflow, ``NDM``, ``NA`` or ``N/A``.
    """
    t = text.strip()
    if not t or t.startswith("*") or t.upper() in _MISSING:
        return math.nan
    return float(t.replace("D", "E").replace("d", "e"))


def _is_number(text: str) -> bool:
    return bool(_NUM_RE.match(text.strip()))


def listing_lines(path: Path) -> list[str]:
    """The lines of a DATCOM text file (UTF-8, undecodable bytes replaced).

    Parameters
    ----------
    path : pathlib.Path
        The file.

    Returns
    -------
    list of str
        Its lines, without line ends.

    Raises
    ------
    ConfigError
        If the file cannot be read.
    """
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


def column_name(token: str) -> str:
    """Normalized name of a table-header token: unquoted, upper case, ``X-C.P.`` → ``XCP``.

    Parameters
    ----------
    token : str
        One header token as printed.

    Returns
    -------
    str
        The column name.
    """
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
        val: object = datcom_float(tok) if _is_number(tok) else tok.strip("'\"")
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
            cards.dim = UNIT_WORDS.get(m.group(1), m.group(1))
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
        self.lines = listing_lines(path)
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
                self.units_line[case_no] = UNIT_WORDS.get(m.group(1), m.group(1))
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
                mach = datcom_float(m.group(1))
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
            row = dict(zip(cols, (datcom_float(t) for t in toks), strict=True))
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
                    fc[key] = (datcom_float(m.group(1)), m.group(2) if m.lastindex > 1 else "")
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
            name = column_name(tok)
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
            values = [datcom_float(t.group()) for t in toks]
        elif len(toks) < ncol:
            taken = set()
            for t in toks:
                col = next(k for k, b in enumerate(table.bounds) if t.end() <= b + 0.5)
                if col in taken:
                    raise ConfigError(f"{self.where(i)}: cannot read table row {s.strip()!r}: "
                                      f"two values under column {table.columns[col]}")
                taken.add(col)
                values[col] = datcom_float(t.group())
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
            if unit in UNIT_WORDS:
                return UNIT_WORDS[unit]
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

    Parameters
    ----------
    path : str or pathlib.Path
        The listing file.
    require_end : bool
        Require "END OF JOB" in the last five lines (reject a truncated listing).

    Returns
    -------
    DatcomOutput
        Every configuration of every case, as printed (file units, DATCOM names).

    Raises
    ------
    ConfigError
        naming the file, page and line, for a block that cannot be read, a table cut short,
        a Mach number missing against $FLTCON, or (with ``require_end``) a listing whose last
        lines lack "*** END OF JOB ***" (truncated).
    """
    return _For006(Path(path), require_end).parse()


__all__ = ["DB1_NAMES", "DEG", "DYNAMIC_NAMES", "DatcomCase", "DatcomOutput", "DatcomReference",
           "LENGTH_TO_M", "SB1_NAMES", "STATIC_DERIVATIVES", "UNIT_WORDS", "column_name",
           "datcom_float", "listing_lines", "read_for006"]
