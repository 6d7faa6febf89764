"""What the omni-directional camera reports: geometry, noise, occlusion, range, and the frame.

Defaults (`msl_env.config.SensorConfig`): distance noise std 0.005 + 0.005 x range m, bearing
noise 0.005 rad, heading noise 0.015 rad, odometry noise 0.02; ball seen up to 12 m, robots up
to 15 m (centre distances); a robot's silhouette hides what lies behind it.
"""

import math

import numpy as np
import pytest

from msl_env import (
    AGENTS,
    FILL_ANGLE,
    FILL_DISTANCE,
    SoccerConfig,
    observation_layout,
    other_agents,
    state_layout,
    wrap_angle,
)
from msl_env.geometry import wrap_float
from msl_env.render import AGENT_COLOURS, PIXELS_PER_METRE

CONFIG = SoccerConfig()
ROBOT_R, BALL_R = CONFIG.robot.radius, CONFIG.ball.radius
GOAL_POINTS = {"opponent_goal": (9.0, 0.0), "own_goal": (-9.0, 0.0)}  # goal-mouth centres
# far from the play of each test, and never between an observer and what it looks at
ASIDE = {"receiver": (-6.0, 5.5, 0.0), "observer": (-6.0, -5.5, 0.0)}


def _view(env, agent, observations):
    return observation_layout(agent).decode(observations[agent])


def test_noise_free_readings_match_the_geometry(make_env):
    """Every reading of every agent equals the hand-computed geometry (surface-to-surface
    distance, bearing from the heading, relative heading) to float32 rounding (2e-6 at 20 m)."""
    poses = {
        "passer": (1.0, -0.5, 0.7),
        "receiver": (3.0, 2.0, -2.5),
        "observer": (-3.0, -2.5, 3.0),
    }
    ball = (2.0, -1.2)
    env = make_env()
    observations, _ = env.reset(seed=0, options={"poses": poses, "ball": ball})
    for agent in AGENTS:
        x, y, heading = poses[agent]
        expected = {}
        targets = {"ball": (ball, BALL_R, None)}
        targets |= {o: (poses[o][:2], ROBOT_R, poses[o][2]) for o in other_agents(agent)}
        targets |= {g: (p, 0.0, None) for g, p in GOAL_POINTS.items()}
        for name, ((tx, ty), radius, their_heading) in targets.items():
            expected[f"{name}.distance"] = math.hypot(tx - x, ty - y) - ROBOT_R - radius
            expected[f"{name}.bearing"] = float(wrap_angle(math.atan2(ty - y, tx - x) - heading))
            expected[f"{name}.visible"] = 1.0
            if their_heading is not None:
                expected[f"{name}.heading"] = float(wrap_angle(their_heading - heading))
        expected |= {"odometry.vx": 0.0, "odometry.vy": 0.0, "odometry.turn_rate": 0.0}
        expected["kicker.ready"] = 1.0
        got = _view(env, agent, observations)
        assert set(got) == set(expected)
        for name, value in expected.items():
            assert got[name] == pytest.approx(value, abs=2e-6), (agent, name)


def test_noise_follows_the_documented_model(make_env, still):
    """2,000 noisy readings of still objects at centre ranges 1, 4, 8 and 9 m: the distance
    error's std is 0.005 + 0.005 x range (0.010, 0.025, 0.045, 0.050 m) within 15 % (the
    sampling error of a std from 2,000 samples is 1.6 %) and its mean is within 4 standard
    errors of 0; bearing std 0.005 rad and relative heading std 0.015 rad likewise."""
    poses = {"passer": (0.0, 0.0, 0.0), "receiver": (0.0, 4.0, 0.0), "observer": (-8.0, 0.0, 0.0)}
    env = make_env(noise=True)
    observations, _ = env.reset(seed=3, options={"poses": poses, "ball": (1.0, 0.0)})
    ranges = {"ball": 1.0, "receiver": 4.0, "observer": 8.0, "opponent_goal": 9.0}
    offsets = {"ball": ROBOT_R + BALL_R, "receiver": 2 * ROBOT_R, "observer": 2 * ROBOT_R}
    bearings = {"ball": 0.0, "receiver": math.pi / 2, "observer": math.pi, "opponent_goal": 0.0}
    samples = []
    for _ in range(2000):
        observations, *_ = env.step(still(env))
        samples.append(observations["passer"])
    view = observation_layout("passer").decode(np.array(samples, dtype=float))
    n = len(samples)
    for name, r in ranges.items():
        error = view[f"{name}.distance"] - (r - offsets.get(name, ROBOT_R))
        model = 0.005 + 0.005 * r
        assert error.std() == pytest.approx(model, rel=0.15), name
        assert abs(error.mean()) < 4 * model / math.sqrt(n), name
        bearing_error = wrap_angle(view[f"{name}.bearing"] - bearings[name])
        assert bearing_error.std() == pytest.approx(0.005, rel=0.15), name
        assert np.all(view[f"{name}.visible"] == 1.0)
    for name in ("receiver", "observer"):
        assert view[f"{name}.heading"].std() == pytest.approx(0.015, rel=0.15)
    assert view["odometry.vx"].std() == pytest.approx(0.02, rel=0.15)


def _unseen(view, name, robot=False):
    fields = {"distance": FILL_DISTANCE, "bearing": FILL_ANGLE, "visible": 0.0}
    if robot:
        fields["heading"] = FILL_ANGLE
    return all(view[f"{name}.{k}"] == v for k, v in fields.items())


@pytest.mark.parametrize(
    ("ball", "hidden"),
    [
        ((4.0, 0.0), True),  # straight behind the receiver standing 2 m ahead
        ((4 * math.cos(0.10), 4 * math.sin(0.10)), True),  # 5.7 deg: inside its 7.2 deg half-width
        ((4 * math.cos(0.15), 4 * math.sin(0.15)), False),  # 8.6 deg: just outside it
        ((4.0, 1.0), False),  # moved 1 m aside
        ((1.0, 0.0), False),  # in front of the receiver
    ],
)
def test_a_robot_hides_what_is_behind_it(make_env, ball, hidden):
    """The receiver 2 m in front of the passer subtends asin(0.25 / 2) = 7.2 degrees either
    side; the ball is hidden exactly when its centre direction falls inside, and then reports
    the fill values of `msl_env.layout`. The observer sees the ball from the side throughout."""
    poses = {"passer": (0.0, 0.0, 0.0), "receiver": (2.0, 0.0, 0.0), "observer": (3.0, -4.0, 1.6)}
    env = make_env()
    observations, _ = env.reset(seed=0, options={"poses": poses, "ball": ball})
    passer = _view(env, "passer", observations)
    assert _unseen(passer, "ball") == hidden
    if not hidden:
        assert passer["ball.distance"] == pytest.approx(math.hypot(*ball) - ROBOT_R - BALL_R)
    assert _view(env, "observer", observations)["ball.visible"] == 1.0


def test_a_robot_hides_a_robot_and_the_ball_hides_nothing(make_env):
    """The observer straight behind the receiver is hidden from the passer (fill values); the
    receiver behind the ball is not (only robots occlude); goals are never hidden."""
    poses = {"passer": (0.0, 0.0, 0.0), "receiver": (2.0, 0.0, 0.0), "observer": (5.0, 0.1, 0.0)}
    env = make_env()
    observations, _ = env.reset(seed=0, options={"poses": poses, "ball": (1.0, 0.0)})
    passer = _view(env, "passer", observations)
    assert _unseen(passer, "observer", robot=True)
    assert passer["receiver.visible"] == 1.0 and passer["opponent_goal.visible"] == 1.0
    observer = _view(env, "observer", observations)
    assert _unseen(observer, "passer", robot=True)  # the receiver is between them too
    assert observer["receiver.visible"] == 1.0


@pytest.mark.parametrize(
    ("distance", "seen"), [(11.5, True), (11.99, True), (12.01, False), (13.0, False)]
)
def test_the_ball_is_seen_up_to_12_m(make_env, distance, seen):
    env = make_env()
    poses = {"passer": (-8.0, 0.0, 0.0), **ASIDE}
    observations, _ = env.reset(seed=0, options={"poses": poses, "ball": (-8.0 + distance, 0.0)})
    passer = _view(env, "passer", observations)
    assert (passer["ball.visible"] == 1.0) == seen
    assert _unseen(passer, "ball") == (not seen)


def test_robots_are_seen_up_to_15_m(make_env):
    """Passer and receiver 14.9 m apart see each other; 15.1 m apart they do not."""
    env = make_env()
    for gap, seen in ((14.9, True), (15.1, False)):
        poses = {"passer": (-7.5, -3.0, 0.0), "receiver": (-7.5 + gap, -3.0, 0.0)}
        poses["observer"] = (0.0, 5.0, 0.0)
        observations, _ = env.reset(seed=0, options={"poses": poses, "ball": (0.0, 3.0)})
        assert (_view(env, "passer", observations)["receiver.visible"] == 1.0) == seen
        assert (_view(env, "receiver", observations)["passer.visible"] == 1.0) == seen


def test_an_absent_robot_is_never_seen_and_not_in_the_physics(make_env, still):
    """With the receiver absent, 200 steps of random play never show it to anyone; a ball
    rolled at 3 m/s through the spot where it would stand passes straight through."""
    env = make_env(noise=True)
    poses = {"passer": (-4.0, 2.0, 0.0), "receiver": (0.0, 0.0, 0.0), "observer": (-4.0, -2.0, 0.0)}
    observations, _ = env.reset(
        seed=0, options={"poses": poses, "ball": (-2.0, 0.0, 3.0, 0.0), "absent": ["receiver"]}
    )
    assert set(observations) == {"passer", "observer"}
    assert env.state()[state_layout().index("receiver.present")] == 0.0
    for _ in range(20):  # 1 s: the ball passes x = 0 after about 0.7 s
        observations, *_ = env.step(still(env))
    ball = env.state()[state_layout().index("ball.x") :]
    assert ball[0] > 0.5 and ball[1] == 0.0 and ball[2] > 2.0  # undeflected, barely slowed
    rng = np.random.default_rng(0)
    for _ in range(200):
        for agent, obs in observations.items():
            assert _unseen(observation_layout(agent).decode(obs), "receiver", robot=True)
        observations, *_ = env.step({a: rng.uniform(-1, 1, 4) for a in env.agents})


@pytest.mark.parametrize("agent", AGENTS)
def test_layout_decode_round_trips(make_env, agent):
    """`decode` names every entry once, in order, for one vector and for a batch, and the
    names say who is who: an agent's layout lists the two others, never itself."""
    env = make_env(noise=True)
    observations, _ = env.reset(seed=9)
    layout = observation_layout(agent)
    obs = observations[agent]
    decoded = layout.decode(obs)
    assert tuple(decoded) == layout.names and len(layout.names) == obs.shape[0] == 21
    assert np.array_equal(np.array([decoded[name] for name in layout.names]), obs)
    assert all(layout.get(obs, name) == obs[layout.index(name)] for name in layout.names)
    batch = np.stack([obs, obs * 0.5, obs - 1.0])
    decoded_batch = layout.decode(batch)
    assert all(np.array_equal(decoded_batch[n], batch[:, i]) for i, n in enumerate(layout.names))
    assert {name.split(".")[0] for name in layout.names} >= set(other_agents(agent))
    assert not any(name.startswith(f"{agent}.") for name in layout.names)
    with pytest.raises(ValueError, match="length 21"):
        layout.decode(obs[:-1])


def test_rgb_frame_shows_the_field_and_the_ball(make_env):
    """The frame is the field plus margins at 40 px/m: (14 m x 40, 20 m x 40, 3) = (560, 800, 3)
    uint8. The ball's orange (255, 140, 0) covers a disc of radius 4 px (0.11 m x 40, rounded
    down) around its position and appears nowhere else; each robot's colour fills its body (seen
    6 px behind its centre, clear of the heading line). Moving the ball 2 m moves it 80 px."""
    env = make_env(render_mode="rgb_array")
    poses = {"passer": (-3.0, 2.0, 0.0), "receiver": (2.0, -3.0, 1.0), "observer": (5.0, 4.0, 2.0)}
    centres = []
    for ball in ((1.0, 1.0), (3.0, 1.0)):
        env.reset(seed=0, options={"poses": poses, "ball": ball})
        frame = env.render()
        assert frame.shape == (560, 800, 3) and frame.dtype == np.uint8
        assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 5  # not blank
        rows, cols = np.nonzero(np.all(frame == (255, 140, 0), axis=2))
        col, row = (ball[0] + 10.0) * PIXELS_PER_METRE, (7.0 - ball[1]) * PIXELS_PER_METRE
        assert 30 <= len(rows) <= 81  # about pi x 4^2 = 50 px
        assert np.all(np.hypot(rows - row, cols - col) <= 5.0)
        centres.append(cols.mean())
        for agent, (x, y, heading) in poses.items():
            bx, by = x - 0.15 * math.cos(heading), y - 0.15 * math.sin(heading)
            pixel = frame[
                round((7.0 - by) * PIXELS_PER_METRE), round((bx + 10.0) * PIXELS_PER_METRE)
            ]
            assert tuple(pixel) == AGENT_COLOURS[agent], agent
    assert centres[1] - centres[0] == pytest.approx(2.0 * PIXELS_PER_METRE, abs=1.0)


def test_scalar_wrap_equals_the_array_wrap_to_the_bit():
    """The camera and the world wrap single angles with `wrap_float`; it must give exactly
    what `wrap_angle` gives, at the edges (+-pi, multiples of 2 pi) and far from them."""
    angles = [math.pi, -math.pi, 0.0, -0.0, 2 * math.pi, 3 * math.pi, -7.5, 1e5, -1e5]
    angles += np.random.default_rng(0).uniform(-50, 50, 10_000).tolist()
    wrapped = [wrap_float(a) for a in angles]
    assert np.array_equal(np.array(wrapped), wrap_angle(np.array(angles)))
    assert wrap_float(-math.pi) == math.pi and wrap_float(3 * math.pi) == math.pi


def test_the_fast_wrap_of_large_arrays_equals_the_modulo_to_the_bit():
    """`wrap_angle` wraps a large array within +-2 pi (differences of bearings) without the
    modulo: it must give what `wrap_float` gives at every element, at the edges too (+-pi,
    +-2 pi, -0.0, the neighbours of pi), and keep NaN (an unobserved value)."""
    edges = [math.pi, -math.pi, 2 * math.pi, -2 * math.pi, 0.0, -0.0, math.nan]
    edges += [math.nextafter(math.pi, 0.0), math.nextafter(-math.pi, 0.0), 1e-300, -1e-300]
    angles = edges + np.random.default_rng(1).uniform(-2 * math.pi, 2 * math.pi, 20_000).tolist()
    wrapped = wrap_angle(np.array(angles))
    expected = np.array([math.nan if math.isnan(a) else wrap_float(a) for a in angles])
    assert np.array_equal(wrapped, expected, equal_nan=True)
    assert np.array_equal(np.signbit(wrapped), np.signbit(expected))
