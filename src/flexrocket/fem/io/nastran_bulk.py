"""Nastran bulk data, shared by the Nastran (DMIG punch, f06) and OP4 readers. From the
deck's cards (:mod:`flexrocket.fem.io.nastran_cards` holds the numbers, the cards in small,
large and free field, the deck with INCLUDE, BEGIN BULK and case control, and the GRID/SET1
writer `write_bdf`): the coordinate systems, grids, constraints and the element census
(:func:`read_bdf_grids` → :class:`NastranBulk`); an `FEModel` from matrix triplets over the
grids' labels (:func:`model_from_bulk`); the choice of the stiffness/mass pair
(:func:`pick_matrices`); and the sniffing of Nastran text files.

:mod:`flexrocket.fem.io.nastran` documents the formats and re-exports the public names; both
it and :mod:`flexrocket.fem.io.op4` import this module, which imports neither.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...errors import ModelError
from ..model import FEModel
from .columns import TextLines
from .common import (
    LabelledMatrix,
    MatrixTriplets,
    all_distinct,
    build_model,
    triplets_to_matrix,
    unique_ints,
)
from .nastran_cards import INT_RE, Card, Deck, cards_of, dof_components
from .numbers import field_lines, read_reals, unsigned_fields

SNIFF_BYTES = 16384


# ------------------------------------------------------------------ coordinate systems
@dataclass(frozen=True)
class CoordSystem:
    """A coordinate system resolved to basic. ``kind`` R (x, y, z), C (r, θ°, z) or
    S (r, θ°, φ°); ``origin`` in basic; ``axes`` columns = its x, y, z axes in basic."""

    cid: int
    kind: str
    origin: np.ndarray
    axes: np.ndarray

    def to_basic(self, xyz) -> np.ndarray:
        """Basic positions of points given in this system's coordinates ((n, 3) or (3,)).

        Parameters
        ----------
        xyz : array_like
            (n, 3) or (3,) coordinates in this system: x, y, z (R); r, θ [deg], z (C); or r,
            θ [deg] from the z axis, φ [deg] (S); file length unit.

        Returns
        -------
        ndarray
            Basic positions, the shape of ``xyz``.
        """
        x = np.asarray(xyz, dtype=float)
        one = x.ndim == 1
        x = np.atleast_2d(x)
        if self.kind == "C":
            t = np.radians(x[:, 1])
            x = np.column_stack([x[:, 0] * np.cos(t), x[:, 0] * np.sin(t), x[:, 2]])
        elif self.kind == "S":
            t, p = np.radians(x[:, 1]), np.radians(x[:, 2])
            r = x[:, 0]
            x = np.column_stack([r * np.sin(t) * np.cos(p), r * np.sin(t) * np.sin(p),
                                 r * np.cos(t)])
        out = self.origin + x @ self.axes.T
        return out[0] if one else out

    def from_basic(self, p) -> np.ndarray:
        """This system's coordinates of basic positions (inverse of :meth:`to_basic`).

        Parameters
        ----------
        p : array_like
            (n, 3) or (3,) basic positions.

        Returns
        -------
        ndarray
            This system's coordinates, the shape of ``p``; angles [deg] as `numpy.arctan2` gives
        them (θ in [0, 180] for S).
        """
        p = np.asarray(p, dtype=float)
        one = p.ndim == 1
        x = (np.atleast_2d(p) - self.origin) @ self.axes
        if self.kind == "C":
            x = np.column_stack([np.hypot(x[:, 0], x[:, 1]),
                                 np.degrees(np.arctan2(x[:, 1], x[:, 0])), x[:, 2]])
        elif self.kind == "S":
            rxy = np.hypot(x[:, 0], x[:, 1])
            x = np.column_stack([np.sqrt(rxy**2 + x[:, 2] ** 2),
                                 np.degrees(np.arctan2(rxy, x[:, 2])),
                                 np.degrees(np.arctan2(x[:, 1], x[:, 0]))])
        return x[0] if one else x

    def frames_at(self, p) -> np.ndarray:
        """(n, 3, 3) displacement frames at basic positions ``p``: columns = the local
        directions (x, y, z; r, θ, z; or r, θ, φ) in basic components.

        Parameters
        ----------
        p : array_like
            (n, 3) or (3,) basic positions.

        Returns
        -------
        ndarray
            (n, 3, 3) frames Λ, u_basic = Λ u_local (the same ``axes`` everywhere for R).
        """
        p = np.atleast_2d(np.asarray(p, dtype=float))
        n = p.shape[0]
        if self.kind == "R":
            return np.broadcast_to(self.axes, (n, 3, 3)).copy()
        x = (p - self.origin) @ self.axes
        ph = np.arctan2(x[:, 1], x[:, 0])
        cp, sp_ = np.cos(ph), np.sin(ph)
        z0 = np.zeros(n)
        if self.kind == "C":
            e1 = np.column_stack([cp, sp_, z0])
            e2 = np.column_stack([-sp_, cp, z0])
            e3 = np.column_stack([z0, z0, np.ones(n)])
        else:
            th = np.arctan2(np.hypot(x[:, 0], x[:, 1]), x[:, 2])
            ct, st = np.cos(th), np.sin(th)
            e1 = np.column_stack([st * cp, st * sp_, ct])
            e2 = np.column_stack([ct * cp, ct * sp_, -st])
            e3 = np.column_stack([-sp_, cp, z0])
        local = np.stack([e1, e2, e3], axis=2)  # (n, 3 comps, 3 axes)
        return np.einsum("ij,njk->nik", self.axes, local)


BASIC = CoordSystem(0, "R", np.zeros(3), np.eye(3))


def _axes_from_points(a, b, c, card: Card) -> np.ndarray:
    ez = b - a
    nz = np.linalg.norm(ez)
    if not nz > 0:
        raise ModelError(
            f"{card.file} line {card.line}: {card.label()}: points A and B coincide, "
            "so the z axis is undefined"
        )
    ez = ez / nz
    ey = np.cross(ez, c - a)
    ny = np.linalg.norm(ey)
    if not ny > 1e-12 * max(nz, np.linalg.norm(c - a)):
        raise ModelError(
            f"{card.file} line {card.line}: {card.label()}: point C lies on the z axis, "
            "so the xz plane is undefined"
        )
    ey = ey / ny
    ex = np.cross(ey, ez)
    return np.column_stack([ex, ey, ez])


# ---------------------------------------------------------------------------- elements
_E2 = (3, 4)
_ELEMENTS: dict[str, tuple[int | None, tuple[int, ...]]] = {
    **{k: (2, _E2) for k in ("CBAR", "CBEAM", "CROD", "CTUBE", "CBUSH", "CBUSH1D", "CGAP",
                             "CVISC", "CBEND", "CWELD", "CFAST")},
    "CONROD": (None, (2, 3)),
    **{k: (2, tuple(range(3, 7))) for k in ("CQUAD4", "CQUADR", "CSHEAR")},
    **{k: (2, tuple(range(3, 6))) for k in ("CTRIA3", "CTRIAR")},
    "CQUAD8": (2, tuple(range(3, 11))),
    "CTRIA6": (2, tuple(range(3, 9))),
    "CQUAD": (2, tuple(range(3, 12))),
    "CTETRA": (2, tuple(range(3, 13))),
    "CPENTA": (2, tuple(range(3, 18))),
    "CHEXA": (2, tuple(range(3, 23))),
    "CPYRAM": (2, tuple(range(3, 16))),
    **{k: (2, (3, 5)) for k in ("CELAS1", "CDAMP1", "CMASS1")},
    **{k: (None, (3, 5)) for k in ("CELAS2", "CDAMP2", "CMASS2")},
    **{k: (None, (2,)) for k in ("CONM1", "CONM2")},
    **{k: (None, (2, 3)) for k in ("RBAR", "RROD", "PLOTEL")},
    **{k: (None, ()) for k in ("RBE1", "RBE2", "RBE3", "CELAS3", "CELAS4", "CMASS3",
                               "CMASS4", "CDAMP3", "CDAMP4")},
}


def _int_or_none(s: str) -> int | None:
    s = s.strip()
    return int(s) if INT_RE.match(s) else None


# --------------------------------------------------------------------------- bulk data
@dataclass(frozen=True)
class NastranBulk:
    """What a bulk-data deck says about the grids (positions in basic, file units).

    node_ids (sorted), coords (n, 3) basic, cp/cd (n,) the systems of each GRID, frames
    (grid → 3×3, columns = its CD axes in basic; only where CD is not basic), ps_dofs and
    spc_dofs ((k, 2) grid, component held by PS / by the selected SPC sets), spoints,
    suport_dofs, element_kinds (card name → count), groups (``pid-<n>``: grids of the
    elements of property n; SET1 sets by name), condensed_dofs (``$FLEXROCKET CONDENSED``),
    coord_systems (cid → `CoordSystem`)."""

    source: str
    node_ids: np.ndarray
    coords: np.ndarray
    cp: np.ndarray
    cd: np.ndarray
    frames: Mapping[int, np.ndarray] = field(default_factory=dict)
    ps_dofs: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    spc_dofs: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    spoints: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    suport_dofs: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    element_kinds: Mapping[str, int] = field(default_factory=dict)
    groups: Mapping[str, np.ndarray] = field(default_factory=dict)
    condensed_dofs: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    coord_systems: Mapping[int, CoordSystem] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    @classmethod
    def from_table(cls, node_ids, coords, source: str = "<node table>") -> NastranBulk:
        """Grids from plain arrays (basic frame, no constraints or frames).

        Parameters
        ----------
        node_ids : array_like
            (n,) grid ids.
        coords : array_like
            (n, 3) basic positions, file length unit.
        source : str
            Name for messages.

        Returns
        -------
        NastranBulk
            The grids sorted by id, CP = CD = 0.

        Raises
        ------
        ModelError
            When the counts of ids and coordinates differ.
        """
        ids = np.asarray(node_ids, dtype=np.int64).ravel()
        xyz = np.asarray(coords, dtype=float).reshape(-1, 3)
        if xyz.shape[0] != ids.size:
            raise ModelError(f"{source}: {ids.size} node ids but {xyz.shape[0]} coordinates")
        o = np.argsort(ids)
        zero = np.zeros(ids.size, dtype=np.int64)
        return cls(source=source, node_ids=ids[o], coords=xyz[o], cp=zero, cd=zero)

    @property
    def n_grids(self) -> int:
        return int(self.node_ids.size)

    def gset_labels(self) -> np.ndarray:
        """(n, 2) labels of the g-set in Nastran's order: grids and scalar points by
        ascending id, six components per grid, component 0 for a scalar point.

        Returns
        -------
        ndarray
            (6 n_grids + n_spoints, 2) int64 (id, component).
        """
        ids = np.concatenate([self.node_ids, self.spoints])
        kind = np.concatenate([np.ones(self.node_ids.size, dtype=int),
                               np.zeros(self.spoints.size, dtype=int)])
        o = np.argsort(ids, kind="stable")
        out = []
        for i, k in zip(ids[o].tolist(), kind[o].tolist(), strict=True):
            if k:
                out.extend((i, c) for c in range(1, 7))
            else:
                out.append((i, 0))
        return np.asarray(out, dtype=np.int64).reshape(-1, 2)


def _grid_fields_fast(cards: Sequence[Card], d_cp: int, d_cd: int):
    """(CP, X1–X3, CD, PS components or None where blank) of GRID cards converted as whole
    columns (blank fields take their defaults), or None when a field is not a plain integer,
    a real NumPy reads (``E`` or ``D`` exponents) or component digits — the card-by-card
    loop then names it (and reads Nastran's compact ``1.5-3``)."""
    def column(i: int) -> np.ndarray:
        return np.char.strip(np.array([c.fields[i] if i < len(c.fields) else "" for c in cards],
                                      dtype="U16"))

    def ints(i: int, default: int) -> np.ndarray:
        col = column(i)
        if not np.char.isdigit(np.char.lstrip(col[col != ""], "-")).all():
            raise ValueError
        return np.where(col == "", str(default), col).astype(np.int64)

    def reals(i: int) -> np.ndarray:
        col = column(i)
        if not set("".join(col.tolist())) <= _REAL_CHARS:  # NumPy would take "1_0", "inf"
            raise ValueError
        return np.char.replace(np.char.upper(np.where(col == "", "0", col)), "D", "E"
                               ).astype(float)

    try:
        cp, cd = ints(2, d_cp), ints(6, d_cd)
        xyz = np.column_stack([reals(3), reals(4), reals(5)])
        ps = [dof_components(t) if t else None for t in column(7).tolist()]
    except ValueError:
        return None
    return cp, xyz, cd, ps


_REAL_CHARS = set("0123456789.+-eEdD")


@dataclass(frozen=True)
class _GridColumns:
    """The GRID cards of a deck read as columns (`_grid_columns`): fields as given, blank
    CP/CD as −1 (GRDSET's defaults apply), PS as text (None: blank)."""

    ids: np.ndarray
    cp: np.ndarray
    xyz: np.ndarray
    cd: np.ndarray
    ps: list[str | None]
    card_lines: dict[int, tuple[int, ...]]  # grid id → its 1-based line numbers
    text: TextLines


class _LazyGrids(Mapping):
    """Grid id → its `Card`, built from the deck's text only when asked for (a message or a
    CORD1 definition needs it)."""

    def __init__(self, text: TextLines, fname: str, card_lines: dict[int, tuple]):
        self._text, self._fname, self._where = text, fname, card_lines

    def __getitem__(self, gid: int) -> Card:
        t = self._text
        lines = [(t.raw[t.start[k - 1]:t.start[k - 1] + t.length[k - 1]].decode("latin-1"), k,
                  self._fname) for k in self._where[gid]]
        (card,) = cards_of(iter(lines))
        return card

    def __iter__(self):
        return iter(self._where)

    def __len__(self) -> int:
        return len(self._where)


_BEGIN_BULK_BYTES = re.compile(rb"(?im)^ *BEGIN +BULK")
_ENDDATA_BYTES = re.compile(rb"(?im)^ *ENDDATA")
_INCLUDE_BYTES = re.compile(rb"(?im)^ *INCLUDE")
_OTHER_BREAKS = (b"\x0b", b"\x0c", b"\x1c", b"\x1d", b"\x1e", b"\x85", b"\xe2\x80\xa8",
                 b"\xe2\x80\xa9", b"\r", b"\t", b"\x00")


def _grid_columns(raw: bytes) -> _GridColumns | None:
    """The GRID cards of a plain fixed-field deck, their fields gathered as columns from the
    text's bytes, or None (the card loop then reads them). Plain: one file (no INCLUDE); no
    tabs, CRs or other line breaks; in the bulk section no free-field line, inline ``$``
    comment or line past column 80; every GRID card one small-field line or a GRID* line
    with one ``*`` continuation; plain ids, components and reals (E or D exponents)."""
    bulk = _plain_bulk_lines(raw)
    if bulk is None:
        return None
    text, lines = bulk
    cards = _grid_card_lines(text, lines)
    if cards is None:
        return None
    first, second, large = cards

    def col(small: int, big_line: int, big: int) -> np.ndarray:
        """A field's text: columns small… of a GRID line, or big… of a GRID* card's first
        (big_line 0) or continuation line (1); 16 columns either way, blank-padded."""
        f_small = np.full(first.size, b" " * 16, dtype="S16")
        f_small.view(np.uint8).reshape(-1, 16)[:, :8] = \
            text.field(first, small, 8).view(np.uint8).reshape(-1, 8)
        return np.where(large, text.field(second if big_line else first, big, 16), f_small)

    ids = unsigned_fields(col(8, 0, 8))
    if ids is None or np.any(ids <= 0) or not all_distinct(ids):
        return None
    systems = [_optional_unsigned(col(*where)) for where in ((16, 0, 24), (48, 1, 24))]
    xyz = [read_reals(field_lines(np.where(np.char.strip(f) == b"", b"0.", f)), f.size,
                      fortran_d=True)
           for f in (col(24, 0, 40), col(32, 0, 56), col(40, 1, 8))]
    if any(v is None for v in (*systems, *xyz)):
        return None
    ps = [t.decode() if t else None for t in np.char.strip(col(56, 1, 40)).tolist()]
    card_lines = {int(g): (int(a) + 1,) if a == b else (int(a) + 1, int(b) + 1)
                  for g, a, b in zip(ids.tolist(), first.tolist(), second.tolist(),
                                     strict=True)}
    return _GridColumns(ids=ids, cp=systems[0], xyz=np.column_stack(xyz), cd=systems[1],
                        ps=ps, card_lines=card_lines, text=text)


def _plain_bulk_lines(raw: bytes) -> tuple[TextLines, np.ndarray] | None:
    """The deck's lines and the indices of its bulk section (after BEGIN BULK, if any, up to
    ENDDATA), or None when the deck is not plain (see `_grid_columns`)."""
    if any(b in raw for b in _OTHER_BREAKS) or _INCLUDE_BYTES.search(raw):
        return None
    text = TextLines.of(raw if raw.endswith(b"\n") else raw + b"\n")
    n_lines = text.length.size
    begin = _BEGIN_BULK_BYTES.search(raw)
    first = int(np.searchsorted(text.start, begin.start(), side="right")) if begin else 0
    end = _ENDDATA_BYTES.search(raw, text.start[first] if first < n_lines else len(raw))
    stop = int(np.searchsorted(text.start, end.start(), side="right")) - 1 if end else n_lines
    bulk = np.arange(first, stop)
    every = text.field(bulk, 0, 80)
    comment = np.char.startswith(every, b"$")
    if np.any(text.length[bulk] > 80) or np.any(~comment & (
            (np.char.find(every, b"$") >= 0) | (np.char.find(every, b",") >= 0))):
        return None
    return text, bulk


def _grid_card_lines(text: TextLines, bulk: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(first line, second line, GRID*?) of each GRID card among the ``bulk`` lines, or None
    when a GRID card is not one small-field line or a GRID* line and one ``*`` continuation.
    Blank lines, comments and continuations are told as `cards_of` tells them."""
    head = np.char.strip(text.field(bulk, 0, 8))
    skip = np.char.startswith(head, b"$") | (np.char.strip(text.field(bulk, 0, 80)) == b"")
    cont = ~skip & ((head == b"") | np.char.startswith(head, b"+") |
                    np.char.startswith(head, b"*"))
    name = np.char.upper(head)
    large = name == b"GRID*"
    start = large | (name == b"GRID")
    if not start.any() or np.any(np.char.startswith(name, b"GRID") & ~start & ~cont):
        return None  # (GRIDX, GRID**, …: not ours to guess)
    read = np.flatnonzero(~skip)  # the lines `cards_of` reads, by position in `bulk`
    at = np.searchsorted(read, np.flatnonzero(start))
    nxt = np.append(read, [-1, -1])  # (−1: no line)
    after1, after2 = nxt[at + 1], nxt[at + 2]
    cont_of = np.append(cont, False)
    star_of = np.append(np.char.startswith(head, b"*"), False)
    is_large = large[read[at]]
    ok = np.where(is_large, star_of[after1] & ~cont_of[after2], ~cont_of[after1])
    if not ok.all():
        return None
    first = bulk[read[at]]
    return first, np.where(is_large, bulk[after1], first), is_large


def _optional_unsigned(fields: np.ndarray) -> np.ndarray | None:
    """Unsigned integers of fields, −1 where blank; None if a given one is not one."""
    f = np.char.strip(fields)
    given = f != b""
    v = np.full(f.size, -1, dtype=np.int64)
    if given.any():
        got = unsigned_fields(fields[given])
        if got is None:
            return None
        v[given] = got
    return v


def read_bdf_grids(path: str | Path) -> NastranBulk:
    """Grids, coordinate systems, constraints and elements of a bulk-data deck.

    Parameters
    ----------
    path : str or Path
        The bulk-data deck (with INCLUDEs).

    Returns
    -------
    NastranBulk
        The grids (basic, file units), their CD frames, PS/SPC-held, SUPORT and condensed DOF,
        scalar points, groups, element counts and coordinate systems.

    Raises
    ------
    ModelError
        For a bad card, a grid or system defined twice, an undefined or circular coordinate
        system, or a truncated deck.
    """
    path = Path(path)
    try:
        fast = _grid_columns(path.read_bytes())
    except OSError:
        fast = None
    try:
        return _read_bdf_grids(path, fast)
    except (ModelError, ValueError):
        if fast is None:
            raise
    return _read_bdf_grids(path, None)  # the card loop names what is wrong


def _read_bdf_grids(path: Path, fast: _GridColumns | None) -> NastranBulk:
    # Read whole (over 120 lines): the GRID/CORD2* card loop with its coordinate-system resolution.
    deck = Deck(path)
    if fast is not None:
        deck.skip = frozenset(k for ks in fast.card_lines.values() for k in ks)
    grdset = None
    grids: Mapping[int, Card] = {}
    cords: dict[int, tuple[Card, int]] = {}  # cid → (card, slot for CORD1: 0 or 1)
    spc: dict[int, list[tuple[int, int]]] = {}
    spcadd: dict[int, list[int]] = {}
    spoints: list[int] = []
    suport: list[tuple[int, int]] = []
    sets: dict[int, list[int]] = {}
    kinds: dict[str, int] = {}
    pid_grids: dict[int, set[int]] = {}
    for card in deck.cards():
        n = card.name
        if n == "GRID":
            gid = card.integer(1, "ID")
            if gid <= 0:
                raise card.error(1, "ID", "a positive grid id")
            if gid in grids:
                raise ModelError(
                    f"{card.file} line {card.line}: GRID {gid} defined twice (first on line "
                    f"{grids[gid].line} of {grids[gid].file})"
                )
            grids[gid] = card
        elif n == "GRDSET":
            grdset = card
        elif n in ("CORD2R", "CORD2C", "CORD2S"):
            cid = card.integer(1, "CID")
            _add_cord(cords, cid, card, 0)
        elif n in ("CORD1R", "CORD1C", "CORD1S"):
            _add_cord(cords, card.integer(1, "CIDA"), card, 0)
            if card.raw(5):
                _add_cord(cords, card.integer(5, "CIDB"), card, 1)
        elif n == "SPC":
            sid = card.integer(1, "SID")
            for g_i in (2, 5):
                if card.raw(g_i):
                    g = card.integer(g_i, "G")
                    spc.setdefault(sid, []).extend((g, c) for c in card.comps(g_i + 1, "C"))
        elif n == "SPC1":
            sid = card.integer(1, "SID")
            comps = card.comps(2, "C")
            for g in card.ids(3, "G"):
                spc.setdefault(sid, []).extend((g, c) for c in comps)
        elif n == "SPCADD":
            spcadd[card.integer(1, "SID")] = card.ids(2, "S")
        elif n == "SPOINT":
            spoints.extend(card.ids(1, "ID"))
        elif n == "SUPORT":
            for i in range(1, len(card.fields) - 1, 2):
                if card.raw(i):
                    g = card.integer(i, "ID")
                    suport.extend((g, c) for c in card.comps(i + 1, "C"))
        elif n == "SUPORT1":
            for i in range(2, len(card.fields) - 1, 2):
                if card.raw(i):
                    g = card.integer(i, "ID")
                    suport.extend((g, c) for c in card.comps(i + 1, "C"))
        elif n == "SET1":
            sets.setdefault(card.integer(1, "SID"), []).extend(
                i for i in _lenient_ids(card, 2)
            )
        elif n in _ELEMENTS:
            kinds[n] = kinds.get(n, 0) + 1
            pid_i, grid_i = _ELEMENTS[n]
            if pid_i is not None and grid_i:
                pid = _int_or_none(card.raw(pid_i))
                if pid is None or pid == 0:
                    pid = _int_or_none(card.raw(1))  # PID defaults to EID
                if pid is not None:
                    members = pid_grids.setdefault(pid, set())
                    for i in grid_i:
                        g = _int_or_none(card.raw(i))
                        if g:
                            members.add(g)

    # GRDSET defaults.
    d_cp = d_cd = 0
    d_ps: list[int] = []
    if grdset is not None:
        d_cp = grdset.integer(2, "CP", 0)
        d_cd = grdset.integer(6, "CD", 0)
        d_ps = grdset.comps(7, "PS")

    if fast is not None:
        if grids:
            raise ModelError("GRID cards the column path did not read")  # (read again)
        order = np.argsort(fast.ids)
        ids = fast.ids[order]
        grids = _LazyGrids(fast.text, path.name, fast.card_lines)
        cp = np.where(fast.cp[order] < 0, d_cp, fast.cp[order])
        cd = np.where(fast.cd[order] < 0, d_cd, fast.cd[order])
        raw = fast.xyz[order]
        ps_text = [fast.ps[k] for k in order.tolist()]
        ps = [(g, q) for g, t in zip(ids.tolist(), ps_text, strict=True)
              for q in (d_ps if t is None else dof_components(t))]
        columns = None
    else:
        ids = np.array(sorted(grids), dtype=np.int64)
        ordered = [grids[g] for g in ids.tolist()]
        columns = _grid_fields_fast(ordered, d_cp, d_cd)
    if columns is not None:
        cp, raw, cd, ps_given = columns
        ps = [(g, q) for g, given in zip(ids.tolist(), ps_given, strict=True)
              for q in (d_ps if given is None else given)]
    elif fast is None:  # card by card: the first bad field is named
        raw = np.zeros((ids.size, 3))
        cp = np.zeros(ids.size, dtype=np.int64)
        cd = np.zeros(ids.size, dtype=np.int64)
        ps = []
        for k, c in enumerate(ordered):
            cp[k] = c.integer(2, "CP", d_cp)
            raw[k] = [c.real(3, "X1", 0.0), c.real(4, "X2", 0.0), c.real(5, "X3", 0.0)]
            cd[k] = c.integer(6, "CD", d_cd)
            comps = c.comps(7, "PS") if c.raw(7) else d_ps
            ps.extend((int(ids[k]), q) for q in comps)

    geo = _Geometry(path.name, cords, grids, ids, raw, cp)
    coords = np.zeros_like(raw)
    for sys_id in np.unique(cp).tolist():
        rows = np.nonzero(cp == sys_id)[0]
        system = geo.system(sys_id, (), (grids[int(ids[rows[0]])], 2))
        coords[rows] = system.to_basic(raw[rows])
    frames: dict[int, np.ndarray] = {}
    for sys_id in np.unique(cd).tolist():
        if sys_id in (0, -1):
            continue
        rows = np.nonzero(cd == sys_id)[0]
        system = geo.system(sys_id, (), (grids[int(ids[rows[0]])], 6))
        f = system.frames_at(coords[rows])
        for r, lam in zip(rows.tolist(), f, strict=True):
            frames[int(ids[r])] = lam
    for cid in cords:
        geo.system(cid, ())

    # SPC sets: those the case control selects (through SPCADD), else all of them.
    notes = []
    if deck.spc_selected:
        chosen: set[int] = set()
        todo = list(deck.spc_selected)
        while todo:
            s = todo.pop()
            if s in chosen:
                continue
            chosen.add(s)
            todo.extend(spcadd.get(s, []))
    else:
        chosen = set(spc)
        if len(chosen) > 1:
            notes.append(f"no SPC set chosen in case control: SPC sets {sorted(chosen)} all "
                         "taken as held")
    spc_list = [d for s in sorted(chosen) for d in spc.get(s, [])]

    groups: dict[str, np.ndarray] = {
        f"pid-{pid}": np.array(sorted(g), dtype=np.int64) for pid, g in sorted(pid_grids.items())
    }
    condensed: list[tuple[int, int]] = []
    named: dict[int, str] = {}
    for text, lineno, fname in deck.notes:
        words = text.split()
        key = words[1].upper() if len(words) > 1 else ""
        try:
            if key == "GROUP":
                named[int(words[2])] = text.split(None, 3)[3].strip()
            elif key == "CONDENSED":
                condensed.extend((int(words[2]), c) for c in dof_components(words[3]))
        except (IndexError, ValueError):
            raise ModelError(f"{fname} line {lineno}: malformed $FLEXROCKET comment") from None
    for sid, members in sets.items():
        groups[named.pop(sid, f"set-{sid}")] = np.unique(np.asarray(members, dtype=np.int64))
    for _sid, gname in named.items():
        groups[gname] = np.zeros(0, dtype=np.int64)

    return NastranBulk(
        source=path.name, node_ids=ids, coords=coords, cp=cp, cd=cd, frames=frames,
        ps_dofs=_dof_array(ps), spc_dofs=_dof_array(spc_list),
        spoints=np.unique(np.asarray(spoints, dtype=np.int64)),
        suport_dofs=_dof_array(suport), element_kinds=kinds, groups=groups,
        condensed_dofs=_dof_array(condensed),
        coord_systems={cid: geo.system(cid, ()) for cid in cords}, notes=tuple(notes),
    )


def _lenient_ids(card: Card, start: int) -> list[int]:
    try:
        return card.ids(start, "ID")
    except ModelError:
        return [i for i in (_int_or_none(s) for s in card.fields[start:]) if i]


def _dof_array(pairs) -> np.ndarray:
    a = np.asarray(sorted(set(pairs)), dtype=np.int64).reshape(-1, 2)
    return a


def _add_cord(cords: dict, cid: int, card: Card, slot: int) -> None:
    if cid == 0:
        raise card.error(1 if slot == 0 else 5, "CID", "a system id other than 0 (basic)")
    if cid in cords:
        first = cords[cid][0]
        raise ModelError(
            f"{card.file} line {card.line}: coordinate system {cid} defined twice (first by "
            f"{first.name} on line {first.line})"
        )
    cords[cid] = (card, slot)


class _Geometry:
    """Resolves coordinate systems (CORD2 chains through RID, CORD1 through grid points)
    and grid positions, recursively with loop detection."""

    def __init__(self, fname, cords, grids, ids, raw, cp):
        self.fname = fname
        self.cords = cords
        self.grids = grids
        self.row = {int(g): k for k, g in enumerate(ids.tolist())}
        self.raw, self.cp = raw, cp
        self.done: dict[int, CoordSystem] = {0: BASIC}
        self.grid_done: dict[int, np.ndarray] = {}

    def system(self, cid: int, stack: tuple, ref: tuple[Card, int] | None = None
               ) -> CoordSystem:
        if cid in self.done:
            return self.done[cid]
        if cid not in self.cords:
            if ref is not None:
                card, i = ref
                raise ModelError(
                    f"{card.file} line {card.where[i][0]}: {card.label()} field "
                    f"{card.where[i][1]}: coordinate system {cid} is not defined"
                )
            raise ModelError(f"{self.fname}: coordinate system {cid} is not defined")
        key = ("cord", cid)
        if key in stack:
            chain = " → ".join(f"{k} {v}" for k, v in (*stack[stack.index(key):], key))
            card = self.cords[cid][0]
            raise ModelError(
                f"{card.file} line {card.line}: coordinate systems are defined in a loop "
                f"({chain})"
            )
        stack = (*stack, key)
        card, slot = self.cords[cid]
        kind = card.name[-1]
        if card.name.startswith("CORD2"):
            rid = card.integer(2, "RID", 0)
            ref_sys = self.system(rid, stack, (card, 2))
            pts = np.array([[card.real(3 + 3 * p + k, f"{'ABC'[p]}{k + 1}", 0.0)
                             for k in range(3)] for p in range(3)])
            a, b, c = ref_sys.to_basic(pts)
        else:
            base = 1 + 4 * slot
            pts = []
            for k in range(3):
                g = card.integer(base + 1 + k, f"G{k + 1}")
                if g not in self.row:
                    raise card.error(base + 1 + k, f"G{k + 1}", "a defined grid")
                pts.append(self.grid_basic(g, stack))
            a, b, c = pts
        out = CoordSystem(cid, kind, a, _axes_from_points(a, b, c, card))
        self.done[cid] = out
        return out

    def grid_basic(self, gid: int, stack: tuple) -> np.ndarray:
        if gid in self.grid_done:
            return self.grid_done[gid]
        k = self.row[gid]
        key = ("grid", gid)
        if key in stack:
            card = self.grids[gid]
            raise ModelError(
                f"{card.file} line {card.line}: GRID {gid} is placed in a coordinate system "
                "defined through itself"
            )
        system = self.system(int(self.cp[k]), (*stack, key), (self.grids[gid], 2))
        p = system.to_basic(self.raw[k])
        self.grid_done[gid] = p
        return p


# --------------------------------------------------------------------------- the model
_PAIRS = (("KAAX", "MAAX"), ("KGG", "MGG"), ("KAA", "MAA"), ("KFF", "MFF"), ("KLL", "MLL"),
          ("KHH", "MHH"), ("KJJ", "MJJ"), ("KXX", "MXX"))


def pick_matrices(names: Sequence[str], stiffness: str | None, mass: str | None,
                  source: str) -> tuple[str, str]:
    """Names of the stiffness and mass matrices: as given, else the first of KAAX/MAAX,
    KGG/MGG, KAA/MAA, … present, else the single K<x>/M<x> pair of the file.

    Parameters
    ----------
    names : sequence of str
        The matrix names in the file.
    stiffness, mass : str or None
        The names asked for (any case); one given, the other follows by swapping its leading
        K/M.
    source : str
        The file name, for messages.

    Returns
    -------
    stiffness : str
        The stiffness matrix's name as spelled in the file.
    mass : str
        The mass matrix's name as spelled in the file.

    Raises
    ------
    ModelError
        For a name the file lacks, one name given whose partner cannot be told from it (no
        leading K/M), no pair, or several pairs to choose from.
    """
    have = {n.upper(): n for n in names}
    listing = ", ".join(sorted(names)) or "none"
    if stiffness is None and mass is not None and mass.upper().startswith("M"):
        stiffness = "K" + mass[1:]
    if mass is None and stiffness is not None and stiffness.upper().startswith("K"):
        mass = "M" + stiffness[1:]
    if (stiffness is None) != (mass is None):  # one given, no leading K/M to swap
        given, other = ("stiffness", "mass") if mass is None else ("mass", "stiffness")
        raise ModelError(
            f"{source}: the {given} matrix {stiffness or mass!r} does not start with "
            f"{'K' if mass is None else 'M'}, so its {other} matrix cannot be told from it; "
            f"name it with {other}=... (the file has {listing})"
        )
    if stiffness is not None and mass is not None:
        for what, n in (("stiffness", stiffness), ("mass", mass)):
            if n.upper() not in have:
                raise ModelError(f"{source}: no {what} matrix {n!r}; the file has {listing}")
        return have[stiffness.upper()], have[mass.upper()]
    for k, m in _PAIRS:
        if k in have and m in have:
            return have[k], have[m]
    pairs = [(have[k], have["M" + k[1:]]) for k in sorted(have)
             if k.startswith("K") and "M" + k[1:] in have]
    if len(pairs) == 1:
        return pairs[0]
    if not pairs:
        raise ModelError(
            f"{source}: no stiffness/mass pair (KAAX/MAAX, KGG/MGG or K<x>/M<x>) among the "
            f"matrices {listing}; name them with stiffness=..., mass=..."
        )
    raise ModelError(
        f"{source}: several stiffness/mass pairs {pairs}; choose with stiffness=..., mass=..."
    )


def unique_labels(*labels: np.ndarray) -> np.ndarray:
    """Sorted unique (id, component) rows (ids ≥ 0, components 0..7) of one or more (n, 2)
    label arrays (their union: no concatenated copy of the labels).

    Parameters
    ----------
    *labels : ndarray
        (n, 2) (id, component) arrays.

    Returns
    -------
    ndarray
        (m, 2) int64 sorted distinct rows.
    """
    k = unique_ints(*(label_keys(a) for a in labels))
    return np.column_stack([k // 8, k % 8])


def label_keys(labels: np.ndarray) -> np.ndarray:
    """One integer key per (id, component) label: id × 8 + component (components 0..7).

    Parameters
    ----------
    labels : ndarray
        (n, 2) labels (reshaped if flat).

    Returns
    -------
    ndarray
        (n,) int64 keys.
    """
    labels = np.asarray(labels, dtype=np.int64).reshape(-1, 2)
    return labels[:, 0] * 8 + labels[:, 1]


def _drop_labels(t: MatrixTriplets, drop_keys: np.ndarray) -> MatrixTriplets:
    if not drop_keys.size:
        return t
    keep = ~(np.isin(label_keys(t.rows), drop_keys) | np.isin(label_keys(t.cols), drop_keys))
    if keep.all():
        return t
    return MatrixTriplets(t.rows[keep], t.cols[keep], np.asarray(t.values)[keep],
                          symmetric=t.symmetric, name=t.name)


def model_from_bulk(
    K: MatrixTriplets, M: MatrixTriplets, bulk: NastranBulk, *, units: str | None,
    source: str, metadata: Mapping[str, object] | None = None,
) -> FEModel:
    """An `FEModel` from matrix triplets over (grid, component) labels in the grids' CD
    systems and the deck's grids: DOF held by PS/SPC are dropped, the held DOF of the grids
    that keep DOF (and of fully clamped grids) go to ``metadata['constrained_dofs']``, CD
    frames are rotated to basic, massless DOF condensed (`build_model`).

    Parameters
    ----------
    K, M : common.MatrixTriplets
        Stiffness and mass over (grid, component 1..6) labels, file units.
    bulk : NastranBulk
        The deck's grids.
    units : str or None
        Unit system name; None: SI.
    source : str
        The file name(s), for messages and metadata.
    metadata : Mapping[str, object], optional
        Further metadata for the model.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame.

    Raises
    ------
    ModelError
        For DOF on scalar points or on grids the deck does not define.
    """
    for t in (K, M):
        if t.rows.size and (np.any(t.rows[:, 1] == 0) or np.any(t.cols[:, 1] == 0)):
            bad = t.rows[t.rows[:, 1] == 0][:1].tolist() or t.cols[t.cols[:, 1] == 0][:1].tolist()
            raise ModelError(
                f"{source}: {t.name} has DOF on scalar or extra point {bad[0][0]} (component "
                "0); an FE model needs grid DOF only"
            )
    held = unique_labels(np.concatenate([bulk.ps_dofs, bulk.spc_dofs]))
    held_keys = label_keys(held)
    K = _drop_labels(K, held_keys)
    M = _drop_labels(M, held_keys)
    labels = unique_ints(label_keys(K.rows), label_keys(K.cols), label_keys(M.rows),
                         label_keys(M.cols))
    present = np.column_stack([labels // 8, labels % 8])
    condensed = bulk.condensed_dofs.reshape(-1, 2)
    # Which held DOF are a constraint on the model (admissible rigid motions): on a grid
    # that keeps DOF, its held translations, and its held rotations if it has rotation DOF
    # (PS 456 on a solid grid says "no rotations", not "rotations held"); a grid with no DOF
    # left counts only when all its translations are held (clamped).
    has = present if not condensed.size else np.concatenate([present, condensed])
    nodes_with = set(has[:, 0].tolist())
    with_rot = set(has[has[:, 1] > 3, 0].tolist())
    held_by_node: dict[int, set[int]] = {}
    for g, c in held.tolist():
        held_by_node.setdefault(g, set()).add(c)
    cond_set = {tuple(x) for x in condensed.tolist()}
    constrained = []
    for g, comps in held_by_node.items():
        if g in nodes_with:
            keep = [c for c in comps if c <= 3 or g in with_rot]
        elif {1, 2, 3} <= comps:
            keep = sorted(comps)
        else:
            keep = []
        constrained.extend((g, c) for c in keep if (g, c) not in cond_set)
    meta = dict(metadata or {})
    if constrained:
        meta["constrained_dofs"] = _dof_array(constrained)
    if condensed.size:
        meta["condensed_dofs"] = condensed
    if bulk.suport_dofs.size:
        meta["nastran_suport_dofs"] = bulk.suport_dofs
    if bulk.notes:
        meta["notes"] = list(bulk.notes)
    known = np.isin(present[:, 0], bulk.node_ids)
    if not known.all():
        missing = np.unique(present[~known, 0])
        raise ModelError(
            f"{source}: the matrices have DOF on grid(s) {missing[:8].tolist()} that "
            f"{bulk.source} does not define"
        )
    # The matrices over the labels just found (build_model need not find them again).
    return build_model(
        M=LabelledMatrix(present, triplets_to_matrix(M, labels, source), M.name),
        K=LabelledMatrix(present, triplets_to_matrix(K, labels, source), K.name),
        node_ids=bulk.node_ids, coords=bulk.coords, frames=bulk.frames,
        groups=bulk.groups, element_kinds=bulk.element_kinds, metadata=meta, units=units,
        source=source,
    )


# ---------------------------------------------------------------------------- sniffing
_F06_RE = re.compile(r"N A S T R A N|N a s t r a n|E X E C U T I V E|R E A L\s+E I G E N|"
                     r"M O D E L\s+S U M M A R Y|E I G E N V A L U E\s+A N A L Y S I S")
_DMIG_RE = re.compile(r"^DMIG[ *,]", re.M | re.I)
_BDF_RE = re.compile(
    r"^\s*(?:BEGIN\s+BULK|SOL\s+\w|CEND\b|(?:GRID|GRDSET|CORD[12][RCS]|CBAR|CBEAM|CROD|"
    r"CQUAD4|CQUAD8|CTRIA3|CTRIA6|CHEXA|CTETRA|CPENTA|CONM2|CELAS[12]|RBE[23]|MAT1|PSHELL|"
    r"PBAR|PBARL|PBEAM|PROD|PSOLID|SPC1?|EIGRL|SET1|PARAM|SPOINT)[ *,])",
    re.M | re.I,
)


def sniff(path: str | Path) -> str | None:
    """``nastran-f06``, ``nastran-dmig`` or ``nastran-bdf`` from the first few KB of
    ``path``, or None.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    str or None
        The format name, or None (also for a binary file).
    """
    try:
        with open(path, "rb") as fh:
            head = fh.read(SNIFF_BYTES)
    except OSError:
        return None
    if b"\0" in head:
        return None
    text = head.decode("latin-1")
    if _F06_RE.search(text):
        return "nastran-f06"
    if _DMIG_RE.search(text):
        return "nastran-dmig"
    if _BDF_RE.search(text):
        return "nastran-bdf"
    return None


__all__ = ["BASIC", "CoordSystem", "NastranBulk", "SNIFF_BYTES", "label_keys", "model_from_bulk",
           "pick_matrices", "read_bdf_grids", "sniff", "unique_labels"]
