"""Nastran DMIG punch, bulk data and f06 readers and the punch + bulk-data writer.

References: the test data (``tests/data/SOURCES.md`` and ``tests/data/acceptance/SOURCES.md``):
the swept-plane SOL 103 deck, punch and f06 (45 DOF, rigid mass 147.8180 kg, REAL EIGENVALUES
modes 4-10), the 5-grid ``test_case`` deck, punch and f06; the f06 tables themselves, parsed
here; hand calculations for the coordinate systems; and, for the writers, the model that was
written.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.spatial.transform import Rotation

from flexrocket.errors import ModelError
from flexrocket.fem.io import nastran
from flexrocket.fem.io.nastran import (
    DMIGMatrix,
    read_dmig,
    read_f06_eigenvalues,
    read_nastran,
    write_dmig,
)
from flexrocket.fem.io.nastran_bulk import read_bdf_grids
from flexrocket.fem.io.nastran_cards import fast_real, parse_real
from flexrocket.fem.model import FEModel
from test_femodel import beam_parts

# SOURCES.md, "nastran/sol103_swept_plane.*": f06 cycles of modes 4-10 (modes 1-3 rigid).
SWEPT_HZ = [1.339207, 3.406026, 5.610046, 10.88232, 11.05762, 16.00409, 23.21605]
SWEPT_RIGID_MASS = 147.8180


def finite_eigenvalues(model: FEModel, shift: float = -1.0) -> np.ndarray:
    """All finite ω² of K φ = ω² M φ, ascending, also for a singular (semi-definite) M:
    the eigenvalues μ = 1/(ω² − σ) of (K − σM)⁻¹ M, dropping μ ≈ 0 (infinite ω²)."""
    K, M = model.K.toarray(), model.M.toarray()
    mu = sla.eigvals(np.linalg.solve(K - shift * M, M))
    mu = mu[np.abs(mu) > 1e-10 * np.abs(mu).max()]
    return np.sort((shift + 1.0 / mu).real)


def hz(lam: np.ndarray) -> np.ndarray:
    return np.sqrt(np.abs(lam)) / (2 * np.pi)


@pytest.fixture(scope="module")
def swept(fixtures):
    d = fixtures / "nastran"
    return read_nastran(d / "sol103_swept_plane.pch1", d / "sol103_swept_plane.bdf")


# ------------------------------------------------------------------------- numbers
@pytest.mark.parametrize(
    ("text", "value"),
    [("1.5-3", 1.5e-3), ("-.5+2", -50.0), ("1.736458917D+05", 1.736458917e5),
     ("7.+10", 7e10), ("1.66667-6", 1.66667e-6), (".5", 0.5), ("3.", 3.0), ("1.0E5", 1e5),
     ("-1.0e-5", -1e-5), ("  2.5  ", 2.5), ("1.d-2", 1e-2), ("+4.-1", 0.4)],
)
def test_nastran_real_forms(text, value):
    assert parse_real(text) == pytest.approx(value, rel=1e-15)


@pytest.mark.parametrize("text", ["1.2.3", "nan", "inf", "", "E5", "1.5-", "abc", "1.0E",
                                  "1_5", "1_000.0", "1.5E1_0", "1.5D1_0"])
def test_nastran_real_rejects(text):
    # Python's float reads 1_5 as 15, 1.5E1_0 as 1.5e10: no Nastran real has an underscore,
    # and the bulk parser (`fast_real`, float first) refuses what `parse_real` refuses.
    with pytest.raises(ValueError):
        parse_real(text)
    with pytest.raises(ValueError):
        fast_real(text)


@pytest.mark.parametrize(
    ("text", "value"),
    [("1.5-3", 1.5e-3), ("-.5+2", -50.0), ("1.736458917D+05", 1.736458917e5), ("3.", 3.0),
     ("  2.5  ", 2.5), ("1.d-2", 1e-2), ("-1.0e-5", -1e-5)],
)
def test_fast_real_reads_the_forms_parse_real_reads(text, value):
    # The forms of test_nastran_real_forms (values by hand from the Nastran notation).
    assert fast_real(text) == pytest.approx(value, rel=1e-15)


# ------------------------------------------------------------------ swept-plane fixture
def test_swept_plane_punch_matrices(fixtures):
    # SOURCES: KAAX 186 stored entries, MAAX 178, VAX 45 DOF (grids 1-10, 12-16, comps
    # 3, 4, 5), form 6 upper triangle; full nonzeros K 327, M 315.
    mats = read_dmig(fixtures / "nastran" / "sol103_swept_plane.pch1")
    assert set(mats) == {"KAAX", "MAAX", "VAX"}
    k, m, vax = mats["KAAX"], mats["MAAX"], mats["VAX"]
    assert (k.form, m.form, vax.form) == (6, 6, 9)
    assert (k.ncol, m.ncol, vax.ncol) == (45, 45, 1)
    assert k.rows.shape[0] == 186 and m.rows.shape[0] == 178
    assert np.all(k.rows[:, 0] * 8 + k.rows[:, 1] <= k.cols[:, 0] * 8 + k.cols[:, 1])  # upper
    grids = [*range(1, 11), *range(12, 17)]
    expect = np.array([(g, c) for g in grids for c in (3, 4, 5)])
    assert np.array_equal(vax.dof_list(), expect)
    ks, labels = k.to_sparse(expect)
    ms, _ = m.to_sparse(expect)
    assert ks.nnz == 327 and ms.nnz == 315
    assert abs(ks - ks.T).max() == 0
    assert ks[0, 0] == pytest.approx(1.736458917e5, rel=1e-15)  # first card: 1 3 1 3
    assert ks[0, 2] == pytest.approx(-1.736458968e5, rel=1e-15)  # column (1,5), row (1,3)


def test_swept_plane_bulk_data(fixtures):
    bulk = read_bdf_grids(fixtures / "nastran" / "sol103_swept_plane.bdf")
    assert bulk.node_ids.tolist() == [*range(1, 11), *range(12, 17)]
    # GRID* 6 (large field): X1 = 1.60000002384186, X2 = 8.
    row = bulk.node_ids.tolist().index(6)
    assert bulk.coords[row] == pytest.approx([1.60000002384186, 8.0, 0.0], rel=1e-15)
    assert bulk.coords[0] == pytest.approx([-3.0, 0.0, 0.0])
    # GRDSET PS 126 on all 15 grids; SUPORT,10,345 (free field).
    assert bulk.ps_dofs.shape == (45, 2) and set(bulk.ps_dofs[:, 1]) == {1, 2, 6}
    assert bulk.suport_dofs.tolist() == [[10, 3], [10, 4], [10, 5]]
    assert bulk.element_kinds == {"CBAR": 14}
    assert bulk.groups["pid-1"].tolist() == bulk.node_ids.tolist()
    assert bulk.frames == {}


def test_swept_plane_model_rigid_mass_and_frequencies(swept, fixtures):
    # 45 DOF, 4 massless (component 4 of grids 1-4) condensed statically → 41.
    assert swept.n_dof == 41
    assert sorted(map(tuple, swept.metadata["condensed_dofs"])) == [(g, 4) for g in (1, 2, 3, 4)]
    basis, names = swept.admissible_rigid_motions()
    assert basis.shape[1] == 3 and sorted(names) == ["rx", "ry", "tz"]
    # Rigid-body mass in T3 (SOURCES: 147.8180 kg = 0.002 m² × 2800 kg/m³ × 26.396 m).
    r = swept.rigid_body_fields()[:, 2]
    assert r @ (swept.M @ r) == pytest.approx(SWEPT_RIGID_MASS, rel=1e-6)
    assert swept.element_kinds == {"CBAR": 14}
    # M stays singular after condensing the zero-diagonal DOF (rank 31 of 45, SOURCES): the
    # finite eigenvalues are 3 rigid (≈ 0) and then the f06 modes 4-10.
    lam = finite_eigenvalues(swept)
    assert lam.size == 31
    assert np.all(np.abs(lam[:3]) < 1e-5 * lam[3])
    f06 = read_f06_eigenvalues(fixtures / "nastran" / "sol103_swept_plane.f06")
    assert f06["mode"].tolist() == list(range(1, 11))
    assert f06["cycles"][3:] == pytest.approx(SWEPT_HZ, rel=1e-12)
    assert hz(lam[3:10]) == pytest.approx(SWEPT_HZ, rel=1e-6)
    assert lam[3:10] == pytest.approx(f06["eigenvalue"][3:], rel=1e-6)


def test_acceptance_test_case_against_its_f06(fixtures):
    d = fixtures / "acceptance" / "nastran"
    f06 = read_f06_eigenvalues(d / "test_case.f06")
    assert f06["mode"].tolist() == list(range(1, 11))
    assert f06["order"].tolist() == [7, 10, 9, 8, 6, 5, 4, 3, 2, 1]
    # The family reader tells the three files apart by content.
    model = nastran.read([d / "test_case.f06", d / "test_case.bdf", d / "test_case.pch1"])
    assert model.n_dof == 10  # 5 grids × (3, 4): GRDSET 1256
    assert sorted(set(model.dofs[:, 1])) == [3, 4]
    assert model.element_kinds == {"CBAR": 4, "CONM2": 1}
    basis, names = model.admissible_rigid_motions()
    assert sorted(names) == ["rx", "tz"]
    assert model.metadata["nastran_suport_dofs"].tolist() == [[3, 3], [3, 4]]
    assert model.metadata["nastran_f06_eigenvalues"]["cycles"] == f06["cycles"].tolist()
    # Grids along y at −2 … 2 m.
    assert model.coords[np.argsort(model.node_ids), 1] == pytest.approx([-2, -1, 0, 1, 2])
    lam = sla.eigh(model.K.toarray(), model.M.toarray(), eigvals_only=True)
    assert np.all(np.abs(lam[:2]) < 1e-6 * lam[2])
    assert lam[2:] == pytest.approx(f06["eigenvalue"][2:], rel=1e-6)
    assert hz(lam[2:]) == pytest.approx(f06["cycles"][2:], rel=1e-6)
    # Rigid mass in T3: 5 m of 0.1 × 0.1 m aluminium bar (2700 kg/m³, 4 m long) + 1080 kg.
    r = model.rigid_body_fields()[:, 2]
    assert r @ (model.M @ r) == pytest.approx(2700 * 0.01 * 4.0 + 1080.0, rel=1e-6)


def test_sniff_tells_the_files_apart(fixtures):
    d = fixtures / "nastran"
    assert nastran.sniff(d / "sol103_swept_plane.pch1") == "nastran-dmig"
    assert nastran.sniff(d / "sol103_swept_plane.bdf") == "nastran-bdf"
    assert nastran.sniff(d / "sol103_swept_plane.f06") == "nastran-f06"
    assert nastran.sniff(d / "testplate_kgg.op4") is None
    assert nastran.sniff(d / "testplate_kgg_ascii.op4") is None
    assert nastran.sniff(d / "LICENSE-pyNastran.txt") is None


# --------------------------------------------------------------- hand-written decks
def card8(*fields) -> str:
    """A small-field line: field 1 left-aligned, the others right-aligned in 8 columns."""
    return (f"{fields[0]:<8}" + "".join(f"{f:>8}" for f in fields[1:])).rstrip()


def card16(head, *fields) -> str:
    """A large-field line: 8 columns of name (or ``*``), then 16-column fields."""
    return (f"{head:<8}" + "".join(f"{f:>16}" for f in fields)).rstrip()


# Three grids on the x axis with ux only: springs k1 = 1.5e3 (1-2) and k2 = 2.5e3 (2-3),
# lumped masses 2, 3 and 4 kg. Reals in Nastran's compact forms. Line numbers (1-based):
# 2 KAAX header, 3-7 its columns, 8 MAAX header, 9-11 its columns.
SMALL_FIELD_LINES = [
    "$ small-field DMIG, compact reals",
    card8("DMIG", "KAAX", "0", "6", "2", "0", "", "", "3"),
    card8("DMIG", "KAAX", "1", "1", "", "1", "1", "1.5+3"),
    card8("DMIG", "KAAX", "2", "1", "", "1", "1", "-1.5+3"),
    card8("", "2", "1", "4.0D+3"),
    card8("DMIG", "KAAX", "3", "1", "", "2", "1", "-2500."),
    card8("", "3", "1", ".25+4"),
    card8("DMIG", "MAAX", "0", "6", "2", "0", "", "", "3"),
    card8("DMIG", "MAAX", "1", "1", "", "1", "1", "2."),
    card8("DMIG", "MAAX", "2", "1", "", "2", "1", ".3+1"),
    card8("DMIG", "MAAX", "3", "1", "", "3", "1", "4.0E0"),
]
SMALL_FIELD_PUNCH = "\n".join(SMALL_FIELD_LINES) + "\n"

FREE_FIELD_PUNCH = """\
DMIG,KAAX,0,6,2,0,,,3
DMIG,KAAX,1,1,,1,1,1.5+3
DMIG,KAAX,2,1,,1,1,-1.5+3,,+
+,2,1,4.0D+3
DMIG,KAAX,3,1,,2,1,-2500.,,+
+,3,1,.25+4
DMIG,MAAX,0,6,2,0,,,3
DMIG,MAAX,1,1,,1,1,2.
DMIG,MAAX,2,1,,2,1,.3+1
DMIG,MAAX,3,1,,3,1,4.0E0
"""

# The grids in small, free and large field.
LINE_DECK = "\n".join([
    "SOL 103", "CEND", "BEGIN BULK",
    card8("GRID", "1", "", "0.", "0.", "0.", "", "23456"),
    "GRID,2,,-1.,0.,0.,,23456",
    card16("GRID*", "3", "", "-2.0", "0."),
    card16("*", "0.", "", "23456"),
    "ENDDATA",
]) + "\n"


def _spring_model_expectation():
    K = np.array([[1.5e3, -1.5e3, 0], [-1.5e3, 4e3, -2.5e3], [0, -2.5e3, 2.5e3]])
    return K, np.diag([2.0, 3.0, 4.0])


@pytest.mark.parametrize("punch", [SMALL_FIELD_PUNCH, FREE_FIELD_PUNCH],
                         ids=["small-field", "free-field"])
def test_small_and_free_field_dmig(tmp_path, punch):
    (tmp_path / "k.pch").write_text(punch)
    (tmp_path / "deck.bdf").write_text(LINE_DECK)
    mats = read_dmig(tmp_path / "k.pch")
    K_ref, M_ref = _spring_model_expectation()
    k, _ = mats["KAAX"].to_sparse()
    assert np.array_equal(k.toarray(), K_ref)
    model = read_nastran(tmp_path / "k.pch", tmp_path / "deck.bdf")
    order = np.argsort(model.dofs[:, 0])
    assert model.dofs[order].tolist() == [[1, 1], [2, 1], [3, 1]]
    assert np.array_equal(model.K.toarray()[np.ix_(order, order)], K_ref)
    assert np.array_equal(model.M.toarray()[np.ix_(order, order)], M_ref)
    assert model.coords[np.argsort(model.node_ids)][:, 0].tolist() == [0.0, -1.0, -2.0]
    assert model.admissible_rigid_motions()[1] == ["tx", "rx"]  # points on x spin about it


def test_coordinate_systems_chain_and_curvilinear(tmp_path):
    # CORD2R 5: origin (1, 2, 3), z along basic x, xz plane through (1, 3, 3):
    #   e_x5 = basic y, e_y5 = basic z, e_z5 = basic x.
    # CORD2C 6 is defined in 5 (RID chain): A, B, C in 5 give the same axes, cylindrical.
    # CORD2S 8 in basic: origin 0, axes = basic.
    # CORD1R 9 from grids 10 (origin), 11 (on z), 12 (in xz).
    deck = """\
BEGIN BULK
CORD2R         5       0      1.      2.      3.      2.      2.      3.
              1.      3.      3.
CORD2C,6,5,0.,0.,0.,0.,0.,1.
,1.,0.,0.
CORD2S         8              0.      0.      0.      0.      0.      1.
              1.      0.      0.
CORD1R         9      10      11      12
GRID           1       5      1.      2.      3.
GRID           2       6      2.     90.      .5       6
GRID           3       8      2.     90.     90.       8
GRID          10       0      0.      0.      5.
GRID          11       0      0.      0.      6.
GRID          12       5      0.      0.      0.
GRID          13       9      1.      0.      0.       9
ENDDATA
"""
    (tmp_path / "deck.bdf").write_text(deck)
    bulk = read_bdf_grids(tmp_path / "deck.bdf")
    xyz = dict(zip(bulk.node_ids.tolist(), bulk.coords, strict=True))
    # grid 1: (1,2,3) + 1·e_x5 + 2·e_y5 + 3·e_z5 = (1,2,3) + (0,1,0) + (0,0,2) + (3,0,0)
    assert xyz[1] == pytest.approx([4.0, 3.0, 5.0], abs=1e-14)
    # grid 2: r = 2, θ = 90°, z = 0.5 → (0, 2, 0.5) in 5 → (1,2,3) + 2·e_y5 + 0.5·e_z5
    assert xyz[2] == pytest.approx([1.5, 2.0, 5.0], abs=1e-14)
    # grid 3: r = 2, θ = 90° from z, φ = 90° from x → (0, 2, 0)
    assert xyz[3] == pytest.approx([0.0, 2.0, 0.0], abs=1e-14)
    # grid 12 = origin of 5 = (1, 2, 3); CORD1R 9: origin (0,0,5), z = +z, x toward (1,2,−2)
    assert xyz[12] == pytest.approx([1.0, 2.0, 3.0], abs=1e-14)
    ex9 = np.array([1.0, 2.0, 0.0]) / np.sqrt(5.0)
    assert xyz[13] == pytest.approx(np.array([0, 0, 5.0]) + ex9, abs=1e-14)
    # Frames: CD 6 at grid 2 (θ = 90°): e_r = e_y5 = z, e_θ = −e_x5 = −y, e_z = e_z5 = x.
    assert bulk.frames[2] == pytest.approx(np.array([[0, 0, 1], [0, -1, 0], [1, 0, 0]]).T,
                                           abs=1e-14)
    # CD 8 at grid 3 (θ = φ = 90°): e_r = y, e_θ = (cos θ cos φ, cos θ sin φ, −sin θ) = −z,
    # e_φ = (−sin φ, cos φ, 0) = −x.
    assert bulk.frames[3] == pytest.approx(np.array([[0, 1, 0], [0, 0, -1], [-1, 0, 0]]).T,
                                           abs=1e-14)
    assert bulk.frames[13] == pytest.approx(bulk.coord_systems[9].axes, abs=1e-15)
    assert set(bulk.frames) == {2, 3, 13}
    # Coordinates back and forth.
    c6 = bulk.coord_systems[6]
    assert c6.from_basic(xyz[2]) == pytest.approx([2.0, 90.0, 0.5], abs=1e-12)


def free_field_dmig(name: str, A, dofs) -> list[str]:
    """Form-6 DMIG cards in free field at full precision (upper triangle by column), one
    entry (G, C, A of fields 2-4; 5-9 blank) per continuation line."""
    A = sp.csc_matrix(sp.triu(A))
    lines = [f"DMIG,{name},0,6,2,0,,,{dofs.shape[0]}"]
    for j in range(A.shape[1]):
        rows = A.indices[A.indptr[j]:A.indptr[j + 1]]
        vals = A.data[A.indptr[j]:A.indptr[j + 1]]
        lines.append(f"DMIG,{name},{dofs[j, 0]},{dofs[j, 1]}")
        lines += [f"+,{dofs[i, 0]},{dofs[i, 1]},{float(v)!r}" for i, v in zip(rows, vals,
                                                                           strict=True)]
    return lines


def _beam_dmig_deck(tmp_path, frames_local, cords: str, cp_cd, to_local):
    """Write the beam's M and K in nodal frames ``frames_local`` (node → 3×3 columns = the
    local axes in basic) and GRID cards with the given CP/CD; return the reference.

    The DMIG is free field at full precision: at a 16-column field's 11 digits, rounding of
    the rotated entries alone leaves K·R at 3e-7 of a row's scale (10 digits, as Nastran
    punches: 8e-6), above what the model's rigid-motion check accepts."""
    M, K, ids, x, dofs = beam_parts(6)
    blocks = [sp.block_diag([frames_local[int(i)]] * 2) for i in ids]
    T = sp.block_diag(blocks).tocsr()  # u_basic = T u_local
    punch = free_field_dmig("KAAX", T.T @ K @ T, dofs) + free_field_dmig("MAAX", T.T @ M @ T,
                                                                        dofs)
    (tmp_path / "beam.pch").write_text("\n".join(punch) + "\n")
    lines = ["BEGIN BULK", cords]
    for i, p in zip(ids, x, strict=True):
        cp, cd = cp_cd
        q = to_local(p)
        lines.append(f"GRID,{i},{cp},{float(q[0])!r},{float(q[1])!r},{float(q[2])!r},{cd}")
    lines.append("ENDDATA")
    (tmp_path / "beam.bdf").write_text("\n".join(lines) + "\n")
    return M, K, ids, x, dofs


def _assert_same_model(model, M, K, ids, x, dofs, rtol=1e-10):
    order = np.lexsort((model.dofs[:, 1], model.dofs[:, 0]))
    assert np.array_equal(model.dofs[order], dofs)
    assert abs(model.K[order][:, order] - K).max() <= rtol * abs(K).max()
    assert abs(model.M[order][:, order] - M).max() <= rtol * abs(M).max()
    rows = model.node_rows(ids)
    assert np.allclose(model.coords[rows], x, rtol=0, atol=1e-12)


def test_beam_in_rotated_cord2r_frame_reads_back_to_basic(tmp_path):
    lam = Rotation.from_euler("zyx", [30, -20, 65], degrees=True).as_matrix()
    o = np.array([0.3, -0.2, 1.1])
    a, b, c = o, o + lam[:, 2], o + lam[:, 0]
    cord = "CORD2R,7,0," + ",".join(repr(float(v)) for v in (*a, *b)) + ",\n," + ",".join(
        repr(float(v)) for v in c)
    ref = _beam_dmig_deck(tmp_path, {i: lam for i in range(1, 8)}, cord, (7, 7),
                          lambda p: lam.T @ (p - o))
    model = read_nastran(tmp_path / "beam.pch", tmp_path / "beam.bdf")
    _assert_same_model(model, *ref)
    assert model.admissible_rigid_motions()[0].shape[1] == 6


def test_beam_in_cylindrical_cd_frames_reads_back_to_basic(tmp_path):
    # Cylinder axis = basic z through (−1.5, −1, 0): each beam node has its own θ, so its own
    # frame (e_r, e_θ, e_z), by hand.
    c0 = np.array([-1.5, -1.0, 0.0])
    _, _, ids, x, _ = beam_parts(6)
    frames = {}
    for i, p in zip(ids, x, strict=True):
        t = np.arctan2(p[1] - c0[1], p[0] - c0[0])
        frames[int(i)] = np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0],
                                   [0, 0, 1.0]])
    cord = f"CORD2C,3,0,{c0[0]},{c0[1]},0.,{c0[0]},{c0[1]},1.\n,{c0[0] + 1},{c0[1]},0."
    ref = _beam_dmig_deck(tmp_path, frames, cord, (0, 3), lambda p: p)
    model = read_nastran(tmp_path / "beam.pch", tmp_path / "beam.bdf")
    _assert_same_model(model, *ref)


def test_include_and_selected_spc_set(tmp_path):
    # The case control picks SPC 2 (through SPCADD 2 = 11 + 12); SPC 99 is not selected.
    (tmp_path / "grids.inc").write_text(
        "GRID,1,,0.,0.,0.,,23456\nGRID,2,,-1.,0.,0.,,23456\nGRID,3,,-2.,0.,0.,,23456\n"
        "GRID,4,,-3.,0.,0.,,23456\n")
    (tmp_path / "deck.bdf").write_text(
        "SOL 103\nCEND\nSUBCASE 1\n  SPC = 2\nBEGIN BULK\nINCLUDE 'grids.inc'\n"
        "SPCADD,2,11,12\nSPC1,11,1,4\nSPC,99,1,1\nENDDATA\n")
    bulk = read_bdf_grids(tmp_path / "deck.bdf")
    assert bulk.node_ids.tolist() == [1, 2, 3, 4]
    assert bulk.spc_dofs.tolist() == [[4, 1]]
    # Grid 4's ux is held: the punch's entries on it are dropped; a clamped chain has no
    # rigid motion left.
    k = np.array([[1, -1, 0, 0], [-1, 2, -1, 0], [0, -1, 2, -1], [0, 0, -1, 1.0]]) * 1e3
    dofs = np.array([[1, 1], [2, 1], [3, 1], [4, 1]])
    write_dmig(tmp_path / "m.pch", [DMIGMatrix.from_matrix("KGG", k, dofs),
                                    DMIGMatrix.from_matrix("MGG", np.eye(4), dofs)])
    model = read_nastran(tmp_path / "m.pch", tmp_path / "deck.bdf")
    assert model.dofs.tolist() == [[1, 1], [2, 1], [3, 1]]
    # Held: PS 23 (translations) of the grids that keep DOF — not PS 456, as they have no
    # rotations —, and all of grid 4, whose translations are all held (clamped).
    held = [[g, c] for g in (1, 2, 3) for c in (2, 3)] + [[4, c] for c in range(1, 7)]
    assert model.metadata["constrained_dofs"].tolist() == held
    assert 4 in model.node_ids  # a clamped grid stays, and holds the chain
    assert model.admissible_rigid_motions()[0].shape[1] == 0


# ----------------------------------------------------------------------- round trips
def test_beam_model_round_trip(tmp_path):
    M, K, ids, x, dofs = beam_parts(8)
    model = FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs,
                    groups={"body": ids, "tip": ids[-2:], "none": ids[:0], "Spitze (µ)": ids[:1]})
    punch, bdf = nastran.write(model, tmp_path / "out" / "beam.pch")
    assert (punch.name, bdf.name) == ("beam.pch", "beam.bdf")
    assert nastran.sniff(punch) == "nastran-dmig" and nastran.sniff(bdf) == "nastran-bdf"
    back = nastran.read([bdf, punch])
    _assert_same_model(back, M, K, ids, x, dofs, rtol=1e-10)
    assert set(back.groups) == {"body", "tip", "none", "Spitze (µ)"}
    assert np.array_equal(back.groups["tip"], ids[-2:]) and back.groups["none"].size == 0
    assert "constrained_dofs" not in back.metadata
    # No temporary files are left behind.
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["beam.bdf", "beam.pch"]


def test_swept_plane_round_trip_keeps_condensed_and_held_dof(swept, tmp_path):
    paths = nastran.write(swept, tmp_path / "plane.bdf")
    assert [p.suffix for p in paths] == [".pch", ".bdf"]
    back = nastran.read(paths)
    order_a = np.lexsort((swept.dofs[:, 1], swept.dofs[:, 0]))
    order_b = np.lexsort((back.dofs[:, 1], back.dofs[:, 0]))
    assert np.array_equal(swept.dofs[order_a], back.dofs[order_b])
    dk = back.K[order_b][:, order_b] - swept.K[order_a][:, order_a]
    assert abs(dk).max() <= 1e-10 * abs(swept.K).max()
    assert sorted(map(tuple, back.metadata["condensed_dofs"])) == [(g, 4) for g in (1, 2, 3, 4)]
    assert sorted(back.admissible_rigid_motions()[1]) == ["rx", "ry", "tz"]
    assert hz(finite_eigenvalues(back)[3:10]) == pytest.approx(SWEPT_HZ, rel=1e-6)


def test_meshed_vehicle_round_trip(tmp_path):
    from flexrocket.casefile.vehicle import load_vehicle
    from flexrocket.fem.mesher import mesh_vehicle

    root = Path(__file__).resolve().parents[1]
    model = mesh_vehicle(load_vehicle(root / "examples" / "sounding_rocket.toml"))
    paths = nastran.write(model, tmp_path / "vehicle.pch")
    back = nastran.read(paths)
    o1 = np.lexsort((model.dofs[:, 1], model.dofs[:, 0]))
    o2 = np.lexsort((back.dofs[:, 1], back.dofs[:, 0]))
    assert np.array_equal(model.dofs[o1], back.dofs[o2])
    assert abs(back.K[o2][:, o2] - model.K[o1][:, o1]).max() <= 1e-10 * abs(model.K).max()
    assert abs(back.M[o2][:, o2] - model.M[o1][:, o1]).max() <= 1e-10 * abs(model.M).max()
    assert {g: v.tolist() for g, v in back.groups.items()} == {
        g: v.tolist() for g, v in model.groups.items()}
    assert back.mass_properties().mass == pytest.approx(model.mass_properties().mass, rel=1e-10)
    assert back.admissible_rigid_motions()[0].shape[1] == 6


# ------------------------------------------------------------------- malformed input
GOOD_GRIDS = "BEGIN BULK\nGRID,1,,0.,0.,0.,,23456\nGRID,2,,-1.,0.,0.,,23456\n" \
             "GRID,3,,-2.,0.,0.,,23456\nENDDATA\n"


def test_malformed_grid_field_names_file_line_and_field(tmp_path):
    deck = "BEGIN BULK\n" + "$ comment\n" * 55 + card8("GRID", "12", "", "1.2.3", "0.", "0.") \
        + "\nENDDATA\n"
    (tmp_path / "deck.bdf").write_text(deck)
    with pytest.raises(ModelError) as err:
        read_bdf_grids(tmp_path / "deck.bdf")
    assert str(err.value) == (
        "deck.bdf line 57: GRID 12 field 4 (X1): expected a real, got '1.2.3'")


@pytest.mark.parametrize(
    ("deck", "match"),
    [
        ("GRID,1,,0.,0.,0.\nGRID,1,,1.,0.,0.\n", "GRID 1 defined twice"),
        ("GRID,1,4,0.,0.,0.\n", r"line 1: GRID 1 field 3: coordinate system 4 is not defined"),
        ("CORD2R,1,2,0.,0.,0.,0.,0.,1.\n,1.,0.,0.\nCORD2R,2,1,0.,0.,0.,0.,0.,1.\n,1.,0.,0.\n",
         "defined in a loop"),
        ("CORD2R,1,0,0.,0.,0.,0.,0.,1.\n,0.,0.,5.\n", "point C lies on the z axis"),
        ("GRID,1,,0.,0.,0.,,127\n", r"GRID 1 field 8 \(PS\): expected component digits"),
        ("GRID,x1,,0.,0.,0.\n", r"GRID x1 field 2 \(ID\): expected an integer, got 'x1'"),
        ("+,1.,2.\n", "continuation line with no card"),
        ("SOL 103\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.\n", "without ENDDATA"),
        ("SOL 103\nCEND\nGRID,1,,0.,0.,0.\n", "no BEGIN BULK"),
        ("GRID,1,,0.,0.,0.\nGRID,2,,1.,0.", "ends in the middle of a line"),
        ("INCLUDE 'nowhere.bdf'\n", "INCLUDE file .*nowhere.bdf not found"),
    ],
)
def test_malformed_bulk_data(tmp_path, deck, match):
    (tmp_path / "deck.bdf").write_text(deck)
    with pytest.raises(ModelError, match=match):
        read_bdf_grids(tmp_path / "deck.bdf")


def _edit(lines: list[str], k: int, new: str | None) -> str:
    """The punch with line ``k`` (1-based) replaced (None: removed)."""
    out = list(lines)
    if new is None:
        del out[k - 1]
    else:
        out[k - 1] = new
    return "\n".join(out) + "\n"


L = SMALL_FIELD_LINES


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (_edit(L, 5, card8("", "2", "1", "4.0Q+3")),
         r"^k.pch line 5: DMIG KAAX field 4 \(A\): expected a real, got '4.0Q\+3'$"),
        (_edit(L, 6, card8("DMIG", "KAAX", "3", "9", "", "2", "1", "-2500.")),
         r"line 6: DMIG KAAX field 4 \(CJ\): expected a component 0-6, got '9'"),
        (_edit(L, 6, card8("DMIG", "KAAX", "3", "1", "", "2", "1", "-2500.", "1.")),
         r"line 6: DMIG KAAX field 9 \(B\): expected a blank \(the matrix is real\)"),
        (_edit(L, 2, card8("DMIG", "KAAX", "0", "7", "2", "0", "", "", "3")),
         r"line 2: DMIG KAAX field 4 \(IFO\): expected form 1, 2, 6 or 9, got '7'"),
        # Cut at a line boundary: the last KAAX column is gone.
        ("\n".join(L[:5] + L[7:]) + "\n", "the header says 3 columns but 2 were read"),
        # Cut in the middle of a line.
        (SMALL_FIELD_PUNCH[:-9], "ends in the middle of a line"),
        (_edit(L, 11, card8("DMIG", "MAAX", "2", "1", "", "2", "1", "3.")),
         r"entry \(row \(2, 1\), column \(2, 1\)\) is given twice \(lines 10 and 11\)"),
        (_edit(L, 2, None), "line 2: DMIG KAAX column card before its header card"),
        (_edit(L, 8, card8("DMIG", "MAAX", "0", "6", "2", "0", "", "", "2")),
         "MAAX.* where the header says NCOL = 2"),
    ],
)
def test_malformed_dmig(tmp_path, text, match):
    (tmp_path / "k.pch").write_text(text)
    (tmp_path / "deck.bdf").write_text(GOOD_GRIDS)
    with pytest.raises(ModelError, match=match):
        read_nastran(tmp_path / "k.pch", tmp_path / "deck.bdf")


def test_missing_grids_and_matrix_names(tmp_path):
    (tmp_path / "k.pch").write_text(SMALL_FIELD_PUNCH)
    (tmp_path / "two.bdf").write_text("BEGIN BULK\nGRID,1,,0.,0.,0.,,23456\n"
                                      "GRID,2,,-1.,0.,0.,,23456\nENDDATA\n")
    with pytest.raises(ModelError, match=r"DOF on grid\(s\) \[3\] that two.bdf does not"):
        read_nastran(tmp_path / "k.pch", tmp_path / "two.bdf")
    (tmp_path / "deck.bdf").write_text(GOOD_GRIDS)
    with pytest.raises(ModelError, match="no stiffness matrix 'KGG'; the file has KAAX, MAAX"):
        read_nastran(tmp_path / "k.pch", tmp_path / "deck.bdf", stiffness="KGG")
    with pytest.raises(ModelError, match="no GRID cards"):
        read_nastran(tmp_path / "k.pch")
    with pytest.raises(ModelError, match="no file with matrices"):
        nastran.read([tmp_path / "deck.bdf"])


def test_truncated_mass_matrix_warns(tmp_path):
    # A mass matrix that stops before the last translation DOF (file cut between cards).
    cut = "\n".join(SMALL_FIELD_LINES[:-1]) + "\n"
    (tmp_path / "k.pch").write_text(cut)
    (tmp_path / "deck.bdf").write_text(GOOD_GRIDS)
    with pytest.warns(UserWarning, match="truncated file"):
        model = read_nastran(tmp_path / "k.pch", tmp_path / "deck.bdf")
    assert model.metadata["condensed_dofs"].tolist() == [[3, 1]]


def test_complex_and_rectangular_dmig(tmp_path):
    # TIN 3 (complex) form 1, real/imaginary and POLAR = 1 (amplitude, phase in degrees);
    # form 2 rectangular over grid labels.
    (tmp_path / "c.pch").write_text("\n".join([
        card8("DMIG", "CRI", "0", "1", "3", "0"),
        card8("DMIG", "CRI", "1", "3", "", "1", "3", "1.5", "-2."),
        card8("", "2", "1", "3.-1"),
        card8("DMIG", "CPOL", "0", "1", "3", "0", "1"),
        card8("DMIG", "CPOL", "1", "3", "", "1", "3", "2.", "90."),
        card8("DMIG", "RECT", "0", "2", "2", "0"),
        card8("DMIG", "RECT", "7", "2", "", "1", "3", "4."),
        card8("", "5", "1", "6."),
    ]) + "\n")
    mats = read_dmig(tmp_path / "c.pch")
    a, labels = mats["CRI"].to_sparse()
    assert labels.tolist() == [[1, 3], [2, 1]]
    assert a[0, 0] == 1.5 - 2j and a[1, 0] == 0.3 + 0j
    b, _ = mats["CPOL"].to_sparse()
    assert b[0, 0] == pytest.approx(2j, abs=1e-15)
    r, rows, cols = mats["RECT"].to_rectangular()
    assert rows.tolist() == [[1, 3], [5, 1]] and cols.tolist() == [[7, 2]]
    assert r.toarray().ravel().tolist() == [4.0, 6.0]
    with pytest.raises(ModelError, match="rectangular"):
        mats["RECT"].to_sparse()
    (tmp_path / "g.bdf").write_text("GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\n")
    with pytest.raises(ModelError, match="CRI is complex"):
        read_nastran(tmp_path / "c.pch", tmp_path / "g.bdf", stiffness="CRI", mass="CPOL")


def test_clamped_nodes_round_trip(tmp_path):
    # A model whose node 1 was clamped by penalty diagonals keeps node 1 (held) and no rigid
    # motion; the written bulk data holds it with PS 123456 and reads back the same.
    from flexrocket.fem.io.common import MatrixTriplets, build_model

    M, K, ids, x, dofs = beam_parts(8)
    K = K.tolil()
    for i in range(6):
        K[i, i] = 1e36
    upper = [sp.triu(sp.csr_matrix(A)).tocoo() for A in (M, K)]
    tm, tk = (MatrixTriplets(dofs[c.row], dofs[c.col], c.data) for c in upper)
    model = build_model(M=tm, K=tk, node_ids=ids, coords=x)
    assert model.admissible_rigid_motions()[0].shape[1] == 0
    back = nastran.read(nastran.write(model, tmp_path / "c.pch"))
    assert back.n_dof == model.n_dof == 48 and 1 in back.node_ids
    assert back.metadata["constrained_dofs"].tolist() == [[1, c] for c in range(1, 7)]
    assert back.admissible_rigid_motions()[0].shape[1] == 0
    assert abs(back.K - model.K).max() <= 1e-10 * abs(model.K).max()


def test_f06_without_table(tmp_path):
    (tmp_path / "x.f06").write_text("1    N A S T R A N\n nothing here\n")
    with pytest.raises(ModelError, match="no REAL EIGENVALUES table"):
        read_f06_eigenvalues(tmp_path / "x.f06")
