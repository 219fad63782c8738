"""Two-node 3-D Timoshenko beam element: stiffness and consistent mass (12 DOF).

Element DOF order (node-major, element local axes)::

    0 ux1, 1 uy1, 2 uz1, 3 rx1, 4 ry1, 5 rz1, 6 ux2, 7 uy2, 8 uz2, 9 rx2, 10 ry2, 11 rz2

Translations in m, rotations in rad (right-handed about the local axes). Local axes: ``x`` along
the element from node 1 to node 2, ``y`` and ``z`` the principal axes of the section (see
:func:`beam_frame`). The section's shear centre and centroid are assumed to coincide with the
beam axis (no offsets, no warping restraint).

Formulation
-----------
Bending in each principal plane uses the exact ("interdependent interpolation") shape functions
of the static, homogeneous Timoshenko beam: cubic transverse displacement and quadratic section
rotation linked through the shear parameter

    Φ_y = 12 E I_z / (κ_y G A L²)     (shear along local y, bending about z, x–y plane)
    Φ_z = 12 E I_y / (κ_z G A L²)     (shear along local z, bending about y, x–z plane)

(Friedman & Kosmatka 1993, "An improved two-node Timoshenko beam finite element", Computers &
Structures 47(3) 473–481; identical to Przemieniecki 1968, "Theory of Matrix Structural
Analysis", ch. 5 beam stiffness with shear deformation and ch. 11 consistent mass with shear
deformation and rotary inertia). With these shape functions

* the stiffness is the exact Timoshenko stiffness (static tip deflection ``PL³/(3EI) + PL/(κGA)``
  with one element),
* the consistent mass ``M = ∫ ρA NᵥᵀNᵥ dx + ∫ ρI N_θᵀN_θ dx`` has a translational part
  ρAL/(1+Φ)² × [quadratic in Φ] and a rotary part ρI/((1+Φ)² L) × [quadratic in Φ]
  (Przemieniecki's translational/rotary consistent mass with shear; Friedman & Kosmatka's
  mass matrix). The closed forms in :func:`_bending_plane` were re-derived symbolically from
  the shape functions and are checked against Gauss quadrature of them in
  ``tests/test_beam.py``.

Convergence note: for elements shorter than about the section depth Φ ≫ 1 and the shape
functions tend to linear ones, so frequencies converge as O(h²) (not the O(h⁴) of the
Hermite element); a stocky L/h = 6.7 beam needs ~40 elements for 0.1 % on its 3rd mode.

``shear=False`` sets Φ = 0: Euler–Bernoulli (Hermite cubic) kinematics and stiffness. The
section rotary inertia ``ρI`` is still included in the mass unless ``rotary_inertia=False``
(``shear=False, rotary_inertia=False`` is the classical Euler–Bernoulli consistent mass, e.g.
Przemieniecki with Φ = 0 and the rotary term dropped). Axial (EA) and torsion (GJ) are linear
two-node bars; torsional inertia uses ρ I_p with I_p = I_y + I_z.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexrocket.errors import ModelError

__all__ = [
    "BeamSection",
    "beam_frame",
    "beam_matrices",
    "cowper_kappa_hollow_circle",
    "hollow_circular_section",
]

# Local DOF indices of the two bending planes: (transverse displacement, rotation) at both nodes.
_XY_DOFS = np.array([1, 5, 7, 11])  # (uy1, rz1, uy2, rz2); rz = +d(uy)/dx for Φ = 0
_XZ_DOFS = np.array([2, 4, 8, 10])  # (uz1, ry1, uz2, ry2); ry = -d(uz)/dx for Φ = 0
_XZ_SIGN = np.array([1.0, -1.0, 1.0, -1.0])  # maps the x–z plane onto the x–y plane convention


@dataclass(frozen=True)
class BeamSection:
    """Cross-section properties, broadcast over elements (SI units, element local axes).

    Attributes
    ----------
    area
        Cross-section area A [m²].
    iy
        Second moment of area about local y, I_y [m⁴] (bending in the x–z plane).
    iz
        Second moment of area about local z, I_z [m⁴] (bending in the x–y plane).
    j
        Saint-Venant torsion constant J [m⁴] (stiffness G J).
    kappa_y
        Shear coefficient [-] for transverse shear along local y (pairs with I_z).
    kappa_z
        Shear coefficient [-] for transverse shear along local z (pairs with I_y).
    """

    area: np.ndarray | float
    iy: np.ndarray | float
    iz: np.ndarray | float
    j: np.ndarray | float
    kappa_y: np.ndarray | float = 5.0 / 6.0
    kappa_z: np.ndarray | float = 5.0 / 6.0


def _check_positive(name: str, value: np.ndarray) -> None:
    """Raise :class:`ModelError` naming the first element whose ``value`` is not finite and > 0."""
    bad = ~(np.isfinite(value) & (value > 0.0))
    if np.any(bad):
        idx = int(np.flatnonzero(bad)[0])
        raise ModelError(
            f"beam element {idx}: {name} must be finite and positive, got {float(value[idx])!r}"
            f" ({int(bad.sum())} element(s) affected)"
        )


def _bending_plane(
    length: np.ndarray,
    ei: np.ndarray,
    phi: np.ndarray,
    rho_a: np.ndarray,
    rho_i: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Timoshenko bending stiffness and consistent mass in the x–y plane convention.

    DOFs ``(v1, θ1, v2, θ2)`` with θ the section rotation (θ = dv/dx when Φ = 0). All inputs are
    ``(n_el,)``: length L [m], EI [N m²], Φ [-], ρA [kg/m], ρI [kg m]. Returns ``(n_el, 4, 4)``
    stiffness [N/m, N, N m] and mass [kg, kg m, kg m²] (Przemieniecki 1968 ch. 5 / ch. 11;
    Friedman & Kosmatka 1993).
    """
    L = length
    p = phi
    n_el = L.shape[0]

    # Stiffness: EI/((1+Φ)L³) [[12, 6L, -12, 6L], [., (4+Φ)L², -6L, (2-Φ)L²], ...].
    c = ei / ((1.0 + p) * L**3)
    k = np.empty((n_el, 4, 4))
    k[:, 0, 0] = 12.0
    k[:, 0, 1] = 6.0 * L
    k[:, 0, 2] = -12.0
    k[:, 0, 3] = 6.0 * L
    k[:, 1, 1] = (4.0 + p) * L**2
    k[:, 1, 2] = -6.0 * L
    k[:, 1, 3] = (2.0 - p) * L**2
    k[:, 2, 2] = 12.0
    k[:, 2, 3] = -6.0 * L
    k[:, 3, 3] = (4.0 + p) * L**2

    # Translational inertia ρA L/(1+Φ)² × polynomial in Φ.
    a = rho_a * L / (1.0 + p) ** 2
    t11 = 13.0 / 35.0 + 7.0 * p / 10.0 + p**2 / 3.0
    t12 = (11.0 / 210.0 + 11.0 * p / 120.0 + p**2 / 24.0) * L
    t13 = 9.0 / 70.0 + 3.0 * p / 10.0 + p**2 / 6.0
    t14 = (13.0 / 420.0 + 3.0 * p / 40.0 + p**2 / 24.0) * L
    t22 = (1.0 / 105.0 + p / 60.0 + p**2 / 120.0) * L**2
    t24 = (1.0 / 140.0 + p / 60.0 + p**2 / 120.0) * L**2
    mt = np.empty((n_el, 4, 4))
    mt[:, 0, 0] = t11
    mt[:, 0, 1] = t12
    mt[:, 0, 2] = t13
    mt[:, 0, 3] = -t14
    mt[:, 1, 1] = t22
    mt[:, 1, 2] = t14
    mt[:, 1, 3] = -t24
    mt[:, 2, 2] = t11
    mt[:, 2, 3] = -t12
    mt[:, 3, 3] = t22

    # Rotary inertia ρI/((1+Φ)² L) × polynomial in Φ.
    b = rho_i / ((1.0 + p) ** 2 * L)
    r12 = (0.1 - 0.5 * p) * L
    r22 = (2.0 / 15.0 + p / 6.0 + p**2 / 3.0) * L**2
    r24 = (-1.0 / 30.0 - p / 6.0 + p**2 / 6.0) * L**2
    mr = np.empty((n_el, 4, 4))
    mr[:, 0, 0] = 1.2
    mr[:, 0, 1] = r12
    mr[:, 0, 2] = -1.2
    mr[:, 0, 3] = r12
    mr[:, 1, 1] = r22
    mr[:, 1, 2] = -r12
    mr[:, 1, 3] = r24
    mr[:, 2, 2] = 1.2
    mr[:, 2, 3] = -r12
    mr[:, 3, 3] = r22

    for i in range(4):  # symmetric lower triangle (loop over the 4×4 entries, not elements)
        for jj in range(i):
            for mat in (k, mt, mr):
                mat[:, i, jj] = mat[:, jj, i]
    k *= c[:, None, None]
    m = a[:, None, None] * mt + b[:, None, None] * mr
    return k, m


def _scatter(target: np.ndarray, dofs: np.ndarray, block: np.ndarray) -> None:
    """``target[:, dofs, dofs] = block`` entry by entry (strided copies beat fancy indexing)."""
    for a, da in enumerate(dofs):
        for b, db in enumerate(dofs):
            target[:, da, db] = block[:, a, b]


def beam_matrices(
    length: np.ndarray | float,
    section: BeamSection,
    E: np.ndarray | float,
    G: np.ndarray | float,
    rho: np.ndarray | float,
    *,
    shear: bool = True,
    rotary_inertia: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and consistent mass of 2-node 3-D Timoshenko beam elements, in local axes.

    Parameters
    ----------
    length
        Element length L [m], scalar or ``(n_el,)``.
    section
        :class:`BeamSection`; each field scalar or ``(n_el,)``.
    E, G
        Young's and shear moduli [Pa], scalar or ``(n_el,)``.
    rho
        Density [kg/m³], scalar or ``(n_el,)``.
    shear
        Include transverse shear deformation (Timoshenko, shear parameter Φ = 12EI/(κGAL²)).
        ``False`` gives Euler–Bernoulli bending (Φ = 0).
    rotary_inertia
        Include the section rotary inertia ρI in the bending mass (Timoshenko/Rayleigh).
        ``False`` drops it (classical Euler–Bernoulli mass). Torsional inertia ρ(I_y+I_z) is
        always included.

    Returns
    -------
    K, M
        ``(n_el, 12, 12)`` stiffness [N/m, N, N m per rad] and consistent mass [kg, kg m, kg m²]
        in element local axes, DOF order ``(ux, uy, uz, rx, ry, rz)`` at node 1 then node 2.
        Rotate to global with ``flexrocket.fem.assembly.rotate_element_matrices(K, R)`` where
        ``R = beam_frame(x1, x2)``.

    Raises
    ------
    ModelError (a ValueError)
        If any length, area, I_y, I_z, J, E, G, ρ (or κ when ``shear``) is not finite and
        positive; the message names the first offending element index.
    """
    fields = {
        "length": length,
        "area": section.area,
        "iy": section.iy,
        "iz": section.iz,
        "j": section.j,
        "kappa_y": section.kappa_y,
        "kappa_z": section.kappa_z,
        "E": E,
        "G": G,
        "rho": rho,
    }
    try:
        arrs = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in fields.values()))
    except ValueError as exc:
        shapes = {k: np.shape(v) for k, v in fields.items()}
        raise ModelError(f"beam element inputs do not broadcast over elements: {shapes}") from exc
    if arrs[0].ndim > 1:
        raise ModelError(f"beam element inputs must be scalars or 1-D, got shape {arrs[0].shape}")
    v = {k: np.atleast_1d(a).copy() for k, a in zip(fields, arrs, strict=True)}
    check = ["length", "area", "iy", "iz", "j", "E", "G", "rho"]
    if shear:
        check += ["kappa_y", "kappa_z"]
    for name in check:
        _check_positive(name, v[name])

    L, A = v["length"], v["area"]
    E_, G_, rho_ = v["E"], v["G"], v["rho"]
    n_el = L.shape[0]
    if shear:
        phi_y = 12.0 * E_ * v["iz"] / (v["kappa_y"] * G_ * A * L**2)
        phi_z = 12.0 * E_ * v["iy"] / (v["kappa_z"] * G_ * A * L**2)
    else:
        phi_y = phi_z = np.zeros(n_el)
    ri = 1.0 if rotary_inertia else 0.0

    K = np.zeros((n_el, 12, 12))
    M = np.zeros((n_el, 12, 12))

    # Axial bar (ux1, ux2) and torsion bar (rx1, rx2): K = s/L [[1,-1],[-1,1]],
    # M = m L/6 [[2,1],[1,2]] (Przemieniecki 1968 ch. 5 / ch. 11).
    bar = np.array([[1.0, -1.0], [-1.0, 1.0]])
    bar_m = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
    for dofs, stiff, inertia in (
        (np.array([0, 6]), E_ * A, rho_ * A),
        (np.array([3, 9]), G_ * v["j"], rho_ * (v["iy"] + v["iz"])),
    ):
        _scatter(K, dofs, (stiff / L)[:, None, None] * bar)
        _scatter(M, dofs, (inertia * L)[:, None, None] * bar_m)

    # Bending in x–y (about z: I_z, shear κ_y) and x–z (about y: I_y, shear κ_z).
    kxy, mxy = _bending_plane(L, E_ * v["iz"], phi_y, rho_ * A, ri * rho_ * v["iz"])
    _scatter(K, _XY_DOFS, kxy)
    _scatter(M, _XY_DOFS, mxy)
    kxz, mxz = _bending_plane(L, E_ * v["iy"], phi_z, rho_ * A, ri * rho_ * v["iy"])
    sgn = _XZ_SIGN[:, None] * _XZ_SIGN[None, :]
    _scatter(K, _XZ_DOFS, kxz * sgn)
    _scatter(M, _XZ_DOFS, mxz * sgn)
    return K, M


def beam_frame(
    x1: np.ndarray,
    x2: np.ndarray,
    ref: np.ndarray | None = None,
    *,
    parallel_tol: float = 1e-6,
) -> np.ndarray:
    """Element axes of beams from node coordinates.

    Parameters
    ----------
    x1, x2
        ``(n_el, 3)`` or ``(3,)`` global coordinates [m] of node 1 and node 2.
    ref
        ``(3,)`` or ``(n_el, 3)`` reference vector (global components) lying in the local x–y
        plane, on the +y side. Default: global z, or global y for elements parallel to global z.
    parallel_tol
        An element is "parallel" to ``ref`` when ``|e_x × r̂| < parallel_tol`` (sine of the angle).

    Returns
    -------
    R
        ``(n_el, 3, 3)`` rotation whose rows are e_x, e_y, e_z in global components, so
        ``u_local = R · u_global``. ``e_x = (x2 − x1)/|x2 − x1|``,
        ``e_z = e_x × ref / |e_x × ref|``, ``e_y = e_z × e_x`` (right-handed).

    Raises
    ------
    ModelError (a ValueError)
        Zero-length element, or an explicit ``ref`` parallel to the element; names the element.

    Notes
    -----
    With the default reference, an element within ``parallel_tol`` of global z switches to
    global y, so for non-axisymmetric sections of near-z members pass ``ref`` explicitly to
    keep the section orientation continuous.
    """
    x1 = np.atleast_2d(np.asarray(x1, dtype=float))
    x2 = np.atleast_2d(np.asarray(x2, dtype=float))
    x1, x2 = np.broadcast_arrays(x1, x2)
    if x1.ndim != 2 or x1.shape[1] != 3:
        raise ModelError(f"beam node coordinates must be (n_el, 3), got shape {x1.shape}")
    d = x2 - x1
    length = np.linalg.norm(d, axis=1)
    _check_positive("length |x2 - x1|", length)
    ex = d / length[:, None]
    n_el = ex.shape[0]

    if ref is None:
        r = np.broadcast_to(np.array([0.0, 0.0, 1.0]), (n_el, 3)).copy()
        par = np.linalg.norm(np.cross(ex, r), axis=1) < parallel_tol
        r[par] = (0.0, 1.0, 0.0)
    else:
        r = np.broadcast_to(np.asarray(ref, dtype=float), (n_el, 3)).copy()
        rn = np.linalg.norm(r, axis=1)
        _check_positive("|ref|", rn)
        r /= rn[:, None]
        par = np.linalg.norm(np.cross(ex, r), axis=1) < parallel_tol
        if np.any(par):
            idx = int(np.flatnonzero(par)[0])
            raise ModelError(
                f"beam element {idx}: reference vector {r[idx]} is parallel to the element axis"
                f" {ex[idx]}; it cannot define the local x–y plane"
            )
    ez = np.cross(ex, r)
    ez /= np.linalg.norm(ez, axis=1)[:, None]
    ey = np.cross(ez, ex)
    return np.stack([ex, ey, ez], axis=1)


def cowper_kappa_hollow_circle(m: np.ndarray | float, nu: np.ndarray | float) -> np.ndarray:
    """Cowper (1966) shear coefficient of a hollow circular section.

    κ = 6(1+ν)(1+m²)² / ((7+6ν)(1+m²)² + (20+12ν)m²), with m = R_i/R_o ∈ [0, 1]
    (Cowper 1966, "The shear coefficient in Timoshenko's beam theory", J. Appl. Mech. 33,
    335–340, table of section shear coefficients). Limits: solid (m = 0) κ = 6(1+ν)/(7+6ν);
    thin-walled tube (m → 1) κ = 2(1+ν)/(4+3ν).

    Parameters
    ----------
    m
        Radius ratio R_i/R_o [-], broadcast with ``nu``.
    nu
        Poisson's ratio [-], in (−1, 0.5].

    Returns
    -------
    numpy.ndarray
        κ [-], broadcast shape of ``m`` and ``nu``.
    """
    m = np.asarray(m, dtype=float)
    nu = np.asarray(nu, dtype=float)
    if np.any(~np.isfinite(m) | (m < 0.0) | (m > 1.0)):
        raise ModelError(f"radius ratio m = Ri/Ro must lie in [0, 1], got {m}")
    if np.any(~np.isfinite(nu) | (nu <= -1.0) | (nu > 0.5)):
        raise ModelError(f"Poisson's ratio must lie in (-1, 0.5], got {nu}")
    s = (1.0 + m**2) ** 2
    return 6.0 * (1.0 + nu) * s / ((7.0 + 6.0 * nu) * s + (20.0 + 12.0 * nu) * m**2)


def hollow_circular_section(
    outer_radius: np.ndarray | float,
    inner_radius: np.ndarray | float,
    nu: np.ndarray | float,
) -> BeamSection:
    """Section properties of a circular annulus (tube); vectorized over elements.

    A = π(R_o² − R_i²), I_y = I_z = π/4 (R_o⁴ − R_i⁴), J = I_p = 2I (exact Saint-Venant
    constant for a circular annulus), κ_y = κ_z from :func:`cowper_kappa_hollow_circle`.

    Parameters
    ----------
    outer_radius : float or ndarray
        R_o [m] > 0, scalar or ``(n_el,)``.
    inner_radius : float or ndarray
        R_i [m] with 0 ≤ R_i < R_o (0 for a solid circle).
    nu : float or ndarray
        Poisson's ratio [-] used by the Cowper shear coefficient.

    Returns
    -------
    BeamSection
        A [m²], I_y = I_z [m⁴], J [m⁴] and κ_y = κ_z [-], broadcast to the inputs' shape.

    Raises
    ------
    ModelError
        When R_o is not finite and > 0, or R_i is outside 0 ≤ R_i < R_o.
    """
    ro, ri, nu_ = np.broadcast_arrays(
        np.asarray(outer_radius, dtype=float),
        np.asarray(inner_radius, dtype=float),
        np.asarray(nu, dtype=float),
    )
    ro1, ri1 = np.atleast_1d(ro), np.atleast_1d(ri)
    _check_positive("outer_radius", ro1)
    bad = ~np.isfinite(ri1) | (ri1 < 0.0) | (ri1 >= ro1)
    if np.any(bad):
        idx = int(np.flatnonzero(bad)[0])
        raise ModelError(
            f"beam element {idx}: inner_radius must satisfy 0 <= Ri < Ro,"
            f" got Ri={float(ri1[idx])!r}, Ro={float(ro1[idx])!r}"
        )
    area = np.pi * (ro**2 - ri**2)
    i = 0.25 * np.pi * (ro**4 - ri**4)
    kappa = cowper_kappa_hollow_circle(ri / ro, nu_)
    return BeamSection(area=area, iy=i, iz=i.copy(), j=2.0 * i, kappa_y=kappa, kappa_z=kappa.copy())
