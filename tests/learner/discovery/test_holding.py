"""Whether a goal is a state to stay in: the demonstrations that arrived in it, inside it for
most of a termination hold after (`learner.discovery.holding`)."""

from __future__ import annotations

import numpy as np
import pytest

from demonstrators import record
from learner.discovery import with_holds
from learner.discovery.selection import discover
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.loop.config import RunConfig
from learner.observe.feature_noise import CameraNoise
from learner.observe.features import FEATURES, feature_index
from learner.observe.watcher import EpisodeTrace, WatchConfig, watch_set
from learner.report.table_one import matches

WATCH = WatchConfig()
HOLD = WATCH.suppression.hold
APPROACH = ModuleSpec(
    "LM1",
    (
        VariableGoal("ball_distance", "reach", 0.04, 0.08, 1.0),
        VariableGoal("ball_angle", "reach", 0.0, 0.2, 0.6),
    ),
    provenance={"starts": [[0.0] * len(FEATURES)]},
)


def approach_trace(stays_for: int, length: int = 60, arrival: int = 30) -> EpisodeTrace:
    """The ball straight ahead, its distance closing from 2 m to 0.04 m at `arrival` (where the
    attention peaks while the demonstrator moves), staying there for `stays_for` samples and then
    rolling away at 0.1 m per sample (a kick, or the demonstrator backing off)."""
    features = np.full((length, len(FEATURES)), np.nan)
    t = np.arange(length)
    distance = np.interp(t, [0, arrival], [2.0, 0.04])
    leaves = arrival + stays_for
    distance[leaves:] = 0.04 + 0.1 * (t[leaves:] - leaves + 1)
    features[:, feature_index("ball_distance")] = distance
    features[:, feature_index("ball_angle")] = 0.0
    attention = np.where(t == arrival, 1.0, 0.0)
    moving = np.ones(length, dtype=bool)
    return EpisodeTrace(
        features, np.full_like(features, 0.01), np.ones_like(features), attention, moving,
        np.zeros(length, dtype=bool),
    )  # fmt: skip


@pytest.mark.parametrize(
    ("stays", "held"),
    [
        ([60, 60, 60, 3], True),  # three of four stayed past the hold
        ([60, 3, 3, 3], False),  # one of four
        ([60, 60, 3, 3], True),  # half is enough
        ([HOLD // 2, HOLD // 2 - 1, HOLD // 2], True),  # inside for half the hold: stayed
        ([HOLD // 2 - 1, HOLD // 2 - 1, 60], False),  # gone before half of it
    ],
)
def test_a_goal_is_held_when_half_of_the_arrivals_stayed_through_the_hold(stays, held) -> None:
    (spec,) = with_holds([approach_trace(s) for s in stays], [APPROACH], WATCH)
    assert spec.provenance["hold"] == (HOLD if held else 0)
    assert spec.provenance["starts"] == APPROACH.provenance["starts"]  # the rest is kept
    assert spec.variables == APPROACH.variables


def test_an_arrival_at_the_episodes_end_stays_and_no_arrival_is_no_evidence() -> None:
    """Inside the goal from the arrival to the last sample, fewer than a hold later: stayed.
    Episodes that never arrive (the ball never closer than 2 m) say nothing, and with none that
    arrive the goal is only to be reached."""
    late = approach_trace(60, length=35, arrival=30)
    never = approach_trace(60)
    never.features[:, feature_index("ball_distance")] = 2.5
    (spec,) = with_holds([late, never, never], [APPROACH], WATCH)
    assert spec.provenance["hold"] == HOLD
    (spec,) = with_holds([never], [APPROACH], WATCH)
    assert spec.provenance["hold"] == 0


@pytest.mark.parametrize("behavior", ["pass", "shoot"])
def test_the_approach_is_held_and_the_shots_turn_is_passed_through(behavior) -> None:
    """41 recorded demonstrations (seed 5), discovered from an empty repertoire as the loop
    does: the approach (Table I's LM1) is held, the demonstrators turning with the ball after
    it; the shot's turn (LM3: the kick follows at once) is not. The pass's turn is held too:
    the scripted passer stands lined up for a moment before its kick."""
    config = RunConfig()
    data = record(behavior, 41, seed=5)
    traces = watch_set([ep.observations for ep in data.episodes()], config.watch, CameraNoise())
    found = discover(traces, config.watch, config.discovery, [], behavior).specs
    specs = with_holds(traces, found, config.watch)
    holds = {
        paper: spec.provenance["hold"]
        for spec in specs
        for paper in ("LM1", "LM2", "LM3")
        if matches(spec, paper)
    }
    assert holds == ({"LM1": HOLD, "LM2": HOLD} if behavior == "pass" else {"LM1": HOLD, "LM3": 0})
