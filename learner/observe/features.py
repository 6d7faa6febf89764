"""Demonstrator-centric state variables, computed from what the observer's camera saw.

The learner never reads the true state. From the observer's egocentric observation it places
the ball, the demonstrator, the other robot (the receiver) and both goals in its own frame, then
expresses the scene as the demonstrator would sense it (the paper's "state variables"): distances
between surfaces in m, angles in rad wrapped to (-pi, pi], 0 = straight ahead of the
demonstrator. Every object X the demonstrator relates to gives the same four variables: its
distance and direction, the angle between it and the ball (0: ball and X line up) and the ball's
distance to it.

==========================  ===================================================================
``ball_distance``           ball surface to demonstrator surface
``ball_angle``              direction of the ball from the demonstrator
``receiver_distance``       receiver surface to demonstrator surface
``receiver_angle``          direction of the receiver
``ball_receiver_angle``     receiver direction minus ball direction (0: the two line up)
``ball_receiver_distance``  ball surface to receiver surface
``goal_distance``           demonstrator surface to the centre of the opponent goal mouth
``goal_angle``              direction of the goal
``ball_goal_angle``         goal direction minus ball direction (0: ball and goal line up)
``ball_goal_distance``      ball surface to the goal-mouth centre
``own_goal_distance``       demonstrator surface to the centre of its own goal mouth
``own_goal_angle``          direction of the own goal
``ball_own_goal_angle``     own-goal direction minus ball direction (pi: the demonstrator
                            stands between the ball and its goal, facing the ball)
``ball_own_goal_distance``  ball surface to the own goal-mouth centre
``ball_speed``              ground speed of the ball, m/s (ego-motion compensated tracking)
==========================  ===================================================================

`demonstrator_features(obs, "passer")` computes them for another robot seen by the observer;
`own_features(obs)` computes the same variables for the observer itself from its own view, which
is how a learned module later acts on what it learned by watching; `true_features(states)`
computes them from the true world state (ground truth for scoring, never for learning). A
variable is NaN when an object it needs was not seen. The third robot, the observer itself, is
no relation of the demonstrator's: in its own practice the observer takes the demonstrator's
place, so a relation to the observer could never be evaluated there. Nothing here imports
pymunk.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from msl_env import SoccerConfig, observation_layout, state_layout, wrap_angle
from msl_env.tracking import DEFAULT_SMOOTHING, BallTracker, ego_velocity

FEATURES: tuple[str, ...] = (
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
"""The contract: every feature matrix has these columns in this order."""
ANGULAR: frozenset[str] = frozenset(name for name in FEATURES if name.endswith("_angle"))
"""Features that are angles (wrapped; unwrap them before fitting a trajectory)."""
KIND: dict[str, str] = {name: "angle" if name in ANGULAR else "distance" for name in FEATURES}
KIND["ball_speed"] = "speed"
"""Physical kind of each feature (angle in rad, distance in m, speed in m/s)."""


RELATION = "ball_"
"""Prefix of a relation between the ball and another body (``ball_goal_angle``)."""


def _bodies() -> frozenset[str]:
    """What the features are about (``ball``, ``receiver``, ``goal``, ``own_goal``): every
    prefix with a bearing and a distance that is not a relation ``ball_<body>`` between two."""
    stems = {n[: -len("_angle")] for n in FEATURES if n.endswith("_angle")}
    stems = {s for s in stems if f"{s}_distance" in FEATURES}
    return frozenset(
        s for s in stems if not (s.startswith(RELATION) and s.removeprefix(RELATION) in stems)
    )


BODIES = _bodies()
"""The bodies the features are about."""
BALL_ONLY: frozenset[str] = frozenset(
    {f"{RELATION}{body}_distance" for body in BODIES - {"ball"}} | {"ball_speed"}
) & frozenset(FEATURES)
"""Features of the ball alone (its distance to another body, its speed), which the
demonstrator changes only by moving the ball: while the ball rolls from a teammate, they change
whatever the demonstrator does."""


def feature_index(name: str) -> int:
    try:
        return FEATURES.index(name)
    except ValueError:
        raise ValueError(f"unknown feature {name!r}; features are {FEATURES}") from None


def angular_mask(names: tuple[str, ...] = FEATURES) -> np.ndarray:
    return np.array([n in ANGULAR for n in names])


@dataclass(frozen=True)
class Geometry:
    """Radii needed to turn surface distances into centre positions and back."""

    robot_radius: float = 0.25
    ball_radius: float = 0.11
    dt: float = 0.05

    @classmethod
    def from_config(cls, config: SoccerConfig) -> Geometry:
        return cls(config.robot.radius, config.ball.radius, config.dt)


class _Scene:
    """Centres (complex, observer frame) and visibility of everything the observer saw."""

    def __init__(self, obs: np.ndarray, geometry: Geometry, agent: str = "observer"):
        plan = _scene_plan(agent)
        r, rb = geometry.robot_radius, geometry.ball_radius
        offset = np.array([{"ball": r + rb, "robot": 2 * r, "goal": r}[k] for k in plan.kinds])
        seen = obs[:, plan.visible] > 0.5
        z = (obs[:, plan.distance] + offset) * np.exp(1j * obs[:, plan.bearing])
        z = np.where(seen, z, np.nan + 0j)  # (T, objects), one column per object
        column = dict(zip(plan.objects, z.T, strict=True))
        self.ball = column["ball"]
        self.goals = {"goal": column["opponent_goal"], "own_goal": column["own_goal"]}
        self.robot = {name: column[name] for name in plan.robots}
        self.heading = {
            name: np.where(seen[:, k], obs[:, c], np.nan)
            for name, k, c in zip(plan.robots, plan.robot_objects, plan.heading, strict=True)
        }
        self.odometry = obs[:, plan.odometry]


@dataclass(frozen=True)
class _ScenePlan:
    """Where each object's distance, bearing and visibility lie in an agent's observation."""

    objects: tuple[str, ...]
    kinds: tuple[str, ...]
    distance: list[int]
    bearing: list[int]
    visible: list[int]
    robots: tuple[str, ...]
    robot_objects: tuple[int, ...]
    """Each robot's position among `objects`."""
    heading: tuple[int, ...]
    odometry: list[int]


@functools.cache
def _scene_plan(agent: str) -> _ScenePlan:
    """The columns `_Scene` reads, found once per agent (it runs at every decision)."""
    layout = observation_layout(agent)
    robots = tuple(n for n in ("passer", "receiver", "observer") if f"{n}.heading" in layout.names)
    objects = ("ball", *robots, "opponent_goal", "own_goal")
    kinds = ("ball", *["robot"] * len(robots), "goal", "goal")
    return _ScenePlan(
        objects=objects,
        kinds=kinds,
        distance=[layout.index(f"{o}.distance") for o in objects],
        bearing=[layout.index(f"{o}.bearing") for o in objects],
        visible=[layout.index(f"{o}.visible") for o in objects],
        robots=robots,
        robot_objects=tuple(objects.index(n) for n in robots),
        heading=tuple(layout.index(f"{n}.heading") for n in robots),
        odometry=[layout.index(f"odometry.{f}") for f in ("vx", "vy", "turn_rate")],
    )


def _relational(
    ball: np.ndarray,
    receiver: np.ndarray,
    goals: dict[str, np.ndarray],
    origin: np.ndarray,
    heading: np.ndarray,
    geometry: Geometry,
) -> np.ndarray:
    """(T, len(FEATURES) - 1) every feature but the ball speed for a subject at `origin` facing
    `heading`, from the centres (complex, any one frame) of the ball, the receiver and the goals;
    NaN wherever an object is unseen (NaN)."""
    r, rb = geometry.robot_radius, geometry.ball_radius
    to_subject = np.exp(-1j * heading)
    seen_ball = (ball - origin) * to_subject
    ball_angle = wrap_angle(np.angle(seen_ball))  # np.angle gives -pi for a -0.0 imaginary part
    # the receiver and the goals side by side, (T, 3): four variables each
    others = np.stack([receiver, goals["goal"], goals["own_goal"]], axis=-1)
    offset, ball_offset = np.array([2 * r, r, r]), np.array([r + rb, rb, rb])
    with np.errstate(invalid="ignore"):
        seen = (others - origin[:, None]) * to_subject[:, None]
        angle = wrap_angle(np.angle(seen))
        four = np.stack(
            [
                np.abs(seen) - offset,
                angle,
                wrap_angle(angle - ball_angle[:, None]),
                np.abs(others - ball[:, None]) - ball_offset,
            ],
            axis=-1,
        )
    out = np.concatenate(
        [(np.abs(seen_ball) - r - rb)[:, None], ball_angle[:, None], four.reshape(len(four), -1)],
        axis=1,
    )
    # np.angle(nan) is nan but keep the mask explicit for the angle differences
    return np.where(np.isnan(out), np.nan, out)


def relational_features(
    observations: np.ndarray,
    subject: str | None = "passer",
    receiver: str = "receiver",
    geometry: Geometry | None = None,
    agent: str = "observer",
) -> np.ndarray:
    """(T, len(FEATURES) - 1) the features that need only the current sample (all but
    ``ball_speed``) of `subject` (None: `agent` itself) from `agent`'s observations; rows need
    not be a time series."""
    geometry = geometry or Geometry()
    scene = _Scene(_as_batch(observations), geometry, agent)
    _check_robot(scene, receiver)
    if subject is None:
        zeros = np.zeros(len(scene.ball))
        origin, heading = zeros + 0j, zeros
    else:
        _check_robot(scene, subject)
        origin, heading = scene.robot[subject], scene.heading[subject]
    return _relational(scene.ball, scene.robot[receiver], scene.goals, origin, heading, geometry)


def true_features(
    states: np.ndarray,
    config: SoccerConfig,
    subject: str = "passer",
    receiver: str = "receiver",
) -> np.ndarray:
    """(T, len(FEATURES)) the variables of `subject` from true world states (`state_layout`):
    what the scripted demonstrators' declared sub-goals are scored against; never an input to
    the learner."""
    get = state_layout().decode(np.asarray(states, dtype=float))

    def centre(name: str) -> np.ndarray:
        return get[f"{name}.x"] + 1j * get[f"{name}.y"]

    half = config.field.half_length
    goals = {
        "goal": np.full(len(get["ball.x"]), half + 0j),
        "own_goal": np.full(len(get["ball.x"]), -half + 0j),
    }
    absent = get[f"{receiver}.present"] < 0.5
    relational = _relational(
        centre("ball"),
        np.where(absent, np.nan + 0j, centre(receiver)),
        goals,
        centre(subject),
        get[f"{subject}.heading"],
        Geometry.from_config(config),
    )
    speed = np.hypot(get["ball.vx"], get["ball.vy"])
    return np.concatenate([relational, speed[:, None]], axis=1)


def demonstrator_features(
    observations: np.ndarray,
    demonstrator: str = "passer",
    receiver: str = "receiver",
    geometry: Geometry | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
) -> np.ndarray:
    """(T, len(FEATURES)) variables of `demonstrator` from one episode of observer observations."""
    geometry = geometry or Geometry()
    relational = relational_features(observations, demonstrator, receiver, geometry)
    speed = _ball_speed(_Scene(_as_batch(observations), geometry), geometry, smoothing)
    return np.concatenate([relational, speed[:, None]], axis=1)


def own_features(
    observations: np.ndarray,
    agent: str = "observer",
    receiver: str = "receiver",
    geometry: Geometry | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
) -> np.ndarray:
    """(T, len(FEATURES)) variables of `agent` itself from its own observations."""
    geometry = geometry or Geometry()
    relational = relational_features(observations, None, receiver, geometry, agent)
    speed = _ball_speed(_Scene(_as_batch(observations), geometry, agent), geometry, smoothing)
    return np.concatenate([relational, speed[:, None]], axis=1)


def _as_batch(observations: np.ndarray) -> np.ndarray:
    obs = np.asarray(observations, dtype=float)
    if obs.ndim != 2:
        raise ValueError(f"observations must be a (T, D) episode, got shape {obs.shape}")
    return obs


def _check_robot(scene: _Scene, name: str) -> None:
    if name not in scene.robot:
        raise ValueError(
            f"{name!r} is not a robot in this observation; robots: {sorted(scene.robot)}"
        )


def _ball_speed(scene: _Scene, geometry: Geometry, smoothing: float) -> np.ndarray:
    points = np.stack([scene.ball.real, scene.ball.imag], axis=-1)
    visible = ~np.isnan(scene.ball)
    velocity = ego_velocity(np.nan_to_num(points), scene.odometry, visible, geometry.dt, smoothing)
    return np.hypot(velocity[:, 0], velocity[:, 1])


class OnlineFeatures:
    """Step-by-step form of `demonstrator_features` / `own_features` for the online loop: the
    relational features need only the current sample; the ball speed keeps its tracker state."""

    def __init__(
        self,
        subject: str | None = "passer",
        receiver: str = "receiver",
        geometry: Geometry | None = None,
        agent: str = "observer",
        smoothing: float = DEFAULT_SMOOTHING,
    ):
        self.subject = subject
        self.receiver = receiver
        self.agent = agent
        self.geometry = geometry or Geometry()
        self.tracker = BallTracker(self.geometry.dt, smoothing)

    def reset(self) -> None:
        self.tracker.reset()

    def update(self, observation: np.ndarray) -> np.ndarray:
        scene = _Scene(np.asarray(observation, dtype=float)[None, :], self.geometry, self.agent)
        if self.subject is None:
            origin, heading = np.zeros(1, complex), np.zeros(1)
        else:
            _check_robot(scene, self.subject)
            origin, heading = scene.robot[self.subject], scene.heading[self.subject]
        relational = _relational(
            scene.ball, scene.robot[self.receiver], scene.goals, origin, heading, self.geometry
        )[0]
        ball = scene.ball[0]
        v = self.tracker.update(
            None if np.isnan(ball) else np.array([ball.real, ball.imag]), scene.odometry[0]
        )
        speed = np.nan if v is None else float(np.hypot(v[0], v[1]))
        return np.append(relational, speed)
