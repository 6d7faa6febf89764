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
unmet where they came closest to the goal (`ClosestApproach`), and the better of the two is
kept. Variables of the chosen space are never dropped: they are what the demonstrations changed
(docs/method.md section 7).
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
            f = np.asarray(features, dtype=float)
            self._unmet = tuple(
                v.name
                for v, c in zip(self.spec.variables, self.spec.columns, strict=True)
                if not v.arbitrary and not np.abs(v.error(f[c])) <= v.tolerance
            )

    def unmet(self) -> tuple[str, ...]:
        """The goal variables outside their tolerance at the closest approach (all of them
        with a goal when the goal was never seen)."""
        if np.isinf(self._nearest):
            return tuple(v.name for v in self.spec.variables if not v.arbitrary)
        return self._unmet


def unreachable_joins(spec: ModuleSpec, evaluation: dict, share: float = 0.5) -> list[str]:
    """The variables of `spec` that joined its goal from outside its discovered space
    (``provenance["space"]``; none for a spec without it) and that at least `share` of the
    `evaluation`'s failed attempts left unmet at their closest approach (its ``unmet`` counts
    and ``failures``, from `learner.act.modules.evaluate`); none when dropping them would leave
    nothing to reach."""
    space = spec.provenance.get("space")
    failures = evaluation.get("failures", 0)
    if space is None or failures == 0:
        return []
    unmet = evaluation.get("unmet", {})
    names = [
        v.name
        for v in spec.variables
        if v.name not in space and unmet.get(v.name, 0) >= share * failures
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
