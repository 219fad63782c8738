"""Nastran files: DMIG punch matrices, bulk data (grids, coordinate systems, constraints,
elements) and the f06 eigenvalue table. Pure Python and numpy (no pyNastran).

Reading
-------
* :func:`read_dmig` — every DMIG matrix of a punch (or bulk) file, small field (8 columns),
  large field (``DMIG*`` with ``*`` continuations) or free field (commas). Form 6 (symmetric)
  stores one triangle by column and is mirrored; form 1 is square; form 9 (rectangular, e.g.
  ``VAX``) is a matrix by column number, whose single column is a DOF list
  (:meth:`DMIGMatrix.dof_list`). Reals may use ``E`` or ``D`` exponents or Nastran's compact
  forms (``1.5-3`` = 1.5e-3, ``-.5+2`` = −50).
* :func:`read_bdf_grids` — GRID cards (and GRDSET defaults), CORD1R/C/S and CORD2R/C/S chains
  resolved to the basic frame, SPC/SPC1/SPCADD (the set chosen in case control, when it says),
  PS permanent constraints, SPOINT, SUPORT, SET1, and an element census (kinds and the grids of
  each property id), INCLUDE files.
* :func:`read_nastran` — an `FEModel` from a punch (stiffness and mass DMIG, e.g. KAAX/MAAX from
  ``PARAM,EXTOUT,MATRIXPCH``) and the deck's grids: DMIG DOF are in each grid's CD system and
  are rotated to basic; DOF held by PS/SPC are dropped; massless DOF are condensed
  (:func:`~flexrocket.fem.io.common.build_model`).
* :func:`read_f06_eigenvalues` — the ``R E A L   E I G E N V A L U E S`` table(s).

Writing
-------
:func:`write` puts a model into a large-field DMIG punch (KAAX, MAAX and the DOF list VAX)
and a bulk-data file with GRID cards (basic frame; PS holds the components a grid lacks), SET1
cards for the groups and ``$FLEXROCKET`` comments for what Nastran has no card for, so that
the model reads back equal (to the 11 significant digits a 16-column field holds).

The bulk-data side (numbers, cards, the deck, coordinate systems, grids, `model_from_bulk`,
`write_bdf` and `sniff`) lives in :mod:`flexrocket.fem.io.nastran_bulk` and
:mod:`flexrocket.fem.io.nastran_cards`, which the OP4 reader
shares.

Every malformed card raises `ModelError` naming the file, line, card and field; a file cut
short (no ENDDATA after BEGIN BULK, a last line without its newline, fewer DMIG columns than
the header's NCOL) is an error, never a smaller model.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from ...atomic import atomic_path
from ...errors import ModelError
from ..model import FEModel
from . import op4, records
from .columns import TextLines
from .common import MatrixTriplets, all_distinct, unique_ints
from .nastran_bulk import (
    label_keys,
    model_from_bulk,
    pick_matrices,
    read_bdf_grids,
    sniff,
    unique_labels,
)
from .nastran_cards import Card, Deck, cards_of, fast_real, read_deck_text, real16_array, write_bdf
from .numbers import field_lines, parse_real_lines, read_reals, unsigned_fields

FORMATS = ("nastran-dmig", "nastran-bdf", "nastran-f06")


# -------------------------------------------------------------------------------- DMIG
@dataclass(frozen=True)
class DMIGMatrix:
    """One DMIG matrix as entries over (grid, component) labels.

    ``rows``/``cols`` are (n, 2) int arrays (component 0 = scalar point); for form 9 the
    column label is (column number, 0). ``values`` float or complex. ``form`` is IFO
    (1 square, 2/9 rectangular, 6 symmetric), ``tin``/``tout`` the precision codes
    (1 real single, 2 real double, 3/4 complex), ``ncol`` the header's NCOL (0 if blank)."""

    name: str
    form: int
    tin: int
    tout: int
    polar: int
    ncol: int
    rows: np.ndarray
    cols: np.ndarray
    values: np.ndarray
    source: str = "<memory>"
    n_column_cards: int = 0

    @property
    def is_complex(self) -> bool:
        return self.tin in (3, 4)

    @cached_property
    def labels(self) -> np.ndarray:
        """Sorted unique (grid, component) labels of rows and columns (square forms)."""
        return unique_labels(self.rows, self.cols)

    @cached_property
    def column_labels(self) -> np.ndarray:
        return unique_labels(self.cols)

    def dof_list(self) -> np.ndarray:
        """Row labels in file order of a one-column matrix (``VAX``: the a-set DOF).

        Returns
        -------
        ndarray
            (n, 2) int64 (grid, component) of the entries, in file order.

        Raises
        ------
        ModelError
            When the matrix has more than one column.
        """
        cols = self.column_labels
        if cols.shape[0] > 1:
            raise ModelError(f"{self.source}: {self.name} has {cols.shape[0]} columns, not one")
        return self.rows.copy()

    def triplets(self) -> MatrixTriplets:
        """The entries as `MatrixTriplets` (symmetric for form 6: one triangle is mirrored).

        Returns
        -------
        common.MatrixTriplets
            The entries (file units, the grids' CD systems), real.

        Raises
        ------
        ModelError
            For a complex matrix.
        """
        if self.is_complex:
            raise ModelError(f"{self.source}: {self.name} is complex; a model needs real M, K")
        return MatrixTriplets(
            rows=self.rows, cols=self.cols, values=np.asarray(self.values, dtype=float),
            symmetric=self.form == 6, name=self.name,
        )

    def to_rectangular(self) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]:
        """(matrix, row labels, column labels), both sorted (any form; form 6 not mirrored).

        Returns
        -------
        matrix : scipy.sparse.csr_matrix
            (n_rows × n_cols), float or complex, duplicates summed.
        row_labels : ndarray
            (n_rows, 2) sorted (grid, component) labels of the rows.
        column_labels : ndarray
            (n_cols, 2) sorted labels of the columns.
        """
        rl, cl = unique_labels(self.rows), unique_labels(self.cols)
        r = np.searchsorted(label_keys(rl), label_keys(self.rows))
        c = np.searchsorted(label_keys(cl), label_keys(self.cols))
        dtype = complex if self.is_complex else float
        a = sp.coo_matrix((self.values.astype(dtype), (r, c)), shape=(rl.shape[0], cl.shape[0]))
        return a.tocsr(), rl, cl

    def to_sparse(self, labels: np.ndarray | None = None) -> tuple[sp.csr_matrix, np.ndarray]:
        """(matrix, labels) of a square matrix over ``labels`` (default: all of its labels,
        sorted); form 6 is filled to both triangles.

        Parameters
        ----------
        labels : ndarray, optional
            (n, 2) (grid, component) labels of the rows and columns, in the order wanted; must
            cover every entry. None: `labels`.

        Returns
        -------
        matrix : scipy.sparse.csr_matrix
            (n × n), float or complex; form 6 mirrored unless both triangles are stored.
        labels : ndarray
            The labels used.

        Raises
        ------
        ModelError
            For a rectangular form (2, 9), or an entry outside ``labels``.
        """
        if self.form in (2, 9):
            raise ModelError(f"{self.name} is rectangular (form {self.form}): use "
                             "to_rectangular() or dof_list()")
        labels = self.labels if labels is None else np.asarray(labels, dtype=np.int64)
        keys = labels[:, 0] * 8 + labels[:, 1]
        order = np.argsort(keys)
        skeys = keys[order]

        def index(lab: np.ndarray) -> np.ndarray:
            k = lab[:, 0] * 8 + lab[:, 1]
            pos = np.clip(np.searchsorted(skeys, k), 0, max(skeys.size - 1, 0))
            if k.size and not np.array_equal(skeys[pos], k):
                bad = lab[skeys[pos] != k][0]
                raise ModelError(f"{self.name}: entry on DOF {tuple(bad)} outside the labels")
            return order[pos]

        r, c = index(self.rows), index(self.cols)
        n = labels.shape[0]
        dtype = complex if self.is_complex else float
        a = sp.coo_matrix((self.values.astype(dtype), (r, c)), shape=(n, n)).tocsr()
        if self.form == 6:
            lo, up = sp.tril(a, -1), sp.triu(a, 1)
            if not (lo.nnz and up.nnz):
                a = (a + lo.T + up.T).tocsr()
        return a, labels

    @classmethod
    def from_matrix(
        cls, name: str, matrix, dofs: np.ndarray, *, form: int | None = None,
    ) -> DMIGMatrix:
        """A square DMIG matrix from ``matrix`` over ``dofs`` ((n, 2) grid, component).
        Form 6 (the default for a symmetric matrix) keeps the upper triangle and every
        diagonal term, so that each column has a card.

        Parameters
        ----------
        name : str
            The DMIG name (at most 8 characters to be written).
        matrix : array_like or scipy.sparse matrix
            (n × n) matrix, real or complex.
        dofs : ndarray
            (n, 2) (grid, component) of each row and column.
        form : int, optional
            6 (symmetric: the lower triangle is dropped) or 1 (square: all entries); None: 6
            when ``matrix`` is symmetric to 1e-12 of its largest entry, else 1.

        Returns
        -------
        DMIGMatrix
            The matrix, TIN 2 (real double) or 4 (complex double), NCOL = n.

        Raises
        ------
        ModelError
            When the shape and the DOF count differ.
        """
        a = sp.csr_matrix(matrix)
        dofs = np.asarray(dofs, dtype=np.int64).reshape(-1, 2)
        if a.shape != (dofs.shape[0], dofs.shape[0]):
            raise ModelError(f"{name}: matrix is {a.shape}, the DOF list has {dofs.shape[0]}")
        if form is None:
            scale = abs(a).max() if a.nnz else 0.0
            form = 6 if (a.nnz == 0 or abs(a - a.T).max() <= 1e-12 * scale) else 1
        cplx = np.iscomplexobj(a.data)
        if form == 6:
            a = sp.triu(a, 1).tocsr()
            diag = sp.csr_matrix(matrix).diagonal()
            c = a.tocoo()
            idx = np.arange(dofs.shape[0])
            rr = np.concatenate([c.row, idx])
            cc = np.concatenate([c.col, idx])
            vv = np.concatenate([c.data, diag])
        else:
            c = a.tocoo()
            rr, cc, vv = c.row, c.col, c.data
        return cls(
            name=name, form=form, tin=4 if cplx else 2, tout=0, polar=0, ncol=dofs.shape[0],
            rows=dofs[rr], cols=dofs[cc], values=np.asarray(vv),
        )


def _dmig_header(card: Card, name: str, heads: dict) -> None:
    """Record the header card of DMIG ``name`` in ``heads`` (its form, types and NCOL)."""
    if name in heads:
        raise ModelError(
            f"{card.file} line {card.line}: DMIG {name}: second header card (the "
            f"first is on line {heads[name]['line']})"
        )
    ifo = card.integer(3, "IFO")
    if ifo not in (1, 2, 6, 9):
        raise card.error(3, "IFO", "form 1, 2, 6 or 9")
    tin = card.integer(4, "TIN")
    if tin not in (1, 2, 3, 4):
        raise card.error(4, "TIN", "type 1-4")
    heads[name] = dict(
        line=card.line, form=ifo, tin=tin, tout=card.integer(5, "TOUT", 0),
        polar=card.integer(6, "POLAR", 0), ncol=card.integer(8, "NCOL", 0),
        g=[], c=[], gj=[], cj=[], a=[], b=[], lines=[], columns=0,
    )


def _dmig_from_cards(cards: Iterator[Card], names: set[str] | None, source: str
                     ) -> dict[str, DMIGMatrix]:
    heads: dict[str, dict] = {}
    for card in cards:
        if card.name != "DMIG":
            continue
        name = card.raw(1).upper()
        if not name:
            raise card.error(1, "NAME", "a matrix name")
        if names is not None and name not in names:
            continue
        if card.raw(2) == "0":  # header card
            _dmig_header(card, name, heads)
            continue
        h = heads.get(name)
        if h is None:
            raise ModelError(
                f"{card.file} line {card.line}: DMIG {name} column card before its header card"
            )
        gj = card.integer(2, "GJ")
        cj = card.integer(3, "CJ", 0)
        if not 0 <= cj <= 6:
            raise card.error(3, "CJ", "a component 0-6")
        cplx = h["tin"] in (3, 4)
        h["columns"] += 1
        fields = card.fields
        g_l, c_l, a_l, b_l, ln_l = h["g"], h["c"], h["a"], h["b"], h["lines"]
        n_entries = 0
        nf = len(fields)
        for i in range(5, nf, 4):
            gs = fields[i]
            if not gs or gs.isspace():
                if any(card.raw(i + k) for k in (1, 2, 3)):
                    raise card.error(i, "GI", "a grid id")
                continue
            try:  # fast path; the slow one below says what is wrong
                gi = int(gs)
                cs = fields[i + 1]
                ci = int(cs) if cs and not cs.isspace() else 0
                a = fast_real(fields[i + 2])
                bs = fields[i + 3] if i + 3 < nf else ""
                if cplx:
                    b = fast_real(bs) if bs and not bs.isspace() else 0.0
                elif bs and not bs.isspace():
                    raise ValueError
                else:
                    b = 0.0
                if not 0 <= ci <= 6:
                    raise ValueError
            except (ValueError, IndexError):
                gi = card.integer(i, "GI")
                ci = card.integer(i + 1, "CI", 0)
                if not 0 <= ci <= 6:
                    raise card.error(i + 1, "CI", "a component 0-6") from None
                a = card.real(i + 2, "A")
                if not cplx and card.raw(i + 3):
                    raise card.error(i + 3, "B", "a blank (the matrix is real)") from None
                b = card.real(i + 3, "B", 0.0) if cplx else 0.0
            g_l.append(gi)
            c_l.append(ci)
            a_l.append(a)
            b_l.append(b)
            ln_l.append(card.where[i][0])
            n_entries += 1
        h["gj"].extend([gj] * n_entries)
        h["cj"].extend([cj] * n_entries)

    return _dmig_matrices(heads, source)


def _dmig_matrices(heads: dict, source: str) -> dict[str, DMIGMatrix]:
    """The `DMIGMatrix` of each header with its entries (lists or arrays), checked."""
    out: dict[str, DMIGMatrix] = {}
    for name, h in heads.items():
        if "rows" in h:  # (the fast path: the label pairs as arrays already)
            rows, cols = h["rows"], h["cols"]
        else:
            rows = np.column_stack([np.asarray(h["g"], dtype=np.int64),
                                    np.asarray(h["c"], dtype=np.int64)]).reshape(-1, 2)
            cols = np.column_stack([np.asarray(h["gj"], dtype=np.int64),
                                    np.asarray(h["cj"], dtype=np.int64)]).reshape(-1, 2)
        a = np.asarray(h["a"], dtype=float)
        if h["tin"] in (3, 4):
            b = np.asarray(h["b"], dtype=float)
            values = a * np.exp(1j * np.radians(b)) if h["polar"] else a + 1j * b
        else:
            values = a
        _check_duplicates(name, rows, cols, h["lines"], source)
        m = DMIGMatrix(
            name=name, form=h["form"], tin=h["tin"], tout=h["tout"], polar=h["polar"],
            ncol=h["ncol"], rows=rows, cols=cols, values=values, source=source,
            n_column_cards=h["columns"],
        )
        if "column_labels" in h:  # known from the column cards (the fast path)
            m.__dict__["column_labels"] = h["column_labels"]
        _check_columns(m)
        out[name] = m
    return out


def _check_duplicates(name, rows, cols, lines, source) -> None:
    if rows.shape[0] < 2:
        return
    # Entries column by column with rows ascending (as Nastran and our writer punch them)
    # cannot repeat: one pass over the label keys' steps, no hash.
    col_step = np.diff(cols[:, 0] * 8 + cols[:, 1])
    row_step = np.diff(rows[:, 0] * 8 + rows[:, 1])
    if np.all((col_step > 0) | ((col_step == 0) & (row_step > 0))):
        return
    # One integer key per (row, column) label pair: unique by hash, no sort, when all fit.
    lo = min(int(rows[:, 0].min()), int(cols[:, 0].min()))
    span = max(int(rows[:, 0].max()), int(cols[:, 0].max())) - lo + 1
    if span * 7 < 2**31:
        key = ((rows[:, 0] - lo) * 7 + rows[:, 1]) * (span * 7) + (cols[:, 0] - lo) * 7 \
            + cols[:, 1]
        if all_distinct(key):
            return
    order = np.lexsort((cols[:, 1], cols[:, 0], rows[:, 1], rows[:, 0]))
    r, c = rows[order], cols[order]
    same = np.all(r[1:] == r[:-1], axis=1) & np.all(c[1:] == c[:-1], axis=1)
    if same.any():
        k = int(np.nonzero(same)[0][0])
        i, j = order[k], order[k + 1]
        raise ModelError(
            f"{source}: DMIG {name}: entry (row {tuple(rows[i].tolist())}, column "
            f"{tuple(cols[i].tolist())}) "
            f"is given twice (lines {lines[min(i, j)]} and {lines[max(i, j)]})"
        )


def _check_columns(m: DMIGMatrix) -> None:
    """NCOL of the header against the columns read: more is malformed, fewer (square forms:
    fewer labels than NCOL; form 9: fewer columns) says the file was cut short."""
    if m.ncol <= 0:
        return
    n_cols = m.column_labels.shape[0]
    if m.form == 2:  # rectangular over grid labels: NCOL is not used
        return
    if m.form == 9:
        if m.cols.size and int(m.cols[:, 0].max()) > m.ncol:
            raise ModelError(
                f"{m.source}: DMIG {m.name}: column {int(m.cols[:, 0].max())} beyond the "
                f"header's NCOL = {m.ncol}"
            )
        if n_cols < m.ncol:
            raise ModelError(
                f"{m.source}: DMIG {m.name}: the header says {m.ncol} columns, {n_cols} read "
                "(truncated file?)"
            )
        return
    n_lab = m.labels.shape[0]
    if n_cols > m.ncol or n_lab > m.ncol:
        raise ModelError(
            f"{m.source}: DMIG {m.name}: {max(n_cols, n_lab)} DOF where the header says "
            f"NCOL = {m.ncol}"
        )


def read_dmig(path: str | Path, names: Sequence[str] | None = None) -> dict[str, DMIGMatrix]:
    """All DMIG matrices of ``path`` (punch or bulk data), or only those in ``names``.

    A clean large-field punch (`_dmig_fast`) is parsed as arrays; anything else, card by
    card (which names the line and field of any fault).

    Parameters
    ----------
    path : str or Path
        The punch or bulk-data file (with INCLUDEs on the card-by-card path).
    names : sequence of str, optional
        Matrix names wanted (any case); None: all.

    Returns
    -------
    dict of str to DMIGMatrix
        Upper-case name → matrix.

    Raises
    ------
    ModelError
        For a malformed card, an entry given twice, columns that disagree with NCOL, or a
        wanted name that is missing.
    """
    path = Path(path)
    wanted = None if names is None else {n.upper() for n in names}
    mats = _dmig_fast(path, wanted)
    if mats is None:
        mats = _dmig_from_cards(Deck(path).cards(), wanted, path.name)
    if wanted is not None:
        missing = sorted(wanted - set(mats))
        if missing:
            raise ModelError(f"{path.name}: no DMIG matrix {', '.join(missing)} in the file")
    return mats


# GI, CI and A of a large-field entry line: (first column, width, kind).
_ENTRY_LAYOUT = ((8, 16, records.UNSIGNED), (24, 16, records.UNSIGNED_OR_BLANK),
                 (40, 16, records.REAL))


def _entry_fields(raw: bytes, punch: TextLines, ent: np.ndarray):
    """((GI, CI) pairs as an (n, 2) int64 array, A) of the large-field entry lines ``ent``:
    by the compiled field scan for a large punch, else by one gather of their 48 columns;
    None for a field that is not a number."""
    scanned = records.scan_fields(raw, punch.start[ent], punch.length[ent], _ENTRY_LAYOUT,
                                  fortran_d=True)
    if scanned is not None:
        ints, text = scanned
        av = parse_real_lines(text, ent.size)
        return None if av is None else (ints, av)
    gi_ci_a = punch.field(ent, 8, 48).view("S16").reshape(ent.size, 3)  # one gather
    gi = unsigned_fields(gi_ci_a[:, 0])
    if gi is None:
        return None
    try:
        return (np.column_stack([gi, _component_field(gi_ci_a[:, 1])]),
                _fortran_reals(gi_ci_a[:, 2]))
    except ValueError:
        return None


def _fortran_reals(fields: np.ndarray) -> np.ndarray:
    """Floats of fixed-width byte fields (a 1-D ``S<w>`` array) with ``E``, ``D`` or ``d`` exponents
    (`numbers.read_reals`; ValueError for anything else, e.g. Nastran's ``1.5+3``, or a
    blank field)."""
    vals = read_reals(field_lines(fields), fields.shape[0], fortran_d=True, one_a_line=True)
    if vals is None:
        raise ValueError("not plainly numbers")
    return vals


def _component_field(fields: np.ndarray) -> np.ndarray:
    """Component numbers of 16-byte fields (a 1-D ``S16`` array): blank is 0. The common
    field, one digit in the last column after 15 spaces, is checked eight bytes at a time;
    anything else goes through NumPy's conversion (ValueError for what is not an integer)."""
    f = np.ascontiguousarray(fields).view(np.uint8).reshape(-1, 16)
    w = f.view(np.uint64).reshape(-1, 2)  # a field's two 8-byte words, first column first
    spaces = 0x2020202020202020
    if np.all(w[:, 0] == spaces) and np.all(
            (w[:, 1] & 0x00FFFFFFFFFFFFFF) == (spaces & 0x00FFFFFFFFFFFFFF)):
        last = f[:, 15]
        digit = last - np.uint8(48)
        if np.all((digit < 10) | (last == 32)):
            return np.where(last == 32, 0, digit).astype(np.int64)
    f = f.copy()
    f[np.all(f == 32, axis=1), 0] = ord("0")
    return f.view("S16").ravel().astype(np.int64)


def _card_labels(gj: np.ndarray, cj: np.ndarray, pos: np.ndarray) -> np.ndarray:
    """The sorted unique column labels (GJ, CJ) of the entries whose column cards are
    ``pos`` (rows of ``gj``/``cj``, nondecreasing in file order): from the cards, a few
    thousand, not from the entries (`DMIGMatrix.column_labels` by another way)."""
    if not pos.size:
        return np.zeros((0, 2), dtype=np.int64)
    cards = pos[np.concatenate([[True], pos[1:] != pos[:-1]])]
    keys = unique_ints(gj[cards].astype(np.int64) * 8 + cj[cards])
    return np.column_stack([keys // 8, keys % 8])


def _selection(codes: np.ndarray, code: int) -> slice | np.ndarray:
    """The entries whose code is ``code``: a slice when they are one run (a punch writes each
    matrix as one block, so its columns need no gather), else their indices."""
    idx = np.flatnonzero(codes == code)
    if idx.size and idx[-1] - idx[0] + 1 == idx.size:
        return slice(int(idx[0]), int(idx[-1]) + 1)
    return idx


_LINE_WIDTH = 80  # a bulk-data line: 72 data columns and an optional continuation field


def _dmig_fast(path: Path, names: set[str] | None) -> dict[str, DMIGMatrix] | None:
    """The DMIG matrices of a clean punch file, parsed as arrays: every line blank, a ``$``
    comment, a ``DMIG`` card start or a ``*`` continuation; the column cards large-field
    (``DMIG*``, as Nastran punches and flexrocket writes them: name, GJ, CJ on the first line,
    one entry GI, CI, A, B per continuation line); reals with ``E``/``D`` exponents; no tabs,
    commas, INCLUDEs or inline comments. Header cards are parsed card by card. None for
    anything else — and for any fault, which the careful reader then names."""
    # Read whole (over 120 lines): the fast path's proof steps, each guarding the next.
    try:
        raw = path.read_bytes()
    except OSError:
        return None
    if not raw.endswith(b"\n") or b"\r" in raw or b"\x00" in raw:
        return None
    punch = TextLines.of(raw)
    length, line_start = punch.length, punch.start
    if length.max() > _LINE_WIDTH:
        return None
    n_lines = length.size
    lineno = np.arange(1, n_lines + 1)
    # Each line's first eight columns as one word (the first byte lowest): one gather.
    head = punch.field(slice(None), 0, 8).view(np.uint64)
    c0 = head & np.uint64(0xFF)
    comment = c0 == ord("$")
    blank = length == 0
    cont = c0 == ord("*")
    start = (head & np.uint64(0xFFFFFFFF)) == int.from_bytes(b"DMIG", "little")
    large = start & (((head >> np.uint64(32)) & np.uint64(0xFF)) == ord("*"))
    if not np.all(comment | blank | cont | start):
        return None
    # An inline comment, a free-field comma or a tab outside the comment lines: the careful
    # reader (each occurrence is looked at; a clean punch has them in comments only).
    for ch in (b"$", b",", b"\t"):
        pos = raw.find(ch)
        while pos >= 0:
            if raw[raw.rfind(b"\n", 0, pos) + 1] != ord("$"):
                return None
            pos = raw.find(ch, raw.find(b"\n", pos) + 1)
    data = ~(comment | blank)
    rows_i = np.flatnonzero(data)
    card = np.cumsum(start[rows_i]) - 1  # the card each data line belongs to
    if card[0] < 0:
        return None  # a continuation before any card
    starts = rows_i[start[rows_i]]

    def field(lines_idx, k):  # field k (1..4) of large-field lines: columns 8+16(k−1)…
        return punch.field(lines_idx, 8 + 16 * (k - 1), 16)

    def field8(lines_idx, k):  # field k (1..8) of small-field lines
        return punch.field(lines_idx, 8 * k, 8)

    # Names and GJ of every card: a header card has GJ = 0. A matrix's cards come in runs,
    # so names are cleaned once per run and carried as codes into `table`.
    name = np.where(large[starts], field(starts, 1), field8(starts, 1))
    gj_text = np.where(large[starts], field(starts, 2), field8(starts, 2))
    run = np.flatnonzero(np.concatenate([[True], name[1:] != name[:-1]]))
    table, run_code = np.unique(np.char.upper(np.char.strip(name[run].astype("U16"))),
                                return_inverse=True)
    code = np.repeat(run_code.ravel(), np.diff(np.append(run, name.size)))
    is_head = np.char.strip(gj_text) == b"0"
    heads: dict = {}
    head_code: dict[str, int] = {}
    fname = path.name
    for k in np.flatnonzero(is_head):
        nm = str(table[code[k]])
        if names is not None and nm not in names:
            continue
        text = [(raw[line_start[i]:line_start[i] + length[i]].decode("latin-1"), int(i) + 1,
                 fname) for i in rows_i[card == k]]
        (hc,) = list(cards_of(iter(text)))
        try:
            _dmig_header(hc, nm, heads)
        except ModelError:
            return None
        head_code.setdefault(nm, int(code[k]))
    col = np.flatnonzero(~is_head)
    if names is not None:
        col = col[np.isin(code[col], [c for c, nm in enumerate(table) if nm in names])]
    col_code = code[col]
    if not np.all(large[starts[col]]) or \
            not {str(table[c]) for c in np.unique(col_code)} <= set(heads):
        return None
    for c in head_code.values():
        mine = col[col_code == c]
        if mine.size and starts[mine].min() < starts[np.flatnonzero(is_head & (code == c))].min():
            return None  # a column card before its header
    if col.size == 0:
        return _dmig_matrices(heads, fname) if heads else None
    gj = unsigned_fields(field(starts[col], 2))
    if gj is None:
        return None
    try:
        cj = _component_field(field(starts[col], 3))
    except ValueError:
        return None
    if np.any((cj < 0) | (cj > 6)):
        return None
    # Entry lines: the continuation lines of the column cards, one entry each.
    in_col = np.zeros(starts.size, dtype=bool)
    in_col[col] = True
    # (a bare "*" line, 8 columns at most, is an empty entry slot)
    entry = cont[rows_i] & in_col[card] & (length[rows_i] > 8)
    ent, ent_card = rows_i[entry], card[entry]
    # GI, CI and A of every entry line; B (field 4) only from the lines long enough to
    # hold one.
    entries = _entry_fields(raw, punch, ent)
    if entries is None:
        return None
    gi_ci, av = entries  # (GI, CI) pairs: the entries' row labels
    if np.any((gi_ci[:, 1] < 0) | (gi_ci[:, 1] > 6)) or not np.all(np.isfinite(av)):
        return None
    has_b = np.flatnonzero(length[ent] > 56)
    b_fields = field(ent[has_b], 4) if has_b.size else np.zeros(0, dtype="S16")
    b_given = np.zeros(ent.size, dtype=bool)
    b_given[has_b] = np.char.strip(b_fields) != b""
    card_pos = np.empty(starts.size, dtype=np.int64)  # card → its row in `col`
    card_pos[col] = np.arange(col.size)
    pos = card_pos[ent_card]  # (every entry line is in a column card)
    ent_code = col_code[pos]
    card_label = np.column_stack([gj, cj])  # (GJ, CJ) of every column card
    for nm, h in heads.items():
        sel = _selection(ent_code, head_code[nm])
        cplx = h["tin"] in (3, 4)
        if not cplx and b_given[sel].any():
            return None
        bv = np.zeros(av[sel].size)
        if cplx:
            mine = np.flatnonzero(b_given[sel])
            try:
                where = np.searchsorted(has_b, np.arange(ent.size)[sel][mine])
                bv[mine] = _fortran_reals(b_fields[where])
            except ValueError:
                return None
        h.update(rows=gi_ci[sel], cols=card_label[pos[sel]], a=av[sel], b=bv,
                 lines=lineno[ent[sel]],
                 columns=int(np.count_nonzero(col_code == head_code[nm])),
                 column_labels=_card_labels(gj, cj, pos[sel]))
    try:
        return _dmig_matrices(heads, fname)
    except ModelError:
        return None


# ------------------------------------------------------------------------ writing DMIG
def write_dmig(path: str | Path, matrices: Mapping[str, DMIGMatrix] | Sequence[DMIGMatrix],
               *, header: Sequence[str] = ()) -> Path:
    """Write DMIG matrices to ``path`` as a large-field punch (atomically).

    Parameters
    ----------
    path : str or Path
        The output file.
    matrices : Mapping[str, DMIGMatrix] or sequence of DMIGMatrix
        The matrices, written in order.
    header : sequence of str
        Comment lines written first (as ``$ text``).

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    ModelError
        For a name longer than 8 characters.
    """
    mats = list(matrices.values()) if isinstance(matrices, Mapping) else list(matrices)
    out: list[str] = [f"$ {h}" for h in header]
    for m in mats:
        if len(m.name) > 8:
            raise ModelError(f"DMIG name {m.name!r} is longer than 8 characters")
        out.append(
            f"{'DMIG':<8}{m.name:<8}{0:>8}{m.form:>8}{m.tin:>8}{m.tout:>8}"
            f"{'' if not m.polar else m.polar:>8}{'':8}{m.ncol:>8}".rstrip()
        )
        out.extend(_column_cards(m))
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(out) + "\n", encoding="ascii")
    return path


def _column_cards(m: DMIGMatrix) -> list[str]:
    """The large-field column cards of ``m`` — per column ``DMIG* NAME GJ CJ``, then one
    ``* GI CI A [B]`` line per entry — formatted by whole arrays."""
    cplx = m.is_complex
    order = np.lexsort((m.rows[:, 1], m.rows[:, 0], m.cols[:, 1], m.cols[:, 0]))
    rows, cols, vals = m.rows[order], m.cols[order], np.asarray(m.values)[order]
    n = rows.shape[0]
    if n == 0:
        return []
    brk = np.nonzero(np.any(cols[1:] != cols[:-1], axis=1))[0] + 1
    starts = np.concatenate([[0], brk])
    head = (("DMIG*   %16s%16d%16d\n" * starts.size) % tuple(
        v for k in starts.tolist() for v in (m.name, cols[k, 0], cols[k, 1]))).split("\n")[:-1]
    parts = [rows[:, 0].tolist(), rows[:, 1].tolist(), real16_array(vals.real if cplx
                                                                      else vals)]
    if cplx:
        parts.append(real16_array(vals.imag))
    flat = np.empty(len(parts) * n, dtype=object)  # interleaved GI, CI, A[, B] per entry
    for k, col in enumerate(parts):
        flat[k::len(parts)] = col
    item = "*       %16d%16d%16s" + ("%16s" if cplx else "") + "\n"
    ent = ((item * n) % tuple(flat.tolist())).split("\n")[:-1]
    # Interleave: the header of column j goes before its first entry.
    lines = np.empty(n + starts.size, dtype=object)
    head_at = starts + np.arange(starts.size)
    mask = np.ones(lines.size, dtype=bool)
    mask[head_at] = False
    lines[head_at] = head
    lines[mask] = ent
    return lines.tolist()


def write(model: FEModel, path: str | Path) -> list[Path]:
    """Write ``model`` as a DMIG punch (KAAX, MAAX, VAX; large field) and a bulk-data file
    with its grids. ``path`` names the punch (``.pch``; the bulk data gets ``.bdf`` beside
    it) or the bulk data (``.bdf``/``.dat``/``.nas``; the punch gets ``.pch``).
    Returns [punch, bdf].

    Parameters
    ----------
    model : fem.model.FEModel
        The model (SI, basic frame).
    path : str or Path
        The punch or bulk-data file name (see above).

    Returns
    -------
    list of Path
        The punch and the bulk-data file.
    """
    path = Path(path)
    if path.suffix.lower() in (".bdf", ".dat", ".nas"):
        bdf, punch = path, path.with_suffix(".pch")
    else:
        punch, bdf = path, path.with_suffix(".bdf")
    order = np.lexsort((model.dofs[:, 1], model.dofs[:, 0]))
    dofs = model.dofs[order]
    K = model.K[order][:, order]
    M = model.M[order][:, order]
    vax = DMIGMatrix(
        name="VAX", form=9, tin=2, tout=0, polar=0, ncol=1, rows=dofs,
        cols=np.tile([[1, 0]], (dofs.shape[0], 1)), values=np.ones(dofs.shape[0]),
    )
    write_dmig(punch, [DMIGMatrix.from_matrix("KAAX", K, dofs, form=6),
                       DMIGMatrix.from_matrix("MAAX", M, dofs, form=6), vax],
               header=["flexrocket FE model: SI units, basic coordinates",
                       f"grids and groups in {bdf.name}"])
    write_bdf(model, bdf, matrices=f"KAAX (stiffness), MAAX (mass), VAX (DOF) in {punch.name}")
    return [punch, bdf]


# ------------------------------------------------------------------------ the model
def _check_pair(K: DMIGMatrix, M: DMIGMatrix, source: str) -> None:
    for m in (K, M):
        if m.form not in (1, 6):
            raise ModelError(f"{source}: DMIG {m.name} has form {m.form}; K and M must be "
                             "square (form 1) or symmetric (form 6)")
        if m.is_complex:
            raise ModelError(f"{source}: DMIG {m.name} is complex; K and M must be real")
    if K.ncol and M.ncol and K.ncol != M.ncol:
        raise ModelError(f"{source}: {K.name} has NCOL = {K.ncol} but {M.name} has {M.ncol}")
    ncol = K.ncol or M.ncol
    if ncol:
        n_k = K.column_labels.shape[0]
        if n_k < ncol:
            raise ModelError(
                f"{source}: DMIG {K.name}: the header says {ncol} columns but {n_k} were read "
                "(truncated file?)"
            )
        union = unique_labels(np.concatenate([K.labels, M.labels]))
        if union.shape[0] != ncol:
            raise ModelError(
                f"{source}: {K.name} and {M.name} span {union.shape[0]} DOF where the headers "
                f"say {ncol}"
            )
    # A mass matrix whose columns stop early while the tail DOF include translations.
    if M.cols.size and K.cols.size:
        klab, mlab = K.column_labels, M.column_labels
        kk, mk = label_keys(klab), label_keys(mlab)
        tail = klab[kk > mk.max()]
        if tail.shape[0] and np.any(tail[:, 1] <= 3):
            warnings.warn(
                f"{source}: {M.name} ends at column {tuple(mlab[-1])} while {K.name} goes on "
                f"to {tuple(klab[-1])}: {tail.shape[0]} trailing DOF, translations among them, "
                "have no mass (a truncated file?)",
                stacklevel=3,
            )


def read_nastran(
    punch: str | Path, bdf: str | Path | None = None, *, stiffness: str | None = None,
    mass: str | None = None, units: str | None = None,
    metadata: Mapping[str, object] | None = None,
) -> FEModel:
    """An `FEModel` from a DMIG punch and the bulk data with its grids.

    ``stiffness``/``mass``: DMIG names; None picks KAAX/MAAX, else KGG/MGG, KAA/MAA, …, else
    the file's single K<x>/M<x> pair. ``bdf``: the deck (default: the punch itself, if it
    holds GRID cards). ``units``: the deck's unit system (e.g. ``'mm-t-s'``; None = SI).

    Parameters
    ----------
    punch : str or Path
        The DMIG punch.
    bdf : str or Path, optional
        The bulk-data deck with the grids; None: ``punch`` itself.
    stiffness, mass : str, optional
        DMIG names of K and M (one given, the other follows by swapping its leading K/M).
    units : str, optional
        The deck's unit system name; None: SI.
    metadata : Mapping[str, object], optional
        Further metadata for the model.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame.

    Raises
    ------
    ModelError
        For no usable K/M pair, a non-square or complex one, NCOL or DOF-list mismatches, or
        a deck without grids.
    """
    punch = Path(punch)
    mats = read_dmig(punch)
    kname, mname = pick_matrices(list(mats), stiffness, mass, punch.name)
    K, M = mats[kname], mats[mname]
    _check_pair(K, M, punch.name)
    bulk = read_bdf_grids(punch if bdf is None else bdf)
    if bulk.n_grids == 0:
        raise ModelError(
            f"{bulk.source}: no GRID cards; give the deck with the grids as bdf=..."
        )
    vax = [m for m in mats.values() if m.form == 9 and m.column_labels.shape[0] == 1]
    meta = {
        "source": f"{punch.name} + {bulk.source}" if bdf is not None else punch.name,
        "format": "nastran-dmig",
        "nastran_matrices": {"stiffness": kname, "mass": mname},
        **dict(metadata or {}),
    }
    if len(vax) == 1:
        aset = unique_labels(vax[0].dof_list())
        union = unique_labels(np.concatenate([K.labels, M.labels]))
        if aset.shape != union.shape or not np.array_equal(aset, union):
            raise ModelError(
                f"{punch.name}: the DOF list {vax[0].name} ({aset.shape[0]} DOF) differs from "
                f"the DOF of {kname}/{mname} ({union.shape[0]})"
            )
    return model_from_bulk(K.triplets(), M.triplets(), bulk, units=units,
                           source=str(meta["source"]), metadata=meta)


# ------------------------------------------------------------------------------ f06
_EIG_HEADER_RE = re.compile(r"R E A L\s+E I G E N V A L U E S")
_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][-+]?\d+)?"
_EIG_ROW_RE = re.compile(rf"\s*(\d+)\s+(\d+)\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})"
                         rf"\s+({_NUM})\s*$")


def read_f06_eigenvalues(path: str | Path) -> dict[str, np.ndarray]:
    """The rows of the ``R E A L   E I G E N V A L U E S`` table(s) of an f06 file.

    Returns arrays ``mode``, ``order`` (extraction order), ``eigenvalue`` [rad²/s²],
    ``radians`` [rad/s], ``cycles`` [Hz], ``generalized_mass``, ``generalized_stiffness``,
    in file order (tables continued over pages are joined).

    Parameters
    ----------
    path : str or Path
        The f06 file.

    Returns
    -------
    dict of str to ndarray
        The columns named above (int64 for ``mode`` and ``order``, else float); the generalized
        mass and stiffness in the model's units.

    Raises
    ------
    ModelError
        When the file has no such table.
    """
    path = Path(path)
    rows: list[tuple] = []
    in_table = False
    for line in read_deck_text(path).splitlines():
        if _EIG_HEADER_RE.search(line):
            in_table = True
            continue
        if not in_table:
            continue
        m = _EIG_ROW_RE.match(line)
        if m:
            rows.append((int(m.group(1)), int(m.group(2)),
                         *(float(m.group(k).replace("D", "E")) for k in range(3, 8))))
        elif line.strip() and not re.match(r"\s*(MODE|NO\.|ORDER)", line):
            in_table = False
    if not rows:
        raise ModelError(f"{path.name}: no REAL EIGENVALUES table")
    cols = list(zip(*rows, strict=True))
    names = ("mode", "order", "eigenvalue", "radians", "cycles", "generalized_mass",
             "generalized_stiffness")
    return {
        n: np.asarray(c, dtype=np.int64 if k < 2 else float)
        for k, (n, c) in enumerate(zip(names, cols, strict=True))
    }


# ------------------------------------------------------------------- family interface
def read(paths: Sequence[str | Path] | str | Path, *, units: str | None = None) -> FEModel:
    """A model from a set of Nastran files, each one's role told by its content: a punch
    with DMIG matrices (or an OP4 file) and a bulk-data deck with the grids; an f06 adds its
    eigenvalue table to the metadata (``nastran_f06_eigenvalues``).

    Parameters
    ----------
    paths : sequence of str or Path, or str or Path
        The files.
    units : str, optional
        The deck's unit system name; None: SI.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame.

    Raises
    ------
    ModelError
        For a missing or unknown file, two files of one kind, both DMIG and OP4, or no
        matrices or no grids.
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    roles: dict[str, list[Path]] = {k: [] for k in (*FORMATS, "nastran-op4")}
    for p in map(Path, paths):
        if not p.is_file():
            raise ModelError(f"{p}: no such file")
        kind = sniff(p) or op4.sniff(p)
        if kind is None:
            raise ModelError(f"{p}: not a Nastran punch, bulk-data, f06 or OP4 file")
        roles[kind].append(p)
    for k, v in roles.items():
        if len(v) > 1:
            raise ModelError(f"more than one {k} file: {', '.join(map(str, v))}")
    meta = {}
    if roles["nastran-f06"]:
        f06 = roles["nastran-f06"][0]
        table = read_f06_eigenvalues(f06)
        meta["nastran_f06"] = f06.name
        meta["nastran_f06_eigenvalues"] = {k: v.tolist() for k, v in table.items()}
    bdf = roles["nastran-bdf"][0] if roles["nastran-bdf"] else None
    if roles["nastran-op4"]:
        if roles["nastran-dmig"]:
            raise ModelError("both a DMIG punch and an OP4 file: give one source of matrices")
        if bdf is None:
            raise ModelError(f"{roles['nastran-op4'][0]}: an OP4 file holds no grids; give "
                             "the bulk-data deck too")
        return op4.read_op4_model(roles["nastran-op4"][0], stiffness=None, mass=None,
                                  grids=bdf, units=units, metadata=meta)
    if not roles["nastran-dmig"]:
        raise ModelError("no file with matrices (DMIG punch or OP4) among "
                         f"{', '.join(map(str, paths))}")
    return read_nastran(roles["nastran-dmig"][0], bdf, units=units, metadata=meta)


__all__ = ["FORMATS", "DMIGMatrix", "read", "read_dmig", "read_f06_eigenvalues", "read_nastran",
           "sniff", "write", "write_dmig"]  # sniff: `nastran_bulk`'s, the family's entry point
