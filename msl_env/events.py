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
=====================  =========================================================================
"""

from __future__ import annotations

import math

import numpy as np

from msl_env.config import SoccerConfig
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
)
RECEIVE_GAP = 0.08
"""Ball surface to receiver surface distance that counts as 'at the receiver', m."""
RECEIVE_SPEED = 0.5
"""Largest ball speed relative to the receiver that counts as 'under control', m/s."""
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
) -> dict[str, bool]:
    """Shared events of this step (everything but the per-agent ``kicked`` and ``success``)."""
    bx, by, bvx, bvy = map(float, ball)  # Python floats: cheaper to compute with than numpy's
    region = ball_region((bx, by), config)
    at_receiver = received = False
    if present[_RECEIVER]:
        rx, ry, heading, vx, vy, _ = map(float, robots[_RECEIVER])
        dx, dy = bx - rx, by - ry
        dist = math.hypot(dx, dy)
        at_receiver = dist - config.robot.radius - config.ball.radius <= RECEIVE_GAP
        in_front = dx * math.cos(heading) + dy * math.sin(heading) > 0.0
        rel_speed = math.hypot(bvx - vx, bvy - vy)
        received = at_receiver and in_front and rel_speed <= RECEIVE_SPEED
    return {
        "ball_kicked": bool(kicked_by),
        "ball_at_receiver": bool(at_receiver),
        "ball_received": bool(received),
        "goal": region == "goal",
        "own_goal": region == "own_goal",
        "ball_out": region == "out",
    }
