"""The avoid behaviour: go around a robot standing between you and the ball, then approach it.

`AvoidPolicy` (phases ``wait, detour, approach, hold``) reuses the approach of
`demonstrators.kicking.BallToTarget`:

- **Wait**: stand still for a moment (as on a start signal).
- **Detour**: always on the left: the obstacle (the receiver) is passed on the robot's right.
  The course is the direction from the robot to the obstacle at the detour's start (the ball
  lies behind the obstacle, often hidden by it), held fixed against the line between the two
  goals (seen from anywhere, so translation does not turn it). The robot heads along the course
  and drives to the waypoint beside the obstacle, `DetourStyle.clearance` from its bumper; the
  detour ends when the obstacle is abeam (on the robot's right, ``receiver_angle`` -pi/2).
- **Approach**: as the pass approaches, but curving only to the left, away from the obstacle.
- **Hold**: stay at the ball, facing it.

Every episode draws the approach's `demonstrators.kicking.Style` and its own `DetourStyle`.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from demonstrators.ego import EgoView
from demonstrators.kicking import APPROACH_END, BallToTarget
from demonstrators.subgoals import SubGoal
from msl_env import SoccerConfig
from msl_env.geometry import wrap_float


@dataclass(frozen=True)
class DetourStyle:
    """One episode's way around the obstacle, drawn uniformly from the ranges in `draw`."""

    clearance: float
    speed: float

    @classmethod
    def draw(cls, rng: np.random.Generator) -> DetourStyle:
        return cls(
            clearance=rng.uniform(0.25, 0.45),  # m bumper to bumper when passing the obstacle
            speed=rng.uniform(1.0, 1.6),  # m/s
        )


class AvoidPolicy(BallToTarget):
    """Go around the obstacle on the left, then approach the ball and stay at it."""

    phases = ("wait", "detour", "approach", "hold")
    subgoals = (
        SubGoal(
            "detour", {"receiver_angle": (-math.pi / 2, 0.1), "receiver_distance": (0.35, 0.12)}
        ),
        APPROACH_END,
    )
    overshoot: ClassVar[dict[str, tuple[float, float]]] = {"gap": (-0.02, 0.02)}
    """An imperfect demonstrator stops at another gap (`demonstrators.imperfect`)."""

    def __init__(
        self, agent: str = "passer", config: SoccerConfig | None = None, obstacle: str = "receiver"
    ):
        self.obstacle = obstacle
        super().__init__(agent, config)

    def reset(self, seed: int | None = None) -> None:
        super().reset(seed)
        self.style = replace(self.style, curvature=abs(self.style.curvature))
        self.detour = DetourStyle.draw(self.rng)
        self._course: float | None = None

    def _detour(self, view: EgoView):
        obstacle = view.robots.get(self.obstacle)
        axis = _goal_axis(view)
        if obstacle is None or axis is None:
            return self._advance(view)  # nothing to go around
        if self._course is None:
            self._course = cmath.phase(obstacle) - cmath.phase(axis)
        course = cmath.rect(1.0, cmath.phase(axis) + self._course)
        if (-obstacle * course.conjugate()).real >= 0.0:  # abeam: the obstacle is passed
            return self._advance(view)
        reach = 2.0 * self.config.robot.radius + self.detour.clearance
        waypoint = obstacle + reach * course * 1j
        speed = min(self.detour.speed, 0.5 + 2.0 * abs(waypoint))
        return cmath.rect(speed, cmath.phase(waypoint)), 3.0 * wrap_float(cmath.phase(course)), 0.0

    def _hold(self, view: EgoView):
        if view.ball is None:
            return 0j, 0.0, 0.0
        forward = float(np.clip(2.0 * (view.ball_gap - self.style.gap), -0.2, 0.3))
        return cmath.rect(forward, view.ball_bearing), self._face_ball(view), 0.0


def _goal_axis(view: EgoView) -> complex | None:
    """From the own goal to the opponent goal, in the body frame (None when either is unseen)."""
    own, opponent = view.goals.get("own_goal"), view.goals.get("opponent_goal")
    return None if own is None or opponent is None else opponent - own
