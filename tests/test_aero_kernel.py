"""The compiled single-state aerodynamics (`aero.kernels`) against the numpy path.

Reference: the vectorized numpy path of `FlightVehicle.aero_loads` / `generalized_aero_forces`
(itself checked against the whole-vehicle table in test_components.py). The kernel must give the
same loads to rounding (1e-12 relative to each quantity's scale) for any state — α up to ±20°,
rates, elastic q and q̇, wind — and at the edges the numpy code handles: pure axial flow (zero
cross-flow), pure cross-flow (sign(u_ax) = 0), zero speed, a Mach exactly on a grid node and
at the grid's ends; and it must raise or warn with the same message out of the Mach range.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest

from flexrocket.aero import kernels
from flexrocket.aero.estimator import estimate
from flexrocket.aero.table import OutOfRangeError
from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.flexbody.reduce import reduce_model
from flexrocket.jit import jit_disabled
from flexrocket.vehicle import build_flight_vehicle

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
RTOL = 1e-12


def test_no_jit_switch():
    assert not jit_disabled({})
    for off in ("", "0", "false", "No "):
        assert not jit_disabled({"FLEXROCKET_NO_JIT": off})
    for on in ("1", "true", "yes"):
        assert jit_disabled({"FLEXROCKET_NO_JIT": on})


@pytest.fixture(scope="module")
def setup():
    vehicle = load_vehicle(EXAMPLE)
    body = reduce_model(mesh_vehicle(vehicle), "free-free:2+fin-root-clamped:flap,torsion")
    aero = estimate(vehicle, np.linspace(0.05, 3.0, 60))
    fv = build_flight_vehicle(body, vehicle, aero.body, aero.fins)
    return vehicle, body, aero, fv


@pytest.fixture
def jit(monkeypatch):
    """Kernels on for the test (whatever FLEXROCKET_NO_JIT says); skipped without numba."""
    pytest.importorskip("numba")
    monkeypatch.setattr(kernels, "ENABLED", True)


def _numpy(monkeypatch, fn, *args):
    with monkeypatch.context() as m:
        m.setattr(kernels, "ENABLED", False)
        return fn(*args)


def _assert_same(got, ref, scales=None):
    """Equal to RTOL, absolute tolerance RTOL × each quantity's scale (default its largest
    entry)."""
    scales = scales or [np.abs(b).max() for b in ref]
    for a, b, scale in zip(got, ref, scales, strict=True):
        assert a.shape == b.shape
        np.testing.assert_allclose(a, b, rtol=RTOL, atol=RTOL * scale)


def _sum_scales(fv, loads):
    """Scales of F, G, f: the sums of the absolute terms (the rounding of a sum is relative
    to these; F, G, f themselves cancel to noise, e.g. f of symmetric fins in axial flow)."""
    Fk, Mk, pos = (np.abs(x) for x in loads)
    return [Fk.sum(0).max(), (np.abs(np.cross(loads[2], loads[0])) + Mk).sum(0).max(),
            (Fk.reshape(-1) @ np.abs(fv._St) + Mk.reshape(-1) @ np.abs(fv._Sr)).max()]


def _both(monkeypatch, fv, *state):
    """Check the kernel's generalized_aero_forces and aero_loads against the numpy path's;
    returns the kernel's (F, G, f)."""
    ref = _numpy(monkeypatch, fv.generalized_aero_forces, *state)
    ref_loads = _numpy(monkeypatch, fv.aero_loads, *state)
    got = fv.generalized_aero_forces(*state)
    _assert_same(got, ref, _sum_scales(fv, ref_loads))
    _assert_same(fv.aero_loads(*state), ref_loads)
    return got


def _random_state(rng, n_q):
    """One state: Mach 0.1–2.5, total α up to 20° in any roll plane, rates, q, q̇, wind."""
    a = rng.uniform(290.0, 340.0)
    speed = rng.uniform(0.1, 2.5) * a
    alpha = np.deg2rad(rng.uniform(-20.0, 20.0))
    phi = rng.uniform(0.0, 2 * np.pi)
    v = speed * np.array([np.cos(alpha), np.sin(alpha) * np.cos(phi),
                          np.sin(alpha) * np.sin(phi)])
    return (v, rng.normal(0, 0.5, 3), rng.normal(0, 3e-3, n_q), rng.normal(0, 3e-2, n_q),
            rng.normal(0, 3.0, 3), rng.uniform(0.01, 1.3), a)


def test_kernel_equals_numpy_on_random_states(setup, jit, monkeypatch):
    _, body, _, fv = setup
    rng = np.random.default_rng(7)
    for _ in range(200):
        _both(monkeypatch, fv, *_random_state(rng, body.n_q))


@pytest.mark.parametrize("case", ["axial", "crossflow", "reverse", "rates-only"])
def test_kernel_edge_flows(setup, jit, monkeypatch, case):
    _, body, _, fv = setup
    z = np.zeros(body.n_q)
    V = 0.8 * 330.0
    v, om = {
        "axial": (np.array([V, 0.0, 0.0]), np.zeros(3)),  # zero cross-flow on the body
        "crossflow": (np.array([0.0, V, 0.0]), np.zeros(3)),  # u_ax = 0: sign(0) = 0
        "reverse": (np.array([-V, 0.0, 0.0]), np.zeros(3)),  # flying tail first
        "rates-only": (np.array([V, 0.0, 0.0]), np.array([0.3, 0.0, 0.0])),  # pure roll
    }[case]
    g = _both(monkeypatch, fv, v, om, z, z, np.zeros(3), 1.0, 330.0)
    if case == "axial":
        assert np.all(g[0][1:] == 0.0)  # no side force from the zero cross-flow


def _grid_x(fv, mach):
    g = fv.components.resampled
    return (np.clip(mach, *g["range"]) - g["mach0"]) / g["step"]


@pytest.mark.parametrize("where", ["node", "low end", "high end"])
def test_kernel_on_grid_nodes(setup, jit, monkeypatch, where):
    _, body, _, fv = setup
    g = fv.components.resampled
    z = np.zeros(body.n_q)
    lo, hi = g["range"]
    # Speed of sound 1 m/s: the key nodes' Mach is the speed; axial flow keeps it at |v|.
    mach = {"node": g["mach0"] + 1234 * g["step"], "low end": lo, "high end": hi}[where]
    if where == "node":  # nudge until the grid coordinate is an integer
        while _grid_x(fv, mach) != np.round(_grid_x(fv, mach)):
            mach = np.nextafter(mach, np.inf)
    assert _grid_x(fv, mach) == np.round(_grid_x(fv, mach))
    _both(monkeypatch, fv, np.array([mach, 0.05, -0.02]), np.zeros(3), z, z,
          np.array([0.0, 0.05, -0.02]), 1.0, 1.0)


@pytest.mark.parametrize("mach", [3.4, 0.01, 0.0])
def test_out_of_range_error_is_the_numpy_one(setup, jit, monkeypatch, mach):
    _, body, _, fv = setup
    assert fv.components.resampled["policy"] == "error"
    z = np.zeros(body.n_q)
    state = (np.array([mach * 330.0, 1.0, 0.0]), np.zeros(3), z, z, np.zeros(3), 1.0, 330.0)
    _same_error(monkeypatch, fv, state)


def _same_error(monkeypatch, fv, state) -> list[str]:
    """Both entry points raise OutOfRangeError with the numpy path's message; the messages."""
    messages = []
    for fn in ("generalized_aero_forces", "aero_loads"):
        with pytest.raises(OutOfRangeError) as ref:
            _numpy(monkeypatch, getattr(fv, fn), *state)
        with pytest.raises(OutOfRangeError) as got:
            getattr(fv, fn)(*state)
        assert str(got.value) == str(ref.value)
        messages.append(str(got.value))
    return messages


@pytest.mark.parametrize("mach", [3.4, 0.0])
def test_out_of_range_clamps_with_the_numpy_warning(setup, jit, monkeypatch, mach):
    vehicle, body, aero, _ = setup
    fv = build_flight_vehicle(body, vehicle, dataclasses.replace(aero.body, out_of_range="clamp"),
                              aero.fins)
    z = np.zeros(body.n_q)
    state = (np.array([mach * 330.0, 0.0, 0.0]), np.array([0.0, 0.1, 0.0]), z, z, np.zeros(3),
             1.0, 330.0)
    with pytest.warns(UserWarning) as ref_w:
        ref = _numpy(monkeypatch, fv.generalized_aero_forces, *state)
    with pytest.warns(UserWarning) as got_w:
        got = fv.generalized_aero_forces(*state)
    assert [str(w.message) for w in got_w] == [str(w.message) for w in ref_w]
    assert "clamped" in str(got_w[0].message)
    _assert_same(got, ref)
    with pytest.warns(UserWarning, match="clamped"):
        loads = fv.aero_loads(*state)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _assert_same(loads, _numpy(monkeypatch, fv.aero_loads, *state))


def test_dispatch_single_state_to_the_kernel_batches_to_numpy(setup, jit, monkeypatch):
    _, body, _, fv = setup
    calls = []
    kernel = kernels.generalized_forces

    def spy(*args):
        calls.append(args)
        return kernel(*args)

    monkeypatch.setattr(kernels, "generalized_forces", spy)
    rng = np.random.default_rng(3)
    state = _random_state(rng, body.n_q)
    out1 = fv.generalized_aero_forces(*state)
    assert len(calls) == 1
    # Fresh outputs every call: a later call leaves the earlier results alone.
    keep = [x.copy() for x in out1]
    out2 = fv.generalized_aero_forces(*_random_state(rng, body.n_q))
    assert all(np.array_equal(a, b) for a, b in zip(out1, keep, strict=True))
    assert not any(np.shares_memory(a, b) for a in out1 for b in out2)
    # Lists and integer scalars are one state too.
    v, om, q, qd, wind, rho, a = state
    lists = [x.tolist() for x in (v, om, q, qd, wind)]
    _assert_same(fv.generalized_aero_forces(*lists, rho, a), out1)
    _assert_same(fv.generalized_aero_forces(v, om, q, qd, wind, 1, 330),
                 _numpy(monkeypatch, fv.generalized_aero_forces, v, om, q, qd, wind, 1.0, 330.0))
    assert len(calls) == 4
    # A batch (any argument with a leading axis) and a forced numpy path skip the kernel.
    batch = fv.generalized_aero_forces(np.stack([v, v]), om, q, qd, wind, rho, a)
    fv.generalized_aero_forces(v, om, q, qd, np.stack([wind, wind]), rho, a)
    fv.generalized_aero_forces(v, om, q, qd, wind, np.array([rho, rho]), a)
    assert len(calls) == 4 and batch[2].shape == (2, body.n_q)
    _assert_same([x[1] for x in batch], out1)
    _numpy(monkeypatch, fv.generalized_aero_forces, *state)
    assert len(calls) == 4


def test_wrong_lengths_fall_back_to_the_numpy_error(setup, jit, monkeypatch):
    _, body, _, fv = setup
    z = np.zeros(body.n_q)
    bad = (np.array([300.0, 0.0, 0.0]), np.zeros(3), np.zeros(body.n_q + 1), z, np.zeros(3),
           1.0, 330.0)
    with pytest.raises(ValueError):
        _numpy(monkeypatch, fv.generalized_aero_forces, *bad)
    with pytest.raises(ValueError):
        fv.generalized_aero_forces(*bad)
    with pytest.raises(ValueError):
        fv.aero_loads(*bad)


# ---------------------------------------------------------------------------------------------
# Nonlinear body table C_N(M, α), C_m(M, α)
# ---------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def nonlinear(setup):
    vehicle, body, _, _ = setup
    aero = estimate(vehicle, np.linspace(0.05, 3.0, 60),
                    alpha=np.radians(np.linspace(0.0, 40.0, 21)))
    return vehicle, body, aero, build_flight_vehicle(body, vehicle, aero.body, aero.fins)


def test_kernel_equals_numpy_with_a_nonlinear_body(nonlinear, jit, monkeypatch):
    _, body, _, fv = nonlinear
    assert fv.components.resampled["nl"]
    rng = np.random.default_rng(11)
    for _ in range(100):
        state = list(_random_state(rng, body.n_q))
        # up to 35° total angle of attack in any plane
        alpha = np.deg2rad(rng.uniform(0.0, 35.0))
        phi = rng.uniform(0.0, 2 * np.pi)
        speed = np.linalg.norm(state[0])
        state[0] = speed * np.array([np.cos(alpha), np.sin(alpha) * np.cos(phi),
                                     np.sin(alpha) * np.sin(phi)])
        state[3] = state[3] * 0.1
        _both(monkeypatch, fv, *state)


def test_kernel_alpha_out_of_range_is_the_numpy_one(nonlinear, jit, monkeypatch):
    vehicle, body, aero, fv = nonlinear
    z = np.zeros(body.n_q)
    a = np.radians(50.0)
    state = (0.5 * 330.0 * np.array([np.cos(a), 0.0, np.sin(a)]), np.zeros(3), z, z,
             np.zeros(3), 1.0, 330.0)
    assert all("angle of attack 50°" in m for m in _same_error(monkeypatch, fv, state))
    clamp = build_flight_vehicle(body, vehicle, dataclasses.replace(aero.body,
                                                                    out_of_range="clamp"),
                                 aero.fins)
    with pytest.warns(UserWarning, match="beyond its table's last") as rec:
        got = clamp.generalized_aero_forces(*state)
    assert len(rec) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = _numpy(monkeypatch, clamp.generalized_aero_forces, *state)
    _assert_same(got, ref)


def test_an_edited_kernel_source_clears_every_kernel_cache(tmp_path):
    """numba keys a cached function on its own file only: a kernel calling another module's
    kernel would keep that one's old code. One stamp over all kernel sources clears them all."""
    from flexrocket.jit import KERNEL_SOURCES, refresh_kernel_cache

    caches = []
    for rel in KERNEL_SOURCES:
        src = tmp_path / rel
        src.parent.mkdir(parents=True, exist_ok=True)
        src.write_text(f"# {rel}\n")
        (src.parent / "__pycache__").mkdir(exist_ok=True)
        caches.append(src.parent / "__pycache__" / f"{src.stem}.f-10.py311.nbi")
    assert refresh_kernel_cache(tmp_path)  # no stamp yet
    for c in caches:
        c.write_text("compiled")
    assert not refresh_kernel_cache(tmp_path)  # unchanged sources: the caches stay
    assert all(c.exists() for c in caches)
    (tmp_path / KERNEL_SOURCES[0]).write_text("# edited\n")
    assert refresh_kernel_cache(tmp_path)
    assert not any(c.exists() for c in caches)
