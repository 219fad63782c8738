"""The ANSYS ``.cdb`` archive (``CDWRITE``): nodes, frames, components, materials and
elements read and written, and the nodes of a model from a ``.cdb`` or a node table
(`load_nodes`; `fem.io.ansys` for the format)."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...atomic import write_text_atomic
from ...errors import ModelError
from .ansys_format import (
    ANSYS_UNITS,
    ELEMENT_NAMES,
    FortranField,
    parse_fortran_format,
)
from .common import (
    UNIT_SYSTEMS,
    check_length_unit,
    fail,
    head_text,
    numeric_table,
    read_lines,
    read_node_table,
    records_table,
    to_float,
)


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
        """The ``metadata`` entries a model built with these nodes carries.

        Returns
        -------
        dict
            ``cdb`` (the path), ``materials``, ``element_kinds`` (name → count),
            ``element_components`` (name → element count), and ``ansys_units`` and ``title`` when
            the archive has them.
        """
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
    Columns of the result are the nodal X, Y, Z axes in global components.

    Parameters
    ----------
    thxy, thyz, thzx : float
        The three rotation angles [deg].

    Returns
    -------
    ndarray
        (3, 3) rotation matrix Λ, u_global = Λ u_nodal.
    """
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

    Parameters
    ----------
    path : str or Path
        The ``.cdb`` file.

    Returns
    -------
    CdbData
        Nodes (file units, global frame), nodal angles [deg] and frames, node and element
        components, materials, element types and elements, ``/UNITS`` label and title.

    Raises
    ------
    ModelError
        For a malformed or truncated block, no nodes, or a node defined twice.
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
    atomically. Group names are written as they are (ANSYS itself upper-cases them).

    Parameters
    ----------
    path : str or Path
        The output file.
    node_ids : ndarray
        (n,) integer node ids.
    coords : ndarray
        (n, 3) node coordinates, in the unit system named by ``units``.
    groups : dict of str to ndarray, optional
        Group name → node ids, written as node components (consecutive ids as ranges).
    title : str
        Appended to the ``/COM`` header line.
    units : str
        The ``/UNITS`` label written (``"SI"``, ``"MPA"`` …); nothing is converted.

    Returns
    -------
    Path
        The file written.
    """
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
    USER); a ModelError for a system flexrocket cannot convert (CGS, uMKS).

    Parameters
    ----------
    cdb : CdbData
        A read archive.

    Returns
    -------
    str or None
        A key of `UNIT_SYSTEMS` (``"si"``, ``"mm-t-s"`` …), or None for no, an unknown or a
        ``USER`` label.

    Raises
    ------
    ModelError
        For CGS or uMKS.
    """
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



def looks_like_cdb(text: str) -> bool:
    """Whether the head of a text file is an ANSYS archive (NBLOCK, EBLOCK, /PREP7 or an ANSYS
    comment at a line's start).

    Parameters
    ----------
    text : str
        The file's first bytes as text (`common.head_text`).

    Returns
    -------
    bool
        True for an ANSYS archive.
    """
    return bool(re.search(r"^\s*(NBLOCK|EBLOCK|/PREP7|/COM,\s*ANSYS)", text, re.IGNORECASE | re.M))


# ============================================================================ nodes
@dataclass(frozen=True)
class Nodes:
    node_ids: np.ndarray
    coords: np.ndarray
    frames: dict[int, np.ndarray]
    groups: dict[str, np.ndarray]
    metadata: dict[str, object]
    element_kinds: dict[str, int]
    units: str | None  # the unit system the source declares (flexrocket name), if any


def load_nodes(source, units: str | None) -> Nodes:
    """Nodes from a node table, an ANSYS ``.cdb``, or an ``(ids, coords)`` pair.

    ``units`` is the system the caller reads in (None: not named); a length unit in a table
    header must agree with it, and a ``.cdb``'s ``/UNITS`` gives ``Nodes.units``.

    Parameters
    ----------
    source : str, Path or tuple
        A node-table or ``.cdb`` path, or an ``(ids, coords)`` tuple taken as given (no frames
        or groups).
    units : str or None
        The unit system the caller reads in.

    Returns
    -------
    Nodes
        Node ids and coordinates (file units, global frame), the nodal frames and node groups
        of a ``.cdb``, metadata for the model, element kinds and the declared unit system.

    Raises
    ------
    ModelError
        For a bad file, a table length unit that disagrees with ``units``, or a ``/UNITS``
        flexrocket cannot convert.
    """
    if isinstance(source, tuple) and len(source) == 2:
        ids, xyz = source
        return Nodes(np.asarray(ids, dtype=np.int64), np.asarray(xyz, dtype=float), {}, {}, {},
                      {}, None)
    path = Path(source)
    if looks_like_cdb(head_text(path)):
        cdb = read_cdb(path)
        meta = cdb.model_metadata()
        kinds = meta.pop("element_kinds")
        return Nodes(cdb.node_ids, cdb.coords, cdb.frames, dict(cdb.groups), meta, kinds,
                      cdb_unit_system(cdb))
    table = read_node_table(path)
    check_length_unit(path, table.length_unit, units)
    meta = {"coordinate_unit_in_file": table.length_unit} if table.length_unit else {}
    return Nodes(table.node_ids, table.coords, {}, {}, meta, {}, None)



__all__ = ["CdbData", "Nodes", "cdb_unit_system", "load_nodes", "looks_like_cdb", "nodal_frame",
           "read_cdb", "write_cdb"]
