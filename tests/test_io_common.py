"""Shared reader steps: label alignment, nodal frames, unit systems, constrained DOF.

The reference is the model itself: a known SI beam model written out in another form
(triangle only, rotated nodal frames, mm–t–s units, penalty-constrained DOF) must read back to
the same matrices.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.spatial.transform import Rotation

from flexrocket.errors import ModelError
from flexrocket.fem.io.common import MatrixTriplets, build_model, unit_system
from test_femodel import beam_parts


def _triplets(A, dofs, upper=True, order=None):
    c = (sp.triu(A) if upper else A).tocoo()
    idx = np.arange(c.nnz) if order is None else order(c.nnz)
    return MatrixTriplets(dofs[c.row[idx]], dofs[c.col[idx]], c.data[idx], symmetric=upper)


@pytest.fixture(scope="module")
def beam():
    return beam_parts(8)


def test_alignment_by_label_not_position(beam):
    M, K, ids, x, dofs = beam
    shuffle = np.random.default_rng(3).permutation
    m = build_model(M=_triplets(M, dofs, order=shuffle), K=_triplets(K, dofs, False, shuffle),
                    node_ids=ids[::-1], coords=x[::-1])
    rows = np.lexsort((m.dofs[:, 1], m.dofs[:, 0]))
    assert np.array_equal(m.dofs[rows], dofs)
    assert abs(m.M - M).max() == 0 and abs(m.K - K).max() == 0


def test_nodal_frames_rotate_to_basic(beam):
    M, K, ids, x, dofs = beam
    R = Rotation.random(len(ids), random_state=2).as_matrix()
    T = sp.block_diag([sp.block_diag([r, r]) for r in R]).tocsr()  # u_basic = T u_local
    m = build_model(M=_triplets(T.T @ M @ T, dofs), K=_triplets(T.T @ K @ T, dofs),
                    node_ids=ids, coords=x, frames={int(i): R[k] for k, i in enumerate(ids)})
    assert abs(m.M - M).max() <= 1e-12 * abs(M).max()
    assert abs(m.K - K).max() <= 1e-12 * abs(K).max()


def test_mm_tonne_second_is_converted(beam):
    M, K, ids, x, dofs = beam
    s = sp.diags(np.where(dofs[:, 1] <= 3, 1e-3, 1.0))  # metres per mm on translations
    to_mm = lambda A: (s @ A @ s) / 1e-3  # noqa: E731  energy N·mm = 1e-3 J
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = build_model(M=_triplets(to_mm(M), dofs), K=_triplets(to_mm(K), dofs),
                        node_ids=ids, coords=1e3 * x, units="mm-t-s")
    assert abs(m.M - M).max() <= 1e-14 * abs(M).max()
    assert abs(m.K - K).max() <= 1e-14 * abs(K).max()
    assert np.allclose(m.coords, x)
    # Read as SI by mistake, the rigid-body mass gives an absurd density: a warning says so.
    with pytest.warns(UserWarning, match=r"units='mm-t-s'"):
        build_model(M=_triplets(to_mm(M), dofs), K=_triplets(to_mm(K), dofs),
                    node_ids=ids, coords=1e3 * x)
    with pytest.raises(ModelError, match="unknown unit system"):
        unit_system("furlong-firkin")


def test_penalty_constrained_dof_are_dropped(beam):
    M, K, ids, x, dofs = beam
    K = K.tolil()
    for i in range(6):  # node 1 clamped by 1e36 diagonals, as Abaqus writes it
        K[i, i] = 1e36
    m = build_model(M=_triplets(M, dofs), K=_triplets(K.tocsr(), dofs), node_ids=ids, coords=x)
    assert m.n_dof == dofs.shape[0] - 6
    assert m.metadata["constrained_dofs"].shape == (6, 2)
    assert m.admissible_rigid_motions()[0].shape[1] == 0


def test_dof_without_coordinates_is_an_error(beam):
    M, K, ids, x, dofs = beam
    with pytest.raises(ModelError, match=r"node\(s\) \[9\] that have no coordinates"):
        build_model(M=_triplets(M, dofs), K=_triplets(K, dofs), node_ids=ids[:-1],
                    coords=x[:-1], source="deck.bdf")


def test_one_triangle_in_file_order_after_relabelling(beam):
    # A file stores the upper triangle in ITS numbering; after mapping to node labels the
    # entries fall on both sides of the label-order diagonal. They must still be mirrored.
    M, K, ids, x, dofs = beam
    relabel = dofs.copy()
    relabel[:, 0] = ids.max() + 1 - dofs[:, 0]  # reversed node numbering
    c = sp.triu(K).tocoo()
    t = MatrixTriplets(relabel[c.row], relabel[c.col], c.data, symmetric=True)
    cm = sp.triu(M).tocoo()
    tm = MatrixTriplets(relabel[cm.row], relabel[cm.col], cm.data, symmetric=True)
    m = build_model(M=tm, K=t, node_ids=ids.max() + 1 - ids, coords=x)
    order = np.lexsort((relabel[:, 1], relabel[:, 0]))
    back = np.empty_like(order)
    back[order] = np.arange(order.size)
    assert abs(m.K[back][:, back] - K).max() <= 1e-15 * abs(K).max()
    # Half of a both-triangles file lost: an error, not a silently different matrix.
    full = K.tocoo()
    keep = ~((full.row > full.col) & (full.row % 2 == 0))
    bad = MatrixTriplets(dofs[full.row[keep]], dofs[full.col[keep]], full.data[keep])
    with pytest.raises(ModelError, match="appear in both triangles"):
        build_model(M=tm, K=bad, node_ids=ids, coords=x)


def test_only_untouched_mirrored_matrices_skip_the_symmetry_check(tmp_path):
    # `mirrored` marks its result symmetric by construction; build_model uses the mark once,
    # for the model it constructs. A marked matrix changed in place afterwards, or handed to
    # FEModel directly, or a model rebuilt from its own matrices, is checked as any other.
    import dataclasses

    from flexrocket.fem import model as fem_model
    from flexrocket.fem.io import matrix_market as mmio
    from flexrocket.fem.io.common import mirrored
    from flexrocket.fem.model import FEModel

    M, K, ids, x, dofs = beam_parts(4)
    files = mmio.write(FEModel(M=M, K=K, node_ids=ids, coords=x, dofs=dofs), tmp_path / "b")
    read = mmio.read(files)
    assert not hasattr(read.K, "_flexrocket_mirrored")  # used up by build_model
    bad = read.K.copy()
    bad.data[np.flatnonzero(bad.indices != np.repeat(np.arange(bad.shape[0]),
                                                     np.diff(bad.indptr)))[0]] *= 2.0
    with pytest.raises(ModelError, match="K is not symmetric"):
        dataclasses.replace(read, K=bad)
    marked = mirrored(sp.tril(bad).tocsr())
    marked.data[np.flatnonzero(marked.indices != np.repeat(np.arange(marked.shape[0]),
                                                           np.diff(marked.indptr)))[0]] *= 3.0
    with pytest.raises(ModelError, match="K is not symmetric"):
        FEModel(M=read.M, K=marked, node_ids=read.node_ids, coords=read.coords,
                dofs=read.dofs)
    with fem_model.symmetric_by_construction(read.K):  # trusts those arrays, not others
        with pytest.raises(ModelError, match="K is not symmetric"):
            dataclasses.replace(read, K=bad)
