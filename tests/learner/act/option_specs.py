"""The module and result specs the options tests share: an approach to the ball, and the
ball in the goal."""

from __future__ import annotations

from learner.discovery.spec import ModuleSpec, VariableGoal

APPROACH = ModuleSpec(
    "LM1",
    (
        VariableGoal("ball_distance", "reach", 0.04, 0.05, 1.0),
        VariableGoal("ball_angle", "reach", 0.0, 0.17, 0.6),
    ),
)
RESULT = ModuleSpec("result", (VariableGoal("ball_goal_distance", "reach", 0.4, 0.4, 3.0),))
