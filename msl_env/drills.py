"""Start distributions of the behaviour suite: ``receive``, ``avoid``, ``mark``, ``clear``.

Each draw places the ball and every robot (the ranges are the scenarios table of
`msl_env.scenarios`), lets the fixed poses of `reset` options override the draw, and names the
lanes the observer (and, in ``clear``, the receiver) must keep clear of. A rolling ``receive``
ball is aimed from the final poses, so it rolls towards the *actor* (the passer, or the
observer in its place) even when the poses were given; a ball given with a velocity keeps it.
"""

from __future__ import annotations

import math

import numpy as np

from msl_env.config import SoccerConfig
from msl_env.placement import facing, inside, segment_distance, uniform_around

Lane = tuple[str, np.ndarray, np.ndarray, float]
"""(agent, a, b, clearance): a sampled `agent` keeps `clearance` m from the segment a-b."""

RECEIVE_OFFSET = (0.5, 1.2)
"""Distance (m) to the side of the actor's centre at which the ``receive`` ball is aimed."""
RECEIVE_ARRIVAL = (0.8, 1.5)
"""Speed (m/s) the ``receive`` ball would still have at its aim point; its start speed follows
from the rolling deceleration (2.9-4.1 m/s over 5-8 m)."""
CLEAR_TURN = 2.4
"""The ``clear`` lane: the ball's direction from the own goal turned by pi - this (0.74 rad)
towards the left flank (the clearing demonstrator aims at 2.25-2.55)."""


def draw(
    scenario: str,
    config: SoccerConfig,
    rng: np.random.Generator,
    fixed: dict[str, np.ndarray],
    fixed_ball: np.ndarray | None,
    actor: str,
) -> tuple[dict[str, np.ndarray], np.ndarray, list[Lane]] | None:
    """Poses of every agent, the ball (4,) and the lanes to keep clear; None when this draw
    breaks a rule of the scenario (the caller draws again)."""
    ball_xy = None if fixed_ball is None else np.asarray(fixed_ball[:2], dtype=float)
    drawn = _DRAWS[scenario](config, rng, ball_xy, fixed)
    if drawn is None:
        return None
    poses, ball_xy, lanes = drawn
    poses.update(fixed)
    if fixed_ball is not None and len(fixed_ball) == 4:
        ball = np.asarray(fixed_ball, dtype=float)
    elif scenario == "receive":
        ball = _roll_towards(config, rng, ball_xy, poses[actor][:2])
        if ball is None:
            return None
    else:
        ball = np.array([*ball_xy, 0.0, 0.0])
    if scenario == "receive":
        lanes = lanes + _receive_lanes(ball, config)
    return poses, ball, lanes


def clear_of_lanes(lanes: list[Lane], poses: dict[str, np.ndarray], fixed: dict) -> bool:
    return all(
        agent in fixed or segment_distance(poses[agent][:2], a, b) >= clearance
        for agent, a, b, clearance in lanes
    )


def _pose(xy: np.ndarray, heading: float) -> np.ndarray:
    return np.array([xy[0], xy[1], heading])


def _unit(v: np.ndarray) -> np.ndarray:
    return v / max(float(np.linalg.norm(v)), 1e-9)


def _watcher(rng: np.random.Generator, ball: np.ndarray, focus: np.ndarray) -> np.ndarray:
    """The observer 2.5-6 m from the ball, facing `focus` (the play) within 0.5 rad."""
    xy, _ = uniform_around(rng, ball, 2.5, 6.0)
    return _pose(xy, facing(xy, focus) + rng.uniform(-0.5, 0.5))


def _receive(config, rng, ball_xy, fixed):
    """The passer anywhere 2 m inside the lines, the ball 5-8 m from it; the receiver (who
    passed) 1-1.5 m behind the ball."""
    if ball_xy is None:
        passer = rng.uniform([-6.0, -4.0], [6.0, 4.0])
        ball_xy, _ = uniform_around(rng, passer, 5.0, 8.0)
        if not inside(ball_xy, config):
            return None
    else:
        passer, _ = uniform_around(rng, ball_xy, 5.0, 8.0)
    poses = {"passer": _pose(passer, facing(passer, ball_xy) + rng.uniform(-0.4, 0.4) * math.pi)}
    behind = ball_xy + _unit(ball_xy - passer) * rng.uniform(1.0, 1.5)
    poses["receiver"] = _pose(behind, facing(behind, passer))
    poses["observer"] = _watcher(rng, ball_xy, (ball_xy + passer) / 2.0)
    return poses, ball_xy, []


def _roll_towards(config, rng, ball_xy, target):
    """A ball rolling from `ball_xy` towards a point beside `target`, arriving there at a
    speed in `RECEIVE_ARRIVAL`."""
    along = _unit(target - ball_xy)
    side = rng.choice([-1.0, 1.0]) * rng.uniform(*RECEIVE_OFFSET)
    aim = target + side * np.array([-along[1], along[0]])
    if not inside(aim, config):
        return None
    travel = float(np.linalg.norm(aim - ball_xy))
    arrival = rng.uniform(*RECEIVE_ARRIVAL)
    speed = math.sqrt(arrival**2 + 2.0 * config.ball.rolling_deceleration * travel)
    return np.array([*ball_xy, *(speed * _unit(aim - ball_xy))])


def _receive_lanes(ball: np.ndarray, config: SoccerConfig) -> list[Lane]:
    """The observer keeps 1.5 m from the ball's whole path (to where it would stop)."""
    start, velocity = ball[:2], ball[2:]
    reach = float(np.dot(velocity, velocity)) / (2.0 * config.ball.rolling_deceleration)
    return [("observer", start, start + _unit(velocity) * reach, 1.5)]


def _avoid(config, rng, ball_xy, fixed):
    """The ball anywhere 3 m inside the lines, the passer 3-5 m from it, the receiver (the
    obstacle) on the segment between them (at 40-60 % of the way, within 0.1 m of it)."""
    if ball_xy is None:
        ball_xy = rng.uniform([-6.0, -3.0], [6.0, 3.0])
    passer, _ = uniform_around(rng, ball_xy, 3.0, 5.0)
    poses = {"passer": _pose(passer, facing(passer, ball_xy) + rng.uniform(-0.5, 0.5) * math.pi)}
    along = ball_xy - passer
    normal = _unit(np.array([-along[1], along[0]]))
    obstacle = passer + rng.uniform(0.4, 0.6) * along + rng.uniform(-0.1, 0.1) * normal
    poses["receiver"] = _pose(obstacle, rng.uniform(-math.pi, math.pi))
    poses["observer"] = _watcher(rng, ball_xy, (ball_xy + passer) / 2.0)
    return poses, ball_xy, [("observer", passer, ball_xy, 1.8)]


def _mark_spot(ball_xy: np.ndarray, config: SoccerConfig, distance: float = 1.75) -> np.ndarray:
    """The centre of a robot `distance` m (surface to surface) from the ball towards the own
    goal's centre."""
    own_goal = np.array([-config.field.half_length, 0.0])
    reach = distance + config.robot.radius + config.ball.radius
    return ball_xy + reach * _unit(own_goal - ball_xy)


def _mark(config, rng, ball_xy, fixed):
    """The ball in the own half, the passer 2-5 m from it and 1.5 m or more from the marking
    spot, its straight way there 0.8 m clear of the ball and the receiver (the opponent on the
    ball, 1.2-2 m from it on the far side from the own goal)."""
    if ball_xy is None:
        ball_xy = rng.uniform([-6.5, -4.0], [-1.0, 4.0])
    spot = _mark_spot(ball_xy, config)
    passer, _ = uniform_around(rng, ball_xy, 2.0, 5.0)
    poses = {"passer": _pose(passer, facing(passer, ball_xy) + rng.uniform(-0.5, 0.5) * math.pi)}
    away = facing(spot, ball_xy) + rng.uniform(-1.0, 1.0)
    opponent = ball_xy + rng.uniform(1.2, 2.0) * np.array([math.cos(away), math.sin(away)])
    poses["receiver"] = _pose(opponent, facing(opponent, ball_xy))
    if "passer" not in fixed:
        start = poses["passer"][:2]
        if np.linalg.norm(start - spot) < 1.5:
            return None
        for obstacle in (ball_xy, opponent):
            if segment_distance(obstacle, start, spot) < 0.8:
                return None
    poses["observer"] = _watcher(rng, ball_xy, (ball_xy + spot) / 2.0)
    lanes = [("observer", passer, spot, 1.0), ("observer", spot, ball_xy, 1.0)]
    return poses, ball_xy, lanes


def _clear(config, rng, ball_xy, fixed):
    """The ball on the left (y > 0) of the own half near the own goal, the passer 1.5-3.5 m
    from it; the receiver 2.5-6 m from the ball and, like the observer, 1.5 m clear of the
    clearing lane."""
    if ball_xy is None:
        ball_xy = rng.uniform([-7.5, 0.5], [-5.0, 3.5])
    passer, _ = uniform_around(rng, ball_xy, 1.5, 3.5)
    poses = {"passer": _pose(passer, facing(passer, ball_xy) + rng.uniform(-0.5, 0.5) * math.pi)}
    receiver, _ = uniform_around(rng, ball_xy, 2.5, 6.0)
    poses["receiver"] = _pose(receiver, facing(receiver, ball_xy) + rng.uniform(-0.3, 0.3))
    poses["observer"] = _watcher(rng, ball_xy, (ball_xy + passer) / 2.0)
    own_goal = np.array([-config.field.half_length, 0.0])
    out = facing(own_goal, ball_xy) + math.pi - CLEAR_TURN
    lane_end = ball_xy + 6.0 * np.array([math.cos(out), math.sin(out)])
    lanes = [
        ("receiver", ball_xy, lane_end, 1.5),
        ("observer", ball_xy, lane_end, 1.5),
        ("observer", passer, ball_xy, 1.0),
    ]
    return poses, ball_xy, lanes


_DRAWS = {"receive": _receive, "avoid": _avoid, "mark": _mark, "clear": _clear}
DRILLS: tuple[str, ...] = tuple(_DRAWS)
