"""FEModel construction checks, rigid-body properties, modal solver and native I/O.

References: the uniform free-free beam (Blevins, Formulas for Natural Frequency and Mode
Shape, Table 8-1: βL = 4.73004) and the closed-form mass properties of a tube.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from flexrocket.errors import ModelError
from flexrocket.fem.assembly import assemble, rotate_element_matrices
from flexrocket.fem.beam import beam_frame, beam_matrices, hollow_circular_section
from flexrocket.fem.io.native import load_npz, save_npz
from flexrocket.fem.modal import clamped_modes, free_free_modes
from flexrocket.fem.model import FEModel, condense_massless, rigid_residual

E, NU, RHO = 70e9, 0.33, 2700.0
G = E / (2 * (1 + NU))
RO, RI, L = 0.075, 0.073, 3.0


def beam_parts(n=30, release_torsion_in=None, ro=RO, ri=RI):
    x = np.zeros((n + 1, 3))
    x[:, 0] = -np.linspace(0.0, L, n + 1)
    sec = hollow_circular_section(ro, ri, NU)
    k, m = beam_matrices(np.full(n, L / n), sec, E, G, RHO)
    if release_torsion_in is not None:  # a torsional hinge: a mechanism
        e = release_torsion_in
        for i in (3, 9):
            k[e, i, :] = 0.0
            k[e, :, i] = 0.0
    rot = beam_frame(x[:-1], x[1:])
    k, m = rotate_element_matrices(k, rot), rotate_element_matrices(m, rot)
    edofs = np.stack([np.arange(6 * e, 6 * e + 12) for e in range(n)])
    nd = 6 * (n + 1)
    ids = np.arange(1, n + 2)
    dofs = np.column_stack([np.repeat(ids, 6), np.tile(np.arange(1, 7), n + 1)])
    return assemble(nd, edofs, m), assemble(nd, edofs, k), ids, x, dofs


def beam_model(n=30, **kw) -> FEModel:
    M, K, ids, x, dofs = beam_parts(n, **kw)
    return FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs, groups={"body": ids})


def test_rigid_body_properties_of_a_tube():
    # Closed form for a thin-walled tube: m = ρπ(Ro²−Ri²)L, I_x = m(Ro²+Ri²)/2,
    # I_y = I_z = m(3(Ro²+Ri²) + L²)/12 about the CG (any statics text).
    model = beam_model()
    mp = model.mass_properties()
    m = RHO * np.pi * (RO**2 - RI**2) * L
    assert mp.mass == pytest.approx(m, rel=1e-12)
    assert mp.cg_station == pytest.approx(L / 2, rel=1e-12)
    assert mp.inertia_cg[0, 0] == pytest.approx(m * (RO**2 + RI**2) / 2, rel=1e-12)
    i_t = m * (3 * (RO**2 + RI**2) + L**2) / 12
    assert mp.inertia_cg[1, 1] == pytest.approx(i_t, rel=1e-12)
    assert mp.inertia_cg[2, 2] == pytest.approx(i_t, rel=1e-12)
    assert rigid_residual(model) < 1e-14


def test_free_free_modes_count_rigid_and_match_beam_theory():
    model = beam_model(n=40)
    res = free_free_modes(model, 8)
    assert res.n_rigid == 6
    assert res.kinds[:6] == ("rigid",) * 6
    # Mass-normalized, M-orthogonal shapes.
    gram = res.shapes.T @ (model.M @ res.shapes)
    assert np.allclose(gram, np.eye(gram.shape[0]), atol=1e-9)
    # Rigid modes cost no strain energy.
    kr = res.shapes[:, :6].T @ (model.K @ res.shapes[:, :6])
    assert np.abs(kr).max() < 1e-6 * res.eigenvalues[6]
    # First bending pair, y then z, near the Euler–Bernoulli value (the tube is slender,
    # L/r = 40, so the Timoshenko correction is ≈ 2 %; the beam tests check it precisely).
    A = np.pi * (RO**2 - RI**2)
    inertia = np.pi / 4 * (RO**4 - RI**4)
    f_eb = 4.73004**2 / (2 * np.pi) * np.sqrt(E * inertia / (RHO * A * L**4))
    f = res.frequencies_hz
    assert res.kinds[6:8] == ("bending-y", "bending-z")
    assert f[6] == pytest.approx(f[7], rel=1e-8)
    assert 0.96 * f_eb < f[6] < f_eb
    # Torsion of a free-free shaft: f = n c / (2L), c = √(G/ρ) (exact for the linear bar
    # element only in the limit; 40 elements give 0.1 %).
    tors = [fi for fi, k in zip(f, res.kinds, strict=True) if k == "torsion"]
    assert tors and tors[0] == pytest.approx(np.sqrt(G / RHO) / (2 * L), rel=2e-3)


def test_sparse_and_dense_solvers_agree(monkeypatch):
    import flexrocket.fem.modal as modal

    model = beam_model(n=40)
    dense = free_free_modes(model, 8).frequencies_hz
    monkeypatch.setattr(modal, "DENSE_LIMIT", 10)
    sparse = free_free_modes(model, 8).frequencies_hz
    assert np.allclose(dense, sparse, rtol=1e-9, atol=1e-9)


def test_mechanism_is_reported_with_its_part():
    model = beam_model(n=20, release_torsion_in=7)
    with pytest.raises(ModelError, match=r"7 zero-energy modes where the DOF set admits 6"):
        free_free_modes(model, 4)


def test_disconnected_part_is_named():
    M, K, ids, x, dofs = beam_parts(10)
    n = len(ids)
    # Add a second, unconnected beam as group fin-3.
    M2, K2, ids2, x2, dofs2 = beam_parts(4)
    ids2 = ids2 + 100
    dofs2[:, 0] += 100
    model_kw = dict(
        M=sp.block_diag([M, M2]), K=sp.block_diag([K, K2]),
        node_ids=np.r_[ids, ids2], coords=np.r_[x, x2 + [0, 0.5, 0]],
        dofs=np.r_[dofs, dofs2], groups={"body": ids, "fin-3": ids2},
    )
    with pytest.raises(ModelError, match=r"not connected.*fin-3"):
        FEModel(**model_kw)
    assert n == 11


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda M, K: (M, K + sp.csr_matrix(([1e3], ([0], [7])), shape=K.shape)),
         r"K is not symmetric: K\[node 1 ux, node 2 uy\]"),
        (lambda M, K: (_zero_diag(M, 14), K), r"node 3: zero mass on DOF uz"),
        (lambda M, K: (M, K + sp.csr_matrix(([1e6], ([2], [2])), shape=K.shape)),
         r"rigid motion tz strains the model"),
    ],
)
def test_construction_errors_name_what_and_where(mutate, message):
    M, K, ids, x, dofs = beam_parts(6)
    M, K = mutate(M, K)
    with pytest.raises(ModelError, match=message):
        FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs)


def _zero_diag(M, i):
    M = M.tolil()
    M[i, :] = 0.0
    M[:, i] = 0.0
    return M.tocsr()


def test_duplicate_dof_and_size_errors():
    M, K, ids, x, dofs = beam_parts(3)
    bad = dofs.copy()
    bad[1] = bad[0]
    with pytest.raises(ModelError, match=r"duplicate DOF node 1 ux"):
        FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=bad)
    with pytest.raises(ModelError, match=r"coords has shape"):
        FEModel(M=M, K=K, node_ids=ids, coords=x[:-1], dofs=dofs)


def test_massless_condensation_matches_qz_eigenvalues():
    # Beam with lumped translational (and torsional) mass only: the bending rotations are
    # massless (rx must keep mass, or rigid spin about the axis would be massless). Static
    # condensation must keep the finite eigenvalues of the singular pencil (K, M), which
    # the QZ algorithm (scipy.linalg.eig) gives independently.
    M, K, ids, x, dofs = beam_parts(8)
    lumped = np.asarray(M.sum(axis=1)).ravel() * (dofs[:, 1] <= 3) + M.diagonal() * (
        dofs[:, 1] == 4
    )
    Ml = sp.diags(lumped).tocsr()
    Mc, Kc, kept, dropped = condense_massless(Ml, K, dofs)
    assert dropped.shape[0] == 9 * 2 and np.all(dropped[:, 1] > 4)
    model = FEModel(M=Mc, K=Kc, node_ids=ids, coords=x, dofs=kept,
                    metadata={"condensed_dofs": dropped})
    assert model.admissible_rigid_motions()[0].shape[1] == 6
    lam_c = sla.eigh(Kc.toarray(), Mc.toarray(), eigvals_only=True)
    w = sla.eig(K.toarray(), Ml.toarray(), right=False)
    w = np.sort(w[np.isfinite(w) & (np.abs(w) < 1e12)].real)
    assert np.allclose(np.sort(lam_c)[6:12], w[6:12], rtol=1e-7)


def test_condensation_by_connected_sets_equals_the_dense_schur_complement(monkeypatch):
    # Massless DOF in sets of one (springs), of three (a link) and one chain of five: the
    # condensed K equals K_aa − K_ab K_bb⁻¹ K_ba formed densely, and stays as sparse as the
    # sets' couplings make it.
    from flexrocket.fem import model as fem_model

    rng = np.random.default_rng(7)
    n = 60
    A = sp.random(n, n, density=0.04, random_state=rng) + sp.identity(n)
    K = (A @ A.T + n * sp.identity(n)).tocsr()
    mass = np.ones(n)
    massless = np.r_[3, 17, 29, 40, 41, 42, 50, 51, 52, 53, 54]
    mass[massless] = 0.0
    Kd = K.toarray()
    diag = np.diag(Kd)[massless]
    Kd[np.ix_(massless, massless)] = np.diag(diag)  # no coupling among them, but the sets':
    for i, j in ((40, 41), (41, 42), (50, 51), (51, 52), (52, 53), (53, 54)):
        Kd[i, j] = Kd[j, i] = -1.0
    b = massless
    K = sp.csr_matrix(Kd)
    dofs = np.column_stack([np.repeat(np.arange(1, 11), 6), np.tile(np.arange(1, 7), 10)])
    Mc, Kc, kept, dropped = condense_massless(sp.diags(mass).tocsr(), K, dofs)
    a = np.setdiff1d(np.arange(n), b)
    ref = Kd[np.ix_(a, a)] - Kd[np.ix_(a, b)] @ np.linalg.solve(Kd[np.ix_(b, b)],
                                                                 Kd[np.ix_(b, a)])
    assert np.allclose(Kc.toarray(), ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    assert dropped.shape[0] == b.size and kept.shape[0] == a.size
    monkeypatch.setattr(fem_model, "CONDENSE_LIMIT", 10)
    with pytest.raises(ModelError, match=r"form one connected set coupled to \d+ DOF"):
        condense_massless(sp.diags(mass).tocsr(), K, dofs)


def test_planar_dof_set_admits_three_rigid_motions():
    # Nodes in the z = 0 plane carrying only uz, rx, ry (a Nastran GRDSET 126-like deck):
    # admissible rigid motions are tz, rx, ry.
    M, K, ids, x, dofs = beam_parts(6)
    x = x.copy()
    keep = np.isin(dofs[:, 1], [3, 4, 5])
    model = FEModel(
        M=M[keep][:, keep], K=K[keep][:, keep], node_ids=ids, coords=x, dofs=dofs[keep]
    )
    basis, names = model.admissible_rigid_motions()
    assert basis.shape[1] == 3
    with pytest.warns(UserWarning, match=r"admits only 3 of the 6 rigid motions"):
        res = free_free_modes(model, 3)
    assert res.n_rigid == 3


def test_clamped_beam_is_a_cantilever():
    # Clamp node 1 of the beam: first bending frequency from βL = 1.87510 (Blevins Table 8-1),
    # with the same ≈ 2 % Timoshenko reduction of this tube.
    model = beam_model(n=40)
    clamp = model.dof_mask(nodes=[1])
    res = clamped_modes(model, clamp, 4)
    A = np.pi * (RO**2 - RI**2)
    inertia = np.pi / 4 * (RO**4 - RI**4)
    f_eb = 1.87510**2 / (2 * np.pi) * np.sqrt(E * inertia / (RHO * A * L**4))
    assert 0.98 * f_eb < res.frequencies_hz[0] < f_eb
    assert np.all(res.shapes[clamp] == 0)


def test_native_npz_round_trip(tmp_path):
    model = beam_model(n=10)
    path = tmp_path / "beam.npz"
    save_npz(model, path)
    back = load_npz(path)
    assert (back.M != model.M).nnz == 0 and (back.K != model.K).nnz == 0
    assert np.array_equal(back.dofs, model.dofs)
    assert np.array_equal(back.coords, model.coords)
    assert set(back.groups) == {"body"}
    assert not list(tmp_path.glob(".beam.npz*"))  # no temporary left behind
    (tmp_path / "bad.npz").write_bytes(b"not a zip file")
    with pytest.raises(ModelError, match="bad.npz"):
        load_npz(tmp_path / "bad.npz")


def test_the_zero_energy_thresholds_are_the_documented_constants():
    # fem.modal's comment: a clamped model's zero-energy test is ZERO_RTOL = 1e-8 × its
    # largest ω², a free model's round-off part FREE_ZERO_RTOL = 1e-12 × its largest ω².
    # With a computed ω² of 1e20 rad²/s² that part (1e8) dominates the beam's other two
    # (1e3 × its rigid fields' quotients, ~2e-7, and 100 ε max K_ii/M_ii, ~3e-5), so the
    # threshold is 1e-12 · 1e20 = 1e8 by hand.
    import flexrocket.fem.modal as modal

    assert (modal.ZERO_RTOL, modal.FREE_ZERO_RTOL) == (1e-8, 1e-12)
    model = beam_model(n=10)
    basis, _ = model.admissible_rigid_motions()
    threshold = modal.zero_energy_threshold(model, basis, np.array([0.0, 1e20]))
    assert threshold == pytest.approx(1e8, rel=1e-12)
