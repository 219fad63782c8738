"""Shape selection and reduction: specs, dropped vectors, static shapes, save/load.

References: the Rayleigh–Ritz property (a reduced model's frequencies are upper bounds of the
full model's, equal when the shapes are its modes), and the static response of a free body
under a self-equilibrated load (inertia relief: K u = f − M R (RᵀMR)⁻¹ Rᵀ f).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.errors import ConfigError
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.fem.modal import free_free_modes
from flexrocket.flexbody.body import FlexibleBody
from flexrocket.flexbody.reduce import reduce_model, static_deflection

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"


@pytest.fixture(scope="module")
def model():
    return mesh_vehicle(load_vehicle(EXAMPLE))


def test_free_free_modes_reduce_to_their_own_frequencies(model):
    body = reduce_model(model, "free-free:6")
    full = free_free_modes(model, 6, identify=False).frequencies_hz[6:]
    assert np.allclose(body.frequencies_reduced_hz, full, rtol=1e-8)
    assert np.allclose(body.Mq, np.eye(6), atol=1e-10)
    assert np.allclose(body.Kq, np.diag((2 * np.pi * full) ** 2), rtol=1e-8,
                       atol=1e-8 * (2 * np.pi * full[-1]) ** 2)
    # Modal damping: D = 2ζω in modal coordinates.
    assert np.allclose(np.diag(body.Dq), 2 * 0.02 * 2 * np.pi * full, rtol=1e-8)


def test_ritz_upper_bounds_and_dropped_vectors(model):
    rigid = model.rigid_body_fields()[:, 0]
    ff = free_free_modes(model, 4, identify=False)
    dup = ff.shapes[:, 6] + ff.shapes[:, 7]
    body = reduce_model(model, "free-free:2+fin-root-clamped:flap", vectors=np.column_stack(
        [rigid, dup]), vector_labels=["translation", "sum of the first two"])
    assert body.n_q == 6
    notes = " ".join(body.notes)
    assert "translation: a rigid-body motion" in notes
    assert "sum of the first two: dependent" in notes
    # Rayleigh–Ritz: each reduced frequency bounds the full model's from above.
    full = free_free_modes(model, 6, identify=False).frequencies_hz[6:]
    assert np.all(body.frequencies_reduced_hz >= full * (1 - 1e-9))


def test_static_shape_is_the_inertia_relieved_deflection(model):
    # A uniform acceleration field is balanced by the rigid motion itself: no deflection,
    # and the spec says so rather than keeping a round-off shape.
    with pytest.raises(ConfigError, match="balanced entirely by the rigid-body inertia"):
        reduce_model(model, "static:accel-y")
    # A force at the tail accelerates the free body and bends it: K u = f − M R(RᵀMR)⁻¹Rᵀf.
    load = np.zeros(model.n_dof)
    tail = int(model.node_ids[np.argmin(model.coords[:, 0])])
    load[model.dof_mask([tail], [2])] = 1.0
    u = static_deflection(model, load)
    basis, _ = model.admissible_rigid_motions()
    R = model.rigid_body_fields() @ basis
    MR = model.M @ R
    balanced = load - MR @ np.linalg.solve(R.T @ MR, R.T @ load)
    assert np.linalg.norm(model.K @ u - balanced) < 1e-9 * np.linalg.norm(balanced)
    assert np.abs(MR.T @ u).max() < 1e-12 * np.abs(u).max() * model.mass_properties().mass


def test_zero_load_has_zero_deflection(model):
    # K u = 0 − M R (RᵀMR)⁻¹ Rᵀ 0 = 0: the inertia-relieved deflection of no load is u = 0
    # (not the "balanced entirely by the rigid-body inertia" error of a nonzero balanced load).
    u = static_deflection(model, np.zeros(model.n_dof))
    assert u.shape == (model.n_dof,)
    assert np.abs(u).max() <= 0.0


def test_spin_static_shape_and_save_load(model, tmp_path):
    body = reduce_model(model, "free-free:2+static:spin-y", geometric=True)
    assert body.n_q == 3 and body.Kg_spin is not None
    path = tmp_path / "body.npz"
    body.save(path)
    back = FlexibleBody.load(path)
    q = np.array([1e-3, -2e-3, 5e-4])
    assert np.allclose(back.generalized_mass(q), body.generalized_mass(q), rtol=0, atol=0)
    w = np.array([0.5, 2.0, -1.0])
    assert np.array_equal(back.quadratic_velocity(w, q, q), body.quadratic_velocity(w, q, q))
    assert np.array_equal(back.geometric_stiffness(w), body.geometric_stiffness(w))
    assert back.shape_labels == body.shape_labels


@pytest.mark.parametrize("spec, message", [
    ("free-free:0", "N ≥ 1"),
    ("free-free:wobble", "no such mode"),
    ("fin-root-clamped:flutter", "unknown fin mode kind"),
    ("static:gravity", "unknown load"),
    ("warp:3", "unknown shape set"),
])
def test_bad_specs_name_what_is_wrong(model, spec, message):
    with pytest.raises(ConfigError, match=message):
        reduce_model(model, spec)


def test_a_named_free_free_kind_beyond_the_first_40_modes(example_case):
    """Very thin fins put dozens of fin modes below the body's first torsion: the search for a
    named kind widens (40, 120, 360 modes) instead of failing (modes named by their content,
    `fem.modal`)."""
    model = example_case.model().with_fin_thickness(0.3e-3)
    first = free_free_modes(model, 40)
    assert "torsion" not in first.kinds[first.n_rigid:]
    body = reduce_model(model, "free-free:torsion")
    assert body.n_q == 1 and body.shape_labels[0].startswith("free-free torsion")
