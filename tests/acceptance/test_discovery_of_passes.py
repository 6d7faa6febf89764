"""Discovery and result inference on recorded passes, with the package's targets, through the
online path (`tests/acceptance/watching.py`), on five recording seeds (5 x 41 passes recorded
and watched, about three minutes). ``bench/discovery_seeds.py`` runs the same through the
command line on 20 seeds; the shots are in `test_discovery_of_shots.py`, a file of its own so
that the suite's workers share the two."""

from __future__ import annotations

import pytest

from learner.discovery import infer_result
from learner.report.table_one import matches

from .watching import DISCOVERY, watched_online


@pytest.fixture(scope="module")
def passes():
    """41 passes for each of five recording seeds, watched online."""
    return {seed: watched_online("pass", seed) for seed in range(5)}


def test_passing_yields_the_paper_lm1_and_lm2_for_at_least_4_of_5_seeds(passes) -> None:
    """From 41 passes and an empty repertoire the discovery finds Table I's LM1 (distance to the
    ball ~ contact, angle to the ball ~ 0) and LM2 (ball and receiver lined up, ball straight
    ahead, distance arbitrary or held), compared by `learner.report.table_one.matches`. Measured:
    5 of 5 seeds, two modules each."""
    found = 0
    for seen in passes.values():
        specs = seen.found.specs
        found += any(matches(s, "LM1") for s in specs) and any(matches(s, "LM2") for s in specs)
    assert found >= 4


def test_the_decision_after_the_last_episode_is_the_discovery(passes) -> None:
    """The online log: one decision per watched episode, the last one naming the spaces of the
    modules found."""
    for seen in passes.values():
        assert [d["episode"] for d in seen.decisions] == list(range(1, 42))
        assert seen.decisions[-1]["spaces"] == [list(s.variable_names) for s in seen.found.specs]


def test_the_pass_result_is_the_ball_at_the_receiver(passes) -> None:
    """What the final states of the passes share: the ball at the receiver's surface (goal
    centre < 0.1 m), on every seed."""
    for seen in passes.values():
        result = infer_result(seen.traces, DISCOVERY, "pass")
        assert [v.name for v in result.variables] == ["ball_receiver_distance"]
        assert result.variables[0].centre < 0.1
