"""flexrocket's reduced flexible body side by side with Exudyn's `ObjectFFRFreducedOrder`.

Exudyn (J. Gerstmayr, https://github.com/jgerstmayr/EXUDYN) implements the floating frame of
reference formulation with modal reduction (A. Zwölfer, J. Gerstmayr, "The nodal-based floating
frame of reference formulation with modal reduction", Acta Mechanica 2021). It is independent of
flexrocket: its own Abaqus reader, its own modes, its own inertia invariants
(`exudyn.FEM.ObjectFFRFreducedOrderInterface`) and its own C++ mass matrix, quadratic velocity
vector and time integrators.

Model: the Abaqus rotor of ``exudyn-rotor`` (115 nodes x 3 DOF, C3D8, lumped mass; SOURCES.md).
Its K is scaled by 1e-2 (the stiffness of the ANSYS twin of the same rotor, as Exudyn's own
rotor test does): lower frequencies, more elastic deformation under the spin, and a milder
stiffness ratio for the explicit integrators. The basis is Exudyn's first six free-free modes
plus Exudyn's first two modes of the rotor clamped at its z = 0 face, mass-orthonormalized in
order. The clamped modes are not mean-axis shapes, so P = TᵀMΦ and H₀ = RθᵀMΦ are nonzero and
the rigid–elastic coupling is exercised. Both codes get exactly the same columns.

Notation. Exudyn's nodal vectors are stacked [x0, y0, z0, x1, ...], which is flexrocket's DOF order
for node ids 1..n with components ux, uy, uz. ``Ψ`` is the mode basis, ``x̄`` the stacked
reference positions, ``Φt = [I3; I3; ...]`` the rigid translation field, ``(·)~`` the nodal skew
matrices (`ComputeSkewMatrix`: the 3x3 skew matrix of each node's 3-vector, side by side for the
columns of a matrix), ``ζI = kron(ζ, I3)ᵀ`` (`VectorDiadicUnitMatrix3D`). flexrocket writes the
rigid rotation field as Rθ ω = ω × x = −x̃ ω, so Rθ = −x̄~. The map of Exudyn's invariants:

    flexrocket          Exudyn (ObjectFFRFreducedOrderInterface attribute)
    mass                totalMass = (ΦtᵀMΦt)[0, 0]
    c (first moment)    totalMass · chiU              (chiU = ΦtᵀM x̄ / m, the centre of mass)
    J0                  inertiaLocal = x̄~ᵀ M x̄~
    P = TᵀMΦ            mPhitTPsi = ΦtᵀMΨ
    H0 = RθᵀMΦ          −mXRefTildePsi = −x̄~ᵀ M Ψ
    Mq, Kq              massMatrixReduced, stiffnessMatrixReduced
    c_total(q)ˣ         totalMass · chiUtilde + mPhitTPsiTilde · ζI      (ζ = q)
    J(q)                inertiaLocal + mXRefTildePsiTilde ζI + ζIᵀ mXRefTildePsiTildeᵀ
                          + ζIᵀ mPsiTildePsiTilde ζI
    H(q)                −(mXRefTildePsi + ζIᵀ mPsiTildePsi)

These are the blocks of Exudyn's mass matrix (`UFmassFFRFreducedOrder`): with the rotation matrix
A and ω = G θ̇, M_tr = −A(m χ̃ + mPhitTPsiTilde ζI)G, M_tf = A mPhitTPsi,
M_rf = −Gᵀ(mXRefTildePsi + ζIᵀ mPsiTildePsi), M_rr = Gᵀ J(ζ) G. With a Lie-group rotation-vector
node (`NodeRigidBodyRotVecLG`) the velocity coordinates are (ṗ in I, ω in B, ζ̇), so at A = I the
C++ mass matrix is flexrocket's 𝕄(q) for w = (v_B, ω_B, q̇) entry by entry, and the C++ ODE2
right-hand side is −(Q(ω, q, q̇) + [0; 0; Kq q]) of flexrocket's equations of motion (the
translational rows in I components, which at A = I are B components; a_B = Aᵀ p̈).
"""

from __future__ import annotations

from types import SimpleNamespace

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pytest
import scipy.sparse as sp
from exudyn.FEM import (
    FEMinterface,
    ObjectFFRFreducedOrderInterface,
    VectorDiadicUnitMatrix3D,
)
from scipy.integrate import solve_ivp

from flexrocket.fem.model import FEModel
from flexrocket.flexbody.motion import initial_state, make_rhs
from flexrocket.flexbody.reduce import reduce_model
from flexrocket.vecmath import quat_to_matrix

RTOL = 1e-8  # relative agreement of the inertia invariants and matrices (of each one's norm)
N_FREE = 6  # free-free modes of the basis
N_CLAMPED = 2  # modes of the rotor clamped at z = 0 (rigid content: P, H0 nonzero)
K_SCALE = 1e-2  # Abaqus K → stiffness of the ANSYS twin (SOURCES.md, exudyn-rotor)
OMEGA0 = np.array([10.0, 20.0, 5.0])  # initial angular velocity [rad/s], B = I at t = 0
T_END = 0.1  # s
H_STEP = 4e-5  # fixed step of Exudyn's RK67 (error ~ h^6: 1e-4 → 4e-5, 5e-5 → 6e-7, 2e-5 → 3e-9)
HISTORY_RTOL = 1e-5  # time histories, relative to each quantity's largest value over the run


def _rel(a, b) -> float:
    """‖a − b‖ / ‖b‖ (Frobenius)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def _skew(v) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _mass_orthonormalize(vectors: np.ndarray, M) -> np.ndarray:
    """Modified Gram–Schmidt in the M inner product, in column order (as `reduce_model` does,
    against the earlier shapes only), so that flexrocket keeps the columns unchanged."""
    kept: list[np.ndarray] = []
    for v in vectors.T:
        u = v.copy()
        for p in kept:
            u = u - p * (p @ (M @ u))
        kept.append(u / np.sqrt(u @ (M @ u)))
    return np.column_stack(kept)


def _quiet_settings() -> exu.SimulationSettings:
    """Simulation settings that write no files."""
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.active = True
    ss.timeIntegration.verboseMode = 0
    ss.staticSolver.verboseMode = 0
    return ss


@pytest.fixture(scope="module", autouse=True)
def _in_tmp_dir(tmp_path_factory):
    """Exudyn writes output files relative to the working directory by default; whatever it
    still writes goes to a temporary folder, never into the repository."""
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(tmp_path_factory.mktemp("exudyn"))
        yield


@pytest.fixture(scope="module")
def rotor(fixtures):
    """Exudyn's FE interface, modes and reduced-order interface, and flexrocket's body built
    from the very same coordinates, M, K and basis."""
    folder = fixtures / "exudyn-rotor"
    fem = FEMinterface()
    nodes = fem.ImportFromAbaqusInputFile(
        str(folder / "rotorDiscTest.inp"), typeName="Instance", name="rotor-1"
    )
    fem.ReadMassMatrixFromAbaqus(str(folder / "rotorDiscTestMASS1.mtx"))
    fem.ReadStiffnessMatrixFromAbaqus(str(folder / "rotorDiscTestSTIF1.mtx"))
    fem.ScaleStiffnessMatrix(K_SCALE)
    M, K = fem.GetMassMatrix(sparse=True), fem.GetStiffnessMatrix(sparse=True)

    # Exudyn's free-free modes (dense eigh: deterministic; the sparse ARPACK path is not).
    fem.ComputeEigenmodes(N_FREE, excludeRigidBodyModes=6, useSparseSolver=False)
    psi_free = np.array(fem.modeBasis["matrix"])
    freq_free_hz = np.sqrt(np.asarray(fem.eigenValues)[6:6 + N_FREE]) / (2 * np.pi)
    # Exudyn's modes of the rotor clamped at the z = 0 face (not mean-axis shapes).
    clamped = fem.GetNodesInPlane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    fem.ComputeEigenModesWithBoundaryNodes(clamped, N_CLAMPED, useSparseSolver=False)
    psi_clamped = np.array(fem.modeBasis["matrix"])
    phi = _mass_orthonormalize(np.hstack([psi_free, psi_clamped]), M)
    fem.modeBasis = {"matrix": phi, "type": "NormalModes"}
    cms = ObjectFFRFreducedOrderInterface(fem, rigidBodyNodeType="NodeType.RotationRotationVector")

    n = nodes.shape[0]
    ids = np.arange(1, n + 1)
    model = FEModel(
        M=sp.csr_matrix(M), K=sp.csr_matrix(K), node_ids=ids, coords=np.asarray(nodes),
        dofs=np.column_stack([np.repeat(ids, 3), np.tile([1, 2, 3], n)]),
    )
    body = reduce_model(model, vectors=phi, damping=0.0)
    return SimpleNamespace(fem=fem, cms=cms, model=model, body=body, M=M, K=K, nodes=nodes,
                           phi=phi, psi_free=psi_free, freq_free_hz=freq_free_hz)


def _exudyn_system(cms, *, q0=None, qdot0=None, v0=(0.0, 0.0, 0.0)):
    """An mbs with one ObjectFFRFreducedOrder (C++ FFRF terms, no user functions), a Lie-group
    rotation-vector node at A = I (ω given in I = B), no gravity, no damping."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    items = cms.AddObjectFFRFreducedOrder(mbs, initialVelocity=list(v0),
                                          initialAngularVelocity=list(OMEGA0))
    if q0 is not None:
        mbs.SetNodeParameter(items["nGenericODE2"], "initialCoordinates", list(q0))
    if qdot0 is not None:
        mbs.SetNodeParameter(items["nGenericODE2"], "initialCoordinates_t", list(qdot0))
    return sc, mbs, items


# --------------------------------------------------------------------------- basis
def test_same_basis_and_modes(rotor):
    """Exudyn's modes are mass-normalized; flexrocket keeps the given columns as they are, and
    its own free-free frequencies equal Exudyn's."""
    r = rotor
    gram = r.psi_free.T @ (r.M @ r.psi_free)
    assert np.abs(gram - np.eye(N_FREE)).max() < 1e-12
    assert r.body.inertia_method == "exact"
    assert r.body.n_q == N_FREE + N_CLAMPED and not r.body.notes  # nothing dropped
    n = r.nodes.shape[0]
    phi_fr = r.body.node_shapes[:, :3, :].reshape(3 * n, r.body.n_q)  # node-major, ux uy uz
    assert _rel(phi_fr, r.phi) < 1e-13
    assert _rel(r.body.frequencies_full_hz[:N_FREE], r.freq_free_hz) < RTOL
    # the clamped shapes are not mean-axis shapes: the coupling terms below are not empty
    assert np.linalg.norm(r.body.P[:, N_FREE:]) > 1e-2 * np.sqrt(r.body.mass)


# --------------------------------------------------------------------------- invariants
def test_inertia_invariants(rotor):
    r, b, cms = rotor, rotor.body, rotor.cms
    m = cms.totalMass
    checks = {
        "mass": (b.mass, m),
        "c": (b.c, m * np.asarray(cms.chiU)),
        "J0": (b.J0, cms.inertiaLocal),
        "P": (b.P, cms.mPhitTPsi),
        "H0": (b.H0, -cms.mXRefTildePsi),
        "Mq": (b.Mq, cms.massMatrixReduced),
        "Kq": (b.Kq, cms.stiffnessMatrixReduced),
    }
    diffs = {k: _rel(a, e) for k, (a, e) in checks.items()}
    assert all(d < RTOL for d in diffs.values()), diffs
    # Mean axes: the free-free columns of P and H0 vanish in both codes (to round-off of the
    # scale m·max|Φ| and m·max|x|·max|Φ|).
    scale_p = m * np.abs(r.phi).max()
    scale_h = scale_p * np.abs(r.nodes).max()
    for fr, ex, scale in ((b.P, cms.mPhitTPsi, scale_p), (b.H0, cms.mXRefTildePsi, scale_h)):
        assert np.abs(fr[:, :N_FREE]).max() < 1e-12 * scale
        assert np.abs(np.asarray(ex)[:, :N_FREE]).max() < 1e-12 * scale
        assert np.abs(fr[:, N_FREE:]).max() > 1e-3 * scale  # ...the clamped ones do not


# --------------------------------------------------------------------------- 𝕄(q) and Q
def _deformed_q(body) -> np.ndarray:
    # Large enough that the q-dependent inertia is a visible part of 𝕄 (checked below).
    return 0.3 * np.random.default_rng(7).standard_normal(body.n_q)


def test_generalized_mass_matrix_from_exudyn_invariants(rotor):
    """The eq.-1 blocks from Exudyn's invariants (module docstring), block by block; the
    q-dependent parts J(q) − J0 and H(q) − H0 are compared on their own scale."""
    b, cms = rotor.body, rotor.cms
    q = _deformed_q(b)
    zi = VectorDiadicUnitMatrix3D(q)
    c_tilde = cms.totalMass * cms.chiUtilde + cms.mPhitTPsiTilde @ zi
    j_q = (cms.inertiaLocal + cms.mXRefTildePsiTilde @ zi + zi.T @ cms.mXRefTildePsiTilde.T
           + zi.T @ cms.mPsiTildePsiTilde @ zi)
    h_q = -(cms.mXRefTildePsi + zi.T @ cms.mPsiTildePsi)
    ct = cms.totalMass * np.asarray(cms.chiU) + cms.mPhitTPsi @ q
    assert _rel(c_tilde, _skew(ct)) < 1e-14  # Exudyn's tilde sum is the skew of c + P q
    diffs = {
        "c_total": _rel(b.c_total(q), ct),
        "J(q)": _rel(b.inertia_tensor(q), j_q),
        "J(q)-J0": _rel(b.inertia_tensor(q) - b.J0, j_q - cms.inertiaLocal),
        "H(q)": _rel(b.H(q), h_q),
        "H(q)-H0": _rel(b.H(q) - b.H0, h_q + cms.mXRefTildePsi),
    }
    n = b.n_q
    m_ex = np.zeros((6 + n, 6 + n))
    m_ex[:3, :3] = cms.totalMass * np.eye(3)
    m_ex[:3, 3:6] = -c_tilde  # M_tr at A = G = I
    m_ex[3:6, :3] = -c_tilde.T
    m_ex[:3, 6:] = cms.mPhitTPsi  # M_tf
    m_ex[6:, :3] = np.asarray(cms.mPhitTPsi).T
    m_ex[3:6, 3:6] = j_q  # M_rr
    m_ex[3:6, 6:] = h_q  # M_rf
    m_ex[6:, 3:6] = h_q.T
    m_ex[6:, 6:] = cms.massMatrixReduced  # M_ff
    diffs["M(q)"] = _rel(b.generalized_mass(q), m_ex)
    assert all(d < RTOL for d in diffs.values()), diffs
    # the deformation is not negligible: the q-terms are ≥ 1e-3 of J0 and H0
    assert np.linalg.norm(j_q - cms.inertiaLocal) > 1e-3 * np.linalg.norm(cms.inertiaLocal)
    assert np.linalg.norm(h_q + cms.mXRefTildePsi) > 1e-3 * np.linalg.norm(cms.mXRefTildePsi)


def test_mass_matrix_and_rhs_of_exudyn_object(rotor, validation):
    """Exudyn's assembled C++ mass matrix and ODE2 right-hand side at a deformed, moving state
    (A = I, v ≠ 0, ω = OMEGA0, q, q̇) equal 𝕄(q) and −(Q(ω, q, q̇) + [0; 0; Kq q])."""
    b = rotor.body
    q = _deformed_q(b)
    qdot = 0.5 * np.random.default_rng(8).standard_normal(b.n_q)
    v0 = np.array([3.0, -2.0, 1.0])
    _sc, mbs, _items = _exudyn_system(rotor.cms, q0=q, qdot0=qdot, v0=v0)
    mbs.Assemble()
    assert np.array_equal(mbs.systemData.GetODE2Coordinates()[6:], q)
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(mbs, _quiet_settings())
    solver.ComputeMassMatrix(mbs)
    m_cpp = np.array(solver.GetSystemMassMatrix())
    solver.ComputeODE2RHS(mbs)
    rhs_cpp = np.array(solver.GetSystemResidual())[: 6 + b.n_q]
    solver.FinalizeSolver(mbs, _quiet_settings())
    rhs_fr = -b.quadratic_velocity(OMEGA0, q, qdot)
    rhs_fr[6:] -= b.elastic_force(q, qdot)
    diffs = {"M(q)": _rel(b.generalized_mass(q), m_cpp), "rhs": _rel(rhs_fr, rhs_cpp),
             "rhs_t": _rel(rhs_fr[:3], rhs_cpp[:3]), "rhs_r": _rel(rhs_fr[3:6], rhs_cpp[3:6]),
             "rhs_q": _rel(rhs_fr[6:], rhs_cpp[6:])}
    assert all(d < RTOL for d in diffs.values()), diffs
    validation("floating-frame mass matrix M(q)", "Exudyn ObjectFFRFreducedOrder",
               diffs["M(q)"], f"{RTOL:g}")
    validation("floating-frame right-hand side", "Exudyn ObjectFFRFreducedOrder",
               diffs["rhs"], f"{RTOL:g}")


# --------------------------------------------------------------------------- time history
def test_tumbling_time_history(rotor):
    """Free tumbling (no gravity, no damping) from ω = OMEGA0 and small modal velocities:
    Exudyn's RK67 (fixed step) against flexrocket's `make_rhs` with DOP853 (rtol 1e-10), for
    ω_B, the frame origin R, the rotation matrix, q and the inertial position of the node
    farthest from the frame origin. (The two codes' run times: benchmarks/bench_exudyn.py.)"""
    b, cms, nodes, phi = rotor.body, rotor.cms, rotor.nodes, rotor.phi
    n_q = b.n_q
    qdot0 = 1e-3 * np.random.default_rng(3).standard_normal(n_q)
    _sc, mbs, items = _exudyn_system(cms, qdot0=qdot0)
    k = int(np.argmax(np.linalg.norm(nodes, axis=1)))  # the node farthest from the origin
    ov = exu.OutputVariableType
    sensors = {
        name: mbs.AddSensor(eii.SensorNode(nodeNumber=items[node], outputVariableType=var,
                                           storeInternal=True, writeToFile=False))
        for name, node, var in (("omega", "nRigidBody", ov.AngularVelocityLocal),
                                ("R", "nRigidBody", ov.Position),
                                ("A", "nRigidBody", ov.RotationMatrix),
                                ("q", "nGenericODE2", ov.Coordinates))
    }
    sensors["node"] = mbs.AddSensor(eii.SensorSuperElement(
        bodyNumber=items["oFFRFreducedOrder"], meshNodeNumber=k, outputVariableType=ov.Position,
        storeInternal=True, writeToFile=False))
    mbs.Assemble()
    ss = _quiet_settings()
    ti = ss.timeIntegration
    ti.endTime = T_END
    ti.numberOfSteps = int(round(T_END / H_STEP))
    ti.adaptiveStep = False
    ss.solution.sensors.writePeriod = 1e-3
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK67)
    ex = {name: np.array(mbs.GetSensorStoredData(s)) for name, s in sensors.items()}
    t = ex["omega"][:, 0]
    assert t.size == 101 and abs(t[-1] - T_END) < 1e-12

    y0 = initial_state(b, omega=OMEGA0, qdot=qdot0)
    sol = solve_ivp(make_rhs(b), (0.0, T_END), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                    t_eval=t)
    assert sol.success
    y = sol.y.T
    rot = np.array([quat_to_matrix(qt) for qt in y[:, 3:7]])
    q = y[:, 13:13 + n_q]
    x_node = y[:, 0:3] + np.einsum("tij,tj->ti", rot, nodes[k] + q @ phi[3 * k:3 * k + 3].T)
    fr = {"omega": y[:, 10:13], "R": y[:, 0:3], "A": rot.reshape(-1, 9), "q": q, "node": x_node}
    diffs = {name: float(np.abs(fr[name] - ex[name][:, 1:]).max() / np.abs(ex[name][:, 1:]).max())
             for name in fr}
    assert all(d < HISTORY_RTOL for d in diffs.values()), diffs
    # the run is not trivial: the body tumbles, the origin moves, the node deforms visibly
    omega = ex["omega"][:, 1:]
    assert np.ptp(omega, axis=0).max() > 1.0
    assert np.abs(ex["R"][:, 1:]).max() > 0.1
    u_node = q @ phi[3 * k:3 * k + 3].T
    assert np.abs(u_node).max() > 1e-5
