"""The drop test at a point of the stability diagram (`stability.timedomain.gust_response_check`,
the paper's §4.2 check, issue #31): the growth or decay of the least-damped elastic mode read
from the nonlinear simulator's response to a side gust — by the matrix pencil (Hua & Sarkar
1990), as the paper reads its drops — against the linearization's eigenvalue; and a gust met at
the first instant of a run is felt (it was silently dropped before)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from flexrocket.dynamics.equations import FREE
from flexrocket.dynamics.simulator import Segment, Simulator, SolverOptions
from flexrocket.dynamics.wind import Gust, WindModel
from flexrocket.stability.timedomain import frozen_atmosphere, gust_response_check
from flexrocket.stability.trim import terminal_trim


def _trim(case, thickness, mach):
    sys = case.with_fin_thickness(thickness).drop_system()
    return sys, terminal_trim(sys, mach=mach, f_free=Simulator(sys, SolverOptions()).f(FREE))


def test_a_gust_met_at_the_start_is_felt(example_case):
    sys, trim = _trim(example_case, 0.003, 1.0)
    frozen = frozen_atmosphere(sys, trim)
    ends = []
    for start in (0.0, 1e-7):
        gust = Gust(amplitude=1.0, length=2.0, start_time=start, direction=(1.0, 1.0, 0.0))
        sim = Simulator(replace(frozen, wind=WindModel(gusts=(gust,))),
                        SolverOptions(output_rate=2000, rtol=1e-8, max_step=1e-3))
        run = sim.run(trim.y.copy(), 0.0, [Segment(FREE, (), t_end=0.1)])
        assert "gust" in run.events
        ends.append(run.states[-1, frozen.layout.v] - trim.y[frozen.layout.v])
    # a 1 m/s, 2 m gust across a 300 m/s fall turns the velocity by millimetres per second,
    # the same whether it is met at t = 0 or just after
    assert 1e-3 < np.abs(ends[0][1:]).max() < 0.1
    assert ends[0] == pytest.approx(ends[1], rel=1e-3, abs=1e-7)


@pytest.mark.parametrize("thickness, mach, rtol", [
    (0.00138, 1.0, 1e-3),   # above t_crit: the body's bending, the least damped, decays
    (0.0012, 2.0, 2e-2),    # below: the fins' flap flutters
    (0.0013, 1.0, 2e-2),    # below, growing slower: near-degenerate fin modes beside it
    (0.00113, 2.5, 2e-2),   # ... which a window of e^4 growth could not separate (37 %)
])
def test_the_drop_test_reads_the_eigenvalue(example_case, thickness, mach, rtol, validation):
    sys, trim = _trim(example_case, thickness, mach)
    r = gust_response_check(sys, trim)
    eig, fit, near = r["eigen"], r["fit"], r["nearest"]
    assert fit[1] == pytest.approx(eig[1], rel=2e-3)  # the frequency
    assert np.sign(fit[0]) == np.sign(eig[0])
    # the rate σ of the mode the gust excites: the least-damped, or a sibling of its
    # near-degenerate set of fin-flap modes (at 1.3 mm, Mach 1: 25.4, 23.9, 23.9, 20.4 1/s at
    # 93.4 Hz), within 10 % of the least-damped's
    assert fit[0] == pytest.approx(near[0], rel=rtol)
    assert fit[0] == pytest.approx(eig[0], rel=max(rtol, 0.1))
    validation(f"drop-test σ of the excited mode ({r['kind']} set, {thickness * 1e3:g} mm, "
               f"Mach {mach:g})", "the linearization's eigenvalue", abs(fit[0] / near[0] - 1),
               f"{rtol:g}")
