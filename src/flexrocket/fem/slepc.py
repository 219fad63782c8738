"""The SLEPc/PETSc back end of the sparse eigen-solve (``solver="slepc"``), on MPI ranks.

For models whose factorization is better spread over processes, or machines: the lowest
pairs of K φ = λ M φ by SLEPc's Krylov–Schur with shift-and-invert about the same small
negative σ as the other paths (`modal`), K − σM factored by MUMPS's distributed Cholesky.
The solve runs in a separate ``mpiexec -n RANKS PYTHON slepc_worker.py`` (`fem.slepc_worker`),
because PETSc's Python bindings are built against their own NumPy (Debian's
``python3-slepc4py`` for the system Python, for example) and need not import in
flexrocket's environment. K and M go to the worker as CSR ``.npy`` arrays in a temporary
folder, which each rank maps and reads only its own rows of; the eigenpairs come back the same
way. The frequencies agree with the SuperLU path to 1e-8 (`tests/test_slepc.py`).

Where it is found:

- the interpreter: ``FLEXROCKET_SLEPC_PYTHON``, else flexrocket's own Python, else the
  system's ``python3``, the first that imports ``petsc4py`` and ``slepc4py`` (with
  ``PETSC_DIR``/``SLEPC_DIR`` as set, else Debian's ``/usr/lib/petscdir/…`` and
  ``/usr/lib/slepcdir/…`` real-scalar builds);
- the launcher: ``FLEXROCKET_MPIEXEC``, else ``mpiexec`` or ``mpirun`` on the path;
- the ranks: ``FLEXROCKET_MPI_RANKS``, else the cores this process may use.

`unavailable_reason` says what is missing; nothing here is imported by the default paths.
"""

from __future__ import annotations

import functools
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from ..errors import ModelError, ParameterError

WORKER = Path(__file__).with_name("slepc_worker.py")
ENV_PYTHON = "FLEXROCKET_SLEPC_PYTHON"
ENV_MPIEXEC = "FLEXROCKET_MPIEXEC"
ENV_RANKS = "FLEXROCKET_MPI_RANKS"
TOLERANCE = 1e-12  # SLEPc's relative residual of each pair (ARPACK's tol on the other paths)
MAX_ITERATIONS = 1000  # Krylov–Schur restarts
_PROBE = "import numpy, petsc4py, slepc4py; from petsc4py import PETSc; from slepc4py import SLEPc"


@dataclass(frozen=True)
class SlepcRuntime:
    """How the worker is started: the ``python`` that has petsc4py and slepc4py, the MPI
    ``mpiexec``, and the environment ``env`` it needs beside the caller's."""

    python: str
    mpiexec: str
    env: dict


def _debian_dirs() -> dict[str, str]:
    """PETSC_DIR and SLEPC_DIR of Debian's real-scalar builds, where installed and not set."""
    out = {}
    for var, pattern in (("PETSC_DIR", "/usr/lib/petscdir/petsc*/*-real"),
                         ("SLEPC_DIR", "/usr/lib/slepcdir/slepc*/*-real")):
        found = sorted(glob.glob(pattern))
        if not os.environ.get(var) and found:
            out[var] = found[-1]
    return out


def _mpi_env() -> dict[str, str]:
    """Open MPI refuses root without these two (a container's usual user), and more ranks
    than cores without the third; other MPIs ignore them."""
    env = {"OMPI_MCA_rmaps_base_oversubscribe": "1"}
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return env


def _imports_slepc(python: str, env: dict) -> bool:
    try:
        done = subprocess.run([python, "-c", _PROBE], env={**os.environ, **env},
                              capture_output=True, timeout=120, check=False)
    except (OSError, subprocess.SubprocessError):
        return False
    return done.returncode == 0


@functools.cache
def _find() -> tuple[SlepcRuntime | None, str]:
    mpiexec = os.environ.get(ENV_MPIEXEC) or shutil.which("mpiexec") or shutil.which("mpirun")
    if not mpiexec:
        return None, "no MPI launcher (mpiexec or mpirun) on the path; set FLEXROCKET_MPIEXEC"
    given = os.environ.get(ENV_PYTHON)
    candidates = [given] if given else list(dict.fromkeys(
        p for p in (sys.executable, shutil.which("python3"), "/usr/bin/python3") if p))
    env = {**_debian_dirs(), **_mpi_env()}
    for python in candidates:
        if _imports_slepc(python, env):
            return SlepcRuntime(python, mpiexec, env), ""
    where = f"{ENV_PYTHON}={given}" if given else ", ".join(candidates)
    return None, (f"no Python with petsc4py and slepc4py ({where}): install Debian's "
                  "python3-slepc4py, or pip install petsc4py slepc4py, and set "
                  f"{ENV_PYTHON} to that interpreter")


def runtime() -> SlepcRuntime:
    """The `SlepcRuntime` found (module docstring); ModelError saying what is missing.

    Returns
    -------
    SlepcRuntime
        The interpreter, launcher and environment (looked up once per process).

    Raises
    ------
    ModelError
        When no MPI launcher or no Python with petsc4py and slepc4py is found.
    """
    found, why = _find()
    if found is None:
        raise ModelError(f"the slepc solver is not available: {why}")
    return found


def unavailable_reason() -> str | None:
    """None where the SLEPc back end can run, else what is missing.

    Returns
    -------
    str or None
        The reason (and how to fix it), or None.
    """
    return _find()[1] or None


def default_ranks() -> int:
    """``FLEXROCKET_MPI_RANKS``, else the cores this process may use.

    Returns
    -------
    int
        MPI ranks, ≥ 1.

    Raises
    ------
    ParameterError
        When ``FLEXROCKET_MPI_RANKS`` is not an integer ≥ 1.
    """
    text = os.environ.get(ENV_RANKS, "").strip()
    if text:
        try:
            ranks = int(text)
        except ValueError:
            raise ParameterError(ENV_RANKS, f"expected a number of MPI ranks, got {text!r}") \
                from None
        if ranks < 1:
            raise ParameterError(ENV_RANKS, f"expected at least 1 rank, got {ranks}")
        return ranks
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


def _write_csr(folder: Path, name: str, A: sp.spmatrix) -> None:
    A = sp.csr_matrix(A, dtype=float)
    A.sort_indices()
    np.save(folder / f"{name}_indptr.npy", A.indptr.astype(np.int64))
    np.save(folder / f"{name}_indices.npy", A.indices.astype(np.int32))
    np.save(folder / f"{name}_data.npy", A.data)


def slepc_eigen(K: sp.spmatrix, M: sp.spmatrix, n: int, sigma: float, *,
                ranks: int | None = None, progress: bool = False
                ) -> tuple[np.ndarray, np.ndarray, dict]:
    """The ``n`` eigenpairs of K φ = λ M φ nearest ``sigma`` (below the spectrum: the lowest),
    by SLEPc on ``ranks`` MPI ranks (`default_ranks`): (λ ascending, φ (n_dof × n) not yet
    normalized, the worker's info: converged count, iterations, ranks, versions).

    Parameters
    ----------
    K, M : scipy.sparse.spmatrix
        (n_dof, n_dof) symmetric stiffness and mass matrices.
    n : int
        Eigenpairs wanted.
    sigma : float
        Shift-and-invert target σ, below the lowest eigenvalue (units of λ, [rad²/s²]).
    ranks : int, optional
        MPI ranks; None for `default_ranks`.
    progress : bool
        Show a progress bar of the pairs converged on standard error.

    Returns
    -------
    eigenvalues : ndarray
        (n,) λ = ω² ascending.
    shapes : ndarray
        (n_dof, n) eigenvectors in the same order, not normalized.
    info : dict
        The worker's ``info.json``: ``converged``, ``iterations``, ``ranks``, ``package``,
        ``petsc`` and ``slepc`` versions.

    Raises
    ------
    ModelError
        When SLEPc is not available, the worker fails, or fewer than ``n`` pairs converge.
    """
    rt = runtime()
    ranks = default_ranks() if ranks is None else int(ranks)
    n_dof = K.shape[0]
    with tempfile.TemporaryDirectory(prefix="flexrocket-slepc-") as tmp:
        folder = Path(tmp)
        _write_csr(folder, "K", K)
        _write_csr(folder, "M", M)
        (folder / "spec.json").write_text(json.dumps({
            "n": n_dof, "nev": int(n), "sigma": float(sigma), "tol": TOLERANCE,
            "max_it": MAX_ITERATIONS}), encoding="utf-8")
        cmd = [rt.mpiexec, "-n", str(ranks), rt.python, str(WORKER), str(folder)]
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=n, desc=f"{n} modes (SLEPc, {ranks} MPI ranks, {n_dof} DOF)",
                       unit="pair", file=sys.stderr, leave=False)
        log = folder / "stderr.txt"
        try:
            with open(log, "w", encoding="utf-8") as err_file:
                proc = subprocess.Popen(cmd, env={**os.environ, **rt.env},
                                        stdout=subprocess.PIPE, stderr=err_file, text=True)
                for line in proc.stdout:
                    if bar is not None and line.startswith("converged "):
                        bar.n = min(n, int(line.split()[1]))
                        bar.refresh()
                code = proc.wait()
        finally:
            if bar is not None:
                bar.close()
        err = log.read_text(encoding="utf-8", errors="replace")
        if code != 0 or not (folder / "phi.npy").exists():
            tail = "\n".join(err.strip().splitlines()[-8:])
            raise ModelError(f"the SLEPc eigen-solve failed ({' '.join(cmd[:4])} … exit "
                             f"{code}):\n{tail}")
        lam = np.load(folder / "lambda.npy")
        phi = np.load(folder / "phi.npy")
        info = json.loads((folder / "info.json").read_text(encoding="utf-8"))
    if lam.size < n:
        raise ModelError(f"SLEPc converged {lam.size} of the {n} eigenpairs asked for in "
                         f"{info['iterations']} restarts")
    order = np.argsort(lam)
    return lam[order], phi[:, order], info


__all__ = ["ENV_MPIEXEC", "ENV_PYTHON", "ENV_RANKS", "MAX_ITERATIONS", "SlepcRuntime",
           "TOLERANCE", "WORKER", "default_ranks", "runtime", "slepc_eigen",
           "unavailable_reason"]
