"""One executor interface for independent cases (DESIGN §11): serial, local processes, or a Dask
distributed cluster.

``get_executor(spec)`` takes ``serial``, ``processes`` (or ``processes:N``), ``dask-local``
(``dask-local:N``: a `LocalCluster` of N single-threaded workers, started and stopped with the
executor) or ``dask://HOST:PORT`` (a running scheduler). Every executor's
``map_unordered(fn, items)`` yields ``(index, result)`` as each item finishes, so a caller can
record results as they come; the results do not depend on which executor ran them (the same
function on the same arguments). Dask is the optional extra ``dask``.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator

from .errors import ConfigError, ParameterError


class SerialExecutor:
    name = "serial"
    workers = 1

    def map_unordered(self, fn: Callable, items: Iterable) -> Iterator[tuple[int, object]]:
        """``fn`` on each item, in this process, in order.

        Parameters
        ----------
        fn : callable
            One-argument function.
        items : iterable
            Its arguments.

        Yields
        ------
        index : int
            The item's position in ``items``.
        result : object
            ``fn(item)``.
        """
        for i, item in enumerate(items):
            yield i, fn(item)

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


# The BLAS/OpenMP pools of a worker process: one thread each, as Dask's nanny sets them. A
# worker per core that also runs a BLAS pool per core oversubscribes the cores (measured on
# the 40 × 40 sweep, 2 cores: its rows 1.6 × faster than serial with the pools, 1.9 × without).
WORKER_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


class ProcessExecutor(SerialExecutor):
    """Local worker processes (`concurrent.futures`, spawned, one per core by default), each
    with single-threaded BLAS (`WORKER_THREAD_VARS`, unless the environment sets them)."""

    name = "processes"

    def __init__(self, workers: int | None = None):
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        self.workers = workers or os.cpu_count() or 1
        self._pool = ProcessPoolExecutor(max_workers=self.workers,
                                         mp_context=mp.get_context("spawn"))
        # Spawn every worker now, under the single-thread settings (a spawned process takes
        # its environment at start; the pool starts one per submission while none is idle).
        unset = [k for k in WORKER_THREAD_VARS if k not in os.environ]
        os.environ.update({k: "1" for k in unset})
        try:
            for f in [self._pool.submit(os.getpid) for _ in range(self.workers)]:
                f.result()
        finally:
            for k in unset:
                os.environ.pop(k, None)

    def map_unordered(self, fn, items):
        """``fn`` on each item in the worker processes, yielded as each finishes.

        Parameters
        ----------
        fn : callable
            One-argument function, picklable (module level).
        items : iterable
            Its arguments, picklable; all submitted at once.

        Yields
        ------
        index : int
            The item's position in ``items``.
        result : object
            ``fn(item)``; a worker's exception is raised here.
        """
        from concurrent.futures import as_completed

        futures = {self._pool.submit(fn, item): i for i, item in enumerate(items)}
        try:
            for fut in as_completed(futures):
                yield futures[fut], fut.result()
        finally:
            for fut in futures:
                fut.cancel()

    def close(self) -> None:
        self._pool.shutdown(cancel_futures=True)


# A local cluster's workers as the runs need them: without the statistical profiler (it
# samples the running task's stack every 10 ms, holding the GIL) and with glibc's own malloc
# trim threshold (Dask's 64 KiB hands the flights' short-lived arrays back to the kernel and
# maps them again: page faults). Measured: tasks ~20 % slower in the workers than in spawned
# processes before, ~5 % after (benchmarks/bench_montecarlo.py).
LOCAL_WORKER_CONFIG = {"distributed.worker.profile.enabled": False,
                       "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}


def _scatter_shared(client, items: list) -> list:
    """Tuple items with an element that is the same object in every one (a sweep's context:
    the vehicle and the thickness basis, ~0.7 MB) get it as one future broadcast to every
    worker: otherwise each task's arguments carry their own copy through the scheduler (120
    copies for a 40 × 40 sweep). Dask replaces a future inside a task's tuple argument by its
    value on the worker."""
    if len(items) < 2 or not all(isinstance(it, tuple) and it for it in items):
        return items
    width = min(len(it) for it in items)
    plain = (int, float, complex, str, bytes, bool, type(None))
    shared = [k for k in range(width)
              if not isinstance(items[0][k], plain)
              and all(it[k] is items[0][k] for it in items[1:])]
    if not shared:
        return items
    futures = {k: client.scatter(items[0][k], broadcast=True, hash=False) for k in shared}
    return [tuple(futures.get(k, x) for k, x in enumerate(it)) for it in items]


class DaskExecutor(SerialExecutor):
    """A Dask distributed cluster: at ``address``, or a `LocalCluster` of ``workers``."""

    name = "dask"

    def __init__(self, address: str | None = None, workers: int | None = None):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise ConfigError("the dask executor needs dask.distributed: "
                              "pip install 'flexrocket[dask]'") from None
        self._cluster = None
        if address is None:
            import dask

            self.workers = workers or os.cpu_count() or 1
            with dask.config.set(LOCAL_WORKER_CONFIG):  # no dashboard either
                self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                             processes=True, dashboard_address=None)
            self._client = Client(self._cluster)
        else:
            try:
                self._client = Client(address, timeout=10)
            except OSError as exc:
                raise ParameterError("executor", f"cannot reach the Dask scheduler at {address} "
                                  f"({exc})") from None
            self.workers = max(1, len(self._client.scheduler_info().get("workers", {})))

    def map_unordered(self, fn, items):
        """``fn`` on each item on the cluster, yielded as each finishes.

        Parameters
        ----------
        fn : callable
            One-argument function, picklable (module level).
        items : iterable
            Its arguments; all submitted at once (``pure=False``: each runs).

        Yields
        ------
        index : int
            The item's position in ``items``.
        result : object
            ``fn(item)``; a task's exception is raised here.
        """
        from dask.distributed import as_completed

        items = _scatter_shared(self._client, list(items))
        futures = [self._client.submit(fn, item, pure=False) for item in items]
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for fut in as_completed(futures):
                yield index[fut.key], fut.result()
        finally:
            for fut in futures:
                fut.cancel()

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def get_executor(spec: str | None = "serial"):
    """The executor named by ``spec`` (module docstring).

    Parameters
    ----------
    spec : str, optional
        ``serial``, ``processes[:N]``, ``dask-local[:N]`` or ``dask://HOST:PORT`` (also
        ``tcp://HOST:PORT``); None: serial. N: worker count (default one per core).

    Returns
    -------
    SerialExecutor or ProcessExecutor or DaskExecutor
        A context manager (closed on exit) with ``map_unordered`` and ``workers``.

    Raises
    ------
    ParameterError
        For an unknown spec, a bad worker count or an unreachable scheduler.
    ConfigError
        For a Dask spec without dask.distributed installed.
    """
    spec = (spec or "serial").strip()
    kind, _, arg = spec.partition(":")
    try:
        n = int(arg) if arg and kind in ("processes", "dask-local") else None
    except ValueError:
        raise ParameterError("executor", f"expected a worker count after ':', got {spec!r}") \
            from None
    if kind == "serial":
        return SerialExecutor()
    if kind == "processes":
        return ProcessExecutor(n)
    if kind == "dask-local":
        return DaskExecutor(None, n)
    if spec.startswith("dask://") or spec.startswith("tcp://"):
        return DaskExecutor(spec.replace("dask://", "tcp://"))
    raise ParameterError("executor", f"expected serial, processes[:N], dask-local[:N] or "
                      f"dask://HOST:PORT, got {spec!r}")


__all__ = ["DaskExecutor", "ProcessExecutor", "SerialExecutor", "get_executor"]
