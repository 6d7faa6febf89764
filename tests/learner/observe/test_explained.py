"""The attention that known modules explain: segments ending at their goal entries, and the
share above threshold before and after suppression; the share of demonstrations that enter a
goal (a behaviour's result)."""

from __future__ import annotations

import numpy as np

from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.observe.explained import attention_share, entered_share, explained_segments
from learner.observe.features import FEATURES, feature_index
from learner.observe.watcher import EpisodeTrace, WatchConfig

WATCH = WatchConfig()
NEAR_BALL = ModuleSpec(
    "LM1", (VariableGoal("ball_distance", "reach", 0.05, 0.05, 1.0),), behavior="pass"
)


def _trace(
    ball_distance: np.ndarray, kicks: list[int] = (), attention: float = 0.5
) -> EpisodeTrace:
    """An episode in which only the ball distance is known; constant attention."""
    n = len(ball_distance)
    features = np.full((n, len(FEATURES)), np.nan)
    features[:, feature_index("ball_distance")] = ball_distance
    kick = np.zeros(n, dtype=bool)
    kick[list(kicks)] = True
    return EpisodeTrace(
        features, np.full_like(features, 0.01), np.ones(len(FEATURES)), np.full(n, 0.5),
        np.ones(n, dtype=bool), kick, None,
    )  # fmt: skip


def test_a_segment_runs_from_the_last_break_to_the_goal_entry() -> None:
    """Approach from 2 m to the ball, 0.05 m per sample (the goal, within 0.1 m, entered at
    sample 38), a kick at 60, then a walk away: only samples 0-38 are explained."""
    distance = np.concatenate([np.linspace(2.0, 0.0, 41), np.zeros(19), np.linspace(0.5, 3, 40)])
    inside = explained_segments(_trace(distance, kicks=(60,)), [NEAR_BALL], WATCH)
    assert np.flatnonzero(inside).tolist() == list(range(39))


def test_the_share_counts_attention_above_the_threshold_in_explained_segments() -> None:
    distance = np.concatenate([np.linspace(2.0, 0.0, 41), np.zeros(20)])
    share = attention_share([_trace(distance)], [NEAR_BALL], WATCH)
    assert share["samples"] == 39
    assert share["before"] == 1.0  # constant attention 0.5 > 0.2
    assert 0.0 <= share["after"] <= share["before"]


def test_no_known_module_or_no_entry_gives_none() -> None:
    far = np.full(50, 3.0)
    assert attention_share([_trace(far)], [], WATCH) is None
    assert attention_share([_trace(far)], [NEAR_BALL], WATCH) is None


def test_the_entered_share_counts_demonstrations_that_come_into_the_goal_from_outside() -> None:
    """Three demonstrations approach the ball, one stays away, one starts at it (inside from
    its first sample: no entry, `EpisodeTrace.goal_entries`): 3 of 5."""
    approach = np.concatenate([np.linspace(2.0, 0.0, 41), np.zeros(10)])
    traces = [_trace(approach)] * 3 + [_trace(np.full(51, 3.0)), _trace(np.zeros(51))]
    assert entered_share(traces, NEAR_BALL, WATCH) == 0.6
    assert entered_share([], NEAR_BALL, WATCH) == 0.0
