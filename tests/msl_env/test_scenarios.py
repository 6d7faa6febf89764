"""The behaviour suite's scenarios: valid starts from the documented ranges, and their rules.

Starts are drawn 200 times per scenario (`resolve_options`, seeds 0-199). The rules are shown
with placed robots and balls, noise off: a held result counts 0.5 s (10 steps), the actor is the
passer or, when it is absent, the observer in its place.
"""

import math

import numpy as np
import pytest

from msl_env import AGENTS, SoccerConfig
from msl_env.events import EVENT_NAMES
from msl_env.placement import segment_distance
from msl_env.scenarios import SCENARIOS, resolve_options

CONFIG = SoccerConfig()
R, RB = CONFIG.robot.radius, CONFIG.ball.radius
AT_KICKER = R + RB + 0.03  # ball centre 3 cm in front of the bumper
AWAY = {"receiver": (0.0, 5.0, 0.0), "observer": (0.0, -5.0, 0.0)}
SUITE = ("receive", "avoid", "mark", "clear")


def _starts(scenario, n=200):
    return [resolve_options({}, scenario, CONFIG, np.random.default_rng(s)) for s in range(n)]


def _cross(a, b) -> float:
    """The z of the cross product of two planar vectors: the signed distance of b from a's
    line when a is a unit vector."""
    return float(a[0] * b[1] - a[1] * b[0])


def _xy(start, agent):
    return start.poses[AGENTS.index(agent)][:2]


def test_the_old_scenarios_and_event_names_keep_their_order():
    """Data sets store event names and scenario names: the old ones keep their places, the
    suite's come after them."""
    assert ("pass", "shoot", "free", *SUITE) == SCENARIOS
    assert EVENT_NAMES[:8] == (
        "kicked",
        "ball_kicked",
        "ball_at_receiver",
        "ball_received",
        "goal",
        "own_goal",
        "ball_out",
        "success",
    )
    assert EVENT_NAMES[8:] == ("ball_controlled", "actor_bumped", "marking", "ball_at_flank")


@pytest.mark.parametrize("scenario", SUITE)
def test_starts_never_overlap(scenario):
    """In 200 starts every robot stands 0.5 m inside the lines, 1 m (centre to centre) from
    every other robot and from the ball."""
    for start in _starts(scenario):
        xy = start.poses[:, :2]
        assert np.all(np.abs(xy[:, 0]) <= 8.5) and np.all(np.abs(xy[:, 1]) <= 5.5)
        gaps = np.linalg.norm(xy[:, None] - xy[None], axis=-1)[np.triu_indices(3, 1)]
        assert gaps.min() >= 1.0
        assert np.linalg.norm(xy - start.ball[:2], axis=1).min() >= 1.0


def test_receive_starts_roll_the_ball_past_the_passer():
    """The ball starts 5-8 m from the passer, rolling at 2.9-4.1 m/s on a line that passes
    0.5-1.2 m beside the passer's centre, fast enough to get there (at 0.8-1.5 m/s)."""
    for start in _starts("receive"):
        passer, ball, velocity = _xy(start, "passer"), start.ball[:2], start.ball[2:]
        speed = float(np.linalg.norm(velocity))
        assert 5.0 <= np.linalg.norm(passer - ball) <= 8.0
        assert 2.9 <= speed <= 4.15
        along = velocity / speed
        offset = abs(_cross(along, passer - ball))
        assert 0.45 <= offset <= 1.25
        travel = float(np.dot(passer - ball, along))
        assert speed**2 - 2 * CONFIG.ball.rolling_deceleration * travel >= 0.5**2


def test_avoid_starts_put_the_receiver_in_the_way():
    """The receiver stands within 0.1 m of the passer-ball segment, 40-60 % of the way; the
    ball is 3-5 m from the passer."""
    for start in _starts("avoid"):
        passer, ball, obstacle = _xy(start, "passer"), start.ball[:2], _xy(start, "receiver")
        assert 3.0 <= np.linalg.norm(ball - passer) <= 5.0
        assert segment_distance(obstacle, passer, ball) <= 0.1 + 1e-9
        along = np.dot(obstacle - passer, ball - passer) / np.dot(ball - passer, ball - passer)
        assert 0.4 <= along <= 0.6


def test_mark_and_clear_starts_are_in_the_own_half():
    """Mark: the ball in the own half (x <= -1), the passer 1.5 m or more from the marking
    spot. Clear: the ball in x -7.5..-5, y 0.5..3.5 (near the own goal, on the left)."""
    for start in _starts("mark"):
        ball, passer = start.ball[:2], _xy(start, "passer")
        assert ball[0] <= -1.0
        towards_goal = np.array([-9.0, 0.0]) - ball
        spot = ball + (1.75 + R + RB) * towards_goal / np.linalg.norm(towards_goal)
        assert np.linalg.norm(passer - spot) >= 1.5
    for start in _starts("clear"):
        assert -7.5 <= start.ball[0] <= -5.0 and 0.5 <= start.ball[1] <= 3.5


def test_a_receive_ball_given_without_velocity_rolls_towards_the_actor():
    """With the passer absent and the observer in its place (as the learner practises), a
    ball given as (x, y) is rolled past the observer."""
    poses = {"observer": (0.0, 0.0, 0.0), "receiver": (7.5, 0.0, math.pi)}
    for seed in range(50):
        rng = np.random.default_rng(seed)
        options = {"poses": poses, "ball": (6.0, 0.0), "absent": ["passer"]}
        start = resolve_options(options, "receive", CONFIG, rng)
        velocity = start.ball[2:]
        assert velocity[0] < -3.0
        offset = abs(_cross(velocity / np.linalg.norm(velocity), -start.ball[:2]))
        assert 0.45 <= offset <= 1.25


# ----------------------------------------------------------------------------------- rules
def _play(make_env, still, scenario, poses, ball, absent=(), steps=20, actions=None):
    """Step a placed start; the first step's actions may be given. Returns every step's
    observer infos and rewards."""
    env = make_env(scenario=scenario)
    env.reset(seed=0, options={"poses": poses, "ball": ball, "absent": list(absent)})
    seen = []
    for k in range(steps):
        step = still(env, **(actions if k == 0 and actions else {}))
        _, rewards, _, _, infos = env.step(step)
        seen.append((infos[env.possible_agents[2]], rewards))
        if not env.agents:
            break
    return seen


@pytest.mark.parametrize("scenario", ["receive", "avoid"])
@pytest.mark.parametrize("actor", ["passer", "observer"])
def test_a_ball_held_at_the_actors_kicker_for_half_a_second_succeeds(
    make_env, still, scenario, actor
):
    """A ball resting 3 cm in front of the actor is under its control every step; success
    (+1) comes at the 10th step (0.5 s), not before. With the passer absent the observer is
    the actor."""
    poses = {actor: (0.0, 0.0, 0.0), "receiver": (0.0, 5.0, 0.0)}
    if actor == "passer":
        poses["observer"] = (0.0, -5.0, 0.0)
    absent = [] if actor == "passer" else ["passer"]
    seen = _play(make_env, still, scenario, poses, (AT_KICKER, 0.0, 0.0, 0.0), absent)
    assert len(seen) == 10
    assert all(info["ball_controlled"] for info, _ in seen)
    assert [info["success"] for info, _ in seen] == [False] * 9 + [True]
    assert set(seen[-1][1].values()) == {1.0}


def test_a_ball_rolling_past_the_kicker_is_not_under_control(make_env, still):
    seen = _play(
        make_env,
        still,
        "receive",
        {"passer": (0.0, 0.0, 0.0), **AWAY},
        (AT_KICKER, -1.0, 0.0, 2.0),
        steps=12,
    )
    assert not any(info["ball_controlled"] for info, _ in seen)
    assert not any(info["success"] for info, _ in seen)


def test_touching_the_obstacle_ends_avoid_without_reward(make_env, still):
    """Bumpers 5 mm apart: ``actor_bumped`` ends the episode at once, reward 0."""
    poses = {
        "passer": (0.0, 0.0, 0.0),
        "receiver": (2 * R + 0.005, 0.0, 0.0),
        "observer": (0.0, -5.0, 0.0),
    }
    seen = _play(make_env, still, "avoid", poses, (0.0, 3.0))
    assert len(seen) == 1
    assert seen[0][0]["actor_bumped"] and not seen[0][0]["success"]
    assert set(seen[0][1].values()) == {0.0}


@pytest.mark.parametrize(("heading", "succeeds"), [(0.0, True), (0.35, False), (math.pi, False)])
def test_marking_is_standing_between_ball_and_own_goal_facing_the_ball(
    make_env, still, heading, succeeds
):
    """On the spot 1.75 m from the ball towards the own goal: facing the ball it marks and
    succeeds after 0.5 s; turned 0.35 rad away (more than 0.3) or facing the goal it does not
    mark in 20 steps."""
    ball = (-4.0, 0.0)
    spot = (ball[0] - (1.75 + R + RB), 0.0, heading)
    seen = _play(make_env, still, "mark", {"passer": spot, **AWAY}, ball)
    assert [info["marking"] for info, _ in seen] == [succeeds] * len(seen)
    assert (len(seen), seen[-1][0]["success"]) == ((10, True) if succeeds else (20, False))


def _kick_from(passer_xy, heading):
    x, y = passer_xy
    ball = (x + AT_KICKER * math.cos(heading), y + AT_KICKER * math.sin(heading))
    return (x, y, heading), ball


@pytest.mark.parametrize(
    ("who", "heading", "succeeds"),
    [
        ("passer", math.pi / 2, True),
        ("observer", math.pi / 2, True),
        ("receiver", math.pi / 2, False),
        ("passer", -math.pi / 2, False),
    ],
)
def test_a_clear_is_a_kick_by_the_actor_that_reaches_the_starting_flank(
    make_env, still, who, heading, succeeds
):
    """A full kick towards +y from a ball at y > 0 reaches y >= 4.5 moving away from the own
    goal: success when the actor kicked it (the passer, or the observer in its place), not when
    another robot did, nor when the ball went to the other flank (it then leaves play)."""
    pose, ball = _kick_from((-6.0, 2.2), heading)
    others = [a for a in AGENTS if a != who]
    poses = {who: pose, others[0]: (2.0, 3.0, 0.0), others[1]: (2.0, -3.0, 0.0)}
    absent = ["passer"] if who == "observer" else []
    if absent:
        poses.pop("passer")
    kick = {who: np.array([0.0, 0.0, 0.0, 1.0], np.float32)}
    seen = _play(make_env, still, "clear", poses, ball, absent, steps=40, actions=kick)
    assert seen[0][0]["ball_kicked"]
    assert seen[-1][0]["success"] == succeeds
    assert succeeds or seen[-1][0]["ball_out"]


@pytest.mark.parametrize("scenario", SUITE)
def test_a_ball_given_with_a_velocity_keeps_it(scenario):
    rng = np.random.default_rng(0)
    start = resolve_options({"ball": (-3.0, 1.0, 0.5, -0.25)}, scenario, CONFIG, rng)
    assert start.ball.tolist() == [-3.0, 1.0, 0.5, -0.25]
