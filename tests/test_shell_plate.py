"""Verification of the MITC4 flat shell element (flexrocket.fem.shell) against plate theory.

References used below:

* Leissa, A. W. (1973) "The free vibration of rectangular plates", J. Sound Vib. 31(3),
  257–293: C-F-F-F square plate, ν = 0.3, 36-term beam-function Ritz (upper bounds)
  λ = ωa²√(ρt/D) = 3.4917, 8.5246, 21.429, 27.331, 31.111. The code_aster validation test
  SDLS01 (manual V2.03.001) quotes the same values rounded, 3.492, 8.525, 21.43, 27.33,
  31.11, attributing them to Barton (1951, J. Appl. Mech. 18, 129–134).
* Converged Kirchhoff values from a Ritz solution with Legendre polynomials (computed here by
  ``_ritz_cantilever``, a polynomial Ritz method in the spirit of Bhat 1985, J. Sound Vib.
  102, 493–499); for the square plate it gives 3.4711, 8.5067, 21.285, 27.199, 30.956, about
  0.6 % below Leissa's upper bounds for mode 1, in agreement with the converged values in the
  later literature (e.g. Gorman's superposition solutions).
* Mindlin, R. D. (1951) / Mindlin, Schacknow & Deresiewicz (1956): closed-form simply
  supported Mindlin plate, solved here as the 3×3 eigenproblem of the (m, n) Navier mode.
* Timoshenko & Woinowsky-Krieger (1959), "Theory of Plates and Shells", 2nd ed., Table 8:
  simply supported square plate under uniform load, ν = 0.3, w_max = 0.00406 q a⁴ / D.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sl
import scipy.sparse.linalg as sla
from numpy.polynomial import legendre

from flexrocket.fem.assembly import assemble, rotate_element_matrices
from flexrocket.fem.shell import (
    DEFAULT_DRILL_FACTOR,
    DRILL_FREQUENCY_RATIO,
    ShellMatrices,
    local_frame,
    shell_matrices,
)

E_AL = 70e9  # Pa
NU = 0.3
RHO = 2700.0  # kg/m³

# Leissa (1973), C-F-F-F, a/b = 1, ν = 0.3 (Ritz upper bounds).
LEISSA_CFFF_SQUARE = np.array([3.4917, 8.5246, 21.429, 27.331, 31.111])


def _rotation(angles: tuple[float, float, float]) -> np.ndarray:
    """Proper rotation matrix from three successive axis rotations (x, then y, then z)."""
    ax, ay, az = angles
    rx = np.array([[1, 0, 0], [0, np.cos(ax), -np.sin(ax)], [0, np.sin(ax), np.cos(ax)]])
    ry = np.array([[np.cos(ay), 0, np.sin(ay)], [0, 1, 0], [-np.sin(ay), 0, np.cos(ay)]])
    rz = np.array([[np.cos(az), -np.sin(az), 0], [np.sin(az), np.cos(az), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _rigid_modes(xyz: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """``(6 n_node, 6)`` rigid-body modes (3 translations, 3 rotations about ``origin``)."""
    n = xyz.shape[0]
    phi = np.zeros((n, 6, 6))
    r = xyz - origin
    for k in range(3):
        phi[:, k, k] = 1.0
        axis = np.zeros(3)
        axis[k] = 1.0
        phi[:, 0:3, 3 + k] = np.cross(axis, r)
        phi[:, 3 + k, 3 + k] = 1.0
    return phi.reshape(6 * n, 6)


def _polygon_moments(xy: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Area, centroid and second moments [[∫x², ∫xy], [∫xy, ∫y²]] about the centroid."""
    x, y = xy[:, 0], xy[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cr = x * y1 - x1 * y
    area = 0.5 * cr.sum()
    cx = (cr * (x + x1)).sum() / (6 * area)
    cy = (cr * (y + y1)).sum() / (6 * area)
    ixx = (cr * (x**2 + x * x1 + x1**2)).sum() / 12 - area * cx**2
    iyy = (cr * (y**2 + y * y1 + y1**2)).sum() / 12 - area * cy**2
    ixy = (cr * (x * y1 + 2 * x * y + 2 * x1 * y1 + x1 * y)).sum() / 24 - area * cx * cy
    return area, np.array([cx, cy]), np.array([[ixx, ixy], [ixy, iyy]])


def _grid(a: float, b: float, nx: int, ny: int, skew: float = 0.0):
    """Structured nx × ny quad mesh of [0, a] × [0, b]; ``skew`` distorts interior nodes."""
    x = np.linspace(0.0, a, nx + 1)
    y = np.linspace(0.0, b, ny + 1)
    xx, yy = np.meshgrid(x, y, indexing="ij")
    if skew:
        # Smooth, boundary-preserving distortion (interior lines become wavy).
        xx = xx + skew * (a / nx) * np.sin(np.pi * xx / a) * np.sin(2 * np.pi * yy / b)
        yy = yy + skew * (b / ny) * np.sin(2 * np.pi * xx / a) * np.sin(np.pi * yy / b)
    nodes = np.column_stack([xx.ravel(), yy.ravel()])
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    n0 = (i * (ny + 1) + j).ravel()
    conn = np.column_stack([n0, n0 + ny + 1, n0 + ny + 2, n0 + 1])
    return nodes, conn


def _edofs(conn: np.ndarray) -> np.ndarray:
    return (6 * conn[:, :, None] + np.arange(6)).reshape(len(conn), 24)


def _plate_system(nodes, conn, t, **kw):
    """Global K, M (CSR) of a flat plate in the x–y plane, local axes = global axes."""
    mats = shell_matrices(nodes[conn], E_AL, NU, RHO, **kw)
    n_dof = 6 * len(nodes)
    dofs = _edofs(conn)
    return assemble(n_dof, dofs, mats.stiffness(t)), assemble(n_dof, dofs, mats.mass(t))


def _lowest(k, m, fixed: np.ndarray, n_modes: int) -> np.ndarray:
    """Lowest ``n_modes`` circular frequencies (rad/s) with DOFs ``fixed`` removed."""
    free = np.flatnonzero(~fixed.ravel())
    kf = k[free][:, free]
    mf = m[free][:, free]
    w2 = sla.eigsh(kf, k=n_modes, M=mf, sigma=0.0, which="LM", return_eigenvectors=False)
    return np.sqrt(np.sort(w2))


def _lam(omega, a, t):
    """Frequency parameter λ = ω a² √(ρ t / D)."""
    d = E_AL * t**3 / (12 * (1 - NU**2))
    return omega * a**2 * np.sqrt(RHO * t / d)


def _cantilever_lambdas(a, b, nx, ny, t, n_modes=5, skew=0.0):
    """C-F-F-F plate: clamped edge x = 0 (length b), free x = a, y = 0, y = b.

    Only plate DOFs (w, θx, θy) are kept: in-plane DOFs are decoupled for a flat plate.
    """
    nodes, conn = _grid(a, b, nx, ny, skew)
    k, m = _plate_system(nodes, conn, t)
    fixed = np.zeros((len(nodes), 6), dtype=bool)
    fixed[:, [0, 1, 5]] = True
    fixed[np.isclose(nodes[:, 0], 0.0)] = True
    return _lam(_lowest(k, m, fixed, n_modes), a, t)


def _ritz_cantilever(a_over_b: float, n_modes: int = 5, p: int = 14) -> np.ndarray:
    """Kirchhoff C-F-F-F frequency parameters λ = ωa²√(ρt/D) by the Ritz method.

    Plate [0, a] × [0, b] clamped at x = 0; trial functions ξ² P_i(2ξ − 1) · P_j(η) with
    ξ = x/a, η = 2y/b − 1 and Legendre polynomials P (i, j < p), which satisfy the clamped
    (geometric) conditions; free edges are natural. Energy functional of Leissa (1973),
    eq. (2). Upper bounds converging from above; p = 14 is converged to ≈1e-4.
    """
    xg, wg = legendre.leggauss(40)
    xi = 0.5 * (xg + 1.0)
    wxi = 0.5 * wg
    fx = np.zeros((3, p, xg.size))
    fy = np.zeros((3, p, xg.size))
    for i in range(p):
        c = np.zeros(i + 1)
        c[i] = 1.0
        pv = legendre.legval(2 * xi - 1, c)
        dp = 2 * legendre.legval(2 * xi - 1, legendre.legder(c))
        ddp = 4 * legendre.legval(2 * xi - 1, legendre.legder(c, 2))
        fx[0, i] = xi**2 * pv
        fx[1, i] = 2 * xi * pv + xi**2 * dp
        fx[2, i] = 2 * pv + 4 * xi * dp + xi**2 * ddp
        for d in range(3):
            fy[d, i] = legendre.legval(xg, legendre.legder(c, d))
    ix = np.einsum("aiq,bkq,q->abik", fx, fx, wxi)
    iy = np.einsum("ajq,blq,q->abjl", fy, fy, wg)
    s = 2.0 * a_over_b  # ∂/∂y = s ∂/∂η with a = 1
    kk = (
        np.kron(ix[2, 2], iy[0, 0])
        + s**4 * np.kron(ix[0, 0], iy[2, 2])
        + NU * s**2 * (np.kron(ix[2, 0], iy[0, 2]) + np.kron(ix[0, 2], iy[2, 0]))
        + 2 * (1 - NU) * s**2 * np.kron(ix[1, 1], iy[1, 1])
    )
    mm = np.kron(ix[0, 0], iy[0, 0])
    w2 = sl.eigh(kk, mm, eigvals_only=True, subset_by_index=[0, n_modes - 1])
    return np.sqrt(w2)


def _mindlin_ss(a, b, t, m=1, n=1, kappa=5.0 / 6.0):
    """Lowest (flexural) λ of the (m, n) mode of a hard simply supported Mindlin plate.

    w = W sin αx sin βy, ψx = X cos αx sin βy, ψy = Y sin αx cos βy (α = mπ/a, β = nπ/b)
    satisfy w = 0, tangential rotation = 0 and normal moment = 0 on all edges; substituting
    into Mindlin's energy (shear κGt, bending D, rotary inertia ρt³/12) gives a 3×3
    generalized eigenproblem whose lowest root is the flexural frequency.
    """
    d = E_AL * t**3 / (12 * (1 - NU**2))
    s = kappa * E_AL / (2 * (1 + NU)) * t
    al, be = m * np.pi / a, n * np.pi / b
    c = d * (1 + NU) / 2 * al * be
    kk = np.array(
        [
            [s * (al**2 + be**2), s * al, s * be],
            [s * al, d * (al**2 + (1 - NU) / 2 * be**2) + s, c],
            [s * be, c, d * (be**2 + (1 - NU) / 2 * al**2) + s],
        ]
    )
    mm = np.diag([RHO * t, RHO * t**3 / 12, RHO * t**3 / 12])
    return _lam(np.sqrt(sl.eigh(kk, mm, eigvals_only=True)[0]), a, t)


def _ss_lambdas(a, nel, t, n_modes=1):
    """Hard simply supported square plate: w = 0 and tangential rotation = 0 on every edge."""
    nodes, conn = _grid(a, a, nel, nel)
    k, m = _plate_system(nodes, conn, t)
    fixed = np.zeros((len(nodes), 6), dtype=bool)
    fixed[:, [0, 1, 5]] = True
    on_x = np.isclose(nodes[:, 0], 0.0) | np.isclose(nodes[:, 0], a)
    on_y = np.isclose(nodes[:, 1], 0.0) | np.isclose(nodes[:, 1], a)
    fixed[on_x, 2] = fixed[on_x, 3] = True  # edge along y: tangential rotation θx
    fixed[on_y, 2] = fixed[on_y, 4] = True  # edge along x: tangential rotation θy
    return _lam(_lowest(k, m, fixed, n_modes), a, t)


# --------------------------------------------------------------------------------------------
# 1. Single element


DISTORTED_QUAD = np.array([[0.0, 0.0], [0.12, 0.01], [0.10, 0.09], [-0.01, 0.07]])


def _element_in_space():
    q = _rotation((0.3, -0.7, 1.1))
    xyz = np.column_stack([DISTORTED_QUAD, np.zeros(4)]) @ q.T + np.array([1.0, 2.0, 3.0])
    return xyz, q


def test_single_element_rigid_modes_symmetry_and_mass():
    """Distorted quad in an arbitrary 3-D orientation: 6 rigid modes, symmetry, exact mass.

    Reference: rigid-body kinematics (exact), and the mass properties of a homogeneous slab
    ρ t ∫(|r|² I − r rᵀ) dV; the FE adds the documented drilling inertia ρ t ℓ_d² A on the
    normal axis.
    """
    t = 0.003
    xyz, q = _element_in_space()
    rot, xy = local_frame(xyz[None])
    np.testing.assert_allclose(rot[0] @ rot[0].T, np.eye(3), atol=1e-14)
    assert np.linalg.det(rot[0]) == pytest.approx(1.0)
    np.testing.assert_allclose(rot[0][2], q[:, 2], atol=1e-14)  # normal = rotated z
    mats = shell_matrices(xy, E_AL, NU, RHO)
    kg = rotate_element_matrices(mats.stiffness(t), rot)[0]
    mg = rotate_element_matrices(mats.mass(t), rot)[0]

    assert np.abs(kg - kg.T).max() <= 1e-14 * np.abs(kg).max()
    assert np.abs(mg - mg.T).max() <= 1e-14 * np.abs(mg).max()
    ev = np.linalg.eigvalsh(kg)
    rel = ev / ev[-1]
    assert np.all(np.abs(rel[:6]) < 1e-12), rel[:8]
    assert rel[6] > 1e-9, rel[:8]  # the 7th is a genuine deformation mode (≈5e-8 here)
    centre = xyz.mean(axis=0)
    phi = _rigid_modes(xyz, centre)
    assert np.abs(kg @ phi).max() <= 1e-12 * np.abs(kg).max()
    assert np.linalg.eigvalsh(mg)[0] > 0.0  # positive definite (every DOF has inertia)

    # Rigid-body mass matrix Φᵀ M Φ against the slab's exact mass properties.
    area, c2, j2 = _polygon_moments(xy[0])
    mass = RHO * t * area
    mrb = phi.T @ mg @ phi
    np.testing.assert_allclose(mrb[:3, :3], mass * np.eye(3), rtol=1e-13, atol=1e-13 * mass)
    # First moment about the node centroid: mass × (area centroid − node centroid).
    c_glob = rot[0].T @ np.array([c2[0], c2[1], 0.0])
    skew = np.array(
        [[0, -c_glob[2], c_glob[1]], [c_glob[2], 0, -c_glob[0]], [-c_glob[1], c_glob[0], 0]]
    )
    np.testing.assert_allclose(mrb[:3, 3:], -mass * skew, atol=1e-12 * mass)
    # Inertia tensor about the node centroid, local axes: in-plane slab + t³ terms.
    r2 = j2 + area * np.outer(c2, c2)  # second area moments about the node centroid
    i_loc = np.zeros((3, 3))
    i_loc[:2, :2] = RHO * t * (np.trace(r2) * np.eye(2) - r2)
    i_loc[2, 2] = RHO * t * np.trace(r2)
    i_loc += RHO * t**3 * area / 12 * np.diag([1.0, 1.0, 0.0])  # slab ∫z² dV
    # FE θz (drilling) inertia, documented, not physical: ρ t ℓ_d² A
    g = E_AL / (2 * (1 + NU))
    drill_length2 = DEFAULT_DRILL_FACTOR * g * (1 - NU**2) * area / (
        4 * E_AL * DRILL_FREQUENCY_RATIO**2)
    i_extra = RHO * t * drill_length2 * area
    i_loc[2, 2] += i_extra
    np.testing.assert_allclose(
        mrb[3:, 3:], rot[0].T @ i_loc @ rot[0], rtol=1e-12, atol=1e-12 * i_loc.max()
    )


def test_thickness_split_is_exact_and_linear_in_material():
    """K1/M1 are the parts ∝ t and K3/M3 those ∝ t³; E and ρ scale them linearly.

    Reference: construction (module docstring); the drilling and shear terms belong to K1,
    bending to K3, the rotary inertia of θx, θy to M3, the drilling inertia (θz) to M1.
    """
    xy = DISTORTED_QUAD[None]
    a = shell_matrices(xy, E_AL, NU, RHO)
    b = shell_matrices(xy, 2 * E_AL, NU, 3 * RHO)
    for name, f in (("K1", 2.0), ("K3", 2.0), ("M1", 3.0), ("M3", 3.0)):
        np.testing.assert_allclose(
            getattr(b, name),
            f * getattr(a, name),
            rtol=1e-13,
            atol=1e-13 * np.abs(getattr(a, name)).max(),
        )
    # Bending (K3) and rotary inertia (M3) act only on θx, θy; M1 on u, v, w and θz.
    rot_dofs = np.zeros(24, dtype=bool)
    rot_dofs[3::6] = rot_dofs[4::6] = True
    assert np.abs(a.K3[0][~rot_dofs]).max() == 0.0
    assert np.abs(a.M3[0][~rot_dofs]).max() == 0.0
    assert np.abs(a.M1[0][rot_dofs]).max() == 0.0
    assert np.all(np.diag(a.M3[0])[rot_dofs] > 0)
    assert np.all(np.diag(a.M1[0])[~rot_dofs] > 0)
    # stiffness()/mass() helpers: scalar or per-element thickness.
    t = np.array([0.002])
    np.testing.assert_array_equal(a.stiffness(t), t[0] * a.K1 + t[0] ** 3 * a.K3)
    np.testing.assert_array_equal(a.mass(0.002), 0.002 * a.M1 + 0.002**3 * a.M3)
    assert isinstance(a, ShellMatrices)


def test_vectorized_matches_per_element_and_material_arrays():
    """Batch evaluation equals element-by-element evaluation (per-element E, ν, ρ)."""
    rng = np.random.default_rng(1)
    base = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    xy = base[None] * rng.uniform(0.05, 0.2, (5, 1, 1)) + rng.uniform(-0.01, 0.01, (5, 4, 2))
    e = rng.uniform(50e9, 200e9, 5)
    nu = rng.uniform(0.2, 0.35, 5)
    rho = rng.uniform(1500, 8000, 5)
    batch = shell_matrices(xy, e, nu, rho)
    for i in range(5):
        one = shell_matrices(xy[i : i + 1], e[i], nu[i], rho[i])
        for name in ("K1", "K3", "M1", "M3"):
            np.testing.assert_allclose(
                getattr(batch, name)[i],
                getattr(one, name)[0],
                rtol=1e-13,
                atol=1e-13 * np.abs(getattr(one, name)).max(),
            )


def test_bad_elements_raise_with_index():
    good = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    clockwise = good[::-1]
    collapsed = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    concave = np.array([[0.0, 0.0], [1.0, 0.0], [0.2, 0.2], [0.0, 1.0]])
    for bad in (clockwise, collapsed, concave):
        with pytest.raises(ValueError, match=r"element index \[1\]"):
            shell_matrices(np.stack([good, bad, good]), E_AL, NU, RHO)
    with pytest.raises(ValueError, match="shape"):
        shell_matrices(good, E_AL, NU, RHO)
    with pytest.raises(ValueError, match="nu"):
        shell_matrices(good[None], E_AL, 0.5, RHO)
    with pytest.raises(ValueError, match="drill_factor"):
        shell_matrices(good[None], E_AL, NU, RHO, drill_factor=0.0)
    warped = np.column_stack([good, [0.0, 0.0, 0.1, 0.0]])
    flat = np.column_stack([good, np.zeros(4)])
    with pytest.raises(ValueError, match=r"warped.*element index \[1\]"):
        local_frame(np.stack([flat, warped]))
    line = np.column_stack([collapsed, np.zeros(4)])
    with pytest.raises(ValueError, match=r"zero area.*element index \[0\]"):
        local_frame(line[None])


def test_local_frame_orientation_and_ccw():
    """e1 along node 1 → 2, right-handed, clockwise global numbering flips e3 only."""
    xyz, q = _element_in_space()
    rot, xy = local_frame(np.stack([xyz, xyz[::-1]]))
    d12 = xyz[1] - xyz[0]
    np.testing.assert_allclose(rot[0, 0], d12 / np.linalg.norm(d12), atol=1e-14)
    np.testing.assert_allclose(rot[1, 2], -rot[0, 2], atol=1e-14)
    for r in rot:
        np.testing.assert_allclose(np.cross(r[0], r[1]), r[2], atol=1e-14)
    # Local coordinates reproduce the element's shape (distances) and are counter-clockwise.
    np.testing.assert_allclose(
        np.linalg.norm(xy[0] - xy[0, 0], axis=1), np.linalg.norm(xyz - xyz[0], axis=1), atol=1e-14
    )
    for e in range(2):
        assert _polygon_moments(xy[e])[0] > 0
    shell_matrices(xy, E_AL, NU, RHO)  # both orderings are accepted after local_frame


# --------------------------------------------------------------------------------------------
# 2. Patch tests (Irons' patch test on a distorted 2×2 patch)

PATCH_NODES = np.array(
    [
        [0.0, 0.0],
        [0.45, -0.05],
        [1.0, 0.0],
        [-0.04, 0.52],
        [0.57, 0.43],
        [1.06, 0.48],
        [0.03, 1.0],
        [0.52, 1.08],
        [1.0, 1.0],
    ]
)
PATCH_CONN = np.array([[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]])


def _patch_solve(exact: np.ndarray, active: list[int]) -> np.ndarray:
    """Prescribe ``exact`` on the 8 boundary nodes, solve the interior node's ``active`` DOFs.

    DOFs not in ``active`` are held at their exact value everywhere; boundary ``θz`` is left
    free in the membrane test (it is not a boundary datum of plane elasticity).
    """
    k, _ = _plate_system(PATCH_NODES, PATCH_CONN, 0.02)
    k = k.toarray()
    free = np.zeros((9, 6), dtype=bool)
    free[4, active] = True
    if 5 in active:
        free[:, 5] = True
    free = free.ravel()
    u = exact.ravel().copy()
    rhs = -k[np.ix_(free, ~free)] @ u[~free]
    sol = u.copy()
    sol[free] = np.linalg.solve(k[np.ix_(free, free)], rhs)
    return sol.reshape(9, 6)


def test_patch_constant_membrane_strain():
    """Linear u, v (constant strain) with θz = ½(v,x − u,y) is reproduced exactly.

    Reference: patch test (Irons); the drilling penalty vanishes for this field.
    """
    x, y = PATCH_NODES.T
    ex = np.zeros((9, 6))
    ex[:, 0] = 1e-3 + 2e-3 * x - 1e-3 * y
    ex[:, 1] = 0.5e-3 + 3e-3 * x + 1.5e-3 * y
    ex[:, 5] = 0.5 * (3e-3 - (-1e-3))
    sol = _patch_solve(ex, [0, 1, 5])
    np.testing.assert_allclose(sol, ex, rtol=0, atol=1e-12)


def test_patch_constant_curvature():
    """w = ½(c1 x² + c2 y² + c3 xy) with θ = rotation of the normal (zero shear) is exact.

    Reference: patch test; MITC4 passes it (Bathe & Dvorkin 1985) because the tied
    covariant shear of this field vanishes at the edge mid-points.
    """
    x, y = PATCH_NODES.T
    c1, c2, c3 = 1e-2, -2e-2, 3e-2
    ex = np.zeros((9, 6))
    ex[:, 2] = 0.5 * (c1 * x**2 + c2 * y**2 + c3 * x * y)
    ex[:, 3] = c2 * y + 0.5 * c3 * x  # θx = ∂w/∂y
    ex[:, 4] = -(c1 * x + 0.5 * c3 * y)  # θy = −∂w/∂x
    sol = _patch_solve(ex, [2, 3, 4])
    np.testing.assert_allclose(sol, ex, rtol=0, atol=1e-13)


# --------------------------------------------------------------------------------------------
# 3. Cantilever plates (C-F-F-F)


def test_ritz_reference_against_leissa():
    """The converged Ritz reference lies just below Leissa's (1973) 36-term upper bounds."""
    ref = _ritz_cantilever(1.0)
    assert np.all(ref < LEISSA_CFFF_SQUARE)
    np.testing.assert_allclose(ref, LEISSA_CFFF_SQUARE, rtol=7e-3)
    np.testing.assert_allclose(ref, [3.4711, 8.5067, 21.285, 27.199, 30.956], rtol=2e-4)


@pytest.mark.parametrize(
    ("a_over_b", "first3_tol"),
    [(1.0, 0.015), (2.0, 0.015), (0.5, 0.015)],
)
def test_cantilever_plate_convergence(a_over_b, first3_tol, validation):
    """C-F-F-F thin plate (t/a = 0.005): λ = ωa²√(ρt/D), a ⟂ clamped edge, b along it.

    Plate [0, a] × [0, b] clamped along x = 0 (edge of length b), other edges free; a/b = 2
    is a span twice the root chord, a/b = 0.5 a fin-like root chord twice the span. Meshes
    of n_a × n_b = (4, 8, 16) × (a/b, 1) square-ish elements. Reference: converged Ritz
    (``_ritz_cantilever``), and for a/b = 1 also Leissa (1973).
    """
    a, b = 1.0, 1.0 / a_over_b
    t = 0.005 * a
    ref = _ritz_cantilever(a_over_b)
    errs = []
    for n in (4, 8, 16):
        nb = n if a_over_b >= 1 else 2 * n
        na = round(nb * a_over_b)
        lam = _cantilever_lambdas(a, b, na, nb, t)
        errs.append(np.abs(lam / ref - 1))
    errs = np.array(errs)
    assert np.all(np.diff(errs, axis=0) < 0), errs  # monotone convergence in every mode
    assert np.all(errs[-1, :3] < first3_tol), errs
    assert np.all(errs[-1] < 0.02), errs
    validation(f"shell cantilever plate a/b = {a_over_b:g}, λ₁ at 16 elements",
               "converged Ritz (Leissa 1973 for a/b = 1)", errs[-1][0], f"{first3_tol:g}")
    if a_over_b == 1.0:
        np.testing.assert_allclose(lam, LEISSA_CFFF_SQUARE, rtol=0.015)


def test_cantilever_distorted_mesh_and_3d_orientation():
    """Same square cantilever on a distorted mesh, rotated into 3-D with all 6 DOFs per node.

    Checks local_frame + rotate_element_matrices + the drilling DOF: the lowest five modes
    must be the plate modes (no spurious drilling / membrane modes) and match the flat
    bending-only model; the distorted 12×12 mesh stays within 2 % of the Ritz reference.
    """
    a, t, n = 1.0, 0.005, 12
    nodes, conn = _grid(a, a, n, n, skew=0.25)
    q = _rotation((0.4, 1.0, -0.6))
    xyz = np.column_stack([nodes, np.zeros(len(nodes))]) @ q.T + np.array([0.3, -0.2, 5.0])
    rot, xy = local_frame(xyz[conn])
    mats = shell_matrices(xy, E_AL, NU, RHO)
    dofs = _edofs(conn)
    n_dof = 6 * len(nodes)
    k = assemble(n_dof, dofs, rotate_element_matrices(mats.stiffness(t), rot))
    m = assemble(n_dof, dofs, rotate_element_matrices(mats.mass(t), rot))
    fixed = np.zeros((len(nodes), 6), dtype=bool)
    fixed[np.isclose(nodes[:, 0], 0.0)] = True
    lam3d = _lam(_lowest(k, m, fixed, 5), a, t)
    lam_flat = _cantilever_lambdas(a, a, n, n, t, skew=0.25)
    np.testing.assert_allclose(lam3d, lam_flat, rtol=1e-7)
    np.testing.assert_allclose(lam3d, _ritz_cantilever(1.0), rtol=0.02)


# --------------------------------------------------------------------------------------------
# 4. Thick plate against Mindlin


def test_mindlin_closed_form_reference_values():
    """Closed form: λ11 = 19.065 for t/a = 0.1, κ = 5/6, ν = 0.3; → 2π² as t → 0."""
    assert _mindlin_ss(1.0, 1.0, 0.1) == pytest.approx(19.065, abs=5e-4)
    assert _mindlin_ss(1.0, 1.0, 1e-4) == pytest.approx(2 * np.pi**2, rel=1e-7)


@pytest.mark.parametrize("t_over_a", [0.1, 0.001])
def test_simply_supported_mindlin_plate(t_over_a):
    """Hard SS square plate (1,1) mode vs the closed-form Mindlin value (≈ 2π² when thin).

    Meshes 4, 8, 16: error decreases and the 16×16 result is within 1 %.
    """
    ref = _mindlin_ss(1.0, 1.0, t_over_a)
    errs = [abs(_ss_lambdas(1.0, n, t_over_a)[0] / ref - 1) for n in (4, 8, 16)]
    assert errs[0] > errs[1] > errs[2], errs
    assert errs[2] < 0.01, errs
    if t_over_a < 0.01:
        assert abs(_ss_lambdas(1.0, 16, t_over_a)[0] / (2 * np.pi**2) - 1) < 0.01


# --------------------------------------------------------------------------------------------
# 5. Shear locking


@pytest.mark.parametrize("n", [2, 4])
def test_no_shear_locking_thin_cantilever(n):
    """Coarse thin cantilever (t/a = 1e-3 and 1e-4) is not locked.

    A locking element's λ grows without bound as t → 0 (shear stiffness ∝ t vs bending ∝ t³).
    MITC4: λ is independent of t/a in [1e-4, 1e-2] to 0.1 %, and the first two modes are
    within a few % of the Kirchhoff (Ritz) value already on the coarse mesh.
    """
    ref = _ritz_cantilever(1.0, n_modes=3)
    lam = {ta: _cantilever_lambdas(1.0, 1.0, n, n, ta, n_modes=3) for ta in (1e-2, 1e-3, 1e-4)}
    np.testing.assert_allclose(lam[1e-3], lam[1e-2], rtol=1e-3)
    np.testing.assert_allclose(lam[1e-4], lam[1e-2], rtol=1e-3)
    np.testing.assert_allclose(lam[1e-3][0], ref[0], rtol=0.03)
    if n >= 4:
        np.testing.assert_allclose(lam[1e-3][1], ref[1], rtol=0.03)


def test_no_shear_locking_static_simply_supported():
    """Uniform load on an SS square plate, t/a = 1e-3, distorted 8×8 mesh.

    Reference: Timoshenko & Woinowsky-Krieger (1959) Table 8, w_max = 0.00406 q a⁴/D (ν = 0.3).
    """
    a, t, q, n = 1.0, 1e-3, 1.0, 8
    nodes, conn = _grid(a, a, n, n, skew=0.2)
    k, _ = _plate_system(nodes, conn, t)
    # Consistent load: ∫ N q dA = q × (rows of the w-part of M1 / ρ summed).
    mats = shell_matrices(nodes[conn], E_AL, NU, 1.0)
    f_el = q * mats.M1[:, 2::6, 2::6].sum(axis=2)
    f = np.zeros(6 * len(nodes))
    np.add.at(f, 6 * conn + 2, f_el)
    fixed = np.zeros((len(nodes), 6), dtype=bool)
    fixed[:, [0, 1, 5]] = True
    on_x = np.isclose(nodes[:, 0], 0.0) | np.isclose(nodes[:, 0], a)
    on_y = np.isclose(nodes[:, 1], 0.0) | np.isclose(nodes[:, 1], a)
    fixed[on_x, 2] = fixed[on_x, 3] = True
    fixed[on_y, 2] = fixed[on_y, 4] = True
    free = np.flatnonzero(~fixed.ravel())
    u = np.zeros_like(f)
    u[free] = sla.spsolve(k[free][:, free].tocsc(), f[free])
    centre = np.argmin(np.linalg.norm(nodes - 0.5 * a, axis=1))
    assert np.allclose(nodes[centre], 0.5 * a)
    d = E_AL * t**3 / (12 * (1 - NU**2))
    coeff = u[6 * centre + 2] * d / (q * a**4)
    assert coeff == pytest.approx(0.00406, rel=0.02)


# --------------------------------------------------------------------------------------------
# Drilling DOF


def test_drilling_penalty_barely_stiffens_in_plane_bending():
    """In-plane cantilever (8×2 elements, tip shear): default γ changes the tip deflection
    by < 1e-4 relative to γ → 0, whereas γ = G (drill_factor = 1) stiffens it by > 1 %.

    Reference: the same model with a vanishing penalty (drill_factor = 1e-8).
    """

    def tip(df):
        nodes, conn = _grid(1.0, 0.25, 8, 2)
        k, _ = _plate_system(nodes, conn, 0.003, drill_factor=df)
        k = k.toarray()
        fixed = np.zeros((len(nodes), 6), dtype=bool)
        fixed[:, [2, 3, 4]] = True
        fixed[np.isclose(nodes[:, 0], 0.0)] = True
        tip_nodes = np.flatnonzero(np.isclose(nodes[:, 0], 1.0))
        f = np.zeros(6 * len(nodes))
        f[6 * tip_nodes + 1] = 1.0 / len(tip_nodes)
        free = np.flatnonzero(~fixed.ravel())
        u = np.zeros_like(f)
        u[free] = np.linalg.solve(k[np.ix_(free, free)], f[free])
        return u[6 * tip_nodes + 1].mean()

    ref = tip(1e-8)
    assert abs(tip(DEFAULT_DRILL_FACTOR) / ref - 1) < 1e-4
    assert tip(1.0) / ref - 1 < -0.01


def test_folded_plate_free_free_has_six_rigid_modes():
    """Free L-shaped folded plate (two 3×3 panels at 90°, plus a skewed third panel).

    With non-coplanar panels the drilling DOF of one panel couples to the bending rotation of
    the other; the assembly must still have exactly six zero-frequency modes.
    Reference: rigid-body kinematics.
    """
    nodes2, conn2 = _grid(0.3, 0.2, 3, 3)
    panels = []
    for q in (np.eye(3), _rotation((np.pi / 2, 0, 0)), _rotation((-np.pi / 3, 0, 0))):
        panels.append(np.column_stack([nodes2, np.zeros(len(nodes2))]) @ q.T)
    # Share the edge y = 0 (nodes with y == 0 coincide in all three panels).
    xyz_all = np.concatenate(panels)
    _, ids, inv = np.unique(np.round(xyz_all, 12), axis=0, return_index=True, return_inverse=True)
    inv = inv.ravel()
    xyz = xyz_all[ids]
    conn = np.concatenate([inv[conn2 + p * len(nodes2)] for p in range(3)])
    rot, xy = local_frame(xyz[conn])
    mats = shell_matrices(xy, E_AL, NU, RHO)
    t = 0.003
    n_dof = 6 * len(xyz)
    k = assemble(n_dof, _edofs(conn), rotate_element_matrices(mats.stiffness(t), rot))
    m = assemble(n_dof, _edofs(conn), rotate_element_matrices(mats.mass(t), rot))
    w2 = sl.eigh(k.toarray(), m.toarray(), eigvals_only=True, subset_by_index=[0, 7])
    phi = _rigid_modes(xyz, xyz.mean(axis=0))
    assert np.abs(k @ phi).max() < 1e-9 * abs(k).max()
    assert np.all(np.abs(w2[:6]) < 1e-6 * w2[6]), w2
    assert w2[6] > 1.0  # first elastic mode well away from zero (rad²/s²)
