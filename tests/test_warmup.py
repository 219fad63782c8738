"""The background first compilation (`dynamics.warmup`): the report pipe, the switch, and a
fresh process whose first flights share the compilation with the child — every entry point
compiled once (the by-type compilations give the types the calls have), the child's share
loaded from the cache, and the same flight as without the child."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from flexrocket.dynamics import warmup

ROOT = Path(__file__).resolve().parents[1]
needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork() on this platform")

FLIGHTS = """
import json
from flexrocket.case import load_case
from flexrocket.dynamics import etd_kernel, kernel, warmup
case = load_case("examples/sounding_rocket.toml")
flex, rigid = case.fly(), case.fly(rigid=True)
warmup.wait("minimal_jacobian_at_rest")  # what a stability analysis would wait for
child = warmup._own_child()
entry = {f.__name__: len(f.signatures) for f in (
    kernel.rhs, kernel.environment_state, kernel.external_loads, kernel.inertia_terms,
    etd_kernel.step, etd_kernel.linearize)}
print(json.dumps({"child": None if child is None else sorted(child.reports.done),
                  "entry": entry, "apogee": flex.summary["apogee_m"],
                  "rigid": rigid.summary["apogee_m"]}))
"""


def _run(**env) -> dict:
    out = subprocess.run([sys.executable, "-c", FLIGHTS], cwd=ROOT, capture_output=True,
                         text=True, env={**os.environ, **env}, check=True, timeout=600)
    return json.loads(out.stdout.strip().splitlines()[-1])


@needs_fork
def test_first_flights_share_the_compilation_with_a_child():
    shared = _run(FLEXROCKET_NO_BACKGROUND_COMPILE="")
    alone = _run(FLEXROCKET_NO_BACKGROUND_COMPILE="1")
    # With two usable cores the child compiles its whole share; with one it is not started.
    assert shared["child"] == (sorted(warmup.CHILD_SHARE) if warmup.enabled({}) else None)
    assert alone["child"] is None
    # One specialization each (none where a callee came inside its cached caller).
    assert max(shared["entry"].values()) == 1 and max(alone["entry"].values()) == 1
    assert shared["entry"]["step"] == shared["entry"]["linearize"] == shared["entry"]["rhs"]
    assert shared["apogee"] == alone["apogee"]  # the same machine code, the same flight
    assert shared["rigid"] == alone["rigid"]


@needs_fork
def test_reports_end_with_the_pipe_or_the_silence():
    r, w = os.pipe()
    os.write(w, b"inertia_terms\nlinea")
    reports = warmup._Reports(r)
    assert reports.wait_for("inertia_terms")
    assert not reports.wait_for("linearize", timeout=0.05)  # half a line, then silence
    assert not reports.open
    os.close(w)
    r, w = os.pipe()
    os.write(w, b"rhs\n")
    os.close(w)  # the other side has gone
    reports = warmup._Reports(r)
    assert reports.wait_for("rhs")
    assert not reports.wait_for("step")
    assert not reports.open


def test_switch():
    assert not warmup.enabled({"FLEXROCKET_NO_BACKGROUND_COMPILE": "1"})
    assert not warmup.enabled({"FLEXROCKET_NO_JIT": "1"})
    assert not warmup.enabled({"NUMBA_DISABLE_JIT": "1"})
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    assert warmup.enabled({"FLEXROCKET_NO_BACKGROUND_COMPILE": "no"}) == (
        hasattr(os, "fork") and (cores or 1) >= 2)
