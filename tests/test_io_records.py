"""The compiled record scan (`fem.io.records`) against an oracle nobody here wrote: Python's
own ``int``/``float`` on the tokens of a line split by a regular expression of the grammar.
Every body the oracle reads is read bit for bit; every other body is refused (None), so the
format's other paths, and in the end its careful parser, take it. Then the readers with the
scan forced on (its size threshold at zero) must read written and damaged files exactly as
their careful parsers do."""

from __future__ import annotations

import re

import numpy as np
import pytest

from flexrocket.fem.io import abaqus, ansys, nastran, records
from flexrocket.fem.io import matrix_market as mmio
from flexrocket.fem.io.numbers import parse_real_lines
from flexrocket.fem.model import FEModel
from test_femodel import beam_parts
from test_io_fast_paths import READERS, _outcome, fast_paths_off, write_mutants
from test_io_matrix_market import assert_same_model

pytest.importorskip("numba")
hypothesis = pytest.importorskip("hypothesis")
st = hypothesis.strategies

REAL = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
REAL_D = REAL.replace("[eE]", "[eEdD]")


def _oracle(body: str, n_int: int, n_real: int, comma: bool, blank_lines: bool,
            fortran_d: bool):
    """(ints, values) by a regular expression of the grammar and Python's parsers, or None."""
    sep = r"[ \t]*,[ \t]*" if comma else r"[ \t]+"
    real = REAL_D if fortran_d else REAL
    line = re.compile(r"[ \t]*" + sep.join([r"(\d{1,18})"] * n_int + [f"({real})"] * n_real)
                      + r"[ \t]*\r?")
    *lines, last = body.split("\n")
    if last:  # a last line without its line end (but not with a lone CR)
        if last.endswith("\r"):
            return None
        lines.append(last)
    ints, vals = [], []
    for ln in lines:
        if not ln.strip(" \t") or ln.strip(" \t") == "\r":
            if not blank_lines:
                return None
            continue
        m = line.fullmatch(ln)
        if m is None:
            return None
        ints.append([int(g) for g in m.groups()[:n_int]])
        vals.extend(float(re.sub("[dD]", "E", g)) for g in m.groups()[n_int:])
    if not ints or not all(np.isfinite(vals)):
        return None
    return ints, vals


def _scan(body: str, n_int: int, n_real: int = 1, **kw):
    recs = records.scan_records(body.encode("latin-1"), n_int, n_real, force=True, **kw)
    if recs is None:
        return None
    vals = parse_real_lines(recs.reals, recs.n * n_real) if n_real else np.zeros(0)
    if vals is None:
        return None
    return recs.ints.tolist(), vals.tolist(), recs.lo, recs.hi


# Records that mostly follow the grammar, with a damaged token, separator or line end now
# and then: integers (some past 18 digits), reals in every form a writer uses and tokens
# that are often not numbers at all.
INT = st.one_of(st.integers(0, 10**6).map(str), st.integers(0, 10**19).map(str),
                st.sampled_from(["-1", "+1", "1.0", "", "1e3", "x"]))
REAL_TOKEN = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.floats(allow_nan=False, allow_infinity=False).map(lambda v: f"{v:.16E}"),
    st.floats(allow_nan=False, allow_infinity=False).map(lambda v: f"{v:+.11E}"),
    st.floats(allow_nan=False, allow_infinity=False).map(lambda v: f"{v:.9e}".replace("e", "D")),
    st.integers(-10**6, 10**6).map(str),
    st.text(alphabet="0123456789.+-eEdD", min_size=1, max_size=8),
)
BLANK = st.sampled_from(["", "", " ", "\t", "  "])
END = st.sampled_from(["\n"] * 16 + ["\r\n", "\r", " \n", "\n\n", "\n \n"])


@st.composite
def records_text(draw):
    n_int, n_real = draw(st.sampled_from([(2, 1), (4, 1), (1, 3), (2, 0), (0, 1)]))
    comma = draw(st.booleans())
    right = ", " if comma else " "
    sep = st.sampled_from([right] * 24 + [",", " ,", "\t", " ", "", ";"])
    out = []
    for _ in range(draw(st.integers(1, 5))):
        ints = [draw(INT) if draw(st.integers(0, 19)) == 0 else str(draw(st.integers(0, 10**6)))
                for _ in range(n_int)]
        fields = ints + [draw(REAL_TOKEN) for _ in range(n_real)]
        seps = [draw(sep) for _ in range(len(fields) - 1)]
        line = fields[0] + "".join(a + b for a, b in zip(seps, fields[1:], strict=True))
        out.append(draw(BLANK) + line + draw(BLANK) + draw(END))
    return "".join(out), n_int, n_real, comma, draw(st.booleans()), draw(st.booleans())


@hypothesis.settings(max_examples=1000, deadline=None, derandomize=True)
@hypothesis.given(records_text())
def test_scan_reads_what_the_grammar_and_python_read_or_refuses(case):
    body, n_int, n_real, comma, blank_lines, fortran_d = case
    kw = dict(comma=comma, blank_lines=blank_lines, fortran_d=fortran_d)
    want = _oracle(body, n_int, n_real, **kw)
    got = _scan(body, n_int, n_real, **kw)
    hypothesis.event("read" if want is not None else "refused")
    if want is None:
        assert got is None, body
    else:
        assert got is not None, body
        ints, vals, lo, hi = got
        assert ints == want[0] and vals == want[1], body  # bit for bit
        if n_int:
            assert (lo, hi) == (min(map(min, ints)), max(map(max, ints)))


@pytest.mark.parametrize("value", ["1.5e", "1.5e+", "+-5", "-+5", "1.5.3", "5-3", "1e5e3",
                                   ".", "-", "+", "e5", "1.5D3", "inf", "nan", "0x10",
                                   "1,5", "1.5 7", "1.5x"])
def test_scan_refuses_what_a_c_parser_would_read_short(value):
    # Each of these a C parser reads as a shorter number, or as something, without a word.
    assert _scan(f"1 2 3.0\n4 5 {value}\n", 2) is None


@pytest.mark.parametrize("line", ["1 2\n", "1 2 3 4\n", "1 -2 3.0\n", "1.0 2 3.0\n",
                                  "1234567890123456789 2 3.0\n", "1\r2 3.0\n", "1 2 3.0\r",
                                  "1, 2, 3.0\n"])
def test_scan_refuses_lines_off_the_record_grammar(line):
    assert _scan("7 8 9.5\n" + line, 2) is None


def test_scan_keeps_exponents_signs_and_crlf():
    got = _scan("1 2 +1.5D+03\r\n\n 3\t4 -.25d-1 \n5 6 7.\n", 2, fortran_d=True,
                blank_lines=True)
    assert got == ([[1, 2], [3, 4], [5, 6]], [1500.0, -0.025, 7.0], 1, 6)
    assert _scan("1,1, 2,3, 4.5E+1\n", 4, comma=True) == ([[1, 1, 2, 3]], [45.0], 1, 3)
    assert _scan("1 2 3.0\n\n", 2) is None  # a blank line, unless allowed


def test_scan_halves_meet_at_a_line_end():
    # Long enough for two halves; the cut must neither lose nor double a line.
    rng = np.random.default_rng(3)
    n = 5000
    rows, cols = rng.integers(1, 10**6, n), rng.integers(1, 10**6, n)
    vals = rng.normal(size=n) * 10.0 ** rng.integers(-30, 30, n)
    body = "".join(f"{r} {c} {float(v)!r}\n" for r, c, v in zip(rows, cols, vals, strict=True))
    ints, got, lo, hi = _scan(body, 2)
    assert np.array_equal(np.array(ints), np.column_stack([rows, cols]))
    assert got == vals.tolist()
    assert (lo, hi) == (min(rows.min(), cols.min()), max(rows.max(), cols.max()))
    assert _scan(body + "1 2 x\n", 2) is None  # a fault in the second half


# Fixed fields: an unsigned integer, one that may be blank and a Fortran real, 16 columns
# each from column 8 (a DMIG entry line); a line may stop short of its last fields.
GARBAGE = st.one_of(st.just(""), st.just("+1"), st.text(alphabet="0123456789 .+-eEdD",
                                                         max_size=6))


def _mostly(valid, one_in: int = 10):
    """``valid`` but one time in ``one_in`` a garbage field."""
    return st.integers(1, one_in).flatmap(lambda k: GARBAGE if k == 1 else valid)


GI_TEXT = _mostly(st.integers(0, 10**8).map(str))
CI_TEXT = _mostly(st.one_of(st.integers(0, 6).map(str), st.just("")))
A_TEXT = _mostly(st.one_of(st.floats(allow_nan=False, allow_infinity=False).map(
    lambda v: f"{v:.8E}".replace("E", "D")), st.floats(-1e6, 1e6).map(lambda v: f"{v:.6f}")))
LAYOUT = ((8, 16, records.UNSIGNED), (24, 16, records.UNSIGNED_OR_BLANK),
          (40, 16, records.REAL))


def _field_oracle(line: str):
    padded = line.ljust(56)
    gi, ci, a = (padded[o:o + w].strip(" ") for o, w, _ in LAYOUT)
    if not re.fullmatch(r"\d{1,18}", gi) or not re.fullmatch(r"(\d{1,18})?", ci) or \
            not re.fullmatch(REAL_D, a):
        return None
    return int(gi), int(ci or 0), float(re.sub("[dD]", "E", a))


@hypothesis.settings(max_examples=800, deadline=None, derandomize=True)
@hypothesis.given(st.lists(st.tuples(GI_TEXT, CI_TEXT, A_TEXT,
                                     st.sampled_from([">", ">", "<", "^"]),
                                     st.sampled_from([56, 56, 56, 60, 72, 50])),
                           min_size=1, max_size=3))
def test_fixed_field_scan_reads_what_slicing_and_python_read_or_refuses(lines):
    text = [("*".ljust(8) + "".join(f"{{:{j}16}}".format(t) for t in (gi, ci, a)))[:cut]
            for gi, ci, a, j, cut in lines]
    raw = "\n".join(text).encode("latin-1") + b"\n"
    starts = np.cumsum([0] + [len(t) + 1 for t in text[:-1]])
    want = [_field_oracle(t) for t in text]
    got = records.scan_fields(raw, starts, np.array([len(t) for t in text]), LAYOUT,
                              fortran_d=True, force=True)
    hypothesis.event("read" if None not in want else "refused")
    if None in want or not all(np.isfinite([w[2] for w in want])):
        # refused, or (an overflow to inf) refused by the value parser
        assert got is None or parse_real_lines(got[1], len(text)) is None, text
        return
    assert got is not None, text
    ints, reals = got
    assert ints.tolist() == [[w[0], w[1]] for w in want], text
    assert parse_real_lines(reals, len(text)).tolist() == [w[2] for w in want], text


def test_scan_is_taken_only_when_it_pays_and_is_switched_on(monkeypatch):
    monkeypatch.delenv("FLEXROCKET_NO_JIT", raising=False)
    kernel = records._kernel()
    monkeypatch.setattr(records, "_compiled", None)  # not loaded yet: large bodies only
    assert not records.available(records.MIN_BYTES - 1)
    assert records.available(records.MIN_BYTES)
    monkeypatch.setattr(records, "_compiled", kernel)  # loaded: the small tables too
    assert records.available(records.SMALL_BYTES)
    assert not records.available(records.SMALL_BYTES - 1)
    monkeypatch.setenv("FLEXROCKET_NO_JIT", "1")
    assert not records.available(records.MIN_BYTES)
    assert records.scan_records(b"1 2 3.0\n" * (records.MIN_BYTES // 8 + 1), 2) is None


# ----------------------------------------------------------------- the readers, scan forced on
@pytest.fixture
def scan_everything(monkeypatch):
    """The compiled scans for any body (their threshold at zero), and a count of the reads
    they took, by scan."""
    monkeypatch.setattr(records, "MIN_BYTES", 0)
    monkeypatch.setattr(records, "SMALL_BYTES", 0)
    taken: list[str] = []
    for name in ("scan_records", "scan_fields"):
        scan = getattr(records, name)

        def counted(*a, _scan=scan, _name=name, **k):
            out = _scan(*a, **k)
            if out is not None:
                taken.append(_name)
            return out

        monkeypatch.setattr(records, name, counted)
    return taken


def test_readers_with_the_scan_read_written_models_as_the_careful_parsers(
        scan_everything, tmp_path, monkeypatch):
    M, K, ids, x, dofs = beam_parts(12)
    beam = FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs, groups={"body": ids})
    cases = {"mm": (mmio.read, mmio.write(beam, tmp_path / "m")),
             "abaqus": (abaqus.read, abaqus.write(beam, tmp_path / "a")),
             "hbmat": (ansys.read, ansys.write(beam, tmp_path / "h")),
             "dmig": (nastran.read, nastran.write(beam, tmp_path / "n.pch"))}
    fast, scans = {}, {}
    for fmt, (read, files) in cases.items():
        scan_everything.clear()
        fast[fmt] = read(files)
        scans[fmt] = sorted(scan_everything)
    # Matrix Market: K, M, the DOF map and the node table; Abaqus: K and M; HBMAT: each
    # matrix's pointers, indices and values, the mapping and the CDB's NBLOCK; DMIG: the
    # entry fields of the punch, and the GRID cards' fields of the deck.
    assert scans == {"mm": ["scan_records"] * 4, "abaqus": ["scan_records"] * 2,
                     "hbmat": ["scan_records"] * 8,
                     "dmig": ["scan_fields"] + ["scan_records"] * 3}, scans
    fast_paths_off(monkeypatch)
    for fmt, (read, files) in cases.items():
        assert_same_model(fast[fmt], read(files))
        # (DMIG: 16-column reals, 11–12 significant digits)
        assert_same_model(fast[fmt], beam, rtol=0.0 if fmt != "dmig" else 1e-11)


@pytest.mark.parametrize("name", list(READERS))
def test_damaged_files_read_the_same_with_the_scan_and_the_careful_parser(
        scan_everything, tmp_path, monkeypatch, name):
    M, K, ids, x, dofs = beam_parts(12)
    beam = FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs)
    write, read = READERS[name]
    mutants = write_mutants(write(beam, tmp_path), tmp_path, sum(map(ord, name)) + 1, 40)
    fast = [_outcome(read, p) for p in mutants]
    assert any(scan_everything)
    fast_paths_off(monkeypatch)
    slow = [_outcome(read, p) for p in mutants]
    for p, a, b in zip(mutants, fast, slow, strict=True):
        assert a == b, p.name


@pytest.mark.parametrize("side", ["lower", "upper"])
def test_compiled_mirror_is_the_sparse_sums_entry_for_entry(side):
    # T + (T − D)ᵀ by SciPy's sparse sums is the reference: the same pattern, order and
    # values, explicit zeros dropped, empty rows kept; both triangles at once are refused.
    import scipy.sparse as sp

    rng = np.random.default_rng(5)
    n, nnz = 400, 3000
    A = sp.csr_matrix((rng.normal(size=nnz), (rng.integers(0, n, nnz), rng.integers(0, n, nnz))),
                      shape=(n, n))
    A.data[::9] = 0.0  # explicit zeros
    A = A[:, :]  # (canonical)
    T = (sp.tril(A) if side == "lower" else sp.triu(A)).tocsr()
    T.sort_indices()
    got = records.mirror_triangle(T, force=True)
    off = T - sp.diags(T.diagonal(), format="csr")
    want = (T + off.T).tocsr()
    assert got.has_canonical_format
    assert np.array_equal(got.indptr, want.indptr) and np.array_equal(got.indices, want.indices)
    assert np.array_equal(got.data, want.data)
    assert records.mirror_triangle(A.tocsr(), force=True) is None  # both sides
