"""The air and the wind along the flight.

References: the US Standard Atmosphere 1976 (flexrocket's own implementation, itself checked
against ambiance, ussa1976 and the report's tables in test_atmosphere.py) for the tabulated
lookup; the Dryden forms of MIL-F-8785C §3.7.2 / MIL-HDBK-1797 §B.4.6.2 for the turbulence —
the longitudinal autocorrelation σ² e^{−ξ/L} and the transverse σ² e^{−ξ/L}(1 − ξ/(2L)) (Hoblit,
*Gust Loads on Aircraft*, eq. 3.4), variance σ²; the 1-cosine gust of MIL-F-8785C §3.7.4.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexrocket.aero.atmosphere import standard_atmosphere
from flexrocket.dynamics.environment import standard_atmosphere_table
from flexrocket.dynamics.tables import UniformTable
from flexrocket.dynamics.wind import DrydenTurbulence, Gust, WindModel, WindProfile, from_direction
from flexrocket.errors import ConfigError


def test_tabulated_atmosphere_matches_the_1976_model():
    tab = standard_atmosphere_table()
    z = np.random.default_rng(1).uniform(-5000, 199_000, 50_000)
    ref = standard_atmosphere(z)
    e_rho = np.abs(tab.density(z) / ref.density - 1)
    e_a = np.abs(tab.speed_of_sound(z) / ref.speed_of_sound - 1)
    # Within two table steps (10 m) of a layer boundary the Hermite cubic rounds the lapse-rate
    # corner: 2e-5 there; elsewhere the interpolation error is below 1e-9.
    # (the 1976 layers' bases in geometric altitude, and the upper model's pieces at 86, 100,
    # 110 and 150 km)
    bounds = np.array([11019.1, 20063.1, 32161.9, 47350.1, 51412.5, 71802.0, 86000.0,
                       91000.0, 100000.0, 110000.0, 120000.0, 150000.0])
    near = np.min(np.abs(z[:, None] - bounds[None, :]), axis=1) < 2.5 * tab.table.dx
    assert e_rho[~near].max() < 1e-8 and e_a[~near].max() < 1e-8
    assert e_rho.max() < 3e-5 and e_a.max() < 3e-5
    assert tab.gravity(0.0) == pytest.approx(9.80665)
    assert tab.gravity(10_000.0) == pytest.approx(ref.gravity[0] * 0 + 9.80665 *
                                                  (6356766 / 6366766) ** 2)


def test_uniform_table_hermite_is_exact_for_cubics():
    x = np.linspace(0, 3, 31)
    f = lambda s: 1 + 2 * s - 0.5 * s**2 + 0.1 * s**3  # noqa: E731
    t = UniformTable(0.0, 0.1, f(x)[:, None], (2 - x + 0.3 * x**2)[:, None])
    xs = np.random.default_rng(0).uniform(0, 3, 100)
    assert np.allclose(t(xs)[:, 0], f(xs), atol=1e-13)
    assert t(-1.0)[0] == pytest.approx(f(0.0)) and t(9.0)[0] == pytest.approx(f(3.0))


def test_wind_directions_are_meteorological():
    # A wind from the west (270°) blows toward the east (+x in I); from the north toward −y.
    assert np.allclose(from_direction(10.0, np.radians(270.0)), [10.0, 0.0, 0.0], atol=1e-12)
    assert np.allclose(from_direction(5.0, 0.0), [0.0, -5.0, 0.0], atol=1e-12)


def test_power_law_profile():
    p = WindProfile("power-law", speed=8.0, direction=np.radians(270.0), reference_height=10.0,
                    exponent=1 / 7)
    assert p.velocity(10.0)[0] == pytest.approx(8.0)
    assert p.velocity(640.0)[0] == pytest.approx(8.0 * 64 ** (1 / 7))
    assert p.velocity(-5.0)[0] == 0.0


def test_one_minus_cosine_gust():
    g = Gust(amplitude=10.0, length=100.0, start_time=2.0, direction=(0.0, 2.0, 0.0))
    assert np.allclose(g.direction, [0, 1, 0])
    x = np.array([-1.0, 0.0, 25.0, 50.0, 75.0, 100.0, 101.0])
    v = g.velocity(x)[:, 1]
    assert np.allclose(v, [0, 0, 5, 10, 5, 0, 0], atol=1e-12)
    w = WindModel(gusts=(g,))
    assert np.allclose(w.velocity(0.0, 350.0, [300.0])[1], 10.0)
    assert np.allclose(w.velocity(0.0, 350.0, [np.nan]), 0.0)  # not met yet
    with pytest.raises(ConfigError, match="length"):
        Gust(1.0, 0.0, 1.0)


@pytest.fixture(scope="module")
def turbulence():
    return DrydenTurbulence(intensity=(2.0, 3.0, 4.0), scale=(100.0, 200.0, 300.0), seed=7,
                            step=10.0, max_path=3e6)


def test_dryden_variances(turbulence):
    uvw = turbulence.samples()
    # 3e6 m of path is ~10⁴ scale lengths: the sample standard deviations are within ~2 %.
    assert uvw.std(axis=0) == pytest.approx([2.0, 3.0, 4.0], rel=0.04)


@pytest.mark.parametrize("comp, L", [(0, 100.0), (1, 200.0), (2, 300.0)])
def test_dryden_autocorrelations(turbulence, comp, L):
    y = turbulence.samples()[:, comp]
    var = np.var(y)
    for lag in (2, 10, 30):
        xi = lag * turbulence.grid_step
        r = np.mean(y[:-lag] * y[lag:]) / var
        ref = np.exp(-xi / L) if comp == 0 else np.exp(-xi / L) * (1 - xi / (2 * L))
        assert r == pytest.approx(ref, abs=0.03), (comp, lag)


def test_dryden_is_seeded_and_frozen_in_space():
    a = DrydenTurbulence(intensity=(1, 1, 1), seed=3, max_path=5000.0)
    b = DrydenTurbulence(intensity=(1, 1, 1), seed=3, max_path=5000.0)
    c = DrydenTurbulence(intensity=(1, 1, 1), seed=4, max_path=5000.0)
    s = np.linspace(0, 4000, 77)
    assert np.array_equal(a.velocity(s), b.velocity(s))
    assert not np.allclose(a.velocity(s), c.velocity(s))
    # u lies along the axis (default vertical: the launch direction of a vertical flight).
    frame = a.frame()
    assert np.allclose(frame[:, 0], [0, 0, 1]) and np.allclose(frame.T @ frame, np.eye(3))
    with pytest.raises(ConfigError, match="beyond the generated"):
        a.velocity(6000.0)


def test_a_scalar_lookup_is_the_vectorized_arithmetic():
    # `UniformTable.__call__`'s scalar path (Python floats) repeats `hermite` exactly, inside,
    # at the nodes, at and beyond both ends.
    from flexrocket.dynamics.environment import standard_atmosphere_table

    table = standard_atmosphere_table().table
    for z in (-6000.0, -5000.0, 0.0, 10.0, 1234.567, 85000.3, 199999.9, 200000.0, 2.5e5, 7,
              np.float64(3.3)):
        np.testing.assert_array_equal(table(z), table(np.asarray(z, dtype=float)))
