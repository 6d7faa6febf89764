"""Tests of the demonstrator-centric state variables (`learner.observe.features`): the names
contract, wrapped angles, NaN for what the camera did not see, agreement with the true geometry, and
independence of where the observer stands (noise-free camera, float32 observations)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from demonstrators import record
from learner.observe.features import (
    ANGULAR,
    FEATURES,
    KIND,
    OnlineFeatures,
    angular_mask,
    demonstrator_features,
    feature_index,
    own_features,
    relational_features,
    true_features,
)
from msl_env import AGENTS, SensorConfig, SoccerConfig, observation_layout, state_layout, wrap_angle
from msl_env.sensors import OmniCamera

R, RB = 0.25, 0.11  # robot and ball radius of the default config
GOAL = complex(9.0, 0.0)  # centre of the opponent goal mouth
NON_GOAL = [FEATURES.index(n) for n in FEATURES[:6]]  # need neither goal nor ball speed
RELATIONAL = list(range(len(FEATURES) - 1))  # every feature but ball_speed
ANGLE_COLUMNS = [FEATURES.index(n) for n in sorted(ANGULAR)]
CAMERA = OmniCamera(SoccerConfig(sensor=SensorConfig(noise=False)))
OBSERVER = observation_layout("observer")


def observe(
    passer, receiver, observer, ball, present=(True, True, True), camera: OmniCamera = CAMERA
) -> np.ndarray:
    """(3, D) observations of (x, y, heading) robots standing still and a ball at rest."""
    robots = np.array([[*p, 0.0, 0.0, 0.0] for p in (passer, receiver, observer)])
    return camera.observe(
        robots,
        np.array(present),
        np.array([*ball, 0.0, 0.0]),
        np.ones(3),
        np.random.default_rng(0),
    )


def truth(passer, receiver, ball) -> np.ndarray:
    """The relational features of `passer` computed from the true world geometry."""
    me, recv, b = complex(*passer[:2]), complex(*receiver[:2]), complex(*ball)
    heading = passer[2]

    def direction(z: complex) -> float:
        return float(wrap_angle(math.atan2(z.imag, z.real) - heading))

    ball_a, recv_a, goal_a = direction(b - me), direction(recv - me), direction(GOAL - me)
    own_a = direction(-GOAL - me)
    return np.array(
        [
            abs(b - me) - R - RB,
            ball_a,
            abs(recv - me) - 2 * R,
            recv_a,
            float(wrap_angle(recv_a - ball_a)),
            abs(recv - b) - R - RB,
            abs(GOAL - me) - R,
            goal_a,
            float(wrap_angle(goal_a - ball_a)),
            abs(GOAL - b) - RB,
            abs(-GOAL - me) - R,
            own_a,
            float(wrap_angle(own_a - ball_a)),
            abs(-GOAL - b) - RB,
        ]
    )


def assert_features_close(a: np.ndarray, b: np.ndarray, columns: list[int], atol: float) -> None:
    """Distances by difference, angles by their wrapped difference (pi and -pi are one angle)."""
    for c in columns:
        diff = a[..., c] - b[..., c]
        if FEATURES[c] in ANGULAR:
            diff = wrap_angle(diff)
        assert np.all(np.abs(diff) <= atol), (FEATURES[c], a[..., c], b[..., c])


def visible(obs_row: np.ndarray, agent: str, names: tuple[str, ...]) -> bool:
    get = observation_layout(agent).decode(obs_row)
    return all(get[f"{n}.visible"] > 0.5 for n in names)


# --- scenes ----------------------------------------------------------------------------------

coordinate_x = st.floats(-8.0, 8.0, allow_nan=False)
coordinate_y = st.floats(-5.5, 5.5, allow_nan=False)
angle = st.floats(-math.pi, math.pi, allow_nan=False)
pose = st.tuples(coordinate_x, coordinate_y, angle)
point = st.tuples(coordinate_x, coordinate_y)


def well_separated(robots: list[tuple], ball: tuple) -> bool:
    """Robots >= 0.6 m apart (centres), the ball >= 0.4 m from every robot centre."""
    for i, a in enumerate(robots):
        if math.dist(a[:2], ball) < 0.4:
            return False
        for b in robots[i + 1 :]:
            if math.dist(a[:2], b[:2]) < 0.6:
                return False
    return True


def assume_scene(passer, receiver, observer, ball) -> np.ndarray:
    """Observations of a physical scene in which the observer sees ball, passer and receiver."""
    assume(well_separated([passer, receiver, observer], ball))
    obs = observe(passer, receiver, observer, ball)
    assume(visible(obs[2], "observer", ("ball", "passer", "receiver", "opponent_goal", "own_goal")))
    return obs


SCENE_SETTINGS = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.filter_too_much]
)


# --- the names contract ----------------------------------------------------------------------


def test_feature_names_order_and_kinds_are_the_contract() -> None:
    """15 features in this exact order: the ball, then four per object (the receiver, the
    opponent goal, the own goal), the ball speed last; 7 angles, 7 distances, 1 speed."""
    assert FEATURES == (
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
    assert (
        frozenset(
            {
                "ball_angle",
                "receiver_angle",
                "ball_receiver_angle",
                "goal_angle",
                "ball_goal_angle",
                "own_goal_angle",
                "ball_own_goal_angle",
            }
        )
        == ANGULAR
    )
    assert set(KIND) == set(FEATURES)
    assert [n for n in FEATURES if KIND[n] == "angle"] == [n for n in FEATURES if n in ANGULAR]
    assert [n for n in FEATURES if KIND[n] == "speed"] == ["ball_speed"]
    assert sum(KIND[n] == "distance" for n in FEATURES) == 7
    assert angular_mask().tolist() == [n in ANGULAR for n in FEATURES]
    assert [feature_index(n) for n in FEATURES] == list(range(15))
    with pytest.raises(ValueError, match="ball_height"):
        feature_index("ball_height")


def test_every_feature_matrix_has_the_contract_columns() -> None:
    obs = observe((0.0, 0.0, 0.0), (3.0, 2.0, 0.0), (-2.0, -3.0, 1.0), (1.0, 0.0))
    assert demonstrator_features(obs[2:3]).shape == (1, len(FEATURES))
    assert own_features(obs[0:1], agent="passer").shape == (1, len(FEATURES))
    assert relational_features(obs[2:3]).shape == (1, len(FEATURES) - 1)


# --- values ----------------------------------------------------------------------------------


@SCENE_SETTINGS
@given(passer=pose, receiver=pose, observer=pose, ball=point)
def test_features_equal_the_true_geometry(passer, receiver, observer, ball) -> None:
    """With the noise off, the ten relational features seen by the observer equal the ones
    computed from the world state to 1e-4 (m, rad), and every angle is in (-pi, pi]."""
    obs = assume_scene(passer, receiver, observer, ball)
    got = demonstrator_features(obs[2:3])[0]
    assert_features_close(got, truth(passer, receiver, ball), RELATIONAL, 1e-4)
    angles = got[ANGLE_COLUMNS]
    assert np.all((angles > -np.pi) & (angles <= np.pi))


def test_angle_difference_across_pi_is_wrapped() -> None:
    """Ball at +(pi - 0.1) and receiver at -(pi - 0.1) from the passer (both behind it): the raw
    difference is -2 pi + 0.2, the feature is +0.2; the goal straight behind gives |angle| = pi."""
    a = math.pi - 0.1
    passer = (0.0, 0.0, 0.0)
    ball = (2.0 * math.cos(a), 2.0 * math.sin(a))
    receiver = (4.0 * math.cos(-a), 4.0 * math.sin(-a), 0.0)
    obs = observe(passer, receiver, (0.0, 5.0, -math.pi / 2), ball)
    f = demonstrator_features(obs[2:3])[0]
    assert f[FEATURES.index("ball_angle")] == pytest.approx(a, abs=1e-4)
    assert f[FEATURES.index("receiver_angle")] == pytest.approx(-a, abs=1e-4)
    assert f[FEATURES.index("ball_receiver_angle")] == pytest.approx(0.2, abs=1e-4)
    # facing away from the goal: the goal is at +-pi, reported inside (-pi, pi]
    obs = observe((3.0, 0.0, math.pi), (0.0, 3.0, 0.0), (0.0, -4.0, 0.0), (1.0, 1.0))
    goal_angle = demonstrator_features(obs[2:3])[0, FEATURES.index("goal_angle")]
    assert -np.pi < goal_angle <= np.pi
    assert abs(goal_angle) == pytest.approx(np.pi, abs=1e-4)


# --- NaN for what was not seen ---------------------------------------------------------------

BALL_COLUMNS = [
    "ball_distance",
    "ball_angle",
    "ball_receiver_angle",
    "ball_receiver_distance",
    "ball_goal_angle",
    "ball_goal_distance",
    "ball_own_goal_angle",
    "ball_own_goal_distance",
    "ball_speed",
]
RECEIVER_COLUMNS = [
    "receiver_distance",
    "receiver_angle",
    "ball_receiver_angle",
    "ball_receiver_distance",
]
GOAL_COLUMNS = ["goal_distance", "goal_angle", "ball_goal_angle", "ball_goal_distance"]


def nan_columns(features: np.ndarray) -> list[str]:
    return [n for n, v in zip(FEATURES, features, strict=True) if np.isnan(v)]


def two_samples(obs_row: np.ndarray) -> np.ndarray:
    """The same observation twice, so the ball speed has its two samples (0 m/s)."""
    return np.stack([obs_row, obs_row])


def test_visible_scene_has_no_nan() -> None:
    obs = observe((0.0, 0.0, 0.0), (3.0, 2.0, 0.0), (-2.0, -3.0, 1.0), (1.0, 0.0))
    f = demonstrator_features(two_samples(obs[2]))
    assert nan_columns(f[1]) == []
    assert f[1, FEATURES.index("ball_speed")] == 0.0
    assert nan_columns(f[0]) == ["ball_speed"]  # one sample has no speed yet


def test_occluded_ball_makes_exactly_the_ball_variables_nan() -> None:
    """Observer at the origin, passer 3 m ahead, ball 5 m ahead: the passer hides the ball."""
    obs = observe((3.0, 0.0, 0.0), (3.0, 3.0, 0.0), (0.0, 0.0, 0.0), (5.0, 0.0))
    assert OBSERVER.get(obs[2], "ball.visible") == 0.0
    f = demonstrator_features(two_samples(obs[2]))[1]
    assert nan_columns(f) == BALL_COLUMNS


def test_ball_out_of_range_makes_the_ball_variables_nan() -> None:
    """The ball 13 m from the observer is beyond the 12 m ball range."""
    obs = observe((4.0, 1.0, 0.0), (3.0, 3.0, 0.0), (-8.0, 0.0, 0.0), (5.0, 0.0))
    assert OBSERVER.get(obs[2], "passer.visible") == 1.0
    assert OBSERVER.get(obs[2], "ball.visible") == 0.0
    assert nan_columns(demonstrator_features(two_samples(obs[2]))[1]) == BALL_COLUMNS


def test_absent_receiver_makes_exactly_the_receiver_variables_nan() -> None:
    obs = observe(
        (0.0, 0.0, 0.0), (3.0, 2.0, 0.0), (-2.0, -3.0, 1.0), (1.0, 0.0), (True, False, True)
    )
    assert nan_columns(demonstrator_features(two_samples(obs[2]))[1]) == RECEIVER_COLUMNS


def test_unseen_demonstrator_makes_exactly_its_own_relations_nan() -> None:
    """The receiver hides the passer: the 11 variables measured from the passer are NaN; the
    ball-to-receiver and ball-to-goal distances and the ball speed do not need it."""
    obs = observe((6.0, 0.0, 0.0), (3.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 1.5))
    assert OBSERVER.get(obs[2], "passer.visible") == 0.0
    f = demonstrator_features(two_samples(obs[2]))[1]
    independent = [
        "ball_receiver_distance",
        "ball_goal_distance",
        "ball_own_goal_distance",
        "ball_speed",
    ]
    assert nan_columns(f) == [n for n in FEATURES if n not in independent]


def test_goal_out_of_range_makes_exactly_the_goal_variables_nan() -> None:
    camera = OmniCamera(SoccerConfig(sensor=SensorConfig(noise=False, goal_range=6.0)))
    obs = observe((-4.0, 0.0, 0.0), (-3.0, 3.0, 0.0), (-6.0, -1.0, 0.0), (-3.0, 0.0), camera=camera)
    f = demonstrator_features(two_samples(obs[2]))[1]
    assert nan_columns(f) == GOAL_COLUMNS


def test_bad_inputs_raise_value_error_naming_them() -> None:
    obs = observe((0.0, 0.0, 0.0), (3.0, 2.0, 0.0), (-2.0, -3.0, 1.0), (1.0, 0.0))
    with pytest.raises(ValueError, match=r"\(T, D\)"):
        demonstrator_features(obs[2])
    with pytest.raises(ValueError, match="'goalie'"):
        demonstrator_features(obs[2:3], demonstrator="goalie")
    with pytest.raises(ValueError, match="'observer'"):  # the observer does not see itself
        demonstrator_features(obs[2:3], demonstrator="observer")


# --- independence of the viewpoint -----------------------------------------------------------


@SCENE_SETTINGS
@given(passer=pose, receiver=pose, observer=pose, other=pose, ball=point)
def test_features_do_not_depend_on_where_the_observer_stands(
    passer, receiver, observer, other, ball
) -> None:
    """Moving the observer to another pose changes its whole view but not the passer's
    relational variables (to 1e-4 m / rad: float32 observations)."""
    first = assume_scene(passer, receiver, observer, ball)
    second = assume_scene(passer, receiver, other, ball)
    a = demonstrator_features(first[2:3])[0]
    b = demonstrator_features(second[2:3])[0]
    assert_features_close(a, b, RELATIONAL, 1e-4)


def rigid(p: tuple, theta: float, shift: tuple) -> tuple:
    """Rotate (x, y[, heading]) by theta about the origin, then translate by shift."""
    z = complex(p[0], p[1]) * complex(math.cos(theta), math.sin(theta))
    moved = (z.real + shift[0], z.imag + shift[1])
    return (*moved, p[2] + theta) if len(p) == 3 else moved


@SCENE_SETTINGS
@given(
    passer=pose,
    receiver=pose,
    observer=pose,
    other=pose,
    ball=point,
    theta=angle,
    shift=st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
)
def test_a_rigidly_moved_scene_has_the_same_non_goal_variables(
    passer, receiver, observer, other, ball, theta, shift
) -> None:
    """Rotating and translating passer, receiver and ball (the goals cannot move), watched from
    an unrelated observer pose, leaves the six variables without the goal unchanged (1e-4)."""
    first = assume_scene(passer, receiver, observer, ball)
    moved = assume_scene(
        rigid(passer, theta, shift), rigid(receiver, theta, shift), other, rigid(ball, theta, shift)
    )
    a = demonstrator_features(first[2:3])[0]
    b = demonstrator_features(moved[2:3])[0]
    assert_features_close(a, b, NON_GOAL, 1e-4)


@SCENE_SETTINGS
@given(passer=pose, receiver=pose, observer=pose, ball=point)
def test_own_features_equal_the_features_an_observer_sees(passer, receiver, observer, ball) -> None:
    """The passer's variables from its own camera equal those the observer computes for it
    (noise off, 1e-4): what a module learns by watching means the same in its own body."""
    obs = assume_scene(passer, receiver, observer, ball)
    assume(visible(obs[0], "passer", ("ball", "receiver")))
    own = own_features(obs[0:1], agent="passer")[0]
    seen = demonstrator_features(obs[2:3])[0]
    assert_features_close(own, seen, RELATIONAL, 1e-4)


@SCENE_SETTINGS
@given(passer=pose, receiver=pose, observer=pose, ball=point)
def test_true_features_are_what_a_noiseless_camera_sees(passer, receiver, observer, ball) -> None:
    """`true_features` from the world state equals the observer's features of the passer with
    the noise off (1e-4: float32 observations): scoring against the ground truth scores the
    same variables the observer learns from."""
    obs = assume_scene(passer, receiver, observer, ball)
    state = np.zeros(state_layout().size)
    named = state_layout()
    for agent, pose_ in zip(AGENTS, (passer, receiver, observer), strict=True):
        for field, value in zip(("x", "y", "heading"), pose_, strict=True):
            state[named.index(f"{agent}.{field}")] = value
        state[named.index(f"{agent}.present")] = 1.0
    state[named.index("ball.x")], state[named.index("ball.y")] = ball
    truth = true_features(state[None], SoccerConfig())[0]
    assert_features_close(truth, demonstrator_features(obs[2:3])[0], RELATIONAL, 1e-4)
    assert truth[-1] == 0.0  # the ball at rest


# --- online == batch -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def episodes() -> list[np.ndarray]:
    data = record("pass", 2, seed=3)
    return [e.observations for e in data.episodes()]


def test_online_features_equal_the_batch_functions(episodes) -> None:
    """Two recorded passes (noise on), one `OnlineFeatures` reset between them: every value
    equals `demonstrator_features` / `own_features` (1e-12; NaN in the same places)."""
    online = OnlineFeatures("passer")
    own = OnlineFeatures(subject=None)
    nan_rows = 0
    for obs in episodes:
        online.reset()
        own.reset()
        got = np.array([online.update(row) for row in obs])
        got_own = np.array([own.update(row) for row in obs])
        expected = demonstrator_features(obs)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
        np.testing.assert_allclose(got_own, own_features(obs), rtol=0, atol=1e-12)
        assert np.isfinite(expected[:, -1]).sum() > 0.5 * len(obs)  # the speed is compared
        nan_rows += int(np.isnan(expected).any(axis=1).sum())
    assert nan_rows >= 2  # at least the first sample of each episode has no speed
