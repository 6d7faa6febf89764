"""Physical facts of the pymunk world, each with the number it comes from.

Defaults (`msl_env.config`): kick 8 m/s, ball rolling deceleration 0.8 m/s^2, robot top speed
2.5 m/s reached at 3 m/s^2, turn rate 6 rad/s reached at 20 rad/s^2, physics sub-step 5 ms.
"""

import math

import numpy as np
import pytest

from msl_env import SoccerConfig, state_layout

CONFIG = SoccerConfig()
LAYOUT = state_layout()
BALL_R, ROBOT_R = CONFIG.ball.radius, CONFIG.robot.radius  # 0.11 m, 0.25 m
SUBSTEP = CONFIG.dt / CONFIG.substeps  # 5 ms
FIELD = CONFIG.field
WALL_X, WALL_Y = FIELD.half_length + FIELD.margin, FIELD.half_width + FIELD.margin  # 10 m, 7 m
KICK_GAP = ROBOT_R + BALL_R + 0.02  # ball centre 2 cm in front of the bumper: in the kick zone
OUT_OF_THE_WAY = {"receiver": (0.0, 5.0, 0.0), "observer": (0.0, -5.0, 0.0)}


def _column(name):
    return LAYOUT.index(name)


def _ball(state):
    return state[_column("ball.x") : _column("ball.vy") + 1].astype(float)


def _robot(state, agent="passer"):
    start = _column(f"{agent}.x")
    return state[start : start + 6].astype(float)


# ------------------------------------------------------------------------------ kick and roll
@pytest.mark.parametrize(("power", "heading"), [(1.0, 0.0), (0.5, 0.3), (0.25, -1.0)])
def test_kick_launch_speed(make_env, still, power, heading):
    """A kick at power p from a robot at rest launches the ball at 8p m/s along the heading;
    after the kick's 50 ms control step rolling resistance has taken 0.8 x 0.05 = 0.04 m/s.
    The resistance is a capped impulse, exact per sub-step, so the tolerance (0.5 mm/s) only
    covers float32 rounding of the state."""
    env = make_env()
    x, y = -8.0, 0.0
    ball = (x + KICK_GAP * math.cos(heading), y + KICK_GAP * math.sin(heading))
    env.reset(
        seed=0, options={"poses": {"passer": (x, y, heading), **OUT_OF_THE_WAY}, "ball": ball}
    )
    _, _, _, _, infos = env.step(still(env, passer=[0, 0, 0, power]))
    assert infos["passer"]["kicked"] and infos["observer"]["ball_kicked"]
    _, _, vx, vy = _ball(env.state())
    assert math.hypot(vx, vy) == pytest.approx(8.0 * power - 0.04, abs=5e-4)
    assert math.atan2(vy, vx) == pytest.approx(heading, abs=1e-6)


@pytest.mark.parametrize(("power", "heading"), [(0.5, 0.0), (0.6, 0.15)])
def test_rolling_distance_on_an_open_field(make_env, still, power, heading):
    """A ball kicked at 8p m/s rolls (8p)^2 / (2 x 0.8) m before it stops: 10 m for p = 0.5,
    14.4 m for p = 0.6 (kicked from x = -8.5 it stays on the field), after 8p / 0.8 s = 5 or 6
    s. The semi-implicit Euler integration of 5 ms sub-steps adds v0 x 5 ms / 2 (1.0 and 1.2 cm,
    measured 1.0 and 1.2 cm); the tolerance of 2.5 cm is twice that."""
    env = make_env()
    x, y = -8.5, -1.0
    ball = (x + KICK_GAP * math.cos(heading), y + KICK_GAP * math.sin(heading))
    env.reset(
        seed=0, options={"poses": {"passer": (x, y, heading), **OUT_OF_THE_WAY}, "ball": ball}
    )
    speed = 8.0 * power
    stop = round(speed / 0.8 / CONFIG.dt)  # control steps until the ball stops: 100 or 120
    speeds = []
    for k in range(stop + 2):
        env.step(still(env, passer=[0, 0, 0, power if k == 0 else 0]))
        speeds.append(np.hypot(*_ball(env.state())[2:]))
    assert speeds[stop - 2] == pytest.approx(0.8 * CONFIG.dt, abs=1e-3)  # 50 ms before the end
    assert speeds[-1] < 1e-9  # stopped (but for float residue of the last impulse)
    bx, by, _, _ = _ball(env.state())
    rolled = math.hypot(bx - ball[0], by - ball[1])
    assert rolled == pytest.approx(speed**2 / (2 * 0.8), abs=0.025)
    assert abs(bx) < FIELD.half_length  # it stayed on the field, away from every wall


# ---------------------------------------------------------------------------------- the drive
def _spin_up(make_env, still, command, steps=24):
    env = make_env()
    poses = {"passer": (-3.0, 0.0, 0.4), "receiver": (3.0, 3.0, 0.0), "observer": (3.0, -3.0, 0.0)}
    env.reset(seed=0, options={"poses": poses, "ball": (6.0, 0.0)})
    history = []
    for _ in range(steps):
        env.step(still(env, passer=command))
        history.append(_robot(env.state()))
    return np.array(history)  # (steps, 6): x, y, heading, vx, vy, turn rate


@pytest.mark.parametrize("command", [[1, 0, 0, 0], [0, -1, 0, 0], [0.8, 0.6, 0, 0]])
def test_drive_reaches_top_speed_at_the_acceleration_limit(make_env, still, command):
    """Full command from rest: 3 m/s^2 gives 0.15 m/s after the first 50 ms step, 95 % of the
    2.5 m/s top speed (2.375 m/s) after 0.79 s, first seen at the 0.80 s step (not at 0.75 s,
    where it is 2.25 m/s), and 2.5 m/s from 0.85 s on, in the commanded body direction."""
    history = _spin_up(make_env, still, command)
    speed = np.hypot(history[:, 3], history[:, 4])
    t = CONFIG.dt * np.arange(1, len(history) + 1)
    assert speed[0] == pytest.approx(3.0 * CONFIG.dt, abs=1e-4)
    reached = t[np.argmax(speed >= 0.95 * 2.5)]
    assert 0.75 < reached <= 2.5 / 3.0 + CONFIG.dt  # 0.83 s + one control step
    assert speed[-1] == pytest.approx(2.5, abs=1e-4)
    direction = math.atan2(command[1], command[0]) + 0.4  # body frame -> world (heading 0.4)
    assert math.atan2(history[-1, 4], history[-1, 3]) == pytest.approx(direction, abs=1e-4)


def test_turn_rate_reaches_top_at_the_angular_limit(make_env, still):
    """Full turn command from rest: 20 rad/s^2 gives 1 rad/s after 50 ms, 95 % of 6 rad/s
    (5.7 rad/s) after 0.285 s, first seen at the 0.30 s step (5 rad/s at 0.25 s)."""
    history = _spin_up(make_env, still, [0, 0, 1, 0], steps=10)
    rate = history[:, 5]
    t = CONFIG.dt * np.arange(1, len(history) + 1)
    assert rate[0] == pytest.approx(20.0 * CONFIG.dt, abs=1e-4)
    reached = t[np.argmax(rate >= 0.95 * 6.0)]
    assert 0.25 < reached <= 6.0 / 20.0 + CONFIG.dt
    assert rate[-1] == pytest.approx(6.0, abs=1e-4)
    assert np.hypot(history[:, 3], history[:, 4]).max() < 1e-6  # turning in place


# ---------------------------------------------------------------------------------- tunnelling
FINE = SoccerConfig(control_hz=200.0, substeps=1)
"""One env step = one physics sub-step of the default world (same 5 ms step, same solver), so
every sub-step of a shot is seen."""
LAUNCH = CONFIG.robot.max_kick_speed + CONFIG.robot.max_speed  # 10.5 m/s
SLACK = LAUNCH * SUBSTEP
"""5.25 cm: contacts are found after the overlap, so a body overlaps what it hits by up to
one sub-step of travel before the solver separates them (measured worst over these shots: 5.1
cm into a post, 3.8 cm into a wall, a net or a robot). Passing through a post (0.34 m of overlap
to cross), a net (0.30 m), a robot (0.72 m) or a 0.5 m wall would exceed it for several
sub-steps in a row; with 25 ms sub-steps (26 cm of travel) every shot test below fails."""
POSTS = np.array(
    [(s * FIELD.half_length, t * FIELD.goal_width / 2) for s in (1, -1) for t in (1, -1)]
)
POST_CLEAR = BALL_R + FIELD.post_radius  # 0.17 m


def _nets():
    gy = FIELD.goal_width / 2
    segments = []
    for side in (1.0, -1.0):
        gx, back = side * FIELD.half_length, side * (FIELD.half_length + FIELD.goal_depth)
        segments += [((gx, gy), (back, gy)), ((back, gy), (back, -gy)), ((back, -gy), (gx, -gy))]
    return np.array(segments)  # (6, 2 ends, 2)


NETS = _nets()
NET_CLEAR = BALL_R + FIELD.net_thickness  # 0.15 m


def _segment_distance(points, segment):
    """Distances (T,) from points (T, 2) to one segment ((2,), (2,))."""
    a, b = segment
    ab = b - a
    u = np.clip(((points - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(points - (a + u[:, None] * ab), axis=1)


def _fire(env, aim, angle, lead=0.8, target=None):
    """The passer starts from rest 1.6 m behind a ball lying `lead` m before `aim`, drives at it
    at full speed (2.5 m/s after 1.04 m), kicks at full power the moment the ball is in its kick
    zone (seen in its own observation) and brakes. Returns the states of every 5 ms sub-step
    and the index of the kick. `target`: a pose for a standing receiver."""
    d = np.array([math.cos(angle), math.sin(angle)])
    ball = np.asarray(aim, dtype=float) - lead * d
    shooter = ball - 1.6 * d
    poses = {"passer": (*shooter, angle)}
    absent = ["observer"]
    if target is None:
        absent.append("receiver")
    else:
        poses["receiver"] = target
    observations, _ = env.reset(
        seed=0, options={"poses": poses, "ball": tuple(ball), "absent": absent}
    )
    states, kicked = [], None
    for t in range(320):
        action = np.zeros(4)
        if kicked is None:
            distance, bearing, visible = observations["passer"][:3]
            in_zone = visible > 0.5 and distance <= 0.12 and abs(bearing) <= 0.35
            action = np.array([1.0, 0.0, 0.0, 1.0 if in_zone else 0.0])
        actions = {a: np.zeros(4) for a in env.agents}
        actions["passer"] = action
        observations, _, _, _, infos = env.step(actions)
        states.append(env.state().astype(float))
        if kicked is None and infos["passer"]["kicked"]:
            kicked = t
        if kicked is not None and t - kicked >= 60:  # 0.3 s of flight and rebound
            break
    assert kicked is not None, (aim, angle)
    states = np.array(states)
    launch = np.hypot(*_ball(states[kicked])[2:])
    # a full-power kick from a robot at full speed, less one sub-step of rolling resistance
    assert launch == pytest.approx(LAUNCH - 0.8 * SUBSTEP, abs=1e-3)
    return states, kicked


def _assert_clear_of_everything(states):
    """At every sub-step the ball is inside the walls, outside every post, net and robot, and
    every robot is inside the walls, all up to SLACK."""
    ball = states[:, _column("ball.x") : _column("ball.y") + 1]
    assert np.all(np.abs(ball[:, 0]) <= WALL_X - BALL_R + SLACK)
    assert np.all(np.abs(ball[:, 1]) <= WALL_Y - BALL_R + SLACK)
    assert np.linalg.norm(ball[:, None] - POSTS[None], axis=2).min() >= POST_CLEAR - SLACK
    assert min(_segment_distance(ball, s).min() for s in NETS) >= NET_CLEAR - SLACK
    for agent in ("passer", "receiver"):
        if states[0, _column(f"{agent}.present")] > 0.5:
            robot = states[:, _column(f"{agent}.x") : _column(f"{agent}.y") + 1]
            assert np.linalg.norm(ball - robot, axis=1).min() >= BALL_R + ROBOT_R - SLACK
            assert np.all(np.abs(robot[:, 0]) <= WALL_X - ROBOT_R + SLACK)
            assert np.all(np.abs(robot[:, 1]) <= WALL_Y - ROBOT_R + SLACK)


def _assert_bounced(states, kicked, distance_to, normal_at):
    """The ball came within 1 cm of contact with the target and then moved away from it: its
    velocity along the contact normal is negative before the closest approach and positive
    after it."""
    ball = states[:, _column("ball.x") : _column("ball.vy") + 1]
    flight = slice(kicked + 1, None)
    gaps = distance_to(ball[flight, :2], states[flight])
    closest = int(np.argmin(gaps)) + kicked + 1
    assert gaps.min() <= 0.01
    normal = normal_at(ball[closest, :2], states[closest])
    assert ball[closest - 2, 2:] @ normal < 0.0 < ball[min(closest + 2, len(ball) - 1), 2:] @ normal


@pytest.fixture
def fine_env(make_env):
    return make_env(config=FINE)


@pytest.mark.parametrize("wall", ["+x", "-x", "+y", "-y"])
def test_fast_shots_bounce_off_the_boundary_walls(fine_env, wall):
    """9 shots per wall at 10.5 m/s, from -60 to +60 degrees off the normal, away from the
    goals; none leaves the walls and every one comes back."""
    inward = {"+x": (-1, 0), "-x": (1, 0), "+y": (0, -1), "-y": (0, 1)}[wall]
    aim = {"+x": (9.89, 4.0), "-x": (-9.89, -4.0), "+y": (3.0, 6.89), "-y": (-3.0, -6.89)}[wall]
    normal = np.array(inward, dtype=float)
    line = {"+x": WALL_X, "-x": WALL_X, "+y": WALL_Y, "-y": WALL_Y}[wall] - BALL_R
    for offset in np.radians(np.arange(-60, 61, 15)):
        angle = math.atan2(-normal[1], -normal[0]) + offset
        states, kicked = _fire(fine_env, aim, angle)
        _assert_clear_of_everything(states)
        _assert_bounced(
            states,
            kicked,
            lambda ball, _: line - np.abs(ball @ normal),
            lambda ball, _: normal,
        )


@pytest.mark.parametrize("post", range(4))
def test_fast_shots_bounce_off_the_goal_posts(fine_env, post):
    """15 shots per post at 10.5 m/s: 5 directions (-60 to +60 degrees around the line from
    the field to the post) x 3 aims (head-on, 6 cm either side; the ball and post radii sum to
    17 cm); none passes through and every one rebounds."""
    centre = POSTS[post]
    towards = math.atan2(0.0, centre[0])  # +x posts are shot at from -x and vice versa
    for offset in np.radians(np.arange(-60, 61, 30)):
        angle = towards + offset
        side = np.array([-math.sin(angle), math.cos(angle)])
        for miss in (-0.06, 0.0, 0.06):
            states, kicked = _fire(fine_env, centre + miss * side, angle, lead=0.8)
            _assert_clear_of_everything(states)
            _assert_bounced(
                states,
                kicked,
                lambda ball, _, c=centre: np.linalg.norm(ball - c, axis=1) - POST_CLEAR,
                lambda ball, _, c=centre: (ball - c) / np.linalg.norm(ball - c),
            )


@pytest.mark.parametrize("goal", [1.0, -1.0])
def test_fast_shots_stay_out_of_and_inside_the_net_box(fine_env, goal):
    """Per goal: 9 shots through the mouth at the back net (3 aims x -30/0/+30 degrees) stay in
    front of it, and 6 shots at the side nets from outside the box (2 sides x 0/20/40 degrees,
    tilted so the shooter comes from the field) stay outside; every one rebounds off the net."""
    back_line = goal * (FIELD.half_length + FIELD.goal_depth - FIELD.net_thickness - BALL_R)
    back = NETS[1] if goal > 0 else NETS[4]
    for y in (-0.5, 0.0, 0.5):
        for offset in np.radians([-30, 0, 30]):
            angle = (0.0 if goal > 0 else math.pi) + offset
            states, kicked = _fire(fine_env, (back_line, y), angle, lead=1.2)
            _assert_clear_of_everything(states)
            ball_x = states[:, _column("ball.x")]
            assert np.all(goal * ball_x <= goal * back_line + SLACK)
            _assert_bounced(
                states,
                kicked,
                lambda ball, _, s=back: _segment_distance(ball, s) - NET_CLEAR,
                lambda ball, _: np.array([-goal, 0.0]),
            )
    for side in (1.0, -1.0):
        net = NETS[0 if side > 0 else 2] if goal > 0 else NETS[3 if side > 0 else 5]
        x = goal * (FIELD.half_length + FIELD.goal_depth / 2)
        for tilt in np.radians([0, 20, 40]):
            angle = -side * math.pi / 2 + goal * side * tilt
            states, kicked = _fire(fine_env, (x, side * (1.0 + NET_CLEAR)), angle, lead=0.8)
            _assert_clear_of_everything(states)
            ball_y = states[:, _column("ball.y")]
            assert np.all(side * ball_y >= 1.0 + NET_CLEAR - SLACK)  # never inside the box
            _assert_bounced(
                states,
                kicked,
                lambda ball, _, s=net: _segment_distance(ball, s) - NET_CLEAR,
                lambda ball, _, n=(0.0, side): np.array(n),
            )


def test_fast_shots_bounce_off_a_standing_robot(fine_env):
    """24 shots at 10.5 m/s at a standing robot: 8 directions x 3 aims (head-on and 15 cm
    either side; the radii sum to 36 cm). The ball never gets inside it and always rebounds."""
    target = np.array([0.0, 0.0])

    def gap(ball, states):
        robot = states[:, _column("receiver.x") : _column("receiver.y") + 1]
        return np.linalg.norm(ball - robot, axis=1) - BALL_R - ROBOT_R

    def normal(ball, state):
        robot = state[_column("receiver.x") : _column("receiver.y") + 1]
        return (ball - robot) / np.linalg.norm(ball - robot)

    for k in range(8):
        angle = k * math.pi / 4
        side = np.array([-math.sin(angle), math.cos(angle)])
        for miss in (-0.15, 0.0, 0.15):
            aim = target - (BALL_R + ROBOT_R) * np.array([math.cos(angle), math.sin(angle)])
            states, kicked = _fire(fine_env, aim + miss * side, angle, target=(0.0, 0.0, 0.0))
            _assert_clear_of_everything(states)
            _assert_bounced(states, kicked, gap, normal)
