"""Tests of the practice ground of one module (`learner.act.practice.PracticeEnv`): the gymnasium
contract, the reward facts (+1 at the goal, -1 when a kept variable is lost, telescoping
shaping), observed starts that place the observer as the demonstrator was, the time limit and
seeded determinism."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from learner.act.practice import (
    PracticeConfig,
    PracticeEnv,
    context_columns,
    encode,
    module_input_size,
    module_inputs,
    reached,
)
from learner.act.primitives import PRIMITIVE_NAMES
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.observe.features import FEATURES
from msl_env import SensorConfig, SoccerConfig, state_layout, wrap_angle

STOP = PRIMITIVE_NAMES.index("stop")
FORWARD_SLOW = PRIMITIVE_NAMES.index("forward_slow")
FORWARD = PRIMITIVE_NAMES.index("forward")
TURN_LEFT = PRIMITIVE_NAMES.index("turn_left")
STEP_COST = PracticeConfig().step_cost
STATE = state_layout()
NOISELESS = SoccerConfig(sensor=SensorConfig(noise=False))


def start_row(**values: float) -> list[float]:
    """A demonstrator-centric start (NaN except the named features)."""
    row = np.full(len(FEATURES), np.nan)
    for name, value in values.items():
        row[FEATURES.index(name)] = value
    return row.tolist()


def spec_of(*variables: VariableGoal, starts: list[list[float]] | None = None) -> ModuleSpec:
    return ModuleSpec("LM", tuple(variables), provenance={"starts": starts} if starts else {})


def approach(centre=0.05, tolerance=0.1, keep_angle: float | None = None, starts=None):
    """Reach the ball (distance scale 2 m, so encodings stay unclipped within 10 m); optionally
    keep the ball angle at 0 +- `keep_angle`; otherwise reach it within 0.3 rad."""
    angle = (
        VariableGoal("ball_angle", "keep", 0.0, keep_angle, 0.5)
        if keep_angle is not None
        else VariableGoal("ball_angle", "reach", 0.0, 0.3, 0.5)
    )
    return spec_of(
        VariableGoal("ball_distance", "reach", centre, tolerance, 2.0), angle, starts=starts
    )


def decode(spec: ModuleSpec, obs: np.ndarray) -> dict[str, float]:
    """The spec's variables back from the encoded observation (errors from the goal centre)."""
    out, k = {}, 0
    for v in spec.variables:
        if v.name in ("ball_angle", "receiver_angle", "ball_receiver_angle"):
            error = math.atan2(float(obs[k]), float(obs[k + 1]))
            k += 2
        else:
            error = float(obs[k]) * v.scale
            k += 1
        out[v.name] = error + (0.0 if v.arbitrary else v.centre)
    return out


def phi(env: PracticeEnv, obs: np.ndarray) -> float:
    """The env's shaping potential of the state the encoded observation describes."""
    row = np.full(len(FEATURES), np.nan)
    for name, value in decode(env.module_spec, obs).items():
        row[FEATURES.index(name)] = value
    return env.potential(row)


def true_ball_relation(env: PracticeEnv) -> tuple[float, float]:
    """Observer-to-ball surface distance and bearing from the world's true state."""
    s = env.soccer.state()
    me = complex(s[STATE.index("observer.x")], s[STATE.index("observer.y")])
    ball = complex(s[STATE.index("ball.x")], s[STATE.index("ball.y")])
    heading = s[STATE.index("observer.heading")]
    cfg = env.soccer.config
    to_ball = ball - me
    bearing = float(wrap_angle(math.atan2(to_ball.imag, to_ball.real) - heading))
    return abs(to_ball) - cfg.robot.radius - cfg.ball.radius, bearing


# --- gymnasium contract -----------------------------------------------------------------------


@pytest.mark.parametrize("with_receiver", [False, True])
def test_practice_env_passes_the_gymnasium_checker(with_receiver: bool) -> None:
    """`check_env` (render check skipped) raises nothing and warns nothing, for a ball-only
    spec and one with the receiver (which is then placed on the field)."""
    variables = [VariableGoal("ball_distance", "reach", 0.05, 0.1, 1.0)]
    if with_receiver:
        variables.append(VariableGoal("ball_receiver_angle", "reach", 0.0, 0.1, 0.5))
    env = PracticeEnv(spec_of(*variables, starts=[start_row(ball_distance=1.0, ball_angle=0.2)]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    # the ball's distance (2), its bearing (2), and with the relation to the receiver that
    # angle (3) and the receiver's bearing and distance (3)
    size = module_input_size(env.module_spec)
    assert env.observation_space.shape == (size,) == (4 + 6 * with_receiver,)
    assert env.action_space.n == len(PRIMITIVE_NAMES) == 14
    env.close()


def test_encoding_of_angles_and_distances() -> None:
    """Coarse part: an angle is (sin, cos) of its error, a distance its error over the scale
    clipped to +-5; fine part: tanh(error / (2 tolerance)) per goal variable; NaN encodes as 0."""
    spec = approach()
    row = np.array([start_row(ball_distance=1.05, ball_angle=-0.4), start_row(ball_distance=50.0)])
    x = encode(spec, row)
    assert x.dtype == np.float32 and x.shape == (2, 5)
    np.testing.assert_allclose(
        x[0],
        [0.5, math.sin(-0.4), math.cos(-0.4), math.tanh(1.0 / 0.2), math.tanh(-0.4 / 0.6)],
        rtol=1e-6,
    )
    np.testing.assert_allclose(x[1], [5.0, 0.0, 0.0, 1.0, 0.0])


def test_a_module_also_sees_where_the_bodies_its_variables_are_about_lie() -> None:
    """A module on the angle between ball and own goal alone gets the bearing and distance of
    the ball and of the own goal as inputs too (sin, cos; log(1 + d)), unseen as 0; a module
    whose variables already say where its bodies lie gets nothing more."""
    spec = spec_of(VariableGoal("ball_own_goal_angle", "reach", math.pi, 0.1, 1.0))
    names = [FEATURES[c] for c in context_columns(spec)]
    assert names == ["ball_angle", "ball_distance", "own_goal_angle", "own_goal_distance"]
    row = np.array(  # the own goal's distance unseen (NaN)
        start_row(ball_own_goal_angle=3.0, ball_angle=0.5, ball_distance=1.5, own_goal_angle=-1.0)
    )
    x = module_inputs(spec, row)
    assert x.shape == (1, module_input_size(spec)) == (1, 3 + 6)
    np.testing.assert_allclose(x[0, :3], encode(spec, row)[0])
    np.testing.assert_allclose(
        x[0, 3:],
        [math.sin(0.5), math.cos(0.5), math.log1p(1.5), math.sin(-1.0), math.cos(-1.0), 0.0],
        rtol=1e-6,
    )
    np.testing.assert_array_equal(module_inputs(approach(), row), encode(approach(), row))


# --- rewards ----------------------------------------------------------------------------------


def test_a_start_in_the_goal_succeeds_on_the_first_decision() -> None:
    """Observed start at 0.3 m and 0.1 rad from the ball, goal 0.3 +- 0.2 m and 0 +- 0.3 rad:
    standing still ends the attempt with success and reward 1 - 0.01 (no shaping in the goal)."""
    spec = approach(
        centre=0.3, tolerance=0.2, starts=[start_row(ball_distance=0.3, ball_angle=0.1)]
    )
    env = PracticeEnv(spec)
    _, info = env.reset(seed=0, options={"start": "observed"})
    assert info == {"success": False, "observed_start": True}
    _, reward, terminated, truncated, info = env.step(STOP)
    assert (terminated, truncated, info["success"]) == (True, False, True)
    assert reward == pytest.approx(1.0 - STEP_COST, abs=1e-12)
    env.close()


def resting(spec: ModuleSpec, speed: float | None = 0.3) -> ModuleSpec:
    """`spec` as a goal the demonstrations came to rest in, below `speed` m/s."""
    return dataclasses.replace(spec, provenance={**spec.provenance, "rest_speed": speed})


def test_a_goal_to_rest_in_is_reached_only_below_its_rest_speed() -> None:
    """`reached`: inside the region and translating no faster than the rest speed; turning in
    place is rest; without a rest speed the region is enough; outside it nothing is."""
    spec = approach(centre=0.3, tolerance=0.2)
    inside = np.array(start_row(ball_distance=0.3, ball_angle=0.1))
    outside = np.array(start_row(ball_distance=0.8, ball_angle=0.1))
    assert reached(resting(spec), inside, np.array([0.2, -0.2, 3.0]))  # 0.28 m/s
    assert not reached(resting(spec), inside, np.array([0.3, 0.1, 0.0]))  # 0.32 m/s
    assert reached(resting(spec, None), inside, np.array([1.5, 0.0, 0.0]))
    assert reached(spec, inside, np.array([1.5, 0.0, 0.0]))  # no rest speed at all
    assert not reached(resting(spec), outside, np.zeros(3))


def test_a_goal_to_rest_in_that_is_driven_through_is_no_success() -> None:
    """Goal 1 +- 0.1 m from the ball, start 1.3 m straight ahead: driving on (``forward``,
    1.5 m/s, reached at 3 m/s^2) crosses the goal faster than the rest speed, so a goal to rest
    in does not succeed on the way to the ball; one only to be reached succeeds as it is
    entered. Stopping in it succeeds once the robot has slowed down."""
    spec = approach(centre=1.0, tolerance=0.1, starts=[start_row(ball_distance=1.3, ball_angle=0)])
    for speed, succeeds in ((0.3, False), (None, True)):
        env = PracticeEnv(resting(spec, speed), env_config=NOISELESS)
        obs, _ = env.reset(seed=3, options={"start": "observed"})
        outcomes = []
        for _ in range(6):
            obs, _, terminated, truncated, info = env.step(FORWARD)
            outcomes.append(info["success"])
            if terminated or truncated:
                break
        assert any(outcomes) is succeeds
        if not succeeds:
            assert decode(spec, obs)["ball_distance"] < 0.9  # it did drive through the goal
        env.close()
    env = PracticeEnv(resting(spec), env_config=NOISELESS)
    env.reset(seed=3, options={"start": "observed"})
    for primitive in (FORWARD, FORWARD, FORWARD, STOP, STOP, STOP):
        _, _, terminated, _, info = env.step(primitive)
        if terminated:
            break
    assert info["success"]  # in the goal (the third decision), stopped within three more
    env.close()


@pytest.mark.parametrize("speed", [0, -0.3, True, "0.3"])
def test_a_spec_with_a_bad_rest_speed_is_refused(speed) -> None:
    spec = resting(approach(starts=[start_row(ball_distance=1.0, ball_angle=0.0)]), speed)
    with pytest.raises(ValueError, match=f"provenance rest_speed must be .* got {speed!r}"):
        PracticeEnv(spec)


def test_driving_to_the_ball_ends_with_the_goal_reward() -> None:
    """From 1 m straight ahead, creeping forward (0.375 m/s) reaches the goal (< 0.15 m) within
    50 decisions; the last reward is +1 on top of the step cost and the shaping term."""
    spec = approach(starts=[start_row(ball_distance=1.0, ball_angle=0.0)])
    env = PracticeEnv(spec)
    obs, _ = env.reset(seed=1, options={"start": "observed"})
    decisions = 0
    while decisions < 50:
        decisions += 1
        before = phi(env, obs)
        obs, reward, terminated, truncated, info = env.step(FORWARD_SLOW)
        shaping = phi(env, obs) - before
        if terminated or truncated:
            break
        assert reward == pytest.approx(-STEP_COST + shaping, abs=1e-5)
    assert info["success"] and terminated and not truncated
    assert decisions >= 5  # it really drove there: 0.85 m at most 0.0375 m per decision... ~23
    assert reward - (-STEP_COST + shaping) == pytest.approx(1.0, abs=1e-5)
    assert decode(spec, obs)["ball_distance"] <= 0.15 + 1e-6
    env.close()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_shaping_telescopes_over_an_attempt(seed: int) -> None:
    """Random primitives from a random start until the attempt ends: the rewards minus the
    step costs and the terminal +-1 sum to phi(end) - phi(start), with the env's potential of
    the states the observations describe (1e-4)."""
    spec = approach()
    env = PracticeEnv(spec)
    obs, _ = env.reset(seed=seed, options={"start": "random"})
    start = phi(env, obs)
    rng = np.random.default_rng(seed)
    total, done, steps = 0.0, False, 0
    while not done:
        obs, reward, terminated, truncated, info = env.step(int(rng.integers(len(PRIMITIVE_NAMES))))
        terminal = 1.0 if info["success"] else (-1.0 if terminated else 0.0)
        total += reward + STEP_COST - terminal
        done = terminated or truncated
        steps += 1
    assert steps >= 2
    assert total == pytest.approx(phi(env, obs) - start, abs=1e-4)
    assert abs(phi(env, obs) - start) > 1e-3  # the potential did change
    env.close()


def test_losing_a_kept_variable_ends_the_attempt_with_minus_one() -> None:
    """Keep the ball angle at 0 +- 0.1 (held at the start): turning in place ends the attempt
    on the first decision where |angle| exceeds twice the tolerance (0.2 rad), with -1 on top of
    the step cost and the shaping term, and not before."""
    spec = approach(keep_angle=0.1, starts=[start_row(ball_distance=1.0, ball_angle=0.0)])
    env = PracticeEnv(spec)
    obs, _ = env.reset(seed=2, options={"start": "observed"})
    assert abs(decode(spec, obs)["ball_angle"]) <= 0.1
    for _ in range(20):
        before = phi(env, obs)
        obs, reward, terminated, truncated, info = env.step(TURN_LEFT)
        angle = decode(spec, obs)["ball_angle"]
        if terminated:
            break
        assert abs(angle) <= 0.2
    assert terminated and not truncated and not info["success"]
    assert abs(angle) > 0.2
    assert reward - (-STEP_COST + phi(env, obs) - before) == pytest.approx(-1.0, abs=1e-5)
    env.close()


def test_a_keep_variable_not_held_at_the_start_cannot_be_lost() -> None:
    """The same spec started at 0.5 rad (outside 0 +- 0.1): 10 decisions of turning end
    nothing."""
    spec = approach(keep_angle=0.1, starts=[start_row(ball_distance=1.0, ball_angle=0.5)])
    env = PracticeEnv(spec)
    env.reset(seed=2, options={"start": "observed"})
    for _ in range(10):
        _, _, terminated, truncated, _ = env.step(TURN_LEFT)
        assert not (terminated or truncated)
    env.close()


@pytest.mark.parametrize(("time_limit", "decisions"), [(1.0, 10), (2.5, 25), (8.0, 80)])
def test_attempts_are_truncated_at_the_time_limit(time_limit: float, decisions: int) -> None:
    """Standing still far from an unreachable goal (0.05 +- 0.02 m; starts 0.3-4 m away):
    truncated exactly at decision time_limit / 0.1, never terminated, and each decision pays
    the step cost plus the (noise-only) change of the potential."""
    spec = approach(tolerance=0.02)
    env = PracticeEnv(spec, PracticeConfig(time_limit=time_limit))
    obs, _ = env.reset(seed=4, options={"start": "random"})
    for k in range(1, decisions + 1):
        before = phi(env, obs)
        obs, reward, terminated, truncated, _ = env.step(STOP)
        assert not terminated
        assert truncated == (k == decisions), k
        assert reward == pytest.approx(-STEP_COST + phi(env, obs) - before, abs=1e-5)
    env.close()


def test_a_noise_free_env_config_gives_a_noise_free_camera() -> None:
    """With the sensor noise off, standing still pays exactly the step cost every decision."""
    env = PracticeEnv(approach(tolerance=0.02), env_config=NOISELESS)
    assert env.soccer.config.sensor.noise is False
    env.reset(seed=4, options={"start": "random"})
    rewards = [env.step(STOP)[1] for _ in range(5)]
    assert rewards == [pytest.approx(-STEP_COST, abs=1e-12)] * 5
    env.close()


# --- starts ------------------------------------------------------------------------------------


STARTS = [
    start_row(ball_distance=0.8, ball_angle=0.0, receiver_distance=3.0, receiver_angle=1.2),
    start_row(ball_distance=2.5, ball_angle=-1.0, receiver_distance=4.0, receiver_angle=2.0),
    start_row(ball_distance=0.05, ball_angle=0.4, receiver_distance=2.0, receiver_angle=-1.5),
]


@pytest.mark.parametrize("index", range(len(STARTS)))
def test_observed_starts_place_the_observer_as_the_demonstrator_was(index: int) -> None:
    """Each of three observed starts, over 5 seeds (random ball spot and side), noise on: the
    world puts the observer at the start's ball distance and angle (1e-3 m / rad), its own noisy
    camera reads them within 5 cm / 0.05 rad, and the receiver within 10 cm / 0.05 rad."""
    start = STARTS[index]
    spec = spec_of(
        VariableGoal("ball_distance", "reach", 0.0, 0.05, 1.0),
        VariableGoal("ball_angle", "reach", 0.0, 0.1, 1.0),
        VariableGoal("receiver_distance", "any", None, None, 1.0),
        VariableGoal("receiver_angle", "any", None, None, 1.0),
        starts=[start],
    )
    env = PracticeEnv(spec, PracticeConfig(observed_share=1.0))
    want = dict(zip(FEATURES, start, strict=True))
    spots = set()
    for seed in range(5):
        obs, info = env.reset(seed=seed)
        assert info["observed_start"]
        distance, bearing = true_ball_relation(env)
        assert distance == pytest.approx(want["ball_distance"], abs=1e-3)
        assert float(wrap_angle(bearing - want["ball_angle"])) == pytest.approx(0.0, abs=1e-3)
        seen = decode(spec, obs)
        assert seen["ball_distance"] == pytest.approx(want["ball_distance"], abs=0.05)
        assert float(wrap_angle(seen["ball_angle"] - want["ball_angle"])) == pytest.approx(
            0, abs=0.05
        )
        assert seen["receiver_distance"] == pytest.approx(want["receiver_distance"], abs=0.1)
        assert float(wrap_angle(seen["receiver_angle"] - want["receiver_angle"])) == pytest.approx(
            0, abs=0.05
        )
        spots.add(round(float(env.soccer.state()[STATE.index("ball.x")]), 3))
    assert len(spots) == 5  # the scene itself is placed anew each time
    env.close()


def test_the_start_option_chooses_the_source() -> None:
    """'observed' and 'random' are obeyed; without observed starts every start is random."""
    spec = approach(starts=[start_row(ball_distance=1.0, ball_angle=0.0)])
    env = PracticeEnv(spec)
    assert env.reset(seed=0, options={"start": "observed"})[1]["observed_start"] is True
    assert env.reset(seed=0, options={"start": "random"})[1]["observed_start"] is False
    shares = [env.reset(seed=s)[1]["observed_start"] for s in range(40)]
    assert 8 <= sum(shares) <= 32  # observed_share 0.5
    plain = PracticeEnv(approach())
    assert not any(plain.reset(seed=s)[1]["observed_start"] for s in range(10))
    env.close()
    plain.close()


def test_random_starts_respect_the_start_distance_range() -> None:
    """20 random starts: the observer's true ball distance is within the configured 0.3-4.0 m."""
    env = PracticeEnv(approach())
    for seed in range(20):
        env.reset(seed=seed, options={"start": "random"})
        distance, _ = true_ball_relation(env)
        assert 0.3 - 1e-3 <= distance <= 4.0 + 1e-3
    env.close()


def test_random_starts_hold_the_kept_variables() -> None:
    """Keep the ball angle at 0.3 +- 0.1: 20 random starts put the ball at a true bearing within
    0.2-0.4 rad (the module's initiation set), at 0.3-4.0 m."""
    spec = spec_of(
        VariableGoal("ball_distance", "reach", 0.05, 0.1, 2.0),
        VariableGoal("ball_angle", "keep", 0.3, 0.1, 0.5),
    )
    env = PracticeEnv(spec)
    for seed in range(20):
        env.reset(seed=seed, options={"start": "random"})
        distance, bearing = true_ball_relation(env)
        assert 0.2 - 1e-3 <= bearing <= 0.4 + 1e-3
        assert 0.3 - 1e-3 <= distance <= 4.0 + 1e-3
    env.close()


def test_the_same_seed_replays_the_same_attempt() -> None:
    """Two envs, seed 3, the same 30 primitives: bit-identical observations and rewards; seed 4
    starts elsewhere."""

    def attempt(seed: int) -> tuple[list[np.ndarray], list[float]]:
        env = PracticeEnv(approach(starts=[start_row(ball_distance=1.5, ball_angle=0.5)]))
        obs, _ = env.reset(seed=seed)
        observations, rewards = [obs], []
        actions = np.random.default_rng(0).integers(len(PRIMITIVE_NAMES), size=30)
        for a in actions:
            obs, reward, terminated, truncated, _ = env.step(int(a))
            observations.append(obs)
            rewards.append(reward)
            if terminated or truncated:
                break
        env.close()
        return observations, rewards

    first, second = attempt(3), attempt(3)
    assert len(first[0]) == len(second[0]) >= 2
    assert all(np.array_equal(a, b) for a, b in zip(first[0], second[0], strict=True))
    assert first[1] == second[1]
    assert not np.array_equal(attempt(4)[0][0], first[0][0])


def test_an_observed_start_without_the_ball_is_refused_by_name() -> None:
    bad = start_row(ball_distance=1.0)  # ball_angle missing (NaN)
    with pytest.raises(ValueError, match="observed start 0 has no finite ball_distance"):
        PracticeEnv(approach(starts=[bad]))
