"""Missile DATCOM's other files: ``for004.dat`` (the data file of its plot cards) and
``for042.csv`` (the tabular output), read into the cases of `aero.datcom`."""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .datcom import (
    DB1_NAMES,
    DEG,
    DYNAMIC_NAMES,
    SB1_NAMES,
    STATIC_DERIVATIVES,
    UNIT_WORDS,
    DatcomCase,
    DatcomOutput,
    DatcomReference,
    column_name,
    datcom_float,
    listing_lines,
)

# ---------------------------------------------------------------------------------------------
# for004 data file


_CONTENTS = re.compile(r"CONTENTS\s*OF\s+(\w+)\s*,\s*(\d+)\s*,\s*FROM\s*(\d+)\s*TO\s*(\d+)", re.I)


def read_for004(path: str | Path, *, decode: bool = True, db1_unit: str = "RAD") -> dict:
    """Read a Missile DATCOM ``for004.dat`` (output of ``WRITE FLC/SB1/DB1`` cards).

    Parameters
    ----------
    path : str or pathlib.Path
        The data file.
    decode : bool
        Also decode the FLC, SB1 and DB1 blocks (needs FLC and SB1 blocks, one repetition per
        Mach number).
    db1_unit : str
        The derivative unit DB1 is stored in, ``"RAD"`` or ``"DEG"`` (converted to per radian).

    Returns
    -------
    dict
        ``blocks``: list (one entry per repetition, DATCOM writes one per Mach number) of dicts
        ``{"FLC": array, "SB1": array, "DB1": array, …}`` of the raw values; ``source``: the
        path as str; and, when ``decode`` is true:
        ``nalpha``, ``alpha_deg`` (n_a,), ``beta``, ``phi``, ``nmach``, ``mach`` (n_m,),
        ``altitude``, ``reynolds``, ``velocity``, ``temperature``, ``pressure`` (n_m,) (FLC slots
        [0], [1:21], [21], [22], [23], [24:44], [44:64], [64:84], [84:104], [104:124], [124:144],
        in DATCOM's units); ``static``: CN CM CA CY CLN CLL CNA CMA CYB CLNB CLLB → (n_m, n_a)
        from the 20-slot arrays of SB1 (the five derivatives converted from SB1's per degree to
        per radian); ``dynamic``: CNQ CMQ CAQ CYQ CLNQ CLLQ CNR CMR CAR CYR CLNR CLLR CNP CMP CAP
        CYP CLNP CLLP CNAD CMAD → (n_m, n_a) from DB1, per radian (empty without complete DB1
        blocks).

    Raises
    ------
    ConfigError
        A file that is not a for004 file, a truncated block, or undecodable FLC/SB1 blocks.
    """
    path = Path(path)
    lines = listing_lines(path)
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
                values.append(datcom_float(tok))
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
    for j, nm_ in enumerate(SB1_NAMES):
        arr = np.array([b["SB1"][20 * j:20 * j + na] for b in blocks])
        static[nm_] = arr / DEG if nm_ in STATIC_DERIVATIVES else arr
    out["static"] = static
    dyn = {}
    if all("DB1" in b and b["DB1"].size >= 400 for b in blocks):
        scale = 1.0 / DEG if db1_unit.upper() == "DEG" else 1.0
        for j, nm_ in enumerate(DB1_NAMES):
            dyn[nm_] = np.array([b["DB1"][20 * j:20 * j + na] for b in blocks]) * scale
    out["dynamic"] = dyn
    return out


def case_from_for004(data: Mapping, *, sref: float, lref: float, xcg: float,
                     latref: float | None = None, length_unit: str = "FT",
                     nose_station: float = 0.0, configuration: str = "total") -> DatcomCase:
    """A :class:`DatcomCase` from decoded :func:`read_for004` data (for004 has no reference
    quantities: give them in ``length_unit``, as in $REFQ).

    Parameters
    ----------
    data : mapping
        The decoded :func:`read_for004` result (``decode=True``).
    sref : float
        Reference area, in ``length_unit`` squared.
    lref : float
        Pitch reference length, in ``length_unit``.
    xcg : float
        Moment centre station, in ``length_unit``.
    latref : float, optional
        Roll/yaw reference length, in ``length_unit``; None: ``lref``.
    length_unit : str
        Length unit of the references (``"FT"``, ``"IN"``, ``"M"``, ``"CM"`` or a spelled-out word).
    nose_station : float
        Station of the nose tip ``X0``, in ``length_unit``.
    configuration : str
        Name given to the configuration.

    Returns
    -------
    DatcomCase
        The case with α sorted increasing and derivatives per radian (``units[1] == "RAD"``).
    """
    if "static" not in data:
        raise ConfigError("case_from_for004: give the decoded read_for004(...) result")
    unit = UNIT_WORDS.get(length_unit.upper())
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

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file.
    length_unit : str
        Length unit of SREF, LREF, LATREF and XCG/XMRP (``"FT"``, ``"IN"``, ``"M"``, ``"CM"``).
    deriv_unit : str, optional
        Derivative unit ``"RAD"`` or ``"DEG"`` when there is no ``RAD?`` column; None: ``"DEG"``.
    configuration : str
        Name given to every case's configuration (stored in lower case).

    Returns
    -------
    DatcomOutput
        One `DatcomCase` per ``CASE`` value, values as written (file units, DATCOM names).
    """
    path = Path(path)
    unit = UNIT_WORDS.get(length_unit.upper())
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
        names = [column_name(c) for c in cells]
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
                row[col] = _flag(cell) if col.endswith("?") else datcom_float(cell)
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


__all__ = ["case_from_for004", "read_for004", "read_for042"]
