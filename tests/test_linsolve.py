"""The sparse solver layer (`fem.linsolve`) and the factorization kept per model
(`fem.modal.shifted_factorization`): PARDISO and SuperLU give the same modes and reduced body;
the free-free modes, the static shapes and the reduction's quoted frequencies share one
factorization and one eigen-solve; bad matrices are refused in words.

References: SciPy's own shift-invert ``eigsh`` (SuperLU with partial pivoting, what flexrocket
used before) for the frequencies; the direct solve on a statically determinate support for the
static deflection; the first free-free frequency of a free-free Euler–Bernoulli beam,
(4.7300)² √(EI/ρA) / (2π L²), for the generated block (Tet4 is stiff: above it, within 25 %).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from flexrocket.case import load_case
from flexrocket.errors import ModelError, ParameterError
from flexrocket.fem import linsolve, modal, slepc
from flexrocket.flexbody import static
from flexrocket.flexbody.reduce import reduce_model

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from scale_models import tet4_block  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
SOLVERS = [s for s in linsolve.SOLVERS if (s != "pardiso" or linsolve.have_pardiso())
           and (s != "slepc" or slepc.unavailable_reason() is None)]
needs_pardiso = pytest.mark.skipif(not linsolve.have_pardiso(),
                                   reason="pypardiso (the scale extra) is not installed")


@pytest.fixture(scope="module")
def block():
    """A 3 × 0.4 × 0.2 m aluminium bar of 40 × 5 × 3 hexahedra × 6 Tet4: 3 936 DOF."""
    return tet4_block((40, 5, 3), size=(3.0, 0.4, 0.2))


@pytest.fixture(scope="module")
def rocket():
    return load_case(EXAMPLE).model()


@pytest.mark.parametrize("solver", SOLVERS)
def test_frequencies_match_scipys_shift_invert(block, solver):
    res = modal.free_free_modes(block, 8, identify=False, solver=solver)
    sigma = modal._shift(block.K, block.M)
    ref = spla.eigsh(block.K.tocsc(), k=14, M=block.M.tocsc(), sigma=sigma, which="LM",
                     v0=np.ones(block.n_dof), tol=1e-12, return_eigenvectors=False)
    f_ref = np.sqrt(np.sort(ref)[6:]) / (2 * np.pi)
    # 1e-7: PARDISO's threaded factorization of the shifted K − σM is not bit-reproducible,
    # and its solves' accuracy on this nearly singular matrix bounds the eigenvalues': one
    # clean-clone run gave 1.14e-8 on the top mode (953 Hz), past the former 1e-8
    assert res.frequencies_hz[6:] == pytest.approx(f_ref, rel=1e-7)
    # The first bending (about the 0.2 m side) against Euler–Bernoulli free-free: a conforming
    # mesh bounds it from above (Rayleigh–Ritz), and three linear tetrahedra through the depth
    # lock in bending by ~20 % (shear deformation would lower the beam's value by ~1 %).
    E, rho, L, h = 70e9, 2700.0, 3.0, 0.2
    f_beam = 4.7300**2 * np.sqrt(E * h**2 / 12 / rho) / (2 * np.pi * L**2)
    assert 0.98 * f_beam < res.frequencies_hz[6] < 1.25 * f_beam


@needs_pardiso
@pytest.mark.parametrize("which", ["rocket", "block"])
def test_pardiso_and_superlu_give_the_same_reduced_body(which):
    bodies = {}
    for solver in ("pardiso", "superlu"):
        # a model of its own each time: its own kept factorization and modes
        model = load_case(EXAMPLE).model() if which == "rocket" else tet4_block(
            (40, 5, 3), size=(3.0, 0.4, 0.2))
        modal.free_free_modes(model, 12, solver=solver)
        bodies[solver] = reduce_model(model, "free-free:6+static:spin-x")
    a, b = bodies["pardiso"], bodies["superlu"]
    assert a.frequencies_full_hz == pytest.approx(b.frequencies_full_hz, rel=1e-8)
    assert a.frequencies_reduced_hz == pytest.approx(b.frequencies_reduced_hz, rel=1e-8)
    # Shapes may differ in sign: compare what does not depend on it.
    assert np.allclose(np.abs(a.P), np.abs(b.P), atol=1e-10 * np.sqrt(a.mass))
    assert np.allclose(np.abs(a.H0), np.abs(b.H0), atol=1e-10 * np.sqrt(np.trace(a.J0)))
    assert np.allclose(np.diag(a.Kq), np.diag(b.Kq), rtol=1e-8)
    scale = np.abs(a.J2).max()
    assert np.allclose(np.abs(np.einsum("kkab->kab", a.J2)),
                       np.abs(np.einsum("kkab->kab", b.J2)), atol=1e-10 * scale)


def test_one_factorization_and_one_solve_serve_modes_statics_and_reduction(block, monkeypatch):
    model = tet4_block((40, 5, 3), size=(3.0, 0.4, 0.2))
    calls = {"factorize": 0, "eigsh": 0}
    real_factorize, real_eigsh = linsolve.factorize, spla.eigsh

    def counting_factorize(*a, **k):
        calls["factorize"] += 1
        return real_factorize(*a, **k)

    def counting_eigsh(*a, **k):
        calls["eigsh"] += 1
        return real_eigsh(*a, **k)

    monkeypatch.setattr(modal, "factorize", counting_factorize)
    monkeypatch.setattr(modal.spla, "eigsh", counting_eigsh)
    modal.free_free_modes(model, 20)
    body = reduce_model(model, "free-free:10+static:spin-z")
    assert calls == {"factorize": 1, "eigsh": 1}
    assert body.n_q == 11
    assert body.frequencies_full_hz.size == 11


def test_static_shape_by_preconditioned_cg_equals_the_supported_solve(block, monkeypatch):
    rng = np.random.default_rng(3)
    load = np.zeros(block.n_dof)
    load[rng.integers(0, block.n_dof, 30)] = rng.standard_normal(30) * 1e3
    u = static.static_deflection(block, load)
    monkeypatch.setattr(static, "DENSE_LIMIT", 10**9)  # the direct solve on a support
    u_ref = static.static_deflection(block, load)
    assert np.abs(u - u_ref).max() <= 1e-9 * np.abs(u_ref).max()


def test_bad_matrices_and_names_are_refused_in_words():
    with pytest.raises(ParameterError, match="solver: 'mumps': expected auto"):
        linsolve.resolve_solver("mumps")
    singular = sp.diags([1.0, 1.0, 0.0]).tocsr()
    for solver in SOLVERS:
        with pytest.raises(ModelError, match="the test matrix is (singular|not positive)"):
            linsolve.factorize(singular, solver=solver, what="the test matrix")


def test_auto_takes_pardiso_only_for_large_models(monkeypatch):
    monkeypatch.delenv("FLEXROCKET_SPARSE_SOLVER", raising=False)
    assert linsolve.resolve_solver(None, 1000) == "superlu"
    big = linsolve.resolve_solver(None, linsolve.PARDISO_FROM)
    assert big == ("pardiso" if linsolve.have_pardiso() else "superlu")
    monkeypatch.setenv("FLEXROCKET_SPARSE_SOLVER", "superlu")
    assert linsolve.resolve_solver(None, 10**6) == "superlu"


def test_a_factorization_beyond_the_memory_is_refused_before_it_starts(block, monkeypatch):
    A = block.K + sp.identity(block.n_dof)
    need = linsolve.factor_bytes_estimate(A, "superlu")
    monkeypatch.setattr(linsolve, "available_bytes", lambda: 0.5 * need)
    with pytest.raises(ModelError, match=r"needs about .* GB; .* GB are available"):
        linsolve.factorize(A, solver="superlu", what="the block")
    monkeypatch.setattr(linsolve, "available_bytes", lambda: 1.1 * need)
    with pytest.warns(UserWarning, match="needs about"):
        linsolve.factorize(A, solver="superlu", what="the block")
    # The estimate errs high: the factor SuperLU reports is smaller.
    monkeypatch.setattr(linsolve, "available_bytes", lambda: None)
    assert linsolve.factorize(A, solver="superlu").factor_bytes < need


def test_the_superlu_warning_and_the_memory_error_give_one_memory_figure(block, monkeypatch):
    # Both say what PARDISO saves as the estimate's SuperLU/PARDISO factor ratio,
    # SUPERLU_FILL_FACTOR = 2.5 (module docstring: SuperLU's L and U hold about 2.5 × PARDISO's L).
    A = block.K + sp.identity(block.n_dof)
    figure = f"{linsolve.SUPERLU_FILL_FACTOR:g} × less memory"
    assert figure == "2.5 × less memory"
    monkeypatch.setattr(linsolve, "LARGE_DOF", block.n_dof)
    monkeypatch.setattr(linsolve, "_warned_large", False)
    monkeypatch.setattr(linsolve, "have_pardiso", lambda: False)
    monkeypatch.setattr(linsolve, "available_bytes", lambda: None)
    with pytest.warns(UserWarning, match="PARDISO") as record:
        linsolve.factorize(A, solver="superlu", what="the block")
    assert any(figure in str(w.message) for w in record)
    need = linsolve.factor_bytes_estimate(A, "superlu")
    monkeypatch.setattr(linsolve, "available_bytes", lambda: 0.5 * need)
    with pytest.raises(ModelError, match=figure):
        linsolve.factorize(A, solver="superlu", what="the block")


def test_the_modes_say_how_they_were_solved(rocket, capsys):
    import json

    from flexrocket.cli import main

    assert modal.free_free_modes(rocket, 4).solver == linsolve.resolve_solver(None, 2220)
    small = tet4_block((3, 2, 2))
    assert modal.free_free_modes(small, 4).solver == "dense"
    assert main(["modes", str(EXAMPLE), "-n", "3", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["solver"] in linsolve.SOLVERS


needs_pyamg = pytest.mark.skipif(not linsolve.have_pyamg(),
                                 reason="pyamg (the scale extra) is not installed")


@needs_pyamg
def test_the_iterative_path_gives_the_direct_modes_and_static_shapes(monkeypatch):
    bodies, modes = {}, {}
    for solver in ("iterative", "superlu"):
        monkeypatch.setenv("FLEXROCKET_SPARSE_SOLVER", solver)
        model = tet4_block((40, 5, 3), size=(3.0, 0.4, 0.2))
        modes[solver] = modal.free_free_modes(model, 10)
        bodies[solver] = reduce_model(model, "free-free:4+static:spin-x")
    assert modes["iterative"].solver == "iterative"
    assert modes["iterative"].frequencies_hz == pytest.approx(
        modes["superlu"].frequencies_hz, rel=1e-8, abs=1e-9)
    a, b = bodies["iterative"], bodies["superlu"]
    assert a.frequencies_reduced_hz == pytest.approx(b.frequencies_reduced_hz, rel=1e-8)
    assert np.allclose(np.abs(a.P), np.abs(b.P), atol=1e-10 * np.sqrt(a.mass))


@needs_pyamg
def test_auto_goes_iterative_where_the_factor_would_not_fit(block, monkeypatch):
    monkeypatch.delenv("FLEXROCKET_SPARSE_SOLVER", raising=False)
    monkeypatch.setattr(linsolve, "available_bytes", lambda: 1e3)
    model = tet4_block((40, 5, 3), size=(3.0, 0.4, 0.2))
    assert modal.free_free_path(model) == "iterative"
    assert modal.free_free_modes(model, 4).solver == "iterative"
    with pytest.raises(ModelError, match="needs about"):  # asked for by name: refused
        modal.free_free_modes(model, 4, solver="superlu")
