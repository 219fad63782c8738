"""Sweeps of σ_d over fin thickness × Mach (DESIGN §9, §11): the same numbers whichever
executor runs them (serial, 2 local processes, a 2-worker Dask `LocalCluster`); a resumed sweep
computes exactly the points its log lacks; t_crit is a root of σ_d (σ_d(t_crit) = 0 to the root
finder's tolerance, not a grid value); the netCDF holds what the result holds; the CLI's JSON
keys are DESIGN §10's.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from flexrocket.cli import main
from flexrocket.errors import ConfigError
from flexrocket.parallel import SerialExecutor, get_executor
from flexrocket.stability.sweep import SweepSpec, run_sweep, sigma_at, sweep_context
from flexrocket.units import parse_range

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
SPEC = SweepSpec(thickness=np.array([1.0e-3, 1.6e-3, 2.4e-3]), mach=np.array([1.5, 2.5]))


@pytest.fixture(scope="module")
def serial(example_case):
    return run_sweep(example_case, SPEC, check_basis=False)


def same(a, b) -> None:
    for m in SPEC.models:
        np.testing.assert_array_equal(a.sigma[m], b.sigma[m])
        assert a.t_crit[m] == b.t_crit[m]
    np.testing.assert_array_equal(a.altitude, b.altitude)


def test_the_example_has_both_neutral_curves(serial):
    for m in SPEC.models:
        assert all(t is not None and 1.0e-3 < t < 2.4e-3 for t in serial.t_crit[m])
        # Thin fins unstable, thick ones stable.
        assert np.all(serial.sigma[m][0] > 0) and np.all(serial.sigma[m][-1] < 0)
    assert serial.n_computed == SPEC.thickness.size * SPEC.mach.size


def test_t_crit_is_a_root_of_sigma(example_case, serial):
    ctx = sweep_context(example_case, SPEC)
    for m in SPEC.models:
        for j, mach in enumerate(SPEC.mach):
            t = serial.t_crit[m][j]
            scale = np.abs(serial.sigma[m][:, j]).max()
            # Brent's bracket closes to ~1e-3 relative in t: σ_d there is that fraction of its
            # slope × t, a small part of the grid's σ_d.
            assert abs(sigma_at(ctx, m, t, mach)) < 1e-2 * scale
            assert sigma_at(ctx, m, 0.97 * t, mach) > 0 > sigma_at(ctx, m, 1.03 * t, mach)


def test_the_root_on_the_crossing_mode_is_brents_root_of_sigma(example_case, monkeypatch):
    # At a kinked crossing (a damped mode leads on the stable side) the surrogate that follows
    # the crossing mode finds σ_d's own root: the same as Brent on σ_d to the tolerance, with
    # σ_d changing sign across it, in fewer evaluations.
    from scipy.optimize import brentq

    from flexrocket.stability import sweep

    spec = SweepSpec(thickness=np.linspace(1.0e-3, 2.4e-3, 6), mach=np.array([1.9]))
    ctx = sweep_context(example_case, spec)
    col = np.array([sigma_at(ctx, "detailed", t, 1.9) for t in spec.thickness])
    k = int(np.flatnonzero(np.sign(col[:-1]) != np.sign(col[1:]))[-1])
    lo, hi = float(spec.thickness[k]), float(spec.thickness[k + 1])
    ends = [sweep.modes_at(ctx, "detailed", t, 1.9) for t in (lo, hi)]
    calls = []
    real = sweep.modes_at

    def counted(*args):
        calls.append(args[2])
        return real(*args)

    monkeypatch.setattr(sweep, "modes_at", counted)
    root = sweep._root_task((ctx, "detailed", 1.9, lo, hi, ends[0][0], ends[1][0], ends[0][1],
                             ends[1][1]))
    n_surrogate = len(calls)
    calls.clear()
    plain = brentq(lambda t: counted(ctx, "detailed", t, 1.9)[0], lo, hi,
                   xtol=sweep.ROOT_XTOL, rtol=sweep.ROOT_RTOL)
    tol = sweep.ROOT_XTOL + sweep.ROOT_RTOL * plain
    assert abs(root - plain) <= 2 * tol
    assert sigma_at(ctx, "detailed", root - 2 * tol, 1.9) * \
        sigma_at(ctx, "detailed", root + 2 * tol, 1.9) < 0
    assert n_surrogate <= len(calls), (n_surrogate, len(calls))


@pytest.mark.parametrize("executor", ["processes:2", "dask-local:2"])
def test_executors_give_identical_results(example_case, serial, executor):
    if executor.startswith("dask"):
        pytest.importorskip("dask.distributed")
    with get_executor(executor) as ex:
        assert ex.workers == 2
        res = run_sweep(example_case, SPEC, executor=ex, check_basis=False)
    same(res, serial)
    assert res.executor == executor.split(":")[0].replace("-local", "")


class Interrupted(Exception):
    pass


class StopsAfter(SerialExecutor):
    """Runs ``n`` tasks, then fails as a killed run would."""

    def __init__(self, n: int):
        self.n = n

    def map_unordered(self, fn, items):
        for i, item in enumerate(items):
            if i == self.n:
                raise Interrupted
            yield i, fn(item)


def _thread_env(_) -> dict:
    import os

    from flexrocket.parallel import WORKER_THREAD_VARS

    return {k: os.environ.get(k) for k in WORKER_THREAD_VARS}


def test_process_workers_run_single_threaded_blas(monkeypatch):
    # Each worker's BLAS/OpenMP pools at one thread (a pool per core in a worker per core
    # oversubscribes them); the parent's environment is left as it was, and a setting the
    # user made is kept.
    import os

    from flexrocket.parallel import WORKER_THREAD_VARS

    for k in WORKER_THREAD_VARS:
        monkeypatch.delenv(k, raising=False)
    monkeypatch.setenv("MKL_NUM_THREADS", "3")
    with get_executor("processes:2") as ex:
        seen = [env for _, env in ex.map_unordered(_thread_env, range(4))]
    assert all(env == {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                       "MKL_NUM_THREADS": "3"} for env in seen)
    assert "OPENBLAS_NUM_THREADS" not in os.environ and os.environ["MKL_NUM_THREADS"] == "3"


def test_resume_computes_exactly_the_missing_points(example_case, serial, tmp_path):
    out = tmp_path / "sweep"
    with pytest.raises(Interrupted):
        run_sweep(example_case, SPEC, executor=StopsAfter(1), out_dir=out, check_basis=False)
    log = out / "points.jsonl"
    lines = log.read_text().splitlines()
    assert len(lines) == 1 + SPEC.mach.size  # the grid, then the first row's points
    # A second record torn by the kill: ignored and computed again.
    with open(log, "a", encoding="utf-8") as fh:
        fh.write(lines[-1][: len(lines[-1]) // 2])
    res = run_sweep(example_case, SPEC, out_dir=out, resume=True, check_basis=False)
    assert res.n_computed == SPEC.thickness.size * SPEC.mach.size - SPEC.mach.size
    same(res, serial)
    ds = xr.open_dataset(out / "sweep.nc", engine="scipy")
    try:
        np.testing.assert_array_equal(ds["sigma_d"].sel(model="detailed").values,
                                      serial.sigma["detailed"])
        np.testing.assert_allclose(ds["t_crit_m"].sel(model="planar").values,
                                   serial.t_crit["planar"])
        assert ds["thickness"].attrs["units"] == "m"
    finally:
        ds.close()
    # Nothing left: nothing computed again.
    again = run_sweep(example_case, SPEC, out_dir=out, resume=True, check_basis=False)
    assert again.n_computed == 0
    same(again, serial)


def test_resume_with_another_grid_is_an_error(example_case, tmp_path):
    run_sweep(example_case, SweepSpec(thickness=SPEC.thickness[:1], mach=SPEC.mach[:1]),
              out_dir=tmp_path, check_basis=False)
    with pytest.raises(ConfigError, match="another grid"):
        run_sweep(example_case, SPEC, out_dir=tmp_path, resume=True, check_basis=False)


def test_grid_errors():
    with pytest.raises(ConfigError, match="thickness"):
        SweepSpec(thickness=np.array([2e-3, 1e-3]), mach=np.array([1.0]))
    with pytest.raises(ConfigError, match="models"):
        SweepSpec(thickness=np.array([1e-3]), mach=np.array([1.0]), models=("rigid",))
    assert parse_range("0.5mm:6mm:3", "--thickness", "length") == pytest.approx(
        [0.5e-3, 3.25e-3, 6e-3])
    with pytest.raises(ConfigError, match="START:STOP:COUNT"):
        parse_range("1:2", "--mach", "dimensionless")


def test_stability_json_keys(capsys):
    assert main(["stability", str(EXAMPLE), "--mach", "1.5", "--thickness", "2mm",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["trim"]) >= {"mach", "altitude_m", "speed_mps"}
    assert out["trim"]["mach"] == pytest.approx(1.5, rel=1e-6)
    assert out["eigenvalues"] and set(out["eigenvalues"][0]) >= {
        "real", "imag", "frequency_hz", "damping_ratio", "kind"}
    assert out["sigma_d"] == pytest.approx(max(e["real"] for e in out["eigenvalues"]))
    assert main(["stability", str(EXAMPLE), "--mach", "1.5", "--model", "planar",
                 "--json"]) == 0
    planar = json.loads(capsys.readouterr().out)
    assert planar["model"] == "planar" and planar["sigma_d"] is not None


def test_sweep_cli_writes_the_diagram(capsys, tmp_path):
    assert main(["sweep", str(EXAMPLE), "--thickness", "1mm,2.4mm", "--mach", "1.5,2.5",
                 "--out", str(tmp_path), "--no-check", "--time-check", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    # The time-domain cross-check (the paper's §4.2) at the thickest fin, first Mach: the
    # weathercock eigenvalue within 5 % (or 0.02 1/s) in decay, 1 % in frequency.
    (chk,) = out["time_check"]
    assert chk["thickness_m"] == pytest.approx(2.4e-3) and chk["mach"] == pytest.approx(1.5)
    assert abs(chk["real_difference"]) < max(0.05 * abs(chk["eigen"][0]), 0.02)
    assert abs(chk["imag_relative_difference"]) < 0.01
    assert set(out) >= {"thickness_m", "mach", "sigma_d", "t_crit_m"}
    assert np.array(out["sigma_d"]["detailed"]).shape == (2, 2)
    assert len(out["t_crit_m"]["planar"]) == 2
    for name in ("sweep.nc", "points.jsonl", "stability_diagram.png"):
        assert (tmp_path / name).stat().st_size > 0
    assert main(["sweep", str(EXAMPLE), "--mach", "1.5:2.5"]) == 2
    assert "START:STOP:COUNT" in capsys.readouterr().err


def test_an_unreachable_mach_leaves_its_column_empty_and_says_why(example_case):
    spec = SweepSpec(thickness=np.array([1.0e-3, 2.4e-3]), mach=np.array([0.3, 1.5]))
    res = run_sweep(example_case, spec, check_basis=False)
    for m in spec.models:
        assert np.all(np.isnan(res.sigma[m][:, 0])) and res.t_crit[m][0] is None
        assert res.t_crit[m][1] is not None
    assert any("no trim at Mach 0.3" in n and "falls at Mach 0.7" in n for n in res.notes)


def test_a_steady_sweep_at_the_terminal_altitude_is_the_terminal_sweep(example_case, serial):
    """Steady flight nose down at the altitude where Mach 1.5 is the terminal speed is the
    terminal-fall trim itself: the same σ_d there."""
    i, j = 2, int(np.flatnonzero(SPEC.mach == 1.5)[0])  # the stable fin: σ_d the path mode
    h = float(serial.altitude[i, j])  # the terminal altitude moves with the fin's drag
    spec = SweepSpec(thickness=SPEC.thickness[i:i + 1], mach=np.array([1.5]), altitude=h,
                     samples=SPEC.samples)  # the same thickness basis
    res = run_sweep(example_case, spec, check_basis=False)
    for m in SPEC.models:
        assert res.sigma[m][0, 0] == pytest.approx(serial.sigma[m][i, j], rel=1e-6)
    assert res.notes[0].startswith("trim: steady flight at")


def test_a_fresh_sweep_is_the_one_point_analysis(example_case):
    # --basis fresh: the case's shapes reduced at each thickness, so every grid point is what
    # `flexrocket stability` gives there (the union basis, a richer Ritz model, is not)
    spec = SweepSpec(thickness=np.array([1.2e-3, 1.5e-3]), mach=np.array([2.5]), basis="fresh",
                     models=("detailed",))
    res = run_sweep(example_case, spec, check_basis=False)
    for i, t in enumerate(spec.thickness):
        one = example_case.with_fin_thickness(t).stability(mach=2.5)
        assert res.sigma["detailed"][i, 0] == pytest.approx(one.sigma_d, rel=1e-6, abs=1e-9)
    assert 1.2e-3 < res.t_crit["detailed"][0] < 1.5e-3
    with pytest.raises(ConfigError, match="basis: expected one of union, fresh"):
        SweepSpec(thickness=spec.thickness, mach=spec.mach, basis="exact")
