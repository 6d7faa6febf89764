"""Events detected after every control step, reported in `infos` with the same keys every step.

=====================  =========================================================================
``kicked``             this agent's kicker fired and hit the ball this step (per agent)
``ball_kicked``        any robot kicked the ball this step
``ball_at_receiver``   the ball's surface is within ``RECEIVE_GAP`` of the receiver's surface
``ball_received``      at the receiver, in its front half, and moving at most
                       ``RECEIVE_SPEED`` relative to it: the receiver has the ball under control
``goal``               the ball has wholly crossed the opponent (+x) goal line between the posts
``own_goal``           the same for the -x goal
``ball_out``           the ball has wholly left the playing area anywhere else
``success``            the scenario's result happened this step (see `msl_env.scenarios`)
``ball_controlled``    the same test as ``ball_received`` for the *actor*: the actor has the
                       ball under control
``actor_bumped``       the actor's bumper is within ``BUMP_GAP`` of another robot's
``marking``            the actor marks: it stands (slower than ``MARK_SPEED``) with its surface
                       ``MARK_DISTANCE`` from the ball's, the ball within ``MARK_ANGLE`` of its
                       heading and the own goal's centre within ``MARK_ANGLE`` of straight
                       behind it (the angle between ball and goal at the actor >= pi - it)
``ball_at_flank``      the ball's centre is at least ``FLANK_Y`` from the long axis (|y|) and
                       it moves away from the own goal's centre
=====================  =========================================================================

The *actor* is the robot that demonstrates a behaviour: the passer, or the observer when the
passer is absent (the observer then practises in the passer's place). Events added after
``success`` keep the order of the names before them (data sets store the names).
"""

from __future__ import annotations

import math

import numpy as np

from msl_env.config import SoccerConfig
from msl_env.geometry import wrap_float
from msl_env.layout import AGENTS

EVENT_NAMES: tuple[str, ...] = (
    "kicked",
    "ball_kicked",
    "ball_at_receiver",
    "ball_received",
    "goal",
    "own_goal",
    "ball_out",
    "success",
    "ball_controlled",
    "actor_bumped",
    "marking",
    "ball_at_flank",
)
RECEIVE_GAP = 0.08
"""Ball surface to receiver surface distance that counts as 'at the receiver', m."""
RECEIVE_SPEED = 0.5
"""Largest ball speed relative to the receiver that counts as 'under control', m/s."""
BUMP_GAP = 0.01
"""Bumper to bumper distance that counts as a touch, m."""
MARK_DISTANCE = (1.25, 2.25)
"""Surface distances (m) from the ball at which a robot marks it."""
MARK_ANGLE = 0.3
"""Largest bearing of the ball (rad) and largest deviation of the own goal from straight behind
the marking robot that still count as marking."""
MARK_SPEED = 0.3
"""Largest speed (m/s) of a robot that counts as standing on its marking spot."""
FLANK_Y = 4.5
"""Distance from the long axis (m) beyond which the ball is on a flank (the outer 1.5 m)."""
_RECEIVER = AGENTS.index("receiver")


def ball_region(ball_xy: np.ndarray, config: SoccerConfig) -> str:
    """'goal', 'own_goal', 'out' or 'in' for a ball centre at `ball_xy`."""
    f, r = config.field, config.ball.radius
    x, y = float(ball_xy[0]), float(ball_xy[1])
    if abs(x) > f.half_length + r:
        if abs(y) < f.goal_width / 2.0:
            return "goal" if x > 0 else "own_goal"
        return "out"
    if abs(y) > f.half_width + r:
        return "out"
    return "in"


def detect(
    robots: np.ndarray,
    present: np.ndarray,
    ball: np.ndarray,
    kicked_by: list[int],
    config: SoccerConfig,
    actor: int,
) -> dict[str, bool]:
    """Shared events of this step (everything but the per-agent ``kicked`` and ``success``);
    `actor` is the row of the demonstrating robot (see the module docstring)."""
    bx, by, bvx, bvy = map(float, ball)  # Python floats: cheaper to compute with than numpy's
    region = ball_region((bx, by), config)
    at_receiver, received = _at(robots, present, _RECEIVER, ball, config)
    _, controlled = _at(robots, present, actor, ball, config)
    f = config.field
    away = (bx + f.half_length) * bvx + by * bvy > 0.0  # from the own goal's centre (-L/2, 0)
    return {
        "ball_kicked": bool(kicked_by),
        "ball_at_receiver": bool(at_receiver),
        "ball_received": bool(received),
        "goal": region == "goal",
        "own_goal": region == "own_goal",
        "ball_out": region == "out",
        "ball_controlled": bool(controlled),
        "actor_bumped": _bumped(robots, present, actor, config),
        "marking": _marking(robots, present, actor, ball, config),
        "ball_at_flank": abs(by) >= FLANK_Y and away,
    }


def _at(
    robots: np.ndarray, present: np.ndarray, row: int, ball: np.ndarray, config: SoccerConfig
) -> tuple[bool, bool]:
    """Whether the ball is at robot `row` (within ``RECEIVE_GAP``), and under its control (at
    it, in its front half, at most ``RECEIVE_SPEED`` relative to it)."""
    if not present[row]:
        return False, False
    bx, by, bvx, bvy = map(float, ball)
    rx, ry, heading, vx, vy, _ = map(float, robots[row])
    dx, dy = bx - rx, by - ry
    dist = math.hypot(dx, dy)
    at = dist - config.robot.radius - config.ball.radius <= RECEIVE_GAP
    in_front = dx * math.cos(heading) + dy * math.sin(heading) > 0.0
    rel_speed = math.hypot(bvx - vx, bvy - vy)
    return at, at and in_front and rel_speed <= RECEIVE_SPEED


def _bumped(robots: np.ndarray, present: np.ndarray, actor: int, config: SoccerConfig) -> bool:
    if not present[actor]:
        return False
    reach = 2.0 * config.robot.radius + BUMP_GAP
    ax, ay = float(robots[actor][0]), float(robots[actor][1])
    return any(
        present[k] and math.hypot(float(robots[k][0]) - ax, float(robots[k][1]) - ay) <= reach
        for k in range(len(present))
        if k != actor
    )


def _marking(
    robots: np.ndarray, present: np.ndarray, actor: int, ball: np.ndarray, config: SoccerConfig
) -> bool:
    if not present[actor]:
        return False
    x, y, heading, vx, vy, _ = map(float, robots[actor])
    to_ball = math.atan2(float(ball[1]) - y, float(ball[0]) - x)
    to_goal = math.atan2(-y, -config.field.half_length - x)
    gap = math.hypot(float(ball[0]) - x, float(ball[1]) - y) - config.robot.radius
    gap -= config.ball.radius
    return (
        math.hypot(vx, vy) <= MARK_SPEED
        and MARK_DISTANCE[0] <= gap <= MARK_DISTANCE[1]
        and abs(wrap_float(to_ball - heading)) <= MARK_ANGLE
        and abs(wrap_float(to_goal - to_ball)) >= math.pi - MARK_ANGLE
    )
