"""Tests of module specs (`learner.discovery.spec`): exact JSON round trips, errors naming the
problem, goal tests with angles across +-pi, and the proxy value (in (0, 1], 1 in the goal, falling
with the distance to it, ignoring ``keep`` variables)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from learner.discovery.spec import SPEC_VERSION, ModuleSpec, VariableGoal
from learner.observe.features import FEATURES

BD, BA, BRA = (FEATURES.index(n) for n in ("ball_distance", "ball_angle", "ball_receiver_angle"))


def features(**values: float) -> np.ndarray:
    """One feature row (1, F): zeros except the named values."""
    row = np.zeros((1, len(FEATURES)))
    for name, value in values.items():
        row[0, FEATURES.index(name)] = value
    return row


def turn_spec() -> ModuleSpec:
    """Like the paper's LM2: reach ball-receiver alignment, keep the ball at the kicker, with
    the heading to the ball arbitrary."""
    return ModuleSpec(
        name="LM2",
        variables=(
            VariableGoal("ball_receiver_angle", "reach", 0.0123, 0.1, 0.6),
            VariableGoal("ball_distance", "keep", 0.04, 0.05, 0.3),
            VariableGoal("receiver_distance", "any", None, None, 1.7),
        ),
        behavior="pass",
        information=0.031415,
        recurrence=0.8537,
        thresholds={"attention": 0.2, "min_information": 0.005, "min_recurrence": 0.3},
        episodes=41,
        provenance={"space_raw_information": 0.1, "starts": [[0.5] * len(FEATURES)]},
    )


# --- JSON ------------------------------------------------------------------------------------


def test_json_round_trip_is_exact() -> None:
    """from_json(to_json(spec)) == spec (every float bit-identical), and the JSON is the same
    text again; the version is written as spec_version 1."""
    spec = turn_spec()
    text = spec.to_json()
    again = ModuleSpec.from_json(text)
    assert again == spec
    assert again.to_json() == text
    assert json.loads(text)["spec_version"] == SPEC_VERSION == 1
    assert again.variables[0].centre == 0.0123
    assert again.variable_names == ("ball_receiver_angle", "ball_distance", "receiver_distance")
    assert again.columns == [BRA, BD, FEATURES.index("receiver_distance")]


def spec_dict() -> dict:
    return json.loads(turn_spec().to_json())


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ("{not json", "not valid JSON"),
        ("[1, 2]", "must be an object"),
        (json.dumps({**spec_dict(), "spec_version": 2}), "version 2"),
        (json.dumps({k: v for k, v in spec_dict().items() if k != "spec_version"}), "None"),
        (json.dumps({k: v for k, v in spec_dict().items() if k != "variables"}), "variables"),
        (json.dumps({k: v for k, v in spec_dict().items() if k != "name"}), "name"),
        (json.dumps({**spec_dict(), "colour": "red"}), "colour"),
        (json.dumps({**spec_dict(), "variables": []}), "no variables"),
    ],
)
def test_bad_json_raises_value_error_naming_the_problem(text: str, named: str) -> None:
    with pytest.raises(ValueError, match=named):
        ModuleSpec.from_json(text)


def test_bad_variables_raise_value_error_naming_the_variable() -> None:
    def with_variable(**changes) -> str:
        data = spec_dict()
        data["variables"][0].update(changes)
        return json.dumps(data)

    cases = [
        (with_variable(role="any"), r"ball_receiver_angle.*'any'"),  # 'any' with a centre
        (with_variable(role="hold"), r"ball_receiver_angle.*role"),
        (with_variable(tolerance=0.0), r"ball_receiver_angle.*tolerance"),
        (with_variable(scale=-1.0), r"ball_receiver_angle.*scale"),
        (with_variable(name="ball_height"), "ball_height"),
        (with_variable(centre=None), r"ball_receiver_angle.*centre"),  # reach without a centre
    ]
    for text, named in cases:
        with pytest.raises(ValueError, match=named):
            ModuleSpec.from_json(text)
    missing = spec_dict()
    del missing["variables"][0]["scale"]
    with pytest.raises(ValueError, match="scale"):
        ModuleSpec.from_json(json.dumps(missing))


def test_a_spec_that_reaches_nothing_is_refused() -> None:
    data = spec_dict()
    data["variables"][0]["role"] = "keep"
    with pytest.raises(ValueError, match=r"'LM2' reaches nothing.*'reach'"):
        ModuleSpec.from_json(json.dumps(data))


# --- goal test ------------------------------------------------------------------------------


def back_spec(centre: float) -> ModuleSpec:
    return ModuleSpec("back", (VariableGoal("ball_receiver_angle", "reach", centre, 0.1, 0.5),))


def test_in_goal_wraps_angles_across_pi() -> None:
    """Centre pi - 0.05, tolerance 0.1: -pi + 0.02 (0.07 away across +-pi) is in the goal,
    pi - 0.2 (0.15 away) and -pi + 0.06 (0.11 away) are not; mirrored for centre -pi + 0.05."""
    values = np.array([-np.pi + 0.02, np.pi - 0.2, -np.pi + 0.06, np.pi, -np.pi, np.pi - 0.14])
    rows = np.zeros((len(values), len(FEATURES)))
    rows[:, BRA] = values
    expected = [True, False, False, True, True, True]
    assert back_spec(np.pi - 0.05).in_goal(rows).tolist() == expected
    rows[:, BRA] = -values
    assert back_spec(-np.pi + 0.05).in_goal(rows).tolist() == expected


def test_in_goal_needs_reach_and_keep_and_ignores_any() -> None:
    spec = turn_spec()
    assert spec.in_goal(features(ball_receiver_angle=0.0, ball_distance=0.04)).tolist() == [True]
    # keep lost
    assert spec.in_goal(features(ball_receiver_angle=0.0, ball_distance=0.2)).tolist() == [False]
    # reach not reached
    assert spec.in_goal(features(ball_receiver_angle=0.3, ball_distance=0.04)).tolist() == [False]
    # the arbitrary variable can be anything, even unobserved
    row = features(ball_receiver_angle=0.0, ball_distance=0.04, receiver_distance=np.nan)
    assert spec.in_goal(row).tolist() == [True]
    # an unobserved goal variable is not in the goal
    assert spec.in_goal(features(ball_receiver_angle=np.nan, ball_distance=0.04)).tolist() == [
        False
    ]


def test_a_kept_variable_is_lost_beyond_twice_its_tolerance_only_if_it_held_at_the_start():
    spec = turn_spec()  # keeps ball_distance at 0.04 +- 0.05
    held = spec.kept(features(ball_distance=0.06)[0])
    assert held.tolist() == [True]
    assert not spec.lost(features(ball_distance=0.139)[0], held)  # within 2 x 0.05
    assert spec.lost(features(ball_distance=0.141)[0], held)
    assert spec.lost(features(ball_distance=np.nan)[0], held)  # the ball out of sight
    not_held = spec.kept(features(ball_distance=1.0)[0])
    assert not_held.tolist() == [False]
    assert not spec.lost(features(ball_distance=3.0)[0], not_held)


def test_errors_are_each_variables_error_wrapped_for_angles_and_the_value_of_an_any() -> None:
    """`ModuleSpec.errors`: per variable, in the spec's order, what `VariableGoal.error` gives
    (an angle's across +-pi the short way round), an ``any`` variable's value as it is, NaN
    where unobserved; and a held flag per kept variable is required by `lost`."""
    spec = turn_spec()  # ball_receiver_angle reach 0.0123, ball_distance keep 0.04, any
    rows = np.vstack(
        [
            features(ball_receiver_angle=-np.pi + 0.01, ball_distance=0.1, receiver_distance=3.0),
            features(ball_receiver_angle=np.nan, ball_distance=0.04, receiver_distance=np.nan),
        ]
    )
    e = spec.errors(rows)
    assert e.shape == (2, 3)
    assert e[0, 0] == pytest.approx(spec.variables[0].error(-np.pi + 0.01))
    assert e[0, 0] == pytest.approx(np.pi - 0.0023)  # -pi - 0.0023, the short way round
    assert e[0, 1] == pytest.approx(0.06) and e[0, 2] == 3.0
    assert np.isnan(e[1, 0]) and e[1, 1] == pytest.approx(0.0) and np.isnan(e[1, 2])
    with pytest.raises(ValueError, match="one flag per kept variable"):
        spec.lost(rows[0], np.array([True, True]))


def test_tolerance_edge_is_inside() -> None:
    spec = ModuleSpec("near", (VariableGoal("ball_distance", "reach", 0.5, 0.25, 1.0),))
    rows = np.zeros((4, len(FEATURES)))
    rows[:, BD] = [0.25, 0.75, 0.2499, 0.7501]
    assert spec.in_goal(rows).tolist() == [True, True, False, False]


# --- proxy value -----------------------------------------------------------------------------


def test_proxy_value_is_one_in_the_goal_and_exp_of_the_distance_outside() -> None:
    """Reach ball_receiver_angle 0.0123 +- 0.1, scale 0.6: 1 within tolerance; at 0.5123 (0.4
    beyond the tolerance) exp(-0.4 / 0.6) = 0.5134."""
    spec = turn_spec()
    inside = features(ball_receiver_angle=0.0123 + 0.0999, ball_distance=0.04)
    assert spec.proxy_value(inside).tolist() == [1.0]
    outside = features(ball_receiver_angle=0.5123, ball_distance=0.04)
    assert spec.proxy_value(outside)[0] == pytest.approx(math.exp(-0.4 / 0.6), rel=1e-9)
    assert spec.value(outside)[0] == spec.proxy_value(outside)[0]  # the ValueModule protocol


def test_keep_variables_count_in_the_goal_but_not_in_the_proxy_value() -> None:
    """Ball 1 m from the kicker (keep: 0.04 +- 0.05) with the receiver lined up: not in the
    goal, but the proxy value is 1 (the module makes progress in what it reaches)."""
    spec = turn_spec()
    row = features(ball_receiver_angle=0.0123, ball_distance=1.0)
    assert spec.in_goal(row).tolist() == [False]
    assert spec.proxy_value(row).tolist() == [1.0]
    assert spec.goal_distance(row)[0] == pytest.approx((1.0 - 0.04 - 0.05) / 0.3)


def two_variable_spec() -> ModuleSpec:
    return ModuleSpec(
        "LM1",
        (
            VariableGoal("ball_distance", "reach", 0.05, 0.05, 0.8),
            VariableGoal("ball_angle", "reach", 0.0, 0.15, 0.3),
        ),
    )


@settings(max_examples=200, deadline=None)
@given(
    distance=st.floats(-0.3, 12.0),
    angle=st.floats(-np.pi, np.pi),
    step=st.floats(0.001, 1.0),
)
def test_proxy_value_is_in_unit_interval_and_falls_away_from_the_goal(distance, angle, step):
    """Anywhere on the field the proxy value is in (0, 1], exactly 1 in the goal (no keep
    variables) and exp(-distance) with a distance > 0 outside it; moving the ball further away
    lowers it strictly once outside the tolerance, turning the angle further from 0 never
    raises it."""
    spec = two_variable_spec()
    row = features(ball_distance=distance, ball_angle=angle)
    v = spec.proxy_value(row)[0]
    assert 0.0 < v <= 1.0
    if spec.in_goal(row)[0]:
        assert v == 1.0
    else:
        d = spec.goal_distance(row)[0]
        assert d > 0.0
        assert v == pytest.approx(math.exp(-d), rel=1e-14)
    farther = features(ball_distance=max(distance, 0.1) + step, ball_angle=angle)
    v_far = spec.proxy_value(farther)[0]
    base = spec.proxy_value(features(ball_distance=max(distance, 0.1), ball_angle=angle))[0]
    assert v_far < base
    wider = features(ball_distance=distance, ball_angle=math.copysign(min(abs(angle), 2.0), angle))
    turned = features(
        ball_distance=distance,
        ball_angle=math.copysign(min(abs(angle), 2.0) + step, angle or 1.0),
    )
    assert spec.proxy_value(turned)[0] <= spec.proxy_value(wider)[0]


def test_proxy_value_is_nan_where_a_reached_variable_is_unobserved() -> None:
    spec = two_variable_spec()
    assert np.isnan(spec.proxy_value(features(ball_distance=np.nan))[0])
    assert spec.in_goal(features(ball_distance=np.nan)).tolist() == [False]


# --- repeats ---------------------------------------------------------------------------------


def test_a_goal_with_fewer_variables_at_the_same_values_repeats_the_module() -> None:
    """The turn seen without the ball's distance (hidden behind the kicker) repeats the turn;
    a goal elsewhere, a variable the turn lacks, or a reached variable the turn only keeps (the
    approach reaches the ball the turn keeps) make a different module."""
    turn = turn_spec()

    def spec(*variables: VariableGoal) -> ModuleSpec:
        return ModuleSpec(name="LM9", variables=variables)

    unseen_ball = spec(
        VariableGoal("ball_receiver_angle", "reach", -0.08, 0.05, 0.6),
        VariableGoal("goal_distance", "any", None, None, 4.0),
    )
    assert unseen_ball.repeats(turn)
    assert not turn.repeats(unseen_ball)  # the turn also keeps the ball
    elsewhere = spec(VariableGoal("ball_receiver_angle", "reach", 0.5, 0.1, 0.6))
    assert not elsewhere.repeats(turn)
    other_variable = spec(VariableGoal("ball_goal_angle", "reach", 0.0, 0.1, 0.6))
    assert not other_variable.repeats(turn)
    approach = spec(VariableGoal("ball_distance", "reach", 0.04, 0.05, 0.3))
    assert not approach.repeats(turn)
