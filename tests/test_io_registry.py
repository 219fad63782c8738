"""Format detection, round trips through every writable format, groups, and a vehicle TOML
that names an imported FE model in place of the mesher.

Reference: the meshed model itself — written in each format and read back it must be the same
model (matrices to the format's print precision, DOF table, node coordinates, groups), and an
imported copy must give the same modes downstream.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from flexrocket.case import load_model
from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.cli import main
from flexrocket.errors import ConfigError, ModelError
from flexrocket.fem.io import apply_groups, detect_family, read_model, write_model
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.fem.modal import fin_root_clamped_modes, free_free_modes

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"


@pytest.fixture(scope="module")
def meshed():
    return mesh_vehicle(load_vehicle(EXAMPLE))


FIXTURE_SETS = {
    "nastran": ["nastran/sol103_swept_plane.pch1", "nastran/sol103_swept_plane.bdf"],
    "abaqus": ["exudyn-rotor/rotorDiscTest.inp", "exudyn-rotor/rotorDiscTestSTIF1.mtx",
               "exudyn-rotor/rotorDiscTestMASS1.mtx"],
    "ansys": ["acceptance/ansys/file.full", "acceptance/ansys/HexBeam.cdb"],
    "matrix-market": ["exudyn-rotor/rotorAnsysStiffnessMatrixSparse.txt",
                      "exudyn-rotor/rotorAnsysMassMatrixSparse.txt",
                      "exudyn-rotor/rotorAnsysMatrixDofMappingVector.txt",
                      "exudyn-rotor/rotorAnsysNodalCoordinates.txt"],
}


@pytest.mark.parametrize("family", sorted(FIXTURE_SETS))
def test_format_is_detected_from_the_files(fixtures, family):
    paths = [fixtures / p for p in FIXTURE_SETS[family]]
    assert detect_family(paths) == family
    assert detect_family(paths[::-1]) == family  # order does not matter


def _same(a, b, rtol):
    order_a = np.lexsort((a.dofs[:, 1], a.dofs[:, 0]))
    order_b = np.lexsort((b.dofs[:, 1], b.dofs[:, 0]))
    assert np.array_equal(a.dofs[order_a], b.dofs[order_b])
    for x, y in ((a.M, b.M), (a.K, b.K)):
        xa, yb = x[order_a][:, order_a], y[order_b][:, order_b]
        assert spla.norm(xa - yb) <= rtol * spla.norm(yb)
    ia, ib = np.argsort(a.node_ids), np.argsort(b.node_ids)
    assert np.array_equal(a.node_ids[ia], b.node_ids[ib])
    assert np.allclose(a.coords[ia], b.coords[ib], rtol=0, atol=1e-9)


@pytest.mark.parametrize("suffix, rtol", [
    (".npz", 0.0), (".mtx", 1e-15), (".matrix", 1e-15), (".pch", 1e-10), (".op4", 1e-15),
    (".inp", 1e-15),
])
def test_round_trip_through_each_writable_format(meshed, tmp_path, suffix, rtol):
    written = write_model(meshed, tmp_path / f"rocket{suffix}")
    back = read_model(written)
    _same(back, meshed, rtol)
    for g in ("body", "fin-1", "fin-4"):
        assert np.array_equal(np.sort(back.groups[g]), np.sort(meshed.groups[g]))


def test_user_groups_from_ranges_and_named_sets(meshed):
    fin1 = meshed.groups["fin-1"]
    spec = {"my-fin": f"{fin1.min()}-{fin1.max()}", "same": "group:fin-1",
            "listed": fin1[:3].tolist()}
    m = apply_groups(meshed, spec)
    assert np.array_equal(m.groups["my-fin"], fin1)
    assert np.array_equal(m.groups["same"], fin1)
    with pytest.raises(ModelError, match=r"groups.bad: 'fins' is not a node id"):
        apply_groups(meshed, {"bad": "fins"})
    with pytest.raises(ModelError, match=r"no group 'wing'"):
        apply_groups(meshed, {"bad": "group:wing"})


def _example_text() -> str:
    """The example case without its [motor] table: the imported model (the meshed example's
    matrices) holds the motor's masses already, which a motor naming vehicle point masses
    cannot say of an imported model."""
    import re

    return re.sub(r"\n\[motor\]\n.*?\n\n", "\n", EXAMPLE.read_text(), flags=re.S)


def test_vehicle_toml_names_an_imported_model(meshed, tmp_path):
    written = write_model(meshed, tmp_path / "fe" / "rocket.pch")
    text = _example_text()
    files = ", ".join(f'"fe/{p.name}"' for p in written)
    body = meshed.groups["body"]
    text += (f'\n[fe_model]\nfiles = [{files}]\nformat = "nastran"\n'
             f'[fe_model.groups]\nbody = "{body.min()}-{body.max()}"\n')
    cfg = tmp_path / "imported.toml"
    cfg.write_text(text)
    model = load_model(cfg)
    assert model.metadata["source"] != meshed.metadata["source"]
    f_imp = free_free_modes(model, 6).frequencies_hz
    f_msh = free_free_modes(meshed, 6).frequencies_hz
    assert np.allclose(f_imp, f_msh, rtol=1e-6, atol=1e-6)  # 11 printed digits
    clamped = fin_root_clamped_modes(model, 2)
    assert clamped["fin-3"].kinds == ("fin-flap", "fin-torsion")
    # A wrong key in the table is named.
    cfg.write_text(text.replace("format = ", "formt = "))
    with pytest.raises(ConfigError,
                       match=r"fe_model: unknown key 'formt' \(did you mean 'format'\?\)"):
        load_model(cfg)


def test_cli_model_convert_and_units(fixtures, tmp_path, capsys):
    paths = [str(fixtures / p) for p in FIXTURE_SETS["nastran"]]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(["model", *paths, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["mass_kg"] == pytest.approx(147.8180, rel=1e-6)  # SOURCES.md
    assert out["n_dof"] == 41
    assert out["inertia_cg_kgm2"][2][2] is None  # a planar deck does not define I_zz
    target = tmp_path / "plane.npz"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(["convert", *paths, str(target)]) == 0
        capsys.readouterr()
        assert main(["model", str(target), "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["mass_kg"] == pytest.approx(out["mass_kg"], rel=1e-12)
    assert main(["model", *paths, "--units", "furlong"]) == 2
    assert "unknown unit system" in capsys.readouterr().err
    assert main(["model", *paths, "--format", "catia"]) == 2
    assert "unknown FE format" in capsys.readouterr().err


def test_imported_model_with_key_nodes_flies_like_the_meshed_one(meshed, tmp_path):
    from flexrocket.case import load_case

    def load_flight_vehicle(path):
        return load_case(path).flight_vehicle()

    written = write_model(meshed, tmp_path / "fe" / "rocket.mtx")
    fin2 = int(meshed.groups["fin-2"][10])
    text = _example_text() + (
        "\n[fe_model]\nfiles = [" + ", ".join(f'"fe/{p.name}"' for p in written) + "]\n"
        f"[fe_model.key_nodes]\nfin-2 = {fin2}\n")
    cfg = tmp_path / "imported.toml"
    cfg.write_text(text)
    imported = load_flight_vehicle(cfg)
    meshed_fv = load_flight_vehicle(EXAMPLE)
    names = imported.component_names
    assert imported.key_nodes[names.index("fin-2")] == fin2
    # Same structure and aerodynamics: the same loads in the same flight state, except for
    # fin 2's key node, which was moved (its force is the same, its point of action is not).
    v, w = np.array([250.0, 3.0, -2.0]), np.array([0.1, 0.2, 0.05])
    z = np.zeros(imported.body.n_q)
    Fi, _, _ = imported.aero_loads(v, w, z, z, np.zeros(3), 1.0, 330.0)
    Fm, _, _ = meshed_fv.aero_loads(v, w, z, z, np.zeros(3), 1.0, 330.0)
    others = [i for i, n in enumerate(names) if n != "fin-2"]
    assert np.allclose(Fi[others], Fm[others], rtol=1e-9)
    cfg.write_text(text.replace(f"fin-2 = {fin2}", "fin-2 = 99999999"))
    with pytest.raises(ConfigError, match=r"key_nodes.fin-2: 99999999 is not a node"):
        load_flight_vehicle(cfg)


def test_solid_models_modes_are_identified_along_their_own_axis(fixtures):
    # The HexBeam (ANSYS, SOLID186, 1 × 1 × 5 m along z, clamped at one end): a cantilever's
    # first modes are the two bending modes (equal, square section), then torsion. Beam
    # theory for this square section (J = 0.1406 a⁴, ν = 0.35) puts torsion at 4.3× and the
    # second bending at 6.3× the first bending frequency; the model gives 4.5×. Kinds are named
    # relative to the body's own axis, z.
    from flexrocket.fem.modal import clamped_modes

    model = read_model([fixtures / "acceptance/ansys/file.full",
                        fixtures / "acceptance/ansys/HexBeam.cdb"])
    res = clamped_modes(model, np.zeros(model.n_dof, dtype=bool), 3)
    assert res.kinds == ("bending-x", "bending-y", "torsion")
    assert res.frequencies_hz[0] == pytest.approx(res.frequencies_hz[1], rel=1e-6)
    assert 4.0 < res.frequencies_hz[2] / res.frequencies_hz[0] < 5.0
