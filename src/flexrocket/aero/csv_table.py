"""User coefficient tables in CSV: read them into an :class:`AeroTable`, write one back.

Layout
------
* ``#`` lines are comments. ``# key: value`` comments before the header may give
  ``name``, ``reference_area``, ``reference_length`` and ``moment_reference`` (as written by
  :func:`write_csv_table`, e.g. ``# reference_area: 0.0182 m^2``); arguments take precedence.
* The first other line is the header; cells are separated by ``,`` (else ``;``, tab or spaces).
* ``mach`` is required. An α column makes the file *long* (one row per Mach and α, every pair
  exactly once, any order) and the coefficients 2-D; without one it is *wide* (one row per
  Mach, Mach strictly increasing) and the coefficients 1-D. In a long file a column that does
  not change with α at any Mach is stored 1-D.
* α is ``alpha_deg`` or ``alpha_rad``, or ``alpha``/``aoa`` with a unit given another way.
* Coefficient columns use the AeroTable names (see :mod:`flexrocket.aero.table`), any case;
  aliases: ``CNa``, ``CN_alpha``, ``CNalpha`` → ``cn_alpha``; ``Cma``, ``CM_alpha`` →
  ``cm_alpha``; ``CA``, ``Cd0``, ``CD_0`` → ``ca``; ``Xcp`` → ``cp``; ``CNAD``,
  ``CN_alphadot`` → ``cn_alphadot``; ``CMAD`` → ``cm_alphadot``; ``Cl_p``, ``CLLP`` → ``clp``;
  ``CA_on``, ``CA_power_on`` → ``ca_on``; ``k_ratio`` → ``deflection_ratio``.
* Units (default SI: m, rad, per rad): in the header cell (``cp [mm]``, ``alpha (deg)``,
  ``CNa [1/deg]``), in a units row right under the header (every cell non-numeric, ``-`` or
  empty for none: ``-, deg, 1/deg, mm``), or with ``units={"cp": "mm"}``; in that order.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..atomic import write_text_atomic
from ..errors import ConfigError
from ..units import parse_quantity, parse_unit
from .table import AeroTable

__all__ = ["COLUMN_ALIASES", "read_csv_table", "write_csv_table"]

_LENGTH = (1, 0, 0, 0)
_ANGLE = (0, 0, 0, 1)
_PER_ANGLE = (0, 0, 0, -1)
_NONE = (0, 0, 0, 0)

# canonical name → kind of quantity
_KIND = {
    "mach": "dimensionless", "alpha": "angle", "cp": "length", "cp_span": "length",
    "cn_alpha": "per_angle", "cm_alpha": "per_angle", "cnq": "per_angle", "cmq": "per_angle",
    "cn_alphadot": "per_angle", "cm_alphadot": "per_angle", "clp": "per_angle",
    "cn": "dimensionless", "cm": "dimensionless", "ca": "dimensionless",
    "ca_on": "dimensionless", "deflection_ratio": "dimensionless",
}

#: accepted column names (lower case, without ``_``, ``-``, spaces and dots) → canonical name
COLUMN_ALIASES: dict[str, str] = {
    "mach": "mach", "m": "mach", "ma": "mach", "machnumber": "mach",
    "alpha": "alpha", "aoa": "alpha", "α": "alpha",
    "cnalpha": "cn_alpha", "cna": "cn_alpha", "cnα": "cn_alpha", "cnalfa": "cn_alpha",
    "cmalpha": "cm_alpha", "cma": "cm_alpha", "cmα": "cm_alpha", "cmalfa": "cm_alpha",
    "ca": "ca", "cd0": "ca", "cdo": "ca", "ca0": "ca", "caoff": "ca", "capoweroff": "ca",
    "caon": "ca_on", "capoweron": "ca_on",
    "cp": "cp", "xcp": "cp", "xcpm": "cp", "cpspan": "cp_span", "ycp": "cp_span",
    "cn": "cn", "cm": "cm",
    "cnq": "cnq", "cmq": "cmq",
    "cnalphadot": "cn_alphadot", "cnad": "cn_alphadot", "cnadot": "cn_alphadot",
    "cmalphadot": "cm_alphadot", "cmad": "cm_alphadot", "cmadot": "cm_alphadot",
    "clp": "clp", "cllp": "clp",
    "deflectionratio": "deflection_ratio", "kratio": "deflection_ratio",
}


def _key(text: str) -> str:
    return re.sub(r"[\s_\-.]+", "", text.strip().lower())


def _split(line: str, delim: str | None) -> list[str]:
    if delim is None:
        return line.split()
    return [c.strip() for c in line.split(delim)]


def _unit(text: str) -> tuple[float, tuple]:
    """Factor to SI and dims of ``text``; ``-``, ``1``, ``none`` are dimensionless, ``1/x``
    and ``per x`` invert ``x``."""
    t = text.strip()
    if t.lower() in ("", "-", "1", "none", "dimensionless", "[-]"):
        return 1.0, _NONE
    inv = re.match(r"^(?:1\s*/|/|per\s+)\s*(.+)$", t, re.I)
    if inv:
        f, dims = _unit(inv.group(1).strip("()"))
        return 1.0 / f, tuple(-d for d in dims)
    f, dims = parse_unit(t)
    return f, tuple(dims)


def _factor(canon: str, unit: str, where: str) -> float:
    """Factor to SI of ``unit`` for column ``canon``; no unit (``""``, ``-``) means SI."""
    if unit.strip() in ("", "-"):
        return 1.0
    try:
        f, dims = _unit(unit)
    except ValueError as exc:
        raise ConfigError(f"{where}: bad unit {unit!r}: {exc}") from None
    kind = _KIND.get(canon, "dimensionless")
    ok = {"dimensionless": (_NONE,), "angle": (_ANGLE, _NONE), "length": (_LENGTH,),
          "per_angle": (_PER_ANGLE, _NONE)}[kind]
    if dims not in ok:
        noun = {"dimensionless": "no unit", "angle": "an angle unit (deg, rad)",
                "length": "a length unit (m, mm, in)",
                "per_angle": "a per-angle unit (1/rad, 1/deg)"}[kind]
        raise ConfigError(f"{where}: unit {unit!r} does not fit {canon!r}, which takes {noun}")
    return f


def _number(text: str, where: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ConfigError(f"{where}: not a number: {text!r}") from None
    if not math.isfinite(v):
        raise ConfigError(f"{where}: not a finite number: {text!r}")
    return v


def _ref_value(value, kind: str, what: str, meta: dict, path: Path) -> float | None:
    if value is None:
        value = meta.get(what)
        if value is None:
            return None
        field_name = f"{path}: '# {what}' comment"
    else:
        field_name = f"read_csv_table({what}=)"
    if isinstance(value, str):
        return parse_quantity(value, kind, field_name)
    return float(value)


def read_csv_table(path: str | os.PathLike, *, name: str | None = None,
                   reference_area: float | str | None = None,
                   reference_length: float | str | None = None,
                   moment_reference: float | str | None = None,
                   units: Mapping[str, str] | None = None, out_of_range: str = "error",
                   extra: str = "error") -> AeroTable:
    """Read a coefficient table (see the module docstring for the layout).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file (UTF-8, a BOM allowed).
    name : str, optional
        Table name; None: the ``# name:`` comment, else the file stem.
    reference_area, reference_length, moment_reference : float or str, optional
        S_ref [m²], l_ref [m], moment reference station [m from the nose tip]: numbers (SI) or
        strings with units (``"182 cm^2"``); None takes the ``# key: value`` comment (required
        for the area and length). ``moment_reference=None`` with no comment means 0.
    units : mapping of str to str, optional
        Column → unit for columns whose header gives none (``{"alpha": "deg"}``).
    out_of_range : str
        The table's policy, ``"error"`` or ``"clamp"``.
    extra : str
        Columns that are not AeroTable names: ``"error"``, ``"ignore"`` or ``"keep"`` (stored
        under the lower-case header name, as dimensionless values).

    Returns
    -------
    AeroTable
        The coefficients in SI (lengths [m], derivatives per rad, α [rad]); in a long file with
        two or more α values those that vary with α are 2-D over (Mach, α), the others 1-D.

    Raises
    ------
    ConfigError
        naming the file, line and column: missing ``mach`` column, unknown column, non-numeric
        cell, ragged (incomplete) α grid, repeated or non-increasing Mach, bad unit.
    """
    # Read whole (over 120 lines): one table's columns checked and converted in the order a
    # user reads them.
    path = Path(path)
    if extra not in ("error", "ignore", "keep"):
        raise ConfigError("read_csv_table: extra must be 'error', 'ignore' or 'keep'")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the coefficient table: {exc}") from None

    meta: dict[str, str] = {}
    header: list[str] | None = None
    header_line = 0
    delim: str | None = ","
    rows: list[tuple[int, list[str]]] = []
    unit_row: list[str] | None = None
    unit_line = 0
    for k, raw in enumerate(text.splitlines(), start=1):
        s = raw.strip()
        if not s:
            continue
        if s.startswith("#"):
            m = re.match(r"#\s*([A-Za-z_]+)\s*[:=]\s*(.+?)\s*$", s)
            if m and header is None:
                meta[m.group(1).lower()] = m.group(2)
            continue
        if header is None:
            delim = next((d for d in (",", ";", "\t") if d in s), None)
            header, header_line = _split(s, delim), k
            if len(header) > 1 and header[-1] == "":
                header.pop()              # trailing delimiter
            continue
        cells = _split(s, delim)
        if len(cells) == len(header) + 1 and cells[-1] == "":
            cells.pop()                   # trailing delimiter
        if not rows and unit_row is None and all(
                not re.fullmatch(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?", c) or c == "-"
                for c in cells):
            unit_row, unit_line = cells, k
            continue
        rows.append((k, cells))
    if header is None:
        raise ConfigError(f"{path}: no header line (expected column names such as 'mach,cn_alpha')")

    # columns: canonical name, factor to SI
    cols: list[tuple[str | None, float]] = []
    user_units = {_key(k): v for k, v in (units or {}).items()}
    alpha_col = None
    for j, cell in enumerate(header):
        where = f"{path}: line {header_line}, column {j + 1} ({cell!r})"
        m = re.match(r"^(.*?)\s*[\[(]\s*(.*?)\s*[\])]\s*$", cell)
        label, unit = (m.group(1), m.group(2)) if m else (cell, None)
        key = _key(label)
        declared_angle = None
        if key in ("alphadeg", "aoadeg"):
            key, declared_angle = "alpha", "deg"
        elif key in ("alpharad", "aoarad"):
            key, declared_angle = "alpha", "rad"
        canon = COLUMN_ALIASES.get(key)
        if canon is None:
            if extra == "error":
                raise ConfigError(f"{where}: unknown column; use one of mach, alpha_deg, "
                                  f"alpha_rad, {', '.join(sorted(set(_KIND) - {'mach', 'alpha'}))} "
                                  f"(or extra='ignore')")
            if extra == "ignore":
                cols.append((None, 1.0))
                continue
            canon = label.strip().lower()
        if any(c == canon for c, _ in cols):
            raise ConfigError(f"{where}: column {canon!r} appears twice")
        if unit is None and unit_row is not None and j < len(unit_row) and unit_row[j]:
            unit = unit_row[j]
            where = f"{path}: line {unit_line} (units row), column {j + 1} ({cell!r})"
        if unit is None:
            unit = user_units.get(_key(label), user_units.get(_key(canon)))
        if declared_angle is not None:
            if unit is not None and _factor("alpha", unit, where) != _factor(
                    "alpha", declared_angle, where):
                raise ConfigError(f"{where}: unit {unit!r} contradicts the column name")
            unit = declared_angle
        if canon == "alpha":
            if unit is None:
                raise ConfigError(f"{where}: give the unit of α: name the column alpha_deg or "
                                  f"alpha_rad, or add a units row or units={{'alpha': 'deg'}}")
            alpha_col = j
        cols.append((canon, _factor(canon, unit or "", where)))
    names = [c for c, _ in cols]
    if "mach" not in names:
        raise ConfigError(f"{path}: line {header_line}: no 'mach' column in the header {header}")
    if not rows:
        raise ConfigError(f"{path}: no data rows under the header (line {header_line})")

    data = np.empty((len(rows), len(cols)))
    for r, (k, cells) in enumerate(rows):
        if len(cells) != len(cols):
            raise ConfigError(f"{path}: line {k}: {len(cells)} cells, the header has "
                              f"{len(cols)} columns")
        for j, (cell, (canon, f)) in enumerate(zip(cells, cols, strict=True)):
            if canon is None:
                data[r, j] = math.nan
                continue
            data[r, j] = _number(cell, f"{path}: line {k}, column {j + 1} ({header[j]!r})") * f
    lines = [k for k, _ in rows]
    jm = names.index("mach")
    coef_cols = [(j, c) for j, c in enumerate(names)
                 if c is not None and c not in ("mach", "alpha")]

    if alpha_col is None:
        mach = data[:, jm]
        for r in range(1, mach.size):
            if mach[r] <= mach[r - 1]:
                raise ConfigError(f"{path}: line {lines[r]}, column {jm + 1} ({header[jm]!r}): "
                                  f"Mach {mach[r]:g} does not increase (after {mach[r - 1]:g} "
                                  f"on line {lines[r - 1]}); one row per Mach, in increasing "
                                  f"order")
        coefs = {c: data[:, j] for j, c in coef_cols}
        alpha = None
    else:
        mach = np.unique(data[:, jm])
        alpha_all = np.unique(data[:, alpha_col])
        index: dict[tuple[float, float], int] = {}
        for r in range(len(rows)):
            key = (data[r, jm], data[r, alpha_col])
            if key in index:
                raise ConfigError(f"{path}: line {lines[r]}: Mach {key[0]:g}, α "
                                  f"{math.degrees(key[1]):g}° already on line "
                                  f"{lines[index[key]]}")
            index[key] = r
        for m in mach:
            for a in alpha_all:
                if (m, a) not in index:
                    have = [lines[r] for (mm, _), r in index.items() if mm == m]
                    raise ConfigError(f"{path}: column {alpha_col + 1} ({header[alpha_col]!r}): "
                                      f"ragged grid: Mach {m:g} (lines {min(have)}–{max(have)}) "
                                      f"has no row for α = {math.degrees(a):g}°; every Mach "
                                      f"needs the same α values")
        order = np.array([[index[(m, a)] for a in alpha_all] for m in mach])
        coefs = {}
        for j, c in coef_cols:
            arr = data[order, j]
            coefs[c] = arr[:, 0].copy() if np.all(arr == arr[:, :1]) else arr
        alpha = alpha_all
        if alpha.size < 2:
            coefs = {c: (v[:, 0] if v.ndim == 2 else v) for c, v in coefs.items()}
            alpha = None
    area = _ref_value(reference_area, "area", "reference_area", meta, path)
    length = _ref_value(reference_length, "length", "reference_length", meta, path)
    if area is None or length is None:
        raise ConfigError(f"{path}: give reference_area and reference_length (arguments or "
                          f"'# reference_area: …' comments)")
    xref = _ref_value(moment_reference, "length", "moment_reference", meta, path) or 0.0
    return AeroTable(name=name or meta.get("name") or path.stem, mach=mach, coefficients=coefs,
                     reference_area=area, reference_length=length, moment_reference=xref,
                     alpha=alpha, out_of_range=out_of_range,
                     source=f"CSV table {path}"
                     + (f" (from {meta['source']})" if meta.get("source") else ""))


def write_csv_table(table: AeroTable, path: str | os.PathLike) -> None:
    """Write ``table`` as CSV (SI: m, per rad; α in degrees), atomically.

    A table with an α axis is written long (one row per Mach and α, 1-D coefficients repeated);
    otherwise wide. Name, source and reference quantities go into ``#`` comments, so that
    ``read_csv_table(path)`` gives the table back.

    Parameters
    ----------
    table : AeroTable
        The table to write.
    path : str or os.PathLike
        The destination file (replaced atomically).
    """
    names = list(table.coefficients)
    out = [
        "# flexrocket aerodynamic coefficient table (SI: lengths m, derivatives per rad)",
        f"# name: {table.name}",
        f"# source: {table.source}" if table.source else "# source: flexrocket",
        f"# reference_area: {table.reference_area!r} m^2",
        f"# reference_length: {table.reference_length!r} m",
        f"# moment_reference: {table.moment_reference!r} m",
    ]
    if table.alpha is None:
        out.append(",".join(["mach", *names]))
        for i, m in enumerate(table.mach):
            out.append(",".join([repr(float(m))]
                                + [repr(float(table.coefficients[n][i])) for n in names]))
    else:
        out.append(",".join(["mach", "alpha_deg", *names]))
        for i, m in enumerate(table.mach):
            for ia, a in enumerate(table.alpha):
                vals = []
                for n in names:
                    arr = table.coefficients[n]
                    vals.append(repr(float(arr[i] if arr.ndim == 1 else arr[i, ia])))
                out.append(",".join([repr(float(m)), repr(float(np.degrees(a))), *vals]))
    write_text_atomic(path, "\n".join(out) + "\n")
