"""The Table I oracle every Table I assertion depends on (`learner.report.table_one`): what
matches each paper module, what does not, the receiver/goal angle equivalence, and the
per-behaviour recovery (each paper module exactly once)."""

from __future__ import annotations

import pytest

from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.report.table_one import matches, recovered


def spec(name: str, *variables: tuple) -> ModuleSpec:
    """A spec from (variable, role, centre, tolerance) rows (centre None: ``any``)."""
    return ModuleSpec(
        name,
        tuple(
            VariableGoal(v, role, c, None if c is None else t, 1.0) for v, role, c, t in variables
        ),
    )


APPROACH = spec("A", ("ball_distance", "reach", 0.05, 0.05), ("ball_angle", "reach", 0.0, 0.2))
TURN = spec(
    "T",
    ("ball_distance", "keep", 0.04, 0.06),
    ("ball_angle", "keep", 0.01, 0.2),
    ("ball_receiver_angle", "reach", 0.0, 0.2),
)
SHOT_TURN = spec(
    "S",
    ("ball_distance", "keep", 0.04, 0.06),
    ("ball_angle", "keep", 0.0, 0.2),
    ("goal_angle", "reach", 0.02, 0.15),
)


def test_the_paper_modules_match_themselves_and_nothing_else() -> None:
    """The approach is LM1 only, the turn to the receiver LM2 only, the turn to the goal (by the
    equivalent `goal_angle`) LM3 only."""
    table = {m: [matches(s, m) for s in (APPROACH, TURN, SHOT_TURN)] for m in ("LM1", "LM2", "LM3")}
    assert table == {
        "LM1": [True, False, False],
        "LM2": [False, True, False],
        "LM3": [False, False, True],
    }


@pytest.mark.parametrize(
    ("module", "paper", "why"),
    [
        (spec("x", ("ball_distance", "reach", 0.3, 0.05), ("ball_angle", "reach", 0.0, 0.2)),
         "LM1", "the ball 0.3 m away is not in contact (0.05 +- 0.1)"),
        (spec("x", ("ball_distance", "keep", 0.05, 0.05), ("ball_angle", "reach", 0.0, 0.2)),
         "LM1", "the defining distance is kept, not reached"),
        (spec("x", ("ball_distance", "reach", 0.05, 0.05), ("ball_angle", "any", None, None)),
         "LM1", "the angle to the ball is arbitrary, Table I fixes it at 0"),
        (spec("x", ("ball_distance", "reach", 0.05, 0.05), ("ball_angle", "reach", 0.0, 0.2),
              ("receiver_distance", "reach", 2.0, 0.5)),
         "LM1", "it reaches a variable Table I does not list"),
        (spec("x", ("ball_angle", "keep", 0.0, 0.2), ("ball_receiver_angle", "reach", 0.4, 0.2)),
         "LM2", "ball and receiver 0.4 rad apart are not lined up (0 +- 0.15)"),
        (spec("x", ("ball_receiver_angle", "reach", 0.0, 0.2)),
         "LM2", "the angle to the ball is missing"),
    ],
)  # fmt: skip
def test_a_module_that_differs_from_the_paper_does_not_match(module, paper, why) -> None:
    assert not matches(module, paper), why


def test_an_arbitrary_paper_variable_may_be_absent_held_or_any() -> None:
    """Table I's "distance to ball: arbitrary" in LM2 is met by a kept distance (the turn
    holds the ball), by ``any`` and by no distance at all."""
    held = TURN
    anything = spec("x", ("ball_distance", "any", None, None), *[
        (v.name, v.role, v.centre, v.tolerance) for v in TURN.variables[1:]
    ])  # fmt: skip
    absent = spec("x", *[(v.name, v.role, v.centre, v.tolerance) for v in TURN.variables[1:]])
    assert matches(held, "LM2") and matches(anything, "LM2") and matches(absent, "LM2")


def test_a_behaviour_is_recovered_with_each_paper_module_exactly_once() -> None:
    """Passes need LM1 and LM2; shots LM1 and LM3, the LM1 possibly reused; a second approach
    or a missing module is a miss; a behaviour outside the paper has no Table I."""
    assert recovered("pass", [TURN, APPROACH], [])
    assert not recovered("pass", [TURN], [])
    assert recovered("shoot", [SHOT_TURN], [APPROACH, TURN])
    assert not recovered("shoot", [SHOT_TURN, APPROACH], [APPROACH])  # a second approach
    assert recovered("shoot", [APPROACH, SHOT_TURN], [])
    assert recovered("mark", [APPROACH], []) is None
