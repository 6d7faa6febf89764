"""The omni-directional camera and odometry of every robot, computed for all agents at once.

Each robot sees the ball, the two other robots and both goals as (distance, bearing[, heading]),
egocentric, with Gaussian noise whose standard deviation grows with range (`SensorConfig`). An
object is unseen (``visible = 0``, fill values, see `msl_env.layout`) when it is beyond its range,
absent from the episode, or occluded: its centre direction lies inside the silhouette of a nearer
robot. Partial occlusion still counts as seen, as a blob detector would report it. Occlusion and
range use the true geometry; only the reported values are noisy.

The camera has 3 observers and 6 objects: at that size numpy's per-call overhead (about 1 us per
operation on tiny arrays) costs more than the arithmetic, so the geometry is plain Python
(positions as complex numbers and `math`); only the noise draws (one call for the
camera, one for odometry) and the final clip use numpy.
"""

from __future__ import annotations

import math

import numpy as np

from msl_env.config import SoccerConfig
from msl_env.geometry import wrap_float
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
# `observe` writes each object's entries in this order; the layout must agree.
assert BALL_FIELDS == GOAL_FIELDS == ("distance", "bearing", "visible")
assert ROBOT_FIELDS == ("distance", "bearing", "heading", "visible")
_ROBOTS = (1, 2)
"""Where the two other robots sit in an agent's plan (ball, robot, robot, goal, goal)."""
_UNSEEN_OBJECT = [FILL_DISTANCE, FILL_ANGLE, 0.0]
_UNSEEN_ROBOT = [FILL_DISTANCE, FILL_ANGLE, FILL_ANGLE, 0.0]


class OmniCamera:
    """Turns the true world state into every agent's observation vector."""

    def __init__(self, config: SoccerConfig):
        self.config = config
        f, r, b, s = config.field, config.robot, config.ball, config.sensor
        self._goal_points = [complex(f.half_length, 0.0), complex(-f.half_length, 0.0)]
        offset = [r.radius + b.radius] + [2 * r.radius] * len(AGENTS) + [r.radius] * len(GOALS)
        limit = [s.ball_range] + [s.robot_range] * len(AGENTS) + [s.goal_range] * len(GOALS)
        # What each agent sees, in observation order: the ball, the two other robots, the goals
        # (object indices); and per entry the surface offset of the distance and the range.
        self._plan = [
            (_BALL, *(_ROBOT0 + AGENTS.index(o) for o in other_agents(a)), _GOAL0, _GOAL0 + 1)
            for a in AGENTS
        ]
        self._offset = [offset[k] for k in self._plan[0]]
        self._range = [limit[k] for k in self._plan[0]]
        self.size = observation_layout(AGENTS[0]).size
        self.low, self.high = self._bounds()

    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        f, r = self.config.field, self.config.robot
        span = 2.0 * math.hypot(f.half_length + f.margin, f.half_width + f.margin)
        distance, angle, flag = (FILL_DISTANCE, span), (-math.pi, math.pi), (0.0, 1.0)
        obj, robot = [distance, angle, flag], [distance, angle, angle, flag]
        speed, turn = 3 * r.max_speed, 3 * r.max_turn_rate
        odometry = [(-speed, speed), (-speed, speed), (-turn, turn), flag]
        bounds = obj + robot * (len(AGENTS) - 1) + obj * len(GOALS) + odometry
        low, high = np.array(bounds, dtype=np.float32).T
        assert low.size == self.size
        return low, high

    def observe(
        self,
        robots: np.ndarray,
        present: np.ndarray,
        ball: np.ndarray,
        kick_ready: np.ndarray,
        rng: np.random.Generator,
    ) -> np.ndarray:
        """Observations (n_agents, D) of all agents (rows of absent agents are zeros).

        `robots` is (n, 6) world states (x, y, heading, vx, vy, turn rate), `ball` (4,).
        Positions are complex numbers here: rotating into a robot's frame is one product."""
        sensor = self.config.sensor
        n = len(AGENTS)
        states = robots.tolist()
        live = present.tolist()
        ready = kick_ready.tolist()
        points = [complex(ball[0], ball[1])]
        points += [complex(state[0], state[1]) for state in states] + self._goal_points
        noisy = sensor.noise
        if noisy:  # drawn for every (agent, object) pair, seen or not, present or not
            noise = rng.standard_normal((3, n, _N_OBJECTS)).tolist()
            odometry_noise = rng.standard_normal((n, 3)).tolist()
            scale = sensor.noise_scale
            d0, d1 = scale * sensor.distance_noise, scale * sensor.distance_noise_per_m
            b0, b1 = scale * sensor.bearing_noise, scale * sensor.bearing_noise_per_m
            odometry_std = scale * sensor.odometry_noise
            heading_std = scale * sensor.heading_noise
        rows = []
        for i, (_, _, heading, vx, vy, turn) in enumerate(states):
            if not live[i]:
                rows.append([0.0] * self.size)
                continue
            plan = self._plan[i]
            to_body = complex(math.cos(heading), -math.sin(heading))  # x forward, y left
            me = points[_ROBOT0 + i]
            local = [(points[k] - me) * to_body for k in plan]
            centre = [abs(z) for z in local]
            bearing = [math.atan2(z.imag, z.real) for z in local]  # cmath.phase: subnormal error
            seen = self._visible(plan, centre, bearing, live)
            velocity = complex(vx, vy) * to_body
            odometry = [velocity.real, velocity.imag, turn]
            if noisy:
                d_noise, b_noise, h_noise = noise[0][i], noise[1][i], noise[2][i]
                for j, e in enumerate(odometry_noise[i]):
                    odometry[j] += e * odometry_std
            row = []
            for q, k in enumerate(plan):
                robot = q in _ROBOTS
                if not seen[q]:
                    row += _UNSEEN_ROBOT if robot else _UNSEEN_OBJECT
                    continue
                distance, direction = centre[q], bearing[q]
                if noisy:
                    direction += b_noise[k] * (b0 + b1 * distance)
                    distance = max(distance + d_noise[k] * (d0 + d1 * distance), 0.0)
                row.append(distance - self._offset[q])
                row.append(wrap_float(direction))
                if robot:
                    rel_heading = states[k - _ROBOT0][2] - heading
                    if noisy:
                        rel_heading += h_noise[k] * heading_std
                    row.append(wrap_float(rel_heading))
                row.append(1.0)
            rows.append(row + odometry + [ready[i]])
        obs = np.array(rows, dtype=np.float32)  # the bounds are float32: clipping after the
        return np.clip(obs, self.low, self.high, out=obs)  # cast gives the same numbers

    def _visible(
        self, plan: tuple[int, ...], centre: list[float], bearing: list[float], live: list[bool]
    ) -> list[bool]:
        """Which of the `plan` objects an observer sees: in range, present, and (ball and
        robots) not occluded, i.e. the object's centre direction is not inside the silhouette of
        a nearer present robot other than the object (the observer is not in its own plan)."""
        seen = [d <= limit for d, limit in zip(centre, self._range, strict=True)]
        for q in _ROBOTS:
            seen[q] = seen[q] and live[plan[q] - _ROBOT0]
        if not self.config.sensor.occlusion:
            return seen
        radius = self.config.robot.radius
        for blocker, other in (_ROBOTS, _ROBOTS[::-1]):
            if not live[plan[blocker] - _ROBOT0]:
                continue
            near, direction = centre[blocker], bearing[blocker]
            half_width = math.asin(min(radius / max(near, 1e-9), 1.0))
            for q in (0, other):  # the ball (first in the plan), the other robot; not goals
                if (
                    seen[q]
                    and near < centre[q]
                    and abs(wrap_float(bearing[q] - direction)) < half_width
                ):
                    seen[q] = False
        return seen
