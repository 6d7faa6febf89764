"""Tests of the measurement-noise estimate that normalises the attention model."""

from __future__ import annotations

import numpy as np
import pytest

from learner.observe.noise_scale import (
    DEFAULT_SCALE_FLOOR,
    RunningNoiseScale,
    normalisation_scale,
    robust_noise_std,
)


def noisy_ramps(n_steps: int, sigma: np.ndarray, seed: int) -> np.ndarray:
    """White Gaussian noise of std ``sigma`` (M,) on smooth ramps of different slopes."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_steps)[:, None]
    slopes = np.linspace(-0.5, 2.0, sigma.size)
    return 3.0 + slopes * t + 1e-4 * t**1.5 + rng.normal(0.0, 1.0, (n_steps, sigma.size)) * sigma


def test_batch_estimate_recovers_sigma_on_ramps() -> None:
    sigma = np.array([1e-3, 0.05, 0.5, 20.0])
    est = robust_noise_std(noisy_ramps(20_000, sigma, seed=0))
    np.testing.assert_allclose(est, sigma, rtol=0.03)


def test_running_estimate_agrees_with_batch_and_truth() -> None:
    """20,000 samples: the histogram median is within 5 % of the batch median and of sigma."""
    sigma = np.array([1e-3, 0.05, 0.5, 20.0])
    x = noisy_ramps(20_000, sigma, seed=1)
    running = RunningNoiseScale(sigma.size)
    for row in x:
        running.update(row)
    np.testing.assert_array_equal(running.count, np.full(sigma.size, x.shape[0] - 2))
    np.testing.assert_allclose(running.std(), robust_noise_std(x), rtol=0.05)
    np.testing.assert_allclose(running.std(), sigma, rtol=0.05)


def test_missing_samples_only_drop_their_triples() -> None:
    sigma = np.array([0.1, 0.1])
    x = noisy_ramps(5_000, sigma, seed=2)
    x[::7, 0] = np.nan
    x[100:3000, 1] = np.nan
    running = RunningNoiseScale(2)
    for row in x:
        running.update(row)
    valid = ~np.isnan(x)
    complete = valid[2:] & valid[1:-1] & valid[:-2]
    np.testing.assert_array_equal(running.count, complete.sum(axis=0))
    np.testing.assert_allclose(robust_noise_std(x), sigma, rtol=0.1)
    np.testing.assert_allclose(running.std(), sigma, rtol=0.1)


def test_wrapped_angles_need_the_mask() -> None:
    """A bearing turning at 0.3 rad/sample crosses +-pi every 21 samples; without the mask every
    crossing adds a 2 pi second difference (about 5 % of them, enough to bias the median)."""
    rng = np.random.default_rng(3)
    t = np.arange(10_000)
    raw = np.angle(np.exp(1j * (0.3 * t + rng.normal(0, 0.02, t.size))))[:, None]
    angular = np.array([True])
    np.testing.assert_allclose(robust_noise_std(raw, angular), 0.02, rtol=0.05)
    assert robust_noise_std(raw)[0] > 1.05 * 0.02
    running = RunningNoiseScale(1, angular=angular)
    for row in raw:
        running.update(row)
    np.testing.assert_allclose(running.std(), 0.02, rtol=0.05)


def test_no_data_gives_nan_and_noiseless_gives_the_floor() -> None:
    x = np.column_stack([np.full(50, np.nan), np.arange(50.0)])
    est = robust_noise_std(x)
    assert np.isnan(est[0]) and est[1] == 0.0
    assert np.isnan(robust_noise_std(x[:2])).all()
    running = RunningNoiseScale(2)
    assert np.isnan(running.std()).all()
    for row in x:
        running.update(row)
    assert np.isnan(running.std()[0]) and running.std()[1] < running.lo
    scale = normalisation_scale(est)
    assert np.isnan(scale[0]) and scale[1] == DEFAULT_SCALE_FLOOR
    np.testing.assert_array_equal(normalisation_scale(np.array([0.1, 0.0]), 2.0, 1e-3), [0.2, 1e-3])


def test_overflow_saturates_at_hi() -> None:
    running = RunningNoiseScale(1, lo=1e-3, hi=1.0, bins_per_decade=4)
    rng = np.random.default_rng(4)
    for v in rng.normal(0, 100.0, 200):
        running.update(np.array([v]))
    assert running.std()[0] == pytest.approx(1.0 / (0.6744897501960817 * np.sqrt(6)))


def test_validation_names_the_bad_value() -> None:
    with pytest.raises(ValueError, match=r"\(10,\)"):
        robust_noise_std(np.zeros(10))
    with pytest.raises(ValueError, match="inf"):
        robust_noise_std(np.array([[0.0], [np.inf], [1.0]]))
    with pytest.raises(ValueError, match=r"\(2,\)"):
        robust_noise_std(np.zeros((10, 3)), angular=np.array([True, False]))
    with pytest.raises(TypeError, match="bool"):
        robust_noise_std(np.zeros((10, 2)), angular=np.array([1, 0]))
    running = RunningNoiseScale(3)
    with pytest.raises(ValueError, match=r"\(2,\)"):
        running.update(np.zeros(2))
    with pytest.raises(ValueError, match=r"lo=1\.0, hi=0\.5"):
        RunningNoiseScale(3, lo=1.0, hi=0.5)
    with pytest.raises(ValueError, match="n_vars must be >= 1, got 0"):
        RunningNoiseScale(0)
    with pytest.raises(ValueError, match=r"multiple .*-1"):
        normalisation_scale(np.ones(2), multiple=-1.0)
    with pytest.raises(ValueError, match=r"floor .*0\.0"):
        normalisation_scale(np.ones(2), floor=0.0)
    with pytest.raises(ValueError, match="std"):
        normalisation_scale(np.array([-0.1, 1.0]))
