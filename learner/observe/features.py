"""Demonstrator-centric state variables, computed from what the observer's camera saw.

The learner never reads the true state. From the observer's egocentric observation it places
the ball, the demonstrator, the receiver and the opponent goal in its own frame, then expresses
the scene as the demonstrator would sense it (the paper's "state variables"): distances between
surfaces in m, angles in rad wrapped to (-pi, pi], 0 = straight ahead of the demonstrator.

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
``ball_speed``              ground speed of the ball, m/s (ego-motion compensated tracking)
==========================  ===================================================================

`demonstrator_features(obs, "passer")` computes them for another robot seen by the observer;
`own_features(obs)` computes the same variables for the observer itself from its own view, which
is how a learned module later acts on what it learned by watching. A variable is NaN when an
object it needs was not seen. Nothing here imports pymunk.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from msl_env import SoccerConfig, observation_layout, wrap_angle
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
    "ball_speed",
)
"""The contract: every feature matrix has these columns in this order."""
ANGULAR: frozenset[str] = frozenset(
    {"ball_angle", "receiver_angle", "ball_receiver_angle", "goal_angle", "ball_goal_angle"}
)
"""Features that are angles (wrapped; unwrap them before fitting a trajectory)."""
KIND: dict[str, str] = {name: "angle" if name in ANGULAR else "distance" for name in FEATURES}
KIND["ball_speed"] = "speed"
"""Physical kind of each feature (angle in rad, distance in m, speed in m/s)."""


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
        layout = observation_layout(agent)
        get = layout.decode(np.asarray(obs, dtype=float))
        r, rb = geometry.robot_radius, geometry.ball_radius
        self.names = set(layout.names)

        def centre(name: str, offset: float) -> np.ndarray:
            z = (get[f"{name}.distance"] + offset) * np.exp(1j * get[f"{name}.bearing"])
            return np.where(get[f"{name}.visible"] > 0.5, z, np.nan + 0j)

        self.get = get
        self.ball = centre("ball", r + rb)
        self.goal = centre("opponent_goal", r)
        self.robot = {}
        self.heading = {}
        for name in ("passer", "receiver", "observer"):
            if f"{name}.distance" in self.names:
                self.robot[name] = centre(name, 2 * r)
                self.heading[name] = np.where(
                    get[f"{name}.visible"] > 0.5, get[f"{name}.heading"], np.nan
                )
        self.odometry = np.stack(
            [get["odometry.vx"], get["odometry.vy"], get["odometry.turn_rate"]], -1
        )


def _relational(
    scene: _Scene, origin: np.ndarray, heading: np.ndarray, receiver: np.ndarray, geometry: Geometry
) -> np.ndarray:
    """The first ten features for a subject at `origin` facing `heading` (observer frame)."""
    r, rb = geometry.robot_radius, geometry.ball_radius
    to_subject = np.exp(-1j * heading)
    ball = (scene.ball - origin) * to_subject
    recv = (receiver - origin) * to_subject
    goal = (scene.goal - origin) * to_subject
    ball_angle, receiver_angle, goal_angle = np.angle(ball), np.angle(recv), np.angle(goal)
    with np.errstate(invalid="ignore"):
        columns = [
            np.abs(ball) - r - rb,
            ball_angle,
            np.abs(recv) - 2 * r,
            receiver_angle,
            wrap_angle(receiver_angle - ball_angle),
            np.abs(receiver - scene.ball) - r - rb,
            np.abs(goal) - r,
            goal_angle,
            wrap_angle(goal_angle - ball_angle),
            np.abs(scene.goal - scene.ball) - rb,
        ]
    out = np.stack(columns, axis=-1)
    # np.angle(nan) is nan but keep the mask explicit for the angle differences
    return np.where(np.isnan(out), np.nan, out)


def relational_features(
    observations: np.ndarray,
    subject: str | None = "passer",
    receiver: str = "receiver",
    geometry: Geometry | None = None,
    agent: str = "observer",
) -> np.ndarray:
    """(T, 10) the features that need only the current sample (all but ``ball_speed``) of
    `subject` (None: `agent` itself) from `agent`'s observations; rows need not be a time series."""
    geometry = geometry or Geometry()
    scene = _Scene(_as_batch(observations), geometry, agent)
    _check_robot(scene, receiver)
    if subject is None:
        zeros = np.zeros(len(scene.ball))
        origin, heading = zeros + 0j, zeros
    else:
        _check_robot(scene, subject)
        origin, heading = scene.robot[subject], scene.heading[subject]
    return _relational(scene, origin, heading, scene.robot[receiver], geometry)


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
        relational = _relational(scene, origin, heading, scene.robot[self.receiver], self.geometry)[
            0
        ]
        ball = scene.ball[0]
        v = self.tracker.update(
            None if np.isnan(ball) else np.array([ball.real, ball.imag]), scene.odometry[0]
        )
        speed = np.nan if v is None else float(np.hypot(v[0], v[1]))
        return np.append(relational, speed)
