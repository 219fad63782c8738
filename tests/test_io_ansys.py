"""ANSYS readers and writers: HBMAT, the binary FULL file and the CDB archive.

References: ``tests/data/SOURCES.md`` ("ansys/sparse.full") and
``tests/data/acceptance/SOURCES.md`` ("ansys/file.full", "ansys/HexBeam.cdb"); for
file.full's frequencies, pymapdl-reader's README ("Loading and Solving a FULL file": 1283.200,
1283.200, 5781.975, 6919.399 Hz); for round trips, the model itself.
"""

from __future__ import annotations

import sys
import warnings

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.spatial.transform import Rotation

from flexrocket.errors import ModelError
from flexrocket.fem.io import ansys, ansys_cdb, ansys_format, ansys_full, ansys_hb
from flexrocket.fem.io import matrix_market as mmio
from flexrocket.fem.modal import free_free_modes
from flexrocket.fem.model import FEModel, rigid_body_fields
from test_femodel import beam_parts
from test_io_matrix_market import assert_same_model, by_label

ROTOR_NODES = ("exudyn-rotor", "rotorAnsysNodalCoordinates.txt")


@pytest.fixture(scope="module")
def beam():
    M, K, ids, x, dofs = beam_parts(6)
    return FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs,
                   groups={"body": ids, "tail": ids[-3:]})


def hexbeam(fixtures):
    return fixtures / "acceptance" / "ansys"


# ----------------------------------------------------------------------------- FULL
def test_sparse_full_rotor_matches_sources(fixtures):
    # SOURCES.md, ansys/sparse.full: neqn 345, 115 nodes × UX UY UZ, no constraints; stored
    # terms K 7002, M 2883; full nonzeros K 13659, M 5421; trace(M) 69.30315293, ΣM 233.8981411.
    fm = ansys_full.read_full_matrices(fixtures / "ansys" / "sparse.full")
    assert fm.neqn == 345 and np.unique(fm.dofs[:, 0]).size == 115
    assert set(fm.dofs[:, 1].tolist()) == {1, 2, 3} and not fm.constrained.any()
    assert (fm.header["ntermK"], fm.header["ntermM"]) == (7002, 2883)
    assert (fm.K.nnz, fm.M.nnz) == (13659, 5421)
    assert fm.M.diagonal().sum() == pytest.approx(69.30315293, rel=1e-9)
    assert fm.M.sum() == pytest.approx(233.8981411, rel=1e-9)
    assert fm.version == "20.1" and fm.units == "MKS"
    # Rigid mass 77.96605 kg; frequencies 116.733109, 116.733109, 230.605367 Hz after 6 rigid.
    model = ansys_full.read_full(fixtures / "ansys" / "sparse.full",
                            nodes=fixtures.joinpath(*ROTOR_NODES))
    assert model.mass_properties().mass == pytest.approx(77.96605, rel=1e-6)
    res = free_free_modes(model, 3, identify=False)
    assert res.n_rigid == 6
    assert res.frequencies_hz[6:9] == pytest.approx([116.733109, 116.733109, 230.605367],
                                                    abs=2e-6)


def test_full_needs_coordinates(fixtures):
    path = fixtures / "ansys" / "sparse.full"
    with pytest.raises(ModelError, match=r"sparse\.full: a FULL file holds no node coordinates"):
        ansys_full.read_full(path)
    with pytest.raises(ModelError, match="coordinates"):
        ansys.read([path])


def test_hexbeam_full_and_cdb_pair(fixtures):
    # acceptance/SOURCES.md: file.full 321 nodes, 963 equations, 63 constrained DOF (21 fixed
    # nodes); HexBeam.cdb 321 nodes, 40 SOLID186, EX=7e10, NUXY=0.35, DENS=2700.
    d = hexbeam(fixtures)
    with pytest.warns(UserWarning, match="density"):  # see test_hexbeam_mass_is_not_cdb_mass
        model = ansys.read([d / "HexBeam.cdb", d / "file.full"])
    assert model.n_nodes == 321 and model.n_dof == 963 - 63
    held = model.metadata["constrained_dofs"]
    assert held.shape == (63, 2) and np.unique(held[:, 0]).size == 21
    assert model.admissible_rigid_motions()[0].shape[1] == 0  # clamped: no rigid motion left
    assert model.element_kinds == {"SOLID186": 40}
    assert model.metadata["materials"] == {1: {"EX": 7e10, "NUXY": 0.35, "DENS": 2700.0}}
    assert set(model.groups) == {"NCOMP2", "NODE_SELECTION"}
    assert set(range(1, 22)) <= set(model.groups["NCOMP2"].tolist())  # "1 -21": a range
    # pymapdl-reader README: 1283.200, 1283.200, 5781.975, 6919.399 Hz for this file.
    with pytest.warns(UserWarning, match="constrained model"):
        res = free_free_modes(model, 4, identify=False)
    assert res.n_rigid == 0
    assert res.frequencies_hz[:4] == pytest.approx([1283.200, 1283.200, 5781.975, 6919.399],
                                                   abs=1e-3)


def test_hexbeam_geometry_fits_the_full_stiffness(fixtures):
    # The pair is the same mesh: away from the clamp, K (from the FULL file) annihilates the
    # rigid motions of the CDB geometry; equations pair with nodes by label.
    d = hexbeam(fixtures)
    fm = ansys_full.read_full_matrices(d / "file.full")
    cdb = ansys_cdb.read_cdb(d / "HexBeam.cdb")
    clamped = set(fm.constrained_dofs[:, 0].tolist())
    near = {n for _, _, nodes in cdb.elements.values() if clamped & set(nodes.tolist())
            for n in nodes.tolist()}
    rows = np.nonzero(~np.isin(fm.dofs[:, 0], list(near)))[0]
    assert rows.size > 600
    rf = rigid_body_fields(cdb.coords, np.searchsorted(cdb.node_ids, fm.dofs[:, 0]),
                           fm.dofs[:, 1])
    rf[fm.constrained] = 0.0
    resid = np.abs(fm.K @ rf)[rows]
    scale = (abs(fm.K) @ np.abs(rf))[rows]
    assert np.all(resid.max(axis=0) <= 1e-9 * scale.max(axis=0))


def test_hexbeam_box_volume_and_the_mass_mismatch(fixtures):
    # The mesh is a box: the 40 hexahedra fill the nodes' bounding box (1 × 1 × 5 m).
    d = hexbeam(fixtures)
    cdb = ansys_cdb.read_cdb(d / "HexBeam.cdb")
    xyz = {int(n): c for n, c in zip(cdb.node_ids, cdb.coords, strict=True)}
    tets = ((0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6))
    vol = 0.0
    for _, _, nodes in cdb.elements.values():
        p = np.array([xyz[int(n)] for n in nodes[:8]])
        vol += sum(abs(np.linalg.det(p[list(t[1:])] - p[t[0]])) / 6 for t in tets)
    box = np.prod(np.ptp(cdb.coords, axis=0))
    assert box == pytest.approx(5.0) and vol == pytest.approx(box, rel=1e-12)
    dens = cdb.materials[1]["DENS"]
    # The FULL file's whole mass (all 963 equations, clamp included) is 0.0020704 per
    # direction, NOT DENS·V = 13500 kg: file.full was not made with HexBeam.cdb's material
    # (its frequencies fit neither). Same mesh (test above), other material/scale.
    fm = ansys_full.read_full_matrices(d / "file.full")
    ex = (fm.dofs[:, 1] == 1).astype(float)
    total = ex @ fm.M @ ex
    assert total == pytest.approx(0.0020704, rel=1e-6)
    assert dens * vol == pytest.approx(13500.0)
    assert total / (dens * vol) < 1e-6


def test_missing_extra_names_it(monkeypatch, fixtures):
    monkeypatch.setitem(sys.modules, "ansys.mapdl", None)
    with pytest.raises(ModelError, match=r"flexrocket\[ansys\]"):
        ansys_full.read_full_with_extra(fixtures / "ansys" / "sparse.full")


@pytest.mark.parametrize(
    ("cut", "pattern"),
    [
        (150_000, r"bad\.full: the FULL header says the file has 38166 words, it has 37500"),
        (1000, r"bad\.full: .*truncated"),
        (8, r"bad\.full: 8 bytes is too short"),
    ],
)
def test_truncated_full(fixtures, tmp_path, cut, pattern):
    bad = tmp_path / "bad.full"
    bad.write_bytes((fixtures / "ansys" / "sparse.full").read_bytes()[:cut])
    with pytest.raises(ModelError, match=pattern):
        ansys_full.read_full_matrices(bad)


def test_corrupt_full(fixtures, tmp_path):
    raw = bytearray((fixtures / "ansys" / "sparse.full").read_bytes())
    bad = tmp_path / "bad.full"
    words = np.frombuffer(bytes(raw), "<i4").copy()
    words[103 + 2 + 160] = 7  # the FULL header record's trailer
    bad.write_bytes(words.tobytes())
    with pytest.raises(ModelError, match=r"bad\.full: FULL header: .*word 103.*trailer says 7"):
        ansys_full.read_full_matrices(bad)
    words = np.frombuffer(bytes(raw), "<i4").copy()
    words[105 + 8] += 1  # ntermK: one term more than stored
    bad.write_bytes(words.tobytes())
    with pytest.raises(ModelError, match=r"K holds 7002 terms, the FULL header says 7003"):
        ansys_full.read_full_matrices(bad)
    bad.write_text("%%MatrixMarket matrix coordinate real general\n1 1 1\n1 1 1.0\n")
    with pytest.raises(ModelError, match="not an ANSYS binary file"):
        ansys_full.read_full_matrices(bad)


def test_bad_constraint_flag_names_the_equation_that_fails(fixtures, tmp_path):
    # sparse.full (SOURCES.md: 115 nodes × UX UY UZ, numdof 3): the DOF reference record
    # (words 268-270, "1 2 3") and the constraint record (data from word 24871, flag j + 1
    # for a free node's j-th DOF). A full node's flag may be ±(j + 1) or ±(the reference
    # number of position j). With the reference record made "2 1 3", equation 1's flag 2 is
    # the reference number of its position (allowed) and equation 5's flag 3 (node 2, DOF
    # position 2: 2 or reference 1 expected) is neither: the error must name equation 5.
    words = np.frombuffer((fixtures / "ansys" / "sparse.full").read_bytes(), "<i4").copy()
    assert words[268:271].tolist() == [1, 2, 3] and words[24871:24877].tolist() == \
        [1, 2, 3, 1, 2, 3]
    words[268:270] = [2, 1]
    words[24871] = 2
    words[24871 + 4] = 3
    bad = tmp_path / "flags.full"
    bad.write_bytes(words.tobytes())
    with pytest.raises(ModelError, match=r"flags\.full: equation 5: constraint flag 3 does not "
                                         r"match its DOF position \(±2, or its DOF reference "
                                         r"number ±1\)"):
        ansys_full.read_full_matrices(bad)
    words[24871 + 4] = 2  # equation 5 as written: the file reads
    bad.write_bytes(words.tobytes())
    fm = ansys_full.read_full_matrices(bad)
    # Labels from the reference record by DOF position: node 1 (the first equations) is now
    # UY, UX, UZ.
    assert fm.dofs[:3, 1].tolist() == [2, 1, 3]


def test_record_by_record_path_gives_the_same_matrices(fixtures, monkeypatch):
    # Compressed matrix records take the record-by-record path: it must agree with the fast one.
    path = hexbeam(fixtures) / "file.full"
    fast = ansys_full.read_full_matrices(path)
    monkeypatch.setattr(ansys_full, "_full_columns_fast", lambda *a: None)
    slow = ansys_full.read_full_matrices(path)
    assert abs(fast.K - slow.K).max() == 0 and abs(fast.M - slow.M).max() == 0


def test_compressed_records(tmp_path):
    # "bsparse" (bit mask) and "wsparse" (windows) records, as ANSYS 19+ writes them.
    def rec(data, flag_byte):
        data = np.asarray(data, dtype="<i4")
        return np.concatenate([[data.size, flag_byte << 24], data, [data.size]]).astype("<i4")

    std = np.zeros(100, dtype="<i4")
    std[0] = 4
    dbl = np.array([2.5, -1.0], dtype="<f8").view("<i4")
    words = np.concatenate([
        rec(std, 0x80),
        rec([5, 0b10110, 7, 8, 9], 0x80 | 0x08),  # ints at 1, 2, 4
        rec([6, 2, 0, -3, 11, 4, *dbl[:2]], 0x80 | 0x10),  # window 0..2 = 11; value 4 → int
        rec([6, 2, -1, 2, *dbl, 5, *dbl[2:]], 0x10),  # doubles: window 1..2, one value at 5
    ])
    path = tmp_path / "c.full"
    path.write_bytes(words.tobytes())
    f = ansys_full._Words(path)
    _, pos = f.record(0, "header")
    a, pos = f.record(pos, "bsparse")
    assert a.tolist() == [0, 7, 8, 0, 9]
    b, pos = f.record(pos, "wsparse int")
    assert b.tolist() == [11, 11, 11, 0, int(dbl[0]), 0]
    c, _ = f.record(pos, "wsparse double")
    assert c.tolist() == [0.0, 2.5, -1.0, 0.0, 0.0, -1.0]


# ----------------------------------------------------------------------------- CDB
def test_nodal_frame_angles():
    # ANSYS NROTAT/NBLOCK: THXY about Z (X toward Y), THYZ about the new X, THZX about the
    # new Y. Columns are the nodal axes in global components.
    assert ansys_cdb.nodal_frame(90, 0, 0)[:, 0] == pytest.approx([0, 1, 0])  # X_n = +Y
    assert ansys_cdb.nodal_frame(0, 90, 0)[:, 1] == pytest.approx([0, 0, 1])  # Y_n = +Z
    assert ansys_cdb.nodal_frame(0, 0, 90)[:, 2] == pytest.approx([1, 0, 0])  # Z_n = +X
    # Order: after THXY = 90 the axes are (+Y, −X, +Z); THYZ = 90 about that new X (= +Y)
    # turns Y_n (−X) onto +Z and Z_n (+Z) onto +X.
    lam = ansys_cdb.nodal_frame(90, 90, 0)
    assert lam[:, 0] == pytest.approx([0, 1, 0])
    assert lam[:, 1] == pytest.approx([0, 0, 1])
    assert lam[:, 2] == pytest.approx([1, 0, 0])


def _nblock_line(node: int, xyz, angles=None) -> str:
    vals = list(xyz) + ([] if angles is None else list(angles))
    return f"{node:9d}{0:9d}{0:9d}" + "".join(f"{v:21.13E}" for v in vals)


def test_cdb_rotated_nodal_frames_round_trip(tmp_path, beam):
    # Matrices in rotated nodal frames (as ANSYS writes them) + NBLOCK angles → basic frame.
    rng = np.random.default_rng(4)
    angles = rng.uniform(-180, 180, size=(beam.n_nodes, 3))
    angles[0] = 0.0  # one node without rotation: a short NBLOCK line
    frames = [ansys_cdb.nodal_frame(*a) for a in angles]
    T = sp.block_diag([sp.block_diag([f, f]) for f in frames]).tocsr()  # u_basic = T u_local
    ansys_hb.write_hbmat_matrix(tmp_path / "r_stiff.matrix", T.T @ beam.K @ T, "K local", "K")
    ansys_hb.write_hbmat_matrix(tmp_path / "r_mass.matrix", T.T @ beam.M @ T, "M local", "M")
    ansys_hb.write_hbmat_mapping(tmp_path / "r.mapping", beam.dofs)
    lines = ["/PREP7", f"NBLOCK,6,SOLID,{beam.node_ids.max()},{beam.n_nodes}",
             "(3i9,6e21.13e3)"]
    lines += [_nblock_line(int(n), x, None if k == 0 else angles[k])
              for k, (n, x) in enumerate(zip(beam.node_ids, beam.coords.tolist(), strict=True))]
    lines += ["N,R5.3,LOC,       -1,", "FINISH"]
    (tmp_path / "r.cdb").write_text("\n".join(lines) + "\n")
    cdb = ansys_cdb.read_cdb(tmp_path / "r.cdb")
    assert len(cdb.frames) == beam.n_nodes - 1
    model = ansys.read(sorted(tmp_path.iterdir()))
    _, kb, mb = by_label(beam)
    _, km, mm_ = by_label(model)
    assert abs(km - kb).max() <= 1e-12 * abs(kb).max()
    assert abs(mm_ - mb).max() <= 1e-12 * abs(mb).max()
    assert np.allclose(model.coords, beam.coords, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("edit", "pattern"),
    [
        (lambda ls: ls[:200], r"HexBeam\.cdb, line 200: NBLOCK of line 35 ends at the end"),
        (lambda ls: ls[:40] + ls[41:], r"line 357: NBLOCK of line 35 declares 321 nodes "
                                       r"\(NDSEL\) but holds 320"),
        (lambda ls: ls[:39] + [ls[39].replace("E-001", "X-001")] + ls[40:],
         r"HexBeam\.cdb, line 40: X '5\.0000000000000X-001' is not a number"),
        (lambda ls: ls[:449] + ls[450:], r"CMBLOCK NCOMP2 of line 448 declares 42 items"),
        (lambda ls: ls[:380], r"EBLOCK of line 359 ends at the end of the file"),
    ],
)
def test_malformed_cdb(fixtures, tmp_path, edit, pattern):
    lines = (hexbeam(fixtures) / "HexBeam.cdb").read_text().splitlines()
    bad = tmp_path / "HexBeam.cdb"
    bad.write_text("\n".join(edit(lines)) + "\n")
    with pytest.raises(ModelError, match=pattern):
        ansys_cdb.read_cdb(bad)


# ----------------------------------------------------------------------------- HBMAT
BAR_K = """\
Stiffness matrix of a bar, hand-written in ANSYS HBMAT style            KBAR
             3             1             1             1             0
RSA                        6             6             3             0
(8I4)           (8I4)           (3D11.4)
   1   3   3   3   4   4   4
   1   4   4
 1.0000D+06-1.0000D+06 1.0000D+06
"""

BAR_M = """\
Mass matrix of a bar                                                    MBAR
             6             1             2             3
RSA                        6             6             9
(7I4)           (8I4)           (1P,3D11.4)
   1   3   5   7   8   9  10
   1   4   2   5   3   6   4   5
   6
 2.0000D+00 1.0000D+00 2.0000D+00
 1.0000D+00 2.0000D+00 1.0000D+00
 2.0000d+00 2.0000D+00 2.0000D+00
"""

BAR_MAP = """\
 Matrix Eqn   Node   DOF
          1     10    UX
          2     10    UY
          3     10    UZ
          4     20    UX
          5     20    UY
          6     20    UZ
"""


def write_bar(tmp_path, k_text=BAR_K, m_text=BAR_M):
    (tmp_path / "bar_STIF.txt").write_text(k_text)
    (tmp_path / "bar_MASS.txt").write_text(m_text)
    (tmp_path / "bar.mapping").write_text(BAR_MAP)
    (tmp_path / "nodes.csv").write_text("node,x,y,z\n10,0,0,0\n20,2.0,0,0\n")
    return [tmp_path / n for n in ("bar_STIF.txt", "bar_MASS.txt", "bar.mapping", "nodes.csv")]


def test_hand_written_hbmat_with_d_exponents(tmp_path):
    files = write_bar(tmp_path)
    hb = ansys_hb.read_hbmat_matrix(files[0])  # glued fields: "1.0000D+06-1.0000D+06"
    assert hb.mxtype == "RSA" and hb.key == "KBAR" and hb.values.tolist() == [1e6, -1e6, 1e6]
    model = ansys.read(files[::-1])
    dofs, K, M = by_label(model)
    assert dofs.tolist() == [[10, 1], [10, 2], [10, 3], [20, 1], [20, 2], [20, 3]]
    assert K[0, 3] == -1e6 and K[3, 3] == 1e6 and K.nnz == 4
    # Consistent bar mass ρAL/6·[[2, 1], [1, 2]] per direction: 6 kg in total.
    assert M[0, 3] == 1.0 and M[5, 5] == 2.0
    assert model.mass_properties().mass == pytest.approx(6.0, rel=1e-15)
    assert [ansys.sniff(f) for f in files] == ["ansys-hbmat", "ansys-hbmat", "ansys-hbmat", None]


@pytest.mark.parametrize(
    ("k_text", "pattern"),
    [
        (BAR_K.rsplit("\n", 2)[0] + "\n", r"bar_STIF\.txt, line 6: the header declares 3 data "
                                          r"lines after line 4.*truncated"),
        (BAR_K.replace("-1.0000D+06", "-1.00X0D+06"),
         r"bar_STIF\.txt, line 7: value 2: '-1\.00X0D\+06' is not a number"),
        (BAR_K.replace("   1   4   4", "   1   7   4"),
         r"bar_STIF\.txt, line 6: row index 2 is 7, outside 1\.\.6"),
        (BAR_K.replace("             3             1", "             4             1"),
         r"bar_STIF\.txt, line 2: TOTCRD 4"),
        (BAR_K.replace("   1   3   3   3   4   4   4", "   1   3   3   3   4   4"),
         r"bar_STIF\.txt, line 5: column pointer: the header declares 7 values"),
        (BAR_K.replace("RSA", "CSA"), r"bar_STIF\.txt, line 3: MXTYPE CSA"),
        (BAR_K.replace("(3D11.4)", "(3Q11.4)"), r"bar_STIF\.txt, line 4: value format"),
    ],
)
def test_malformed_hbmat(tmp_path, k_text, pattern):
    files = write_bar(tmp_path, k_text=k_text)
    with pytest.raises(ModelError, match=pattern):
        ansys_hb.read_hbmat_matrix(files[0])


def test_malformed_mapping(tmp_path):
    files = write_bar(tmp_path)
    files[2].write_text(BAR_MAP.replace("20    UY", "20  TEMP"))
    with pytest.raises(ModelError, match=r"bar\.mapping, line 6: DOF 'TEMP'"):
        ansys_hb.read_hbmat_mapping(files[2])
    files[2].write_text(BAR_MAP.rsplit("\n", 2)[0] + "\n")
    with pytest.raises(ModelError, match=r"bar_STIF\.txt: K has 6 equations but .* maps 5"):
        ansys.read(files)


def test_hbmat_round_trip_meshed_vehicle(tmp_path):
    from flexrocket.casefile.vehicle import load_vehicle
    from flexrocket.fem.mesher import mesh_vehicle

    model = mesh_vehicle(load_vehicle("examples/sounding_rocket.toml"))
    files = ansys.write(model, tmp_path / "rocket")
    assert [f.name for f in files] == ["rocket_stiff.matrix", "rocket_mass.matrix",
                                       "rocket.mapping", "rocket.cdb"]
    assert [ansys.sniff(f) for f in files] == ["ansys-hbmat"] * 3 + ["ansys-cdb"]
    back = ansys.read(files[::-1])
    assert_same_model(model, back)  # 17 significant digits (D25.16): exact
    assert not list(tmp_path.glob(".*"))


def test_mm_t_s_hbmat_converts_to_si(tmp_path, beam):
    # mm–t–s files; the .cdb says /UNITS,MPA (mm, t, s), so units=None picks mm-t-s.
    s = sp.diags(np.where(beam.dofs[:, 1] <= 3, 1e-3, 1.0))
    to_mm = lambda A: (s @ A @ s) / 1e-3  # noqa: E731
    ansys_hb.write_hbmat_matrix(tmp_path / "b_stiff.matrix", to_mm(beam.K), "K", "K")
    ansys_hb.write_hbmat_matrix(tmp_path / "b_mass.matrix", to_mm(beam.M), "M", "M")
    ansys_hb.write_hbmat_mapping(tmp_path / "b.mapping", beam.dofs)
    ansys_cdb.write_cdb(tmp_path / "b.cdb", beam.node_ids, 1e3 * beam.coords, units="MPA")
    files = sorted(tmp_path.iterdir())
    for units in (None, "mm-t-s"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            model = ansys.read(files, units=units)
        _, kb, mb = by_label(beam)
        _, km, mm_ = by_label(model)
        assert abs(km - kb).max() <= 1e-14 * abs(kb).max()
        assert abs(mm_ - mb).max() <= 1e-14 * abs(mb).max()
        assert np.allclose(model.coords, beam.coords, rtol=0, atol=1e-15)
        assert model.metadata["units"] == "SI (converted from mm-t-s)"


def test_roles_missing_or_ambiguous(tmp_path, beam):
    files = ansys.write(beam, tmp_path / "b")
    with pytest.raises(ModelError, match="no HBMAT .mapping file"):
        ansys.read([files[0], files[1], files[3]])
    with pytest.raises(ModelError, match="expected one HBMAT mass matrix"):
        ansys.read([files[0], files[2], files[3]])
    with pytest.raises(ModelError, match="no node coordinates"):
        ansys.read(files[:3])
    odd = tmp_path / "matrix1.txt"
    odd.write_text(files[1].read_text().replace("mass matrix M", "matrix   ")
                   .replace("MASS", "XXXX", 1))
    with pytest.raises(ModelError, match=r"cannot tell whether HBMAT file\(s\) \['matrix1"):
        ansys.read([files[0], odd, files[2], files[3]])
    with pytest.raises(ModelError, match="no matrices"):
        ansys.read([files[3]])


def test_sniff_fixtures(fixtures):
    d = hexbeam(fixtures)
    assert ansys.sniff(fixtures / "ansys" / "sparse.full") == "ansys-full"
    assert ansys.sniff(d / "file.full") == "ansys-full"
    assert ansys.sniff(d / "HexBeam.cdb") == "ansys-cdb"
    assert ansys.sniff(fixtures / "exudyn-rotor" / "rotorAnsysMassMatrixSparse.txt") is None
    assert mmio.sniff(d / "HexBeam.cdb") is None


def test_fortran_formats():
    f = ansys_format.parse_fortran_format("(1P,3D25.15)")
    assert [(x.kind, x.width) for x in f] == [("r", 25)] * 3
    f = ansys_format.parse_fortran_format("(3i9,6e21.13e3)")
    assert [x.kind for x in f] == ["i"] * 3 + ["r"] * 6 and f[3].width == 21
    f = ansys_format.parse_fortran_format("(2(1X,E20.12))")
    assert [(x.kind, x.width) for x in f] == [("x", 1), ("r", 20)] * 2
    with pytest.raises(ValueError, match="unsupported"):
        ansys_format.parse_fortran_format("(3Q5)")


def test_random_rotation_helper_is_orthonormal():
    # nodal_frame is a proper rotation for any angles (a sanity check of the convention code).
    for a in Rotation.random(5, random_state=1).as_euler("zxy", degrees=True):
        lam = ansys_cdb.nodal_frame(*a)
        assert np.allclose(lam.T @ lam, np.eye(3)) and np.linalg.det(lam) == pytest.approx(1)
