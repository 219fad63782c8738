"""Matrix Market family and the ANSYS ``*EXPORT`` MMF variant.

References: ``tests/data/SOURCES.md`` ("exudyn-rotor", "ansys/sparse.full") for the rotor
facts; for round trips, the model itself (written out, it must read back to the same numbers).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.sparse as sp

from flexrocket.errors import ModelError
from flexrocket.fem.io import ansys_full
from flexrocket.fem.io import matrix_market as mmio
from flexrocket.fem.io.common import read_node_table
from flexrocket.fem.modal import free_free_modes
from flexrocket.fem.model import FEModel
from test_femodel import beam_parts

ROTOR = (
    "rotorAnsysStiffnessMatrixSparse.txt",
    "rotorAnsysMassMatrixSparse.txt",
    "rotorAnsysMatrixDofMappingVector.txt",
    "rotorAnsysNodalCoordinates.txt",
)


def rotor_files(fixtures):
    return [fixtures / "exudyn-rotor" / name for name in ROTOR]


def by_label(model: FEModel):
    """DOF order sorted by (node, component): a position-free view for comparisons."""
    o = np.lexsort((model.dofs[:, 1], model.dofs[:, 0]))
    return model.dofs[o], model.K[o][:, o], model.M[o][:, o]


def assert_same_model(a: FEModel, b: FEModel, rtol: float = 0.0):
    da, ka, ma = by_label(a)
    db, kb, mb = by_label(b)
    assert np.array_equal(da, db)
    assert abs(ka - kb).max() <= rtol * abs(ka).max()
    assert abs(ma - mb).max() <= rtol * abs(ma).max()
    ia, ib = np.argsort(a.node_ids), np.argsort(b.node_ids)
    assert np.array_equal(a.node_ids[ia], b.node_ids[ib])
    assert np.allclose(a.coords[ia], b.coords[ib], rtol=0, atol=1e-15 + rtol)
    assert {k: v.tolist() for k, v in a.groups.items()} == {
        k: v.tolist() for k, v in b.groups.items()}


@pytest.fixture(scope="module")
def beam():
    M, K, ids, x, dofs = beam_parts(6)
    return FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs, groups={"body": ids})


# ----------------------------------------------------------------------------- fixtures
def test_ansys_mmf_rotor_matches_sources(fixtures):
    # SOURCES.md, exudyn-rotor: 345×345 (115 nodes × 3), rigid mass 77.96605 kg, elastic
    # frequencies 104.637011, 104.637011, 187.824087 Hz (lumped MMF mass).
    files = rotor_files(fixtures)
    model = mmio.read([files[3], files[1], files[2], files[0]])  # any order
    assert (model.n_dof, model.n_nodes) == (345, 115)
    assert model.metadata["format"] == "ansys-mmf"
    mp = model.mass_properties()
    assert mp.mass == pytest.approx(77.96605, rel=1e-6)
    res = free_free_modes(model, 3, identify=False)
    assert res.n_rigid == 6
    assert res.frequencies_hz[6:9] == pytest.approx([104.637011, 104.637011, 187.824087],
                                                    abs=2e-6)
    # SOURCES: bounding box x, y in [-0.195984, 0.195984], z in [0, 0.5] m.
    assert model.coords.min(axis=0) == pytest.approx([-0.195984, -0.195984, 0.0], abs=1e-6)
    assert model.coords.max(axis=0) == pytest.approx([0.195984, 0.195984, 0.5], abs=1e-6)
    # The mapping vector "starts 3, 31, 17, 10, 33" (SOURCES).
    vec = mmio.read_mm(files[2]).dense_vector()
    assert vec[:5].tolist() == [3, 31, 17, 10, 33]


def test_german_node_list_with_decimal_commas(fixtures):
    table = read_node_table(fixtures / "exudyn-rotor" / ROTOR[3])
    assert table.node_ids.size == 115 and table.length_unit == "m"
    # Rows "1  …  0,15" and "2  …  1,e-001" of the file.
    assert table.coords[0, 2] == pytest.approx(0.15)
    assert table.coords[1, 2] == pytest.approx(0.1)
    assert table.coords[0, 0] == pytest.approx(-4.996003611e-16)


def test_element_list_adds_kinds(fixtures):
    model = mmio.read(rotor_files(fixtures) + [fixtures / "exudyn-rotor"
                                               / "rotorAnsysElements.txt"])
    assert model.element_kinds == {"Hex8": 48}  # SOURCES: "element list (48 Hex8)"


def test_mmf_and_full_are_the_same_rotor(fixtures):
    # SOURCES.md, ansys/sparse.full: the MMF K equals the FULL K after mapping (3.1e-16
    # relative), and the lumped MMF mass is the row sums of the consistent FULL mass (6e-16).
    files = rotor_files(fixtures)
    k_mm, m_mm = mmio.read_mm(files[0]), mmio.read_mm(files[1])
    labels = mmio.labels_from_mapping_vector(mmio.read_mm(files[2]), 345)
    _, k_mmf = mmio.labelled_matrices(k_mm, labels)
    _, m_mmf = mmio.labelled_matrices(m_mm, labels)
    full = ansys_full.read_full_matrices(fixtures / "ansys" / "sparse.full")
    key = {int(n) * 8 + int(c): i for i, (n, c) in enumerate(full.dofs)}
    p = np.array([key[int(n) * 8 + int(c)] for n, c in labels])  # MMF row → FULL row
    k_full = full.K[p][:, p]
    assert abs(k_mmf - k_full).max() <= 1e-15 * abs(k_full).max()
    row_sums = np.asarray(full.M[p].sum(axis=1)).ravel()
    assert abs(m_mmf - sp.diags(m_mmf.diagonal())).max() == 0  # lumped: diagonal only
    assert np.abs(m_mmf.diagonal() - row_sums).max() <= 1e-14 * row_sums.max()


def test_sniff(fixtures, tmp_path, beam):
    files = rotor_files(fixtures)
    assert [mmio.sniff(f) for f in files] == ["ansys-mmf", "ansys-mmf", "ansys-mmf", None]
    written = mmio.write(beam, tmp_path / "b")
    assert [mmio.sniff(f) for f in written] == ["matrix-market", "matrix-market",
                                                "matrix-market", None, None]
    assert mmio.sniff(fixtures / "ansys" / "sparse.full") is None


# ----------------------------------------------------------------------------- round trips
def test_round_trip_meshed_vehicle(tmp_path):
    from flexrocket.casefile.vehicle import load_vehicle
    from flexrocket.fem.mesher import mesh_vehicle

    model = mesh_vehicle(load_vehicle("examples/sounding_rocket.toml"))
    files = mmio.write(model, tmp_path / "rocket.mtx")
    assert [f.name for f in files] == ["rocket_K.mtx", "rocket_M.mtx", "rocket_dofs.csv",
                                       "rocket_nodes.csv", "rocket_groups.csv"]
    back = mmio.read(files[::-1])
    assert_same_model(model, back)  # 17 significant digits: exact
    assert not list(tmp_path.glob(".*"))  # no temporary files left behind


def test_explicit_reader_and_general_storage(tmp_path, beam):
    # Both triangles ("general") and rows in a shuffled order with named components.
    order = np.random.default_rng(1).permutation(beam.n_dof)
    names = np.array(["UX", "UY", "UZ", "ROTX", "ROTY", "ROTZ"])
    dofs = tmp_path / "dofs.csv"
    dofs.write_text("node,component\n" + "".join(
        f"{n},{names[c - 1]}\n" for n, c in beam.dofs[order].tolist()))
    for key, A in (("K", beam.K), ("M", beam.M)):
        c = A[order][:, order].tocoo()
        body = "".join(f"{i + 1} {j + 1} {v!r}\n" for i, j, v in zip(c.row.tolist(),
                                                                      c.col.tolist(),
                                                                      c.data.tolist(),
                                                                      strict=True))
        (tmp_path / f"{key}.txt").write_text(
            f"%%MatrixMarket matrix coordinate real general\n{A.shape[0]} {A.shape[1]} "
            f"{c.nnz}\n{body}")
    nodes = tmp_path / "nodes.txt"  # white space, no header
    nodes.write_text("".join(f"{i} {x!r} {y!r} {z!r}\n" for i, (x, y, z) in
                             zip(beam.node_ids.tolist(), beam.coords.tolist(), strict=True)))
    back = mmio.read_matrix_market(stiffness=tmp_path / "K.txt", mass=tmp_path / "M.txt",
                                   dofs=dofs, nodes=nodes)
    back = FEModel(M=back.M, K=back.K, node_ids=back.node_ids, coords=back.coords,
                   dofs=back.dofs, groups={"body": beam.node_ids})
    assert_same_model(beam, back)


def test_array_layout(tmp_path):
    # A 2-node axial bar in "array real symmetric" (lower triangle by columns): k = 2e6 N/m.
    k = 2.0e6
    K = np.zeros((6, 6))
    K[0, 0] = K[3, 3] = k
    K[0, 3] = K[3, 0] = -k
    low = [float(K[i, j]) for j in range(6) for i in range(j, 6)]
    (tmp_path / "bar_K.mtx").write_text("%%MatrixMarket matrix array real symmetric\n6 6\n"
                                        + "\n".join(repr(v) for v in low) + "\n")
    gen = (np.eye(6).ravel(order="F") * 0.5).tolist()
    (tmp_path / "bar_M.mtx").write_text("%%MatrixMarket matrix array real general\n6 6\n"
                                        + "\n".join(repr(v) for v in gen) + "\n")
    (tmp_path / "bar_dofs.csv").write_text("node,component\n" + "".join(
        f"{n},{c}\n" for n in (1, 2) for c in (1, 2, 3)))
    (tmp_path / "bar_nodes.csv").write_text("node,x,y,z\n1,0,0,0\n2,1.5,0,0\n")
    model = mmio.read(sorted(tmp_path.iterdir()))
    assert model.K.toarray() == pytest.approx(K)
    assert model.mass_properties().mass == pytest.approx(1.0)


def test_mm_t_s_files_convert_to_si(tmp_path, beam):
    s = sp.diags(np.where(beam.dofs[:, 1] <= 3, 1e-3, 1.0))  # metres per mm on translations
    to_mm = lambda A: (s @ A @ s) / 1e-3  # noqa: E731  (energy N·mm = 1e-3 J; t = 1e3 kg)
    mmio.write_mm(tmp_path / "b_K.mtx", to_mm(beam.K))
    mmio.write_mm(tmp_path / "b_M.mtx", to_mm(beam.M))
    (tmp_path / "b_dofs.csv").write_text("node,component\n" + "".join(
        f"{n},{c}\n" for n, c in beam.dofs.tolist()))
    (tmp_path / "b_nodes.csv").write_text("node,x (mm),y (mm),z (mm)\n" + "".join(
        f"{i},{x!r},{y!r},{z!r}\n" for i, (x, y, z) in
        zip(beam.node_ids.tolist(), (1e3 * beam.coords).tolist(), strict=True)))
    files = [tmp_path / f"b_{k}" for k in ("K.mtx", "M.mtx", "dofs.csv", "nodes.csv")]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model = mmio.read(files, units="mm-t-s")
    _, kb, mb = by_label(beam)
    _, km, mm_ = by_label(model)
    assert abs(km - kb).max() <= 1e-14 * abs(kb).max()
    assert abs(mm_ - mb).max() <= 1e-14 * abs(mb).max()
    assert np.allclose(model.coords, beam.coords, rtol=0, atol=1e-15)
    assert model.metadata["units"] == "SI (converted from mm-t-s)"
    # The header says mm: reading it as SI is refused rather than off by 1000.
    with pytest.raises(ModelError, match=r"b_nodes\.csv: coordinates are in mm"):
        mmio.read(files)


# ----------------------------------------------------------------------------- bad input
MM_HEAD = "%%MatrixMarket matrix coordinate real symmetric\n% test\n3 3 3\n"


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        (MM_HEAD + "1 1 1.0\n2 2 2.0\n", r"bad\.mtx, line 5: .*declares 3 entries.*truncated"),
        (MM_HEAD + "1 1 1.0\n2 2 abc\n3 3 1.0\n", r"bad\.mtx, line 5: value 'abc'"),
        (MM_HEAD + "1 1 1.0\n4 2 2.0\n3 3 1.0\n", r"bad\.mtx, line 5: .*row index 4.*1\.\.3"),
        (MM_HEAD + "1 1 1.0\n2 2\n3 3 1.0\n", r"bad\.mtx, line 5: entry 2: expected 3 fields"),
        (MM_HEAD + "1 1 1.0\n2 2 1.0\n3 3 1.0\n3 3 1.0\n", r"line 7: entry 4: more entries"),
        ("%%MatrixMarket matrix coordinate real symmetric\n3 x 3\n",
         r"bad\.mtx, line 2: size line"),
        ("%%MatrixMarket matrix coordinate complex general\n1 1 1\n1 1 1 0\n",
         r"bad\.mtx, line 1: .*field 'complex'"),
        ("1 1 1.0\n", r"bad\.mtx, line 1: not a Matrix Market file"),
        ("%%MatrixMarket matrix array real general\n2 2\n1\n2\n3\n",
         r"bad\.mtx, line 5: .*declares 4 array values.*truncated"),
    ],
)
def test_malformed_matrix_market(tmp_path, text, pattern):
    bad = tmp_path / "bad.mtx"
    bad.write_text(text)
    with pytest.raises(ModelError, match=pattern):
        mmio.read_mm(bad)


@pytest.mark.parametrize(
    ("name", "text", "reader", "pattern"),
    [
        ("n.csv", "node,x,y,z\n1,0,0,0\n2,0.5,zero,0\n", read_node_table,
         r"n\.csv, line 3: y 'zero'"),
        ("n.csv", "node,x,y,z\n1,0,0,0\n2,0.5,0\n", read_node_table,
         r"n\.csv, line 3: expected 4 fields"),
        ("n.csv", "node,x,y,z\n1,0,0,0\n1,0.5,0,0\n", read_node_table,
         r"n\.csv, line 3: node 1 is listed twice"),
        ("n.txt", "Knoten\tX (m)\tY (m)\tZ (m)\n1\t0,5\t0\tx,2\n", read_node_table,
         r"n\.txt, line 2: z 'x,2'"),
        ("d.csv", "node,component\n1,1\n1,UW\n", mmio.read_dof_table,
         r"d\.csv, line 3: component 'UW'"),
        ("d.csv", "node,component\n1,1\n1,ux\n", mmio.read_dof_table,
         r"d\.csv, line 3: DOF \(node 1, component 1\) is listed twice \(first at line 2\)"),
    ],
)
def test_malformed_tables(tmp_path, name, text, reader, pattern):
    bad = tmp_path / name
    bad.write_text(text)
    with pytest.raises(ModelError, match=pattern):
        reader(bad)


def test_roles_missing_or_ambiguous(tmp_path, beam):
    files = mmio.write(beam, tmp_path / "b")
    with pytest.raises(ModelError, match="no mass matrix"):
        mmio.read([f for f in files if f.name != "b_M.mtx"])
    with pytest.raises(ModelError, match="coordinates are needed"):
        mmio.read([f for f in files if f.name != "b_nodes.csv"])
    plain = tmp_path / "matrix1.mtx"
    plain.write_text(files[1].read_text().replace("mass matrix M", "matrix"))
    with pytest.raises(ModelError, match=r"cannot tell whether \['matrix1\.mtx'\]"):
        mmio.read([files[0], plain, files[2], files[3]])
    with pytest.raises(ModelError, match="more than one stiffness matrix"):
        mmio.read(files + [tmp_path / "b_K.mtx"])


def test_dof_map_must_fit_the_matrix(tmp_path, beam):
    files = mmio.write(beam, tmp_path / "b")
    lines = files[2].read_text().splitlines()
    files[2].write_text("\n".join(lines[:-1]) + "\n")  # one DOF short
    with pytest.raises(ModelError, match=r"b_M\.mtx: M has 42 rows but the DOF map lists 41"):
        mmio.read(files)
