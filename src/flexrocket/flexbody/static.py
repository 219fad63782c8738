"""Static solutions of the free (or held) FE model: the building block of static shapes
(`reduce`) and of geometric stiffening (`geometric`).

A free body under a load accelerates as a rigid body; its deformation is the inertia-relieved
static deflection: the load less its rigid-body resultant (balanced by the inertia of the rigid
motion), solved and made M-orthogonal to the rigid motions. A large model reuses the
factorization of its shifted K − σM that its modes were found with (`fem.modal`; on the
iterative path a smoothed-aggregation V-cycle of it) as the preconditioner of conjugate
gradients on K u = f (the balanced load lies in K's range, so the singular system is
consistent; with the exact factor the preconditioned operator's eigenvalues ω²/(ω² + |σ|)
cluster at 1 but for the lowest modes, so a handful of iterations reach round-off), then
relieves the result. A small model, or an iteration that does not converge, is solved
directly on a statically determinate support.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from ..errors import ConfigError
from ..fem.modal import DENSE_LIMIT, shifted_preconditioner
from ..fem.model import FEModel

REFINE_RTOL = 1e-11  # conjugate gradients stop at this residual, relative to the balanced load
REFINE_STEPS = 60  # with the exact (K − σM)⁻¹; with a V-cycle (the iterative path) 10 ×


def support_dofs(model: FEModel) -> np.ndarray:
    """A statically determinate support: DOF indices whose rigid fields are independent
    (QR with column pivoting on Rᵀ), as many as the admissible rigid motions.

    Parameters
    ----------
    model : fem.model.FEModel
        The model.

    Returns
    -------
    ndarray
        Sorted integer DOF indices, one per admissible rigid motion (empty for a held model).
    """
    basis, _ = model.admissible_rigid_motions()
    rf = model.rigid_body_fields() @ basis
    _, _, piv = sla.qr(rf.T, pivoting=True, mode="economic")
    return np.sort(piv[: basis.shape[1]])


def static_deflection(model: FEModel, load: np.ndarray) -> np.ndarray:
    """Inertia-relieved static deflection of the free body under nodal loads ``load``.

    The rigid-body resultant is removed (balanced by the inertia of the rigid motion), the
    balanced load is solved on a statically determinate support (which carries no reaction)
    and the result made M-orthogonal to the rigid motions.

    A model that admits no rigid motion (held) is solved directly, K u = load. A zero load
    (a unit spin about an axis every node lies on, say) has zero deflection, returned as such
    (`stiffening` then gets K_G = 0; `reduce` drops it as a zero vector).

    Parameters
    ----------
    model : fem.model.FEModel
        The free (or held) model.
    load : ndarray
        (n_dof,) nodal loads [N on translations, N·m on rotations], B axes.

    Returns
    -------
    ndarray
        (n_dof,) deflection [m, rad], M-orthogonal to the admissible rigid motions.

    Raises
    ------
    ConfigError
        When the rigid-body inertia balances the whole of a nonzero load (nothing deforms).
    """
    if not np.any(load):  # nothing to balance or to deform the body
        return np.zeros(model.n_dof)
    basis, _ = model.admissible_rigid_motions()
    if basis.shape[1] == 0:  # a held model: the clamp carries the load
        return spla.spsolve(model.K.tocsc(), load)
    R = model.rigid_body_fields() @ basis
    MR = model.M @ R
    g = R.T @ MR
    balanced = load - MR @ np.linalg.solve(g, R.T @ load)
    if np.linalg.norm(balanced) <= 1e-10 * np.linalg.norm(load):
        raise ConfigError(
            "the load is balanced entirely by the rigid-body inertia: it does not deform "
            "the free body"
        )

    def relieved(u: np.ndarray) -> np.ndarray:  # M-orthogonal to the rigid motions
        return u - R @ np.linalg.solve(g, MR.T @ u)

    if model.n_dof > DENSE_LIMIT:
        u = _refined(model, balanced, relieved)
        if u is not None:
            return u
    fixed = support_dofs(model)
    free = np.setdiff1d(np.arange(model.n_dof), fixed)
    u = np.zeros(model.n_dof)
    u[free] = spla.spsolve(model.K[free][:, free].tocsc(), balanced[free])
    return relieved(u)


def _refined(model: FEModel, balanced: np.ndarray, relieved) -> np.ndarray | None:
    """K u = ``balanced`` by conjugate gradients preconditioned with (K − σM)⁻¹, relieved by
    ``relieved`` (module docstring); None if not converged in REFINE_STEPS."""
    precondition, exact = shifted_preconditioner(model)
    K = model.K
    u = np.zeros_like(balanced)
    r = balanced.copy()
    z = precondition(r)
    p = z.copy()
    rz = r @ z
    tol = REFINE_RTOL * np.linalg.norm(balanced)
    for _ in range(REFINE_STEPS if exact else 10 * REFINE_STEPS):
        Kp = K @ p
        alpha = rz / (p @ Kp)
        u += alpha * p
        r -= alpha * Kp
        if np.linalg.norm(r) <= tol:  # (past it, round-off in K's null space grows)
            u = relieved(u)
            return u if np.linalg.norm(balanced - K @ u) <= 10 * tol else None
        z = precondition(r)
        rz, rz_old = r @ z, rz
        p = z + (rz / rz_old) * p
    return None


__all__ = ["REFINE_RTOL", "REFINE_STEPS", "static_deflection", "support_dofs"]
