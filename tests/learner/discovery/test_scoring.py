"""Tests of the discovery score against the demonstrators' declared sub-goals
(`learner.discovery.scoring`): a module made from a declared sub-goal recovers it, a module
elsewhere belongs to none, a module missing a variable does not recover it, reused modules count
for recall only, and a data set without declared sub-goals is not scored."""

from __future__ import annotations

import numpy as np
import pytest

from demonstrators import SubGoal, record
from learner.discovery.scoring import end_states, score_discovery
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.observe.features import feature_index


@pytest.fixture(scope="module")
def passes():
    return record("pass", 10, seed=3)


def as_module(name: str, goal: SubGoal, widen: float = 1.0, drop: str | None = None) -> ModuleSpec:
    """A module whose goal is the declared sub-goal's box (`widen` times as wide), without the
    variable `drop`."""
    variables = tuple(
        VariableGoal(v, "reach", value, tolerance * widen, 1.0)
        for v, (value, tolerance) in goal.variables.items()
        if v != drop
    )
    return ModuleSpec(name, variables, behavior="pass")


def test_the_declared_sub_goals_hold_in_the_true_end_states(passes) -> None:
    """The pass's declared approach and turn hold at their phase ends in >= 90 % of the
    demonstrations (true states): what the score compares discovered goals with is real."""
    for goal in passes.subgoals("passer"):
        states = end_states(passes, goal.phase)
        assert len(states) >= 8
        held = np.ones(len(states), dtype=bool)
        for name, (value, tolerance) in goal.variables.items():
            delta = states[:, feature_index(name)] - value
            if "angle" in name:
                delta = np.angle(np.exp(1j * delta))
            held &= np.abs(delta) <= tolerance
        assert held.mean() >= 0.9, goal.phase


def test_modules_made_from_the_sub_goals_score_perfectly(passes) -> None:
    """Each declared sub-goal as a module (its box 1.2 times as wide): recall 1, module and
    variable precision 1, each recovered by its own module."""
    declared = passes.subgoals("passer")
    specs = [as_module(f"LM{k}", g, widen=1.2) for k, g in enumerate(declared, start=1)]
    score = score_discovery(specs, passes)
    assert score.recall == 1.0
    assert score.module_precision == 1.0 and score.variable_precision == 1.0
    assert [s.recovered_by for s in score.subgoals] == [s.name for s in specs]
    assert "recall 1.00" in score.summary()


def test_a_module_elsewhere_or_missing_a_variable_does_not_count(passes) -> None:
    """A module 3 m from the ball belongs to no sub-goal (precision 0, recall 0); the turn's
    module without one of its variables still belongs to the turn (its region holds the turn's
    end states) but does not recover it, and its variables all belong."""
    far = ModuleSpec("LM1", (VariableGoal("ball_distance", "reach", 3.0, 0.1, 1.0),), "pass")
    score = score_discovery([far], passes)
    assert score.recall == 0.0 and score.module_precision == 0.0
    turn = next(g for g in passes.subgoals("passer") if g.phase == "turn")
    partial = as_module("LM2", turn, widen=1.2, drop="ball_distance")
    score = score_discovery([partial], passes)
    assert {s.phase: s.recovered_by for s in score.subgoals}["turn"] is None
    assert score.modules[0].subgoal == "turn" and score.variable_precision == 1.0


def test_reused_modules_count_for_recall_not_precision(passes) -> None:
    """The approach reused from an earlier behaviour recovers the approach; the score's
    precision is over the discovered modules only (none here: precision 1 by convention)."""
    approach = next(g for g in passes.subgoals("passer") if g.phase == "approach")
    reused = [as_module("LM1", approach, widen=1.2)]
    score = score_discovery([], passes, reused=reused)
    assert {s.phase: s.recovered_by for s in score.subgoals}["approach"] == "LM1"
    assert score.modules == () and score.module_precision == 1.0
    assert score.recall == pytest.approx(0.5)


def test_no_declared_sub_goals_no_score(passes) -> None:
    assert score_discovery([], passes, declared=[]) is None
