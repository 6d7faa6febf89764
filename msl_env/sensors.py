"""The omni-directional camera and odometry of every robot, computed for all agents at once.

Each robot sees the ball, the two other robots and both goals as (distance, bearing[, heading]),
egocentric, with Gaussian noise whose standard deviation grows with range (`SensorConfig`). An
object is unseen (``visible = 0``, fill values, see `msl_env.layout`) when it is beyond its range,
absent from the episode, or occluded: its centre direction lies inside the silhouette of a nearer
robot. Partial occlusion still counts as seen, as a blob detector would report it. Occlusion and
range use the true geometry; only the reported values are noisy.

Everything is vectorised over (agent, object) pairs so one call costs a few dozen numpy ops.
"""

from __future__ import annotations

import numpy as np

from msl_env.config import SoccerConfig
from msl_env.geometry import wrap_angle
from msl_env.layout import (
    AGENTS,
    BALL_FIELDS,
    FILL_ANGLE,
    FILL_DISTANCE,
    GOAL_FIELDS,
    GOALS,
    ROBOT_FIELDS,
    observation_layout,
    other_agents,
)

# Object order inside the camera model: the ball, the robots in AGENTS order, then the goals.
_BALL = 0
_ROBOT0 = 1
_GOAL0 = 1 + len(AGENTS)
_N_OBJECTS = _GOAL0 + len(GOALS)
# Per-object quantities computed for every (agent, object) pair, in this order.
_QUANTITIES = ("distance", "bearing", "heading", "visible")


def _gather_plan() -> tuple[np.ndarray, np.ndarray]:
    """For each agent, which (object, quantity) pair fills each camera entry of its layout."""
    objects, quantities = [], []
    for agent in AGENTS:
        obj_row, q_row = [], []
        named = [("ball", _BALL, BALL_FIELDS)]
        named += [(o, _ROBOT0 + AGENTS.index(o), ROBOT_FIELDS) for o in other_agents(agent)]
        named += [(g, _GOAL0 + k, GOAL_FIELDS) for k, g in enumerate(GOALS)]
        for _, obj, names in named:
            for q in names:
                obj_row.append(obj)
                q_row.append(_QUANTITIES.index(q))
        objects.append(obj_row)
        quantities.append(q_row)
    return np.array(objects), np.array(quantities)


_OBJECTS, _QUANTITY = _gather_plan()
_N_CAMERA = _OBJECTS.shape[1]
assert observation_layout(AGENTS[0]).names[_N_CAMERA] == "odometry.vx"


class OmniCamera:
    """Turns the true world state into every agent's observation vector."""

    def __init__(self, config: SoccerConfig):
        self.config = config
        f, r, b, s = config.field, config.robot, config.ball, config.sensor
        n = len(AGENTS)
        self.goals = np.array([f.half_length + 0j, -f.half_length + 0j])
        self.object_radius = np.array([b.radius] + [r.radius] * n + [0.0] * len(GOALS))
        self.surface_offset = r.radius + self.object_radius
        self.object_range = np.array(
            [s.ball_range] + [s.robot_range] * n + [s.goal_range] * len(GOALS)
        )
        self.not_self = np.ones((n, _N_OBJECTS), dtype=bool)
        self.not_self[np.arange(n), _ROBOT0 + np.arange(n)] = False
        # Occluders of each (observer, object) pair: robots that are neither of the two.
        self.may_occlude = np.ones((n, _GOAL0, n), dtype=bool)
        self.may_occlude[np.arange(n), :, np.arange(n)] = False
        self.may_occlude[:, _ROBOT0 + np.arange(n), np.arange(n)] = False
        self.size = observation_layout(AGENTS[0]).size
        # Flat indices into the (quantity, agent, object) array, and the fill value of each entry.
        self.gather = (_QUANTITY * n + np.arange(n)[:, None]) * _N_OBJECTS + _OBJECTS
        self.gather_visible = (3 * n + np.arange(n)[:, None]) * _N_OBJECTS + _OBJECTS
        self.fill = np.array([FILL_DISTANCE, FILL_ANGLE, FILL_ANGLE, 0.0])[_QUANTITY]
        self.low, self.high = self._bounds()

    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        f, r = self.config.field, self.config.robot
        span = 2.0 * np.hypot(f.half_length + f.margin, f.half_width + f.margin)
        per_quantity_low = np.array([FILL_DISTANCE, -np.pi, -np.pi, 0.0])
        per_quantity_high = np.array([span, np.pi, np.pi, 1.0])
        low = np.concatenate(
            [per_quantity_low[_QUANTITY[0]], [-3 * r.max_speed] * 2, [-3 * r.max_turn_rate], [0.0]]
        )
        high = np.concatenate(
            [per_quantity_high[_QUANTITY[0]], [3 * r.max_speed] * 2, [3 * r.max_turn_rate], [1.0]]
        )
        return low.astype(np.float32), high.astype(np.float32)

    def observe(
        self,
        robots: np.ndarray,
        present: np.ndarray,
        ball: np.ndarray,
        kick_ready: np.ndarray,
        rng: np.random.Generator,
    ) -> np.ndarray:
        """Observations (n_agents, D) of all agents (rows of absent agents are meaningless).

        `robots` is (n, 6) world states (x, y, heading, vx, vy, turn rate), `ball` (4,).
        Positions are complex numbers here: rotating into a robot's frame is one multiplication.
        """
        sensor = self.config.sensor
        n = len(AGENTS)
        robot_xy = robots[:, 0] + 1j * robots[:, 1]
        points = np.concatenate([[ball[0] + 1j * ball[1]], robot_xy, self.goals])
        heading = robots[:, 2]
        to_body = np.exp(-1j * heading)
        local = (points[None, :] - robot_xy[:, None]) * to_body[:, None]  # (n, K)
        centre = np.abs(local)
        bearing = np.angle(local)

        visible = self.not_self & (centre <= self.object_range)
        visible[:, _ROBOT0:_GOAL0] &= present[None, :]
        if sensor.occlusion:
            visible[:, :_GOAL0] &= ~self._occluded(centre, bearing, present)

        quantities = np.zeros((4, n, _N_OBJECTS))
        rel_heading = heading[None, :] - heading[:, None]
        if sensor.noise:
            noise = rng.standard_normal((3, n, _N_OBJECTS))
            spread = sensor.distance_noise + sensor.distance_noise_per_m * centre
            bearing = bearing + noise[1] * (
                sensor.bearing_noise + sensor.bearing_noise_per_m * centre
            )
            centre = np.maximum(centre + noise[0] * spread, 0.0)
            rel_heading = rel_heading + noise[2, :, _ROBOT0:_GOAL0] * sensor.heading_noise
        quantities[0] = centre - self.surface_offset
        quantities[1] = wrap_angle(bearing)
        quantities[2, :, _ROBOT0:_GOAL0] = wrap_angle(rel_heading)
        quantities[3] = visible
        flat = quantities.ravel()
        camera = np.where(flat[self.gather_visible] > 0.5, flat[self.gather], self.fill)

        velocity = (robots[:, 3] + 1j * robots[:, 4]) * to_body
        odometry = np.stack([velocity.real, velocity.imag, robots[:, 5]], axis=1)
        if sensor.noise:
            odometry = odometry + rng.standard_normal((n, 3)) * sensor.odometry_noise
        obs = np.concatenate([camera, odometry, kick_ready[:, None]], axis=1)
        return np.clip(obs, self.low, self.high).astype(np.float32)

    def _occluded(self, centre: np.ndarray, bearing: np.ndarray, present: np.ndarray) -> np.ndarray:
        """(n, ball + robots) mask: the object's centre direction lies inside the silhouette of a
        nearer robot (neither the observer nor the object itself)."""
        rob_centre = centre[:, _ROBOT0:_GOAL0]  # (observer, occluder)
        half_width = np.arcsin(
            np.minimum(self.config.robot.radius / np.maximum(rob_centre, 1e-9), 1.0)
        )
        separation = np.abs(
            wrap_angle(bearing[:, :_GOAL0, None] - bearing[:, None, _ROBOT0:_GOAL0])
        )
        blocks = (rob_centre[:, None, :] < centre[:, :_GOAL0, None]) & (
            separation < half_width[:, None, :]
        )
        return (blocks & self.may_occlude & present[None, None, :]).any(axis=2)
