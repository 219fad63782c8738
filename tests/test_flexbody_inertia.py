"""Inertia terms of the unrestrained model, against closed-form integrals.

References: the mean-axis conditions of free-free modes (P = TᵀMΦ = 0, H₀ = RθᵀMΦ = 0;
Canavin & Likins 1977, J. Spacecraft 14(12)); for a body whose points move by u, the exact
inertia J = ∫ρ(|x+u|²I − (x+u)(x+u)ᵀ)dV, first moment ∫ρ(x+u)dV and coupling H = ∫ρ(x+u)×φ dV,
here evaluated in closed form for linear fields on a box and for a polynomial deflection of a
uniform beam.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.spatial import Delaunay

from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.fem.model import FEModel
from flexrocket.flexbody.fields import linear_fields
from flexrocket.flexbody.inertia import inertia_terms, is_solid_model
from flexrocket.flexbody.reduce import reduce_model
from test_femodel import beam_model

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"


@pytest.fixture(scope="module")
def vehicle_model():
    return mesh_vehicle(load_vehicle(EXAMPLE))


def tet_box(a=(0.8, 0.5, 0.3), n=(4, 3, 2), rho=2000.0, E=1e9, nu=0.3) -> FEModel:
    """Box [0,a0]×[0,a1]×[0,a2] of linear tetrahedra (constant strain, consistent mass)."""
    grids = [np.linspace(0, ai, ni + 1) for ai, ni in zip(a, n, strict=True)]
    X = np.stack(np.meshgrid(*grids, indexing="ij"), -1).reshape(-1, 3)
    # A tiny shear of the grid breaks Delaunay ties; it does not change the box's volume.
    tets = Delaunay(X + 1e-9 * X[:, [1, 2, 0]]).simplices
    nn = X.shape[0]
    lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    D = np.zeros((6, 6))
    D[:3, :3] = lam
    D[np.arange(3), np.arange(3)] += 2 * mu
    D[np.arange(3, 6), np.arange(3, 6)] = mu
    rows, cols, kv, mv = [], [], [], []
    for tet in tets:
        xe = X[tet]
        A = np.column_stack([np.ones(4), xe])
        vol = abs(np.linalg.det(A)) / 6
        if vol < 1e-14:
            continue
        grad = np.linalg.inv(A)[1:]  # (3, 4) ∂N/∂x
        B = np.zeros((6, 12))
        for i in range(4):
            gx, gy, gz = grad[:, i]
            B[:, 3 * i:3 * i + 3] = [[gx, 0, 0], [0, gy, 0], [0, 0, gz],
                                     [gy, gx, 0], [0, gz, gy], [gz, 0, gx]]
        ke = vol * B.T @ D @ B
        ms = rho * vol / 20 * (np.ones((4, 4)) + np.eye(4))
        me = np.kron(ms, np.eye(3))
        dof = (3 * tet[:, None] + np.arange(3)).ravel()
        rows.append(np.repeat(dof, 12))
        cols.append(np.tile(dof, 12))
        kv.append(ke.ravel())
        mv.append(me.ravel())
    r, c = np.concatenate(rows), np.concatenate(cols)
    K = sp.csr_matrix((np.concatenate(kv), (r, c)), shape=(3 * nn, 3 * nn))
    M = sp.csr_matrix((np.concatenate(mv), (r, c)), shape=(3 * nn, 3 * nn))
    ids = np.arange(1, nn + 1)
    dofs = np.column_stack([np.repeat(ids, 3), np.tile([1, 2, 3], nn)])
    return FEModel(M=M, K=0.5 * (K + K.T), node_ids=ids, coords=X, dofs=dofs)


def test_free_free_shapes_are_mean_axes_and_fin_shapes_are_not(vehicle_model):
    body = reduce_model(vehicle_model, "free-free:bending-y,bending-z,torsion+"
                                       "fin-root-clamped:flap,torsion")
    ff, fin = slice(0, 3), slice(3, None)
    scale_p = np.sqrt(body.mass)  # ‖P_k‖ ≤ √m for a mass-normalized shape
    scale_h = np.sqrt(np.trace(body.J0))
    assert np.abs(body.P[:, ff]).max() < 1e-10 * scale_p
    assert np.abs(body.H0[:, ff]).max() < 1e-10 * scale_h
    # Root-clamped fin shapes carry the fin's momentum: P and H₀ are of order √(m_fin).
    assert np.linalg.norm(body.P[:, fin], axis=0).min() > 1e-3 * scale_p
    assert np.linalg.norm(body.H0[:, fin], axis=0).min() > 1e-3 * scale_h
    # The reduced model keeps the full model's first frequencies (bending pair, torsion).
    assert body.frequencies_reduced_hz[0] == pytest.approx(body.frequencies_full_hz[0],
                                                           rel=1e-6)
    # Its mass matrix is symmetric positive definite at a deformed state.
    q = 1e-2 * np.random.default_rng(0).standard_normal(body.n_q)
    Mg = body.generalized_mass(q)
    assert np.abs(Mg - Mg.T).max() < 1e-14 * np.abs(Mg).max()
    assert np.linalg.eigvalsh(Mg).min() > 0
    assert body.inertia_method == "consistent-nodal-cross"


def test_rigid_terms_equal_the_fe_mass_properties(vehicle_model):
    body = reduce_model(vehicle_model, "free-free:2")
    mp = vehicle_model.mass_properties()
    assert body.mass == pytest.approx(mp.mass, rel=1e-13)
    assert np.allclose(body.c / body.mass, mp.cg, atol=1e-12)
    # J₀ about the origin = J_cg + m(|c|²I − ccᵀ) (parallel axes).
    c = mp.cg
    j_o = mp.inertia_cg + mp.mass * (c @ c * np.eye(3) - np.outer(c, c))
    assert np.allclose(body.J0, j_o, rtol=1e-12, atol=1e-12 * np.abs(j_o).max())


def _box_integrals(a, rho):
    """∫ρ x_i x_j dV and ∫ρ x_i dV over the box [0,a0]×[0,a1]×[0,a2]."""
    a = np.asarray(a)
    V = np.prod(a)
    first = rho * V * a / 2
    second = rho * V * np.outer(a, a) / 4
    second[np.diag_indices(3)] = rho * V * a**2 / 3
    return rho * V, first, second


def test_solid_model_inertia_is_exact_for_linear_fields():
    a, rho = (0.8, 0.5, 0.3), 2000.0
    model = tet_box(a, rho=rho)
    assert is_solid_model(model)
    Phi = linear_fields(model)[:, [7, 2]]  # u = e_z y  and  u = e_x z
    terms = inertia_terms(model, Phi)
    assert terms.inertia_method == "exact"
    m, s1, s2 = _box_integrals(a, rho)
    # J2_kl = ∫ρ [u_k]ˣᵀ[u_l]ˣ dV = ∫ρ (u_k·u_l I − u_l u_kᵀ) dV.
    # u_1 = e_z y, u_2 = e_x z:  u_1·u_1 = y², u_1 u_1ᵀ = y² e_z e_zᵀ.
    J2_11 = s2[1, 1] * (np.eye(3) - np.diag([0, 0, 1]))
    assert np.allclose(terms.J2[0, 0], J2_11, rtol=1e-12, atol=1e-12 * s2.max())
    # u_1·u_2 = 0, u_2 u_1ᵀ = y z e_x e_zᵀ → J2_12 = −∫ρ y z dV · e_x e_zᵀ.
    J2_12 = -s2[1, 2] * np.outer([1, 0, 0], [0, 0, 1])
    assert np.allclose(terms.J2[0, 1], J2_12, atol=1e-12 * s2.max())
    # J1_k = ∫ρ (2 x·u_k I − x u_kᵀ − u_k xᵀ) dV;  x·u_1 = z y.
    x_u = s2[2, 1]
    J1_1 = 2 * x_u * np.eye(3) - np.outer([s2[0, 1], s2[1, 1], s2[2, 1]], [0, 0, 1])
    J1_1 = J1_1 - np.outer([0, 0, 1], [s2[0, 1], s2[1, 1], s2[2, 1]])
    assert np.allclose(terms.J1[0], J1_1, rtol=1e-12, atol=1e-12 * s2.max())
    # H1_k[:, l] = ∫ρ u_k × u_l dV: u_1 × u_2 = y z (e_z × e_x) = y z e_y.
    assert np.allclose(terms.H1[0][:, 1], [0, s2[1, 2], 0], atol=1e-12 * s2.max())
    # P_k = ∫ρ u_k: P_1 = ∫ρ y e_z.
    assert np.allclose(terms.P[:, 0], [0, 0, s1[1]], rtol=1e-12)
    assert terms.mass == pytest.approx(m, rel=1e-12)


def test_beam_inertia_approximation_converges_under_refinement():
    # A slender uniform tube along −x with the deflection w(x) = (s/L)² e_z (s = −x), θ_y =
    # dw/ds: J2_xx = J2_yy = ∫ρA w² ds = ρAL/5, J1_xz = −∫ρA x w ds = ρAL²/4 (x = −s). The
    # section's own rotary terms, which the approximation does not get right, are
    # O((r/L)²) = 1e-5 of these here (at r/L = 1/40 they were 2e-3).
    errors = []
    for n in (2, 4, 8, 16, 32):
        model = beam_model(n=n, ro=0.0075, ri=0.0065)
        L = -model.coords[:, 0].min()
        s = -model.coords[model.dof_node_index, 0]
        comp = model.dofs[:, 1]
        phi = np.where(comp == 3, (s / L) ** 2, 0.0) + np.where(comp == 5, 2 * s / L**2, 0.0)
        terms = inertia_terms(model, phi[:, None])
        mass = terms.mass
        err = max(abs(terms.J2[0, 0, 0, 0] / (mass / 5) - 1),
                  abs(terms.J2[0, 0, 1, 1] / (mass / 5) - 1),
                  abs(terms.J1[0, 0, 2] / (mass * L / 4) - 1))
        errors.append(err)
    assert terms.inertia_method == "consistent-nodal-cross"
    assert all(b < a for a, b in zip(errors[:-1], errors[1:], strict=True))
    assert errors[-1] < 1e-3
    assert errors[0] > 50 * errors[-1]
