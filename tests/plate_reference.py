"""A reference nobody here wrote, shared by the plate tests: the Kirchhoff plate on
scikit-fem's Argyris triangles (C¹ quintics), clamped along its root y = 0."""

from __future__ import annotations

import numpy as np


def argyris_root_clamped_hz(mesh, E: float, nu: float, rho: float, h: float,
                            n_modes: int) -> np.ndarray:
    """The first ``n_modes`` frequencies [Hz] of the plate of thickness ``h`` [m] over the
    skfem ``MeshTri`` ``mesh`` [m], clamped along y = 0: w, its gradient and its second
    derivatives along the root held, w_yy (the root curvature) free."""
    from scipy.sparse.linalg import eigsh
    from skfem import Basis, BilinearForm, ElementTriArgyris, asm, condense
    from skfem.helpers import dd, ddot, eye, trace

    basis = Basis(mesh, ElementTriArgyris())

    @BilinearForm
    def stiffness(u, v, _):  # D [(1 − ν) w,ij v,ij + ν ∇²w ∇²v] as h³/12 C(dd w) : dd v
        return h**3 / 12.0 * ddot(E / (1 + nu) * (dd(u) + nu / (1 - nu) * eye(trace(dd(u)), 2)),
                                  dd(v))

    @BilinearForm
    def mass(u, v, _):
        return rho * h * u * v

    root = mesh.facets_satisfying(lambda x: np.abs(x[1]) < 1e-12)
    held = basis.get_dofs(root).all(["u", "u_x", "u_y", "u_xx", "u_xy", "u_n"])
    K, M, _, _ = condense(asm(stiffness, basis), asm(mass, basis), D=held)
    return np.sqrt(np.sort(eigsh(K, n_modes, M, sigma=0.0)[0])) / (2 * np.pi)
