"""Discovery and result inference on recorded demonstrations, with the package's targets,
through the online path that ``msl-learn run`` and ``msl-learn discover`` take (the `Watcher`
per sample, a decision after every episode: `learner.discovery.watch`), on several recording
seeds (about a minute and a half: 5 x 41 passes and 3 x 41 shots recorded and watched).
``bench/discovery_seeds.py`` runs the same through the command line on 20 seeds."""

from __future__ import annotations

import pytest

from demonstrators import record
from learner.discovery import DiscoveryConfig, infer_result, watch
from learner.observe import CameraNoise, WatchConfig
from learner.report.table_one import matches

WATCH = WatchConfig()
DISCOVERY = DiscoveryConfig()


def watched_online(behavior: str, seed: int):
    return watch(record(behavior, 41, seed=seed), [], WATCH, DISCOVERY, CameraNoise())


@pytest.fixture(scope="module")
def passes():
    """41 passes for each of five recording seeds, watched online."""
    return {seed: watched_online("pass", seed) for seed in range(5)}


@pytest.fixture(scope="module")
def shots():
    """41 shots for each of three recording seeds, watched online with an empty repertoire."""
    return {seed: watched_online("shoot", seed) for seed in range(3)}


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


def test_shooting_from_scratch_yields_an_approach_and_the_paper_lm3(shots) -> None:
    """From 41 shots and an empty repertoire: the approach (LM1) and LM3 (ball and goal lined
    up) for at least 2 of 3 seeds (measured: 3 of 3). With the learned pass modules only LM3
    is new: `tests/acceptance/test_learning.py`."""
    found = sum(
        any(matches(s, "LM1") for s in seen.found.specs)
        and any(matches(s, "LM3") for s in seen.found.specs)
        for seen in shots.values()
    )
    assert found >= 2


def test_the_decision_after_the_last_episode_is_the_discovery(passes) -> None:
    """The online log: one decision per watched episode, the last one naming the spaces of the
    modules found."""
    for seen in passes.values():
        assert [d["episode"] for d in seen.decisions] == list(range(1, 42))
        assert seen.decisions[-1]["spaces"] == [list(s.variable_names) for s in seen.found.specs]


def test_the_results_are_inferred_from_the_final_states(passes, shots) -> None:
    """What the demonstrations' final states share: the ball at the receiver's surface for
    passes (goal centre < 0.1 m), the ball at the goal mouth for shots (< 1 m from its centre),
    on every seed."""
    for seen in passes.values():
        result = infer_result(seen.traces, DISCOVERY, "pass")
        assert [v.name for v in result.variables] == ["ball_receiver_distance"]
        assert result.variables[0].centre < 0.1
    for seen in shots.values():
        result = infer_result(seen.traces, DISCOVERY, "shoot")
        goal = {v.name: v for v in result.variables}["ball_goal_distance"]
        assert goal.centre < 1.0
