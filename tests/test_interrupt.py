"""A run killed mid-write (SIGINT, SIGKILL) leaves no half-written result, and a sweep
resumes where it stopped, recomputing nothing it had recorded."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from flexrocket.atomic import atomic_path, remove_stale

pytestmark = pytest.mark.skipif(os.name != "posix", reason="POSIX signals")

SLOW_WRITER = """
import sys, time
from flexrocket.atomic import atomic_path
with atomic_path(sys.argv[1]) as tmp:
    with open(tmp, "w") as fh:
        fh.write("half")
        fh.flush()
        print("writing", flush=True)
        time.sleep(30)
        fh.write(" and the rest")
"""


def _start_writer(target: Path) -> subprocess.Popen:
    p = subprocess.Popen([sys.executable, "-c", SLOW_WRITER, str(target)],
                         stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "writing"
    return p


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_killed_writer_leaves_the_previous_file(tmp_path, sig):
    target = tmp_path / "result.nc"
    target.write_text("previous, complete")
    p = _start_writer(target)
    p.send_signal(sig)
    p.wait(timeout=30)
    assert target.read_text() == "previous, complete"
    stale = list(tmp_path.glob(".result.nc.*"))
    if sig == signal.SIGINT:
        assert stale == []  # the interrupt removed its temporary file on the way out
    else:
        assert len(stale) == 1  # a killed process cannot; the next write removes it
        with atomic_path(target) as tmp:
            tmp.write_text("new, complete")
        assert target.read_text() == "new, complete"
        assert list(tmp_path.glob(".result.nc.*")) == []


def test_a_live_writers_temporary_file_is_kept(tmp_path):
    target = tmp_path / "x.txt"
    p = _start_writer(target)
    try:
        assert remove_stale(target) == []
        assert len(list(tmp_path.glob(".x.txt.*"))) == 1
    finally:
        p.kill()
        p.wait()


def test_stale_temporaries_of_a_name_with_glob_characters(tmp_path):
    # The module docstring: a target's temporaries are named ``.TARGET.PID.*``. For the target
    # "a[1].txt" that is ".a[1].txt.PID.*" taken literally, never ".a1.txt.PID.*" (which the
    # glob class [1] would match) of another target.
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    dead = p.pid  # a process that is gone
    own = tmp_path / f".a[1].txt.{dead}.x1.txt"
    other = tmp_path / f".a1.txt.{dead}.x2.txt"
    own.write_text("stale")
    other.write_text("another target's")
    assert remove_stale(tmp_path / "a[1].txt") == [own]
    assert not own.exists() and other.exists()


# Big enough that the sweep is still running well after its first row is logged (a smaller
# one, at its present speed, could finish between the poll and the signal).
N_T, N_M = 30, 6
SWEEP = ["--thickness", f"1mm:3mm:{N_T}", "--mach", f"1.0:2.5:{N_M}", "--model", "detailed",
         "--no-check"]


def _sweep(out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "flexrocket.cli", "sweep",
                             "examples/sounding_rocket.toml", *SWEEP, "--out", str(out),
                             "--json", *extra], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)


def _wait_for_points(log: Path, n: int, p: subprocess.Popen, polls: int = 4000) -> int:
    for _ in range(polls):  # polled, not timed: the sweep is done when the process says so
        if log.exists():
            k = sum(1 for line in log.read_text().splitlines() if '"i"' in line)
            if k >= n:
                return k
        if p.poll() is not None:
            pytest.fail("the sweep finished before it could be interrupted")
        time.sleep(0.05)
    pytest.fail("the sweep logged no points")


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_sweep_resumes_after_a_kill(tmp_path, sig):
    out = tmp_path / "sweep"
    p = _sweep(out)
    _wait_for_points(out / "points.jsonl", N_M, p)
    p.send_signal(sig)
    rc = p.wait(timeout=60)
    # SIGINT: 130 from the CLI's handler, or death by SIGINT itself (CPython exits so when
    # the interrupt landed inside C code that ran Python through its C API); a shell shows
    # both as 130
    assert rc in ((130, -signal.SIGINT) if sig == signal.SIGINT else (-signal.SIGKILL,))
    if (out / "sweep.nc").exists():  # only the partial result written every tenth of rows
        with xr.open_dataset(out / "sweep.nc") as ds:
            assert "partial" in ds.attrs["notes"]
    logged = sum(1 for line in (out / "points.jsonl").read_text().splitlines()
                 if '"i"' in line)
    q = _sweep(out, "--resume")
    res = json.loads(q.communicate(timeout=300)[0])
    assert q.returncode == 0
    total = N_T * N_M
    assert res["n_computed"] <= total - logged + 1  # a torn last record is recomputed
    fresh = _sweep(tmp_path / "fresh")
    ref = json.loads(fresh.communicate(timeout=300)[0])
    np.testing.assert_allclose(res["sigma_d"]["detailed"], ref["sigma_d"]["detailed"],
                               rtol=1e-9)
    with xr.open_dataset(out / "sweep.nc") as ds:
        assert ds.sizes["thickness"] == N_T
    assert list(out.glob(".*")) == []
