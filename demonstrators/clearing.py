"""The clear behaviour: get the ball away from the own goal, long, towards the left flank.

`ClearPolicy` (phases ``wait, approach, turn, kick, after``) is `demonstrators.kicking`'s
approach-turn-kick with another target: the turn around the ball goes on until the own goal
lies `ClearPolicy.angle` from the ball's direction, measured counter-clockwise from the ball
(``ball_own_goal_angle``, a per-episode 2.25-2.55 rad, where pi would kick straight away
from the goal): the ball then leaves 0.6-0.9 rad to the left of straight away from the own
goal, towards the left touch line (+y, the side the ``clear`` scenario puts the ball on), and is
kicked hard (`demonstrators.kicking.Style.power`).
"""

from __future__ import annotations

import cmath

from demonstrators.ego import EgoView
from demonstrators.kicking import APPROACH_END, BallToTarget, turned_to
from demonstrators.subgoals import SubGoal

ANGLE = (2.25, 2.55)
"""Range of the per-episode ``ball_own_goal_angle`` the turn aims at, rad."""


class ClearPolicy(BallToTarget):
    """Turn the ball away from the own goal towards the left flank and kick it long."""

    phases = ("wait", "approach", "turn", "kick", "after")
    subgoals: tuple[SubGoal, ...] = (
        APPROACH_END,
        turned_to("ball_own_goal_angle", 0.25, value=sum(ANGLE) / 2),
    )
    """The turn ends within `Style.tolerance` of the episode's angle in its own view."""

    def reset(self, seed: int | None = None) -> None:
        super().reset(seed)
        self.angle = float(self.rng.uniform(*ANGLE))

    def target(self, view: EgoView) -> complex | None:
        """A point along the clearing direction (the ball lines up with it when the own goal
        is `angle` from the ball)."""
        own = view.goals.get("own_goal")
        return None if own is None else cmath.rect(10.0, cmath.phase(own) - self.angle)

    def kick_power(self, view: EgoView, target: complex) -> float:
        return self.style.power
