"""Declared sub-goals: their format, and that every declaration is true of its demonstrator.

The truth is measured on 100 seeded episodes per behaviour (``record(b, 100, seed=0)``) from
the recorded *true* world states (`learner.observe.features.true_features`): at the end of each
declared phase (its last sample before the label changes), in the episodes that reach it.
"""

import json
import math

import numpy as np
import pytest

from demonstrators import (
    AvoidPolicy,
    ClearPolicy,
    DatasetError,
    DemonstrationSet,
    InterceptPolicy,
    MarkPolicy,
    PassPolicy,
    ShootPolicy,
    record,
)
from demonstrators.subgoals import VARIABLES, SubGoal, phase_end
from learner.observe.features import FEATURES
from tests.demonstrators.subgoal_rates import hold_rates

PASSER_ROLES = {
    "pass": PassPolicy,
    "shoot": ShootPolicy,
    "receive": InterceptPolicy,
    "avoid": AvoidPolicy,
    "mark": MarkPolicy,
    "clear": ClearPolicy,
}
MEASURED = {
    "pass": {"approach": (100, 100), "turn": (100, 100)},
    "shoot": {"approach": (100, 100), "turn": (100, 100)},
    "receive": {"intercept": (100, 100), "control": (99, 99)},
    "avoid": {"detour": (100, 100), "approach": (100, 100)},
    "mark": {"position": (92, 92)},
    "clear": {"approach": (100, 100), "turn": (100, 100)},
}
"""(held, ended) per declared phase, seed 0, 100 episodes (what the test below measures)."""


def test_the_variables_are_the_learners_features():
    """Sub-goals name the learner's features by the same names, in the same order (the
    demonstrators may not import the learner, so the list is kept twice and checked here)."""
    assert VARIABLES == FEATURES


@pytest.mark.parametrize("behavior", sorted(PASSER_ROLES))
def test_every_passer_role_declares_subgoals_of_its_own_phases_that_end_at_a_state(behavior):
    """Each scripted passer-role policy declares at least one sub-goal, each for a phase of
    its own, never for a phase that ends after a time or at a launch (wait, dribble, kick,
    after) nor for its last phase (which never hands on)."""
    cls = PASSER_ROLES[behavior]
    phases = [goal.phase for goal in cls.subgoals]
    assert phases and len(set(phases)) == len(phases)
    assert set(phases) <= set(cls.phases[:-1]) - {"wait", "dribble", "kick", "after"}


@pytest.mark.parametrize("behavior", sorted(PASSER_ROLES))
def test_declared_subgoals_hold_in_95_of_100_episodes(behavior):
    """Every declared sub-goal holds at its phase's end in >= 95 % of the 100 episodes that
    reach that end, and the end is reached in >= 85 of 100 (measured in `MEASURED`: all 100 %
    but the receive control 99/99; the mark's position ends before the episode's 0.5 s hold
    in 92 of 100, the others 99-100 of 100)."""
    data = record(behavior, 100, seed=0)
    rates = hold_rates(data)
    assert set(rates) == {goal.phase for goal in PASSER_ROLES[behavior].subgoals}
    for phase, (held, ended) in rates.items():
        assert ended >= 85, (phase, held, ended)
        assert held >= 0.95 * ended, (phase, held, ended)


def test_a_data_set_stores_and_reads_back_the_subgoals(tmp_path):
    """``metadata["subgoals"]`` holds ``{agent: [{"phase", "variables": {name: [value, tol]}}]}``
    as plain JSON for the passer only (the receiver and watcher declare none); it survives a
    save and load, and `DemonstrationSet.subgoals` gives back the declared objects ([] for an
    agent without)."""
    data = record("avoid", 2, seed=0)
    stored = data.metadata["subgoals"]
    assert set(stored) == {"passer"}
    assert json.loads(json.dumps(stored)) == stored
    first = stored["passer"][0]
    assert first["phase"] == "detour"
    assert first["variables"]["receiver_angle"] == [-math.pi / 2, 0.1]
    loaded = DemonstrationSet.load(data.save(tmp_path / "avoid.npz"))
    assert loaded.subgoals("passer") == list(AvoidPolicy.subgoals)
    assert loaded.subgoals("receiver") == [] and loaded.subgoals("observer") == []


def test_a_malformed_stored_subgoal_is_a_dataset_error():
    data = record("mark", 1, seed=0)
    data.metadata["subgoals"]["passer"][0]["variables"]["ball_distance"] = [1.75, -1.0]
    with pytest.raises(DatasetError, match=r"'passer'.*ball_distance"):
        data.subgoals("passer")


def test_holds_compares_angles_wrapped_and_refuses_missing_values():
    """An angle just past -pi is within 0.1 of pi; a value outside the open interval, a
    missing variable or a NaN does not hold."""
    goal = SubGoal("hold", {"ball_own_goal_angle": (math.pi, 0.1), "ball_distance": (1.75, 0.35)})
    assert goal.holds({"ball_own_goal_angle": -3.1, "ball_distance": 2.0})
    assert not goal.holds({"ball_own_goal_angle": -3.1, "ball_distance": 2.1})
    assert not goal.holds({"ball_own_goal_angle": 2.9, "ball_distance": 2.0})
    assert not goal.holds({"ball_distance": 2.0})
    assert not goal.holds({"ball_own_goal_angle": np.nan, "ball_distance": 2.0})


def test_json_round_trip():
    goal = MarkPolicy.subgoals[0]
    assert SubGoal.from_json(json.loads(json.dumps(goal.to_json()))) == goal


@pytest.mark.parametrize(
    ("make", "named"),
    [
        (lambda: SubGoal("turn", {"ball_height": (0.0, 0.1)}), "'ball_height'"),
        (lambda: SubGoal("turn", {"ball_angle": (0.0, 0.0)}), "'ball_angle'.*positive"),
        (lambda: SubGoal("turn", {"ball_angle": (0.0,)}), r"'ball_angle'.*\(0.0,\)"),
        (lambda: SubGoal("turn", {"ball_angle": (math.inf, 0.1)}), "'ball_angle'.*inf"),
        (lambda: SubGoal("turn", {}), "'turn' names no variable"),
        (lambda: SubGoal("", {"ball_angle": (0.0, 0.1)}), "phase.*''"),
        (lambda: SubGoal.from_json({"phase": "turn"}), "'phase': 'turn'"),
        (lambda: SubGoal.from_json({"phase": "t", "variables": [1]}), r"\[1\]"),
    ],
)
def test_a_bad_subgoal_raises_value_error_naming_it(make, named):
    with pytest.raises(ValueError, match=named):
        make()


@pytest.mark.parametrize(
    ("labels", "phase", "end"),
    [
        (["wait", "approach", "approach", "turn", "turn"], "approach", 2),
        (["approach", "turn", "approach", "turn", "kick"], "turn", 3),  # the last run counts
        (["approach", "turn", "approach", "turn", "kick"], "approach", 2),
        (["wait", "approach", "turn", "turn"], "turn", None),  # runs to the episode's end
        (["wait", "wait"], "approach", None),  # never entered
    ],
)
def test_phase_end_is_the_last_sample_of_the_last_run_before_another_label(labels, phase, end):
    assert phase_end(labels, phase) == end
