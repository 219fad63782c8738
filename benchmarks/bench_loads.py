"""Benchmark: structural loads (issue 29) against the flight they come from.

The issue's bound: the loads at 20 stations (here the example's default: its section joints and
20 even cuts) along a flight cost at most 20 % of the flight's own time. Both are timed in this
run, best of 5 after a warm-up, so the ratio carries no machine factor:

- the ascent (``Case.fly``, with its dataset's key-node loads, which the loads read);
- ``Case.loads`` on it, once with its `LoadsSetup` built (a first flight) and then with it
  reused (every further flight of the vehicle: a Monte Carlo's, a second scenario);
- the loads with the accelerations from the right-hand side at every sample
  (``exact_rates``), the slower reference to the dense-output rates.

Run: ``python benchmarks/bench_loads.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from record import record  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
try:
    import flexrocket  # noqa: F401
except ImportError:  # a checkout without an installed package: use its src/
    sys.path.insert(0, str(ROOT / "src"))

from bench_control import best  # noqa: E402  (best of n, one definition)
from flexrocket import load_case  # noqa: E402
from flexrocket.loads.flight import flight_loads  # noqa: E402

EXAMPLE = ROOT / "examples" / "sounding_rocket.toml"


def main() -> None:
    case = load_case(EXAMPLE)
    flight = case.fly()
    case.loads(flight)  # warm-up: the FE model, the bodies, the compiled kernels
    t_fly, flight = best(case.fly, 5)
    model, body = case.model(), case.body()
    kw = dict(stations=case.load_stations(), vehicle=case.vehicle,
              m_prop=case.propellant_mass_matrix(), guides=case.spec.launch.guides or None,
              body_table=case.aero_tables().body)
    t_first, loads = best(lambda: flight_loads(model, body, flight, **kw), 5)
    setup = loads.setup
    t_loads, loads = best(lambda: flight_loads(model, body, flight, setup=setup, **kw), 5)
    t_exact, _ = best(lambda: flight_loads(model, body, flight, setup=setup, exact_rates=True,
                                           **kw), 5)
    n_t, n_st = loads.time.size, loads.stations.size
    print(f"ascent: {flight.run.times[-1]:.1f} s of flight, {n_t} samples, "
          f"{flight.run.stats.n_steps} steps; {n_st} stations, {len(loads.fins)} fin roots")
    rows = [("flight (Case.fly, with the key-node loads)", t_fly, None),
            ("loads, first flight (LoadsSetup built)", t_first, t_first / t_fly),
            ("loads, further flights (LoadsSetup reused)", t_loads, t_loads / t_fly),
            ("loads, right-hand side at every sample", t_exact, t_exact / t_fly)]
    print(f"{'':<46} {'time [ms]':>10}  {'/ flight':>8}")
    for name, t, ratio in rows:
        r = "" if ratio is None else f"{ratio:8.3f}"
        print(f"{name:<46} {t * 1e3:10.1f}  {r:>8}")
        record("loads", name, t, ratio_to_flight=ratio)
    print(f"bound (issue 29): loads / flight ≤ 0.2 — reused setup "
          f"{t_loads / t_fly:.3f}, first flight {t_first / t_fly:.3f}")


if __name__ == "__main__":
    main()
