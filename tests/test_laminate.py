"""Orthotropic plies and symmetric laminates (`laminate`) in the fin shells, against
references nobody here wrote: Tsai & Hahn's reduced stiffness of T300/5208, the Tsai–Pagano
invariants of a quasi-isotropic laminate, Euler–Bernoulli and St Venant strips of laminated
plates, and the convergence of a quasi-isotropic layup's plate to the isotropic plate."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg as sla

from flexrocket.errors import ConfigError
from flexrocket.fem.assembly import assemble
from flexrocket.fem.shell import shell_matrices
from flexrocket.laminate import PLIES, Laminate, Ply, parse_layup, ply_from_config

CARBON = PLIES["carbon-epoxy-ud"]
QI = (0, 45, -45, 90, 90, -45, 45, 0)


def test_the_reduced_stiffness_is_tsai_and_hahns():
    """T300/5208: Q11 = 181.8, Q22 = 10.34, Q12 = 2.897, Q66 = 7.17 GPa (Tsai & Hahn 1980,
    Table 1.1, from E1 = 181, E2 = 10.3, ν12 = 0.28, G12 = 7.17 GPa)."""
    Q = CARBON.reduced_stiffness() / 1e9
    assert Q[0, 0] == pytest.approx(181.8, rel=1e-3)
    assert Q[1, 1] == pytest.approx(10.34, rel=1e-3)
    assert Q[0, 1] == pytest.approx(2.897, rel=1e-3)
    assert Q[2, 2] == pytest.approx(7.17, rel=1e-12)


def test_a_quasi_isotropic_laminate_has_the_tsai_pagano_invariants():
    """[0/±45/90]s: A/t = [[U1, U4, 0], [U4, U1, 0], [0, 0, (U1 − U4)/2]] with U1 = (3Q11 +
    3Q22 + 2Q12 + 4Q66)/8, U4 = (Q11 + Q22 + 6Q12 − 4Q66)/8 (Tsai & Pagano 1968), in any
    axes; its E = (U1² − U4²)/U1 and ν = U4/U1. Its bending is not isotropic (D11 ≠ D22)."""
    L = Laminate("qi", CARBON, QI)
    Q = CARBON.reduced_stiffness()
    U1 = (3 * Q[0, 0] + 3 * Q[1, 1] + 2 * Q[0, 1] + 4 * Q[2, 2]) / 8
    U4 = (Q[0, 0] + Q[1, 1] + 6 * Q[0, 1] - 4 * Q[2, 2]) / 8
    want = np.array([[U1, U4, 0], [U4, U1, 0], [0, 0, (U1 - U4) / 2]])
    for phi in (0.0, 0.3, 1.1):
        np.testing.assert_allclose(L.membrane(phi), want, rtol=1e-12, atol=1e-6 * U1)
    assert L.E == pytest.approx((U1**2 - U4**2) / U1, rel=1e-12)
    assert L.nu == pytest.approx(U4 / U1, rel=1e-12)
    D = L.bending()
    assert D[0, 0] > 1.5 * D[1, 1]  # the 0° plies outside
    iso = Ply("iso", 70e9, 70e9, 70e9 / 2.6, 0.3, 2700.0)
    Li = Laminate("iso", iso, (0, 30, 30, 0))
    cm = 70e9 / (1 - 0.09) * np.array([[1, 0.3, 0], [0.3, 1, 0], [0, 0, 0.35]])
    np.testing.assert_allclose(Li.membrane(0.7), cm, rtol=1e-12, atol=1e-3)
    np.testing.assert_allclose(Li.bending(0.7), cm, rtol=1e-12, atol=1e-3)
    assert Li.G == pytest.approx(70e9 / 2.6, rel=1e-12)


def _strip_modes(lam, L, b, t, nx=40, ny=4, n_modes=6):
    """A cantilever strip [0, L] × [0, b] of ``lam``, 0° along x, clamped at x = 0: its
    lowest circular frequencies [rad/s] (plate and membrane DOFs)."""
    x = np.linspace(0, L, nx + 1)
    y = np.linspace(0, b, ny + 1)
    xx, yy = np.meshgrid(x, y, indexing="ij")
    nodes = np.column_stack([xx.ravel(), yy.ravel()])
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    n0 = (i * (ny + 1) + j).ravel()
    conn = np.column_stack([n0, n0 + ny + 1, n0 + ny + 2, n0 + 1])
    sm = shell_matrices(nodes[conn], *lam.penalty_constants, lam.rho, membrane=lam.membrane(),
                        bending=lam.bending(), shear_modulus=lam.transverse_shear_modulus)
    dofs = (6 * conn[:, :, None] + np.arange(6)).reshape(len(conn), 24)
    n = 6 * len(nodes)
    K, M = assemble(n, dofs, sm.stiffness(t)), assemble(n, dofs, sm.mass(t))
    fixed = np.zeros((len(nodes), 6), dtype=bool)
    fixed[np.isclose(nodes[:, 0], 0.0)] = True
    free = np.flatnonzero(~fixed.ravel())
    w2, vec = sla.eigsh(K[free][:, free], k=n_modes, M=M[free][:, free], sigma=0.0)
    order = np.argsort(w2)
    full = np.zeros((n, n_modes))
    full[free] = vec[:, order]
    tip = np.isclose(nodes[:, 0], L)
    w_tip = full[6 * np.flatnonzero(tip) + 2]  # the tip's transverse displacement, per mode
    edge0, edge1 = w_tip[0], w_tip[-1]  # y = 0 and y = b at the tip
    twist = np.abs(edge0 - edge1) > 10 * np.abs(edge0 + edge1)  # opposite edges: torsion
    return np.sqrt(w2[order]), twist


@pytest.mark.parametrize("angles", [(0, 0, 0, 0), (90, 90, 90, 90), (0, 90, 90, 0),
                                    (90, 0, 0, 90)], ids=["0", "90", "0-90s", "90-0s"])
def test_a_laminated_strip_bends_as_the_euler_bernoulli_beam_of_its_d11(angles, validation):
    """A cantilever strip (0.5 × 0.04 m, 2 mm) bends at (1.8751²/2π) √(E_b I/(ρ A L⁴)) with
    the laminated beam's E_b = 12/(t³ (D⁻¹)₁₁) (Whitney, *Structural Analysis of Laminated
    Anisotropic Plates*, §4: a narrow plate's bending stiffness): within 1 %. E_b = E1 for
    0°, E2 for 90°, and the cross-plies [0/90]s and [90/0]s differ by their outer plies
    (4.3×), though their membranes are the same."""
    L, b, t = 0.5, 0.04, 0.002
    lam = Laminate("strip", CARBON, angles)
    Eb = 12.0 / (t**3 * np.linalg.inv(lam.bending() * t**3 / 12)[0, 0])
    w_beam = 1.8751**2 * np.sqrt(Eb * t**2 / (12 * lam.rho * L**4))
    w, twist = _strip_modes(lam, L, b, t)
    w = w[~twist]
    bend = w[np.argmin(np.abs(w - w_beam))]
    assert bend == pytest.approx(w_beam, rel=0.01)
    validation(f"laminated strip {list(angles)}: first bending", "Euler-Bernoulli beam of "
               "E_b = 12/(t^3 d11) (Whitney)", bend / w_beam - 1, "1 %")


def test_a_laminated_strip_twists_as_st_venant_with_d66():
    """Its first torsion at (1/4L) √(GJ/(ρ I_p)), GJ = 4 D66 b (1 − 0.630 t/b) (St Venant's
    thin strip with Roark's edge correction), I_p = b³t/12 + bt³/12, for cross-ply strips (no
    bending–twisting coupling: D16 = D26 = 0): within 8 %, above it. St Venant leaves out
    the clamp's restraint of the section's warping, which the plate carries through D11: the
    converged excess is 2.6 % for an isotropic strip, 3.1 % for [90/0]s and 6.7 % for [0/90]s
    (its stiff 0° plies outside), the ordering asserted. A [±45]s laminate's twisting modulus
    12 D66/t³ is 3.3 × a unidirectional one's."""
    L, b, t = 0.5, 0.04, 0.002
    excess = {}
    for angles in ((0, 90, 90, 0), (90, 0, 0, 90)):
        lam = Laminate("tors", CARBON, angles)
        D66 = lam.bending()[2, 2] * t**3 / 12
        GJ = 4 * D66 * b * (1 - 0.630 * t / b)
        Ip = lam.rho * (b**3 * t + b * t**3) / 12
        w_t = np.pi / (2 * L) * np.sqrt(GJ / Ip)
        w, twist = _strip_modes(lam, L, b, t, nx=40, ny=8, n_modes=8)
        excess[angles] = w[twist][0] / w_t - 1  # the first mode whose tip edges move apart
    assert all(0 < e < 0.08 for e in excess.values()), excess
    assert excess[(0, 90, 90, 0)] > excess[(90, 0, 0, 90)]
    assert Laminate("pm", CARBON, (45, -45, -45, 45)).G / Laminate("ud", CARBON, (0, 0)).G > 3.0


def test_more_quasi_isotropic_plies_converge_to_the_isotropic_plate():
    """A square cantilever plate of [0/±45/90]_ns against the isotropic plate of the same
    membrane E and ν (same mesh): the first five frequencies' largest difference halves at
    each doubling of the stack (n = 1, 2, 4, 8: 30, 15, 7.8, 3.9 %), first order in 1/n toward
    0 — the bending of a repeated quasi-isotropic sub-laminate tends to the isotropic one's."""
    def square(angles_or_none):
        a, t, n = 0.2, 0.002, 10
        x = np.linspace(0, a, n + 1)
        xx, yy = np.meshgrid(x, x, indexing="ij")
        nodes = np.column_stack([xx.ravel(), yy.ravel()])
        i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        n0 = (i * (n + 1) + j).ravel()
        conn = np.column_stack([n0, n0 + n + 1, n0 + n + 2, n0 + 1])
        qi = Laminate("qi", CARBON, QI)
        if angles_or_none is None:
            sm = shell_matrices(nodes[conn], qi.E, qi.nu, qi.rho)
        else:
            lam = Laminate("l", CARBON, angles_or_none)
            sm = shell_matrices(nodes[conn], qi.E, qi.nu, qi.rho, membrane=lam.membrane(),
                                bending=lam.bending(), shear_modulus=qi.E / (2 * (1 + qi.nu)))
        dofs = (6 * conn[:, :, None] + np.arange(6)).reshape(len(conn), 24)
        nd = 6 * len(nodes)
        K, M = assemble(nd, dofs, sm.stiffness(t)), assemble(nd, dofs, sm.mass(t))
        fixed = np.zeros((len(nodes), 6), dtype=bool)
        fixed[np.isclose(nodes[:, 0], 0.0)] = True
        fixed[:, [0, 1, 5]] = True
        free = np.flatnonzero(~fixed.ravel())
        w2 = sla.eigsh(K[free][:, free], k=5, M=M[free][:, free], sigma=0.0,
                       return_eigenvectors=False)
        return np.sqrt(np.sort(w2))

    iso = square(None)
    errs = []
    for n in (1, 2, 4, 8):
        half = [0, 45, -45, 90] * n
        errs.append(np.abs(square(tuple(half + half[::-1])) / iso - 1).max())
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 1.8) & (ratios < 2.2)), errs  # first order in 1/n
    assert errs[3] < 0.05


def test_a_carbon_fin_in_the_vehicle_file(tmp_path):
    """``[fins] layup`` with a ply ``material``: the fin's root-clamped flap follows its
    spanwise bending stiffness D22 — fibres along the span (90° from the body axis) outside,
    [90/0]s, flap at √(D22 ratio) = 2.0 × the [0/90]s fin's, within 10 % (the fin is a
    low-aspect-ratio plate, not a strip) — and the file writes back the same laminate."""
    from flexrocket.casefile import load_vehicle, save_vehicle
    from flexrocket.fem import mesh_vehicle
    from flexrocket.fem.modal import fin_root_clamped_modes

    base = (Path(__file__).resolve().parents[1] / "examples"
            / "sounding_rocket.toml").read_text().split("\n[motor]")[0]
    freq = {}
    for name, layup in (("outer0", '["0", "90", "90", "0"]'), ("outer90", "[90, 0, 0, 90]")):
        text = base.replace('material = "aluminium-6061-t6"\n\n[[point_mass]]',
                            f'material = "carbon-epoxy-ud"\nlayup = {layup}\n\n[[point_mass]]',
                            1)
        assert "layup" in text
        path = tmp_path / f"{name}.toml"
        path.write_text(text)
        v = load_vehicle(path)
        assert isinstance(v.fins[0].material, Laminate)
        model = mesh_vehicle(v)
        res = next(iter(fin_root_clamped_modes(model, 2, identify=False).values()))
        freq[name] = float(np.sqrt(res.eigenvalues[0]) / (2 * np.pi))
        save_vehicle(v, tmp_path / f"{name}_back.toml")
        back = load_vehicle(tmp_path / f"{name}_back.toml")
        assert back.fins[0].material == v.fins[0].material
    d22 = {k: Laminate("x", CARBON, a).bending()[1, 1]
           for k, a in (("outer0", (0, 90, 90, 0)), ("outer90", (90, 0, 0, 90)))}
    want = np.sqrt(d22["outer90"] / d22["outer0"])
    assert freq["outer90"] / freq["outer0"] == pytest.approx(want, rel=0.10)


def test_bad_layups_are_named():
    with pytest.raises(ConfigError, match="not symmetric"):
        Laminate("x", CARBON, (0, 45, 90))
    with pytest.raises(ConfigError, match="unknown ply"):
        ply_from_config("aluminium", "fins.material")
    with pytest.raises(ConfigError, match="needs E2"):
        ply_from_config({"E1": 1e9, "G12": 1e9, "nu12": 0.3, "rho": 1}, "fins.material")
    with pytest.raises(ConfigError, match=r"layup\[1\]"):
        parse_layup(["0", "abc"], "fins.layup")
    assert parse_layup(["+45", "-45", 90, "0 deg"], "x") == (45.0, -45.0, 90.0, 0.0)


def test_the_monte_carlo_scales_a_laminate_through_its_plies(tmp_path):
    """The dispersion's mass and stiffness scales reach a laminated fin through its ply (a
    laminate has no E of its own to scale): ρ × m, E1, E2, G12 × s, the layup kept."""
    from dataclasses import replace

    from flexrocket.geometry import FinSet
    from flexrocket.montecarlo import _scaled_vehicle

    lam = Laminate("l", CARBON, QI)
    from flexrocket.casefile import load_vehicle

    v = load_vehicle(Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml")
    v = replace(v, fins=tuple(replace(f, material=lam) for f in v.fins))
    assert isinstance(v.fins[0], FinSet)
    s = _scaled_vehicle(v, mass=1.1, stiffness=0.9)
    ply = s.fins[0].material.ply
    assert (ply.rho, ply.E1, ply.E2, ply.G12) == pytest.approx(
        (1.1 * CARBON.rho, 0.9 * CARBON.E1, 0.9 * CARBON.E2, 0.9 * CARBON.G12))
    assert s.fins[0].material.angles == lam.angles
