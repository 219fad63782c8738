"""Abaqus input decks (``.inp``): nodes, elements, sets, parts and instances, transforms,
boundary conditions and materials, with ``*INCLUDE`` (`fem.io.abaqus` for the format)."""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...errors import ModelError
from .common import (
    numeric_table,
)

MAX_INCLUDE_DEPTH = 20

# Element type → active DOF per node (see the module docstring). First match wins.
ELEMENT_DOF_RULES: tuple[tuple[re.Pattern, tuple[int, ...] | None], ...] = (
    (re.compile(r"^B3\d.*OS"), None),  # open-section beams carry warping DOF 7
    (re.compile(r"^(C3D\d|SC\d|T3D\d|M3D\d|MASS$)"), (1, 2, 3)),
    (re.compile(r"^(S\d|STRI|B3\d|PIPE3\d|FRAME3D|CONN3D)"), (1, 2, 3, 4, 5, 6)),
    (re.compile(r"^(B2\d|PIPE2\d|FRAME2D|CONN2D)"), (1, 2, 6)),
    (re.compile(r"^(CPS\d|CPE\d|CAX\d|T2D\d)"), (1, 2)),
    (re.compile(r"^ROTARYI$"), (4, 5, 6)),
)

_BOUNDARY_TYPES = {
    "ENCASTRE": (1, 2, 3, 4, 5, 6), "PINNED": (1, 2, 3),
    "XSYMM": (1, 5, 6), "YSYMM": (2, 4, 6), "ZSYMM": (3, 4, 5),
    "XASYMM": (2, 3, 4), "YASYMM": (1, 3, 5), "ZASYMM": (1, 2, 6),
}

_MATERIAL_OPTIONS = {
    "MATERIAL", "DENSITY", "ELASTIC", "DAMPING", "EXPANSION", "PLASTIC", "CONDUCTIVITY",
    "SPECIFIC HEAT", "HYPERELASTIC", "VISCOELASTIC", "DEPVAR", "USER MATERIAL",
}


def element_dofs(etype: str, overrides: Mapping[str, Sequence[int]] | None = None):
    """Active DOF (1..6) of an element type's nodes, or None when not known.

    Parameters
    ----------
    etype : str
        Abaqus element type (``C3D8``, ``S4R``, ``B31`` …; case-insensitive).
    overrides : Mapping[str, Sequence[int]], optional
        Element type → active DOF, taking precedence over `ELEMENT_DOF_RULES`.

    Returns
    -------
    tuple of int or None
        The sorted active DOF, or None when the type is not known (open-section beams among
        them).
    """
    key = etype.strip().upper()
    if overrides:
        for name, dofs in overrides.items():
            if name.strip().upper() == key:
                return tuple(sorted(int(d) for d in dofs))
    for pattern, dofs in ELEMENT_DOF_RULES:
        if pattern.match(key):
            return dofs
    return None


# ============================================================================ .inp data
@dataclass(frozen=True)
class InpData:
    """What :func:`read_inp` takes from a deck (names lower-case, coordinates in file units,
    global frame, instance positioning applied).

    node_ids, coords
        (n,) labels and (n, 3) coordinates.
    nsets, elsets
        name → sorted node ids / element ids.
    elements
        element id → (type, node ids).
    transforms
        node id → 3×3 nodal frame (columns = local axes in global components).
    materials
        name → {"density": ρ, "elastic": (E, ν), ...} in file units.
    sections
        ``*... Section`` entries: {"keyword", "elset", "material", "data"}.
    boundaries
        node id → DOF numbers held by ``*Boundary``.
    internal_sets
        set names flagged ``internal`` (Abaqus/CAE's own), not made into groups.
    matrix_output
        parameters of the ``*Matrix Output`` keyword line, if any.
    """

    path: Path
    node_ids: np.ndarray
    coords: np.ndarray
    nsets: dict[str, np.ndarray] = field(default_factory=dict)
    elsets: dict[str, np.ndarray] = field(default_factory=dict)
    elements: dict[int, tuple[str, tuple[int, ...]]] = field(default_factory=dict)
    transforms: dict[int, np.ndarray] = field(default_factory=dict)
    materials: dict[str, dict] = field(default_factory=dict)
    sections: list[dict] = field(default_factory=list)
    boundaries: dict[int, tuple[int, ...]] = field(default_factory=dict)
    internal_sets: frozenset[str] = frozenset()
    matrix_output: dict | None = None
    notes: tuple[str, ...] = ()

    @property
    def nodes(self) -> dict[int, np.ndarray]:
        """node id → (3,) coordinates."""
        return {int(i): x for i, x in zip(self.node_ids, self.coords, strict=True)}

    def element_kinds(self) -> dict[str, int]:
        """element type → count.

        Returns
        -------
        dict of str to int
            Element type (as written in the deck) → number of elements.
        """
        kinds: dict[str, int] = {}
        for etype, _ in self.elements.values():
            kinds[etype] = kinds.get(etype, 0) + 1
        return kinds

    def elset_nodes(self, name: str) -> np.ndarray:
        """Sorted node ids of the elements of element set ``name``.

        Parameters
        ----------
        name : str
            The element set (any case); elements it lists that the deck does not define are
            skipped.

        Returns
        -------
        ndarray
            int64 sorted distinct node ids.
        """
        ids = self.elsets[name.lower()]
        nodes = [n for e in ids.tolist() if e in self.elements for n in self.elements[e][1]]
        return np.unique(np.asarray(nodes, dtype=np.int64))

    def groups(self) -> dict[str, np.ndarray]:
        """Node groups: the node sets and the nodes of the element sets (not internal ones);
        a node set and an element set of the same name are merged.

        Returns
        -------
        dict of str to ndarray
            Lower-case set name → sorted node ids.
        """
        out: dict[str, np.ndarray] = {}
        for name, ids in self.nsets.items():
            if name not in self.internal_sets:
                out[name] = ids
        for name in self.elsets:
            if name in self.internal_sets:
                continue
            nodes = self.elset_nodes(name)
            out[name] = np.union1d(out[name], nodes) if name in out else nodes
        return out

    def node_dofs(self, overrides: Mapping[str, Sequence[int]] | None = None):
        """(node → set of active DOF, unknown element types) from the elements.

        Parameters
        ----------
        overrides : Mapping[str, Sequence[int]], optional
            Element type → active DOF (see `element_dofs`).

        Returns
        -------
        active : dict of int to set of int
            Node id → union of the active DOF (1..6) of its elements (empty for nodes of unknown
            types only); nodes used by no element are not in it.
        unknown : dict of str to int
            Element type with unknown DOF → its element count.
        """
        active: dict[int, set[int]] = {}
        unknown: dict[str, int] = {}
        for etype, nodes in self.elements.values():
            dofs = element_dofs(etype, overrides)
            if dofs is None:
                unknown[etype] = unknown.get(etype, 0) + 1
                for n in nodes:
                    active.setdefault(n, set())
                continue
            for n in nodes:
                active.setdefault(n, set()).update(dofs)
        return active, unknown


@dataclass
class _Loc:
    path: Path
    line: int

    def __str__(self) -> str:
        return f"{self.path.name} line {self.line}"


@dataclass(frozen=True)
class _NodeBlock:
    """*Node data lines read together: ids (k,), coordinates (k, 3), each line's place."""

    ids: np.ndarray
    xyz: np.ndarray
    locs: list[_Loc]


@dataclass
class _Scope:
    """Entities of one level: the whole deck, a part, an instance or the assembly."""

    name: str
    nodes: list[_NodeBlock] = field(default_factory=list)
    elements: dict[int, tuple[str, tuple[int, ...], _Loc]] = field(default_factory=dict)
    nsets: dict[str, list] = field(default_factory=dict)
    elsets: dict[str, list] = field(default_factory=dict)
    transforms: list[tuple[str, str, np.ndarray, np.ndarray, _Loc]] = field(default_factory=list)
    boundaries: list[tuple[str, tuple[int, ...], _Loc]] = field(default_factory=list)
    internal: set[str] = field(default_factory=set)


@dataclass
class _Instance:
    name: str
    part: str
    scope: _Scope
    loc: _Loc
    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: tuple[np.ndarray, np.ndarray, float] | None = None
    n_data: int = 0

    def matrix(self) -> tuple[np.ndarray, np.ndarray]:
        """(R, c) with x_global = R x + c: translate first, then rotate about a→b."""
        if self.rotation is None:
            return np.eye(3), self.translation.copy()
        a, b, angle = self.rotation
        axis = b - a
        norm = float(np.linalg.norm(axis))
        if norm == 0:
            raise ModelError(f"{self.loc}: *Instance rotation axis has two equal points")
        k = axis / norm
        t = math.radians(angle)
        kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        R = np.eye(3) + math.sin(t) * kx + (1 - math.cos(t)) * (kx @ kx)
        return R, R @ (self.translation - a) + a


def _split_fields(text: str) -> list[str]:
    """Comma-separated fields, honouring double quotes; stripped."""
    if '"' not in text:  # the common case: a plain split
        return [f.strip() for f in text.split(",")]
    out, cur, quoted = [], [], False
    for ch in text:
        if ch == '"':
            quoted = not quoted
            cur.append(ch)
        elif ch == "," and not quoted:
            out.append("".join(cur).strip())
            cur = []
        else:
            cur.append(ch)
    out.append("".join(cur).strip())
    return out


def _unquote(name: str) -> str:
    name = name.strip()
    if len(name) >= 2 and name[0] == name[-1] == '"':
        return name[1:-1]
    return name


def _norm(word: str) -> str:
    return " ".join(word.upper().split())


def _parse_keyword(text: str) -> tuple[str, dict[str, str | bool]]:
    fields = _split_fields(text.lstrip("*"))
    name = _norm(fields[0])
    params: dict[str, str | bool] = {}
    for f in fields[1:]:
        if not f:
            continue
        if "=" in f:
            k, v = f.split("=", 1)
            params[_norm(k)] = _unquote(v)
        else:
            params[_norm(f)] = True
    return name, params


def _file_lines(path: Path) -> list[str]:
    try:
        return path.read_text(encoding="latin-1").splitlines()
    except OSError as exc:
        raise ModelError(f"{path}: cannot read ({exc.strerror or exc})") from exc


_DATA_INPUT_KEYWORDS = {"NODE", "ELEMENT", "NSET", "ELSET", "BOUNDARY"}


def _deck_lines(path: Path, depth: int = 0) -> Iterator[tuple[_Loc, str]]:
    """Logical lines of a deck: comments and blank lines dropped, keyword continuations
    joined, ``*Include`` and ``INPUT=`` expanded. Data lines keep their text."""
    if depth > MAX_INCLUDE_DEPTH:
        raise ModelError(f"{path}: *Include nested deeper than {MAX_INCLUDE_DEPTH} levels")
    raw = _file_lines(path)
    i, n = 0, len(raw)
    while i < n:
        line = raw[i].strip()
        loc = _Loc(path, i + 1)
        i += 1
        if not line or line.startswith("**"):
            continue
        if line.startswith("*"):
            while line.endswith(",") and i < n and not raw[i].strip().startswith("*"):
                line += " " + raw[i].strip()
                i += 1
            name, params = _parse_keyword(line)
            if name == "INCLUDE":
                inc = params.get("INPUT")
                if not isinstance(inc, str) or not inc:
                    raise ModelError(f"{loc}: *Include without INPUT=<file>")
                yield from _deck_lines(_resolve(path, inc, loc), depth + 1)
                continue
            yield loc, line
            inc = params.get("INPUT")
            if name in _DATA_INPUT_KEYWORDS and isinstance(inc, str) and inc:
                sub = _resolve(path, inc, loc)
                for k, text in enumerate(_file_lines(sub)):
                    text = text.strip()
                    if text and not text.startswith("**"):
                        if text.startswith("*"):
                            raise ModelError(
                                f"{sub.name} line {k + 1}: keyword line in the data file of "
                                f"*{name.title()} (INPUT=): expected data only"
                            )
                        yield _Loc(sub, k + 1), text
            continue
        yield loc, line


def _resolve(parent: Path, name: str, loc: _Loc) -> Path:
    p = Path(name)
    if not p.is_absolute():
        p = parent.parent / p
    if not p.is_file():
        raise ModelError(f"{loc}: included file {name!r} not found (looked for {p})")
    return p


class _InpParser:
    def __init__(self, path: Path) -> None:
        self.path = path
        self.top = _Scope("model")
        self.parts: dict[str, _Scope] = {}
        self.instances: list[_Instance] = []
        self.assembly: _Scope | None = None
        self.scope = self.top
        self.instance: _Instance | None = None
        self.materials: dict[str, dict] = {}
        self.material: str | None = None
        self.sections: list[dict] = []
        self.matrix_output: dict | None = None
        self.notes: list[str] = []
        self.in_part = False

    # ---------------------------------------------------------------- driver
    def run(self) -> InpData:
        handler: Callable[[list[str], str, _Loc], None] | None = None
        pending: tuple[str, _Loc] | None = None  # an *Element line continued by a comma
        nodes: list[tuple[_Loc, str]] = []  # *Node data lines, parsed as one block
        for loc, line in _deck_lines(self.path):
            if line.startswith("*"):
                self._node_block(nodes)
                if pending is not None:
                    raise ModelError(
                        f"{pending[1]}: *Element entry ends with a comma but no node list "
                        f"follows (truncated?): {pending[0]!r}"
                    )
                name, params = _parse_keyword(line)
                handler = self._keyword(name, params, loc)
                continue
            if handler is None:
                continue
            if handler == self._node:
                nodes.append((loc, line))
                continue
            if handler == self._element:
                if pending is not None:
                    line = pending[0] + " " + line
                    loc = pending[1]
                    pending = None
                if line.endswith(","):
                    pending = (line, loc)
                    continue
            handler(_split_fields(line), line, loc)
        self._node_block(nodes)
        if pending is not None:
            raise ModelError(
                f"{pending[1]}: *Element entry ends with a comma at the end of the file "
                f"(truncated?): {pending[0]!r}"
            )
        return self._finish()

    def _keyword(self, name: str, params: dict, loc: _Loc):
        self.kw, self.params, self.kw_loc = name, params, loc
        if name not in _MATERIAL_OPTIONS:
            self.material = None  # any other keyword ends the material definition
        if name == "PART":
            pname = self._name(params, "NAME", loc)
            if self.in_part or self.instance is not None:
                raise ModelError(f"{loc}: *Part inside another *Part or *Instance")
            self.scope = self.parts.setdefault(pname, _Scope(f"part {pname}"))
            self.in_part = True
            return None
        if name == "END PART":
            self.in_part = False
            self.scope = self.assembly or self.top
            return None
        if name == "ASSEMBLY":
            self.assembly = _Scope("assembly")
            self.scope = self.assembly
            return None
        if name == "END ASSEMBLY":
            self.scope = self.top
            return None
        if name == "INSTANCE":
            if self.assembly is None:
                raise ModelError(f"{loc}: *Instance outside *Assembly")
            iname = self._name(params, "NAME", loc)
            if "INSTANCE" in params or "LIBRARY" in params:
                raise ModelError(f"{loc}: imported instances (*Instance, instance=...) are not "
                                 "supported")
            part = self._name(params, "PART", loc)
            self.instance = _Instance(iname, part, _Scope(f"instance {iname}"), loc)
            self.instances.append(self.instance)
            self.scope = self.instance.scope
            return self._instance_data
        if name == "END INSTANCE":
            self.instance = None
            self.scope = self.assembly or self.top
            return None
        if name == "NODE":
            system = str(params.get("SYSTEM", "R")).upper()
            if system != "R":
                raise ModelError(f"{loc}: *Node, SYSTEM={system} (non-rectangular nodal "
                                 "coordinates) is not supported")
            self.node_nset = params.get("NSET")
            return self._node
        if name == "SYSTEM":
            raise ModelError(f"{loc}: *System (shifted/rotated node coordinates) is not "
                             "supported")
        if name == "ELEMENT":
            etype = params.get("TYPE")
            if not isinstance(etype, str) or not etype:
                raise ModelError(f"{loc}: *Element without TYPE=")
            self.etype = etype.upper()
            self.elset = params.get("ELSET")
            return self._element
        if name in ("NSET", "ELSET"):
            key = "NSET" if name == "NSET" else "ELSET"
            self.set_name = self._name(params, key, loc).lower()
            self.set_generate = bool(params.get("GENERATE"))
            target = self.scope.nsets if name == "NSET" else self.scope.elsets
            target.setdefault(self.set_name, [])
            if params.get("INTERNAL"):
                self.scope.internal.add(self.set_name)
            if name == "NSET" and isinstance(params.get("ELSET"), str):
                target[self.set_name].append(("elset", params["ELSET"].lower(), loc))
            return self._set_data
        if name == "TRANSFORM":
            self.tr_nset = self._name(params, "NSET", loc).lower()
            self.tr_type = str(params.get("TYPE", "R")).upper()
            if self.tr_type not in ("R", "C", "S"):
                raise ModelError(f"{loc}: *Transform TYPE={self.tr_type}: expected R, C or S")
            return self._transform
        if name == "BOUNDARY":
            return self._boundary
        if name == "MATERIAL":
            self.material = self._name(params, "NAME", loc).lower()
            self.materials.setdefault(self.material, {})
            return None
        if name == "DENSITY":
            return self._density
        if name == "ELASTIC":
            self.elastic_type = str(params.get("TYPE", "ISOTROPIC")).upper()
            return self._elastic
        if name.endswith(" SECTION"):
            entry = {
                "keyword": name.lower(),
                "elset": str(params.get("ELSET", "")).lower(),
                "material": str(params.get("MATERIAL", "")).lower(),
                "data": [],
            }
            self.sections.append(entry)
            self.section = entry
            return self._section
        if name == "MATRIX OUTPUT":
            self.matrix_output = {k.lower(): v for k, v in params.items()}
            return None
        return None

    def _name(self, params: dict, key: str, loc: _Loc) -> str:
        v = params.get(key)
        if not isinstance(v, str) or not v:
            raise ModelError(f"{loc}: *{self.kw.title()} without {key}=<name>")
        return v

    # ---------------------------------------------------------------- data lines
    @staticmethod
    def _floats(fields: list[str], loc: _Loc, what: str, expect: str, text: str) -> list[float]:
        try:
            return [float(f.replace("d", "e").replace("D", "e")) if f else 0.0 for f in fields]
        except ValueError:
            raise ModelError(f"{loc}: {what}: expected {expect!r}, got {text!r}") from None

    def _node_block(self, block: list[tuple[_Loc, str]]) -> None:
        """The *Node lines of one block: NumPy's C reader when every line is ``id, x, y, z``
        with an integer id and finite coordinates, else line by line (`_node`, which names
        the line of a fault). Empties ``block``."""
        if not block:
            return
        arr = numeric_table("\n".join(t for _, t in block), 4, ",")
        if arr is None or not np.all((arr[:, 0] == np.round(arr[:, 0]))
                                     & (np.abs(arr[:, 0]) <= LABEL_MAX)):
            for loc, line in block:
                self._node(_split_fields(line), line, loc)
            block.clear()
            return
        ids = arr[:, 0].astype(np.int64)
        self.scope.nodes.append(_NodeBlock(ids, arr[:, 1:], [loc for loc, _ in block]))
        if isinstance(self.node_nset, str):
            self.scope.nsets.setdefault(self.node_nset.lower(), []).append(
                ("ids", ids.tolist(), block[0][0]))
        block.clear()

    def _node(self, fields: list[str], text: str, loc: _Loc) -> None:
        while fields and fields[-1] == "":
            fields = fields[:-1]
        if len(fields) < 2 or len(fields) > 7:
            raise ModelError(f"{loc}: *Node entry: expected 'id, x, y, z', got {text!r}")
        try:
            nid = _label(fields[0])
        except ValueError:
            raise ModelError(
                f"{loc}: *Node entry: expected 'id, x, y, z' with an integer id, got {text!r}"
            ) from None
        xyz = self._floats(fields[1:4], loc, "*Node entry", "id, x, y, z", text)
        xyz += [0.0] * (3 - len(xyz))
        if not all(math.isfinite(v) for v in xyz):
            raise ModelError(f"{loc}: *Node entry: non-finite coordinate in {text!r}")
        self.scope.nodes.append(_NodeBlock(np.array([nid], dtype=np.int64),
                                           np.array([xyz[:3]], dtype=float), [loc]))
        if isinstance(self.node_nset, str):
            self.scope.nsets.setdefault(self.node_nset.lower(), []).append(
                ("ids", [nid], loc)
            )

    def _element(self, fields: list[str], text: str, loc: _Loc) -> None:
        fields = [f for f in fields if f != ""]
        if len(fields) < 2:
            raise ModelError(
                f"{loc}: *Element entry: expected 'id, node1, node2, ...', got {text!r}"
            )
        try:
            eid = _label(fields[0])
            nodes = tuple(_node_label(f) for f in fields[1:])
        except ValueError:
            raise ModelError(
                f"{loc}: *Element entry: expected integer 'id, node1, node2, ...', got {text!r}"
            ) from None
        if eid in self.scope.elements:
            raise ModelError(f"{loc}: element {eid} defined twice "
                             f"(first at {self.scope.elements[eid][2]})")
        self.scope.elements[eid] = (self.etype, nodes, loc)
        if isinstance(self.elset, str):
            self.scope.elsets.setdefault(self.elset.lower(), []).append(("ids", [eid], loc))

    def _set_data(self, fields: list[str], text: str, loc: _Loc) -> None:
        target = self.scope.nsets if self.kw == "NSET" else self.scope.elsets
        entries = target[self.set_name]
        fields = [f for f in fields if f != ""]
        if self.set_generate:
            try:
                vals = [_label(f) for f in fields]
            except ValueError:
                vals = []
            if len(vals) not in (2, 3) or (len(vals) == 3 and vals[2] <= 0):
                raise ModelError(
                    f"{loc}: *{self.kw.title()}, generate entry: expected 'first, last[, "
                    f"increment]' (integers), got {text!r}"
                )
            step = vals[2] if len(vals) == 3 else 1
            if vals[1] < vals[0]:
                raise ModelError(f"{loc}: *{self.kw.title()}, generate entry: last {vals[1]} "
                                 f"< first {vals[0]}")
            entries.append(("ids", list(range(vals[0], vals[1] + 1, step)), loc))
            return
        ids = []
        for f in fields:
            try:
                ids.append(_node_label(f))
            except ValueError:
                if not re.match(r'^[A-Za-z_"]', f):
                    raise ModelError(
                        f"{loc}: *{self.kw.title()} entry: {f!r} is neither a label nor a set "
                        f"name (in {text!r})"
                    ) from None
                entries.append(("set", _strip_instance(_unquote(f)).lower(), loc))
        if ids:
            entries.append(("ids", ids, loc))

    def _transform(self, fields: list[str], text: str, loc: _Loc) -> None:
        fields = [f for f in fields if f != ""]
        if len(fields) != 6:
            raise ModelError(
                f"{loc}: *Transform entry: expected 'ax, ay, az, bx, by, bz', got {text!r}"
            )
        v = self._floats(fields, loc, "*Transform entry", "ax, ay, az, bx, by, bz", text)
        if self.tr_type == "S":
            raise ModelError(f"{loc}: *Transform, TYPE=S (spherical) is not supported")
        self.scope.transforms.append(
            (self.tr_nset, self.tr_type, np.array(v[:3]), np.array(v[3:]), loc)
        )

    def _boundary(self, fields: list[str], text: str, loc: _Loc) -> None:
        fields = [f for f in fields if f != ""]
        if not fields:
            return
        target = _strip_instance(_unquote(fields[0]))
        if len(fields) >= 2 and fields[1].upper() in _BOUNDARY_TYPES:
            dofs = _BOUNDARY_TYPES[fields[1].upper()]
        else:
            try:
                first = int(fields[1]) if len(fields) > 1 else 0
                last = int(fields[2]) if len(fields) > 2 and fields[2] else first
            except ValueError:
                raise ModelError(
                    f"{loc}: *Boundary entry: expected 'node or set, first DOF[, last DOF"
                    f"[, value]]', got {text!r}"
                ) from None
            dofs = tuple(range(first, last + 1))
        self.scope.boundaries.append((target.lower(), dofs, loc))

    def _need_material(self, loc: _Loc) -> str:
        if self.material is None:
            raise ModelError(f"{loc}: *{self.kw.title()} data outside a *Material")
        return self.material

    def _density(self, fields: list[str], text: str, loc: _Loc) -> None:
        mat = self._need_material(loc)
        vals = self._floats([f for f in fields if f != ""][:1], loc, "*Density entry",
                            "density[, temperature]", text)
        if not vals:
            raise ModelError(f"{loc}: *Density entry: expected 'density', got {text!r}")
        self.materials[mat].setdefault("density", vals[0])

    def _elastic(self, fields: list[str], text: str, loc: _Loc) -> None:
        mat = self._need_material(loc)
        vals = self._floats([f for f in fields if f != ""], loc, "*Elastic entry",
                            "E, nu[, temperature]", text)
        entry = self.materials[mat]
        if self.elastic_type == "ISOTROPIC":
            if len(vals) < 2:
                raise ModelError(f"{loc}: *Elastic entry: expected 'E, nu', got {text!r}")
            entry.setdefault("elastic", (vals[0], vals[1]))
        else:
            entry.setdefault("elastic_type", self.elastic_type.lower())
            entry.setdefault("elastic_data", []).append(vals)

    def _section(self, fields: list[str], text: str, loc: _Loc) -> None:
        vals = [f for f in fields if f != ""]
        if vals:
            self.section["data"].append(vals)

    def _instance_data(self, fields: list[str], text: str, loc: _Loc) -> None:
        inst = self.instance
        assert inst is not None
        vals = self._floats([f for f in fields if f != ""], loc, "*Instance positioning",
                            "x, y, z' or 'ax, ay, az, bx, by, bz, angle", text)
        if inst.n_data == 0:
            if len(vals) != 3:
                raise ModelError(f"{loc}: *Instance translation: expected 'x, y, z', got "
                                 f"{text!r}")
            inst.translation = np.array(vals)
        elif inst.n_data == 1:
            if len(vals) != 7:
                raise ModelError(f"{loc}: *Instance rotation: expected 'ax, ay, az, bx, by, "
                                 f"bz, angle', got {text!r}")
            inst.rotation = (np.array(vals[:3]), np.array(vals[3:6]), vals[6])
        else:
            raise ModelError(f"{loc}: *Instance: more than two positioning lines ({text!r})")
        inst.n_data += 1

    # ---------------------------------------------------------------- flatten
    def _finish(self) -> InpData:
        # Read whole (over 120 lines): the input deck's keyword table, resolved in order.
        R, c = np.eye(3), np.zeros(3)
        scopes: list[_Scope]
        placed: set[int] = set()  # scopes whose nodes the instance positioning moves
        if self.assembly is None and not self.instances:
            scopes = [self.top]
            if self.parts and not self.top.nodes:
                self.notes.append("parts without an assembly were ignored")
        else:
            with_nodes = []
            for inst in self.instances:
                if inst.part not in self.parts:
                    raise ModelError(f"{inst.loc}: *Instance of part {inst.part!r}, which is "
                                     "not defined")
                if self.parts[inst.part].nodes or inst.scope.nodes:
                    with_nodes.append(inst)
            if len(with_nodes) > 1:
                names = ", ".join(i.name for i in with_nodes)
                raise ModelError(
                    f"{self.path.name}: {len(with_nodes)} part instances with nodes ({names}): "
                    "only a single-instance assembly is supported, because the matrix output "
                    "of several instances uses Abaqus' internal node numbers; write the deck "
                    "without parts and assemblies"
                )
            scopes = [self.top]
            if with_nodes:
                inst = with_nodes[0]
                R, c = inst.matrix()
                scopes += [self.parts[inst.part], inst.scope]
            asm = self.assembly or _Scope("assembly")
            if asm.nodes and with_nodes:
                raise ModelError(
                    f"{asm.nodes[0].locs[0]}: assembly-level nodes beside instance "
                    f"{with_nodes[0].name!r} are not supported (their labels in the matrix "
                    "output are Abaqus' internal numbers); write the deck without parts and "
                    "assemblies"
                )
            scopes.append(asm)
            # Nodes of the instance (part- or instance-level) are positioned; others are not.
            placed = {id(s) for s in scopes[1:-1]}
        # ---- nodes
        ids_l, xyz_l, locs = [np.zeros(0, dtype=np.int64)], [np.zeros((0, 3))], []
        for s in scopes:
            for b in s.nodes:
                ids_l.append(b.ids)
                xyz_l.append(b.xyz @ R.T + c if id(s) in placed else b.xyz)
                locs.extend(b.locs)
        node_ids = np.concatenate(ids_l)
        coords = np.concatenate(xyz_l)
        if node_ids.size:
            order = np.argsort(node_ids, kind="stable")
            dup = np.nonzero(np.diff(node_ids[order]) == 0)[0]
            if dup.size:
                i, j = order[dup[0]], order[dup[0] + 1]
                raise ModelError(f"{locs[j]}: node {node_ids[j]} defined twice (first at "
                                 f"{locs[i]})")
            node_ids, coords = node_ids[order], coords[order]
        # ---- elements
        elements: dict[int, tuple[str, tuple[int, ...]]] = {}
        known = set(node_ids.tolist())
        for s in scopes:
            for eid, (etype, nodes, loc) in s.elements.items():
                if eid in elements:
                    raise ModelError(f"{loc}: element {eid} defined twice")
                bad = [n for n in nodes if n not in known]
                if bad:
                    raise ModelError(f"{loc}: element {eid} ({etype}) uses node {bad[0]}, "
                                     "which is not defined")
                elements[eid] = (etype, nodes)
        # ---- sets
        raw_n: dict[str, list] = {}
        raw_e: dict[str, list] = {}
        internal: set[str] = set()
        for s in scopes:
            for name, entries in s.nsets.items():
                raw_n.setdefault(name, []).extend(entries)
            for name, entries in s.elsets.items():
                raw_e.setdefault(name, []).extend(entries)
            internal |= s.internal
        elsets = _resolve_sets(raw_e, "element set", None)
        def elset_nodes(name: str, loc: _Loc) -> list[int]:
            if name not in elsets:
                raise ModelError(f"{loc}: *Nset, elset={name}: no such element set")
            return [n for e in elsets[name].tolist() if e in elements for n in elements[e][1]]
        nsets = _resolve_sets(raw_n, "node set", elset_nodes)
        # ---- transforms
        transforms: dict[int, np.ndarray] = {}
        xyz_of = dict(zip(node_ids.tolist(), coords, strict=True))
        for s in scopes:
            rot = R if id(s) in placed else np.eye(3)
            shift = c if id(s) in placed else np.zeros(3)
            for nset, ttype, a, b, loc in s.transforms:
                if nset not in nsets:
                    raise ModelError(f"{loc}: *Transform, nset={nset}: no such node set")
                for nid in nsets[nset].tolist():
                    if nid in transforms:
                        raise ModelError(f"{loc}: node {nid} has two *Transform definitions")
                    if nid not in xyz_of:
                        raise ModelError(f"{loc}: *Transform on node {nid}, which is not "
                                         "defined")
                    if ttype == "R":
                        transforms[nid] = rot @ _rect_frame(a, b, loc)
                    else:
                        pa, pb = rot @ a + shift, rot @ b + shift
                        transforms[nid] = _cyl_frame(pa, pb, xyz_of[nid], nid, loc)
        # ---- boundaries
        boundaries: dict[int, set[int]] = {}
        for s in scopes:
            for target, dofs, loc in s.boundaries:
                try:
                    targets = [int(target)]
                except ValueError:
                    if target not in nsets:
                        raise ModelError(f"{loc}: *Boundary on {target!r}: no such node set or "
                                         "node") from None
                    targets = nsets[target].tolist()
                for nid in targets:
                    boundaries.setdefault(nid, set()).update(dofs)
        return InpData(
            path=self.path, node_ids=node_ids, coords=coords, nsets=nsets, elsets=elsets,
            elements=elements, transforms=transforms, materials=self.materials,
            sections=self.sections,
            boundaries={k: tuple(sorted(v)) for k, v in boundaries.items()},
            internal_sets=frozenset(internal), matrix_output=self.matrix_output,
            notes=tuple(self.notes),
        )


LABEL_MAX = 2**31 - 1  # Abaqus labels are 32-bit integers


def _label(f: str) -> int:
    """An integer label within ±`LABEL_MAX` (ValueError otherwise, as ``int`` raises)."""
    v = int(f)
    if abs(v) > LABEL_MAX:
        raise ValueError(f"label {f!r} is beyond the 32-bit range of Abaqus labels")
    return v


def _node_label(f: str) -> int:
    """A node or element label, possibly ``instance.label``."""
    f = f.strip()
    if "." in f and not f.replace(".", "").lstrip("-").isdigit():
        f = f.rsplit(".", 1)[1]
    return _label(f)


def _strip_instance(name: str) -> str:
    return name.rsplit(".", 1)[1] if "." in name else name


def _resolve_sets(raw: dict[str, list], what: str, elset_nodes) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    busy: set[str] = set()

    def get(name: str, loc: _Loc | None) -> np.ndarray:
        if name in out:
            return out[name]
        if name not in raw:
            raise ModelError(f"{loc}: {what} {name!r} is not defined")
        if name in busy:
            raise ModelError(f"{loc}: {what} {name!r} refers to itself")
        busy.add(name)
        parts = []
        for kind, val, eloc in raw[name]:
            if kind == "ids":
                parts.append(np.asarray(val, dtype=np.int64))
            elif kind == "set":
                parts.append(get(val, eloc))
            else:
                parts.append(np.asarray(elset_nodes(val, eloc), dtype=np.int64))
        busy.discard(name)
        out[name] = np.unique(np.concatenate(parts)) if parts else np.zeros(0, dtype=np.int64)
        return out[name]

    for name in raw:
        get(name, None)
    return out


def _rect_frame(a: np.ndarray, b: np.ndarray, loc: _Loc) -> np.ndarray:
    """TYPE=R: a on the local x axis, b in the local x–y plane (origin at the global one)."""
    na = float(np.linalg.norm(a))
    z = np.cross(a, b)
    nz = float(np.linalg.norm(z))
    if na == 0 or nz <= 1e-12 * na * max(float(np.linalg.norm(b)), 1e-300):
        raise ModelError(f"{loc}: *Transform, TYPE=R: points a and b do not span a plane")
    x = a / na
    z = z / nz
    return np.column_stack([x, np.cross(z, x), z])


def _cyl_frame(a: np.ndarray, b: np.ndarray, p: np.ndarray, nid: int, loc: _Loc) -> np.ndarray:
    """TYPE=C: a and b on the cylinder axis; local axes (r, θ, z) at the node p."""
    ax = b - a
    nax = float(np.linalg.norm(ax))
    if nax == 0:
        raise ModelError(f"{loc}: *Transform, TYPE=C: points a and b are equal")
    z = ax / nax
    d = p - a
    r = d - (d @ z) * z
    nr = float(np.linalg.norm(r))
    if nr <= 1e-12 * max(float(np.linalg.norm(d)), nax):
        raise ModelError(f"{loc}: *Transform, TYPE=C: node {nid} lies on the cylinder axis, "
                         "where the radial direction is undefined")
    x = r / nr
    return np.column_stack([x, np.cross(z, x), z])


def read_inp(path: str | Path) -> InpData:
    """Parse an Abaqus input deck (see the module docstring for what is read).

    Parameters
    ----------
    path : str or Path
        The ``.inp`` deck.

    Returns
    -------
    InpData
        Nodes, elements, sets, nodal frames, boundaries, materials and sections (file units,
        global frame).

    Raises
    ------
    ModelError
        For a malformed line, a missing include, or an unsupported construct, naming the file
        and line.
    """
    return _InpParser(Path(path)).run()


__all__ = ["ELEMENT_DOF_RULES", "InpData", "LABEL_MAX", "MAX_INCLUDE_DEPTH", "element_dofs",
           "read_inp"]
