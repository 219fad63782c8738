"""Inertia terms of the unrestrained flexible body, from M, the shapes and node geometry.

The nodal velocity of the floating-frame body (DESIGN §6) is

    V = T v + (Rθ + Σ_k q_k A_k) ω + Φ q̇,

with T, Rθ the rigid fields, A_k = A(φ_k) the cross operators (A_k ω = ω × φ_k per nodal
triplet) and Φ the shapes; the kinetic energy is ½ Vᵀ M V. Every term of the paper's eq. 1 mass
matrix follows:

    m = TᵀMT (scalar part),  c = first moment,  J₀ = RθᵀMRθ,  P = TᵀMΦ,  H₀ = RθᵀMΦ,
    M_q = ΦᵀMΦ,  c_total(q) = c + P q,
    J(q) = J₀ + Σ_k q_k J1_k + Σ_kl q_k q_l J2_kl,  J1_k = RθᵀMA_k + A_kᵀMRθ,  J2_kl = A_kᵀMA_l,
    H(q) = H₀ + Σ_k q_k H1_k,  H1_k = A_kᵀMΦ.

m, c, J₀, P, H₀ and M_q are exact from M for any element type (rigid motions are represented
exactly). The q-dependent J1, J2, H1 need the component-wise shape integrals ∫φ_kᵀ[·]φ_l dm:
exact for solid-element models, whose 3×3 nodal mass blocks are m_ij·I₃ (``inertia_method =
"exact"``); for beam and shell models the cross operator acts on nodal translation and rotation
triplets alike, which is exact for the centre-line/mid-surface motion in the limit of a fine
mesh and approximates the section's own rotary terms (``"consistent-nodal-cross"``), with an
error that shrinks under refinement (tests/test_flexbody_inertia.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..fem.model import FEModel
from .fields import cross_operators, rotation_field, translation_field


@dataclass(frozen=True)
class InertiaTerms:
    """Constant tensors of the reduced inertia (B axes, about the B origin; SI units).

    mass [kg]; c (3,) [kg·m]; J0 (3,3) [kg·m²]; P (3,n) and H0 (3,n) [kg·(m or 1)];
    Mq (n,n); J1 (n,3,3); J2 (n,n,3,3); H1 (n,3,n); inertia_method.
    """

    mass: float
    c: np.ndarray
    J0: np.ndarray
    P: np.ndarray
    H0: np.ndarray
    Mq: np.ndarray
    J1: np.ndarray
    J2: np.ndarray
    H1: np.ndarray
    inertia_method: str


def is_solid_model(model: FEModel, rtol: float = 1e-10) -> bool:
    """True when every node carries translations only and M's 3×3 nodal blocks are m_ij·I₃.

    Parameters
    ----------
    model : fem.model.FEModel
        The model.
    rtol : float
        Tolerance, relative to M's largest entry, on the coupling between components and on
        the difference between the x, y and z blocks.

    Returns
    -------
    bool
        True for a solid-element model (every node with all three translations), for which
        the q-dependent inertia terms are exact.
    """
    if np.any(model.dofs[:, 1] > 3):
        return False
    M = model.M.tocoo()
    comp = model.dofs[:, 1]
    scale = float(np.abs(M.data).max()) if M.nnz else 1.0
    if np.any(np.abs(M.data[comp[M.row] != comp[M.col]]) > rtol * scale):
        return False  # coupling between components inside a nodal block
    rows = model.dof_node_index
    blocks = []
    for k in (1, 2, 3):
        sel = np.nonzero(comp == k)[0]
        if sel.size != model.n_nodes:
            return False
        sub = model.M[sel][:, sel].tocoo()
        blocks.append(sp.csr_matrix((sub.data, (rows[sel][sub.row], rows[sel][sub.col])),
                                    shape=(model.n_nodes, model.n_nodes)))
    return all(abs(b - blocks[0]).max() <= rtol * scale for b in blocks[1:])


def inertia_terms(model: FEModel, shapes: np.ndarray, M: sp.spmatrix | None = None) -> InertiaTerms:
    """All constant inertia tensors for the shapes Φ (n_dof × n_q).

    ``M``: a mass matrix on the model's DOF to use in place of ``model.M`` — a part of the
    vehicle's mass (the propellant), whose terms add to the rest's since every term is linear
    in M.

    Parameters
    ----------
    model : fem.model.FEModel
        The model (DOF table, node geometry in B; its M unless ``M`` is given).
    shapes : ndarray
        (n_dof, n_q) shapes Φ.
    M : scipy.sparse.spmatrix, optional
        (n_dof, n_dof) mass matrix to use; None for ``model.M``.

    Returns
    -------
    InertiaTerms
        mass [kg], c [kg·m], J₀ [kg·m²] about the B origin, P, H₀, M_q, J1, J2, H1 (module
        docstring) and the inertia method (``exact`` or ``consistent-nodal-cross``).
    """
    Phi = np.asarray(shapes, dtype=float)
    M = sp.csr_matrix(model.M if M is None else M)
    T = translation_field(model)
    R = rotation_field(model)
    A = cross_operators(model, Phi)  # (n, n_dof, 3)
    n = Phi.shape[1]
    MT, MR, MPhi = M @ T, M @ R, M @ Phi
    mass = float(np.trace(T.T @ MT) / 3.0)
    s0 = T.T @ MR  # column a is e_a × c, so s0 = −[c]ˣ
    c = 0.5 * np.array([s0[1, 2] - s0[2, 1], s0[2, 0] - s0[0, 2], s0[0, 1] - s0[1, 0]])
    J0 = R.T @ MR
    P = T.T @ MPhi
    H0 = R.T @ MPhi
    Mq = Phi.T @ MPhi
    A2 = A.transpose(1, 0, 2).reshape(model.n_dof, 3 * n)  # columns (k, a)
    MA = (M @ A2).reshape(model.n_dof, n, 3)
    J1h = np.einsum("ia,ikb->kab", R, MA)  # RθᵀMA_k
    J1 = J1h + J1h.transpose(0, 2, 1)
    J2 = np.einsum("kia,ilb->klab", A, MA)  # A_kᵀMA_l
    H1 = np.einsum("kia,il->kal", A, MPhi)  # A_kᵀMΦ
    method = "exact" if is_solid_model(model) else "consistent-nodal-cross"
    return InertiaTerms(
        mass=mass, c=c, J0=0.5 * (J0 + J0.T), P=P, H0=H0, Mq=0.5 * (Mq + Mq.T),
        J1=J1, J2=J2, H1=H1, inertia_method=method,
    )


__all__ = ["InertiaTerms", "inertia_terms", "is_solid_model"]
