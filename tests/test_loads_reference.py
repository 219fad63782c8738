"""Structural loads by force summation against another FE code's static inertia-relief analysis,
run side by side (issue #29): PyNite (PyNiteFEA, MIT licence), a 3-D frame solver nobody here
wrote.

The vehicle: a free-free aluminium tube (the FE tests' beam, 3 m) with a payload mass near the
nose and a motor mass near the tail, in free flight under a nose normal force, nose drag, a fin
normal force in both planes, a fin roll torque, the thrust and gravity, turning at ω. Its rigid
accelerations come from the closed-form mass properties (tube: m, m (R_o² + R_i²)/2,
m (3 (R_o² + R_i²) + L²)/12, any statics text) and Newton–Euler. PyNite solves the quasi-static
problem engineers run in Nastran as inertia relief: the external loads and the d'Alembert loads
−μ (a(x) − g) on every member (linear along it), −m (a − g) at the point masses and the
sections' rotary inertia −(J α + ω × J ω) at the nodes, on a statically determinate support
whose reactions must vanish; its member forces at the cuts are the internal loads. flexrocket
sums the FE model's consistent mass matrix times the nodal accelerations (`loads.summation`).
"""

from __future__ import annotations

import numpy as np
import pytest

from flexrocket.fem.beam import hollow_circular_section
from flexrocket.loads.cuts import station_weights
from flexrocket.loads.summation import CutLoads, internal_loads, loads_table
from test_femodel import NU, RHO, RI, RO, E, G, L, beam_model

pynite = pytest.importorskip("Pynite", reason="PyNiteFEA (the test extra) runs the reference")

N_EL = 60
PAYLOAD = (0.4, 6.0)  # station [m], mass [kg]
MOTOR = (2.65, 9.0)
OMEGA = np.array([0.8, 0.4, -0.3])  # rad/s, B
G_B = np.array([-9.81 * 0.9, 0.0, -9.81 * np.sqrt(1 - 0.81)])  # gravity in B, m/s²
# (B axes: x forward along the axis, stations s aft of the nose tip, x = −s)
LOADS = [  # station [m], force (3,) [N, B], moment (3,) [N·m, B]
    (0.0, [-120.0, 200.0, 300.0], [0.0, 0.0, 0.0]),  # nose: drag and normal force
    (2.8, [0.0, -90.0, -150.0], [12.0, 0.0, 0.0]),  # fins: normal force, roll torque
    (L, [2500.0, 0.0, 0.0], [0.0, 0.0, 0.0]),  # thrust at the aft end
]


def _node_index(model, station):
    k = int(np.argmin(np.abs(-model.coords[:, 0] - station)))
    assert abs(-model.coords[k, 0] - station) < 1e-9, "masses and loads sit on nodes"
    return k


def _model_with_masses():
    """The beam with the payload and motor masses lumped at their nodes' translations."""
    from dataclasses import replace

    import scipy.sparse as sp

    model = beam_model(n=N_EL)
    M = sp.lil_matrix(model.M)
    for station, mass in (PAYLOAD, MOTOR):
        node = _node_index(model, station)
        for comp in (1, 2, 3):
            d = np.flatnonzero((model.dof_node_index == node) & (model.dofs[:, 1] == comp))[0]
            M[d, d] += mass
    return replace(model, M=M.tocsr())


def _rigid_motion():
    """a_O (at the nose tip) and α [B] from Newton–Euler on the closed-form mass properties."""
    area = np.pi * (RO**2 - RI**2)
    m_t = RHO * area * L
    masses = [(L / 2, m_t), PAYLOAD, MOTOR]
    m = sum(mm for _s, mm in masses)
    s_cg = sum(s * mm for s, mm in masses) / m
    ixx = m_t * (RO**2 + RI**2) / 2
    iyy = m_t * (3 * (RO**2 + RI**2) + L**2) / 12 + sum(mm * (s - s_cg) ** 2
                                                        for s, mm in masses)
    J = np.diag([ixx, iyy, iyy])
    cg = np.array([-s_cg, 0.0, 0.0])
    F = sum(np.asarray(f, float) for _s, f, _m in LOADS)
    M_cg = sum(np.cross([-s, 0.0, 0.0] - cg, f) + np.asarray(mo, float) for s, f, mo in LOADS)
    a_cg = F / m + G_B
    alpha = np.linalg.solve(J, M_cg - np.cross(OMEGA, J @ OMEGA))
    a_o = a_cg - np.cross(alpha, cg) - np.cross(OMEGA, np.cross(OMEGA, cg))
    return a_o, alpha


def _to_pynite(v):
    """B components → PyNite's global axes (X aft along the stations, Y = y, Z = −z: a
    proper rotation, so moments map the same way)."""
    v = np.asarray(v, dtype=float)
    return np.array([-v[0], v[1], -v[2]])


def _pynite_loads(stations, a_o, alpha):
    """The internal loads at the cut ``stations`` (element midpoints) from PyNite, in
    flexrocket's convention (what the part behind exerts on the part ahead, B axes)."""
    from Pynite import FEModel3D

    sec = hollow_circular_section(RO, RI, NU)
    fe = FEModel3D()
    fe.add_material("alu", E, G, NU, RHO)
    fe.add_section("tube", sec.area, sec.iy, sec.iz, sec.j)
    s = np.linspace(0.0, L, N_EL + 1)
    for i, si in enumerate(s):
        fe.add_node(f"N{i}", float(si), 0.0, 0.0)
    for i in range(N_EL):
        fe.add_member(f"E{i}", f"N{i}", f"N{i + 1}", "alu", "tube")
    mu = RHO * sec.area

    def accel(station):  # a(x) − g on the axis at x = −s, B
        r = np.array([-station, 0.0, 0.0])
        return a_o + np.cross(alpha, r) + np.cross(OMEGA, np.cross(OMEGA, r)) - G_B

    for i in range(N_EL):  # the tube's d'Alembert line load, linear along each member
        w1, w2 = _to_pynite(-mu * accel(s[i])), _to_pynite(-mu * accel(s[i + 1]))
        for a, name in enumerate(("FX", "FY", "FZ")):
            fe.add_member_dist_load(f"E{i}", name, float(w1[a]), float(w2[a]))
    j_sec = RHO * np.diag([sec.j, sec.iy, sec.iz])  # the sections' rotary inertia per length
    m_rot = -(j_sec @ alpha + np.cross(OMEGA, j_sec @ OMEGA))
    h = L / N_EL
    for i, si in enumerate(s):
        loads = [(np.zeros(3), m_rot * (h if 0 < i < N_EL else h / 2))]
        for station, mass in (PAYLOAD, MOTOR):
            if abs(station - si) < 1e-9:
                loads.append((-mass * accel(si), np.zeros(3)))
        for station, f, mo in LOADS:
            if abs(station - si) < 1e-9:
                loads.append((np.asarray(f, float), np.asarray(mo, float)))
        for f, mo in loads:
            for a, name in enumerate(("FX", "FY", "FZ")):
                if _to_pynite(f)[a] != 0.0:
                    fe.add_node_load(f"N{i}", name, float(_to_pynite(f)[a]))
            for a, name in enumerate(("MX", "MY", "MZ")):
                if _to_pynite(mo)[a] != 0.0:
                    fe.add_node_load(f"N{i}", name, float(_to_pynite(mo)[a]))
    # statically determinate: the loads balance, so the reactions must vanish
    fe.def_support("N0", True, True, True, True, False, False)
    fe.def_support(f"N{N_EL}", False, True, True, False, False, False)
    fe.analyze_linear(check_statics=False)
    reactions = np.array([[getattr(fe.nodes[n], f"Rxn{c}")["Combo 1"] for c in
                           ("FX", "FY", "FZ", "MX", "MY", "MZ")] for n in ("N0", f"N{N_EL}")])
    out = []
    for st in stations:
        e = int(st // h)
        mem, x = fe.members[f"E{e}"], float(st - e * h)
        # PyNite's member forces at x: axial, shears and torque those on the part beyond x
        # (the j side, aft: the part behind) from the part before it, My of the opposite
        # sign (its beam convention); flexrocket's are on the part ahead, in B
        ax, fy, fz = mem.axial(x), mem.shear("Fy", x), mem.shear("Fz", x)
        tq, my, mz = mem.torque(x), mem.moment("My", x), mem.moment("Mz", x)
        out.append([-ax, -fy, fz, tq, my, mz])
    return np.array(out), reactions


def test_force_summation_matches_a_static_inertia_relief_analysis_in_pynite(validation):
    a_o, alpha = _rigid_motion()
    stations = (np.arange(N_EL) + 0.5)[3::8] * (L / N_EL)  # element midpoints along the body
    ref, reactions = _pynite_loads(stations, a_o, alpha)
    scale = np.abs(ref).max(axis=0)
    # the reactions of the balanced problem vanish (to the closed-form inertia's consistency)
    assert np.abs(reactions[:, :3]).max() < 1e-6 * scale[:3].max()

    model = _model_with_masses()
    cuts = CutLoads.build(model.M, model.coords, model.dof_node_index, model.dofs[:, 1],
                          np.zeros((model.n_dof, 0)), stations)
    pos = np.array([[-s, 0.0, 0.0] for s, _f, _m in LOADS])
    F = np.array([[f for _s, f, _m in LOADS]], dtype=float)
    Mo = np.array([[m for _s, _f, m in LOADS]], dtype=float)
    motion = dict(burnt=[0.0], a_origin=[a_o], alpha=[alpha], omega=[OMEGA],
                  q_dd=np.zeros((1, 0)), q_d=np.zeros((1, 0)), g_b=[G_B])
    ours = loads_table(internal_loads(cuts, motion, [
        (pos, F, Mo, station_weights(pos, stations, -model.coords[:, 0]))]))[0]
    # every load is exercised: axial, both shears and bendings, torque
    assert np.all(scale > np.array([500.0, 30.0, 30.0, 5.0, 20.0, 20.0]))
    # measured: axial 3e-8, shears 1.5e-5, torque 1e-13, bending 1.2e-4 (60 elements: the
    # consistent mass's O(h²) against the exact line load)
    err = np.abs(ours - ref).max(axis=0) / scale
    np.testing.assert_array_less(err, 5e-4)
    validation("loads: force summation vs PyNite inertia relief (tube with two masses)",
               "PyNite 3-D frame static analysis", float(err.max()),
               "5e-4 of each load's largest value")
