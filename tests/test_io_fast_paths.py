"""The readers' fast paths (SciPy's fast_matrix_market, NumPy's C table reader, the array
parse of DMIG punches) against the careful line-by-line parsers they stand in for.

Reference: the careful parsers themselves — every file read both ways must give the same
model to the last bit; files the fast paths must not take (a Fortran ``D`` exponent that
fast_matrix_market would read as a shorter number, a fourth field it would drop, comments,
decimal commas, Nastran's implicit exponents) must reach the careful parser, which reads them
right or names the line.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

from flexrocket.errors import ModelError
from flexrocket.fem.io import (
    abaqus,
    abaqus_mtx,
    ansys,
    ansys_cdb,
    ansys_hb,
    common,
    nastran,
    nastran_bulk,
    nastran_cards,
    numbers,
    records,
)
from flexrocket.fem.io import matrix_market as mmio
from flexrocket.fem.model import FEModel
from test_femodel import beam_parts
from test_io_matrix_market import assert_same_model, rotor_files


@pytest.fixture(scope="module")
def beam():
    M, K, ids, x, dofs = beam_parts(12)
    return FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs,
                   groups={"body": ids, "tip": ids[-2:]})


def fast_paths_off(mp) -> None:
    """Every reader's fast path returns None (``mp`` a pytest MonkeyPatch): the careful
    parsers then read everything."""
    for mod in (common, mmio, ansys, abaqus):
        if hasattr(mod, "numeric_table"):
            mp.setattr(mod, "numeric_table", lambda *a, **k: None)
    mp.setattr(mmio, "_fmm_coordinate", lambda path: None)
    mp.setattr(mmio, "_group_table_fast", lambda path: None)
    mp.setattr(nastran, "_dmig_fast", lambda path, names: None)
    mp.setattr(nastran_bulk, "_grid_fields_fast", lambda *a: None)
    mp.setattr(nastran_bulk, "_grid_columns", lambda raw: None)
    mp.setattr(ansys_hb, "_hbmat_mapping_fast", lambda path: None)
    mp.setattr(ansys_hb, "_hbmat_fast", lambda path: None)
    mp.setattr(ansys_cdb, "_nblock_fast", lambda *a: None)
    mp.setattr(common, "_node_table_fast", lambda path: None)
    mp.setattr(abaqus_mtx, "_read_mtx_fast", lambda path, data: None)
    mp.setattr(records, "scan_records", lambda *a, **k: None)


@pytest.fixture
def careful(monkeypatch):
    """Turn every fast path off: the readers then take their careful parsers only."""
    return lambda: fast_paths_off(monkeypatch)


WRITERS = {
    "matrix-market": (mmio.write, mmio.read, "b"),
    "hbmat": (ansys.write, ansys.read, "b"),
    "dmig": (nastran.write, nastran.read, "b.pch"),
    "abaqus": (abaqus.write, abaqus.read, "b"),
}


@pytest.mark.parametrize("fmt", list(WRITERS))
def test_fast_and_careful_reads_agree_on_written_models(beam, tmp_path, careful, fmt):
    write, read, name = WRITERS[fmt]
    files = write(beam, tmp_path / name)
    fast = read(files)
    careful()
    slow = read(files)
    assert_same_model(fast, slow)
    # (DMIG: 16-column reals, 11–12 significant digits)
    assert_same_model(fast, beam, rtol=0.0 if fmt != "dmig" else 1e-11)


def test_fast_and_careful_reads_agree_on_the_fixtures(fixtures, careful):
    cases = [
        (mmio.read, rotor_files(fixtures)),
        (nastran.read, [fixtures / "nastran" / "sol103_swept_plane.pch1",
                        fixtures / "nastran" / "sol103_swept_plane.bdf"]),
        (abaqus.read, [fixtures / "acceptance" / "abaqus" / n
                       for n in ("blockC3D4.inp", "blockC3D4_STIF1.mtx",
                                 "blockC3D4_MASS1.mtx")]),
        (ansys.read, [fixtures / "acceptance" / "ansys" / "file.full",
                      fixtures / "acceptance" / "ansys" / "HexBeam.cdb"]),
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the HexBeam FULL/CDB density warning, by design
        fast = [read(files) for read, files in cases]
    careful()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for (read, files), a in zip(cases, fast, strict=True):
            assert_same_model(a, read(files))


def test_the_fast_paths_are_taken_on_clean_files(beam, tmp_path):
    # Otherwise the agreement above would hold trivially.
    files = mmio.write(beam, tmp_path / "b")
    assert mmio._fmm_coordinate(files[0]) is not None
    assert common._node_table_fast(files[3]) is not None
    assert mmio._group_table_fast(files[4]) is not None
    pch, _ = nastran.write(beam, tmp_path / "b.pch")
    assert nastran._dmig_fast(pch, None) is not None
    hb = ansys.write(beam, tmp_path / "h")
    assert ansys_hb._hbmat_mapping_fast(next(p for p in hb if p.suffix == ".mapping")) is not None
    inp, stif, _ = abaqus.write(beam, tmp_path / "a")
    assert abaqus_mtx._read_mtx_fast(stif, stif.read_text()) is not None
    cdb = next(p for p in hb if p.suffix == ".cdb")
    lines = cdb.read_text().splitlines()
    nb = next(i for i, ln in enumerate(lines) if ln.startswith("NBLOCK"))
    assert ansys_cdb._nblock_fast(lines, nb + 2, 1, 3) is not None


MM_HEAD = "%%MatrixMarket matrix coordinate real symmetric\n% test\n3 3 3\n"


def test_matrix_market_tokens_fast_matrix_market_would_misread_go_to_our_parser(tmp_path):
    p = tmp_path / "d.mtx"
    # fast_matrix_market reads "1.5D+03" as 1.5: ours reads 1500.
    p.write_text(MM_HEAD + "1 1 2.0\n2 1 1.5D+03\n3 3 4\n")
    assert mmio._fmm_coordinate(p) is None
    assert mmio.read_mm(p).values.tolist() == [2.0, 1500.0, 4.0]
    # A fourth field (fast_matrix_market drops it silently) is an error naming the line.
    p.write_text(MM_HEAD + "1 1 2.0\n2 1 1 7\n3 3 4\n")
    with pytest.raises(ModelError, match=r"line 5: entry 2: expected 3 fields"):
        mmio.read_mm(p)
    # Not single-spaced, but clean: the fast path still takes it (tokens counted per line).
    p.write_text(MM_HEAD + "1  1   2.0\n 2 1 -1\n3 3 4\n")
    assert mmio._fmm_coordinate(p) is not None
    assert mmio.read_mm(p).values.tolist() == [2.0, -1.0, 4.0]
    # A comment inside the body, a NaN, mixed triangles: our parser (and its message).
    p.write_text(MM_HEAD + "1 1 2.0\n% note\n2 1 1\n3 3 4\n")
    assert mmio._fmm_coordinate(p) is None and mmio.read_mm(p).values.size == 3
    p.write_text(MM_HEAD + "1 1 nan\n2 1 1\n3 3 4\n")
    with pytest.raises(ModelError, match="not finite"):
        mmio.read_mm(p)
    p.write_text(MM_HEAD + "1 1 2.0\n1 2 1\n3 2 4\n")
    with pytest.raises(ModelError, match="above the diagonal while others are below"):
        mmio.read_mm(p)


@pytest.mark.parametrize("token", ["1.5.3", "1.5-03", "1e5e3", "1e-5.3", "5-3", "1.5+3",
                                   "1.5E-3-", "+-2", "1e+-3", "2.-1"])
def test_matrix_market_numbers_fast_matrix_market_would_read_short_are_errors(tmp_path, token):
    # fast_matrix_market reads the longest number at the start of each token and drops the
    # rest ("1.5.3" → 1.5, Fortran's "1.5-03" → 1.5): clean bytes, a silently wrong value.
    # The skeleton check sends them to our parser, whose float() refuses them by line.
    p = tmp_path / "d.mtx"
    p.write_text(MM_HEAD + f"1 1 2.0\n2 1 {token}\n3 3 4\n")
    assert mmio._fmm_coordinate(p) is None
    with pytest.raises(ModelError, match=r"line 5: value '.+' is not a number"):
        mmio.read_mm(p)


def test_matrix_market_fast_path_keeps_plain_negative_integers_and_refuses_a_cut_exponent(
        tmp_path):
    p = tmp_path / "d.mtx"
    p.write_text(MM_HEAD + "1 1 -7\n2 1 3\n3 3 -1.5e-3\n")
    assert mmio._fmm_coordinate(p) is not None  # bare signs: the body shows no digit before
    assert mmio.read_mm(p).values.tolist() == [-7.0, 3.0, -1.5e-3]
    p.write_text(MM_HEAD + "1 1 2.0\n2 1 1\n3 3 1.234e")  # cut inside the last exponent
    assert mmio._fmm_coordinate(p) is None
    with pytest.raises(ModelError, match=r"line 6: value '1.234e' is not a number"):
        mmio.read_mm(p)


def test_tables_the_c_reader_refuses_go_to_the_careful_parser(tmp_path):
    p = tmp_path / "nodes.txt"
    p.write_text("Knotennummer\tX-Position (m)\tY-Position (m)\tZ-Position (m)\n"
                 "1\t0,15\t0\t0,5\n2\t1,25\t0\t0\n")
    t = common.read_node_table(p)  # decimal commas: the careful parser
    assert t.coords.tolist() == [[0.15, 0.0, 0.5], [1.25, 0.0, 0.0]] and t.length_unit == "m"
    p.write_text("node,x,y,z\n1,0,0,0\n2,1,0\n")
    with pytest.raises(ModelError, match="line 3: expected 4 fields"):
        common.read_node_table(p)
    d = tmp_path / "dofs.csv"
    d.write_text("node,component\n1,ux\n1,UY\n# a comment\n2,3\n")
    assert mmio.read_dof_table(d).tolist() == [[1, 1], [1, 2], [2, 3]]
    d.write_text("node,component\n1,1\n1,1\n")
    with pytest.raises(ModelError, match="listed twice"):
        mmio.read_dof_table(d)
    g = tmp_path / "groups.csv"
    g.write_text("group,node\nfin-1,3\nbody,1\n# note\nbody,2\n")  # a comment: careful
    assert mmio._group_table_fast(g) is None
    assert {k: v.tolist() for k, v in mmio.read_group_table(g).items()} == {
        "fin-1": [3], "body": [1, 2]}
    g.write_text("group,node\nfin-1,3\nbody,1\nbody,2\n")  # plain: the C reader, same answer
    fast = mmio._group_table_fast(g)
    assert list(fast) == ["fin-1", "body"] and fast["body"].tolist() == [1, 2]
    g.write_text("group,node\nbody,x\n")
    with pytest.raises(ModelError, match="line 2: node 'x' is not an integer"):
        mmio.read_group_table(g)


def test_dmig_cards_the_array_parse_refuses_go_to_the_card_reader(beam, tmp_path):
    pch, bdf = nastran.write(beam, tmp_path / "b.pch")
    text = pch.read_text()
    ref = nastran.read_dmig(pch)
    # Nastran's implicit exponent ("1.5+3"): the card reader's real parser.
    lines = text.splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("*"))
    value = lines[k][40:56]
    lines[k] = lines[k][:40] + f"{nastran_cards.parse_real(value):16.9E}".replace("E", "")[:16]
    implicit = tmp_path / "implicit.pch"
    implicit.write_text("\n".join(lines) + "\n")
    assert nastran._dmig_fast(implicit, None) is None
    got = nastran.read_dmig(implicit)["KAAX"].values
    assert got == pytest.approx(ref["KAAX"].values, rel=1e-8)
    # An inline comment and a free-field line: the card reader.
    lines = text.splitlines()
    lines[k] = lines[k] + "$ note"
    inline = tmp_path / "inline.pch"
    inline.write_text("\n".join(lines) + "\n")
    assert nastran._dmig_fast(inline, None) is None
    assert np.array_equal(nastran.read_dmig(inline)["KAAX"].values, ref["KAAX"].values)
    # A column card before its header: the card reader's message.
    lines = text.splitlines()
    hdr = next(i for i, ln in enumerate(lines) if ln.startswith("DMIG    KAAX"))
    moved = lines[:hdr] + lines[hdr + 1:hdr + 4] + [lines[hdr]] + lines[hdr + 4:]
    early = tmp_path / "early.pch"
    early.write_text("\n".join(moved) + "\n")
    with pytest.raises(ModelError, match="column card before its header card"):
        nastran.read_dmig(early)


def test_abaqus_matrix_with_comments_goes_to_the_careful_parser(beam, tmp_path):
    inp, stif, mass = abaqus.write(beam, tmp_path / "a")
    text = stif.read_text()
    stif.write_text("** written by hand\n" + text)
    assert abaqus_mtx._read_mtx_fast(stif, stif.read_text()) is None
    assert_same_model(abaqus.read([inp, stif, mass]), beam)
    stif.write_text(text.replace(",", ",,", 1))
    with pytest.raises(ModelError, match="line 1: matrix entry"):
        abaqus.read([inp, stif, mass])


# ----------------------------------------------------------------------------- mutations
MUTANT_BYTES = b"0123456789 \t\n,.-+eEDd%$*#xZ"


def _mutants(data: bytes, rng, n: int):
    """``n`` damaged copies of ``data``: cut short, a byte replaced, a line doubled or
    dropped."""
    lines = data.split(b"\n")
    for k in range(n):
        kind = k % 4
        if kind == 0:
            yield data[: int(rng.integers(1, len(data)))]
        elif kind == 1:
            b = bytearray(data)
            for _ in range(int(rng.integers(1, 4))):
                b[int(rng.integers(0, len(b)))] = MUTANT_BYTES[int(rng.integers(0,
                                                                          len(MUTANT_BYTES)))]
            yield bytes(b)
        elif kind == 2:
            i = int(rng.integers(0, len(lines)))
            yield b"\n".join(lines[:i + 1] + lines[i:])
        else:
            i = int(rng.integers(0, len(lines)))
            yield b"\n".join(lines[:i] + lines[i + 1:])


def write_mutants(src, folder, seed: int, n: int) -> list:
    """``n`` damaged copies of the file ``src`` (`_mutants`), written to ``folder``."""
    rng = np.random.default_rng(seed)
    paths = []
    for k, data in enumerate(_mutants(src.read_bytes(), rng, n)):
        p = folder / f"mut{k}{src.suffix}"
        p.write_bytes(data)
        paths.append(p)
    return paths


def _outcome(fn, path):
    """What a reader makes of a file: its arrays, or its ModelError's message."""
    try:
        out = fn(path)
    except ModelError as exc:
        return ("error", str(exc))
    if isinstance(out, dict):  # read_dmig
        return ("ok", {k: (m.rows.tolist(), m.cols.tolist(), np.asarray(m.values).tolist())
                       for k, m in out.items()})
    if isinstance(out, np.ndarray):
        return ("ok", out.tolist())
    fields = [getattr(out, a) for a in ("node_ids", "coords", "rows", "cols", "values")
              if hasattr(out, a)]
    return ("ok", [np.asarray(f).tolist() for f in fields])


READERS = {
    "mm": (lambda b, d: mmio.write(b, d / "m")[0], mmio.read_mm),
    "dofs": (lambda b, d: mmio.write(b, d / "m")[2], mmio.read_dof_table),
    "nodes": (lambda b, d: mmio.write(b, d / "m")[3], common.read_node_table),
    "mtx": (lambda b, d: abaqus.write(b, d / "a")[1], abaqus_mtx.read_mtx),
    "mapping": (lambda b, d: next(p for p in ansys.write(b, d / "h") if p.suffix == ".mapping"),
                ansys_hb.read_hbmat_mapping),
    "dmig": (lambda b, d: nastran.write(b, d / "n.pch")[0], nastran.read_dmig),
}


@pytest.mark.parametrize("name", list(READERS))
def test_damaged_files_read_the_same_with_and_without_the_fast_paths(beam, tmp_path, careful,
                                                                    name):
    # Differential check: whatever a damaged file holds, the fast path either reads exactly
    # what the careful parser reads or leaves it to the careful parser (same error message).
    write, read = READERS[name]
    mutants = write_mutants(write(beam, tmp_path), tmp_path, sum(map(ord, name)), 24)
    fast = [_outcome(read, p) for p in mutants]
    careful()
    slow = [_outcome(read, p) for p in mutants]
    for p, a, b in zip(mutants, fast, slow, strict=True):
        assert a == b, p.name


def test_dmig_fast_path_reads_complex_columns_as_the_card_reader(tmp_path):
    # A large-field punch holding a complex matrix (B in field 5 of some entry lines only:
    # 0. written, or left out) beside a real one: the array path takes it and agrees with the
    # card-by-card reader entry for entry.
    rows = np.array([[1, 3], [2, 1], [2, 2]])
    cols = np.array([[1, 3], [1, 3], [2, 2]])
    mats = [nastran.DMIGMatrix(name="CRI", form=1, tin=3, tout=0, polar=0, ncol=0, rows=rows,
                               cols=cols, values=np.array([1.5 - 2j, 0.3 + 0j, 2 + 1j])),
            nastran.DMIGMatrix(name="RR", form=6, tin=1, tout=0, polar=0, ncol=0, rows=rows,
                               cols=cols, values=np.array([1.5, 0.3, 2.0]))]
    p = nastran.write_dmig(tmp_path / "c.pch", mats)
    fast = nastran._dmig_fast(p, None)
    assert fast is not None
    cards = nastran._dmig_from_cards(nastran.Deck(p).cards(), None, p.name)
    for name in ("CRI", "RR"):
        assert fast[name].values.tolist() == cards[name].values.tolist()
        assert fast[name].rows.tolist() == cards[name].rows.tolist()
    assert fast["CRI"].values.tolist() == [1.5 - 2j, 0.3 + 0j, 2 + 1j]


def test_number_skeleton_check_is_the_grammar_of_a_number():
    # Oracle: each white-space separated token of the skeleton (a number without its digits)
    # must match s? p? (e s?)? — checked here token by token with a regular expression,
    # against the byte-coded triples of `numbers_well_formed`, on random skeletons.
    hypothesis = pytest.importorskip("hypothesis")
    import re

    from hypothesis import strategies as st
    token = re.compile(r"[+-]?\.?(?:[eE][+-]?)?\Z")

    @hypothesis.settings(max_examples=400, deadline=None, derandomize=True)
    @hypothesis.given(st.text(alphabet=" \n+-.eE", max_size=24))
    def check(text):
        tokens = text.split()
        expected = all(token.match(t) for t in tokens)
        # The body holds no digits, so a bare sign ("-7" with its digits gone) is good.
        body = (" " + text).encode()
        got = numbers.numbers_well_formed(text.encode(), body)
        assert got == expected, (text, tokens)

    check()


SHORT_READ = ["1.5.3", "1.5-03", "1e5e3", "5-3", "1e-5.3", "+-2", "1.5+3", "2.-1", "5-e3", "5-.3",
              "1e5-3"]


@pytest.mark.parametrize("suffix", [".mtx", ".matrix", ".pch", ".op4", ".inp"])
def test_numbers_a_c_parser_reads_short_load_only_as_the_careful_parser_reads_them(
        beam, tmp_path, suffix):
    # One mass value of a written model replaced by each number form a C parser reads short
    # without a word: the read either fails, or gives the model the careful parsers give
    # (Nastran and OP4 read 1.5-03 as 1.5e-3, as Fortran does; the others refuse it).
    from flexrocket.fem.io import read_model, write_model

    for token in SHORT_READ:
        d = tmp_path / f"{suffix.strip('.')}-{SHORT_READ.index(token)}"
        d.mkdir()
        files = write_model(beam, d / f"b{suffix}")
        target = next(p for p in files if "MASS" in p.name.upper() or "_M" in p.name) \
            if len(files) > 2 else files[0]
        text = target.read_text(encoding="latin-1")
        values = list(re.finditer(r"-?\d+\.\d+(?:[eEdD][-+]?\d+)?", text))
        m = values[len(values) // 2]
        target.write_text(text[:m.start()] + token + text[m.end():], encoding="latin-1")
        outcome = []
        for fast in (True, False):
            with pytest.MonkeyPatch.context() as mp, warnings.catch_warnings():
                warnings.simplefilter("ignore")
                if not fast:
                    fast_paths_off(mp)
                try:
                    outcome.append(read_model(files))
                except ModelError as exc:
                    outcome.append(type(exc))
        got, want = outcome
        if isinstance(want, type):
            assert got is want, (suffix, token, "the fast path loaded what the careful refuses")
        else:
            assert not isinstance(got, type), (suffix, token)
            assert (got.M != want.M).nnz == 0 and (got.K != want.K).nnz == 0, (suffix, token)


def test_dmig_fast_path_column_labels_are_those_of_the_entries(beam, tmp_path):
    # The fast path takes each matrix's column labels from its column cards; they must be
    # the sorted unique labels of the entries' columns, as computed from the entries.
    from flexrocket.fem.io.nastran_bulk import unique_labels

    pch, _ = nastran.write(beam, tmp_path / "b.pch")
    mats = nastran._dmig_fast(pch, None)
    assert mats
    for m in mats.values():
        assert "column_labels" in m.__dict__  # seeded by the fast path
        assert np.array_equal(m.column_labels, unique_labels(m.cols)), m.name
