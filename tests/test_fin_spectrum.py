"""The root-clamped spectrum of a thick and a thin fin against plate and solid references that
are not ours: no spurious (drilling) modes from 0.5 to 25 mm, the first six modes within 2 %.

The fin is the example's trapezoid (root chord 0.30 m, tip chord 0.12 m, span 0.15 m, leading
edge swept 0.15 m), aluminium 6061-T6, clamped along its root. References, both by
scikit-fem (another package run side by side):

* 3, 10 and 25 mm: **3-D linear elasticity** on triquadratic 27-node hexahedra over the fin's
  volume, the root face held. It carries every physical mode (bending, torsion and the
  in-plane ones) and no drilling field, so an extra mode in the shell model is spurious by
  definition. Convergence measured here (modes 1–6): 24×12×2 against 32×16×3 elements, within
  0.2 % at 10 and 25 mm; 32×16×2 against 32×16×3 within 0.02 % at 3 mm.
* 0.5 mm (t/span = 0.003, where a solid mesh would need a million elements): the **Kirchhoff
  plate** on Argyris triangles (C¹ quintics), clamped along the root; the Mindlin–Kirchhoff
  difference is of order (t/λ)², below 1e-4 here.

The shell model uses a 30 × 18 fin mesh: at the demo's 10 × 6 the sixth mode is 5 % stiff at
25 mm (a mesh error, not a spurious mode; the mesh converges to the solid from above).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh

from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.fem.identify import drilling_share, identify_modes
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.fem.modal import fin_root_clamped_modes, fin_root_dofs
from plate_reference import argyris_root_clamped_hz

skfem = pytest.importorskip("skfem")

N_COMPARED = 6
TOLERANCE = 0.02


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle("examples/sounding_rocket.toml")


def _fin_geometry(vehicle):
    f = vehicle.fins[0]
    return f.root_chord, f.tip_chord, f.span, f.sweep, f.material


def _shell_fin(vehicle, thickness: float, n_chord: int = 30, n_span: int = 18):
    fins = (dataclasses.replace(vehicle.fins[0], thickness=thickness),)
    mesh = dataclasses.replace(vehicle.mesh, fin_chordwise=n_chord, fin_spanwise=n_span)
    return mesh_vehicle(dataclasses.replace(vehicle, fins=fins, mesh=mesh))


def _solid_fin(cr, ct, span, sweep, t, E, nu, rho, n, n_modes=8) -> np.ndarray:
    """Frequencies [Hz] of the fin as a 3-D elastic solid (Hex27), root face y = 0 held.

    The isotropic stiffness is assembled from scalar forms, K_ab = λ G_ab + μ G_ba +
    μ δ_ab Σ_c G_cc with G_ab = ∫ ∂_b φ_j ∂_a φ_i (the same matrix skfem's vector form
    gives, 20 times faster)."""
    from skfem import Basis, BilinearForm, ElementHex2, MeshHex, asm

    nx, ny, nz = n
    unit = MeshHex.init_tensor(np.linspace(0, 1, nx + 1), np.linspace(0, 1, ny + 1),
                               np.linspace(-0.5, 0.5, nz + 1))
    chi, eta, zeta = unit.p
    p = np.vstack([sweep * eta + (cr + (ct - cr) * eta) * chi, span * eta, t * zeta])
    basis = Basis(MeshHex(p, unit.t), ElementHex2())
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    G = {}
    for a in range(3):
        for b in range(a, 3):
            G[a, b] = asm(BilinearForm(lambda u, v, _, a=a, b=b: u.grad[b] * v.grad[a]), basis)
            G[b, a] = G[a, b].T
    lap = G[0, 0] + G[1, 1] + G[2, 2]
    K = sp.bmat([[lam * G[a, b] + mu * G[b, a] + (mu * lap if a == b else 0 * lap)
                  for b in range(3)] for a in range(3)]).tocsr()
    M = sp.block_diag([asm(BilinearForm(lambda u, v, _: rho * u * v), basis)] * 3).tocsr()
    held = basis.get_dofs(lambda x: np.abs(x[1]) < 1e-12).all()
    free = np.setdiff1d(np.arange(basis.N), held)
    free = np.concatenate([free + c * basis.N for c in range(3)])
    w2 = eigsh(K[free][:, free], n_modes, M[free][:, free], sigma=0.0)[0]
    return np.sqrt(np.sort(w2)) / (2 * np.pi)


def _kirchhoff_fin(cr, ct, span, sweep, t, E, nu, rho, n, n_modes=8) -> np.ndarray:
    """Frequencies [Hz] of the Kirchhoff plate over the fin (Argyris triangles, clamped along
    the root: `plate_reference`)."""
    from skfem import MeshTri

    unit = MeshTri.init_tensor(np.linspace(0, 1, n[0] + 1), np.linspace(0, 1, n[1] + 1))
    chi, eta = unit.p
    p = np.vstack([sweep * eta + (cr + (ct - cr) * eta) * chi, span * eta])
    return argyris_root_clamped_hz(MeshTri(p, unit.t), E, nu, rho, t, n_modes)


CASES = [  # thickness [m], reference, its mesh
    (0.5e-3, _kirchhoff_fin, (24, 12)),
    (3e-3, _solid_fin, (32, 16, 2)),
    (10e-3, _solid_fin, (24, 12, 2)),
    (25e-3, _solid_fin, (24, 12, 2)),
]


@pytest.mark.parametrize("thickness,reference,n", CASES, ids=["0.5mm", "3mm", "10mm", "25mm"])
def test_root_clamped_fin_spectrum_has_no_spurious_mode(vehicle, thickness, reference, n,
                                                        validation):
    cr, ct, span, sweep, mat = _fin_geometry(vehicle)
    ref = reference(cr, ct, span, sweep, thickness, mat.E, mat.nu, mat.rho, n)
    res = fin_root_clamped_modes(_shell_fin(vehicle, thickness), N_COMPARED + 2)["fin-1"]
    fe = res.frequencies_hz
    assert "spurious" not in res.kinds
    # one to one: a mode the reference lacks would shift every pair after it
    err = fe[:N_COMPARED] / ref[:N_COMPARED] - 1
    assert np.all(np.abs(err) < TOLERANCE), (fe, ref)
    name = "3-D elastic solid (scikit-fem Hex27)" if reference is _solid_fin else \
        "Kirchhoff plate (scikit-fem Argyris)"
    validation(f"trapezoidal fin {thickness * 1e3:g} mm, root clamped, modes 1–6 (worst)",
               name, float(err[np.argmax(np.abs(err))]), "2 %")


@pytest.mark.parametrize("thickness", [0.5e-3, 25e-3])
def test_drilling_modes_lie_above_every_plate_mode_of_the_mesh(vehicle, thickness):
    # The whole spectrum of a coarse fin (dense solve): every mode whose kinetic energy is in
    # the translations (membrane and bending: the plate's modes) lies below every mode whose
    # energy is in the drilling rotations, thin or thick (with the slab's ρt³/12 on θz the
    # drilling modes fell to 2.2 kHz at 25 mm, below the fin's torsion). Above them may lie
    # only the Mindlin plate's own thickness-shear modes (θx, θy), at √(12κG/ρ)/t.
    import scipy.linalg as sl

    model = _shell_fin(vehicle, thickness, n_chord=6, n_span=4)
    free = fin_root_dofs(model, "fin-1")
    M = model.M[free][:, free].toarray()
    w2, phi_free = sl.eigh(model.K[free][:, free].toarray(), M)
    phi = np.zeros((model.n_dof, w2.size))
    phi[free] = phi_free
    drill = np.array([drilling_share(model, phi[:, j], "fin-1") for j in range(w2.size)])
    e = phi_free * (M @ phi_free)
    translation = e[model.dofs[free, 1] <= 3].sum(axis=0)
    plate = translation > 0.5
    drilling = drill > 0.5
    assert drilling.sum() > 0 and plate.sum() > 0
    assert np.all(drill[plate] < 1e-3)
    assert w2[drilling].min() > 2.0 * w2[plate].max()


def test_a_mode_held_in_the_rotations_is_flagged_spurious(vehicle):
    # A fin field of drilling rotations alone (what a shell with too much θz inertia vibrates
    # in) is named 'spurious', not fin-inplane.
    model = _shell_fin(vehicle, 3e-3, n_chord=6, n_span=4)
    fin = np.isin(model.dofs[:, 0], model.groups["fin-1"]) & ~np.isin(
        model.dofs[:, 0], model.groups["body"])
    phi = np.zeros(model.n_dof)
    rows = np.flatnonzero(fin & (model.dofs[:, 1] == 6))  # rz of the fin nodes
    phi[rows] = np.random.default_rng(1).standard_normal(rows.size)
    phi /= np.sqrt(phi @ (model.M @ phi))
    kinds, _ = identify_modes(model, phi[:, None])
    assert kinds == ["spurious"]
