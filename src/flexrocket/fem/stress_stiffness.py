"""Geometric (stress) stiffness of meshed models, from a static displacement field.

Linear FE matrices miss the stiffening of a structure under steady internal forces (a spinning
blade's centrifugal tension, a thrusting rocket's axial compression). Models meshed by
flexrocket keep their element data (`ElementData`) so that, for a static displacement u of the
independent DOF, the element internal forces give

* beams (Euler–Bernoulli form, Przemieniecki 1968 §15 / Cook et al. §18): axial force
  N = EA (e_x·(u₂ − u₁))/L and K_G = N/(30L)·[36, 3L, −36, 3L; 3L, 4L², −3L, −L²; …] in each
  bending plane, plus the Wagner torsion term N·I_p/(A L);
* flat shells: membrane stress resultants N = t·D_m·ε at the 2×2 Gauss points and
  K_G = ∫ Gᵀ N G dA for each of the three translations (G = ∇N_a in the element plane).

Imported models have no element data: their geometric stiffness is not available here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import ModelError
from .assembly import assemble, rotate_element_matrices

_G = 1.0 / np.sqrt(3.0)
_GAUSS = ((-_G, -_G), (_G, -_G), (_G, _G), (-_G, _G))


@dataclass(frozen=True)
class BeamElements:
    """Beam elements: ``nodes`` (n,2) rows of the full node table; section and material per
    element [SI]; ``frame`` (n,3,3) rows = local axes in B."""

    nodes: np.ndarray
    E: np.ndarray
    area: np.ndarray
    iy: np.ndarray
    iz: np.ndarray
    length: np.ndarray
    frame: np.ndarray


@dataclass(frozen=True)
class ShellElements:
    """Shell elements of one fin set: ``nodes`` (n,4) rows of the full node table, in-plane
    coordinates ``xy`` (n,4,2) [m], ``frame`` (n,3,3), material E, ν, their ``thickness`` [m]
    and ``part``, the thickness-split part whose (possibly updated) thickness takes precedence."""

    nodes: np.ndarray
    xy: np.ndarray
    frame: np.ndarray
    E: float
    nu: float
    thickness: float
    part: str = ""


@dataclass(frozen=True)
class ElementData:
    """Element data of a meshed model: full node coordinates (including nodes eliminated by
    rigid links), the constraint map ``T`` (6·n_full × n_dof; u_full = T u) and the blocks."""

    coords: np.ndarray
    T: sp.csr_matrix
    beams: tuple[BeamElements, ...]
    shells: tuple[ShellElements, ...]


def _beam_kg(N: np.ndarray, L: np.ndarray, ip_over_a: np.ndarray) -> np.ndarray:
    """Local 12×12 geometric stiffness of beams with axial force N [N] (tension > 0)."""
    n = N.size
    kg = np.zeros((n, 12, 12))
    c = N / (30.0 * L)
    # v–θz plane: DOF (1, 5, 7, 11); w–θy plane: DOF (2, 4, 8, 10) with θy = −w'.
    base = np.array([[36, 3, -36, 3], [3, 4, -3, -1], [-36, -3, 36, -3], [3, -1, -3, 4]], float)
    lpow = np.array([[0, 1, 0, 1], [1, 2, 1, 2], [0, 1, 0, 1], [1, 2, 1, 2]])
    for idx, sign in (((1, 5, 7, 11), np.array([1, 1, 1, 1])),
                      ((2, 4, 8, 10), np.array([1, -1, 1, -1]))):
        s = np.outer(sign, sign)
        blk = c[:, None, None] * base[None] * s[None] * L[:, None, None] ** lpow[None]
        ii = np.array(idx)
        kg[:, ii[:, None], ii[None, :]] += blk
    # Wagner term on torsion: N I_p/(A L) [1 −1; −1 1].
    t = N * ip_over_a / L
    kg[:, 3, 3] += t
    kg[:, 9, 9] += t
    kg[:, 3, 9] -= t
    kg[:, 9, 3] -= t
    return kg


def _shell_kg(xy: np.ndarray, u_local: np.ndarray, E: float, nu: float, t: float) -> np.ndarray:
    """Local 24×24 geometric stiffness of flat quads from their local nodal displacements."""
    n = xy.shape[0]
    Dm = E * t / (1 - nu**2) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
    kg = np.zeros((n, 24, 24))
    uu = u_local[:, :, 0]  # (n, 4) in-plane u
    vv = u_local[:, :, 1]
    for xi, eta in _GAUSS:
        dn = 0.25 * np.array([[-(1 - eta), (1 - eta), (1 + eta), -(1 + eta)],
                              [-(1 - xi), -(1 + xi), (1 + xi), (1 - xi)]])
        J = np.einsum("ai,eib->eab", dn, xy)  # (n, 2, 2)
        det = J[:, 0, 0] * J[:, 1, 1] - J[:, 0, 1] * J[:, 1, 0]
        inv = np.stack([np.stack([J[:, 1, 1], -J[:, 0, 1]], -1),
                        np.stack([-J[:, 1, 0], J[:, 0, 0]], -1)], -2) / det[:, None, None]
        grad = np.einsum("eab,bi->eai", inv, dn)  # (n, 2, 4) ∂N/∂(x, y)
        eps = np.stack([np.einsum("ei,ei->e", grad[:, 0], uu),
                        np.einsum("ei,ei->e", grad[:, 1], vv),
                        np.einsum("ei,ei->e", grad[:, 1], uu) + np.einsum("ei,ei->e",
                                                                           grad[:, 0], vv)], -1)
        nres = eps @ Dm.T  # (n, 3): N_xx, N_yy, N_xy
        Nmat = np.stack([np.stack([nres[:, 0], nres[:, 2]], -1),
                         np.stack([nres[:, 2], nres[:, 1]], -1)], -2)
        g = np.einsum("eai,eab,ebj->eij", grad, Nmat, grad) * det[:, None, None]
        for comp in range(3):  # u, v, w each see the same membrane-stress operator
            idx = 6 * np.arange(4) + comp
            kg[:, idx[:, None], idx[None, :]] += g
    return kg


def geometric_stiffness(model, u: np.ndarray) -> sp.csr_matrix:
    """K_G (n_dof × n_dof) of the stress state of the static displacement ``u`` (n_dof).

    Fin shells take the thickness of their part in ``model.thickness_split`` (updated by
    `FEModel.with_fin_thickness`), else their own.

    Parameters
    ----------
    model : fem.model.FEModel
        A model meshed by flexrocket (with ``elements``).
    u : ndarray
        (n_dof,) static displacement of the model's DOF [m, rad], B axes.

    Returns
    -------
    scipy.sparse.csr_matrix
        Symmetric (n_dof, n_dof) geometric stiffness, linear in ``u`` (units of K:
        N/m, N, N·m/rad).

    Raises
    ------
    ModelError
        When the model has no element data (an imported model).
    """
    data: ElementData | None = getattr(model, "elements", None)
    if data is None:
        raise ModelError(
            "geometric stiffening needs element data, which only models meshed by flexrocket "
            "keep (an imported model's matrices do not say how its elements carry stress)"
        )
    n_full = data.coords.shape[0]
    u_full = (data.T @ np.asarray(u, dtype=float)).reshape(n_full, 6)
    kg_full = sp.csr_matrix((6 * n_full, 6 * n_full))
    for b in data.beams:
        d = u_full[b.nodes[:, 1], :3] - u_full[b.nodes[:, 0], :3]
        ex = b.frame[:, 0, :]
        N = b.E * b.area * np.einsum("ei,ei->e", ex, d) / b.length
        ke = rotate_element_matrices(_beam_kg(N, b.length, (b.iy + b.iz) / b.area), b.frame)
        edof = (6 * b.nodes[:, :, None] + np.arange(6)).reshape(-1, 12)
        kg_full = kg_full + assemble(6 * n_full, edof, ke)
    split = model.thickness_split
    thick = {p.name: p.thickness for p in split.parts} if split is not None else {}
    for s in data.shells:
        ue = u_full[s.nodes]  # (n, 4, 6)
        ul = np.einsum("eab,enb->ena", s.frame, ue[:, :, :3])
        ke = _shell_kg(s.xy, ul, s.E, s.nu, thick.get(s.part, s.thickness))
        ke = rotate_element_matrices(ke, s.frame)
        edof = (6 * s.nodes[:, :, None] + np.arange(6)).reshape(-1, 24)
        kg_full = kg_full + assemble(6 * n_full, edof, ke)
    out = (data.T.T @ kg_full @ data.T).tocsr()
    return 0.5 * (out + out.T)


__all__ = ["BeamElements", "ElementData", "ShellElements", "geometric_stiffness"]
