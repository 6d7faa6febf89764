"""A goal that practice shows cannot be reached: the variables that joined it from outside its
space, and that the module's failed attempts leave unmet.

Discovery lets a variable outside a module's chosen space join its goal when the demonstrations
ended the segment at one value of it (`learner.discovery.goals`). Some such values are where the
demonstrations happened to be, not what they did: shots taken near the field's axis all end
with the own goal straight behind the shooter, so the turn to the goal "reaches" the own goal's
direction too, and from a practice start off the axis no turn satisfies both (recording seed
1553: 21 / 100 from random starts with the two own-goal directions, 99 / 100 without). The
learner finds this out by practising: a module that misses `PracticeConfig.narrow_below` from
random starts is trained once more without the joined variables that most of its failures left
unmet where they came closest to the goal while meeting its chosen space there
(`ClosestApproach`), and the better of the two is kept. A failure short of the space itself
(too slow, the ball lost) says nothing about a join, and dropping the join only makes the goal
easier. Variables of the chosen space are never dropped: they are what the demonstrations
changed (docs/method.md section 7).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from learner.discovery.spec import ModuleSpec


class ClosestApproach:
    """Over one attempt, the state nearest the goal (`ModuleSpec.goal_distance`) and the goal
    variables still unmet there."""

    def __init__(self, spec: ModuleSpec):
        self.spec = spec
        self._nearest = np.inf
        self._unmet: tuple[str, ...] = ()

    def update(self, features: np.ndarray) -> None:
        """Take in the observer's own variables (F,) after a step."""
        distance = float(self.spec.goal_distance(features)[0])
        if distance < self._nearest:  # NaN (a goal variable unseen) never is
            self._nearest = distance
            g = self.spec.goal
            with np.errstate(invalid="ignore"):
                unmet = g.has_goal & ~(np.abs(self.spec.errors(features)[0]) <= g.tolerance)
            self._unmet = tuple(
                v.name for v, out in zip(self.spec.variables, unmet, strict=True) if out
            )

    def unmet(self) -> tuple[str, ...]:
        """The goal variables outside their tolerance at the closest approach (all of them
        with a goal when the goal was never seen)."""
        if np.isinf(self._nearest):
            return tuple(v.name for v in self.spec.variables if not v.arbitrary)
        return self._unmet


def unreachable_joins(
    spec: ModuleSpec, evaluation: dict, share: float = 0.5, evidence: float = 0.25
) -> list[str]:
    """The variables of `spec` that joined its goal from outside its discovered space
    (``provenance["space"]``; none for a spec without it) and that at least `share` of the
    `evaluation`'s failed attempts that met the space at their closest approach left unmet
    there (its ``unmet_by_failure``, from `learner.act.modules.evaluate`), when those are at
    least `evidence` of its failures; none when dropping them would leave nothing to reach.
    Measured: the shot's turn at recording seed 1553 failed 76 times, 27 of them with its space
    met and the own goal's direction unmet in 26 (a join no practice start off the field's axis
    can satisfy); at seed 2376 it failed 11 times, none with its space met."""
    space = spec.provenance.get("space")
    if space is None:
        return []
    failed = [set(unmet) for unmet in evaluation.get("unmet_by_failure", [])]
    space_met = [unmet for unmet in failed if not unmet & set(space)]
    if not space_met or len(space_met) < evidence * len(failed):
        return []
    names = [
        v.name
        for v in spec.variables
        if v.name not in space
        and sum(v.name in unmet for unmet in space_met) >= share * len(space_met)
    ]
    left = [v for v in spec.variables if v.name not in names]
    return names if any(v.role == "reach" for v in left) else []


def narrowed(spec: ModuleSpec, names: list[str]) -> ModuleSpec:
    """`spec` without the variables `names`, which its provenance records as ``dropped``."""
    return dataclasses.replace(
        spec,
        variables=tuple(v for v in spec.variables if v.name not in names),
        provenance={**spec.provenance, "dropped": list(names)},
    )
