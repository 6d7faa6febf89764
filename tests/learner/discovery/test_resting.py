"""Whether a goal is a place to come to rest in: the demonstrations that arrived in it, coming to
rest within a termination hold of the arrival (`learner.discovery.resting`)."""

from __future__ import annotations

import numpy as np
import pytest

from demonstrators import record
from learner.discovery import with_rests
from learner.discovery.selection import discover
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.loop.config import RunConfig
from learner.observe.feature_noise import CameraNoise
from learner.observe.features import FEATURES, feature_index
from learner.observe.watcher import EpisodeTrace, WatchConfig, watch_set
from learner.report.table_one import matches

WATCH = WatchConfig()
HOLD = WATCH.suppression.hold
REST = WATCH.motion.speed
APPROACH = ModuleSpec(
    "LM1",
    (
        VariableGoal("ball_distance", "reach", 0.04, 0.08, 1.0),
        VariableGoal("ball_angle", "reach", 0.0, 0.2, 0.6),
    ),
    provenance={"starts": [[0.0] * len(FEATURES)]},
)


def approach_trace(stops_after: int | None, length: int = 80, arrival: int = 40) -> EpisodeTrace:
    """The ball straight ahead, its distance closing from 2 m to 0.04 m at `arrival` (where the
    attention peaks while the demonstrator moves) and staying there; the demonstrator translates
    from the start and stops `stops_after` samples after the arrival (None: it drives on, as an
    orbit round the ball does). The goal is seen throughout, so every stop is seen."""
    features = np.full((length, len(FEATURES)), np.nan)
    t = np.arange(length)
    features[:, feature_index("ball_distance")] = np.interp(t, [0, arrival], [2.0, 0.04])
    features[:, feature_index("ball_angle")] = 0.0
    features[:, feature_index("goal_distance")] = 5.0
    attention = np.where(t == arrival, 1.0, 0.0)
    translating = np.ones(length, dtype=bool)
    if stops_after is not None:
        translating[arrival + stops_after :] = False
    return EpisodeTrace(
        features, np.full_like(features, 0.01), np.ones_like(features), attention,
        translating.copy(), np.zeros(length, dtype=bool), translating,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("stops", "at_rest"),
    [
        ([1, 1, 1, None], True),  # three of four stopped on arriving
        ([1, None, None, None], False),  # one of four
        ([0, 2, None, None], True),  # half is enough
        ([HOLD, HOLD - 1, None], True),  # stopped within the hold
        ([HOLD + 1, 3 * HOLD, 1], False),  # two stopped later: they drove on first
    ],
)
def test_a_goal_is_one_to_rest_in_when_half_of_the_arrivals_stopped_there(stops, at_rest) -> None:
    (spec,) = with_rests([approach_trace(s) for s in stops], [APPROACH], WATCH)
    assert spec.provenance["rest_speed"] == (REST if at_rest else None)
    assert spec.provenance["starts"] == APPROACH.provenance["starts"]  # the rest is kept
    assert spec.variables == APPROACH.variables


def test_episodes_that_never_arrive_are_no_evidence() -> None:
    """Episodes that never arrive (the ball never closer than 2 m) say nothing: with one that
    arrives and stops the goal is one to rest in; with none that arrive, only to be reached."""
    never = approach_trace(1)
    never.features[:, feature_index("ball_distance")] = 2.5
    (spec,) = with_rests([approach_trace(1), never, never], [APPROACH], WATCH)
    assert spec.provenance["rest_speed"] == REST
    (spec,) = with_rests([never, never], [APPROACH], WATCH)
    assert spec.provenance["rest_speed"] is None


def test_coming_to_rest_after_a_kick_is_not_resting_in_the_goal() -> None:
    """The demonstrator kicks from the goal and then stops (the kicker coming to rest is the
    kick's consequence, `EpisodeTrace.rests`): the goal is passed through, not rested in."""
    traces = []
    for _ in range(3):
        trace = approach_trace(4)
        distance = trace.features[:, feature_index("ball_distance")]
        distance[41:] = 0.04 + 0.3 * np.arange(1, len(distance) - 40)  # launched at 41
        trace.features[:, feature_index("ball_speed")] = np.where(
            np.arange(len(distance)) >= 42, 6.0, 0.0
        )
        trace.kicks[42] = True
        traces.append(trace)
    (spec,) = with_rests(traces, [APPROACH], WATCH)
    assert spec.provenance["rest_speed"] is None


@pytest.mark.parametrize(("kicks_after", "at_rest"), [(5, False), (HOLD + 1, True)])
def test_stopping_to_kick_from_the_goal_is_not_resting_in_it(kicks_after, at_rest) -> None:
    """The demonstrators stop on arriving and kick from the goal `kicks_after` samples later: a
    kick within the hold means they left the goal by kicking (their stop was the kick's own,
    which fires standing still); a kick after it leaves the rest theirs."""
    traces = []
    for _ in range(3):
        trace = approach_trace(1)
        launch = 40 + kicks_after
        distance = trace.features[:, feature_index("ball_distance")]
        distance[launch + 1 :] = 0.04 + 0.3 * np.arange(1, len(distance) - launch)
        trace.features[:, feature_index("ball_speed")] = np.where(
            np.arange(len(distance)) > launch, 6.0, 0.0
        )
        trace.kicks[launch + 1] = True
        traces.append(trace)
    assert traces[0].take_offs(WATCH)[40 + kicks_after]  # the kick is seen where it is meant
    (spec,) = with_rests(traces, [APPROACH], WATCH)
    assert spec.provenance["rest_speed"] == (REST if at_rest else None)


@pytest.mark.parametrize("behavior", ["pass", "shoot"])
def test_the_approach_ends_at_rest_and_the_shots_turn_does_not(behavior) -> None:
    """41 recorded demonstrations (seed 5), discovered from an empty repertoire as the loop
    does: the approach (Table I's LM1) is a goal to rest in, the demonstrators stopping at the
    ball before they turn with it, and so is the pass's turn (LM2: the scripted passer stands
    lined up before it dribbles on); the shot's turn (LM3) is not: its demonstrators stop at
    its end to kick from it."""
    config = RunConfig()
    data = record(behavior, 41, seed=5)
    traces = watch_set([ep.observations for ep in data.episodes()], config.watch, CameraNoise())
    found = discover(traces, config.watch, config.discovery, [], behavior).specs
    specs = with_rests(traces, found, config.watch)
    rest = {
        paper: spec.provenance["rest_speed"]
        for spec in specs
        for paper in ("LM1", "LM2", "LM3")
        if matches(spec, paper)
    }
    expected = {"LM1": REST, "LM2": REST} if behavior == "pass" else {"LM1": REST, "LM3": None}
    assert rest == expected
