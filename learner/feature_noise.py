"""How noisy each demonstrator-centric variable is, sample by sample, from the observer's camera.

The attention model compares a local linear fit's residual variance with the variable's noise
(`learner.attention`), so it needs the noise level. A single global level per variable is wrong
here: the noise of a derived variable depends on the geometry. The angle from the demonstrator
to the ball is the direction of a 0.4 m vector when the demonstrator is at the ball, but of a 3 m
vector during its approach, so the same camera noise makes it 7 times noisier at contact. A global
scale then leaves the reliability hovering in its sensitive range during contact, and its chi-square
fluctuations read as attention.

The observer knows its own camera (`msl_env.SensorConfig`: distance and bearing noise growing
with range, heading noise), so it propagates that model through the feature computation by
first-order error propagation: a central finite difference of every variable with respect to
every camera reading it uses, vectorised over the samples. ``ball_speed`` comes from a smoothed
finite difference of the ball position; its std follows from the position noise and the
smoothing. A global per-variable calibration factor, the median ratio of the actual second
differences to the predicted noise (`learner.noise_scale.robust_noise_std` with a reference),
absorbs what the first-order model misses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learner.features import ANGULAR, FEATURES, Geometry, relational_features
from msl_env import SensorConfig, observation_layout, wrap_angle
from msl_env.tracking import DEFAULT_SMOOTHING

_RELATIONAL = len(FEATURES) - 1
_ANGULAR_REL = np.array([name in ANGULAR for name in FEATURES[:_RELATIONAL]])
_STEP = 1e-4  # finite-difference step, m or rad: far below the noise, far above round-off


@dataclass(frozen=True)
class CameraNoise:
    """The observer's model of its own camera: std = base + per_m x (centre distance)."""

    distance: float = 0.005
    distance_per_m: float = 0.005
    bearing: float = 0.005
    bearing_per_m: float = 0.0
    heading: float = 0.015

    @classmethod
    def from_sensor(cls, sensor: SensorConfig) -> CameraNoise:
        if not sensor.noise:
            return cls(1e-4, 0.0, 1e-4, 0.0, 1e-4)  # a noiseless camera still has a resolution
        return cls(
            sensor.distance_noise,
            sensor.distance_noise_per_m,
            sensor.bearing_noise,
            sensor.bearing_noise_per_m,
            sensor.heading_noise,
        )


def feature_noise_std(
    observations: np.ndarray,
    camera: CameraNoise,
    subject: str = "passer",
    receiver: str = "receiver",
    geometry: Geometry | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
) -> np.ndarray:
    """(T, len(FEATURES)) predicted noise std of every variable of `subject`, per sample; NaN
    where the variable itself is undefined (an object unseen)."""
    geometry = geometry or Geometry()
    obs = np.asarray(observations, dtype=float)
    if obs.ndim != 2:
        raise ValueError(f"observations must be (T, D), got shape {obs.shape}")
    layout = observation_layout("observer")
    r, rb = geometry.robot_radius, geometry.ball_radius
    readings = []  # (column, per-sample std)
    for obj, offset in (
        ("ball", r + rb),
        (subject, 2 * r),
        (receiver, 2 * r),
        ("opponent_goal", r),
    ):
        centre = obs[:, layout.index(f"{obj}.distance")] + offset
        readings.append(
            (layout.index(f"{obj}.distance"), camera.distance + camera.distance_per_m * centre)
        )
        readings.append(
            (layout.index(f"{obj}.bearing"), camera.bearing + camera.bearing_per_m * centre)
        )
        if obj in (subject, receiver):
            readings.append((layout.index(f"{obj}.heading"), np.full(len(obs), camera.heading)))
    perturbed = np.repeat(obs[None], 2 * len(readings), axis=0)
    for k, (column, _) in enumerate(readings):
        perturbed[2 * k, :, column] += _STEP
        perturbed[2 * k + 1, :, column] -= _STEP
    flat = relational_features(perturbed.reshape(-1, obs.shape[1]), subject, receiver, geometry)
    values = flat.reshape(len(readings), 2, len(obs), _RELATIONAL)
    diff = values[:, 0] - values[:, 1]
    diff[..., _ANGULAR_REL] = wrap_angle(diff[..., _ANGULAR_REL])
    stds = np.stack([std for _, std in readings])[:, :, None]
    variance = np.nansum((diff / (2 * _STEP) * stds) ** 2, axis=0)
    base = relational_features(obs, subject, receiver, geometry)
    out = np.empty((len(obs), len(FEATURES)))
    out[:, :_RELATIONAL] = np.where(np.isnan(base), np.nan, np.sqrt(variance))
    out[:, -1] = _ball_speed_std(obs, camera, geometry, smoothing)
    return out


def _ball_speed_std(
    obs: np.ndarray, camera: CameraNoise, geometry: Geometry, smoothing: float
) -> np.ndarray:
    """Std of the smoothed finite-difference ball speed: position noise (radial and tangential)
    times sqrt(2) / dt for a difference, times sqrt(a / (2 - a)) for exponential smoothing."""
    layout = observation_layout("observer")
    centre = obs[:, layout.index("ball.distance")] + geometry.robot_radius + geometry.ball_radius
    radial = camera.distance + camera.distance_per_m * centre
    tangential = centre * (camera.bearing + camera.bearing_per_m * centre)
    position = np.hypot(radial, tangential)
    std = position * np.sqrt(2.0) / geometry.dt * np.sqrt(smoothing / (2.0 - smoothing))
    return np.where(obs[:, layout.index("ball.visible")] > 0.5, std, np.nan)
