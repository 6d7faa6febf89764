"""Discovery and result inference on recorded demonstrations, with the package's targets
(about two minutes: 5 x 41 passes and 41 shots are recorded and watched)."""

from __future__ import annotations

import pytest

from learner.discovery import CANDIDATES, DiscoveryConfig, discover
from learner.discovery.outcome import infer_result
from learner.observe.watcher import WatchConfig
from learner.report.table_one import matches

WATCH = WatchConfig()
DISCOVERY = DiscoveryConfig(variables=CANDIDATES)


@pytest.fixture(scope="module")
def passes(watched):
    """41 passes for each of five recording seeds, watched."""
    return {seed: watched("pass", seed) for seed in range(5)}


@pytest.fixture(scope="module")
def shots(watched):
    return watched("shoot", 0)


def test_passing_yields_the_paper_lm1_and_lm2_for_at_least_4_of_5_seeds(passes) -> None:
    """From 41 passes and an empty repertoire the discovery finds Table I's LM1 (distance to the
    ball ~ contact, angle to the ball ~ 0) and LM2 (ball and receiver lined up, ball straight
    ahead, distance arbitrary or held), compared by `learner.report.table_one.matches`. Measured:
    5 of 5 seeds, two modules each."""
    found = 0
    for _, traces in passes.values():
        specs = discover(traces, WATCH, DISCOVERY, [], "pass").specs
        found += any(matches(s, "LM1") for s in specs) and any(matches(s, "LM2") for s in specs)
    assert found >= 4


def test_the_results_are_inferred_from_the_final_states(passes, shots) -> None:
    """What the demonstrations' final states share: the ball at the receiver's surface for
    passes (goal centre < 0.1 m), the ball at the goal mouth for shots (< 1 m from its centre)."""
    pass_result = infer_result(passes[0][1], DISCOVERY, "pass")
    shot_result = infer_result(shots[1], DISCOVERY, "shoot")
    assert [v.name for v in pass_result.variables] == ["ball_receiver_distance"]
    assert pass_result.variables[0].centre < 0.1
    assert "ball_goal_distance" in [v.name for v in shot_result.variables]
    assert next(v for v in shot_result.variables if v.name == "ball_goal_distance").centre < 1.0
