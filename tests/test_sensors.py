"""Sensor models (`control.sensors`) against IEEE Std 952-1997 (annex C): the Allan deviation
of white noise of density N falls as N/√τ, that of a bias random walk of density K rises as
K√(τ/3); the simulated gyro's noise in a flight has the configured statistics."""

from __future__ import annotations

import numpy as np
import pytest

from flexrocket.control.sensors import (
    SensorChannels,
    SensorModel,
    SensorSpec,
    allan_deviation,
    allan_model,
)
from flexrocket.errors import ConfigError


def test_the_gyro_at_rest_has_the_allan_deviation_of_its_noise_and_bias_walk(validation):
    """A gyro at rest (ideal reading 0) sampled at 100 Hz for 2500 s on its four channels
    (independent streams): their mean overlapping Allan variance against N²/τ + K²τ/3 from
    0.02 s to 10 s — white noise below the
    crossover √3 N/K = 0.87 s, the bias walk above — within 10 % (the estimate's own scatter
    over 16 seeds: 1.7 % at τ = 10 s, 0.5 % at 1 s, its mean within 0.3 % of the model)."""
    N, K, rate = 1e-3, 2e-3, 100.0
    ch = SensorChannels(SensorModel(noise_density=N, bias_instability=K), 4, 1 / rate, 7)
    zero = np.zeros(4)
    x = np.array([ch.read(zero) for _ in range(250_000)])  # four channels of 2500 s each
    want = np.logspace(np.log10(0.02), 1.0, 13)
    taus = allan_deviation(x[:, 0], rate, want)[0]  # rounded to whole samples
    avar = np.mean([allan_deviation(x[:, i], rate, want)[1] ** 2 for i in range(4)], axis=0)
    ratio = np.sqrt(avar) / allan_model(taus, N, K)
    assert np.all(np.abs(ratio - 1) < 0.10), ratio
    white = ratio[taus < 0.1]
    assert np.all(np.abs(white - 1) < 0.02)  # many averages: tight
    validation("gyro noise: Allan deviation (white and bias-walk)", "IEEE Std 952-1997 "
               "annex C: sqrt(N^2/tau + K^2 tau/3)", float(np.max(np.abs(ratio - 1))), "10 %")


def test_scale_factor_bias_quantization_and_saturation_apply_in_order():
    m = SensorModel(bias=0.01, scale_factor=0.1, quantization=0.05, range=1.0)
    ch = SensorChannels(m, 3, 0.01, 0)
    out = ch.read(np.array([0.5, 2.0, -0.3]))
    # (1.1 · 0.5 + 0.01) = 0.56 → 0.55; 2.21 → 1.0; −0.32 → −0.3
    assert np.allclose(out, [0.55, 1.0, -0.3])
    assert np.array_equal(SensorChannels(SensorModel(), 2, 0.01, 0).read([1.0, 2.0]),
                          [1.0, 2.0])


def test_a_run_repeats_with_its_seed_and_the_flown_noise_has_its_density(example_case):
    """The same seed gives the same readings; the readings less the noise-free ones (a
    controller that commands nothing: the same trajectory) have σ = N √rate."""
    from flexrocket.control.actuators import ActuatorSpec
    from flexrocket.control.controllers import CallableController

    N, rate = 1e-3, 400.0
    opts = example_case.solver_options(max_time=2.0)

    def fly(model, seed):
        return example_case.fly(rigid=True, options=opts, seed=seed,
                                controller=CallableController(lambda t, r: {}, rate),
                                sensors=[SensorSpec("g", "gyro@station:1.0m", model)],
                                actuators=[ActuatorSpec("gim", "tvc")]).dataset
    a = fly(SensorModel(noise_density=N), 5)
    b = fly(SensorModel(noise_density=N), 5)
    c = fly(SensorModel(), 5)
    assert np.array_equal(a["reading_g_y"].values, b["reading_g_y"].values)
    noise = a["reading_g_y"].values - c["reading_g_y"].values
    assert np.std(noise) == pytest.approx(N * np.sqrt(rate), rel=0.05)
    assert a["reading_g_y"].attrs["units"] == "rad/s"


def test_bad_sensor_settings_are_named():
    with pytest.raises(ConfigError, match="noise_density"):
        SensorModel(noise_density=-1.0)
    with pytest.raises(ConfigError, match="rate"):
        SensorModel(rate=0.0)
    with pytest.raises(ConfigError, match="9 samples"):
        allan_deviation(np.zeros(5), 100.0)
    with pytest.raises(ConfigError, match="needs at least"):
        allan_deviation(np.zeros(100), 100.0, [1.0])
