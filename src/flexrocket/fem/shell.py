"""Four-node flat shell element (MITC4 plate + membrane with drilling rotation), vectorized.

The element is meant for the fins of the rocket (and any other flat-panelled part). It is the
superposition of two uncoupled parts in the element's own flat frame:

* **membrane**: bilinear plane-stress quadrilateral, 2×2 Gauss, plus a Hughes–Brezzi drilling
  penalty that ties the in-plane rotation θz to the skew-symmetric part of the displacement
  gradient (Hughes & Brezzi 1989, Comput. Methods Appl. Mech. Engrg 72, 105–121;
  Ibrahimbegović, Taylor & Wilson 1990, Int. J. Numer. Meth. Engng 30, 445–457);
* **plate**: Reissner–Mindlin bending with the MITC4 assumed transverse-shear strains of
  Bathe & Dvorkin (1985, Int. J. Numer. Meth. Engng 21, 367–383), which removes shear
  locking of thin plates.

Frames and DOFs
---------------
Each node carries six DOFs in the element's local axes ``(e1, e2, e3)`` (e3 the normal), in
node-major order ``[u, v, w, θx, θy, θz]`` for nodes 1–4, so element matrices are 24×24.
Translations are in m, rotations in rad and θ is the rotation *vector* (right-hand rule about
the local axes), so the same 3×3 rotation applies to the translation and the rotation block of
a node (:func:`flexrocket.fem.assembly.rotate_element_matrices`). Through the thickness
(``z`` along e3) the displacement is ``u(z) = u + z θy``, ``v(z) = v − z θx``.

Thickness split
---------------
Every term is either linear or cubic in the thickness ``t`` (m):

* ``K1`` (stiffness per m of thickness): membrane ``∫ Bmᵀ Cm Bm dA``, drilling ``γ ∫ bdᵀ bd dA`` and
  transverse shear ``κ G ∫ Bsᵀ Bs dA``;
* ``K3`` (stiffness per m³): bending ``∫ Bbᵀ (Cm / 12) Bb dA``;
* ``M1`` (mass per m of thickness): ``ρ ∫ NᵀN dA`` on u, v, w (consistent mass);
* ``M3`` (mass per m³): rotary inertia ``(ρ / 12) ∫ NᵀN dA`` on θx and θy;
* ``M1`` also holds the drilling inertia ``ρ ℓ_d² ∫ NᵀN dA`` on θz (see below),

with ``Cm = E/(1−ν²) [[1, ν, 0], [ν, 1, 0], [0, 0, (1−ν)/2]]`` and ``G = E / (2(1+ν))``, so that
for any thickness, exactly (not approximately),

    K(t) = t·K1 + t³·K3,        M(t) = t·M1 + t³·M3.

A thickness sweep therefore needs one element evaluation and sparse adds only.

Drilling penalty
----------------
With θz interpolated bilinearly, the penalty energy ``½ γ t ∫ (θz − ½(∂v/∂x − ∂u/∂y))² dA``
evaluated with 2×2 Gauss vanishes for an in-plane rigid rotation (u = −ωy, v = ωx, θz = ω)
and for nothing else that the membrane part leaves free, so the element keeps exactly the six
rigid-body zero-energy modes. The penalty modulus is ``γ = drill_factor · G``. Hughes & Brezzi
use γ = G with displacement fields enriched by the rotation (Allman type); with the plain
bilinear ``u, v`` used here the constraint ``θz = ½ curl u`` at the Gauss points stiffens the
in-plane bending of the element noticeably for γ of order G. The default
``drill_factor = 1e-3`` keeps that stiffening below ≈1e-4 relative (see the tests) while the
θz stiffness ``γ t A`` stays within a few orders of magnitude of the rotational bending
stiffness ``≈ E t³`` for elements a few to a few hundred thicknesses across, so the assembled
matrices remain well conditioned. θz must not be left unrestrained (``drill_factor > 0``).

Drilling inertia
----------------
θz is an auxiliary field: the slab's in-plane rotary inertia is already carried by u and v,
so θz has no inertia of its own in the continuum. It is given a small one, so that the mass
diagonal is positive on every DOF, and that inertia must not create modes of its own inside
the plate's physical spectrum. A θz field at fixed u, v is resisted by the penalty alone
(stiffness ``γ t ∫NᵀN``); with an inertia ``ρ t ℓ_d² ∫NᵀN`` its frequency is
``ω_d = √(γ / ρ) / ℓ_d`` whatever the thickness. (An inertia ``ρ t³/12``, the slab's rotary
inertia, puts them at ``√(12 γ/ρ) / t``: for aluminium and γ = 1e-3 G, 54 Hz·m / t, i.e.
2.2 kHz at 25 mm, a dozen nearly equal spurious modes per fin below its torsion.) The
element's ``ℓ_d`` is chosen from its size ``h = √A`` so that ``ω_d`` is
``DRILL_FREQUENCY_RATIO`` times the highest membrane frequency the element can carry,
``ω_m ≈ 2 c / h`` with ``c² = E / (ρ (1 − ν²))``:

    ℓ_d² = γ (1 − ν²) h² / (4 E · DRILL_FREQUENCY_RATIO²),

about 1e-6 h² for the default γ. The estimate of ``ω_m`` is rough (the mesh's highest
membrane mode lies up to about 4 times above it), so the margin is smaller than the ratio says; what
holds, and is tested, is that every drilling mode lies above every membrane, bending and
shear mode of the mesh, for any thickness. The θz inertia is far below any physical rotary
inertia in the model and changes no physical frequency.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError

__all__ = ["DEFAULT_DRILL_FACTOR", "DRILL_FREQUENCY_RATIO", "ShellMatrices", "local_frame",
           "shell_matrices"]

DEFAULT_DRILL_FACTOR = 1e-3
"""Default drilling penalty modulus as a fraction of the shear modulus G (γ = 1e-3 G)."""

DRILL_FREQUENCY_RATIO = 10.0
"""Drilling modes sit this many times above the element's highest membrane frequency (-)."""

# Natural coordinates of the nodes (counter-clockwise) and of the 2×2 Gauss points.
_XI = np.array([-1.0, 1.0, 1.0, -1.0])
_ETA = np.array([-1.0, -1.0, 1.0, 1.0])
_G = 1.0 / np.sqrt(3.0)
_GAUSS = np.array([[-_G, -_G], [_G, -_G], [_G, _G], [-_G, _G]])  # weights are all 1

# Local DOF offsets inside a node's block of 6.
_U, _V, _W, _TX, _TY, _TZ = range(6)


@dataclass(frozen=True)
class ShellMatrices:
    """Thickness-split element matrices in element axes, each ``(n_el, 24, 24)``.

    ``K(t) = t·K1 + t³·K3`` (N/m, N, N·m blocks for translation/rotation pairs) and
    ``M(t) = t·M1 + t³·M3`` (kg, kg·m²), with ``t`` the thickness in m; see the module
    docstring for the content of each term.
    """

    K1: np.ndarray
    K3: np.ndarray
    M1: np.ndarray
    M3: np.ndarray

    def stiffness(self, t: float | np.ndarray) -> np.ndarray:
        """``K(t) = t·K1 + t³·K3`` for a scalar thickness or one thickness per element (m).

        Parameters
        ----------
        t : float or ndarray
            Plate thickness [m], scalar or ``(n_el,)``.

        Returns
        -------
        ndarray
            ``(n_el, 24, 24)`` element stiffness matrices in element axes.
        """
        tt = np.asarray(t, dtype=float).reshape(-1, 1, 1)
        return tt * self.K1 + tt**3 * self.K3

    def mass(self, t: float | np.ndarray) -> np.ndarray:
        """``M(t) = t·M1 + t³·M3`` for a scalar thickness or one thickness per element (m).

        Parameters
        ----------
        t : float or ndarray
            Plate thickness [m], scalar or ``(n_el,)``.

        Returns
        -------
        ndarray
            ``(n_el, 24, 24)`` element mass matrices in element axes.
        """
        tt = np.asarray(t, dtype=float).reshape(-1, 1, 1)
        return tt * self.M1 + tt**3 * self.M3


def _shape(xi: float, eta: float) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear shape functions ``N`` (4,) and natural derivatives ``dN`` (2, 4) at (ξ, η)."""
    n = 0.25 * (1.0 + _XI * xi) * (1.0 + _ETA * eta)
    dn = np.stack([0.25 * _XI * (1.0 + _ETA * eta), 0.25 * _ETA * (1.0 + _XI * xi)])
    return n, dn


def _jacobian(xy: np.ndarray, dn: np.ndarray) -> np.ndarray:
    """``J[e, a, b] = ∂x_b/∂ξ_a`` (n_el, 2, 2) from natural derivatives ``dn`` (2, 4)."""
    return np.einsum("ai,eib->eab", dn, xy)


def _covariant_shear(xy: np.ndarray, xi: float, eta: float) -> np.ndarray:
    """Compatible covariant transverse shear strains ``(γ_ξ, γ_η)`` as (n_el, 2, 24) B rows.

    ``γ_ξ = ∂w/∂ξ + β · ∂x/∂ξ`` and ``γ_η = ∂w/∂η + β · ∂x/∂η`` with the section rotation
    ``β = (θy, −θx)`` (Bathe & Dvorkin 1985, flat-plate case).
    """
    n_el = xy.shape[0]
    n, dn = _shape(xi, eta)
    jac = _jacobian(xy, dn)
    b = np.zeros((n_el, 2, 24))
    for a in range(2):
        b[:, a, _W::6] = dn[a]
        b[:, a, _TY::6] = jac[:, a, 0, None] * n
        b[:, a, _TX::6] = -jac[:, a, 1, None] * n
    return b


def _as_element_array(value: float | np.ndarray, n_el: int, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return np.full(n_el, float(arr))
    if arr.shape != (n_el,):
        raise ModelError(f"{name} must be a scalar or have shape ({n_el},), got {arr.shape}")
    return arr


def shell_matrices(
    xy: np.ndarray,
    E: float | np.ndarray,
    nu: float | np.ndarray,
    rho: float | np.ndarray,
    *,
    kappa: float = 5.0 / 6.0,
    drill_factor: float = DEFAULT_DRILL_FACTOR,
    membrane: np.ndarray | None = None,
    bending: np.ndarray | None = None,
    shear_modulus: float | np.ndarray | None = None,
) -> ShellMatrices:
    """Thickness-split stiffness and mass of 4-node flat shell elements, in element axes.

    Parameters
    ----------
    xy
        ``(n_el, 4, 2)`` node coordinates (m) in each element's local in-plane axes (e1, e2),
        nodes counter-clockwise seen from +e3 (e.g. from :func:`local_frame`).
    E, nu, rho
        Young's modulus (Pa), Poisson's ratio (-) and density (kg/m³); scalars or one value
        per element, shape ``(n_el,)``. Isotropic material.
    kappa
        Transverse shear correction factor (-), 5/6 by default (Reissner).
    drill_factor
        Drilling penalty modulus γ as a fraction of G (-); see the module docstring for why
        the default is 1e-3.
    membrane, bending : ndarray, optional
        ``(n_el, 3, 3)``: an anisotropic section in each element's axes — the membrane
        stiffness per unit thickness A/t and the bending stiffness 12 D/t³ [Pa] (a symmetric
        laminate: `laminate.Laminate`); None: the isotropic Cm of E, ν. ``E`` and ``nu`` still
        set the drilling penalty and its inertia.
    shear_modulus : float or ndarray, optional
        The transverse shear modulus [Pa] (default E/2(1 + ν)).

    Returns
    -------
    ShellMatrices
        ``K1, K3, M1, M3`` with ``K(t) = t·K1 + t³·K3`` and ``M(t) = t·M1 + t³·M3`` exactly,
        24×24 per element, DOFs ``[u, v, w, θx, θy, θz]`` per node in element axes.

    Notes
    -----
    Membrane and bending use the isoparametric bilinear interpolation with 2×2 Gauss. The
    transverse shear strains are the MITC4 assumed field of Bathe & Dvorkin (1985):
    covariant ``γ_ξ`` tied at the mid-points of the edges η = ±1 and ``γ_η`` at those of
    ξ = ±1, interpolated linearly in η resp. ξ and transformed to Cartesian components by
    ``[γxz, γyz] = J⁻¹ [γ_ξ, γ_η]`` at each Gauss point. Mass is consistent (2×2 Gauss is
    exact for ``NᵀN det J`` on any straight-sided quad).

    Raises
    ------
    ValueError
        For a bad shape, non-physical material, or a degenerate, non-convex or clockwise
        element (non-positive Jacobian determinant at a Gauss point or corner); the message
        names the offending element indices.
    """
    # Read whole (over 120 lines): the element's quadrature loop: membrane, bending, shear and
    # drilling terms.
    xy = np.asarray(xy, dtype=float)
    if xy.ndim != 3 or xy.shape[1:] != (4, 2):
        raise ModelError(f"xy must have shape (n_el, 4, 2), got {xy.shape}")
    n_el = xy.shape[0]
    e_mod = _as_element_array(E, n_el, "E")
    pois = _as_element_array(nu, n_el, "nu")
    dens = _as_element_array(rho, n_el, "rho")
    bad = ~np.isfinite(e_mod) | (e_mod <= 0.0)
    if np.any(bad):
        raise ModelError(f"E must be positive and finite; bad element index {_first(bad)}")
    bad = ~((pois > -1.0) & (pois < 0.5))
    if np.any(bad):
        raise ModelError(f"nu must lie in (-1, 0.5); bad element index {_first(bad)}")
    bad = ~np.isfinite(dens) | (dens < 0.0)
    if np.any(bad):
        raise ModelError(f"rho must be non-negative and finite; bad element index {_first(bad)}")
    if not kappa > 0.0:
        raise ModelError(f"kappa must be positive, got {kappa}")
    if not drill_factor > 0.0:
        raise ModelError(
            f"drill_factor must be positive (θz would be unrestrained), got {drill_factor}"
        )
    if not np.all(np.isfinite(xy)):
        bad = _first(~np.isfinite(xy))
        raise ModelError(f"xy has non-finite coordinates; bad element index {bad}")
    _check_jacobians(xy)

    g_mod = e_mod / (2.0 * (1.0 + pois))
    cm = np.zeros((n_el, 3, 3))
    fac = e_mod / (1.0 - pois**2)
    cm[:, 0, 0] = cm[:, 1, 1] = fac
    cm[:, 0, 1] = cm[:, 1, 0] = fac * pois
    cm[:, 2, 2] = fac * 0.5 * (1.0 - pois)
    cb = cm / 12.0
    gamma = drill_factor * g_mod
    ks = kappa * g_mod
    if membrane is not None or bending is not None:
        if membrane is None or bending is None:
            raise ModelError("an anisotropic section needs both its membrane and bending "
                             "matrices")
        cm = np.broadcast_to(np.asarray(membrane, dtype=float), (n_el, 3, 3))
        cb = np.broadcast_to(np.asarray(bending, dtype=float), (n_el, 3, 3)) / 12.0
    if shear_modulus is not None:
        ks = kappa * _as_element_array(shear_modulus, n_el, "shear_modulus")

    # MITC4 tying points: γ_ξ at B = (0, −1), D = (0, 1); γ_η at A = (−1, 0), C = (1, 0).
    gxi_b = _covariant_shear(xy, 0.0, -1.0)[:, 0]
    gxi_d = _covariant_shear(xy, 0.0, 1.0)[:, 0]
    geta_a = _covariant_shear(xy, -1.0, 0.0)[:, 1]
    geta_c = _covariant_shear(xy, 1.0, 0.0)[:, 1]

    k1 = np.zeros((n_el, 24, 24))
    k3 = np.zeros((n_el, 24, 24))
    nn = np.zeros((n_el, 4, 4))
    area = np.zeros(n_el)
    for xi, eta in _GAUSS:
        n, dn = _shape(xi, eta)
        jac = _jacobian(xy, dn)
        det = jac[:, 0, 0] * jac[:, 1, 1] - jac[:, 0, 1] * jac[:, 1, 0]
        inv = np.empty_like(jac)
        inv[:, 0, 0] = jac[:, 1, 1] / det
        inv[:, 1, 1] = jac[:, 0, 0] / det
        inv[:, 0, 1] = -jac[:, 0, 1] / det
        inv[:, 1, 0] = -jac[:, 1, 0] / det
        dndx = np.einsum("eba,ai->ebi", inv, dn)  # (n_el, 2, 4): ∂N_i/∂x_b
        nx, ny = dndx[:, 0], dndx[:, 1]

        bm = np.zeros((n_el, 3, 24))
        bm[:, 0, _U::6] = nx
        bm[:, 1, _V::6] = ny
        bm[:, 2, _U::6] = ny
        bm[:, 2, _V::6] = nx

        # θz − ½(∂v/∂x − ∂u/∂y)
        bd = np.zeros((n_el, 24))
        bd[:, _TZ::6] = n
        bd[:, _U::6] = 0.5 * ny
        bd[:, _V::6] = -0.5 * nx

        # κx = ∂θy/∂x, κy = −∂θx/∂y, κxy = ∂θy/∂y − ∂θx/∂x
        bb = np.zeros((n_el, 3, 24))
        bb[:, 0, _TY::6] = nx
        bb[:, 1, _TX::6] = -ny
        bb[:, 2, _TY::6] = ny
        bb[:, 2, _TX::6] = -nx

        cov = np.stack(
            [
                0.5 * (1.0 - eta) * gxi_b + 0.5 * (1.0 + eta) * gxi_d,
                0.5 * (1.0 - xi) * geta_a + 0.5 * (1.0 + xi) * geta_c,
            ],
            axis=1,
        )
        bs = np.einsum("eab,ebj->eaj", inv, cov)  # Cartesian (γxz, γyz)

        k1 += np.einsum("eki,ekl,elj,e->eij", bm, cm, bm, det, optimize=True)
        k1 += np.einsum("ei,ej,e->eij", bd, bd, gamma * det)
        k1 += np.einsum("eki,ekj,e->eij", bs, bs, ks * det)
        k3 += np.einsum("eki,ekl,elj,e->eij", bb, cb, bb, det, optimize=True)
        nn += np.einsum("i,j,e->eij", n, n, det)
        area += det

    m1 = np.zeros((n_el, 24, 24))
    m3 = np.zeros((n_el, 24, 24))
    nn_rho = dens[:, None, None] * nn
    for d in (_U, _V, _W):
        m1[:, d::6, d::6] = nn_rho
    for d in (_TX, _TY):
        m3[:, d::6, d::6] = nn_rho / 12.0
    # Drilling inertia ρ ℓ_d² ∫NᵀN per m of thickness (module docstring, "Drilling inertia").
    drill_length2 = gamma * (1.0 - pois**2) * area / (4.0 * e_mod * DRILL_FREQUENCY_RATIO**2)
    m1[:, _TZ::6, _TZ::6] = drill_length2[:, None, None] * nn_rho

    # Remove round-off asymmetry so downstream symmetric solvers see exactly symmetric input.
    k1 = 0.5 * (k1 + k1.transpose(0, 2, 1))
    k3 = 0.5 * (k3 + k3.transpose(0, 2, 1))
    return ShellMatrices(K1=k1, K3=k3, M1=m1, M3=m3)


def _first(mask: np.ndarray, limit: int = 10) -> list[int]:
    """Indices (first axis) of the elements flagged in ``mask``, at most ``limit`` of them."""
    mask = np.asarray(mask)
    if mask.ndim > 1:
        mask = mask.reshape(mask.shape[0], -1).any(axis=1)
    return np.flatnonzero(mask)[:limit].tolist()


def _check_jacobians(xy: np.ndarray) -> None:
    """Raise ``ValueError`` naming elements whose det J ≤ 0 at a Gauss point or a corner."""
    size2 = np.max(np.sum((xy[:, :, None, :] - xy[:, None, :, :]) ** 2, axis=-1), axis=(1, 2))
    points = np.concatenate([_GAUSS, np.stack([_XI, _ETA], axis=1)])
    bad = size2 <= 0.0
    for xi, eta in points:
        jac = _jacobian(xy, _shape(xi, eta)[1])
        det = jac[:, 0, 0] * jac[:, 1, 1] - jac[:, 0, 1] * jac[:, 1, 0]
        # det J is a quarter of the local area scale; compare with the element size squared.
        bad |= det <= 1e-12 * size2
    if np.any(bad):
        idx = _first(bad)
        raise ModelError(
            f"{int(bad.sum())} shell element(s) are degenerate, non-convex or numbered "
            f"clockwise (det J <= 0), e.g. element index {idx}; nodes must be "
            "counter-clockwise in the local (e1, e2) plane"
        )


def local_frame(xyz: np.ndarray, *, warp_tol: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """Element axes and local in-plane coordinates of flat 4-node quads.

    Parameters
    ----------
    xyz
        ``(n_el, 4, 3)`` global node coordinates (m), nodes ordered around the element.
    warp_tol
        Largest accepted distance of a node from the element's mean plane, relative to the
        longest diagonal (-). Nodes are projected onto the mean plane.

    Returns
    -------
    R
        ``(n_el, 3, 3)``; rows are the local unit axes in global components: e1 along
        node 1 → node 2 (projected on the element plane), e3 the normal
        ``∝ (x3 − x1) × (x4 − x2)`` (right-hand rule with the node order), e2 = e3 × e1.
        ``x_local = R · (x_global − c)``; this is the ``rotation`` expected by
        :func:`flexrocket.fem.assembly.rotate_element_matrices`.
    xy
        ``(n_el, 4, 2)`` local coordinates (m) of the nodes about the node centroid ``c``;
        counter-clockwise by construction, ready for :func:`shell_matrices`.

    Raises
    ------
    ValueError
        If an element is degenerate (zero-area diagonals, coincident nodes 1 and 2) or warped
        beyond ``warp_tol``; the message names the element indices.
    """
    xyz = np.asarray(xyz, dtype=float)
    if xyz.ndim != 3 or xyz.shape[1:] != (4, 3):
        raise ModelError(f"xyz must have shape (n_el, 4, 3), got {xyz.shape}")
    d13 = xyz[:, 2] - xyz[:, 0]
    d24 = xyz[:, 3] - xyz[:, 1]
    diag = np.maximum(np.linalg.norm(d13, axis=1), np.linalg.norm(d24, axis=1))
    normal = np.cross(d13, d24)
    nlen = np.linalg.norm(normal, axis=1)
    bad = ~(nlen > 1e-12 * diag**2)
    if np.any(bad):
        raise ModelError(
            f"{int(bad.sum())} shell element(s) have zero area (parallel or zero diagonals), "
            f"e.g. element index {_first(bad)}"
        )
    e3 = normal / nlen[:, None]
    d12 = xyz[:, 1] - xyz[:, 0]
    d12 = d12 - np.sum(d12 * e3, axis=1)[:, None] * e3
    len12 = np.linalg.norm(d12, axis=1)
    bad = ~(len12 > 1e-12 * diag)
    if np.any(bad):
        raise ModelError(
            f"{int(bad.sum())} shell element(s) have coincident nodes 1 and 2, "
            f"e.g. element index {_first(bad)}"
        )
    e1 = d12 / len12[:, None]
    e2 = np.cross(e3, e1)
    rot = np.stack([e1, e2, e3], axis=1)
    centre = xyz.mean(axis=1, keepdims=True)
    local = np.einsum("eab,eib->eia", rot, xyz - centre)
    warp = np.max(np.abs(local[:, :, 2]), axis=1) / diag
    bad = warp > warp_tol
    if np.any(bad):
        raise ModelError(
            f"{int(bad.sum())} shell element(s) are warped beyond warp_tol={warp_tol:g} "
            f"(max {warp.max():.3g} of the diagonal), e.g. element index {_first(bad)}"
        )
    return rot, np.ascontiguousarray(local[:, :, :2])
