"""Tests of the observer's motion reflexes (`learner.act.steering`): the cap towards a robot it
sees, nothing changed otherwise, and, in the ``avoid`` scenario, a driver that heads straight for
the ball reaches it around the obstacle instead of bumping into it; the sidestep past the nearest
robot when what a module acts on is hidden, which brings the hidden ball back into view."""

from __future__ import annotations

import math

import numpy as np
import pytest

from learner.act.steering import MARGIN, SIDESTEP_SPEED, look_past, steer_clear
from msl_env import AGENTS, RobotConfig, observation_layout, soccer_v0, state_layout
from msl_env.scenarios import resolve_options

LAYOUT = observation_layout("observer")
STATE = state_layout()
ROBOT = RobotConfig()


def seeing_receiver(gap: float, bearing: float = 0.0, visible: float = 1.0) -> np.ndarray:
    """An observation in which only the receiver is seen, `gap` metres away at `bearing`."""
    obs = np.zeros(len(LAYOUT.names), np.float32)
    obs[LAYOUT.index("receiver.distance")] = gap
    obs[LAYOUT.index("receiver.bearing")] = bearing
    obs[LAYOUT.index("receiver.visible")] = visible
    return obs


def test_speed_towards_a_near_robot_is_capped_and_goes_sideways():
    action = np.array([1.0, 0.1, 0.4, 0.7], np.float32)
    steered = steer_clear(action, seeing_receiver(0.3), ROBOT)
    allowed = math.sqrt(ROBOT.max_acceleration * (0.3 - MARGIN))  # BRAKING = 0.5
    assert steered[0] * ROBOT.max_speed == pytest.approx(allowed, rel=1e-5)
    assert steered[1] > action[1]  # the side the command already leaned to: left
    assert np.hypot(*steered[:2]) == pytest.approx(np.hypot(*action[:2]), rel=1e-5)
    assert steered[2:] == pytest.approx(action[2:])  # turn and kicker untouched
    assert action[0] == 1.0  # the caller's command is not modified


def test_the_cap_works_in_the_robots_direction_not_the_body_axis():
    """A robot on the left: the leftward speed is capped, the slide goes forward."""
    action = np.array([0.05, 1.0, 0.0, 0.0], np.float32)
    steered = steer_clear(action, seeing_receiver(0.2, bearing=math.pi / 2), ROBOT)
    assert steered[1] * ROBOT.max_speed == pytest.approx(
        math.sqrt(ROBOT.max_acceleration * (0.2 - MARGIN)), rel=1e-4
    )
    assert steered[0] > 0.5


def test_at_the_margin_nothing_goes_towards_the_robot():
    steered = steer_clear(np.array([1.0, 0.0, 0.0, 0.0]), seeing_receiver(MARGIN / 2), ROBOT)
    assert steered[0] == pytest.approx(0.0, abs=1e-6)
    assert abs(steered[1]) == pytest.approx(1.0, rel=1e-5)


@pytest.mark.parametrize(
    "action, obs",
    [
        (np.array([-1.0, 0.0, 0.3, 0.0]), seeing_receiver(0.2)),  # moving away
        (np.array([1.0, 0.0, 0.0, 0.0]), seeing_receiver(6.0)),  # far: brakes in time
        (np.array([1.0, 0.0, 0.0, 0.0]), seeing_receiver(0.2, visible=0.0)),  # not seen
        (np.array([0.0, 0.0, 1.0, 1.0]), seeing_receiver(0.2)),  # turning and kicking only
    ],
    ids=["away", "far", "unseen", "no-translation"],
)
def test_commands_that_cannot_hit_a_seen_robot_are_unchanged(action, obs):
    assert steer_clear(action, obs, ROBOT) is action


def _drive_to_ball(steered: bool, seeds: range) -> dict[str, int]:
    """A driver heading straight for the ball (its true position), in the passer's place of the
    ``avoid`` scenario, with the obstacle on its way; outcomes of one episode per seed."""
    env = soccer_v0.parallel_env(scenario="avoid")
    outcomes = {"success": 0, "bumped": 0, "other": 0}
    for seed in seeds:
        start = resolve_options(
            {"scenario": "avoid"}, "avoid", env.config, np.random.default_rng(seed)
        )
        poses = {a: tuple(start.poses[AGENTS.index(a)]) for a in AGENTS}
        poses["observer"] = poses.pop("passer")
        obs, _ = env.reset(
            seed=seed,
            options={
                "scenario": "avoid",
                "poses": poses,
                "ball": tuple(start.ball[:2]),
                "absent": ["passer"],
            },
        )
        outcome = "other"
        while env.agents:
            true = env.state()
            x, y, heading = (true[STATE.index(f"observer.{k}")] for k in ("x", "y", "heading"))
            to_ball = complex(true[STATE.index("ball.x")] - x, true[STATE.index("ball.y")] - y)
            ball = to_ball * complex(math.cos(-heading), math.sin(-heading))
            speed = min(1.0, 0.3 + max(abs(ball) - 0.35, 0.0))
            bearing = math.atan2(ball.imag, ball.real)
            action = np.array(
                [
                    speed * math.cos(bearing),
                    speed * math.sin(bearing),
                    np.clip(2 * bearing, -1, 1),
                    0.0,
                ],
                np.float32,
            )
            if steered:
                action = steer_clear(action, obs["observer"], env.config.robot)
            commands = {a: np.zeros(4, np.float32) for a in env.agents}
            commands["observer"] = action
            obs, _, _, _, infos = env.step(commands)
            if infos["observer"]["actor_bumped"]:
                outcome = "bumped"
            elif infos["observer"]["success"]:
                outcome = "success"
        outcomes[outcome] += 1
    return outcomes


def test_a_straight_driver_slides_around_the_obstacle_to_the_ball():
    seeds = range(20)
    assert _drive_to_ball(steered=False, seeds=seeds)["bumped"] >= 18  # the obstacle is in the way
    steered = _drive_to_ball(steered=True, seeds=seeds)
    assert steered["bumped"] == 0
    assert steered["success"] >= 19


def test_look_past_steps_sideways_to_the_nearest_robot_seen():
    obs = seeing_receiver(0.4, bearing=0.3)
    obs[LAYOUT.index("passer.distance")] = 2.0
    obs[LAYOUT.index("passer.bearing")] = -2.0
    obs[LAYOUT.index("passer.visible")] = 1.0
    command = look_past(obs)
    towards = complex(math.cos(0.3), math.sin(0.3))
    motion = complex(command[0], command[1]) * towards.conjugate()
    assert motion.real == pytest.approx(0.0, abs=1e-6)  # neither towards nor away from it
    assert motion.imag == pytest.approx(SIDESTEP_SPEED, rel=1e-5)  # to its left
    assert command[2:] == pytest.approx([0.0, 0.0])


def test_look_past_has_nothing_to_offer_without_a_robot_in_sight():
    assert look_past(seeing_receiver(0.4, visible=0.0)) is None


def test_the_ball_hidden_by_the_obstacle_comes_into_view_by_looking_past_it():
    """At every start of ``avoid`` the obstacle hides the ball from the passer's place; stepping
    past it shows the ball within a second."""
    env = soccer_v0.parallel_env(scenario="avoid")
    ball_visible = LAYOUT.index("ball.visible")
    steps = []
    for seed in range(10):
        start = resolve_options(
            {"scenario": "avoid"}, "avoid", env.config, np.random.default_rng(seed)
        )
        poses = {a: tuple(start.poses[AGENTS.index(a)]) for a in AGENTS}
        poses["observer"] = poses.pop("passer")
        options = {
            "scenario": "avoid",
            "poses": poses,
            "ball": tuple(start.ball[:2]),
            "absent": ["passer"],
        }
        obs, _ = env.reset(seed=seed, options=options)
        step = 0
        while obs["observer"][ball_visible] < 0.5 and step < 40:
            commands = {a: np.zeros(4, np.float32) for a in env.agents}
            commands["observer"] = look_past(obs["observer"])
            obs, *_ = env.step(commands)
            step += 1
        steps.append(step)
    assert min(steps) >= 1  # hidden at the start
    assert max(steps) * env.config.dt <= 1.0
