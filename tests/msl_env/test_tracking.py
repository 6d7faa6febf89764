"""Tests of the ego-motion compensated ball velocity (`msl_env.tracking`): the vectorised batch
form against the online tracker, and against a known ground velocity."""

from __future__ import annotations

import numpy as np
import pytest

from msl_env.tracking import BallTracker, ego_velocity

DT = 0.05


def online(points, odometry, visible, smoothing):
    tracker = BallTracker(DT, smoothing)
    out = np.full(points.shape, np.nan)
    for t in range(len(points)):
        v = tracker.update(points[t] if visible[t] else None, odometry[t])
        if v is not None:
            out[t] = v
    return out


@pytest.mark.parametrize("smoothing", [0.05, 0.3, 0.9, 1.0])
def test_batch_equals_the_online_tracker_with_gaps(smoothing) -> None:
    """400 samples of a wandering ball seen by a turning, driving robot, with misses (single
    and runs): the scan gives the tracker's velocities to 1e-12 m/s, NaN exactly where it
    gives none."""
    rng = np.random.default_rng(int(smoothing * 100))
    n = 400
    points = np.cumsum(rng.normal(0, 0.05, (n, 2)), axis=0) + np.array([2.0, 1.0])
    odometry = np.stack([rng.normal(0, 1, n), rng.normal(0, 1, n), rng.normal(0, 2, n)], -1)
    visible = rng.random(n) > 0.1
    visible[100:130] = False
    expected = online(points, odometry, visible, smoothing)
    got = ego_velocity(points, odometry, visible, DT, smoothing)
    assert np.array_equal(np.isnan(got), np.isnan(expected))
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
    assert np.isfinite(got).sum() > 250


def test_a_bad_odometry_sample_spoils_the_velocity_only_until_the_next_miss() -> None:
    """A NaN turn rate at sample 50 makes the tracker's velocity NaN from there on; a miss at
    100 restarts it: the batch form does the same (finite again from 102, as the tracker)."""
    n = 200
    points = np.tile([2.0, 1.0], (n, 1)) + 0.01 * np.arange(n)[:, None]
    odometry = np.zeros((n, 3))
    odometry[50, 2] = np.nan
    visible = np.ones(n, dtype=bool)
    visible[100] = False
    expected = online(points, odometry, visible, 0.3)
    got = ego_velocity(points, odometry, visible.tolist(), DT)  # a list is accepted too
    assert np.isnan(got[50:102]).all() and np.isfinite(got[102:]).all()
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)


def test_a_ball_rolling_past_a_spinning_robot_reads_its_ground_speed() -> None:
    """A ball rolling at 1.5 m/s seen by a robot spinning in place at 2 rad/s: after the
    smoothing settles, the estimated speed is 1.5 m/s (to 1e-9; no noise)."""
    n, w = 200, 2.0
    t = np.arange(n) * DT
    ground = np.stack([-1.0 + 1.5 * t, np.full(n, 0.5)], -1)  # world frame, robot at origin
    heading = w * t
    c, s = np.cos(-heading), np.sin(-heading)
    body = np.stack([c * ground[:, 0] - s * ground[:, 1], s * ground[:, 0] + c * ground[:, 1]], -1)
    odometry = np.tile([0.0, 0.0, w], (n, 1))
    v = ego_velocity(body, odometry, np.ones(n, dtype=bool), DT)
    speed = np.hypot(v[:, 0], v[:, 1])
    assert np.isnan(speed[0])
    np.testing.assert_allclose(speed[100:], 1.5, atol=1e-9)


def test_a_bad_smoothing_is_refused_by_value() -> None:
    with pytest.raises(ValueError, match="smoothing must be in \\(0, 1\\], got 0"):
        ego_velocity(np.zeros((3, 2)), np.zeros((3, 3)), np.ones(3, dtype=bool), DT, 0.0)
