"""Generated FE models of any size for the scale benchmark: a block of linear tetrahedra
(structured hexahedra, each cut into six Kuhn tetrahedra, a conforming mesh), built with
vectorized element matrices (constant strain, consistent mass) and `fem.assembly.assemble`.
"""

from __future__ import annotations

import numpy as np

from flexrocket.fem.assembly import assemble
from flexrocket.fem.model import FEModel

# The six tetrahedra of a unit cube's Kuhn subdivision (corners numbered by their x, y, z bits).
KUHN = np.array([[0, 1, 3, 7], [0, 1, 5, 7], [0, 2, 3, 7], [0, 2, 6, 7], [0, 4, 5, 7],
                 [0, 4, 6, 7]])


def tet4_block(n: tuple[int, int, int], size=(2.0, 0.5, 0.25), rho=2700.0, E=70e9,
               nu=0.33) -> FEModel:
    """A free block of ``n`` = (nx, ny, nz) hexahedra × 6 Tet4 over ``size`` [m] (aluminium
    by default): 3 (nx+1)(ny+1)(nz+1) DOF."""
    nx, ny, nz = n
    grids = [np.linspace(0.0, s, k + 1) for s, k in zip(size, n, strict=True)]
    X = np.stack(np.meshgrid(*grids, indexing="ij"), -1).reshape(-1, 3)
    node = np.arange(X.shape[0]).reshape(nx + 1, ny + 1, nz + 1)
    i, j, k = (a.ravel() for a in np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz),
                                               indexing="ij"))
    corners = np.stack([node[i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)]
                        for c in range(8)], axis=1)  # (n_hex, 8)
    tets = corners[:, KUHN].reshape(-1, 4)
    xe = X[tets]  # (n_el, 4, 3)
    A = np.concatenate([np.ones((tets.shape[0], 4, 1)), xe], axis=2)
    vol = np.abs(np.linalg.det(A)) / 6.0
    grad = np.linalg.inv(A)[:, 1:, :]  # (n_el, 3, 4): ∂N_i/∂x
    B = np.zeros((tets.shape[0], 6, 12))
    for a in range(4):
        gx, gy, gz = grad[:, 0, a], grad[:, 1, a], grad[:, 2, a]
        c = 3 * a
        B[:, 0, c], B[:, 1, c + 1], B[:, 2, c + 2] = gx, gy, gz
        B[:, 3, c], B[:, 3, c + 1] = gy, gx
        B[:, 4, c + 1], B[:, 4, c + 2] = gz, gy
        B[:, 5, c], B[:, 5, c + 2] = gz, gx
    lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    D = np.zeros((6, 6))
    D[:3, :3] = lam
    D[np.arange(3), np.arange(3)] += 2 * mu
    D[np.arange(3, 6), np.arange(3, 6)] = mu
    ke = vol[:, None, None] * np.einsum("eki,kl,elj->eij", B, D, B)
    ms = (np.ones((4, 4)) + np.eye(4)) / 20.0
    me = rho * vol[:, None, None] * np.kron(ms, np.eye(3))[None]
    dof = (3 * tets[:, :, None] + np.arange(3)).reshape(-1, 12)
    n_dof = 3 * X.shape[0]
    K, M = assemble(n_dof, dof, ke), assemble(n_dof, dof, me)
    ids = np.arange(1, X.shape[0] + 1)
    dofs = np.column_stack([np.repeat(ids, 3), np.tile([1, 2, 3], X.shape[0])])
    return FEModel(M=M, K=0.5 * (K + K.T), node_ids=ids, coords=X, dofs=dofs)


def block_for_dof(target: int, aspect=(8, 2, 1)) -> FEModel:
    """A `tet4_block` of about ``target`` DOF with hexahedra in the ratio ``aspect``."""
    s = (target / 3.0 / np.prod(aspect)) ** (1.0 / 3.0)
    n = tuple(max(1, round(a * s) - 1) for a in aspect)
    return tet4_block(n, size=tuple(0.25 * a for a in aspect))
