"""Mesher: the example vehicle's detailed FE model.

References: the analytic mass properties of the geometry (`geometry.mass_properties`, itself
checked against textbook formulas in test_geometry.py); Leissa (1973, J. Sound Vib. 31(3),
257–293) for the square cantilever plate, λ₁ = ωa²√(ρt/D) = 3.4917 (ν = 0.3); Blevins'
free-free beam for the body.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.fem.modal import fin_root_clamped_modes, free_free_modes
from flexrocket.fem.model import rigid_residual
from flexrocket.geometry import mass_properties

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle(EXAMPLE)


@pytest.fixture(scope="module")
def model(vehicle):
    return mesh_vehicle(vehicle)


def test_model_is_of_the_papers_size(model):
    # The paper's ANSYS model: 390 nodes, > 2000 DOF.
    assert 200 <= model.n_nodes <= 1000
    assert model.n_dof > 2000
    assert set(model.fin_groups) == {"fin-1", "fin-2", "fin-3", "fin-4"}
    assert model.element_kinds["shell-mitc4"] == 4 * 10 * 6


def test_rigid_body_properties_match_the_geometry(vehicle, model):
    ref = mass_properties(vehicle)
    mp = model.mass_properties()
    assert mp.mass == pytest.approx(ref.mass, rel=5e-3)
    assert mp.cg_station == pytest.approx(ref.cg_station, rel=5e-3)
    assert np.abs(mp.cg[1:]).max() < 1e-9
    for i in range(3):
        assert mp.inertia_cg[i, i] == pytest.approx(ref.inertia_cg[i, i], rel=5e-3)
    off = mp.inertia_cg - np.diag(np.diag(mp.inertia_cg))
    assert np.abs(off).max() < 1e-9 * mp.inertia_cg[1, 1]


def test_rigid_modes(model):
    # ‖K·R‖ against ‖K‖‖R‖, and exactly six zero-energy modes.
    assert rigid_residual(model) < 1e-12
    res = free_free_modes(model, 6, identify=False)
    assert res.n_rigid == 6
    assert res.eigenvalues[6] > 1e3  # the first elastic mode is far from zero (> 5 Hz)


def test_thickness_split_equals_a_fresh_mesh(vehicle, model):
    t_new = 0.0047
    fins = tuple(dataclasses.replace(f, thickness=t_new) for f in vehicle.fins)
    fresh = mesh_vehicle(dataclasses.replace(vehicle, fins=fins))
    added = model.with_fin_thickness(t_new)
    for a, b in ((added.K, fresh.K), (added.M, fresh.M)):
        assert spla.norm(a - b) <= 1e-12 * spla.norm(b)
    assert added.thickness_split.parts[0].thickness == t_new
    mp_a, mp_f = added.mass_properties(), fresh.mass_properties()
    assert mp_a.mass == pytest.approx(mp_f.mass, rel=1e-12)


def test_first_modes_are_identified(model):
    res = free_free_modes(model, 20)
    kinds = res.kinds[6:]
    assert kinds[:2] == ("bending-y", "bending-z")
    assert res.frequencies_hz[6] == pytest.approx(res.frequencies_hz[7], rel=1e-6)
    assert "torsion" in kinds and "axial" in kinds
    assert any(k == "fin-flap" for k in kinds)
    clamped = fin_root_clamped_modes(model, 2)
    for name, r in clamped.items():
        fin = int(name.split("-")[1])
        assert r.kinds == ("fin-flap", "fin-torsion")
        assert r.fins == (fin, fin)
        # Each fin's modes move only that fin.
        others = ~model.group_dof_mask(name)
        assert np.all(r.shapes[others] == 0)
    f1 = [r.frequencies_hz[0] for r in clamped.values()]
    assert np.ptp(f1) < 1e-6 * f1[0]  # identical fins, identical frequencies


def test_square_fin_clamped_at_its_root_is_leissas_cantilever_plate(vehicle, validation):
    # A square fin (root chord = tip chord = span, no sweep) clamped at the root is a
    # C-F-F-F square plate: λ₁ = 3.4917, λ₂ = 8.5246 (Leissa 1973).
    a = 0.16
    mat = dataclasses.replace(vehicle.fins[0].material, nu=0.3)  # Leissa's ν
    fin = dataclasses.replace(vehicle.fins[0], root_chord=a, tip_chord=a, span=a, sweep=0.0,
                              position=2.8, material=mat)
    mesh = dataclasses.replace(vehicle.mesh, fin_chordwise=12, fin_spanwise=12)
    model = mesh_vehicle(dataclasses.replace(vehicle, fins=(fin,), mesh=mesh))
    res = fin_root_clamped_modes(model, 2)["fin-1"]
    D = mat.E * fin.thickness**3 / (12 * (1 - mat.nu**2))
    lam = 2 * np.pi * res.frequencies_hz * a**2 * np.sqrt(mat.rho * fin.thickness / D)
    assert lam[0] == pytest.approx(3.4917, rel=0.015)
    assert lam[1] == pytest.approx(8.5246, rel=0.015)
    validation("fin on the vehicle, root clamped, λ₁", "Leissa 1973 C-F-F-F plate 3.4917",
               lam[0] / 3.4917 - 1, "1.5 %")
    validation("fin on the vehicle, root clamped, λ₂", "Leissa 1973 C-F-F-F plate 8.5246",
               lam[1] / 8.5246 - 1, "1.5 %")


def test_body_bending_converges_under_refinement(vehicle):
    # First free-free bending frequency at three body densities: the changes shrink
    # (monotone convergence) and the default mesh is within 0.5 % of the finest.
    freqs = []
    for h in (0.12, 0.06, 0.03, 0.015):
        mesh = dataclasses.replace(vehicle.mesh, body_element_length=h)
        m = mesh_vehicle(dataclasses.replace(vehicle, mesh=mesh))
        freqs.append(free_free_modes(m, 2, identify=False).frequencies_hz[6])
    d = np.abs(np.diff(freqs))
    assert d[1] < d[0] and d[2] < d[1]
    assert freqs[2] == pytest.approx(freqs[3], rel=5e-3)


def test_pointed_fins_mesh_and_keep_their_mass(vehicle):
    # A delta fin (tip chord 0) is meshed to where its chord is 2 % of the root's; the tip
    # left out is 0.04 % of the panel, so the analytic mass properties still hold to 0.5 %.
    fins = (dataclasses.replace(vehicle.fins[0], tip_chord=0.0),)
    delta = dataclasses.replace(vehicle, fins=fins)
    model = mesh_vehicle(delta)
    assert any("pointed tip" in n for n in model.metadata["notes"])
    ref, mp = mass_properties(delta), model.mass_properties()
    assert mp.mass == pytest.approx(ref.mass, rel=5e-3)
    assert mp.inertia_cg[0, 0] == pytest.approx(ref.inertia_cg[0, 0], rel=5e-3)
    clamped = fin_root_clamped_modes(model, 2)["fin-1"]
    assert clamped.kinds[0] == "fin-flap"
