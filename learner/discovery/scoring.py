"""How well discovery recovered what the demonstrators really did: recall and precision against
their declared sub-goals (ground truth the learner never sees).

Every scripted demonstrator declares, per phase that ends at a state, which variables end at
which values (`demonstrators.SubGoal`; recorded data sets carry them). A declared sub-goal is
*recovered* when some discovered module's goal fixes all its variables (each is ``reach`` or
``keep`` there: an arbitrary one is no claim about its value) and the module's goal region holds
the demonstrations' **true** states (`learner.observe.features.true_features`, not the
observer's noisy view) at that phase's end in at least `contain` of the demonstrations that
reach it. A module *belongs* to the declared sub-goal whose end states its goal region holds
(again in at least `contain` of them), whether or not it has all its variables; its goal
variables (``reach`` and ``keep``) belong when they are among that sub-goal's. Recall is the share
of sub-goals recovered; module precision the share of modules that belong to one; variable
precision the share of the modules' goal variables that belong. Modules *reused* from an earlier
behaviour (the approach learned from passes, watching shots) count for recall, not precision:
they were not discovered here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from demonstrators import DemonstrationSet, SubGoal
from demonstrators.subgoals import phase_end
from learner.discovery.spec import ModuleSpec
from learner.observe.features import FEATURES, true_features
from msl_env import SoccerConfig

CONTAIN = 0.8
"""Share of the demonstrations' true end states a goal region must hold."""


@dataclass(frozen=True)
class SubGoalMatch:
    phase: str
    variables: tuple[str, ...]
    episodes: int
    """Demonstrations in which the phase ends (its end states are scored)."""
    recovered_by: str | None
    """The module that recovered it (the one holding most of its end states)."""
    held: float
    """Share of its end states the best module with all its variables holds."""


@dataclass(frozen=True)
class ModuleMatch:
    module: str
    subgoal: str | None
    """The phase of the declared sub-goal it belongs to, or None."""
    goal_variables: tuple[str, ...]
    belonging: tuple[str, ...]


@dataclass(frozen=True)
class DiscoveryScore:
    subgoals: tuple[SubGoalMatch, ...]
    modules: tuple[ModuleMatch, ...]

    @property
    def recall(self) -> float:
        return float(np.mean([s.recovered_by is not None for s in self.subgoals]))

    @property
    def module_precision(self) -> float:
        return (
            float(np.mean([m.subgoal is not None for m in self.modules])) if self.modules else 1.0
        )

    @property
    def variable_precision(self) -> float:
        total = sum(len(m.goal_variables) for m in self.modules)
        return sum(len(m.belonging) for m in self.modules) / total if total else 1.0

    def summary(self) -> str:
        """One line: recall, precision and which sub-goal each module recovered."""
        found = ", ".join(
            f"{s.phase} by {s.recovered_by or 'none'} ({s.held:.0%})" for s in self.subgoals
        )
        return (
            f"recall {self.recall:.2f}, module precision {self.module_precision:.2f}, "
            f"variable precision {self.variable_precision:.2f}: {found}"
        )

    def to_dict(self) -> dict:
        return {
            "recall": self.recall,
            "module_precision": self.module_precision,
            "variable_precision": self.variable_precision,
            "subgoals": [s.__dict__ for s in self.subgoals],
            "modules": [m.__dict__ for m in self.modules],
        }


def end_states(dataset: DemonstrationSet, phase: str, agent: str = "passer") -> np.ndarray:
    """(E, len(FEATURES)) the true variables of `agent` at the end of `phase`
    (`demonstrators.subgoals.phase_end`) in every demonstration in which it ended."""
    config = SoccerConfig.from_dict(dataset.metadata["env_config"])
    rows = []
    for i, episode in enumerate(dataset.episodes()):
        t = phase_end(dataset.phase_labels(agent, i), phase)
        if t is not None:
            rows.append(episode.states[t])
    if not rows:
        return np.empty((0, len(FEATURES)))
    return true_features(np.stack(rows), config, subject=agent)


def score_discovery(
    specs: list[ModuleSpec],
    dataset: DemonstrationSet,
    agent: str = "passer",
    contain: float = CONTAIN,
    declared: list[SubGoal] | None = None,
    reused: list[ModuleSpec] | None = None,
) -> DiscoveryScore | None:
    """Recall and precision of the discovered `specs` (with the `reused` ones for recall)
    against the sub-goals `agent`'s demonstrator declared in `dataset` (or `declared`); None
    when it declared none (a person, a user's class)."""
    declared = dataset.subgoals(agent) if declared is None else declared
    if not declared:
        return None
    every = [*(reused or []), *specs]
    ends = {goal.phase: end_states(dataset, goal.phase, agent) for goal in declared}
    held = {
        (spec.name, goal.phase): _held(spec, ends[goal.phase])
        for spec in every
        for goal in declared
    }
    subgoals = []
    for goal in declared:
        complete = [s for s in every if set(goal.variables) <= set(_goal_variables(s))]
        best = max(complete, key=lambda s: held[s.name, goal.phase], default=None)
        share = held[best.name, goal.phase] if best is not None else 0.0
        subgoals.append(
            SubGoalMatch(
                goal.phase,
                tuple(goal.variables),
                len(ends[goal.phase]),
                best.name if best is not None and share >= contain else None,
                share,
            )
        )
    modules = [_belonging(spec, declared, held, contain) for spec in specs]
    return DiscoveryScore(tuple(subgoals), tuple(modules))


def _goal_variables(spec: ModuleSpec) -> tuple[str, ...]:
    """The variables whose value the module's goal fixes (``reach`` and ``keep``)."""
    return tuple(v.name for v in spec.variables if not v.arbitrary)


def _held(spec: ModuleSpec, states: np.ndarray) -> float:
    return float(np.mean(spec.in_goal(states))) if len(states) else 0.0


def _belonging(spec: ModuleSpec, declared: list, held: dict, contain: float) -> ModuleMatch:
    goal_variables = _goal_variables(spec)
    candidates = [g for g in declared if held[spec.name, g.phase] >= contain]
    if not candidates:
        return ModuleMatch(spec.name, None, goal_variables, ())
    best = max(
        candidates,
        key=lambda g: (len(set(goal_variables) & set(g.variables)), held[spec.name, g.phase]),
    )
    belonging = tuple(v for v in goal_variables if v in best.variables)
    return ModuleMatch(spec.name, best.phase, goal_variables, belonging)


def discovery_score(
    specs: list[ModuleSpec], dataset: DemonstrationSet, reused: list[ModuleSpec] | None = None
) -> dict | None:
    """`score_discovery` as plain data for a report (None without declared sub-goals)."""
    score = score_discovery(specs, dataset, reused=reused)
    return None if score is None else score.to_dict()
