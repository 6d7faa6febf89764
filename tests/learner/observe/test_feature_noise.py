"""Tests of the predicted noise of every demonstrator-centric variable
(`learner.observe.feature_noise`): against central finite differences through the feature
computation itself, and against the spread of the variables when the camera readings are actually
noisy."""

from __future__ import annotations

import numpy as np
import pytest

from demonstrators import record
from learner.observe.feature_noise import CameraNoise, feature_noise_std
from learner.observe.features import ANGULAR, FEATURES, Geometry, relational_features
from msl_env import observation_layout, wrap_angle

LAYOUT = observation_layout("observer")
CAMERA = CameraNoise()
RELATIONAL = FEATURES[:-1]
ANGLES = np.array([name in ANGULAR for name in RELATIONAL])


def readings(camera: CameraNoise, obs: np.ndarray) -> list[tuple[int, np.ndarray]]:
    """(column, per-sample std) of every camera reading of the ball, both robots and both goals,
    the receiver's heading included (no variable uses it)."""
    g = Geometry()
    r, rb = g.robot_radius, g.ball_radius
    out = []
    for obj, offset in (
        ("ball", r + rb),
        ("passer", 2 * r),
        ("receiver", 2 * r),
        ("opponent_goal", r),
        ("own_goal", r),
    ):
        centre = obs[:, LAYOUT.index(f"{obj}.distance")] + offset
        out.append(
            (LAYOUT.index(f"{obj}.distance"), camera.distance + camera.distance_per_m * centre)
        )
        out.append((LAYOUT.index(f"{obj}.bearing"), camera.bearing + camera.bearing_per_m * centre))
        if obj in ("passer", "receiver"):
            out.append((LAYOUT.index(f"{obj}.heading"), np.full(len(obs), camera.heading)))
    return out


def finite_difference_std(obs: np.ndarray, camera: CameraNoise, step: float = 1e-5) -> np.ndarray:
    """First-order propagation by central differences of `relational_features` per reading."""
    obs = obs.astype(float)  # recorded observations are float32: too coarse for the step
    base = relational_features(obs)
    variance = np.zeros_like(base)
    for column, std in readings(camera, obs):
        up, down = obs.copy(), obs.copy()
        up[:, column] += step
        down[:, column] -= step
        diff = relational_features(up) - relational_features(down)
        diff[:, ANGLES] = wrap_angle(diff[:, ANGLES])
        variance += np.nan_to_num(diff / (2 * step) * std[:, None]) ** 2
    return np.where(np.isnan(base), np.nan, np.sqrt(variance))


@pytest.fixture(scope="module")
def episodes():
    return [e.observations for b in ("pass", "shoot") for e in record(b, 3, seed=4).episodes()]


def test_exact_derivatives_equal_finite_differences_of_the_features(episodes) -> None:
    """On 3 passes and 3 shots (every sample, occlusions included), the predicted std of every
    relational variable equals central finite differences through `relational_features` to
    1e-6 relative, NaN exactly where the variable is undefined (some are)."""
    for obs in episodes:
        got = feature_noise_std(obs, CAMERA)[:, :-1]
        expected = finite_difference_std(obs, CAMERA)
        assert np.array_equal(np.isnan(got), np.isnan(expected))
        np.testing.assert_allclose(got, expected, rtol=1e-6)
    assert any(np.isnan(feature_noise_std(o, CAMERA)).any() for o in episodes)


def test_the_prediction_matches_the_spread_of_noisy_readings(episodes) -> None:
    """One scene (all objects seen), 4000 copies with Gaussian noise on every reading at the
    camera model's std: each variable's sample std is the predicted one within 4 % (the
    estimate's own error is 1.1 %; measured: at most 1.3 %)."""
    obs = episodes[0]
    row = next(t for t in range(len(obs)) if np.isfinite(relational_features(obs[t : t + 1])).all())
    scene = obs[row : row + 1].astype(float)
    rng = np.random.default_rng(0)
    noisy = np.repeat(scene, 4000, axis=0)
    for column, std in readings(CAMERA, scene):
        noisy[:, column] += rng.normal(0.0, std[0], len(noisy))
    values = relational_features(noisy)
    centred = values - relational_features(scene)
    centred[:, ANGLES] = wrap_angle(centred[:, ANGLES])
    predicted = feature_noise_std(scene, CAMERA)[0, :-1]
    np.testing.assert_allclose(centred.std(axis=0), predicted, rtol=0.04)
    assert (predicted > 1e-3).all()  # every variable is noisy, none trivially 0
