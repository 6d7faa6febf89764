"""A chosen space's goal: a body's direction that the goal implies joins it, and a direction
held all along joins as one held at the goal."""

from __future__ import annotations

import numpy as np
import pytest

from demonstrators import record
from learner.discovery import DiscoveryConfig, discover
from learner.discovery.goals import _implied_directions
from learner.discovery.spec import VariableGoal
from learner.loop import RunConfig
from learner.observe import CameraNoise, WatchConfig, watch_set
from learner.observe.suppression import value_traces
from learner.report.table_one import matches
from msl_env import observation_layout, wrap_angle

CONFIG = DiscoveryConfig()


def _goal(name: str, role: str = "reach") -> VariableGoal:
    if role == "any":
        return VariableGoal(name, "any", None, None, 1.0)
    return VariableGoal(name, role, 0.0, 0.1, 1.0)


def _goals(*goals: VariableGoal) -> dict[str, VariableGoal]:
    return {g.name: g for g in goals}


def test_the_ball_ahead_and_the_angle_from_it_to_a_body_imply_the_body_direction() -> None:
    goals = _goals(_goal("ball_distance", "keep"), _goal("ball_angle"), _goal("ball_goal_angle"))
    assert _implied_directions(goals, CONFIG) == ["goal_angle"]
    two = {**goals, **_goals(_goal("ball_own_goal_angle", "keep"))}
    assert _implied_directions(two, CONFIG) == ["goal_angle", "own_goal_angle"]


@pytest.mark.parametrize(
    "goals",
    [
        _goals(_goal("ball_angle"), _goal("ball_goal_angle"), _goal("goal_angle")),  # has it
        _goals(_goal("ball_angle"), _goal("ball_goal_angle"), _goal("goal_angle", "any")),
        _goals(_goal("ball_angle", "any"), _goal("ball_goal_angle")),  # the ball anywhere
        _goals(_goal("ball_angle"), _goal("ball_goal_angle", "any")),
        _goals(_goal("ball_angle"), _goal("goal_angle")),  # the other pair: nothing implied
    ],
)
def test_nothing_is_implied_without_both_angles_fixed_or_with_the_direction_in(goals) -> None:
    assert _implied_directions(goals, CONFIG) == []


def test_a_direction_that_is_not_a_candidate_is_not_implied() -> None:
    goals = _goals(_goal("ball_angle"), _goal("ball_goal_angle"))
    config = DiscoveryConfig(variables=("ball_distance", "ball_angle", "ball_goal_angle"))
    assert _implied_directions(goals, config) == []


@pytest.mark.parametrize("seed", [1, 8])
def test_the_shots_turn_faces_the_goal_where_the_demonstrators_did(seed: int) -> None:
    """Recording seeds whose turn, before the rule, fixed the ball ahead and the angle from it to
    the goal but left the robot's heading, the kick's aim, free within both tolerances."""
    data = record("shoot", 41, seed=seed)
    traces = watch_set([ep.observations for ep in data.episodes()], WatchConfig(), CameraNoise())
    specs = discover(traces, RunConfig().watch, CONFIG, [], "shoot").specs
    turn = next(s for s in specs if matches(s, "LM3"))
    heading = {v.name: v for v in turn.variables}["goal_angle"]
    assert not heading.arbitrary
    assert abs(heading.centre) < 0.1 and heading.tolerance < 0.2


class BallFacingShooter:
    """Faces the ball all along: walks to 0.45 m of it, circles it until the goal lies behind
    it, walks onto it and kicks when the goal is ahead (the shape of a user's shooter that found
    the contact without the ball's direction, before an angle's range was the circle)."""

    phases = ("approach", "orbit", "kick")

    def __init__(self, agent: str = "passer"):
        layout = observation_layout(agent)
        self.columns = [layout.index(n) for n in ("ball.distance", "ball.bearing")]
        self.columns.append(layout.index("opponent_goal.bearing"))
        self.phase = "approach"

    def reset(self, seed=None):
        self.phase = "approach"

    def act(self, observation):
        d, ball, goal = observation[self.columns]
        off = float(wrap_angle(goal - ball))
        turn = np.clip(5 * ball / 6, -1, 1)
        if d > 0.6:
            self.phase = "approach"
            forward = np.clip(0.8 * (d - 0.45), 0.1, 1.0) * np.cos(ball)
            return np.array([forward, 0.6 * np.sin(ball), turn, 0.0])
        if abs(off) > 0.3 or (abs(off) > 0.08 and self.phase != "kick"):
            self.phase = "orbit"
            return np.array([1.5 * (d - 0.4), np.clip(-1.5 * off, -0.5, 0.5), turn, 0.0])
        self.phase = "kick"
        kick = float(d < 0.08 and abs(goal) < 0.1)
        return np.array([0.35, np.clip(-1.5 * off, -0.3, 0.3), turn, kick])


def test_a_direction_held_all_along_joins_the_goal() -> None:
    """The ball's direction never leaves 0 while watching, so its spread over everything watched
    is no wider than its goal; measured against the circle it is a narrow goal, joins, and with
    the angle from the ball to the goal it implies the kick's aim."""
    data = record("shoot", 41, seed=3, demonstrator=BallFacingShooter())
    traces = watch_set([ep.observations for ep in data.episodes()], WatchConfig(), CameraNoise())
    specs = discover(traces, RunConfig().watch, CONFIG, [], "shoot").specs
    contact = next(s for s in specs if "ball_goal_angle" in s.variable_names)
    goals = {v.name: v for v in contact.variables}
    for name in ("ball_angle", "goal_angle"):
        assert not goals[name].arbitrary and abs(goals[name].centre) < 0.1, name


class SpotThenStepPasser:
    """Walks to a spot 0.7-0.9 m behind the ball on the line from the receiver, facing the
    receiver, steps onto the ball and kicks at once (the shape of a user's passer whose contact
    lost its ball distance to the spot's arrivals, lined up as well: docs/method.md section 8)."""

    phases = ("align", "step", "done")

    def __init__(self, agent: str = "passer", back_off: int = 0):
        layout = observation_layout(agent)
        names = ("ball.distance", "ball.bearing", "receiver.distance", "receiver.bearing")
        self.columns = [layout.index(n) for n in names]
        self.phase, self.back_off = "align", back_off

    def reset(self, seed=None):
        self.phase, self.behind = "align", np.random.default_rng(seed).uniform(0.7, 0.9)
        self.backed = 0

    def act(self, observation):
        gap, bearing, mate_gap, mate_bearing = observation[self.columns]
        if self.phase == "done":
            self.backed += 1  # backs off for `back_off` steps after its kick, then stands
            return np.array([-0.3 * (self.backed <= self.back_off), 0.0, 0.0, 0.0])
        ball = (gap + 0.36) * np.exp(1j * bearing)
        line = ball - (mate_gap + 0.5) * np.exp(1j * mate_bearing)
        aim = float(np.angle(-line))
        if self.phase == "align":
            spot = ball + self.behind * line / abs(line)
            if abs(spot) < 0.08 and abs(aim) < 0.08:
                self.phase = "step"
            v = min(1.0, 0.15 + 0.6 * abs(spot)) * spot / max(abs(spot), 1e-6)
            return np.array([v.real, v.imag, np.clip(2 * aim, -1, 1), 0.0])
        if gap < 0.05:
            self.phase = "done"
            return np.array([0.0, 0.0, 0.0, np.clip(0.25 + 0.07 * abs(line), 0.3, 1.0)])
        v = 0.3 * ball / abs(ball)
        return np.array([v.real, v.imag, np.clip(2 * bearing, -1, 1), 0.0])


@pytest.fixture(scope="module")
def spot_then_step():
    """41 passes of `SpotThenStepPasser` (seed 7746), watched."""
    data = record("pass", 41, seed=7746, demonstrator=SpotThenStepPasser())
    return watch_set([ep.observations for ep in data.episodes()], WatchConfig(), CameraNoise())


def test_a_contact_lined_up_after_a_lined_up_spot_keeps_its_ball_distance(spot_then_step) -> None:
    """Every demonstration lines up twice, at the spot and at the ball, and the spot's arrivals
    outnumber the contact's: counted per arrival, fewer than half of the lined-up ones are at the
    ball and the ball's distance was made arbitrary; counted per demonstration, every one that
    lined up reached the ball too, and the module ends at the ball."""
    specs = discover(spot_then_step, RunConfig().watch, CONFIG, [], "pass").specs
    lined_up = [s for s in specs if "ball_receiver_angle" in s.variable_names]
    contact = [
        {v.name: v for v in s.variables}["ball_distance"]
        for s in lined_up
        if "ball_distance" in s.variable_names
    ]
    assert any(not g.arbitrary and abs(g.centre) < 0.1 for g in contact), specs


def test_nothing_after_the_kick_is_remarkable_while_the_kicker_stands(spot_then_step) -> None:
    """This passer stands still after its kick while the ball rolls to the receiver: the roll
    and its arrival are the kick's consequences, so no sample after a take-off is remarkable
    (before the after-kick window lasted until the kicker moved again, the trailing motion cue
    still counted 25 samples of the roll in these 41 passes as acting and remarkable; one
    blip of the motion cue 31 samples after a kick marks nothing)."""
    watch = RunConfig().watch
    kicked = [t for t in spot_then_step if t.kicks.any()]
    assert len(kicked) >= 30  # 36 measured; the others' kick is hidden behind the kicker
    for trace in kicked:
        take_off = np.flatnonzero(trace.take_offs(watch))[0]
        assert not trace.remarkable([], watch)[take_off + 1 :].any()


@pytest.fixture(scope="module")
def step_then_back_off():
    """41 passes of `SpotThenStepPasser` backing off for half a second after its kick (seed
    5120), watched."""
    data = record("pass", 41, seed=5120, demonstrator=SpotThenStepPasser(back_off=10))
    return watch_set([ep.observations for ep in data.episodes()], WatchConfig(), CameraNoise())


def test_a_kicker_that_backs_off_gets_no_module_for_the_balls_roll(step_then_back_off) -> None:
    """Backing off, the kicker acts again while its ball rolls to the receiver; every module
    found must still end where the demonstrator was before its kick (reached at or before the
    take-off in 80 % of the kicked demonstrations): the roll is the kick's doing until the
    kicker has the ball within reach again (the ball's arrival at the receiver, reached in 0
    of 38 before any take-off, was a module before)."""
    watch = RunConfig().watch
    specs = discover(step_then_back_off, watch, CONFIG, [], "pass").specs
    kicked = [t for t in step_then_back_off if t.kicks.any()]
    assert specs and len(kicked) >= 30  # 38 measured
    for spec in specs:
        before = [
            value_traces([spec], t.features)[1][0][: np.flatnonzero(t.take_offs(watch))[0] + 1]
            for t in kicked
        ]
        assert np.mean([b.any() for b in before]) >= 0.8, spec
