"""A result no option ends in becomes a module of the whole end state the demonstrations share
(`learner.discovery.result_module`)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from learner.discovery.config import DiscoveryConfig
from learner.discovery.outcome import infer_result
from learner.discovery.result_module import (
    ends_in,
    result_module,
    shared_end,
    with_result_module,
)
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.observe.features import FEATURES, feature_index, true_features
from learner.observe.watcher import EpisodeTrace, WatchConfig
from msl_env import SoccerConfig

WATCH = WatchConfig()
CONFIG = DiscoveryConfig()
BEHIND = ModuleSpec("result", (VariableGoal("own_goal_angle", "reach", math.pi, 0.1, 3.0),))
"""A result as the MI selection makes it for markers: the own goal straight behind."""


def marker_trace(stand_off: float, teammate: float, kicks: bool = False) -> EpisodeTrace:
    """A demonstrator that drives from 4 m to `stand_off` from the ball, turning its back to the
    own goal on the way (from 1 rad off), facing the ball all along, and stands there for the
    last 20 samples; a teammate's distance that ends at `teammate` after moving on its own."""
    length, arrival = 100, 80
    t = np.arange(length)
    f = np.full((length, len(FEATURES)), np.nan)
    f[:, feature_index("ball_distance")] = np.interp(t, [0, arrival], [4.0, stand_off])
    f[:, feature_index("ball_angle")] = 0.0
    f[:, feature_index("own_goal_angle")] = np.interp(t, [0, arrival], [math.pi - 1.0, math.pi])
    f[:, feature_index("receiver_distance")] = np.interp(t, [0, length - 1], [3.0, teammate])
    moving = t < arrival
    kick = np.zeros(length, dtype=bool)
    if kicks:
        f[arrival - 5 :, feature_index("ball_distance")] = 0.0  # at the ball when it kicks
        kick[arrival] = True
    return EpisodeTrace(
        f, np.full_like(f, 0.01), np.ones_like(f), np.zeros(length), moving, kick, moving.copy()
    )


def markers(n: int = 12, **kwargs) -> list[EpisodeTrace]:
    rng = np.random.default_rng(0)
    return [marker_trace(rng.uniform(1.5, 2.0), rng.uniform(1.0, 6.0), **kwargs) for _ in range(n)]


def test_the_stand_off_the_demonstrations_end_at_joins_and_a_teammate_s_distance_does_not() -> None:
    widened = shared_end(BEHIND, markers(), CONFIG)
    goals = {v.name: v for v in widened.variables}
    assert set(goals) == {"ball_distance", "own_goal_angle"}  # the ball's direction held all along
    stand_off = goals["ball_distance"]
    ends = np.array([t.features[-1, feature_index("ball_distance")] for t in markers()])
    assert np.all(np.abs(ends - stand_off.centre) <= stand_off.tolerance + 1e-3)  # every end
    assert stand_off.tolerance <= 0.35  # and none of the way there (4 m down to the end)
    assert goals["own_goal_angle"] == BEHIND.variables[0]  # the result's own is kept as it is


def test_a_result_no_option_ends_in_becomes_a_module_practised_from_the_demonstrations_starts() -> (
    None
):
    traces = markers()
    result, module = result_module(BEHIND, traces, [], WATCH, CONFIG, "LM3")
    assert module is not None and module.name == "LM3"
    assert module.variables == result.variables and "ball_distance" in result.variable_names
    assert module.provenance["rest_speed"] == WATCH.motion.speed  # they all ended standing
    starts = np.array(module.provenance["starts"])
    assert len(starts) == len(traces)
    assert np.allclose(starts[:, feature_index("ball_distance")], 4.0, atol=0.1)  # where they began


TURN = VariableGoal("own_goal_angle", "reach", 3.1, 0.05, 3.0)


def test_a_result_some_module_ends_in_or_that_was_kicked_stays_as_it_was() -> None:
    spot = ModuleSpec("LM1", (VariableGoal("ball_distance", "reach", 1.75, 0.2, 1.0), TURN))
    assert result_module(BEHIND, markers(), [spot], WATCH, CONFIG, "LM2") == (BEHIND, None)
    assert result_module(BEHIND, markers(kicks=True), [], WATCH, CONFIG, "LM2") == (BEHIND, None)


def test_a_module_that_ends_in_the_result_but_not_at_the_shared_stand_off_is_not_enough() -> None:
    """A turn until the own goal is behind reaches the narrow result anywhere on the field;
    the markers' end is the turn *at* their stand-off, so the result module is still made."""
    turn = ModuleSpec("LM1", (TURN,))
    assert ends_in(turn, BEHIND)
    result, module = result_module(BEHIND, markers(), [turn], WATCH, CONFIG, "LM2")
    assert module is not None and module.variables == result.variables
    assert "ball_distance" in module.variable_names


def test_the_result_s_module_is_named_after_every_module_before_it() -> None:
    known, found = ModuleSpec("LM1", (TURN,)), ModuleSpec("LM2", (TURN,))
    result, specs = with_result_module(BEHIND, markers(), [known], [found], WATCH, CONFIG)
    assert [s.name for s in specs] == ["LM2", "LM3"] and specs[1].variables == result.variables
    assert with_result_module(None, markers(), [known], [found], WATCH, CONFIG) == (None, [found])


@pytest.mark.parametrize(
    ("goal", "ends"),
    [
        (VariableGoal("own_goal_angle", "reach", -3.1, 0.3, 3.0), True),  # across +-pi
        (VariableGoal("own_goal_angle", "keep", 2.9, 0.01, 3.0), False),  # centre outside
        (VariableGoal("own_goal_angle", "any", None, None, 3.0), False),  # no claim on it
        (VariableGoal("goal_angle", "reach", 0.0, 0.1, 3.0), False),  # another variable
    ],
)
def test_a_module_ends_in_a_result_when_its_goal_centres_lie_inside_it(goal, ends) -> None:
    extra = VariableGoal("ball_distance", "reach", 0.0, 0.1, 1.0)
    assert ends_in(ModuleSpec("LM1", (extra, goal)), BEHIND) is ends


@pytest.mark.parametrize("seed", [0, 1])
def test_markers_end_state_is_their_declared_position(watched, seed) -> None:
    """From recorded markers: their result alone is no option's goal (no module known), so the
    module of the whole end state is made, with the declared position's variables (the
    stand-off, the ball ahead, the own goal behind the ball), and its region holds the
    demonstrations' true states where they ended (the scenario's marking, held 0.5 s)."""
    data, traces = watched("mark", seed)
    _, module = result_module(
        infer_result(traces, CONFIG, "mark"), traces, [], WATCH, CONFIG, "LM1"
    )
    assert module is not None
    (declared,) = data.subgoals("passer")
    assert set(declared.variables) <= set(module.variable_names)
    config = SoccerConfig.from_dict(data.metadata["env_config"])
    ends = true_features(np.stack([ep.states[-1] for ep in data.episodes()]), config, "passer")
    assert module.in_goal(ends).mean() >= 0.9
