"""OP4 (Nastran OUTPUT4) reader and writer, and models from OP4 + bulk data.

References: ``tests/data/SOURCES.md`` ("nastran/*.op4": KGG 726 × 726, 12196
non-zeros, trace 8.14994e11, entry sums 2.310275504e11 binary / 2.310275503e11 ASCII; the
nine mat_t_s1 matrices with their forms, shapes, dtypes, nnz and sums) and
``tests/data/acceptance/SOURCES.md`` (mat_b_s1.op4, the binary twin of mat_t_s1, matrices in another
order). Round trips are checked against the matrices written.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from flexrocket.errors import ModelError
from flexrocket.fem.io import nastran, op4
from flexrocket.fem.io.op4 import read_op4, read_op4_model, write_op4
from flexrocket.fem.model import FEModel
from test_femodel import beam_parts

KGG_TRACE = 8.14994e11
KGG_SUM = {"testplate_kgg.op4": 2.310275504e11, "testplate_kgg_ascii.op4": 2.310275503e11}

# SOURCES.md: name → (form, shape, dtype, nnz, sum)
MAT_S1 = {
    "EYE10": (6, (10, 10), np.float64, 10, 10.0),
    "EYE5CD": (6, (5, 5), np.complex128, 5, 5 * (-1 + 1j)),
    "NULL": (6, (3, 3), np.float64, 0, 0.0),
    "LOW": (2, (5, 7), np.float64, 17, 65.0),
    "RND1RS": (1, (4, 4), np.float32, 16, 7.153842),
    "RND1RD": (1, (4, 4), np.float64, 16, 7.341787471),
    "RND1CS": (1, (4, 4), np.complex64, 16, -7.153842 + 7.153842j),
    "RND1CD": (1, (4, 4), np.complex128, 16, -7.341787471 + 7.341787471j),
    "STRINGS": (2, (30, 20), np.float32, 240, 2490.0),
}


@pytest.fixture(scope="module")
def kgg_files(fixtures):
    d = fixtures / "nastran"
    return {name: read_op4(d / name) for name in KGG_SUM}


@pytest.mark.parametrize("name", sorted(KGG_SUM))
def test_testplate_kgg(kgg_files, name):
    mats = kgg_files[name]
    assert list(mats) == ["KGG"]
    A, form = mats["KGG"]
    assert form == 6
    assert sp.issparse(A) and A.shape == (726, 726) and A.dtype == np.float64
    assert A.nnz == 12196
    assert A.diagonal().sum() == pytest.approx(KGG_TRACE, rel=1e-6)
    assert A.sum() == pytest.approx(KGG_SUM[name], rel=5e-10)
    assert abs(A - A.T).max() == 0  # stored in full, symmetric


def test_testplate_binary_and_ascii_agree(kgg_files):
    a = kgg_files["testplate_kgg.op4"]["KGG"][0]
    b = kgg_files["testplate_kgg_ascii.op4"]["KGG"][0]
    assert (a != 0).sum() == (b != 0).sum() and ((a != 0) != (b != 0)).nnz == 0
    assert abs(a - b).max() <= 1e-9 * abs(a).max()  # to the ASCII's 10 digits


@pytest.mark.parametrize("path", ["nastran/mat_t_s1.op4", "acceptance/nastran/mat_b_s1.op4"])
def test_mat_s1_known_matrices(fixtures, path):
    mats = read_op4(fixtures / path)
    assert set(mats) == set(MAT_S1)
    for name, (form, shape, dtype, nnz, total) in MAT_S1.items():
        A, f = mats[name]
        assert f == form, name
        assert A.shape == shape and A.dtype == dtype, name
        assert A.nnz == nnz, name
        assert complex(A.sum()) == pytest.approx(complex(total), rel=1e-7, abs=1e-12), name
    assert np.array_equal(mats["EYE10"][0].toarray(), np.eye(10))
    assert np.array_equal(mats["EYE5CD"][0].toarray(), (-1 + 1j) * np.eye(5))
    low = mats["LOW"][0].tocoo()
    assert np.array_equal(low.data, low.col + 1.0)  # column j holds the value j
    assert np.bincount(low.col, minlength=7).tolist() == [4, 3, 2, 1, 0, 4, 3]


def test_text_and_binary_twins_hold_the_same_matrices(fixtures):
    t = read_op4(fixtures / "nastran" / "mat_t_s1.op4")
    b = read_op4(fixtures / "acceptance" / "nastran" / "mat_b_s1.op4")
    for name in MAT_S1:
        at, ab = t[name][0].toarray(), b[name][0].toarray()
        assert np.allclose(at, ab, rtol=1e-15, atol=0), name


def test_sniff(fixtures):
    d = fixtures / "nastran"
    for f in ("testplate_kgg.op4", "testplate_kgg_ascii.op4", "mat_t_s1.op4"):
        assert op4.sniff(d / f) == "nastran-op4"
    assert op4.sniff(fixtures / "acceptance" / "nastran" / "mat_b_s1.op4") == "nastran-op4"
    for f in ("sol103_swept_plane.bdf", "sol103_swept_plane.pch1", "sol103_swept_plane.f06"):
        assert op4.sniff(d / f) is None
    assert op4.FORMATS == ("nastran-op4",)


# ----------------------------------------------------------------------- round trips
def _random_matrices():
    rng = np.random.default_rng(7)
    a = sp.random(70, 40, density=0.2, random_state=rng, format="csc")
    sym = sp.random(30, 30, density=0.3, random_state=rng)
    sym = (sym + sym.T).tocsc()
    c = sp.random(9, 9, density=0.5, random_state=rng).astype(complex)
    c.data = c.data * np.exp(1j * rng.uniform(0, 6.28, c.nnz))
    big = a.copy()
    big.data = big.data * 10.0 ** rng.integers(-120, 120, big.nnz)  # 3-digit exponents
    return {
        "RECT": a, "SYM": (sym, 6), "CPLXD": c.astype(np.complex128),
        "CPLXS": c.astype(np.complex64), "SINGLE": a.astype(np.float32), "HUGE": big,
        "EMPTY": sp.csc_matrix((4, 6)),
        "DENSE": np.arange(1.0, 13.0).reshape(3, 4),
    }


@pytest.mark.parametrize(("binary", "endian"), [(False, "<"), (True, "<"), (True, ">")],
                         ids=["ascii", "binary-little", "binary-big"])
@pytest.mark.parametrize("storage", ["sparse", "bigmat", "dense"])
def test_write_read_round_trip(tmp_path, binary, storage, endian):
    mats = _random_matrices()
    path = tmp_path / "m.op4"
    write_op4(path, mats, binary=binary, sparse=storage != "dense",
              bigmat=storage == "bigmat", endian=endian)
    assert op4.sniff(path) == "nastran-op4"
    assert op4.is_binary(path) == binary
    back = read_op4(path)
    assert list(back) == list(mats)
    for name, item in mats.items():
        a, form = item if isinstance(item, tuple) else (item, None)
        b, fb = back[name]
        a = np.asarray(a.toarray() if sp.issparse(a) else a)
        assert (sp.issparse(b)) == (storage != "dense" or name == "EMPTY"), name
        b = b.toarray() if sp.issparse(b) else b
        assert b.dtype == a.dtype, name
        assert np.array_equal(a, b), name  # E23.16 / E16.9 hold every bit
        assert fb == (form or (6 if name == "SYM" else 1 if a.shape[0] == a.shape[1] else 2))
    # A file written sparse reads as dense when asked, and the other way round.
    assert isinstance(read_op4(path, ["RECT"], sparse=False)["RECT"][0], np.ndarray)
    assert sp.issparse(read_op4(path, ["DENSE"], sparse=True)["DENSE"][0])


def test_fixture_rewritten_equals_fixture(tmp_path, fixtures):
    src = read_op4(fixtures / "nastran" / "mat_t_s1.op4")
    for binary in (False, True):
        path = write_op4(tmp_path / f"s1_{binary}.op4", {k: v for k, v in src.items()},
                         binary=binary)
        back = read_op4(path)
        for name, (a, form) in src.items():
            assert back[name][1] == form
            assert np.array_equal(back[name][0].toarray(), a.toarray()), name


# ------------------------------------------------------------------------- models
def _beam_model():
    M, K, ids, x, dofs = beam_parts(8)
    return FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs, groups={"body": ids})


def _same(a: FEModel, b: FEModel, rtol=0.0):
    oa = np.lexsort((a.dofs[:, 1], a.dofs[:, 0]))
    ob = np.lexsort((b.dofs[:, 1], b.dofs[:, 0]))
    assert np.array_equal(a.dofs[oa], b.dofs[ob])
    assert abs(a.K[oa][:, oa] - b.K[ob][:, ob]).max() <= rtol * abs(a.K).max()
    assert abs(a.M[oa][:, oa] - b.M[ob][:, ob]).max() <= rtol * abs(a.M).max()
    # Coordinates pass through 16-column GRID* fields (11 digits).
    assert np.allclose(a.coords[a.node_rows(b.node_ids)], b.coords, rtol=1e-11, atol=1e-14)


@pytest.mark.parametrize("binary", [False, True], ids=["ascii", "binary"])
def test_model_round_trip_through_op4_and_bdf(tmp_path, binary):
    model = _beam_model()
    op4_path, bdf = op4.write(model, tmp_path / "beam.op4", binary=binary)
    assert bdf.name == "beam.bdf"
    mats = read_op4(op4_path)
    assert mats["KGG"][0].shape == (54, 54) and mats["KGG"][1] == 6
    back = op4.read([bdf, op4_path])
    _same(model, back)  # exact: 17 digits in ASCII, the bits in binary
    assert np.array_equal(back.groups["body"], model.groups["body"])
    # The generic Nastran family reader sends OP4 files here too.
    _same(model, nastran.read([op4_path, bdf]))


def test_swept_plane_through_gset_op4(tmp_path, fixtures):
    # A model with 3 of 6 components per grid and 4 condensed DOF: the g-set OP4 has zero
    # rows where the model has no DOF, which the bulk data's PS (and comments) explain.
    d = fixtures / "nastran"
    swept = nastran.read_nastran(d / "sol103_swept_plane.pch1", d / "sol103_swept_plane.bdf")
    op4_path, bdf = op4.write(swept, tmp_path / "plane.op4")
    assert read_op4(op4_path)["KGG"][0].shape == (90, 90)  # 15 grids × 6
    back = read_op4_model(op4_path, grids=bdf)
    _same(swept, back)
    assert sorted(back.admissible_rigid_motions()[1]) == ["rx", "ry", "tz"]
    assert sorted(map(tuple, back.metadata["condensed_dofs"])) == [(g, 4) for g in (1, 2, 3, 4)]


def test_node_table_forms(tmp_path):
    model = _beam_model()
    K, M, labels = op4.gset_matrices(model)
    path = write_op4(tmp_path / "kgg.op4", {"KGG": K, "MGG": M}, binary=True)
    ids, x = model.node_ids, model.coords
    tables = [(ids, x), np.column_stack([ids, x]), {int(i): p for i, p in zip(ids, x,
                                                                             strict=True)}]
    for grids in tables:
        back = read_op4_model(path, grids=grids)
        _same(model, back)
    # Names other than KGG/MGG, found as the file's one K<x>/M<x> pair.
    write_op4(tmp_path / "kxx.op4", {"KXX": K, "MXX": M, "PHI": np.eye(3)})
    _same(model, read_op4_model(tmp_path / "kxx.op4", grids=(ids, x)))
    with pytest.raises(ModelError, match="no stiffness matrix 'KZZ'"):
        read_op4_model(tmp_path / "kxx.op4", stiffness="KZZ", mass="MXX", grids=(ids, x))


def test_one_matrix_name_brings_its_partner(tmp_path):
    # A file with two g-set pairs told apart by their mass: MAA = 2·MGG and KAA = 3·KGG as
    # written (binary: the bits), so the model's total mass (its rigid x-translation mass,
    # Σ over the x-translation rows of M) is 1× or 2× the beam's, K's trace 1× or 3×.
    model = _beam_model()
    K, M, _ = op4.gset_matrices(model)
    path = write_op4(tmp_path / "two.op4", {"KGG": K, "MGG": M, "KAA": 3 * K, "MAA": 2 * M},
                     binary=True)
    grids = (model.node_ids, model.coords)
    tx = model.dofs[:, 1] == 1
    mass = model.M[tx][:, tx].sum()
    trace = model.K.diagonal().sum()

    def scales(m: FEModel) -> tuple[float, float]:
        t = m.dofs[:, 1] == 1
        return m.M[t][:, t].sum() / mass, m.K.diagonal().sum() / trace

    for kw, names, want in [
        ({}, ("KGG", "MGG"), (1.0, 1.0)),  # the defaults
        ({"stiffness": "KAA"}, ("KAA", "MAA"), (2.0, 3.0)),  # the partner, not MGG
        ({"mass": "maa"}, ("KAA", "MAA"), (2.0, 3.0)),  # any case
        ({"stiffness": "KAA", "mass": None}, ("KAA", "MAA"), (2.0, 3.0)),
        ({"stiffness": "KAA", "mass": "MGG"}, ("KAA", "MGG"), (1.0, 3.0)),  # both given
        ({"stiffness": "KGG", "mass": "MGG"}, ("KGG", "MGG"), (1.0, 1.0)),
    ]:
        back = read_op4_model(path, grids=grids, **kw)
        assert tuple(back.metadata["nastran_matrices"].values()) == names, kw
        assert scales(back) == pytest.approx(want, rel=1e-13), kw
    # A name with no leading K/M cannot name its partner: an error, not a silent default.
    write_op4(tmp_path / "stif.op4", {"STIF": K, "MASS": M})
    with pytest.raises(ModelError, match=r"stif\.op4: the stiffness matrix 'STIF' does not "
                                         r"start with K.*name it with mass=\.\.\."):
        read_op4_model(tmp_path / "stif.op4", stiffness="STIF", grids=grids)
    back = read_op4_model(tmp_path / "stif.op4", stiffness="STIF", mass="MASS", grids=grids)
    assert scales(back) == pytest.approx((1.0, 1.0), rel=1e-13)


def test_family_reader_names_the_files_it_does_not_use(tmp_path, fixtures):
    # op4.read takes one OP4 file and one deck; a DMIG punch (a second source of matrices)
    # or an f06 file beside them is an error naming the file, not dropped silently.
    model = _beam_model()
    op4_path, bdf = op4.write(model, tmp_path / "b.op4")
    pch = nastran.write(model, tmp_path / "n.pch")[0]
    f06 = fixtures / "nastran" / "sol103_swept_plane.f06"
    for extra, what in ((pch, "a DMIG punch"), (f06, "an f06 file")):
        with pytest.raises(ModelError, match=rf"{extra.name}: {what}, which the OP4 reader "
                                             r"does not use: it takes one OP4 file and one "
                                             r"bulk-data deck"):
            op4.read([op4_path, bdf, extra])
    _same(model, op4.read([op4_path, bdf]))


def test_free_free_frequencies_survive_op4(tmp_path):
    model = _beam_model()
    ref = sla.eigh(model.K.toarray(), model.M.toarray(), eigvals_only=True)
    op4_path, bdf = op4.write(model, tmp_path / "b.op4", binary=True)
    back = op4.read([op4_path, bdf])
    lam = sla.eigh(back.K.toarray(), back.M.toarray(), eigvals_only=True)
    assert lam[6:12] == pytest.approx(ref[6:12], rel=1e-12)


# ------------------------------------------------------------------- malformed input
def test_sizes_that_do_not_agree(fixtures):
    d = fixtures / "nastran"
    with pytest.raises(ModelError, match=r"KGG is 726×726 but sol103_swept_plane.bdf defines "
                                         r"15 grids, a g-set of 90 DOF"):
        read_op4_model(d / "testplate_kgg.op4", stiffness="KGG", mass="KGG",
                       grids=d / "sol103_swept_plane.bdf")
    with pytest.raises(ModelError, match="no stiffness/mass pair"):
        read_op4_model(d / "mat_t_s1.op4", stiffness=None, mass=None,
                       grids=d / "sol103_swept_plane.bdf")


def test_truncated_binary_is_an_error(tmp_path, fixtures):
    data = (fixtures / "nastran" / "testplate_kgg.op4").read_bytes()
    for cut in (len(data) - 30, len(data) - 24, len(data) // 2, 30):
        (tmp_path / "cut.op4").write_bytes(data[:cut])
        with pytest.raises(ModelError, match="truncated|runs past the end"):
            read_op4(tmp_path / "cut.op4")
    # A whole record dropped at the end (the closing record): still truncated.
    (tmp_path / "cut.op4").write_bytes(data[:-28])
    with pytest.raises(ModelError, match="ends before its closing record"):
        read_op4(tmp_path / "cut.op4")


def test_truncated_and_malformed_ascii(tmp_path, fixtures):
    lines = (fixtures / "nastran" / "testplate_kgg_ascii.op4").read_text().splitlines()
    (tmp_path / "cut.op4").write_text("\n".join(lines[:-2]) + "\n")  # no closing record
    with pytest.raises(ModelError, match="ends before its closing record"):
        read_op4(tmp_path / "cut.op4")
    (tmp_path / "cut.op4").write_text("\n".join(lines[:1000]) + "\n")  # mid-column
    with pytest.raises(ModelError, match="truncated"):
        read_op4(tmp_path / "cut.op4")
    bad = list(lines)
    bad[3] = bad[3][:16] + "  1.1153x687E+08"
    (tmp_path / "bad.op4").write_text("\n".join(bad) + "\n")
    with pytest.raises(ModelError, match=r"bad.op4 line 4: value 2: expected a real, got "
                                         r"'1.1153x687E\+08'"):
        read_op4(tmp_path / "bad.op4")
    bad = list(lines)
    bad[1] = "     900       0      25"  # column beyond NCOL = 726
    (tmp_path / "bad.op4").write_text("\n".join(bad) + "\n")
    with pytest.raises(ModelError, match="line 2: matrix KGG: column 900 outside 1..726"):
        read_op4(tmp_path / "bad.op4")
    (tmp_path / "bad.op4").write_text("not an op4 file\n")
    with pytest.raises(ModelError, match="not an OP4 matrix header"):
        read_op4(tmp_path / "bad.op4")


def test_writer_refuses_long_names(tmp_path):
    with pytest.raises(ModelError, match="1-8 characters"):
        write_op4(tmp_path / "x.op4", {"TOOLONGNAME": np.eye(2)})
    assert not (tmp_path / "x.op4").exists()
