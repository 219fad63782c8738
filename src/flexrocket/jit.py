"""The compiled paths' switch and decorators (numba, the ``fast`` extra), shared by every layer.

``FLEXROCKET_NO_JIT`` set to anything but empty, ``0``, ``false`` or ``no`` asks for the NumPy
paths; ``HAVE_NUMBA`` says whether numba could be imported. `njit` and `njit_inlined` compile a
kernel (identity without numba: the plain-Python functions are then never dispatched to).
numba's on-disk cache keys each function on its own file's time stamp, so a kernel that calls
another module's kernel would keep that one's old machine code after it is edited:
`prepare_kernel_cache` (called once, before the first kernel is dispatched: `aero.kernels.pack`)
removes every kernel module's cache when any of their sources changed. Importing this module
has no side effects.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Mapping
from pathlib import Path

try:
    import numba
except ImportError:  # optional dependency: the numpy paths are used instead
    numba = None

HAVE_NUMBA = numba is not None

# The modules whose functions are compiled and call each other (paths from the package root).
KERNEL_SOURCES = ("aero/kernels.py", "flexbody/compiled.py", "dynamics/kernel.py",
                  "dynamics/etd_kernel.py", "dynamics/segment_kernel.py")
_prepared = False


def jit_disabled(environ: Mapping[str, str]) -> bool:
    """Whether ``FLEXROCKET_NO_JIT`` in ``environ`` asks for the NumPy paths.

    Parameters
    ----------
    environ : mapping of str to str
        The environment to read, usually ``os.environ``.

    Returns
    -------
    bool
        True when the variable is set to anything but empty, ``0``, ``false`` or ``no`` (case
        and surrounding blanks ignored).
    """
    return environ.get("FLEXROCKET_NO_JIT", "").strip().lower() not in ("", "0", "false", "no")


def njit(fn):
    """``numba.njit`` (cached, strict IEEE, numpy's division semantics); identity without
    numba.

    Parameters
    ----------
    fn : callable
        The kernel function to compile.

    Returns
    -------
    callable
        The numba dispatcher (compiled lazily on first call), or ``fn`` itself without numba.
    """
    if numba is None:
        return fn
    return numba.njit(cache=True, fastmath=False, error_model="numpy")(fn)


def njit_inlined(fn):
    """`njit`, and inlined into its compiled callers at numba's IR level (still callable
    from Python). For thin wrappers and functions with one call site: numba compiles every
    compiled function into a library of its own and optimizes and generates the machine code
    of all its callees again inside it, so each such level costs a copy of the whole tree
    below it. Inlining `kernel.loads`, `kernel.load_jacobian`, `kernel.mass_matrix_term`,
    `etd_kernel._f`, `_reuse` and `_diag_real` takes the ascent's first compilation from
    69–79 s to 53–54 s here (`benchmarks/bench_demo.py`), with the same machine code speed;
    inlining functions called from several places (`environment_state`, `inertia_terms`,
    `external_loads`) makes it longer instead (their bodies are then compiled once per call).

    Parameters
    ----------
    fn : callable
        The kernel function to compile.

    Returns
    -------
    callable
        The numba dispatcher with ``inline="always"``, or ``fn`` itself without numba.
    """
    if numba is None:
        return fn
    return numba.njit(cache=True, fastmath=False, error_model="numpy", inline="always")(fn)


def refresh_kernel_cache(root: Path | None = None) -> bool:
    """Remove every kernel module's numba cache files when any kernel source changed since
    they were written (one stamp over all of them); True when it removed them. Errors (a
    read-only installation) leave the cache alone: numba then compiles in memory.

    Parameters
    ----------
    root : pathlib.Path, optional
        The package root that `KERNEL_SOURCES` are relative to; None for this installed
        package's directory.

    Returns
    -------
    bool
        True when the sources' SHA-256 stamp (``aero/__pycache__/kernel-sources.sha256``) was
        missing or stale, so the cache files were removed and the stamp rewritten; False when
        it was current or on an OSError.
    """
    root = root or Path(__file__).resolve().parent
    try:
        digest = hashlib.sha256()
        for rel in KERNEL_SOURCES:
            digest.update((root / rel).read_bytes())
        stamp = root / "aero" / "__pycache__" / "kernel-sources.sha256"
        if stamp.exists() and stamp.read_text().strip() == digest.hexdigest():
            return False
        for rel in KERNEL_SOURCES:
            src = root / rel
            for f in (src.parent / "__pycache__").glob(f"{src.stem}.*.nb[ic]"):
                f.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        tmp = stamp.with_name(f"{stamp.name}.{os.getpid()}.tmp")
        tmp.write_text(digest.hexdigest())
        os.replace(tmp, stamp)
        return True
    except OSError:
        return False


def prepare_kernel_cache() -> None:
    """`refresh_kernel_cache` once per process, with numba (module docstring)."""
    global _prepared
    if not _prepared and HAVE_NUMBA:
        refresh_kernel_cache()
    _prepared = True


__all__ = ["HAVE_NUMBA", "KERNEL_SOURCES", "jit_disabled", "njit", "njit_inlined",
           "prepare_kernel_cache", "refresh_kernel_cache"]
