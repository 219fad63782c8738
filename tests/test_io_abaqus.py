"""Abaqus reader/writer (`flexrocket.fem.io.abaqus`).

References:
* ``tests/data/SOURCES.md``, section "exudyn-rotor": the Abaqus rotor (coordinate-form .mtx)
  is 345 × 345, its rigid-body mass 77.96605 kg = ρV (7850 × 0.009931981 m³), raw
  frequencies 1046.370133, 1046.370133, 1878.240902 Hz after 6 rigid modes, and its K is 100
  times the ANSYS K of the same rotor ("Caution").
* ``tests/data/acceptance/SOURCES.md``, abaqus rows: a 4 × 1 × 1 m block, 214 nodes, 767 C3D4,
  ρ = 2900, coordinate-form K and lumped M.
* The model itself: a known SI model written in another form (rotated nodal frames, instance
  positioning, mm–t–s, internal nodes) must read back to the same matrices.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.io as sio
import scipy.sparse as sp
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from flexrocket.errors import ModelError
from flexrocket.fem.io import abaqus, abaqus_inp
from flexrocket.fem.modal import free_free_modes
from flexrocket.fem.model import FEModel
from test_femodel import beam_parts

ROTOR_V = 0.009931981  # m³, SOURCES.md exudyn-rotor (ρV = 7850 × 0.009931981)
ROTOR_MASS = 77.96605  # kg, SOURCES.md exudyn-rotor
ROTOR_HZ = [1046.370133, 1046.370133, 1878.240902, 2123.297030, 2245.521147, 2386.879290]


@pytest.fixture(scope="module")
def rotor_files(fixtures):
    d = fixtures / "exudyn-rotor"
    return d / "rotorDiscTest.inp", d / "rotorDiscTestSTIF1.mtx", d / "rotorDiscTestMASS1.mtx"


@pytest.fixture(scope="module")
def rotor(rotor_files):
    return abaqus.read(list(rotor_files))


@pytest.fixture(scope="module")
def block_files(fixtures):
    d = fixtures / "acceptance" / "abaqus"
    return d / "blockC3D4.inp", d / "blockC3D4_STIF1.mtx", d / "blockC3D4_MASS1.mtx"


@pytest.fixture(scope="module")
def beam():
    M, K, ids, x, dofs = beam_parts(6)
    half = ids[: ids.size // 2]
    return FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs,
                   groups={"body": ids, "fin-1": half, "Upper Case": ids[-2:]})


def _write_labelled(path, A, dofs, extra=()):
    """A labelled .mtx (lower triangle) of A over the (node, dof) table ``dofs``."""
    c = sp.tril(sp.csr_matrix(A)).tocoo()
    lines = [f"{dofs[i, 0]},{dofs[i, 1]}, {dofs[j, 0]},{dofs[j, 1]}, {v!r}"
             for i, j, v in zip(c.row, c.col, c.data.tolist(), strict=True)]
    path.write_text("\n".join(list(lines) + list(extra)) + "\n")


def _nodes_inp(ids, x, extra=""):
    body = "\n".join(f"{i}, {a!r}, {b!r}, {c!r}"
                     for i, (a, b, c) in zip(ids.tolist(), x.tolist(), strict=True))
    return f"*Heading\n*Node\n{body}\n{extra}"


# ------------------------------------------------------------------------ fixtures
def test_rotor_sizes_mass_and_frequencies(rotor, rotor_files):
    inp = abaqus_inp.read_inp(rotor_files[0])
    assert rotor.n_dof == 345 and rotor.M.shape == (345, 345)
    assert rotor.n_nodes == 115 and rotor.element_kinds == {"C3D8": 48}
    assert rotor.metadata["mtx_form"] == "coordinate"
    # ρ from the deck's *Density; V from SOURCES.md (ρV = 77.96605 kg).
    rho = inp.materials["steel"]["density"]
    assert rho == 7850.0
    assert inp.materials["steel"]["elastic"] == (2.1e11, 0.3)
    mass = rotor.mass_properties().mass
    assert mass == pytest.approx(rho * ROTOR_V, rel=1e-7)
    assert mass == pytest.approx(ROTOR_MASS, rel=1e-7)
    res = free_free_modes(rotor, 6, identify=False)
    assert res.n_rigid == 6
    assert res.frequencies_hz[:6] == pytest.approx(np.zeros(6), abs=0)
    # SOURCES.md prints 10 significant digits.
    assert res.frequencies_hz[6:12] == pytest.approx(ROTOR_HZ, rel=1e-8)
    # Node sets of the deck, lower-case; bounding box from SOURCES.md.
    assert {"set-1", "bcleft", "bcright", "bcrot", "nodemiddle"} <= set(rotor.groups)
    assert rotor.groups["bcleft"].tolist() == [78]
    assert "_surface_s1" not in rotor.groups  # internal sets are not groups
    assert rotor.coords.min(axis=0) == pytest.approx([-0.195984, -0.195984, 0], abs=1e-6)
    assert rotor.coords.max(axis=0) == pytest.approx([0.195984, 0.195984, 0.5], abs=1e-6)


def test_rotor_stiffness_is_100_times_the_ansys_one(rotor, fixtures):
    # The factor 100 is the fixtures' (SOURCES.md "Caution": the ANSYS K is 1/100 of the
    # Abaqus K), not ours. The two decks number the nodes differently, so the ANSYS node
    # labels are matched to the Abaqus ones by their coordinates, then K is aligned by label.
    d = fixtures / "exudyn-rotor"
    k_ansys = sio.mmread(d / "rotorAnsysStiffnessMatrixSparse.txt").tocsr()
    block_node = np.asarray(sio.mmread(d / "rotorAnsysMatrixDofMappingVector.txt")).ravel()
    rows = [ln.replace(",", ".").split("\t")
            for ln in (d / "rotorAnsysNodalCoordinates.txt").read_text("latin-1").splitlines()[1:]
            if ln.strip()]
    table = np.array([[float(v) for v in r[:4]] for r in rows])
    dist, idx = cKDTree(rotor.coords).query(table[:, 1:])
    assert dist.max() < 1e-6  # m: the same nodes
    to_abaqus = dict(zip(table[:, 0].astype(int).tolist(), rotor.node_ids[idx].tolist(),
                         strict=True))
    assert len(set(to_abaqus.values())) == 115
    pos = {tuple(r): i for i, r in enumerate(rotor.dofs.tolist())}
    perm = np.array([pos[(to_abaqus[int(n)], c)] for n in block_node for c in (1, 2, 3)])
    k_abq = rotor.K[perm][:, perm]
    diff = abs(k_abq - 100.0 * k_ansys).max()
    assert diff <= 1e-6 * abs(k_abq).max()


def test_block_c3d4(block_files):
    # The read time of these files is a row of benchmarks/bench_io.py ("Abaqus inp+mtx").
    model = abaqus.read_abaqus(inp=block_files[0], stiffness=block_files[1], mass=block_files[2])
    inp = abaqus_inp.read_inp(block_files[0])
    assert inp.node_ids.size == 214 and inp.element_kinds() == {"C3D4": 767}
    assert model.n_dof == 642 == 3 * 214
    rho = inp.materials["steel"]["density"]
    assert rho == 2900.0
    mp = model.mass_properties()
    # 4 m³ block (SOURCES.md), the lumped masses are printed to 16 digits.
    assert mp.mass == pytest.approx(rho * 4.0, rel=1e-12)
    # Lumped tetrahedron masses (a quarter per node) put the CG at the block's centre.
    assert mp.cg == pytest.approx([2.0, 0.5, 0.5], abs=1e-9)
    assert free_free_modes(model, 3, identify=False).n_rigid == 6


def test_sniff(rotor_files, tmp_path, beam):
    inp, stif, mass = rotor_files
    assert abaqus.sniff(inp) == "abaqus-inp"
    assert abaqus.sniff(stif) == "abaqus-mtx" and abaqus.sniff(mass) == "abaqus-mtx"
    written = abaqus.write(beam, tmp_path / "beam")
    assert [abaqus.sniff(p) for p in written] == ["abaqus-inp", "abaqus-mtx", "abaqus-mtx"]
    other = tmp_path / "x.txt"
    other.write_text("%%MatrixMarket matrix coordinate real symmetric\n3 3 1\n1 1 2.0\n")
    assert abaqus.sniff(other) is None
    assert abaqus.sniff(tmp_path / "missing.inp") is None


# ------------------------------------------------------------------------ round trips
def test_round_trip_beam(beam, tmp_path):
    paths = abaqus.write(beam, tmp_path / "out" / "beam.inp")
    assert [p.name for p in paths] == ["beam.inp", "beam_STIF1.mtx", "beam_MASS1.mtx"]
    back = abaqus.read(paths)
    assert np.array_equal(back.node_ids, beam.node_ids)
    assert np.array_equal(back.coords, beam.coords)
    assert np.array_equal(back.dofs, beam.dofs)
    assert abs(back.K - beam.K).max() == 0 and abs(back.M - beam.M).max() == 0
    assert set(back.groups) == {"body", "fin-1", "upper case"}
    assert np.array_equal(back.groups["fin-1"], beam.groups["fin-1"])
    # Given the .inp only, the matrix files beside it are found.
    again = abaqus.read([paths[0]])
    assert abs(again.K - beam.K).max() == 0


def test_round_trip_meshed_vehicle(tmp_path):
    from flexrocket.casefile.vehicle import load_vehicle
    from flexrocket.fem.mesher import mesh_vehicle

    model = mesh_vehicle(load_vehicle("examples/sounding_rocket.toml"))
    back = abaqus.read(abaqus.write(model, tmp_path / "rocket"))
    assert np.array_equal(back.dofs, model.dofs)
    assert np.array_equal(back.coords, model.coords)
    assert abs(back.K - model.K).max() == 0 and abs(back.M - model.M).max() == 0
    assert {k: v.tolist() for k, v in back.groups.items()} == {
        k: v.tolist() for k, v in model.groups.items()}


def _local(beam, frames):
    """K, M in the nodal frames: A_local = Tᵀ A T with u_basic = T u_local."""
    T = sp.block_diag([sp.block_diag([frames[i], frames[i]]) for i in beam.node_ids]).tocsr()
    return T.T @ beam.K @ T, T.T @ beam.M @ T


def test_transform_rectangular(beam, tmp_path):
    R = Rotation.random(beam.n_nodes, random_state=7).as_matrix()
    frames = {int(i): R[k] for k, i in enumerate(beam.node_ids)}
    k_loc, m_loc = _local(beam, frames)
    extra = []
    for k, i in enumerate(beam.node_ids):
        a, b = R[k][:, 0] * 2.0, R[k][:, 0] + 3.0 * R[k][:, 1]  # a on x', b in the x'-y' plane
        extra += [f"*Nset, nset=t{i}", f"{i},",
                  f"*TRANSFORM, NSET=T{i}, type=R", ", ".join(repr(float(v)) for v in [*a, *b])]
    (tmp_path / "m.inp").write_text(_nodes_inp(beam.node_ids, beam.coords, "\n".join(extra)))
    _write_labelled(tmp_path / "m_STIF1.mtx", k_loc, beam.dofs)
    _write_labelled(tmp_path / "m_MASS1.mtx", m_loc, beam.dofs)
    inp = abaqus_inp.read_inp(tmp_path / "m.inp")
    assert np.allclose(inp.transforms[3], R[2], atol=1e-14)
    back = abaqus.read([tmp_path / "m.inp"])
    assert abs(back.K - beam.K).max() <= 1e-12 * abs(beam.K).max()
    assert abs(back.M - beam.M).max() <= 1e-12 * abs(beam.M).max()


def test_transform_cylindrical(beam, tmp_path):
    # Cylinder axis parallel to z through (0, 1, 0): the beam (on the x axis) is off-axis.
    a = np.array([0.0, 1.0, 0.0])
    frames = {}
    for i, p in zip(beam.node_ids, beam.coords, strict=True):
        r = (p - a) - ((p - a) @ [0, 0, 1.0]) * np.array([0, 0, 1.0])
        r /= np.linalg.norm(r)
        frames[int(i)] = np.column_stack([r, np.cross([0, 0, 1.0], r), [0, 0, 1.0]])
    k_loc, m_loc = _local(beam, frames)
    extra = "*Nset, nset=all, generate\n1, 7, 1\n*Transform, nset=all, type=C\n0, 1, 0, 0, 1, 5\n"
    (tmp_path / "c.inp").write_text(_nodes_inp(beam.node_ids, beam.coords, extra))
    _write_labelled(tmp_path / "c_STIF1.mtx", k_loc, beam.dofs)
    _write_labelled(tmp_path / "c_MASS1.mtx", m_loc, beam.dofs)
    back = abaqus.read([tmp_path / "c.inp"])
    assert abs(back.K - beam.K).max() <= 1e-12 * abs(beam.K).max()
    assert abs(back.M - beam.M).max() <= 1e-12 * abs(beam.M).max()
    # A node on the axis has no radial direction.
    bad = extra.replace("0, 1, 0, 0, 1, 5", "0, 0, 0, 1, 0, 0")
    (tmp_path / "c.inp").write_text(_nodes_inp(beam.node_ids, beam.coords, bad))
    with pytest.raises(ModelError, match=r"c\.inp line \d+: .*node 1 lies on the cylinder axis"):
        abaqus.read([tmp_path / "c.inp"])


def test_single_instance_positioning(beam, tmp_path):
    # Part coordinates p; the instance translates by t, then rotates by 30° about a→b.
    t, a, b, ang = np.array([0.5, -1.0, 2.0]), np.array([1.0, 0, 0]), np.array([1.0, 2, 2]), 30.0
    R = Rotation.from_rotvec(np.radians(ang) * (b - a) / np.linalg.norm(b - a)).as_matrix()
    part = (beam.coords - a) @ R - t + a  # x = R (p + t − a) + a  ⇔  p = Rᵀ(x − a) − t + a
    nodes = "\n".join(f"{i}, {x!r}, {y!r}, {z!r}"
                      for i, (x, y, z) in zip(beam.node_ids, part.tolist(), strict=True))
    deck = (
        "*Heading\n** part/instance deck\n*Part, name=beam\n*Node, nset=Everything\n"
        f"{nodes}\n*Element, type=B31, elset=Beams\n"
        + "\n".join(f"{e}, {e}, {e + 1}" for e in range(1, 7))
        + "\n*End Part\n*Assembly, name=Assembly\n*Instance, name=beam-1, part=beam\n"
        f"{t[0]}, {t[1]}, {t[2]}\n{a[0]}, {a[1]}, {a[2]}, {b[0]}, {b[1]}, {b[2]}, {ang}\n"
        "*End Instance\n*Nset, nset=Tip, instance=beam-1\n 7,\n*End Assembly\n"
    )
    (tmp_path / "p.inp").write_text(deck)
    _write_labelled(tmp_path / "p_STIF1.mtx", beam.K, beam.dofs)  # global directions
    _write_labelled(tmp_path / "p_MASS1.mtx", beam.M, beam.dofs)
    back = abaqus.read([tmp_path / "p.inp"])
    assert np.allclose(back.coords, beam.coords, atol=1e-12)
    assert abs(back.K - beam.K).max() == 0
    assert back.element_kinds == {"B31": 6}
    assert back.groups["tip"].tolist() == [7] and back.groups["beams"].size == 7
    # A second instance with nodes is reported, not guessed.
    two = deck.replace("*End Instance\n", "*End Instance\n*Instance, name=beam-2, part=beam\n"
                       "*End Instance\n", 1)
    (tmp_path / "p.inp").write_text(two)
    with pytest.raises(ModelError, match=r"p\.inp: 2 part instances .*beam-1, beam-2"):
        abaqus.read([tmp_path / "p.inp"])


def test_mm_tonne_second(rotor, rotor_files, tmp_path):
    # The rotor deck rewritten in mm–t–s: coordinates ×1e3, ρ in t/mm³, E in N/mm², K in
    # N/mm (×1e-3) and M in t (×1e-3).
    inp, stif, mass = rotor_files
    out, in_nodes = [], False
    for line in inp.read_text().splitlines():
        s = line.strip()
        if s.startswith("*"):
            in_nodes = s.lower() == "*node"
        elif in_nodes:
            f = s.split(",")
            line = f[0] + ", " + ", ".join(repr(1e3 * float(v)) for v in f[1:])
        elif s == "7850.,":
            line = "7.85e-09,"
        elif s == "2.1e+11, 0.3":
            line = "210000., 0.3"
        out.append(line)
    (tmp_path / "mm.inp").write_text("\n".join(out) + "\n")
    for src, dst in ((stif, "mm_STIF1.mtx"), (mass, "mm_MASS1.mtx")):
        rows = np.loadtxt(src)
        (tmp_path / dst).write_text("".join(f"{int(r)} {int(c)} {1e-3 * v!r}\n"
                                            for r, c, v in rows.tolist()))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the unit-sanity check must not fire
        mm = abaqus.read([tmp_path / "mm.inp"], units="mm-t-s")
    assert np.allclose(mm.coords, rotor.coords, rtol=1e-12, atol=1e-15)
    assert abs(mm.K - rotor.K).max() <= 1e-12 * abs(rotor.K).max()
    assert abs(mm.M - rotor.M).max() <= 1e-12 * abs(rotor.M).max()
    assert mm.metadata["materials"]["steel"]["density"] == pytest.approx(7850.0, rel=1e-12)
    assert mm.metadata["materials"]["steel"]["elastic"][0] == pytest.approx(2.1e11, rel=1e-12)
    assert mm.metadata["units"].startswith("SI (converted from mm-t-s")
    # Read as SI by mistake, the density check warns.
    with pytest.warns(UserWarning, match="mm-t-s"):
        abaqus.read([tmp_path / "mm.inp"])


# ------------------------------------------------------------------------ deck features
def test_deck_features(tmp_path):
    (tmp_path / "more.inp").write_text("** included nodes\n 5, 4.0, 0, 0\n")
    (tmp_path / "d.inp").write_text(
        "*HEADING\nthis heading line is free text, 1, 2\n"
        "*node,\n  nset=FIRST\n1, 0., 0., 0.\n2, 1.0, 0., 0.\n3, 2.0, 0.\n4, 3.0, 0, 0\n"
        "*Node\n*include, input=more.inp\n"
        "*ELEMENT, TYPE=S4R, ELSET=Plates\n10, 1, 2,\n 3, 4\n"
        "*Element, type=MASS, elset=lumps\n11, 5\n"
        "*Nset, nset=gen, generate\n 1, 5, 2\n*NSET, NSET=Both\ngen, first\n"
        "*Elset, elset=all\nplates, lumps\n*Nset, nset=ofall, elset=all\n"
        "*Boundary\ngen, ENCASTRE\n4, 1, 3\n"
        "*Material, name=Al\n*Density\n2700., 20.\n*Elastic\n7e10, 0.33\n"
        "*Shell Section, elset=plates, material=al\n0.002, 5\n"
    )
    d = abaqus_inp.read_inp(tmp_path / "d.inp")
    assert d.node_ids.tolist() == [1, 2, 3, 4, 5]
    assert d.nodes[3].tolist() == [2.0, 0.0, 0.0] and d.nodes[5][0] == 4.0
    assert d.elements[10] == ("S4R", (1, 2, 3, 4))
    assert d.nsets["gen"].tolist() == [1, 3, 5]
    assert d.nsets["both"].tolist() == [1, 2, 3, 4, 5]
    assert d.nsets["ofall"].tolist() == [1, 2, 3, 4, 5]
    assert d.elsets["all"].tolist() == [10, 11]
    assert d.groups()["plates"].tolist() == [1, 2, 3, 4]
    assert d.materials == {"al": {"density": 2700.0, "elastic": (7e10, 0.33)}}
    assert d.sections[0]["material"] == "al" and d.sections[0]["data"] == [["0.002", "5"]]
    assert d.boundaries[1] == (1, 2, 3, 4, 5, 6) and d.boundaries[4] == (1, 2, 3)
    active, unknown = d.node_dofs()
    assert active[1] == {1, 2, 3, 4, 5, 6} and active[5] == {1, 2, 3} and not unknown


def test_internal_nodes_are_condensed_or_reported(beam, tmp_path):
    # An internal node (label -1, one massless DOF) joins node 1 ux and node 2 ux by two
    # springs k in series: condensed, it leaves a spring k/2 between them.
    k = 1e7
    dofs = beam.dofs
    i1 = int(np.nonzero((dofs[:, 0] == 1) & (dofs[:, 1] == 1))[0][0])
    i2 = int(np.nonzero((dofs[:, 0] == 2) & (dofs[:, 1] == 1))[0][0])
    extra = [f"-1,1, -1,1, {2 * k!r}", f"-1,1, 1,1, {-k!r}", f"-1,1, 2,1, {-k!r}"]
    K = beam.K.tolil()
    K[i1, i1] += k
    K[i2, i2] += k
    (tmp_path / "i.inp").write_text(_nodes_inp(beam.node_ids, beam.coords))
    _write_labelled(tmp_path / "i_STIF1.mtx", K.tocsr(), dofs, extra)
    _write_labelled(tmp_path / "i_MASS1.mtx", beam.M, dofs)
    back = abaqus.read([tmp_path / "i.inp"])
    expect = beam.K.tolil()
    for a_, b_, v in ((i1, i1, k / 2), (i2, i2, k / 2), (i1, i2, -k / 2), (i2, i1, -k / 2)):
        expect[a_, b_] += v
    assert abs(back.K - expect.tocsr()).max() <= 1e-12 * abs(beam.K).max()
    assert back.metadata["internal_dofs_condensed"] == 1
    # A Lagrange multiplier (zero diagonal) cannot be condensed: reported.
    lag = ["-1,1, 1,1, 1.0", "-1,1, 2,1, -1.0"]
    _write_labelled(tmp_path / "i_STIF1.mtx", beam.K, dofs, lag)
    with pytest.raises(ModelError, match=r"node -1 DOF|singular stiffness block"):
        abaqus.read([tmp_path / "i.inp"])


# ------------------------------------------------------------------------ bad files
def test_malformed_inp_names_file_line_and_field(tmp_path):
    bad = tmp_path / "block.inp"
    bad.write_text("*Heading\n*Node\n1, 0., 0., 0.\n2, 0.5, abc, 0.\n")
    with pytest.raises(ModelError, match=r"block\.inp line 4: \*Node entry: expected "
                                         r"'id, x, y, z', got '2, 0.5, abc, 0.'"):
        abaqus_inp.read_inp(bad)
    bad.write_text("*Node\n1.5, 0, 0, 0\n")
    with pytest.raises(ModelError, match=r"block\.inp line 2: \*Node entry.*integer id"):
        abaqus_inp.read_inp(bad)
    bad.write_text("*Node\n1, 0, 0, 0\n*Element, type=C3D4\n1, 1, 2, x, 4\n")
    with pytest.raises(ModelError, match=r"block\.inp line 4: \*Element entry"):
        abaqus_inp.read_inp(bad)
    bad.write_text("*Node\n1, 0, 0, 0\n*Element, type=C3D4\n1, 1, 2, 3, 4\n")
    with pytest.raises(ModelError, match=r"line 4: element 1 \(C3D4\) uses node 2"):
        abaqus_inp.read_inp(bad)
    bad.write_text("*Node\n1, 0, 0, 0\n2, 1, 0, 0\n1, 2, 0, 0\n")
    with pytest.raises(ModelError, match=r"line 4: node 1 defined twice \(first at block\.inp "
                                         r"line 2\)"):
        abaqus_inp.read_inp(bad)
    bad.write_text("*Nset, nset=a, generate\n1, 10, 0\n")
    with pytest.raises(ModelError, match=r"line 2: \*Nset, generate entry"):
        abaqus_inp.read_inp(bad)
    bad.write_text("*Node\n1, 0, 0, 0\n*Element, type=C3D20\n1, 1, 1,\n")
    with pytest.raises(ModelError, match=r"line 4: \*Element entry ends with a comma"):
        abaqus_inp.read_inp(bad)
    bad.write_text("*Density\n7850.\n")
    with pytest.raises(ModelError, match=r"line 2: \*Density data outside a \*Material"):
        abaqus_inp.read_inp(bad)
    bad.write_text("*Node\n1, 0, 0, 0\n*Transform, nset=nowhere\n1, 0, 0, 0, 1, 0\n")
    with pytest.raises(ModelError, match=r"line 4: \*Transform, nset=nowhere: no such node set"):
        abaqus_inp.read_inp(bad)
    bad.write_text("*Include, input=missing.inp\n")
    with pytest.raises(ModelError, match=r"block\.inp line 1: included file 'missing\.inp'"):
        abaqus_inp.read_inp(bad)


def test_malformed_and_truncated_mtx(block_files, beam, tmp_path):
    inp, stif, mass = block_files
    lines = stif.read_text().splitlines()
    cut = tmp_path / "cut_STIF1.mtx"

    def read_cut(text, m=mass):
        cut.write_text(text)
        return abaqus.read_abaqus(inp=inp, stiffness=cut, mass=m)

    # A bad value and a short line, by line number.
    with pytest.raises(ModelError, match=r"cut_STIF1\.mtx line 3: matrix entry: field 3 "
                                         r"\(value\) is not a number"):
        read_cut("\n".join(lines[:2] + ["2 1 7.8e+0x"] + lines[3:]) + "\n")
    with pytest.raises(ModelError, match=r"cut_STIF1\.mtx line 2: matrix entry: expected "
                                         r"'row col value'"):
        read_cut("\n".join(lines[:1] + ["1 2"] + lines[2:]) + "\n")
    # Truncated mid-line (no final newline).
    with pytest.raises(ModelError, match=r"line 22042: the file ends in the middle of a line"):
        read_cut("\n".join(lines)[:-3])
    # Truncated at a line boundary: the last rows' diagonals are missing.
    with pytest.raises(ModelError, match=r"no stiffness diagonal entry for .* node 214 uz"):
        read_cut("\n".join(lines[:-1]) + "\n")
    # Cut at a line pair in the middle: diagonals of the later rows are missing.
    with pytest.raises(ModelError, match=r"no stiffness diagonal entry for 372 DOF"):
        read_cut("\n".join(lines[:11000]) + "\n")
    # One off-diagonal line lost: its mirror entry has no partner.
    with pytest.raises(ModelError, match=r"line 10999: stiffness: 21398 off-diagonal entries "
                                         r"have their mirror entry and 1 do not"):
        read_cut("\n".join(lines[:10999] + lines[11000:]) + "\n")
    # Fewer equations than the deck implies.
    short = [ln for ln in lines if max(map(int, ln.split()[:2])) <= 600]
    with pytest.raises(ModelError, match=r"600 equations, but blockC3D4\.inp implies 642 "
                                         r"\(214 nodes × 3 DOF"):
        read_cut("\n".join(short) + "\n")
    # A duplicated entry.
    with pytest.raises(ModelError, match=r"line 4: stiffness entry duplicates the one on line 1"):
        read_cut("\n".join(lines[:3] + lines[:1] + lines[3:]) + "\n")
    # Labelled form: a node of the deck's elements missing from the matrices.
    paths = abaqus.write(beam, tmp_path / "b")
    deck = paths[0].read_text() + "*Element, type=B31\n1, 1, 2\n2, 6, 7\n"
    paths[0].write_text(deck)
    keep = [ln for ln in paths[1].read_text().splitlines() if not ln.startswith("7,")
            and ", 7," not in ln]
    paths[1].write_text("\n".join(keep) + "\n")
    with pytest.raises(ModelError, match=r"b_STIF1\.mtx: no stiffness diagonal entry for 6 DOF "
                                         r"\(e\.g\. node 7 ux"):
        abaqus.read(paths)
    mass_keep = [ln for ln in paths[2].read_text().splitlines() if not ln.startswith("7,")
                 and ", 7," not in ln]
    paths[2].write_text("\n".join(mass_keep) + "\n")
    with pytest.raises(ModelError, match=r"b_STIF1\.mtx: no entries for node 7 ux, which the "
                                         r"elements of b\.inp give that node"):
        abaqus.read(paths)
    # A labelled line with a field missing.
    paths[1].write_text("1,1, 1,1, 1.0\n1,2, 1,1\n")
    with pytest.raises(ModelError, match=r"b_STIF1\.mtx line 2: matrix entry: expected 'row node"):
        abaqus.read(paths)


def test_read_needs_roles(rotor_files, tmp_path):
    inp, stif, mass = rotor_files
    with pytest.raises(ModelError, match="two stiffness files"):
        abaqus.read([inp, stif, stif])
    with pytest.raises(ModelError, match=r"needs its \.inp"):
        abaqus.read([stif, mass])
    odd = tmp_path / "matrix.mtx"
    odd.write_text(stif.read_text()[:200].rsplit("\n", 1)[0] + "\n")
    with pytest.raises(ModelError, match="STIF or MASS"):
        abaqus.read([inp, odd, mass])
    bare = tmp_path / "bare.inp"
    bare.write_text("*Node\n1, 0, 0, 0\n")
    with pytest.raises(ModelError, match="coordinate form .* no elements"):
        abaqus.read_abaqus(inp=bare, stiffness=stif, mass=mass)


def test_constrained_dof_penalty_or_left_out(beam, tmp_path):
    # Node 1 clamped: Abaqus writes 1e36 on the diagonal of a held DOF ...
    first = beam.dofs[:, 0] == 1
    K = beam.K.tolil()
    for i in np.nonzero(first)[0]:
        K[i, i] = 1e36
    elements = "*Element, type=B31\n" + "\n".join(f"{e}, {e}, {e + 1}" for e in range(1, 7))
    deck = _nodes_inp(beam.node_ids, beam.coords, elements + "\n*Boundary\n1, ENCASTRE\n")
    (tmp_path / "h.inp").write_text(deck)
    _write_labelled(tmp_path / "h_STIF1.mtx", K.tocsr(), beam.dofs)
    _write_labelled(tmp_path / "h_MASS1.mtx", beam.M, beam.dofs)
    pen = abaqus.read([tmp_path / "h.inp"])
    keep = np.nonzero(~first)[0]
    assert pen.n_dof == 36 and pen.metadata["constrained_dofs"].shape == (6, 2)
    assert abs(pen.K - beam.K[keep][:, keep]).max() == 0
    assert pen.admissible_rigid_motions()[0].shape[1] == 0
    # ... and a file that leaves the held DOF out reads the same, because *Boundary says so.
    sub = beam.dofs[keep]
    _write_labelled(tmp_path / "h_STIF1.mtx", beam.K[keep][:, keep], sub)
    _write_labelled(tmp_path / "h_MASS1.mtx", beam.M[keep][:, keep], sub)
    out = abaqus.read([tmp_path / "h.inp"])
    assert np.array_equal(out.dofs, pen.dofs) and abs(out.K - pen.K).max() == 0
    assert out.metadata["constrained_dofs"].tolist() == [[1, c] for c in range(1, 7)]
    # Without the *Boundary the missing node is a truncated file.
    (tmp_path / "h.inp").write_text(deck.replace("1, ENCASTRE", "1, 1, 3"))
    with pytest.raises(ModelError, match=r"h_STIF1\.mtx: no entries for node 1 rx"):
        abaqus.read([tmp_path / "h.inp"])
