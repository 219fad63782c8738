"""Geometric stiffness of the flat shell: a tensioned, simply supported plate.

Reference: a simply supported rectangular Kirchhoff plate under uniform in-plane tension N_x
vibrates at ρt ω_mn² = D[(mπ/a)² + (nπ/b)²]² + N_x (mπ/a)² (Leissa 1969, NASA SP-160, §7.1;
Timoshenko & Woinowsky-Krieger, *Theory of Plates and Shells*, §79). The spinning fins' and
the thrusting body's stress stiffening rest on this element matrix.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from flexrocket.fem.assembly import assemble, rotate_element_matrices
from flexrocket.fem.modal import clamped_modes, solve_eigen
from flexrocket.fem.model import FEModel
from flexrocket.fem.shell import local_frame, shell_matrices
from flexrocket.fem.stress_stiffness import ElementData, ShellElements, geometric_stiffness

A, B, T = 1.0, 0.6, 0.005
E, NU, RHO = 70e9, 0.3, 2700.0


def plate(nx=20, ny=12):
    xs, ys = np.linspace(0, A, nx + 1), np.linspace(0, B, ny + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    coords = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    ids = np.arange(X.size).reshape(nx + 1, ny + 1)
    quads = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], -1).reshape(-1, 4)
    rot, xy = local_frame(coords[quads])
    sm = shell_matrices(xy, E, NU, RHO)
    edof = (6 * quads[:, :, None] + np.arange(6)).reshape(-1, 24)
    n = 6 * coords.shape[0]
    K = assemble(n, edof, rotate_element_matrices(sm.stiffness(T), rot))
    M = assemble(n, edof, rotate_element_matrices(sm.mass(T), rot))
    node_ids = np.arange(1, coords.shape[0] + 1)
    dofs = np.column_stack([np.repeat(node_ids, 6), np.tile(np.arange(1, 7), node_ids.size)])
    elements = ElementData(coords=coords, T=sp.identity(n, format="csr"), beams=(),
                           shells=(ShellElements(quads, xy, rot, E, NU, T),))
    return FEModel(M=M, K=K, node_ids=node_ids, coords=coords, dofs=dofs, elements=elements)


@pytest.mark.parametrize("strain", [2e-4, 6e-4])
def test_tension_raises_the_plate_frequency_as_the_closed_form(strain):
    model = plate()
    x, y = model.coords[model.dof_node_index, 0], model.coords[model.dof_node_index, 1]
    comp = model.dofs[:, 1]
    # Uniaxial stress σ_x = E ε: u = ε x, v = −ν ε y, so N_x = E ε t and N_y = 0.
    u = np.where(comp == 1, strain * x, 0.0) + np.where(comp == 2, -NU * strain * y, 0.0)
    kg = geometric_stiffness(model, u)
    # Simple supports (w = 0 on the edges); in-plane DOF held (they do not couple to bending).
    edge = np.isclose(x, 0) | np.isclose(x, A) | np.isclose(y, 0) | np.isclose(y, B)
    held = ((comp == 3) & edge) | np.isin(comp, (1, 2, 6))
    plain = clamped_modes(model, held, 1, identify=False).eigenvalues[0]
    free = np.nonzero(~held)[0]
    # (K + K_G is not a free body's stiffness — the prestress is held by the supports — so it
    # is solved directly rather than as an FEModel.)
    kt = (model.K + kg)[free][:, free]
    tensioned = solve_eigen(kt, model.M[free][:, free], 1)[0][0]
    D = E * T**3 / (12 * (1 - NU**2))
    k = (np.pi / A) ** 2 + (np.pi / B) ** 2
    w2_plain = D * k**2 / (RHO * T)
    w2_added = E * strain * T * (np.pi / A) ** 2 / (RHO * T)
    assert plain == pytest.approx(w2_plain, rel=2e-2)  # the 20 × 12 mesh: +1.3 %
    assert tensioned - plain == pytest.approx(w2_added, rel=1e-2)
    assert tensioned == pytest.approx(w2_plain + w2_added, rel=2e-2)
