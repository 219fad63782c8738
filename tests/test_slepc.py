"""The SLEPc/PETSc back end (`fem.slepc`) on 2 MPI ranks gives the SuperLU path's modes and
reduced body: the frequencies to 1e-8 and P, H₀, K_q to 1e-10 (issue #26), on the example's FE
model and on a generated Tet4 solid. Skipped, with what is missing, where PETSc, SLEPc or MPI is
not installed (CI installs Debian's python3-slepc4py: `.ci/run`)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from flexrocket.case import load_case
from flexrocket.errors import ModelError, ParameterError
from flexrocket.fem import linsolve, modal, slepc
from flexrocket.flexbody.reduce import reduce_model

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from scale_models import tet4_block  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
REASON = slepc.unavailable_reason()
needs_slepc = pytest.mark.skipif(REASON is not None, reason=f"SLEPc back end: {REASON}")


def _block():
    return tet4_block((40, 5, 3), size=(3.0, 0.4, 0.2))  # 2 952 DOF


@needs_slepc
@pytest.mark.parametrize("ranks", [1, 2])
def test_slepc_frequencies_are_superlus(ranks, monkeypatch):
    monkeypatch.setenv(slepc.ENV_RANKS, str(ranks))
    ours = modal.free_free_modes(_block(), 12, solver="slepc")
    ref = modal.free_free_modes(_block(), 12, solver="superlu")
    assert ours.solver == "slepc" and ref.solver == "superlu"
    assert ours.frequencies_hz[6:] == pytest.approx(ref.frequencies_hz[6:], rel=1e-8)
    assert ours.kinds == ref.kinds


@needs_slepc
def test_slepc_reports_its_ranks_and_converges_the_pairs_asked_for():
    model = _block()
    sigma = modal._shift(model.K, model.M)
    lam, phi, info = slepc.slepc_eigen(model.K, model.M, 16, sigma, ranks=2)
    assert info["ranks"] == 2 and info["package"] == "mumps"
    assert lam.size == 16 and phi.shape == (model.n_dof, 16)
    # each pair satisfies K φ = λ M φ: the residual against the spectrum's scale, λ_max ‖Mφ‖
    # (SLEPc's own tolerance is 1e-12; the six rigid pairs have λ ≈ 0)
    Mphi = model.M @ phi
    r = np.abs(model.K @ phi - Mphi * lam).max(axis=0)
    assert np.all(r <= 1e-8 * lam.max() * np.abs(Mphi).max(axis=0))
    assert np.sum(np.abs(lam) < 1e-6 * lam.max()) == 6  # the free solid's rigid motions


@needs_slepc
@pytest.mark.parametrize("which", ["rocket", "block"])
def test_slepc_and_superlu_give_the_same_reduced_body(which, monkeypatch):
    bodies = {}
    spec = ("free-free:bending-y,bending-z,torsion+fin-root-clamped:flap,torsion"
            if which == "rocket" else "free-free:6+static:spin-x")
    for solver in ("slepc", "superlu"):
        monkeypatch.setenv("FLEXROCKET_SPARSE_SOLVER", solver)  # the fins' clamped modes too
        monkeypatch.setenv(slepc.ENV_RANKS, "2")
        model = load_case(EXAMPLE).model() if which == "rocket" else _block()
        modal.free_free_modes(model, 12)
        bodies[solver] = reduce_model(model, spec)
    a, b = bodies["slepc"], bodies["superlu"]
    assert a.frequencies_full_hz == pytest.approx(b.frequencies_full_hz, rel=1e-8)
    assert a.frequencies_reduced_hz == pytest.approx(b.frequencies_reduced_hz, rel=1e-8)
    # shapes may differ in sign: compare what does not depend on it
    assert np.allclose(np.abs(a.P), np.abs(b.P), atol=1e-10 * np.sqrt(a.mass))
    assert np.allclose(np.abs(a.H0), np.abs(b.H0), atol=1e-10 * np.sqrt(np.trace(a.J0)))
    assert np.allclose(np.diag(a.Kq), np.diag(b.Kq), rtol=1e-8)


def test_a_missing_runtime_is_said_in_words(monkeypatch):
    monkeypatch.setenv(slepc.ENV_PYTHON, "/nonexistent/python")
    slepc._find.cache_clear()
    try:
        assert "FLEXROCKET_SLEPC_PYTHON=/nonexistent/python" in slepc.unavailable_reason()
        with pytest.raises(ModelError, match="the slepc solver is not available"):
            linsolve.resolve_solver("slepc")
        with pytest.raises(ModelError, match="petsc4py and slepc4py"):
            modal.free_free_modes(_block(), 6, solver="slepc")
    finally:
        slepc._find.cache_clear()
    monkeypatch.setenv(slepc.ENV_RANKS, "two")
    with pytest.raises(ParameterError, match="FLEXROCKET_MPI_RANKS: expected a number"):
        slepc.default_ranks()
