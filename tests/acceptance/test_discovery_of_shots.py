"""Discovery and result inference on recorded shots from an empty repertoire, with the
package's targets, through the online path (`tests/acceptance/watching.py`), on three recording
seeds (3 x 41 shots recorded and watched, about two minutes). With the learned pass modules
only LM3 is new: `tests/acceptance/test_learning.py`."""

from __future__ import annotations

import numpy as np
import pytest

from learner.discovery import infer_result
from learner.observe import feature_index
from learner.report.table_one import matches

from .watching import DISCOVERY, recorded, watched_online


@pytest.fixture(scope="module")
def shots():
    """41 shots for each of three recording seeds, watched online with an empty repertoire."""
    return {seed: watched_online("shoot", seed) for seed in range(3)}


def test_shooting_from_scratch_yields_an_approach_and_the_paper_lm3(shots) -> None:
    """From 41 shots and an empty repertoire: the approach (LM1) and LM3 (ball and goal lined
    up) for at least 2 of 3 seeds (measured: 3 of 3)."""
    found = sum(
        any(matches(s, "LM1") for s in seen.found.specs)
        and any(matches(s, "LM3") for s in seen.found.specs)
        for seen in shots.values()
    )
    assert found >= 2


def test_the_shot_result_is_the_ball_at_the_goal_mouth(shots) -> None:
    """What the final states of the shots share: the ball at the goal mouth (< 1 m from its
    centre), on every seed."""
    for seen in shots.values():
        result = infer_result(seen.traces, DISCOVERY, "shoot")
        goal = {v.name: v for v in result.variables}["ball_goal_distance"]
        assert goal.centre < 1.0


def test_every_shot_that_scored_ends_in_the_result_region(shots) -> None:
    """The hierarchy's reward covers every goal the demonstrators scored, those through the
    middle of the mouth too: a region centred on the median end that covered only 0.9 of them
    left out the ends nearest the centre (0.06-0.08 m at recording seed 4280), and a greedy
    shot there scored without its reward (8 of the 12 such goals out of 100)."""
    col = feature_index("ball_goal_distance")
    for seed, seen in shots.items():
        result = infer_result(seen.traces, DISCOVERY, "shoot")
        final = np.stack([trace.features[-1] for trace in seen.traces])
        scored = recorded("shoot", seed).success & np.isfinite(final[:, col])
        assert scored.sum() >= 30, seed
        assert result.in_goal(final[scored]).all(), (seed, final[scored & ~result.in_goal(final)])
