"""Declared sub-goals: the ground truth a discovered behaviour module is scored against.

A scripted demonstrator knows what each of its phases is for. `SubGoal(phase, variables)` says:
at the *end* of `phase`, every named variable lies within (value - tolerance, value +
tolerance), angles compared wrapped to (-pi, pi]. The end of a phase is the last sample of its
last run in an episode, provided a later sample carries another label (`phase_end`); a phase
that was cut short by the episode's end did not end, and an earlier run that fell back (the
ball got away) did not reach its goal. Only phases that end at a state declare one (a wait ends
after a time, a kick at a launch).

Variables are named as the learner names its demonstrator-centric features (the table in
`learner.observe.features`; `VARIABLES` lists them, and a test keeps the two in step): distances
surface to surface (to a goal: to the centre of its mouth), angles in rad with 0 straight ahead
of the demonstrator, ``ball_X_angle`` the direction of X minus the direction of the ball.

Data sets store them as JSON in ``metadata["subgoals"]``: ``{agent: [{"phase": name,
"variables": {variable: [value, tolerance]}}]}`` (`SubGoal.to_json`, `SubGoal.from_json`).
They are for scoring only: nothing in discovery reads them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

VARIABLES: tuple[str, ...] = (
    "ball_distance",
    "ball_angle",
    "receiver_distance",
    "receiver_angle",
    "ball_receiver_angle",
    "ball_receiver_distance",
    "goal_distance",
    "goal_angle",
    "ball_goal_angle",
    "ball_goal_distance",
    "own_goal_distance",
    "own_goal_angle",
    "ball_own_goal_angle",
    "ball_own_goal_distance",
    "ball_speed",
)
"""The variables a sub-goal may name (the learner's feature names, in its order)."""


@dataclass(frozen=True)
class SubGoal:
    """At the end of `phase`, each variable within value +- tolerance (angles wrapped)."""

    phase: str
    variables: Mapping[str, tuple[float, float]]
    """variable -> (value, tolerance); tolerance > 0."""

    def __post_init__(self) -> None:
        if not isinstance(self.phase, str) or not self.phase:
            raise ValueError(f"a sub-goal's phase must be a non-empty name, got {self.phase!r}")
        if not self.variables:
            raise ValueError(f"the sub-goal of phase {self.phase!r} names no variable")
        checked = {}
        for name, bounds in self.variables.items():
            if name not in VARIABLES:
                raise ValueError(f"unknown sub-goal variable {name!r}; variables are {VARIABLES}")
            try:
                value, tolerance = (float(b) for b in bounds)
            except (TypeError, ValueError):
                raise ValueError(
                    f"sub-goal variable {name!r} needs (value, tolerance), got {bounds!r}"
                ) from None
            if not (math.isfinite(value) and math.isfinite(tolerance) and tolerance > 0):
                raise ValueError(
                    f"sub-goal variable {name!r} needs a finite value and a positive tolerance, "
                    f"got {bounds!r}"
                )
            checked[name] = (value, tolerance)
        object.__setattr__(self, "variables", checked)

    def holds(self, values: Mapping[str, float]) -> bool:
        """Whether every declared variable in `values` is within its tolerance (a missing or
        NaN value does not hold)."""
        for name, (value, tolerance) in self.variables.items():
            x = float(values.get(name, math.nan))
            error = x - value
            if name.endswith("_angle"):
                error = math.pi - (math.pi - error) % (2.0 * math.pi)
            if not abs(error) < tolerance:
                return False
        return True

    def to_json(self) -> dict[str, Any]:
        return {"phase": self.phase, "variables": {k: list(v) for k, v in self.variables.items()}}

    @classmethod
    def from_json(cls, data: Any) -> SubGoal:
        """The sub-goal `to_json` wrote; anything else raises ValueError naming it."""
        if not isinstance(data, Mapping) or set(data) != {"phase", "variables"}:
            raise ValueError(f"a sub-goal is {{'phase': ..., 'variables': ...}}, got {data!r}")
        if not isinstance(data["variables"], Mapping):
            raise ValueError(f"sub-goal variables must be a mapping, got {data['variables']!r}")
        return cls(data["phase"], dict(data["variables"]))


def phase_end(labels: Sequence[str], phase: str) -> int | None:
    """The sample at which `phase` ends in one episode's labels: the last sample of its last
    run when a later sample carries another label, else None (it never ended)."""
    for t in range(len(labels) - 2, -1, -1):
        if labels[t] == phase:
            return t if labels[t + 1] != phase else None
    return None
