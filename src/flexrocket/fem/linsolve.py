"""Sparse factorizations of the symmetric positive definite FE matrices (K − σM with σ < 0,
a clamped K): one per matrix, reused by every solve that needs it (`modal`, `flexbody.static`).

Two back ends, chosen by size and what is installed (``solver="auto"``: PARDISO from
`PARDISO_FROM` DOF where it is installed, SuperLU below, where its solves inside ARPACK cost
less) or by name:

``pardiso``
    MKL PARDISO through ``pypardiso`` (the ``scale`` extra): a supernodal Cholesky with METIS
    nested-dissection ordering, multi-threaded. Measured on a 131 k-DOF Tet4 block here:
    factored in 5.5 s at 1.3 GB peak.
``superlu``
    SciPy's SuperLU, always there: the symmetric mode (minimum degree on AᵀA + A, diagonal
    pivots), 55 s and 5.8 GB on that block — and SciPy's default (COLAMD, partial pivoting)
    takes 2.5 × the time and 1.7 × the fill of that.

``iterative``
    no factorization: pyamg's smoothed aggregation (the ``scale`` extra; the rigid motions as
    its near-null space) as the preconditioner of LOBPCG for the modes and of conjugate
    gradients for the static shapes (`modal`, `flexbody.static`). About 1.7 × PARDISO's time
    on a 131 k-DOF solid here, in the memory of a few copies of K: the path for a model whose
    factor would not fit. ``auto`` takes it where the factor's estimated memory exceeds what
    is available.

``slepc``
    the eigen-solves only: SLEPc's Krylov–Schur with MUMPS on MPI ranks, in a separate
    ``mpiexec`` (`fem.slepc`: where PETSc is found, how many ranks); a static solve beside it
    takes the ``auto`` factorization. Never chosen by ``auto``.

``FLEXROCKET_SPARSE_SOLVER`` (``auto``, ``pardiso``, ``superlu``, ``iterative`` or ``slepc``)
sets the default.
Factorizations at or above `LARGE_DOF` on SuperLU warn once that PARDISO would be faster.

Before a factorization its memory is estimated (`factor_bytes_estimate`: the factor's
non-zeros grow as n^(4/3) for 3-D solids under nested dissection, i.e. a fill of
nnz(L)/nnz(triu A) ∝ n^(1/3), calibrated on the Tet4 ladder of ``bench_scale.py``: 19 at 39 k
DOF with PARDISO; SuperLU's L and U hold about 2.5 × that; shells fill less, so the estimate
errs high for them). One that needs more than the memory available stops with an error that
says how much, instead of being killed by the system; one that needs most of it warns.
"""

from __future__ import annotations

import os
import warnings
import weakref
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import ModelError, ParameterError

SOLVERS = ("pardiso", "superlu", "iterative", "slepc")
LARGE_DOF = 50_000  # a SuperLU factorization this large says that PARDISO would be faster
PARDISO_FROM = 20_000  # DOF from which "auto" takes PARDISO (measured: bench_scale.py)
_ENV = "FLEXROCKET_SPARSE_SOLVER"
FILL_AT = (38_988, 19.0)  # (DOF, nnz(L) / nnz(triu A)) measured with PARDISO (bench_scale.py)
SUPERLU_FILL_FACTOR = 2.5  # SuperLU's L + U against PARDISO's L
# What the SuperLU warning and the memory error say PARDISO saves: the factor ratio above.
_PARDISO_SAVES = f"needs about {SUPERLU_FILL_FACTOR:g} × less memory"
BYTES_PER_ENTRY = 12.0  # a double and its 32-bit index
_warned_large = False


def have_pardiso() -> bool:
    """Whether ``pypardiso`` (MKL PARDISO) imports.

    Returns
    -------
    bool
        True when it imports (an ImportError or OSError says False).
    """
    try:
        import pypardiso  # noqa: F401
    except (ImportError, OSError):
        return False
    return True


def have_pyamg() -> bool:
    """Whether ``pyamg`` (the iterative path's preconditioner) imports.

    Returns
    -------
    bool
        True when it imports.
    """
    try:
        import pyamg  # noqa: F401
    except ImportError:
        return False
    return True


def requested_solver(solver: str | None = None) -> str:
    """The name asked for: ``solver``, else ``FLEXROCKET_SPARSE_SOLVER``, else ``auto``.

    Parameters
    ----------
    solver : str, optional
        Solver name; None (or empty) for the environment's default.

    Returns
    -------
    str
        The name, stripped and lower-cased (not checked).
    """
    return (solver or os.environ.get(_ENV, "") or "auto").strip().lower()


def resolve_solver(solver: str | None = None, n_dof: int | None = None) -> str:
    """The back end ``solver`` names (`requested_solver`); ``auto`` is PARDISO for ``n_dof``
    ≥ `PARDISO_FROM` (or unknown) where it is installed, else SuperLU.

    Parameters
    ----------
    solver : str, optional
        ``auto`` or one of `SOLVERS`; None for `requested_solver`'s default.
    n_dof : int, optional
        Size of the problem, for ``auto``; None counts as large.

    Returns
    -------
    str
        One of `SOLVERS`, checked to be usable here.

    Raises
    ------
    ParameterError
        When the name is unknown.
    ModelError
        When the named back end is not installed (pypardiso, pyamg, PETSc/SLEPc).
    """
    name = requested_solver(solver)
    if name == "auto":
        big = n_dof is None or n_dof >= PARDISO_FROM
        return "pardiso" if big and have_pardiso() else "superlu"
    if name not in SOLVERS:
        raise ParameterError("solver", f"{name!r}: expected auto, {', '.join(SOLVERS)}")
    if name == "pardiso" and not have_pardiso():
        raise ModelError("the pardiso solver needs pypardiso (MKL): pip install "
                         "'flexrocket[scale]', or use solver='superlu'")
    if name == "iterative" and not have_pyamg():
        raise ModelError("the iterative solver needs pyamg: pip install 'flexrocket[scale]'")
    if name == "slepc":
        from .slepc import runtime

        runtime()  # a ModelError that says what is missing
    return name


def fits_in_memory(A: sp.spmatrix, solver: str) -> bool:
    """Whether the estimated factor of ``A`` by ``solver`` fits in the memory available.

    Parameters
    ----------
    A : scipy.sparse.spmatrix
        The (n, n) symmetric matrix to factor.
    solver : str
        Back end, ``pardiso`` or ``superlu`` (`factor_bytes_estimate`).

    Returns
    -------
    bool
        True when `factor_bytes_estimate` ≤ `available_bytes`, or the memory is unknown.
    """
    have = available_bytes()
    return have is None or factor_bytes_estimate(A, solver) <= have


def amg_preconditioner(A: sp.spmatrix, near_null: np.ndarray) -> spla.LinearOperator:
    """One V-cycle of pyamg's smoothed aggregation for the SPD ``A`` with the near-null
    space ``near_null`` (n × k: the rigid motions, for elasticity), as a LinearOperator.

    Parameters
    ----------
    A : scipy.sparse.spmatrix
        The (n, n) symmetric positive definite matrix.
    near_null : ndarray
        (n, k) near-null-space vectors of ``A``.

    Returns
    -------
    scipy.sparse.linalg.LinearOperator
        (n, n) approximation of A⁻¹ (one V-cycle per application).
    """
    import pyamg

    ml = pyamg.smoothed_aggregation_solver(sp.csr_matrix(A), B=near_null,
                                           symmetry="hermitian", max_coarse=500)
    return ml.aspreconditioner(cycle="V")


@dataclass
class Factorization:
    """A factored SPD matrix A (n × n): ``solve(b)`` returns A⁻¹b for b of shape (n,) or
    (n, k). ``solver``: the back end; ``factor_bytes``: the factor's memory as the back end
    reports it [bytes]; ``n_solves``: right-hand sides solved so far."""

    solver: str
    shape: tuple[int, int]
    _solve: object = field(repr=False)
    factor_bytes: float = float("nan")
    n_solves: int = 0

    def solve(self, b: np.ndarray) -> np.ndarray:
        """A⁻¹ b, counting the right-hand sides in ``n_solves``.

        Parameters
        ----------
        b : ndarray
            Right-hand side(s), (n,) or (n, k).

        Returns
        -------
        ndarray
            The solution(s), shaped as ``b``.
        """
        b = np.asarray(b, dtype=float)
        self.n_solves += 1 if b.ndim == 1 else b.shape[1]
        return self._solve(b)

    def operator(self) -> spla.LinearOperator:
        """A⁻¹ as a `scipy.sparse.linalg.LinearOperator` (ARPACK's ``OPinv``).

        Returns
        -------
        scipy.sparse.linalg.LinearOperator
            (n, n) operator whose matvec and matmat call `solve`.
        """
        return spla.LinearOperator(self.shape, matvec=self.solve, matmat=self.solve,
                                   dtype=float)


def factorize(A: sp.spmatrix, *, solver: str | None = None, what: str = "the matrix"
              ) -> Factorization:
    """Factor the symmetric positive definite ``A`` with back end ``solver``
    (`resolve_solver`). A matrix that is not positive definite (a mechanism, or a massless
    DOF that K does not hold) raises ModelError naming ``what``.

    Parameters
    ----------
    A : scipy.sparse.spmatrix
        The (n, n) symmetric positive definite matrix.
    solver : str, optional
        Back end (`resolve_solver`; None for the default); ``iterative`` and ``slepc`` take
        the ``auto`` direct one, as a factorization was asked for.
    what : str
        Name of the matrix in messages, e.g. ``K − σM``.

    Returns
    -------
    Factorization
        The factor, with its back end and memory [bytes].

    Raises
    ------
    ModelError
        When ``A`` is singular or not positive definite, or its factor would not fit in memory.
    """
    global _warned_large
    A = sp.csr_matrix(A)
    n = A.shape[0]
    name = resolve_solver(solver, n)
    if name in ("iterative", "slepc"):  # a factorization asked for there: the direct one
        name = resolve_solver("auto", n)
    check_memory(A, name, what)
    if name == "superlu":
        if n >= LARGE_DOF and not _warned_large and not have_pardiso():
            _warned_large = True
            warnings.warn(f"factoring {n} DOF with SuperLU; PARDISO (pip install "
                          "'flexrocket[scale]') is about 10 × faster and "
                          f"{_PARDISO_SAVES}", stacklevel=3)
        try:
            lu = spla.splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                           options={"SymmetricMode": True})
        except RuntimeError as exc:  # "Factor is exactly singular"
            raise ModelError(f"{what} is singular ({exc}): a mechanism, or a massless DOF "
                             "that the stiffness does not hold") from None
        return Factorization("superlu", A.shape, lu.solve,
                             BYTES_PER_ENTRY * float(lu.L.nnz + lu.U.nnz))
    return _pardiso(A, what)


def factor_bytes_estimate(A: sp.spmatrix, solver: str) -> float:
    """Estimated memory [bytes] of the factor of ``A`` by ``solver`` (module docstring).

    Parameters
    ----------
    A : scipy.sparse.spmatrix
        The (n, n) symmetric matrix (both triangles stored).
    solver : str
        ``superlu`` (L and U, `SUPERLU_FILL_FACTOR` × more); any other name is estimated as
        PARDISO's Cholesky factor.

    Returns
    -------
    float
        Estimated factor memory [bytes].
    """
    n = A.shape[0]
    nnz_upper = 0.5 * (A.nnz + n)
    fill = FILL_AT[1] * (n / FILL_AT[0]) ** (1.0 / 3.0)
    if solver == "superlu":
        fill *= SUPERLU_FILL_FACTOR
    return BYTES_PER_ENTRY * fill * nnz_upper


def available_bytes() -> float | None:
    """Memory available to this process now [bytes] (Linux: MemAvailable), or None.

    Returns
    -------
    float or None
        Available memory [bytes] from /proc/meminfo, else from ``os.sysconf`` (free physical
        pages), None where neither says.
    """
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def check_memory(A: sp.spmatrix, solver: str, what: str) -> None:
    """Refuse a factorization whose estimated memory exceeds what is available (ModelError,
    with both figures); warn when it needs more than 80 % of it.

    Parameters
    ----------
    A : scipy.sparse.spmatrix
        The (n, n) symmetric matrix to factor.
    solver : str
        Back end name, as for `factor_bytes_estimate`.
    what : str
        Name of the matrix in the message.

    Raises
    ------
    ModelError
        When the estimate exceeds the memory available.
    """
    need, have = factor_bytes_estimate(A, solver), available_bytes()
    if have is None or need < 0.8 * have:
        return
    msg = (f"factoring {what} ({A.shape[0]} DOF, {A.nnz} non-zeros) with {solver} needs about "
           f"{need / 1e9:.1f} GB; {have / 1e9:.1f} GB are available")
    if need > have:
        hint = "" if solver == "pardiso" else \
            f"; PARDISO (pip install 'flexrocket[scale]') {_PARDISO_SAVES}"
        raise ModelError(msg + hint + "; reduce the model or use a machine with more memory")
    warnings.warn(msg, stacklevel=3)


def _pardiso(A: sp.csr_matrix, what: str) -> Factorization:
    import pypardiso

    upper = sp.triu(A, format="csr")
    upper.sort_indices()
    ps = pypardiso.PyPardisoSolver(mtype=2)  # real symmetric positive definite
    ps.set_iparm(8, 2)  # two steps of iterative refinement per solve
    try:
        ps.factorize(upper)
    except (pypardiso.pardiso_wrapper.PyPardisoError, ValueError) as exc:  # ValueError: empty row
        raise ModelError(f"{what} is not positive definite (PARDISO: {exc}): a mechanism, "
                         "or a massless DOF that the stiffness does not hold") from None

    def solve(b: np.ndarray) -> np.ndarray:
        return ps.solve(upper, np.ascontiguousarray(b))

    # iparm(16) + iparm(17): permanent and numerical-factorization memory [kB]
    fact = Factorization("pardiso", A.shape, solve, 1024.0 * float(ps.iparm[15] + ps.iparm[16]))
    weakref.finalize(fact, ps.free_memory, False)  # its MKL memory goes with it
    return fact


__all__ = ["LARGE_DOF", "PARDISO_FROM", "SOLVERS", "Factorization", "amg_preconditioner",
           "available_bytes", "check_memory", "factor_bytes_estimate", "factorize",
           "fits_in_memory", "have_pardiso", "have_pyamg", "requested_solver",
           "resolve_solver"]
