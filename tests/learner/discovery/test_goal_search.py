"""Where a goal lies (`learner.discovery.goal_search`): the box most demonstrations arrive in,
at any distance or angle, never split by a bin's edge."""

from __future__ import annotations

import numpy as np
import pytest

from learner.discovery.binning import EDGES
from learner.discovery.goal_search import GoalRegion, locate, locate_spaces, resolution
from learner.observe.features import FEATURES, feature_index


def test_a_stand_off_goal_deep_inside_a_bin_is_found_where_every_demonstration_arrives() -> None:
    """Ten demonstrations stop 1.3-1.7 m from the receiver (inside the fixed bin 0.8-1.6 and
    across its edge), three more arrive elsewhere once: the box is centred on their median,
    one resolution (a third of 1.5 m) wide, and holds all ten."""
    rng = np.random.default_rng(0)
    goal = rng.uniform(1.3, 1.7, 10)
    values = np.concatenate([goal, [4.0, 0.3, 6.5]])[:, None]
    episodes = np.concatenate([np.arange(10), [10, 11, 12]])
    region = locate(("receiver_distance",), values, episodes, 13)
    assert region.centre[0] == pytest.approx(np.median(goal))
    assert region.half_width[0] == pytest.approx(np.median(goal) / 3)
    assert region.episodes == 10 and region.recurrence == pytest.approx(10 / 13)


def test_a_goal_on_a_bin_edge_is_one_goal() -> None:
    """Arrivals at 0.17-0.22 rad sit on both sides of the fixed sector edge at pi / 16 (0.196):
    still one box, holding every demonstration."""
    values = np.linspace(0.17, 0.22, 8)[:, None]
    assert np.pi / 16 == pytest.approx(0.19635, abs=1e-5)
    region = locate(("ball_goal_angle",), values, np.arange(8), 8)
    assert region.recurrence == 1.0
    assert region.half_width[0] == pytest.approx(np.pi / 16)


def test_angles_are_compared_around_the_circle() -> None:
    """Arrivals at +-(pi - 0.05): one goal at pi (the circular mean), not two at +-pi."""
    values = np.array([np.pi - 0.05, -np.pi + 0.05, np.pi - 0.02, -np.pi + 0.03])[:, None]
    region = locate(("ball_own_goal_angle",), values, np.arange(4), 4)
    assert abs(np.angle(np.exp(1j * region.centre[0]))) == pytest.approx(np.pi, abs=0.02)
    assert region.recurrence == 1.0


def test_a_box_in_two_variables_needs_both() -> None:
    """Five demonstrations arrive at (contact, ahead), five at (contact, 1 rad off): the box
    holds one group; its recurrence is a half; `contains` tests every variable."""
    values = np.array([[0.05, 0.0]] * 5 + [[0.05, 1.0]] * 5)
    region = locate(("ball_distance", "ball_angle"), values, np.arange(10), 10)
    assert region.recurrence == 0.5
    features = np.full((2, len(FEATURES)), np.nan)
    features[:, feature_index("ball_distance")] = 0.05
    features[:, feature_index("ball_angle")] = [0.0, 1.0]
    assert region.contains(features).tolist() in ([True, False], [False, True])


def test_resolution_is_a_third_of_a_distance_but_never_below_half_the_first_bin() -> None:
    assert resolution("goal_distance", 6.0) == pytest.approx(2.0)
    assert resolution("ball_distance", 0.01) == pytest.approx(EDGES["distance"][0] / 2)
    assert resolution("ball_angle", 2.0) == pytest.approx(np.pi / 16)


def test_a_state_is_never_narrower_than_the_camera_can_tell_apart() -> None:
    """At contact (0.03 m) the resolution is half the first bin (0.05 m), but seen with 0.04 m
    of predicted noise it is two noise std (0.08 m); unknown noise (NaN) changes nothing. Ten
    arrivals at the ball spread by that noise: the box with their noise holds all ten, the
    box without it fewer."""
    assert resolution("ball_distance", 0.03) == pytest.approx(0.05)
    assert resolution("ball_distance", 0.03, 0.04) == pytest.approx(0.08)
    assert resolution("ball_distance", 0.03, np.nan) == pytest.approx(0.05)
    assert resolution("ball_distance", 3.0, 0.04) == pytest.approx(1.0)  # a third wins
    values = np.array([0.03, -0.03, 0.09, 0.0, 0.07, -0.04, 0.05, 0.1, 0.02, -0.02])[:, None]
    episodes = np.arange(10)
    noisy = locate(("ball_distance",), values, episodes, 10, np.full_like(values, 0.04))
    plain = locate(("ball_distance",), values, episodes, 10)
    assert noisy.episodes == 10 and plain.episodes < 10
    assert noisy.half_width[0] == pytest.approx(0.08)


def test_no_arrival_is_no_goal() -> None:
    assert locate(("ball_distance",), np.empty((0, 1)), np.empty(0, int), 5) is None
    region = GoalRegion(("ball_distance",), (0.05,), (0.05,), 1.0, 3)
    assert not region.contains(np.full((1, len(FEATURES)), np.nan))[0]


def test_many_spaces_located_at_once_are_each_located_alone() -> None:
    """`locate_spaces` (one online decision locates hundreds of spaces from the union of their
    arrivals) gives every space the goal `locate` gives it from its own arrivals alone, to the
    bit: whatever the other spaces' points, episodes out of order, angles around the circle,
    a space with more than eight arrivals in one episode."""
    rng = np.random.default_rng(3)
    names = ("ball_distance", "ball_angle", "receiver_angle", "goal_distance")
    n = 120
    values = np.column_stack(
        [
            rng.choice([0.05, 1.5], n) + rng.normal(0, 0.03, n),
            rng.choice([0.0, 3.1], n) + rng.normal(0, 0.1, n),
            rng.uniform(-np.pi, np.pi, n),
            rng.uniform(0.5, 9.0, n),
        ]
    )
    values[:, 1] = np.angle(np.exp(1j * values[:, 1]))
    noise = rng.uniform(0, 0.05, values.shape)
    episodes = rng.integers(0, 9, n)
    episodes[:12] = 4  # one episode with twelve arrivals
    slots = np.array([[0, -1, -1], [1, -1, -1], [0, 1, -1], [1, 2, 3], [0, 1, 3]])
    members = rng.random((len(slots), n)) < 0.6
    batch = locate_spaces(names, values, noise, episodes, 9, slots, members)
    for row, member, got in zip(slots, members, batch, strict=True):
        cols = row[row >= 0]
        alone = locate(
            tuple(names[c] for c in cols),
            values[member][:, cols],
            episodes[member],
            9,
            noise[member][:, cols],
        )
        assert got == alone
