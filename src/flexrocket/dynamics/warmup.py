"""The first compilation of the flight kernels, shared with the second core.

On a cold numba cache the first flight of a process compiles the right-hand side ``rhs`` with
its three large callees (``environment_state``, ``external_loads``, ``inertia_terms``: 3, 6
and 7 s on the development machine, ``rhs`` itself 8 s), then three entry points that each
generate that tree again inside themselves (`jit.njit_inlined`): ``step``, ``linearize``
and, for the stability analysis, ``minimal_jacobian_at_rest`` (13, 14 and 9 s). Compilation is
single-threaded; with two cores, half of it can run elsewhere. When the first compiled
`Simulator` of a process is built, `start` forks a child process and the two share the work
through numba's on-disk cache:

==============================================  ===========================================
parent                                          child
==============================================  ===========================================
``environment_state``, ``external_loads``       ``inertia_terms``
``rhs`` (loads the child's ``inertia_terms``)   waits for ``rhs`` (loads it)
``step``, before the first step                 ``linearize``, ``minimal_jacobian_at_rest``
==============================================  ===========================================

Where one side reaches what the other is compiling at that moment, it waits for the report
that it is cached (`wait`), and numba then loads it instead of compiling it a second time;
what the child has not begun, the parent compiles itself.

Nothing depends on the child: if it fails, is killed or never starts, ``wait`` returns and the
parent compiles what it needs, as it would without it. The child runs only where ``fork``
exists (Linux, macOS), only with at least two usable cores, only when those entry points are
not compiled in this process yet, and not when ``FLEXROCKET_NO_BACKGROUND_COMPILE`` is set (to
anything but empty, ``0``, ``false`` or ``no``). A parent that exits first stops it; numba's
cache writes each file by temporary file and rename, so a stopped child leaves no half-written
entry.
"""

from __future__ import annotations

import atexit
import os
import select
import signal
import time
import warnings

import numpy as np

from ..jit import jit_disabled

# What the child compiles, in this order; the parent waits for the first before ``rhs``, for
# the second before its first linearization, for the third before a stability analysis.
CHILD_SHARE = ("inertia_terms", "linearize", "minimal_jacobian_at_rest")
WAIT_LIMIT_S = 240.0  # a side silent for this long is taken as hung (the longest item: ~15 s)
_ENV = "FLEXROCKET_NO_BACKGROUND_COMPILE"


class _Reports:
    """The names one side reports cached, read from the other side's pipe."""

    def __init__(self, fd: int):
        self.fd = fd
        self.done: set[str] = set()
        self.buffer = b""
        self.open = True

    def wait_for(self, name: str, timeout: float = WAIT_LIMIT_S) -> bool:
        """Read reports until ``name`` is among them (True), or the pipe ends or stays silent
        for ``timeout`` [s] (False, and the pipe is closed)."""
        deadline = time.monotonic() + timeout
        while name not in self.done:
            if not self.open:
                return False
            left = max(deadline - time.monotonic(), 0.0)
            ready, _, _ = select.select([self.fd], [], [], left)
            chunk = os.read(self.fd, 4096) if ready else b""
            if not chunk:
                self.close()
                return False
            self.buffer += chunk
            *lines, self.buffer = self.buffer.split(b"\n")
            self.done.update(line.decode() for line in lines)
        return True

    def poll(self) -> None:
        """Read what reports have come, without waiting."""
        while self.open:
            ready, _, _ = select.select([self.fd], [], [], 0.0)
            if not ready:
                return
            chunk = os.read(self.fd, 4096)
            if not chunk:
                self.close()
                return
            self.buffer += chunk
            *lines, self.buffer = self.buffer.split(b"\n")
            self.done.update(line.decode() for line in lines)

    def close(self) -> None:
        if self.open:
            self.open = False
            os.close(self.fd)


class _Child:
    """The running child: its pid, its reports and the pipe the parent reports on."""

    def __init__(self, pid: int, reports: _Reports, to_child: int):
        self.pid, self.reports, self.to_child = pid, reports, to_child
        self.owner = os.getpid()  # a process forked from the owner (a pool's worker) ignores it

    def busy_with(self, name: str) -> bool:
        """Whether ``name`` is what the child compiles now (the first it has not reported)."""
        pending = [n for n in CHILD_SHARE if n not in self.reports.done]
        return self.reports.open and bool(pending) and pending[0] == name

    def tell(self, name: str) -> None:
        try:
            os.write(self.to_child, name.encode() + b"\n")
        except OSError:  # the child has gone
            pass

    def stop(self) -> None:
        if self.to_child >= 0:
            os.close(self.to_child)
            self.to_child = -1
        if self.reports.open:
            self.reports.close()
            try:
                os.kill(self.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        try:
            os.waitpid(self.pid, 0)
        except ChildProcessError:
            pass


_child: _Child | None = None
_started = False
_step_ready = False  # `before_stepping` has compiled ``step`` in this process


def enabled(environ=os.environ) -> bool:
    """Whether this process may compile in a background child (module docstring).

    Parameters
    ----------
    environ : mapping of str to str
        The environment read (``FLEXROCKET_NO_JIT``, ``FLEXROCKET_NO_BACKGROUND_COMPILE``,
        ``NUMBA_DISABLE_JIT``), usually ``os.environ``.

    Returns
    -------
    bool
        True where neither switch disables it, ``fork`` exists and at least two cores are
        usable.
    """
    if jit_disabled(environ) or environ.get(_ENV, "").strip().lower() not in (
            "", "0", "false", "no"):
        return False
    if not hasattr(os, "fork") or environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        return False
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return (cores or 1) >= 2


def start(sim, linearize_once) -> bool:
    """For compiled `Simulator` ``sim``: fork the child (once per process, where `enabled`)
    and compile the parent's share up to ``rhs`` (module docstring); whether the child was
    started. ``linearize_once(y)``: the simulator's stepper linearizing once at state y (what
    compiles ``linearize`` with the types the flight calls it with). Without a child, nothing
    is compiled here: the first calls compile.

    Parameters
    ----------
    sim : simulator.Simulator
        The compiled simulator being built.
    linearize_once : callable
        ``linearize_once(y)``, run in the child.

    Returns
    -------
    bool
        Whether the child was started (False after the first call of the process, for the
        numpy path, where not `enabled`, or when the entry points are compiled already).
    """
    global _child, _started
    from . import etd_kernel

    if _started or not sim.compiled or not enabled():
        return False
    _started = True
    if any(getattr(etd_kernel, name).signatures for name in CHILD_SHARE[1:]):
        return False  # compiled already in this process: nothing to share
    up_r, up_w = os.pipe()  # child → parent: what it has cached
    down_r, down_w = os.pipe()  # parent → child: ``rhs`` cached
    with warnings.catch_warnings():  # Python ≥ 3.12 warns of fork() with threads running;
        warnings.simplefilter("ignore", DeprecationWarning)  # the child only compiles
        pid = os.fork()
    if pid == 0:  # the child: compile, report each name, leave without any exit handler
        status = 1
        try:
            os.close(up_r)
            os.close(down_w)
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 1)
            os.dup2(devnull, 2)
            for name in _child_share(sim, linearize_once, _Reports(down_r)):
                os.write(up_w, name.encode() + b"\n")
            status = 0
        finally:
            os._exit(status)
    os.close(up_w)
    os.close(down_r)
    _child = _Child(pid, _Reports(up_r), down_w)
    atexit.register(stop)
    _parent_share_to_rhs(sim)
    _child.tell("rhs")
    return True


def _own_child() -> _Child | None:
    return _child if _child is not None and _child.owner == os.getpid() else None


def wait(name: str) -> None:
    """Block until the child has cached ``name``, if it is compiling it now.

    Returns at once without a child of this process or when it is busy with something else;
    reaps the child once it has finished or failed.

    Parameters
    ----------
    name : str
        One of `CHILD_SHARE`.
    """
    child = _own_child()
    if child is not None and child.busy_with(name):
        child.reports.wait_for(name)
        if not child.reports.open or child.reports.done.issuperset(CHILD_SHARE):
            child.stop()  # it has finished (or failed): reap it


def before_stepping(sim) -> None:
    """What a compiled stepper does before its first call while the child runs: compile
    ``step`` here (by type; at once if compiled already), then wait for ``linearize``.

    Parameters
    ----------
    sim : simulator.Simulator
        The compiled simulator (its layout and packed data type the compilation).
    """
    from . import etd_kernel
    from .etd import LinearPart

    global _step_ready
    child = _own_child()
    if child is None or not child.reports.open:
        return
    child.reports.poll()
    if child.reports.done.issuperset(CHILD_SHARE):
        child.stop()  # it has finished: reap it (and no more typing of arguments here)
        return
    if not _step_ready:
        size = sim.layout.size
        y = np.zeros(size)
        lin = LinearPart.none(size, sim.layout.elastic)  # the types the kernel's L has
        _compile(etd_kernel.step, 0.0, y, 1e-3, y, lin.lam, lin.V, lin.Vi, lin.CV, lin.A,
                 lin.C, 0, sim.P)
        _step_ready = True
    wait("linearize")


def stop() -> None:
    """Stop the child if it still runs (at exit: what it cached so far stays cached)."""
    child = _own_child()
    if child is not None:
        child.stop()


def _compile(dispatcher, *args) -> None:
    """Compile ``dispatcher`` for the types of ``args`` as a call with them would (no call)."""
    dispatcher.compile(tuple(dispatcher.typeof_pyval(a) for a in args))


def _plain_state(sim) -> np.ndarray:
    """A state in free flight that every kernel can be called at (its values do not matter)."""
    return sim.layout.assemble(R=(0.0, 0.0, 1000.0), v=(100.0, 1.0, 0.0))


def _parent_share_to_rhs(sim) -> None:
    """``environment_state`` and ``external_loads`` by type (the environment's values at a
    plain state type the loads), then ``rhs`` once the child has cached ``inertia_terms``."""
    from . import kernel

    y, n = _plain_state(sim), sim.layout.n
    _compile(kernel.environment_state, 0.0, y, sim.P)
    env = kernel.environment_state(0.0, y, sim.P)  # (burnt, C, ρ, a, g, wind_b)
    _compile(kernel.external_loads, 0.0, y, sim.P, *env, np.empty(3), np.empty(3), np.empty(n))
    wait("inertia_terms")
    _compile(kernel.rhs, 0.0, y, 0, sim.P, y)


def _child_share(sim, linearize_once, parent: _Reports):
    """Compile `CHILD_SHARE` as the parent's calls would, yielding each name once cached;
    ``linearize`` only after the parent reports ``rhs`` cached (it is compiled into it)."""
    from . import etd_kernel, kernel

    y, n = _plain_state(sim), sim.layout.n
    b = np.zeros(6 + n)
    _compile(kernel.inertia_terms, y, sim.P, 0.0, b, np.empty((6 + n, 6 + n)), np.empty((0, 0)))
    yield "inertia_terms"
    if not parent.wait_for("rhs"):
        return
    if n:
        linearize_once(y)
    yield "linearize"
    m = 9 + 2 * n  # the stability analysis' minimal state (`stability.linear`)
    _compile(etd_kernel.minimal_jacobian_at_rest, y, sim.P, np.ones(m), 1e-5,
             np.empty((m, m)))
    yield "minimal_jacobian_at_rest"


__all__ = ["CHILD_SHARE", "before_stepping", "enabled", "start", "stop", "wait"]
