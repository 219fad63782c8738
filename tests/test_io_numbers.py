"""The bulk-number parsers behind the FE readers' fast paths (`fem.io.numbers`), against
Python's own ``float``/``int`` as the oracle: what they return is what the careful parsers
read, and whatever those refuse they refuse (None), except the one documented hole."""

from __future__ import annotations

import re

import numpy as np
import pytest
import scipy.sparse as sp

from flexrocket.fem.io import ansys, ansys_hb
from flexrocket.fem.io.columns import TextLines
from flexrocket.fem.io.numbers import (
    field_lines,
    read_reals,
    read_unsigned,
    right_justified_unsigned,
)
from flexrocket.fem.model import FEModel
from test_femodel import beam_parts
from test_io_fast_paths import fast_paths_off

hypothesis = pytest.importorskip("hypothesis")
st = hypothesis.strategies

# A token of digits, signs, points and exponent letters, mostly numbers, often not.
TOKEN = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.floats(allow_nan=False, allow_infinity=False, width=32).map(lambda v: f"{v:.7E}"),
    st.integers(-10**12, 10**12).map(str),
    st.text(alphabet="0123456789.+-eE", min_size=1, max_size=8),
)
# Missing exponent digits inside a block read as the mantissa (as SciPy's reader reads
# them): the documented hole, the only token the parser may read where float() refuses.
LOST_EXPONENT = re.compile(r"(.*[0-9.])[eE][+-]?\Z")


def _oracle(tokens: list[str]) -> list[float] | None:
    try:
        vals = [float(t) for t in tokens]
    except ValueError:
        return None
    return vals if all(np.isfinite(vals)) else None


@hypothesis.settings(max_examples=300, deadline=None, derandomize=True)
@hypothesis.given(st.lists(TOKEN, min_size=1, max_size=12),
                  st.sampled_from([" ", "\n", "  ", "\t", " \r\n"]))
def test_read_reals_reads_what_float_reads_or_refuses(tokens, sep):
    text = sep.join(tokens).encode() + b"\n"
    got = read_reals(text, len(tokens))
    want = _oracle(tokens)
    if want is not None:
        # Correctly rounded, bit for bit; or refused (the careful parser then reads it):
        # fast_float takes no leading '+', nor anything but plain forms.
        plain = all(re.fullmatch(r"-?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?", t) for t in tokens)
        assert got.tolist() == want if got is not None else not plain, tokens
        return
    if got is None:
        return
    # Loaded though float() refuses a token: only the lost-exponent hole, never the last
    # token, each read as its mantissa.
    for k, (t, v) in enumerate(zip(tokens, got.tolist(), strict=True)):
        try:
            assert float(t) == v
        except ValueError:
            m = LOST_EXPONENT.match(t)
            assert m and k < len(tokens) - 1 and float(m.group(1)) == v, (tokens, k)


@pytest.mark.parametrize("token", ["1.5.3", "1.5-03", "1e5e3", "5-3", "1e-5.3", "+-2", "5-e3",
                                   "1.5+3", "2.-1", "nan", "inf", "1,5", "0x10", "1_0"])
def test_read_reals_refuses_what_a_c_parser_reads_short(token):
    assert read_reals(f"1.0 {token} 2.0\n".encode(), 3) is None
    assert read_reals(f"1.0 2.0 {token}\n".encode(), 3) is None


def test_read_reals_counts_and_fortran_exponents():
    assert read_reals(b"1.5D+03 -2.0d-1\n", 2, fortran_d=True).tolist() == [1500.0, -0.2]
    assert read_reals(b"1.5D+03 -2.0d-1\n", 2) is None  # D only when asked for
    assert read_reals(b"1 2 3\n", 2) is None and read_reals(b"1 2 3\n", 4) is None
    assert read_reals(b"1e999\n", 1) is None  # not finite
    assert read_reals(b"1 2 1.5e\n", 3) is None  # a block cut inside its last exponent


@hypothesis.settings(max_examples=200, deadline=None, derandomize=True)
@hypothesis.given(st.lists(st.one_of(st.integers(0, 10**20).map(str),
                                     st.text(alphabet="0123456789+-.e", min_size=1,
                                             max_size=6)), min_size=1, max_size=10))
def test_read_unsigned_reads_what_int_reads(tokens):
    got = read_unsigned(" ".join(tokens).encode(), len(tokens))
    ok = all(t.isdigit() for t in tokens) and all(int(t) < 2**63 - 1 for t in tokens)
    if ok:
        assert got is not None and got.tolist() == [int(t) for t in tokens]
    else:
        assert got is None, tokens


@hypothesis.settings(max_examples=200, deadline=None, derandomize=True)
@hypothesis.given(st.lists(st.text(alphabet="0123456789 ", min_size=16, max_size=16),
                           min_size=1, max_size=10))
def test_right_justified_fields_by_words_as_int_reads_them(fields):
    got = right_justified_unsigned(np.array([f.encode() for f in fields], dtype="S16"))
    plain = [re.fullmatch(r" *([0-9]{1,8})", f) for f in fields]
    if all(plain):
        assert got is not None and got.tolist() == [int(m.group(1)) for m in plain]
    else:
        assert got is None, fields  # left-justified, inner blanks, blank, > 8 digits


def test_field_lines_part_fields_that_touch():
    f = np.array([b"               1", b"2.8752287714D+10"], dtype="S16")
    assert field_lines(f) == b"               1\n2.8752287714D+10\n"


def test_punch_columns_past_a_line_end_are_blanks():
    # Oracle: each line padded with blanks to 80 columns and sliced.
    raw = b"DMIG*   KAAX\n\n*       1               1      2.5E+03\nab\nlast line here\n"
    lines = TextLines.of(raw)
    text = raw.decode().split("\n")[:-1]
    for col, width in ((0, 1), (0, 4), (8, 16), (24, 16), (40, 16), (4, 1), (10, 8)):
        got = lines.field(slice(None), col, width).tolist()
        want = [ln.ljust(80)[col:col + width].encode() for ln in text]
        assert [g.ljust(width) for g in got] == want, (col, width)


@pytest.mark.parametrize("raw", [b"12\n345\n", b"1\n", b"\nab\n", b"1234567\n"])
def test_columns_of_a_text_shorter_than_the_field(raw):
    # Oracle as above (each line padded with blanks and sliced): a text of fewer bytes than
    # the field is wide still has its lines' content, e.g. b"12\n345\n" → "12      ",
    # "345     " for columns 0-7.
    lines = TextLines.of(raw)
    text = raw.decode().split("\n")[:-1]
    for col, width in ((0, 8), (1, 8), (0, 16), (2, 9)):
        got = lines.field(slice(None), col, width).tolist()
        want = [ln.ljust(80)[col:col + width].encode() for ln in text]
        assert [g.ljust(width) for g in got] == want, (col, width)
    assert lines.field(np.array([len(text) - 1]), 0, 8).tolist() == \
        [text[-1].ljust(8).encode()]


@pytest.mark.parametrize("lines", [
    [b"x" * 10] * 7,  # fixed-width records: found by the guess
    [b"x" * (k % 5 + 1) for k in range(7)],  # ragged: found from all line ends
])
def test_hbmat_line_blocks_are_the_lines_splitlines_gives(lines):
    raw = b"head\n" + b"\n".join(lines) + b"\n"
    bounds = ansys_hb._line_blocks(raw, 5, (2, 0, 3, 2))
    got = [raw[a:b].splitlines() for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
    assert got == [lines[:2], [], lines[2:5], lines[5:7]]
    assert ansys_hb._line_blocks(raw, 5, (4, 4)) is None  # more lines than the text has


def test_hbmat_fast_path_reads_crlf_files_as_the_careful_reader(tmp_path, monkeypatch):
    M, K, ids, x, dofs = beam_parts(12)
    files = ansys.write(FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs), tmp_path / "b")
    for p in files:
        p.write_bytes(p.read_bytes().replace(b"\n", b"\r\n"))
    stiff = next(p for p in files if p.name.endswith("_stiff.matrix"))
    fast = ansys_hb._hbmat_fast(stiff)
    assert fast is not None
    fast_paths_off(monkeypatch)
    slow = ansys_hb.read_hbmat_matrix(stiff)
    for name in ("rows", "cols", "values"):
        assert np.array_equal(getattr(fast, name), getattr(slow, name))


# ----------------------------------------------------------- GRID cards read as columns
def _grid_card(rng, gid: int, large: bool, cp: str, cd: str, ps: str, x: list[str]) -> list[str]:
    if large:
        return [f"{'GRID*':<8}{gid:>16}{cp:>16}{x[0]:>16}{x[1]:>16}",
                f"{'*':<8}{x[2]:>16}{cd:>16}{ps:>16}"]
    left = rng.random() < 0.5  # small fields either way justified
    fmt = (lambda v: f"{v:<8}") if left else (lambda v: f"{v:>8}")
    return [f"{'GRID':<8}" + "".join(fmt(v) for v in (gid, cp, *x, cd, ps))]


def _random_deck(seed: int) -> tuple[str, bool]:
    """A bulk deck of GRIDs (and a CORD2R, GRDSET, SET1) with, at random, the forms the
    column path must refuse or read exactly as the card loop does; and whether it is plain
    (the column path should take it)."""
    rng = np.random.default_rng(seed)
    plain = True
    lines = ["SOL 103", "CEND", "BEGIN BULK"] if rng.random() < 0.5 else []
    lines += ["$ a comment, with a comma", "CORD2R         7       0      0.      0.      0."
              "      0.      0.      1.", "+             1.      0.      0."]
    if rng.random() < 0.3:
        lines.append("GRDSET          " + f"{7:<8}" + " " * 24 + f"{7:<8}")
    n = int(rng.integers(1, 12))
    ids = rng.permutation(np.arange(1, 40))[:n]
    for gid in ids.tolist():
        x = [repr(float(v)) if rng.random() < 0.8 else "" for v in rng.normal(0, 2, 3)]
        x = [v[:8] if len(v) > 8 else v for v in x]
        cp = "7" if rng.random() < 0.2 else ("0" if rng.random() < 0.3 else "")
        cd = "7" if rng.random() < 0.2 else ""
        ps = "126" if rng.random() < 0.15 else ""
        large = rng.random() < 0.5
        card = _grid_card(rng, gid, large, cp, cd, ps, x)
        roll = rng.random()
        if roll < 0.04:
            card[0] = card[0].replace("GRID", "grid")  # the same card to both readers
        elif roll < 0.08 and large:
            card.insert(1, "$ between")  # a comment between a card and its continuation
        elif roll < 0.11 and large:
            card.insert(1, "")
        elif roll < 0.14:
            card.append("+       " + "1.".rjust(8))  # a continuation the column path refuses
            plain = False
        elif roll < 0.17:
            card[0] = card[0][:8] + card[0][8:].replace(" 0.", "1.5-3", 1)  # Fortran real
        elif roll < 0.19:
            card[-1] = card[-1] + "  $ inline"
            plain = False
        elif roll < 0.21:
            card = [f"GRID,{gid},,1.,2.,3."]
            plain = False
        lines += card
    if rng.random() < 0.1:
        lines += _grid_card(rng, int(ids[0]), False, "", "", "", ["1.", "2.", "3."])  # twice
        plain = False
    lines.append("SET1           1" + "".join(f"{int(g):>8}" for g in ids[:7]))
    if lines[0] == "SOL 103" or rng.random() < 0.3:
        lines.append("ENDDATA")
        if rng.random() < 0.5:
            lines.append("GRID         999       0      9.      9.      9.")  # ignored
    return "\n".join(lines) + "\n", plain


@pytest.mark.parametrize("seed", range(60))
def test_grid_columns_read_decks_as_the_card_loop_does(seed, tmp_path):
    from flexrocket.errors import ModelError
    from flexrocket.fem.io import nastran_bulk as nb

    text, plain = _random_deck(seed)
    path = tmp_path / "deck.bdf"
    path.write_text(text)
    if plain and "1.5-3" not in text:
        assert nb._grid_columns(text.encode()) is not None, text
    outcome = []
    for read in (nb.read_bdf_grids, lambda p: nb._read_bdf_grids(p, None)):
        try:
            outcome.append(read(path))
        except ModelError as exc:
            outcome.append(str(exc))
    got, want = outcome
    if isinstance(want, str):
        assert got == want
        return
    for name in ("node_ids", "coords", "cp", "cd", "ps_dofs", "spc_dofs"):
        assert np.array_equal(getattr(got, name), getattr(want, name)), (name, text)
    assert {k: v.tolist() for k, v in got.frames.items()} == \
        {k: v.tolist() for k, v in want.frames.items()}
    assert {k: v.tolist() for k, v in got.groups.items()} == \
        {k: v.tolist() for k, v in want.groups.items()}


@pytest.mark.parametrize("compiled", [False, True])
@pytest.mark.parametrize("lower", [True, False])
def test_a_stored_triangle_mirrors_exactly(lower, compiled, monkeypatch):
    # Oracle: the dense sum of the triangle's entries (duplicates summed) and its mirror.
    # A diagonal near the largest double stays itself (2·d − d would overflow). Both paths:
    # the sparse sums, and the compiled pass (`records.mirror_triangle`).
    from flexrocket.fem.io import records
    from flexrocket.fem.io.common import mirrored

    if compiled:
        pytest.importorskip("numba")
        monkeypatch.setattr(records, "MIN_BYTES", 0)
        monkeypatch.setattr(records, "SMALL_BYTES", 0)
    else:
        monkeypatch.setattr(records, "available", lambda nbytes: False)

    rng = np.random.default_rng(3)
    n = 40
    r, c = rng.integers(0, n, 300), rng.integers(0, n, 300)
    r, c = (np.maximum(r, c), np.minimum(r, c)) if lower else (np.minimum(r, c), np.maximum(r, c))
    v = rng.normal(size=300)
    v[::17] = 0.0  # explicit zeros are dropped
    r, c, v = np.append(r, 5), np.append(c, 5), np.append(v, 1.5e308)
    T = sp.csr_matrix((v, (r, c)), shape=(n, n))
    dense = np.zeros((n, n))
    np.add.at(dense, (r, c), v)
    dense = dense + np.triu(dense.T, 1) if lower else dense + np.tril(dense.T, -1)
    A = mirrored(T)
    assert np.array_equal(A.toarray(), dense)
    assert (A != A.T).nnz == 0 and np.all(A.data != 0)


def test_line_ends_across_blocks_and_word_parse_leaves_its_input():
    from flexrocket.fem.io import columns

    raw = b"".join(b"x" * int(k) + b"\n" for k in np.random.default_rng(5).integers(0, 9, 40000))
    assert columns.line_ends(raw).tolist() == [i for i, ch in enumerate(raw) if ch == 10]
    assert columns.line_ends(b"").size == 0
    f = np.array([b"      12", b"87654321"], dtype="S8")
    assert right_justified_unsigned(f).tolist() == [12, 87654321]
    assert f.tolist() == [b"      12", b"87654321"]  # (parsed in place on a copy)


def test_written_models_take_the_column_paths(tmp_path):
    # What flexrocket writes is plain: each fast path must take it (else a regression to
    # the careful parsers would pass every other test, only slower).
    from flexrocket.fem.io import nastran, nastran_bulk

    M, K, ids, x, dofs = beam_parts(12)
    model = FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs, groups={"body": ids})
    pch, bdf = nastran.write(model, tmp_path / "b.pch")[:2]
    assert nastran._dmig_fast(pch, None) is not None
    assert nastran_bulk._grid_columns(bdf.read_bytes()) is not None
    hb = [p for p in ansys.write(model, tmp_path / "h") if p.suffix == ".matrix"]
    assert hb and all(ansys_hb._hbmat_fast(p) is not None for p in hb)


def test_hbmat_p_scaled_values_are_read_with_their_scale(tmp_path):
    # Fortran's P editing on input: under a scale k, a value written without an exponent is
    # the text × 10^−k; one with an exponent is as written. The byte path and the block
    # parse leave such a block to the field-by-field reader.
    lines = [f"{'P-scaled 2x2':<72}{'KEY':<8}",
             f"{3:>14}{1:>14}{1:>14}{1:>14}{0:>14}",
             f"{'RUA':<14}{2:>14}{2:>14}{2:>14}{0:>14}",
             f"{'(3I5)':<16}{'(2I5)':<16}{'(1P,2F10.3)':<20}",
             "    1    2    3", "    1    2", "     1.500   2.500e1"]
    path = tmp_path / "p.matrix"
    path.write_text("\n".join(lines) + "\n")
    assert ansys_hb._hbmat_fast(path) is None
    assert ansys_hb.read_hbmat_matrix(path).values.tolist() == [0.15, 25.0]
