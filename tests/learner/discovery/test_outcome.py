"""The result region (`learner.discovery.outcome`): the demonstrations that end alike, not the
failed ones, bound it."""

from __future__ import annotations

import numpy as np

from learner.discovery.outcome import ending_alike

# Recording seed 202's 41 shots, the ball's true distance to the goal at their last sample:
# 32 in or at the goal mouth, 9 missed or out of play.
SEED_202 = np.array(
    [
        *(0.03, 0.04, 0.1, 0.11, 0.12, 0.16, 0.23, 0.24, 0.25, 0.26, 0.28, 0.28, 0.29, 0.3),
        *(0.31, 0.37, 0.39, 0.41, 0.43, 0.44, 0.46, 0.48, 0.49, 0.51, 0.55, 0.58, 0.58, 0.66),
        *(0.67, 0.7, 0.71, 0.72, 1.74, 3.34, 4.84, 5.59, 6.05, 6.13, 6.85, 7.65, 8.37),
    ]
)


def test_failed_demonstrations_far_out_from_the_rest_do_not_end_alike() -> None:
    """The eight shots that ended 3-8 m from the goal are far out; the one at 1.74 m lies just
    inside the outer fence (0.42 + 3 x 0.30 m from the median 0.44 m)."""
    alike = ending_alike("ball_goal_distance", SEED_202)
    assert alike.tolist() == [v < 2.0 for v in SEED_202]


def test_a_spread_without_outliers_is_kept_whole() -> None:
    """The scored shots spread across the 2 m goal mouth: no value is cut."""
    spread = np.linspace(0.0, 1.2, 30)
    assert ending_alike("ball_goal_distance", spread).all()


def test_angles_end_alike_across_pi() -> None:
    """Final headings around pi (either side of the wrap) are one cluster; one at 0 is not."""
    rng = np.random.default_rng(0)
    around_pi = np.angle(np.exp(1j * (np.pi + rng.normal(0.0, 0.1, 20))))
    values = np.append(around_pi, 0.0)
    assert ending_alike("goal_angle", values).tolist() == [True] * 20 + [False]
