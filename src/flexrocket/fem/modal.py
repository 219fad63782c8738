"""Modal analysis of an `FEModel`: free-free modes and modes with a DOF set clamped.

Eigenproblem K φ = ω² M φ, solved by sparse shift-invert Lanczos (ARPACK through
``scipy.sparse.linalg.eigsh``) with a small negative shift, so that the singular free-free K is
never factored; small models go to dense ``scipy.linalg.eigh``. The shifted matrix K − σM is
factored once per model (`shifted_factorization`, by `linsolve`: PARDISO or SuperLU) and the
factor kept with the model, for every later mode count and for the static shapes
(`flexbody.static`). Shapes are mass-normalized
(φᵀ M φ = 1). In a free-free analysis the zero-energy modes are counted against the rigid
motions the DOF set admits, and are replaced by the exact rigid-body fields of the node
geometry, mass-orthonormalized (principal axes through the CG).
"""

from __future__ import annotations

import sys
import warnings
import weakref
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import ModelError, ParameterError
from .linsolve import (
    Factorization,
    amg_preconditioner,
    factorize,
    fits_in_memory,
    have_pyamg,
    requested_solver,
    resolve_solver,
)
from .model import FEModel

DENSE_LIMIT = 600  # DOF count up to which the dense solver is used
PROGRESS_FROM = 50_000  # DOF from which factorizations and eigen-solves show progress
# Zero energy, relative to the largest computed ω²: a clamped model (`clamped_modes`) still
# has a zero-energy mode when its lowest |ω²| is below ZERO_RTOL × its largest; in a free
# model (`zero_energy_threshold`) the largest ω²'s part of the threshold is FREE_ZERO_RTOL ×
# it (beside the rigid fields' Rayleigh quotients and the solve's round-off).
ZERO_RTOL = 1e-8
FREE_ZERO_RTOL = 1e-12


@dataclass(frozen=True)
class ModalResult:
    """Modes of a model.

    eigenvalues
        ω² [rad²/s²], ascending (rigid modes 0).
    shapes
        (n_dof, n_modes) mass-normalized shapes over the whole model's DOF (zeros where
        clamped), in B axes.
    n_rigid
        number of leading rigid-body modes.
    kinds, fins
        identified kind of each mode (``rigid``, ``bending-y``, ``fin-flap``, …) and the fin
        index (1-based) for fin modes, else None.
    label
        what was analysed (``free-free``, ``fin-2 root clamped``, …).
    solver
        how: ``dense`` (LAPACK), or ARPACK shift-invert on a ``pardiso`` or ``superlu``
        factorization (`linsolve`).
    """

    eigenvalues: np.ndarray
    shapes: np.ndarray
    n_rigid: int
    kinds: tuple[str, ...]
    fins: tuple[int | None, ...]
    label: str
    solver: str = "dense"

    @property
    def frequencies_hz(self) -> np.ndarray:
        """f = √ω² / 2π, Hz (rigid modes exactly 0)."""
        lam = np.where(np.arange(self.eigenvalues.size) < self.n_rigid, 0.0, self.eigenvalues)
        return np.sign(lam) * np.sqrt(np.abs(lam)) / (2 * np.pi)

    def table(self) -> list[dict]:
        """One dict per mode: index, frequency_hz, kind, fin (the `modes --json` entries).

        Returns
        -------
        list of dict
            Per mode: ``index`` (1-based), ``frequency_hz`` [Hz], ``kind`` (str) and ``fin``
            (int or None).
        """
        return [
            {"index": i + 1, "frequency_hz": float(f), "kind": k, "fin": fin}
            for i, (f, k, fin) in enumerate(
                zip(self.frequencies_hz, self.kinds, self.fins, strict=True)
            )
        ]

    def text(self, name: str, n_dof: int) -> str:
        """The `flexrocket modes` table of the modes of ``name`` (a model of ``n_dof`` DOF).

        Parameters
        ----------
        name : str
            Name of the model (file or case) in the heading.
        n_dof : int
            The model's DOF count, for the heading.

        Returns
        -------
        str
            Heading line, column titles and one line per mode (frequency [Hz], kind, fin).
        """
        lines = [f"{self.label} modes of {name} ({self.solver} solve, {n_dof} DOF)",
                 f"{'mode':>4}  {'f [Hz]':>12}  kind"]
        for m in self.table():
            fin = "" if m["fin"] is None else f" (fin {m['fin']})"
            lines.append(f"{m['index']:>4}  {m['frequency_hz']:12.4f}  {m['kind']}{fin}")
        return "\n".join(lines)


def _shift(K: sp.csr_matrix, M: sp.csr_matrix) -> float:
    """A small negative shift scaled to the model's ω² range (unit-system independent)."""
    ratio = K.diagonal() / M.diagonal()
    ratio = ratio[np.isfinite(ratio) & (ratio > 0)]
    return -1e-7 * float(np.median(ratio)) if ratio.size else -1.0


def _dense_eigen(K: np.ndarray, M: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Dense K φ = λ M φ; a singular M (massless directions, not only massless DOF) is
    handled by condensing K statically onto M's range, which keeps every finite eigenvalue.

    The problem is first scaled symmetrically by D = diag(M)^(−1/2) (same eigenvalues,
    φ = D φ̃): DOF whose inertia differs by many orders (a shell's drilling rotations beside
    its translations) then no longer spoil the Cholesky factor of M, and with it the
    round-off of the zero eigenvalues."""
    d = np.diag(M).copy()
    scale = np.where(d > 0, 1.0 / np.sqrt(np.where(d > 0, d, 1.0)), 1.0)
    lam, phi = _dense_eigen_scaled(scale[:, None] * K * scale[None, :],
                                   scale[:, None] * M * scale[None, :], n)
    return lam, scale[:, None] * phi


def _dense_eigen_scaled(K: np.ndarray, M: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    try:
        return sla.eigh(K, M, subset_by_index=[0, n - 1])
    except np.linalg.LinAlgError:
        pass
    w, V = np.linalg.eigh(0.5 * (M + M.T))
    massless = w <= 1e-12 * w.max()
    Vr, Vn = V[:, ~massless], V[:, massless]
    Krr, Krn, Knn = Vr.T @ K @ Vr, Vr.T @ K @ Vn, Vn.T @ K @ Vn
    try:
        G = -np.linalg.solve(Knn, Krn.T)  # massless directions follow statically
    except np.linalg.LinAlgError as exc:
        raise ModelError("the massless directions of M form a mechanism of K") from exc
    Kc = Krr + Krn @ G
    n = min(n, Kc.shape[0])
    lam, y = sla.eigh(0.5 * (Kc + Kc.T), np.diag(w[~massless]), subset_by_index=[0, n - 1])
    return lam, Vr @ y + Vn @ (G @ y)


def is_dense(n_dof: int, n: int) -> bool:
    """Whether `solve_eigen` takes the dense path for ``n`` pairs of an ``n_dof`` problem.

    Parameters
    ----------
    n_dof : int
        Size of the problem.
    n : int
        Eigenpairs wanted.

    Returns
    -------
    bool
        True up to `DENSE_LIMIT` DOF, or when ``n`` ≥ ``n_dof`` − 1 (beyond ARPACK's reach).
    """
    return n_dof <= DENSE_LIMIT or n >= n_dof - 1


def solve_eigen(K: sp.spmatrix, M: sp.spmatrix, n: int, *,
                shifted: tuple[float, Factorization] | None = None, solver: str | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``n`` eigenpairs of K φ = λ M φ, mass-normalized, ascending. ``shifted``: (σ,
    the factorization of K − σM) to use (else one is made, with back end ``solver``). From
    `PROGRESS_FROM` DOF the solves show a progress bar (ARPACK needs about 3 per pair).

    Parameters
    ----------
    K, M : scipy.sparse.spmatrix
        (n_dof, n_dof) symmetric stiffness and mass matrices.
    n : int
        Eigenpairs wanted (at most ``n_dof``).
    shifted : tuple of (float, Factorization), optional
        σ [rad²/s²] and the factor of K − σM for the shift-invert solve; None to make one
        (`shift_and_factor`). Not used on the dense path.
    solver : str, optional
        Back end for a factorization made here, or ``slepc`` (`linsolve.resolve_solver`);
        None for the default.

    Returns
    -------
    eigenvalues : ndarray
        (n,) eigenvalues λ = ω² [rad²/s²] ascending (fewer when a singular M leaves fewer).
    shapes : ndarray
        (n_dof, n) mass-normalized eigenvectors (φᵀ M φ = 1).
    """
    n_dof = K.shape[0]
    n = min(n, n_dof)
    if is_dense(n_dof, n):
        lam, phi = _dense_eigen(K.toarray(), M.toarray(), n)
    elif shifted is None and requested_solver(solver) == "slepc":
        from .slepc import slepc_eigen

        resolve_solver("slepc")  # what is missing, said before the matrices are written
        lam, phi, _ = slepc_eigen(K, M, n, _shift(sp.csr_matrix(K), sp.csr_matrix(M)),
                                  progress=n_dof >= PROGRESS_FROM)
    else:
        sigma, factor = shifted or shift_and_factor(K, M, solver=solver)
        v0 = np.random.default_rng(0).standard_normal(n_dof)
        op = factor.operator()
        bar = None
        if n_dof >= PROGRESS_FROM:
            from tqdm import tqdm

            bar = tqdm(total=3 * n + 10, desc=f"{n} modes ({factor.solver}, {n_dof} DOF)",
                       unit="solve", file=sys.stderr, leave=False)

            def solve(b):
                bar.update()
                return factor.solve(b)

            op = spla.LinearOperator(op.shape, matvec=solve, dtype=float)
        try:
            lam, phi = spla.eigsh(K.tocsr(), k=n, M=M.tocsr(), sigma=sigma, which="LM",
                                  v0=v0, tol=1e-12, OPinv=op)
        finally:
            if bar is not None:
                bar.close()
    order = np.argsort(lam)
    lam, phi = lam[order], phi[:, order]
    norms = np.sqrt(np.einsum("ij,ij->j", phi, M @ phi))
    return lam, phi / norms


def shift_and_factor(K: sp.spmatrix, M: sp.spmatrix, *, solver: str | None = None,
                     what: str = "K − σM") -> tuple[float, Factorization]:
    """(σ, factorization of K − σM) with σ the small negative shift of `_shift`.

    Parameters
    ----------
    K, M : scipy.sparse.spmatrix
        (n_dof, n_dof) symmetric stiffness and mass matrices.
    solver : str, optional
        Factorization back end (`linsolve.factorize`); None for the default.
    what : str
        Name of the shifted matrix in messages and the progress bar.

    Returns
    -------
    sigma : float
        The shift σ < 0 [rad²/s²]: −10⁻⁷ × the median K_ii/M_ii.
    factor : Factorization
        The factor of K − σM.
    """
    sigma = _shift(sp.csr_matrix(K), sp.csr_matrix(M))
    A = sp.csr_matrix(K) - sigma * sp.csr_matrix(M)
    if A.shape[0] < PROGRESS_FROM:
        return sigma, factorize(A, solver=solver, what=what)
    from tqdm import tqdm

    with tqdm(total=1, desc=f"factoring {what} ({A.shape[0]} DOF)", unit="factor",
              file=sys.stderr, leave=False) as bar:
        factor = factorize(A, solver=solver, what=what)
        bar.update()
    return sigma, factor


_SHIFTED: dict[tuple[int, str], tuple[float, Factorization]] = {}


def shifted_factorization(model: FEModel, *, solver: str | None = None
                          ) -> tuple[float, Factorization]:
    """(σ, factorization of the free model's K − σM), made once per model and back end and
    kept while the model lives.

    Parameters
    ----------
    model : FEModel
        The free-free model.
    solver : str, optional
        Factorization back end (`linsolve.resolve_solver`); None for the default.

    Returns
    -------
    sigma : float
        The shift σ < 0 [rad²/s²].
    factor : Factorization
        The kept factor of K − σM (shared: do not free it).
    """
    key = (id(model), resolve_solver(solver, model.n_dof))
    if key not in _SHIFTED:
        _SHIFTED[key] = shift_and_factor(model.K, model.M, solver=key[1],
                                         what="the free model's K − σM")
        weakref.finalize(model, _SHIFTED.pop, key, None)
    return _SHIFTED[key]


def _rigid_modes(model: FEModel, basis: np.ndarray) -> np.ndarray:
    """Exact rigid-body fields, mass-orthonormalized. With all six admitted: translations,
    then rotations about the CG's principal axes (each column a physical rigid motion)."""
    rf = model.rigid_body_fields()
    if basis.shape[1] == 6:
        mp = model.mass_properties()
        r = rf.copy()
        for a in range(3):  # rotation about the CG = rotation about the origin − (e_a × c)
            e = np.zeros(3)
            e[a] = 1.0
            r[:, 3 + a] -= rf[:, :3] @ np.cross(e, mp.cg)
        _, axes = np.linalg.eigh(mp.inertia_cg)
        r[:, 3:] = r[:, 3:] @ axes
    else:
        r = rf @ basis
    g = r.T @ (model.M @ r)
    L = np.linalg.cholesky(0.5 * (g + g.T))
    return np.linalg.solve(L, r.T).T


def zero_energy_threshold(model: FEModel, basis: np.ndarray, lam: np.ndarray) -> float:
    """|ω²| below which a mode counts as zero-energy.

    The exact rigid fields' Rayleigh quotients rᵀKr/rᵀMr measure how far the matrices' own
    precision (e.g. 10 printed digits in a Nastran punch) lifts the rigid modes off zero;
    a thousand times that, or round-off of the largest eigenvalue computed (`FREE_ZERO_RTOL`
    times it), or of the solve itself (ε times the largest K_ii / M_ii, a hundredfold),
    whichever is largest.

    Parameters
    ----------
    model : FEModel
        The model.
    basis : ndarray
        (6, n_adm) admissible rigid motions (`FEModel.admissible_rigid_motions`).
    lam : ndarray
        The eigenvalues ω² [rad²/s²] computed.

    Returns
    -------
    float
        Threshold on |ω²| [rad²/s²].
    """
    rf = model.rigid_body_fields() @ basis
    if rf.shape[1]:
        num = np.abs(np.einsum("ij,ij->j", rf, model.K @ rf))
        den = np.einsum("ij,ij->j", rf, model.M @ rf)
        rho = float(np.max(num / den))
    else:
        rho = 0.0
    # The solve's own round-off: of order ε times the pencil's largest eigenvalue, bounded
    # here by the largest K_ii / M_ii (a shell's drilling DOF, stiff and nearly massless).
    kd, md = model.K.diagonal(), model.M.diagonal()
    ratio = kd[md > 0] / md[md > 0]
    solve = 1e2 * np.finfo(float).eps * float(ratio.max()) if ratio.size else 0.0
    return max(1e3 * rho, FREE_ZERO_RTOL * float(np.max(np.abs(lam))), solve)


def free_free_path(model: FEModel, solver: str | None = None) -> str:
    """The sparse path of the free model's solves: ``solver`` resolved (`linsolve`), and for
    ``auto`` the iterative path where the factor would not fit in memory (and pyamg is
    there).

    Parameters
    ----------
    model : FEModel
        The free-free model.
    solver : str, optional
        Requested back end; None for the default (`linsolve.requested_solver`).

    Returns
    -------
    str
        ``pardiso``, ``superlu``, ``iterative`` or ``slepc``.
    """
    name = resolve_solver(solver, model.n_dof)
    if requested_solver(solver) == "auto" and have_pyamg() and not fits_in_memory(model.K, name):
        return "iterative"
    return name


_AMG: dict[int, tuple[float, spla.LinearOperator]] = {}


def amg_shifted(model: FEModel) -> tuple[float, spla.LinearOperator]:
    """(σ, a V-cycle of smoothed aggregation for the free model's K − σM, the rigid motions
    as its near-null space), made once per model and kept while the model lives.

    Parameters
    ----------
    model : FEModel
        The free-free model.

    Returns
    -------
    sigma : float
        The shift σ < 0 [rad²/s²].
    preconditioner : scipy.sparse.linalg.LinearOperator
        (n_dof, n_dof) approximation of (K − σM)⁻¹.
    """
    key = id(model)
    if key not in _AMG:
        sigma = _shift(model.K, model.M)
        basis, _ = model.admissible_rigid_motions()
        near_null = model.rigid_body_fields() @ basis if basis.shape[1] else np.ones(
            (model.n_dof, 1))
        _AMG[key] = (sigma, amg_preconditioner(model.K - sigma * model.M, near_null))
        weakref.finalize(model, _AMG.pop, key, None)
    return _AMG[key]


def shifted_preconditioner(model: FEModel):
    """(K − σM)⁻¹ of the free model, exact (its kept factorization) or approximate (a
    V-cycle, on the iterative path): what conjugate gradients on K take as preconditioner.

    Parameters
    ----------
    model : FEModel
        The free-free model.

    Returns
    -------
    apply : callable
        b ↦ z ≈ (K − σM)⁻¹ b for b of shape (n_dof,) (a factor's solve also takes (n_dof, k)).
    exact : bool
        True for the factorization, False for the V-cycle.
    """
    if free_free_path(model) == "iterative":
        return amg_shifted(model)[1].matvec, False
    return shifted_factorization(model)[1].solve, True


LOBPCG_RTOL = 1e-6  # relative residual ‖Kx − λMx‖ / (λ‖Mx‖) of the iterative modes
LOBPCG_MAXITER = 400


def iterative_eigen(model: FEModel, n_elastic: int) -> tuple[np.ndarray, np.ndarray]:
    """The lowest ``n_elastic`` elastic pairs of the free model by LOBPCG (Knyazev 2001),
    preconditioned by `amg_shifted`, in the M-orthogonal complement of the admissible rigid
    motions (the constraints), preceded by zeros and the rigid fields; a guard of extra
    vectors speeds convergence. The tolerance is relative to the eigenvalues, found by a
    short first pass.

    Parameters
    ----------
    model : FEModel
        The free-free model.
    n_elastic : int
        Elastic pairs wanted.

    Returns
    -------
    eigenvalues : ndarray
        (n_adm + n_elastic,) zeros for the rigid motions, then ω² [rad²/s²] ascending.
    shapes : ndarray
        (n_dof, n_adm + n_elastic): the admissible rigid fields (not mass-normalized), then
        the mass-normalized elastic shapes.
    """
    basis, _ = model.admissible_rigid_motions()
    R = model.rigid_body_fields() @ basis
    K, M = model.K.tocsr(), model.M.tocsr()
    _, P = amg_shifted(model)
    k = n_elastic + max(4, n_elastic // 4)
    X = np.random.default_rng(0).standard_normal((model.n_dof, k))
    Y = R if R.shape[1] else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the first pass stops short on purpose
        lam, X = spla.lobpcg(K, X, B=M, M=P, Y=Y, tol=1e-30, maxiter=8, largest=False)
    scale = float(np.max(np.abs(lam))) * float(np.min(np.linalg.norm(M @ X, axis=0)))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        lam, X = spla.lobpcg(K, X, B=M, M=P, Y=Y, tol=LOBPCG_RTOL * scale,
                             maxiter=LOBPCG_MAXITER, largest=False)
    order = np.argsort(lam)[:n_elastic]
    lam, X = lam[order], X[:, order]
    res = np.linalg.norm(K @ X - (M @ X) * lam, axis=0) / (
        np.abs(lam) * np.linalg.norm(M @ X, axis=0))
    if caught and np.max(res) > 10 * LOBPCG_RTOL:
        warnings.warn(f"iterative modes: LOBPCG stopped at a relative residual of "
                      f"{np.max(res):.1e} (asked {LOBPCG_RTOL:g}); the frequencies are good to "
                      f"about {np.max(res) ** 2:.0e}", stacklevel=3)
    X = X / np.sqrt(np.einsum("ij,ij->j", X, M @ X))
    return np.concatenate([np.zeros(R.shape[1]), lam]), np.hstack([R, X])


_FREE_FREE: dict[int, ModalResult] = {}


def known_free_free(model: FEModel, n_elastic: int) -> ModalResult | None:
    """The identified free-free modes of ``model`` found so far in this process, if they
    hold at least ``n_elastic`` elastic modes (the most found; their first modes agree with a
    solve for fewer to the solver's tolerance), or None: what a reduction and a report take
    instead of a second solve.

    Parameters
    ----------
    model : FEModel
        The model (looked up by identity).
    n_elastic : int
        Elastic modes needed.

    Returns
    -------
    ModalResult or None
        The kept identified free-free result (possibly with more modes), or None.
    """
    res = _FREE_FREE.get(id(model))
    return res if res is not None and res.shapes.shape[1] - res.n_rigid >= n_elastic else None


def _remember(model: FEModel, res: ModalResult) -> ModalResult:
    key = id(model)
    old = _FREE_FREE.get(key)
    if old is None:
        weakref.finalize(model, _FREE_FREE.pop, key, None)
    if old is None or res.shapes.shape[1] >= old.shapes.shape[1]:
        _FREE_FREE[key] = res
    return res


def free_free_modes(model: FEModel, n_elastic: int = 12, *, identify: bool = True,
                    solver: str | None = None) -> ModalResult:
    """Rigid-body modes plus the first ``n_elastic`` elastic modes of the unrestrained model
    (a sparse model through its kept factorization, `shifted_factorization`; ``solver``: the
    back end, `linsolve.resolve_solver`).

    Raises ModelError if the model has more zero-energy modes than rigid motions (a mechanism
    or an unconnected part: the message says which group the extra motion lives in), or fewer.

    Parameters
    ----------
    model : FEModel
        The unrestrained model (a DOF set admitting fewer than six rigid motions warns).
    n_elastic : int
        Elastic modes wanted.
    identify : bool
        Name the modes and align degenerate pairs (`fem.identify`), and keep the result for
        `known_free_free`; False labels them ``rigid``/``elastic`` only.
    solver : str, optional
        Sparse back end; None for the default (`free_free_path`).

    Returns
    -------
    ModalResult
        n_rigid zero eigenvalues and mass-orthonormal rigid fields (principal axes through
        the CG), then ``n_elastic`` elastic ω² [rad²/s²] and mass-normalized shapes.
    """
    basis, names = model.admissible_rigid_motions()
    n_r = basis.shape[1]
    if n_r < 6:
        warnings.warn(
            f"free-flying analysis of a constrained model: its DOF set admits only {n_r} of "
            f"the 6 rigid motions ({', '.join(names) or 'none'})",
            stacklevel=2,
        )
    n_want = n_r + n_elastic + 2
    path = "dense" if is_dense(model.n_dof, n_want) else free_free_path(model, solver)
    shifted = None
    if path == "iterative":
        lam, phi = iterative_eigen(model, n_want - n_r)
    elif path == "slepc":
        lam, phi = solve_eigen(model.K, model.M, n_want, solver="slepc")
    else:
        shifted = None if path == "dense" else shifted_factorization(model, solver=path)
        lam, phi = solve_eigen(model.K, model.M, n_want, shifted=shifted)
    zero = np.abs(lam) <= zero_energy_threshold(model, basis, lam)
    n_zero = int(zero.sum())
    if n_zero != n_r:
        if n_zero > n_r:
            where = _where_is_motion(model, phi[:, zero], basis)
            raise ModelError(
                f"{n_zero} zero-energy modes where the DOF set admits {n_r} rigid motions "
                f"({', '.join(names)}): the {n_zero - n_r} extra one(s) move {where} — "
                "a mechanism or a part that is not connected"
            )
        raise ModelError(
            f"only {n_zero} zero-energy modes where {n_r} rigid motions are admitted: "
            "K resists a rigid motion (grounded spring or inconsistent coordinates?)"
        )
    rigid = _rigid_modes(model, basis)
    elastic = phi[:, n_r : n_r + n_elastic]
    # Remove round-off rigid content from the elastic shapes (M-orthogonality to R).
    elastic = elastic - rigid @ (rigid.T @ (model.M @ elastic))
    elastic /= np.sqrt(np.einsum("ij,ij->j", elastic, model.M @ elastic))
    shapes = np.hstack([rigid, elastic])
    eig = np.concatenate([np.zeros(n_r), lam[n_r : n_r + n_elastic]])
    res = _finish(model, eig, shapes, n_r, "free-free", identify,
                  shifted[1].solver if shifted is not None else path)
    return _remember(model, res) if identify else res


def clamped_modes(
    model: FEModel, clamped: np.ndarray, n_modes: int = 12, *, label: str = "clamped",
    identify: bool = True,
) -> ModalResult:
    """Modes with the DOF where ``clamped`` (bool, n_dof) is True held at zero.

    Parameters
    ----------
    model : FEModel
        The model.
    clamped : ndarray
        (n_dof,) bool mask of the held DOF.
    n_modes : int
        Modes wanted.
    label : str
        What is analysed, for the result and messages.
    identify : bool
        Name the modes (`fem.identify`); False labels them ``elastic``.

    Returns
    -------
    ModalResult
        No rigid modes; ω² [rad²/s²] ascending and mass-normalized shapes over all n_dof
        DOF (zero on the clamped ones).

    Raises
    ------
    ModelError
        When every DOF is clamped or the clamped model still has a zero-energy mode.
    """
    clamped = np.asarray(clamped, dtype=bool)
    if clamped.shape != (model.n_dof,):
        raise ValueError(f"clamped mask has shape {clamped.shape}, expected ({model.n_dof},)")
    free = np.nonzero(~clamped)[0]
    if free.size == 0:
        raise ModelError(f"{label}: every DOF is clamped, nothing is left to vibrate")
    K = model.K[free][:, free]
    M = model.M[free][:, free]
    slepc = requested_solver() == "slepc"
    shifted = None if is_dense(free.size, n_modes) or slepc else shift_and_factor(
        K, M, what=f"K − σM of the {label} model")
    lam, phi_f = solve_eigen(K, M, n_modes, shifted=shifted)
    if lam[0] < -1e-6 * abs(lam[-1]) or abs(lam[0]) < ZERO_RTOL * abs(lam[-1]):
        raise ModelError(
            f"{label}: the clamped model still has a zero-energy mode (ω² = {lam[0]:.3e}); "
            "the clamp does not hold every part"
        )
    phi = np.zeros((model.n_dof, lam.size))
    phi[free] = phi_f
    path = "slepc" if slepc and not is_dense(free.size, n_modes) else "dense"
    return _finish(model, lam, phi, 0, label, identify,
                   path if shifted is None else shifted[1].solver)


def fin_root_dofs(model: FEModel, fin: str) -> np.ndarray:
    """Mask of the DOF free in a root-clamped analysis of ``fin``: that fin's own nodes,
    less any it shares with the body (its root, if the model shares root nodes).

    Parameters
    ----------
    model : FEModel
        The model.
    fin : str
        Fin group name (``fin-1``, …).

    Returns
    -------
    ndarray
        (n_dof,) bool mask, True on the fin's free DOF.
    """
    if fin not in model.groups:
        raise ModelError(f"no fin group {fin!r}; groups are {sorted(model.groups)}")
    nodes = model.groups[fin]
    if "body" in model.groups:
        nodes = nodes[~np.isin(nodes, model.groups["body"])]
    return model.dof_mask(nodes)


def fin_root_clamped_modes(
    model: FEModel, n_modes: int = 6, *, identify: bool = True
) -> dict[str, ModalResult]:
    """For each fin group, modes of that fin clamped at its root (the rest of the vehicle held).

    Root clamping is realised by holding every DOF outside the fin: the fin's root is tied
    to the body (rigid links in the mesher), so a held body is a clamped root.

    Parameters
    ----------
    model : FEModel
        The model, with fin groups ``fin-1``, ….
    n_modes : int
        Modes wanted per fin.
    identify : bool
        Name the modes (`fem.identify`).

    Returns
    -------
    dict of str to ModalResult
        Fin group name → its root-clamped modes (shapes over the whole model's DOF).
    """
    fins = model.fin_groups
    if not fins:
        raise ModelError("the model has no fin groups (fin-1, fin-2, …) to clamp at the root")
    return {
        fin: clamped_modes(
            model, ~fin_root_dofs(model, fin), n_modes, label=f"{fin} root clamped",
            identify=identify,
        )
        for fin in fins
    }


def compute_modes(model, clamp: str | None, n: int):
    """Free-free modes, or modes with the named DOF set clamped (``fin-roots``: each fin's
    root-clamped modes, their spectra merged lowest first).

    Parameters
    ----------
    model : FEModel
        The model.
    clamp : str or None
        None for the free-free modes, ``fin-roots`` for every fin clamped at its root.
    n : int
        Elastic modes wanted (free-free), or modes per fin (the merged list is cut to ``n``).

    Returns
    -------
    ModalResult
        The modes: ω² [rad²/s²], mass-normalized shapes, identified kinds and fins.
    """
    if clamp is None:
        return free_free_modes(model, n)
    if clamp != "fin-roots":
        raise ParameterError("clamp", f"unknown DOF set {clamp!r}; expected 'fin-roots'")
    per_fin = fin_root_clamped_modes(model, n)
    # The root-clamped fins are uncoupled: merge their spectra, lowest first.
    entries = [
        (res.eigenvalues[j], res.shapes[:, j], res.kinds[j], res.fins[j])
        for res in per_fin.values() for j in range(res.eigenvalues.size)
    ]
    entries.sort(key=lambda e: e[0])
    # Identical fins give equal frequencies to round-off: list each such cluster in fin order.
    clusters: list[list] = []
    for e in entries:
        if clusters and abs(e[0] - clusters[-1][0][0]) <= 1e-7 * abs(e[0]):
            clusters[-1].append(e)
        else:
            clusters.append([e])
    entries = [e for c in clusters for e in sorted(c, key=lambda e: e[3] or 0)][:n]
    return ModalResult(
        eigenvalues=np.array([e[0] for e in entries]),
        shapes=np.column_stack([e[1] for e in entries]),
        n_rigid=0, kinds=tuple(e[2] for e in entries), fins=tuple(e[3] for e in entries),
        label="fin-root clamped", solver=next(iter(per_fin.values())).solver,
    )


def _finish(model, eig, shapes, n_r, label, identify, solver) -> ModalResult:
    from .identify import align_degenerate, identify_modes

    if identify:
        shapes = align_degenerate(model, eig, shapes, n_r)
        kinds, fins = identify_modes(model, shapes, n_r)
    else:
        kinds = ("rigid",) * n_r + ("elastic",) * (shapes.shape[1] - n_r)
        fins = (None,) * shapes.shape[1]
    return ModalResult(
        eigenvalues=np.asarray(eig), shapes=shapes, n_rigid=n_r, kinds=tuple(kinds),
        fins=tuple(fins), label=label, solver=solver,
    )


def _where_is_motion(model: FEModel, phi: np.ndarray, basis: np.ndarray) -> str:
    """Group(s) holding the kinetic energy of the zero-energy motion beyond the rigid ones."""
    rf = model.rigid_body_fields() @ basis
    # Project the rigid fields out of the zero space, M-orthogonally.
    g = rf.T @ (model.M @ rf)
    extra = phi - rf @ np.linalg.solve(g, rf.T @ (model.M @ phi))
    energy = np.sum(extra * (model.M @ extra), axis=1)
    node_energy = np.zeros(model.n_nodes)
    np.add.at(node_energy, model.dof_node_index, energy)
    total = node_energy.sum()
    if not total > 0:
        return "no identifiable part"
    shares = {
        g: node_energy[np.isin(model.node_ids, nodes)].sum() / total
        for g, nodes in model.groups.items()
    }
    top = [f"{g} ({100 * s:.0f} %)" for g, s in sorted(shares.items(), key=lambda x: -x[1])
           if s > 0.05]
    if top:
        return ", ".join(top[:3])
    hot = model.node_ids[np.argsort(node_energy)[::-1][:5]]
    return f"nodes {hot.tolist()}"


__all__ = ["DENSE_LIMIT", "FREE_ZERO_RTOL", "LOBPCG_MAXITER", "LOBPCG_RTOL", "ModalResult",
           "PROGRESS_FROM", "ZERO_RTOL", "amg_shifted", "clamped_modes", "compute_modes",
           "fin_root_clamped_modes", "fin_root_dofs", "free_free_modes", "free_free_path",
           "is_dense", "iterative_eigen", "known_free_free", "shift_and_factor",
           "shifted_factorization", "shifted_preconditioner", "solve_eigen",
           "zero_energy_threshold"]
