"""Ball velocity from a robot's own camera and odometry (ego-motion compensated).

A robot sees the ball in its own, moving frame. Between two samples it moved by its odometry
velocity and turned by its turn rate, so the previous ball position is first carried into the
current frame; the difference is then the ball's ground velocity (expressed in the current body
frame). Finite differences of noisy positions are noisy (about 0.6 m/s for 2 cm noise at 20 Hz),
so the estimate is exponentially smoothed; `smoothing` is the weight of the newest difference.
The batch function and the online class give the same numbers (to rounding, 1e-12).
"""

from __future__ import annotations

import numpy as np

DEFAULT_SMOOTHING = 0.3
"""Weight of the newest finite difference (about a 6-sample memory)."""


def _carry(previous: np.ndarray, odometry: np.ndarray, dt: float) -> np.ndarray:
    """Express `previous` (..., 2) body-frame points in the frame reached after moving `dt`
    with body velocity odometry (..., 3: vx, vy, turn rate), using the mid-step heading."""
    turn = odometry[..., 2] * dt
    shifted = previous - odometry[..., :2] * dt
    c, s = np.cos(-turn), np.sin(-turn)
    return np.stack(
        [c * shifted[..., 0] - s * shifted[..., 1], s * shifted[..., 0] + c * shifted[..., 1]], -1
    )


def _check_smoothing(smoothing: float) -> None:
    if not 0.0 < smoothing <= 1.0:
        raise ValueError(f"smoothing must be in (0, 1], got {smoothing}")


def ego_velocity(
    points: np.ndarray,
    odometry: np.ndarray,
    visible: np.ndarray,
    dt: float,
    smoothing: float = DEFAULT_SMOOTHING,
) -> np.ndarray:
    """Ground velocity (T, 2) of a point seen at body-frame `points` (T, 2) by a robot with
    `odometry` (T, 3); NaN until two consecutive visible samples exist and after a miss.

    The odometry of sample t is the velocity over the step that led to it. Vectorised: as a
    complex number, the smoothed velocity follows v_t = a raw_t + (1 - a) e^(-i turn_t) v_(t-1)
    (restarting at v = raw after a miss), a linear recurrence solved by a log2(T)-step parallel
    prefix scan."""
    _check_smoothing(smoothing)
    points = np.asarray(points, dtype=float)
    odometry = np.asarray(odometry, dtype=float)
    visible = np.asarray(visible, dtype=bool)
    out = np.full(points.shape, np.nan)
    valid = np.zeros(len(points), dtype=bool)  # a finite difference exists at t
    valid[1:] = visible[1:] & visible[:-1]
    if not valid.any():
        return out
    raw = np.zeros(len(points), dtype=complex)
    difference = (points[1:] - _carry(points[:-1], odometry[1:], dt)) / dt
    raw[1:] = difference[:, 0] + 1j * difference[:, 1]
    continues = valid & np.r_[False, valid[:-1]]
    gain = np.where(continues, (1.0 - smoothing) * np.exp(-1j * odometry[:, 2] * dt), 0.0)
    value = np.where(continues, smoothing * raw, np.where(valid, raw, 0.0))
    step = 1
    while step < len(points):  # (gain, value) pairs compose as (g1 g2, g2 v1 + v2)
        g = gain[step:]
        restarted = g == 0  # nothing before a restart counts (not even a NaN: 0 * NaN is NaN)
        value[step:] = value[step:] + np.where(restarted, 0.0, g * value[:-step])
        gain[step:] = np.where(restarted, 0.0, g * gain[:-step])
        step *= 2
    out[valid] = np.stack([value.real, value.imag], axis=-1)[valid]
    return out


class BallTracker:
    """Online form of `ego_velocity`: one sample in, the smoothed velocity (or None) out."""

    def __init__(self, dt: float, smoothing: float = DEFAULT_SMOOTHING):
        _check_smoothing(smoothing)
        self.dt = dt
        self.smoothing = smoothing
        self.reset()

    def reset(self) -> None:
        self._last: np.ndarray | None = None
        self.velocity: np.ndarray | None = None

    def update(self, point: np.ndarray | None, odometry: np.ndarray) -> np.ndarray | None:
        if point is None:
            self._last = None
            self.velocity = None
            return None
        point = np.asarray(point, dtype=float)
        if self._last is not None:
            carried = _carry(self._last, np.asarray(odometry, dtype=float), self.dt)
            raw = (point - carried) / self.dt
            if self.velocity is None:
                self.velocity = raw
            else:
                self.velocity = self.smoothing * raw + (1.0 - self.smoothing) * _carry(
                    self.velocity, np.concatenate([[0.0, 0.0], np.asarray(odometry)[2:3]]), self.dt
                )
        self._last = point
        return self.velocity
