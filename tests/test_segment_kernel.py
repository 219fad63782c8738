"""The compiled segment loop (`dynamics.segment_kernel`) against the same steps taken from
Python (`integrate.integrate_segment` with the compiled stepper): the reference is that loop,
and the two must give the same flight bit for bit — the same steps, step sizes, events (their
times located by the port of SciPy's brentq), samples, rates and work counters — on the ascent
(rail, lift-off, rail exit, burnout breakpoint, apogee), rigid and flexible, on the drop test
with its side gust, when the run is cut into chunks for a progress bar, and when the guard stops
a run."""

from __future__ import annotations

import numpy as np
import pytest

from flexrocket.dynamics.simulator import SolverOptions

pytestmark = pytest.mark.skipif(
    not __import__("flexrocket.dynamics.kernel", fromlist=["ENABLED"]).ENABLED,
    reason="the compiled segment loop needs numba")


def _same(a, b) -> None:
    np.testing.assert_array_equal(a.times, b.times)
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.phases, b.phases)
    np.testing.assert_array_equal(a.rates, b.rates)
    assert a.events == b.events
    assert a.reason == b.reason and a.message == b.message
    assert a.stats.as_dict() == b.stats.as_dict()


@pytest.mark.parametrize("rigid", [False, True])
def test_the_ascent_is_the_python_loops_bit_for_bit(example_case, rigid):
    a = example_case.fly(rigid=rigid, options=SolverOptions(compiled_loop=True)).run
    b = example_case.fly(rigid=rigid, options=SolverOptions(compiled_loop=False)).run
    _same(a, b)
    assert {"liftoff", "rail_exit", "apogee"} <= set(a.events)
    assert a.stats.n_steps > 100


def test_the_drop_with_its_gust_is_the_python_loops(example_case):
    from flexrocket.dynamics.wind import Gust

    # a 10 m/s side gust 6 s into the fall (the segment split at its start)
    kw = dict(duration=10.0, gust=Gust(10.0, 100.0, 6.0, (0.0, 1.0, 0.0)))
    a = example_case.drop(options=SolverOptions(compiled_loop=True), **kw).run
    b = example_case.drop(options=SolverOptions(compiled_loop=False), **kw).run
    _same(a, b)
    assert "gust" in a.events


def test_chunks_for_a_progress_bar_change_nothing(example_case):
    # With a progress callback the loop returns to Python every 50 steps and resumes from its
    # carry: the flight must be the one run in a single call.
    from flexrocket.dynamics.scenarios import ascent
    from flexrocket.dynamics.simulator import Simulator

    sys = example_case.flight_system()
    runs, seen = [], []
    for progress in (seen.append, None):
        sim = Simulator(sys, SolverOptions(compiled_loop=True))
        y0, plan = ascent(sys, sim)
        runs.append(sim.run(y0, 0.0, plan, progress=progress))
    _same(*runs)
    assert len(seen) > 5 and np.all(np.diff(seen) > 0)


def test_the_guard_stops_both_loops_alike(example_case):
    # a displacement limit of 1 µm: the first steps off the rail exceed it
    opts = dict(limits=(np.radians(60.0), 50.0, 1e-6))
    a = example_case.fly(options=SolverOptions(compiled_loop=True, **opts)).run
    b = example_case.fly(options=SolverOptions(compiled_loop=False, **opts)).run
    assert a.reason == "diverged" and "elastic displacement" in a.message
    _same(a, b)


def test_the_case_file_turns_it_on(tmp_path):
    # [flight] compiled_loop = true reaches the simulator (schema default: false), and the
    # flight is the default one's
    import shutil
    from pathlib import Path

    from flexrocket.case import load_case

    example = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
    text = example.read_text(encoding="utf-8").replace("[flight]\n",
                                                       "[flight]\ncompiled_loop = true\n", 1)
    shutil.copytree(example.parent / "motors", tmp_path / "motors")  # the side files it names
    path = tmp_path / "case.toml"
    path.write_text(text, encoding="utf-8")
    on, off = load_case(path), load_case(example)
    assert on.solver_options().compiled_loop and not off.solver_options().compiled_loop
    _same(on.fly(rigid=True).run, off.fly(rigid=True).run)
