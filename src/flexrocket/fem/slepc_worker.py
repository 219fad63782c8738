"""The SLEPc eigen-solve, run under MPI by `fem.slepc` (``mpiexec -n N python
slepc_worker.py FOLDER``): the lowest pairs of K φ = λ M φ by SLEPc's Krylov–Schur with
shift-and-invert about σ (K − σM factored by MUMPS, distributed over the ranks).

It imports only NumPy, petsc4py and slepc4py, so that it runs in whichever Python has
PETSc and SLEPc (Debian's ``python3-slepc4py`` beside a virtual environment, say), not
necessarily flexrocket's. It reads ``FOLDER/spec.json`` (``n``, ``nev``, ``sigma``, ``tol``,
``max_it``) and the CSR arrays ``K_indptr.npy``, ``K_indices.npy``, ``K_data.npy`` (and
``M_…``), each rank only its own rows (memory-mapped); rank 0 writes ``lambda.npy`` and
``phi.npy`` (n × nev, columns in the order found) through a temporary name, and
``info.json`` (converged count, iterations, the MPI size, the factorization package). Every
restart prints ``converged K`` on standard output, which the caller turns into progress.
"""

from __future__ import annotations

import json
import os
import sys


def _local_csr(folder: str, name: str, start: int, stop: int, int_type, scalar_type):
    import numpy as np

    indptr = np.load(os.path.join(folder, f"{name}_indptr.npy"), mmap_mode="r")
    indices = np.load(os.path.join(folder, f"{name}_indices.npy"), mmap_mode="r")
    data = np.load(os.path.join(folder, f"{name}_data.npy"), mmap_mode="r")
    lo, hi = int(indptr[start]), int(indptr[stop])
    ip = np.asarray(indptr[start:stop + 1], dtype=np.int64) - lo
    return (ip.astype(int_type), np.asarray(indices[lo:hi], dtype=int_type),
            np.asarray(data[lo:hi], dtype=scalar_type))


def main(folder: str) -> int:
    """Run the eigen-solve on this MPI rank (module docstring).

    Parameters
    ----------
    folder : str
        The exchange folder holding ``spec.json`` and the CSR arrays; rank 0 writes
        ``lambda.npy``, ``phi.npy`` and ``info.json`` into it.

    Returns
    -------
    int
        Process exit code, 0.
    """
    import numpy as np
    import petsc4py

    petsc4py.init(sys.argv[:1])
    from petsc4py import PETSc
    from slepc4py import SLEPc

    comm = PETSc.COMM_WORLD
    with open(os.path.join(folder, "spec.json"), encoding="utf-8") as fh:
        spec = json.load(fh)
    n, nev, sigma = int(spec["n"]), int(spec["nev"]), float(spec["sigma"])
    layout = PETSc.Vec().createMPI(n, comm=comm)
    start, stop = layout.getOwnershipRange()
    mats = []
    for name in ("K", "M"):
        csr = _local_csr(folder, name, start, stop, PETSc.IntType, PETSc.ScalarType)
        A = PETSc.Mat().createAIJ(size=((stop - start, n), (stop - start, n)), csr=csr,
                                  comm=comm)
        A.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        A.assemble()
        mats.append(A)
    K, M = mats

    eps = SLEPc.EPS().create(comm)
    eps.setOperators(K, M)
    eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
    eps.setType(SLEPc.EPS.Type.KRYLOVSCHUR)
    eps.setDimensions(nev=nev)
    eps.setTarget(sigma)
    eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
    eps.setTolerances(float(spec["tol"]), int(spec["max_it"]))
    st = eps.getST()
    st.setType(SLEPc.ST.Type.SINVERT)
    st.setShift(sigma)
    ksp = st.getKSP()
    ksp.setType(PETSc.KSP.Type.PREONLY)
    pc = ksp.getPC()
    package = spec.get("factor_package", "mumps")
    pc.setType(PETSc.PC.Type.CHOLESKY if package == "mumps" else PETSc.PC.Type.LU)
    pc.setFactorSolverType(package)
    rank = comm.getRank()

    def monitor(eps_, its, nconv, eig, err):
        if rank == 0:
            print(f"converged {nconv}", flush=True)

    eps.setMonitor(monitor)
    eps.setFromOptions()
    eps.solve()
    nconv = eps.getConverged()
    count = min(nconv, nev)
    vr = K.createVecRight()
    scatter, whole = PETSc.Scatter.toZero(vr)
    lam = np.zeros(count)
    phi = np.zeros((n, count)) if rank == 0 else None
    for i in range(count):
        lam[i] = eps.getEigenpair(i, vr).real
        scatter.scatter(vr, whole, addv=PETSc.InsertMode.INSERT_VALUES,
                        mode=PETSc.ScatterMode.FORWARD)
        if rank == 0:
            phi[:, i] = whole.getArray()
    if rank == 0:
        for name, arr in (("lambda", lam), ("phi", phi)):
            tmp = os.path.join(folder, f"{name}.tmp.npy")
            np.save(tmp, arr)
            os.replace(tmp, os.path.join(folder, f"{name}.npy"))
        info = {"converged": int(nconv), "iterations": int(eps.getIterationNumber()),
                "ranks": int(comm.getSize()), "package": package,
                "petsc": ".".join(map(str, PETSc.Sys.getVersion())),
                "slepc": ".".join(map(str, SLEPc.Sys.getVersion()))}
        with open(os.path.join(folder, "info.json"), "w", encoding="utf-8") as fh:
            json.dump(info, fh)
    return 0


__all__ = ["main"]

if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
