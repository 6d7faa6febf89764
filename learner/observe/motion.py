"""Is the demonstrator acting, and did it just kick? Cues the observer reads from its own view.

**Acting.** Attention also rises at things the demonstrator does not do: the ball rolling on
after a kick, the receiver stopping it. Those are *consequences* (the result of the behaviour,
which the hierarchy later reproduces), not sub-behaviours to learn. The observer therefore
tracks the demonstrator's own motion: it dead-reckons its own pose from odometry (trapezoidal
integration) so that the demonstrator's observed position and heading can be expressed in one
fixed frame, then measures the displacement and the heading change over a window. The
demonstrator is *acting* at sample t when it translated faster than `speed` or turned faster
than `turn_rate` anywhere within `window` samples of t (the dilation covers the attention
window, which lags the break it reports, and the moment the demonstrator comes to rest).

**Kicks.** The kick is an innate primitive of every robot, not something to discover: a kick is
recognised when the ball, which sat within `kick_reach` of the demonstrator, moves faster than
`kick_speed` one sample later. The primitive explains the attention its kick raises (see
`learner.observe.watcher`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learner.observe.features import Geometry, _Scene, feature_index


@dataclass(frozen=True)
class MotionConfig:
    """Thresholds of the acting and kick cues: above their noise, below purposeful motion."""

    speed: float = 0.3
    """Translation speed (m/s) above which the demonstrator moves; the noise of the 0.5 s
    displacement estimate from 3-6 m away is about 0.1 m/s."""
    turn_rate: float = 0.4
    """Turn rate (rad/s) above which the demonstrator turns."""
    window: int = 10
    """Samples over which displacement is measured, and by which acting is dilated."""
    kick_speed: float = 1.5
    """Ball speed (m/s) that marks a kick; a dribbled ball moves at most about 0.7 m/s."""
    kick_reach: float = 0.25
    """Ball-to-demonstrator distance (m) from which a kick can have launched the ball."""

    def __post_init__(self) -> None:
        for name in ("speed", "turn_rate", "kick_speed", "kick_reach"):
            if not getattr(self, name) > 0:
                raise ValueError(f"MotionConfig.{name} must be > 0, got {getattr(self, name)!r}")
        if not (isinstance(self.window, int) and self.window >= 1):
            raise ValueError(f"MotionConfig.window must be an int >= 1, got {self.window!r}")


def dead_reckoning(odometry: np.ndarray, dt: float) -> np.ndarray:
    """Poses (T, 3: x, y, heading) of a robot in the frame of its first sample, integrating its
    body-frame odometry (T, 3: vx, vy, turn rate) with the trapezoidal rule."""
    odometry = np.asarray(odometry, dtype=float)
    mean = 0.5 * (odometry[1:] + odometry[:-1])
    heading = np.concatenate([[0.0], np.cumsum(mean[:, 2] * dt)])
    mid = heading[:-1] + 0.5 * mean[:, 2] * dt
    step = (mean[:, 0] + 1j * mean[:, 1]) * np.exp(1j * mid) * dt
    position = np.concatenate([[0j], np.cumsum(step)])
    return np.stack([position.real, position.imag, heading], axis=1)


def motion_masks(
    observations: np.ndarray, demonstrator: str, config: MotionConfig, geometry: Geometry
) -> tuple[np.ndarray, np.ndarray]:
    """(T,) bool each: over the last `config.window` samples the demonstrator translated faster
    than `config.speed` or turned faster than `config.turn_rate` (``moving``), and translated
    faster than `config.speed` (``translating``)."""
    scene = _Scene(np.asarray(observations, dtype=float), geometry)
    pose = dead_reckoning(scene.odometry, geometry.dt)
    frame = np.exp(1j * pose[:, 2])
    where = scene.robot[demonstrator] * frame + pose[:, 0] + 1j * pose[:, 1]
    heading = scene.heading[demonstrator] + pose[:, 2]
    k = config.window
    span = k * geometry.dt
    moving = np.zeros(len(where), dtype=bool)
    translating = np.zeros(len(where), dtype=bool)
    if len(where) > k:
        with np.errstate(invalid="ignore"):
            speed = np.abs(where[k:] - where[:-k]) / span
            turn = np.abs(np.angle(np.exp(1j * (heading[k:] - heading[:-k])))) / span
            translating[k:] = speed > config.speed
            moving[k:] = translating[k:] | (turn > config.turn_rate)
    return moving, translating


def acting_mask(moving: np.ndarray, config: MotionConfig) -> np.ndarray:
    """(T,) bool: the demonstrator is moving or turning within `config.window` samples of t."""
    acting = moving.copy()
    for d in range(1, config.window + 1):
        acting[:-d] |= moving[d:]
        acting[d:] |= moving[:-d]
    return acting


def onsets(moving: np.ndarray) -> np.ndarray:
    """(T,) bool: the samples where the demonstrator starts to move after standing still."""
    out = np.zeros(len(moving), dtype=bool)
    out[1:] = moving[1:] & ~moving[:-1]
    return out


def take_offs(
    features: np.ndarray, kicks: np.ndarray, config: MotionConfig, gap: int
) -> np.ndarray:
    """(T,) bool: for each recognised kick, the last sample of the `gap` before it at which the
    ball (last seen) still sat within `kick_reach` of the demonstrator: the state in which the
    demonstrator invoked the kick, the end of whatever it did before (the kick is recognised a
    few samples after its impulse)."""
    near = within_reach(features, config)
    out = np.zeros(len(features), dtype=bool)
    for t in np.flatnonzero(kicks):
        before = np.flatnonzero(near[max(t - gap, 0) : t])
        out[max(t - gap, 0) + before[-1] if before.size else max(t - gap, 0)] = True
    return out


def ball_released(features: np.ndarray, take_off: np.ndarray, config: MotionConfig) -> np.ndarray:
    """(T,) bool: from just after each take-off until the ball (last seen) is within `kick_reach`
    of the demonstrator again: where the ball is, whatever the kicker does meanwhile, is the
    kick's doing rather than the end of a sub-behaviour."""
    near = within_reach(features, config)
    out = np.zeros(len(features), dtype=bool)
    for t in np.flatnonzero(take_off):
        regained = np.flatnonzero(near[t + 1 :])
        out[t + 1 : t + 1 + regained[0] if regained.size else len(features)] = True
    return out


def within_reach(features: np.ndarray, config: MotionConfig) -> np.ndarray:
    """(T,) bool: the ball, where last seen, sits within `kick_reach` of the demonstrator
    (False before it was first seen)."""
    with np.errstate(invalid="ignore"):
        return _last_seen_ball_distance(features) < config.kick_reach


def _last_seen_ball_distance(features: np.ndarray) -> np.ndarray:
    """(T,) the ball's distance where last seen (a ball hidden behind the kicker still counts as
    where it was); NaN before it was first seen."""
    distance = features[:, feature_index("ball_distance")]
    seen = np.where(np.isnan(distance), -1, np.arange(len(distance)))
    last_seen = np.maximum.accumulate(seen)
    with np.errstate(invalid="ignore"):
        return np.where(last_seen >= 0, distance[np.maximum(last_seen, 0)], np.nan)


def rests(translating: np.ndarray, seen: np.ndarray, window: int) -> np.ndarray:
    """(T,) bool: the samples where the demonstrator stops after translating for at least
    `window` samples (turning in place to watch, or a blip of the motion cue while the observer
    turns fast, is no stop), seen throughout the last `window` samples (an occlusion stops the
    motion cue too, but the demonstrator did not stop)."""
    out = np.zeros(len(translating), dtype=bool)
    if len(translating) > window:
        sustained = np.lib.stride_tricks.sliding_window_view(translating, window)[:-1].all(axis=1)
        out[window:] = sustained & ~translating[window:]
    unseen = np.flatnonzero(~np.asarray(seen, dtype=bool))
    for t in unseen:
        out[t : t + window + 1] = False
    return out


def kick_mask(features: np.ndarray, config: MotionConfig, lookback: int = 4) -> np.ndarray:
    """(T,) bool: kicks, each recognised at the first of two consecutive samples at which the
    ball moves faster than `kick_speed` after sitting within `kick_reach` of the demonstrator
    (last seen distance, so a ball hidden behind the kicker still counts) during the `lookback`
    samples before; the smoothed ball speed needs a few samples to rise after the impulse. Two
    samples, so one unsmoothed difference right after the ball reappears is no kick; no second
    kick within `window` samples (the kicker recharges for 0.5 s)."""
    speed = features[:, feature_index("ball_speed")]
    near = within_reach(features, config)
    with np.errstate(invalid="ignore"):
        fast = speed > config.kick_speed
    sustained = fast.copy()
    sustained[:-1] &= fast[1:]
    sustained[-1] = False
    recently_near = np.zeros(len(features), dtype=bool)
    for d in range(1, lookback + 1):
        recently_near[d:] |= near[:-d]
    candidates = np.flatnonzero(sustained & recently_near)
    kicks = np.zeros(len(features), dtype=bool)
    last = -(10**9)
    for t in candidates:
        if t - last > config.window:
            kicks[t] = True
            last = t
    return kicks
