"""The pymunk world: field walls, goals, three omni-directional robots and a ball.

Top-down physics has no gravity, so floor contact is modelled with constraints, as in pymunk's
"tank" example:
- each robot is driven through a kinematic *control body*: a pivot joint and a gear joint with
  `max_bias = 0` make the robot's velocity follow the control body's, with the joint forces capped
  at mass x max_acceleration and inertia x max_angular_acceleration. The cap is the drive's
  traction, so acceleration limits, pushing the ball (dribbling) and robot-robot shoves all come out
  of the solver rather than from teleporting bodies;
- the ball is tied to the static body by a pivot joint whose force cap is mass x rolling
  deceleration (constant rolling resistance) and a gear joint that damps its spin.

The solver is pinned to `SolverMode.BASELINE` with fixed iterations so the same commands give
bit-identical trajectories in any process.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from msl_env.config import SoccerConfig
from msl_env.geometry import wrap_float

BALL, ROBOT, WALL, POST, NET = 1, 2, 3, 4, 5
"""pymunk collision types of the world's shapes."""
_set_velocity = pymunk.Body.velocity.fset
"""`Body.velocity`'s setter, called directly in the sub-step loop: assigning the attribute goes
through pymunk's `TypingAttrMixing.__setattr__` first, which costs as much as the setter itself."""


class SoccerWorld:
    """One episode's pymunk space; rebuilt on every reset so no state leaks between episodes."""

    def __init__(
        self, config: SoccerConfig, robot_names: tuple[str, ...], present: tuple[bool, ...]
    ):
        self.config = config
        self.robot_names = robot_names
        self.present = np.asarray(present, dtype=bool)
        self.space = pymunk.Space()
        self.space.solver_mode = pymunk.SolverMode.BASELINE
        self.space.iterations = 10
        # pymunk's default slop (0.1) assumes pixels; in metres it would let shapes overlap 10 cm
        self.space.collision_slop = 0.005
        self.space.gravity = (0.0, 0.0)
        self._build_static()
        self._parts: list[tuple] = []  # per robot: body, shape, control body, pivot, gear
        self.robots: list[pymunk.Body] = []
        self.controls: list[pymunk.Body] = []
        for _ in robot_names:
            body, control = self._build_robot()
            self.robots.append(body)
            self.controls.append(control)
        self.ball = self._build_ball()
        self.kick_timer = np.zeros(len(robot_names))
        self._command = [(0.0, 0.0, 0.0)] * len(robot_names)
        self._substep_dt = config.dt / config.substeps

    # ----------------------------------------------------------------------------------- building
    def _build_static(self) -> None:
        f = self.config.field
        static = self.space.static_body
        hx, hy = f.half_length + f.margin, f.half_width + f.margin
        t = f.wall_thickness
        walls = [
            pymunk.Poly(static, [(-hx - t, hy), (hx + t, hy), (hx + t, hy + t), (-hx - t, hy + t)]),
            pymunk.Poly(
                static, [(-hx - t, -hy - t), (hx + t, -hy - t), (hx + t, -hy), (-hx - t, -hy)]
            ),
            pymunk.Poly(static, [(hx, -hy), (hx + t, -hy), (hx + t, hy), (hx, hy)]),
            pymunk.Poly(static, [(-hx - t, -hy), (-hx, -hy), (-hx, hy), (-hx - t, hy)]),
        ]
        for wall in walls:
            wall.collision_type = WALL
            wall.elasticity = 0.8
            wall.friction = 0.5
        shapes: list[pymunk.Shape] = list(walls)
        gy = f.goal_width / 2.0
        for side in (-1.0, 1.0):
            gx = side * f.half_length
            back = gx + side * f.goal_depth
            for py in (-gy, gy):
                post = pymunk.Circle(static, f.post_radius, (gx, py))
                post.collision_type = POST
                post.elasticity = 0.7
                post.friction = 0.3
                shapes.append(post)
            net = [
                pymunk.Segment(static, (gx, gy), (back, gy), f.net_thickness),
                pymunk.Segment(static, (back, gy), (back, -gy), f.net_thickness),
                pymunk.Segment(static, (back, -gy), (gx, -gy), f.net_thickness),
            ]
            for seg in net:
                seg.collision_type = NET
                seg.elasticity = 0.2
                seg.friction = 0.8
            shapes.extend(net)
        self.space.add(*shapes)

    def _build_robot(self) -> tuple[pymunk.Body, pymunk.Body]:
        r = self.config.robot
        body = pymunk.Body(r.mass, r.moment)
        shape = pymunk.Circle(body, r.radius)
        shape.collision_type = ROBOT
        shape.elasticity = r.elasticity
        shape.friction = r.friction
        control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        pivot = pymunk.PivotJoint(control, body, (0.0, 0.0), (0.0, 0.0))
        pivot.max_bias = 0.0
        pivot.max_force = r.mass * r.max_acceleration
        gear = pymunk.GearJoint(control, body, 0.0, 1.0)
        gear.max_bias = 0.0
        gear.max_force = r.moment * r.max_angular_acceleration
        self._parts.append((body, shape, control, pivot, gear))
        return body, control

    def _build_ball(self) -> pymunk.Body:
        b = self.config.ball
        moment = pymunk.moment_for_circle(b.mass, 0.0, b.radius)
        body = pymunk.Body(b.mass, moment)
        shape = pymunk.Circle(body, b.radius)
        shape.collision_type = BALL
        shape.elasticity = b.elasticity
        shape.friction = b.friction
        static = self.space.static_body
        rolling = pymunk.PivotJoint(static, body, (0.0, 0.0), (0.0, 0.0))
        rolling.max_bias = 0.0
        rolling.max_force = b.mass * b.rolling_deceleration
        spin = pymunk.GearJoint(static, body, 0.0, 1.0)
        spin.max_bias = 0.0
        spin.max_force = moment * 20.0
        self.space.add(body, shape, rolling, spin)
        return body

    def place(self, poses: np.ndarray, ball: np.ndarray) -> None:
        """Put the present robots at `poses` (n, 3: x, y, heading) at rest and the ball at
        `ball` (x, y[, vx, vy]); called once per reset before the first step."""
        for i, parts in enumerate(self._parts):
            if not self.present[i]:
                continue  # an absent robot's body is never added to the space
            body, control = parts[0], parts[2]
            x, y, theta = (float(v) for v in poses[i])
            body.position = control.position = (x, y)
            body.angle = control.angle = theta
            body.velocity = control.velocity = (0.0, 0.0)
            body.angular_velocity = control.angular_velocity = 0.0
            self.space.add(*parts)
        self.ball.position = (float(ball[0]), float(ball[1]))
        self.ball.velocity = (float(ball[2]), float(ball[3])) if len(ball) >= 4 else (0.0, 0.0)
        self.space.reindex_shapes_for_body(self.ball)

    # ------------------------------------------------------------------------------------ control
    def set_commands(self, commands) -> None:
        """Normalised body-frame commands, one row per robot (an (n, 3+) array or nested lists)
        in [-1, 1]: vx, vy, turn rate (further columns are ignored)."""
        r = self.config.robot
        rows = commands.tolist() if isinstance(commands, np.ndarray) else commands
        scaled = []
        for row in rows:
            vx, vy, turn = row[0], row[1], row[2]
            norm = abs(complex(vx, vy))  # C's hypot, as np.hypot (math.hypot rounds differently)
            if norm > 1.0:
                vx, vy = vx / norm, vy / norm
            scaled.append((vx * r.max_speed, vy * r.max_speed, turn * r.max_turn_rate))
        self._command = scaled

    def kick(self, index: int, power: float) -> bool:
        """Fire robot `index`'s kicker with `power` in (0, 1]; True when the ball was in the kick
        zone and the kicker was charged (the ball then leaves at power x max_kick_speed plus the
        robot's own velocity)."""
        r = self.config.robot
        if not self.present[index] or self.kick_timer[index] > 0.0:
            return False
        body = self.robots[index]
        rel = self.ball.position - body.position
        dist = rel.length
        gap = dist - r.radius - self.config.ball.radius
        heading = body.rotation_vector
        bearing = math.atan2(heading.cross(rel), heading.dot(rel))
        self.kick_timer[index] = r.kick_cooldown
        if gap > r.kick_zone_depth or abs(bearing) > r.kick_zone_half_angle:
            return False
        speed = float(np.clip(power, 0.0, 1.0)) * r.max_kick_speed
        self.ball.velocity = body.velocity + heading * speed
        return True

    def step(self) -> None:
        """Advance one control step: `substeps` physics steps, re-aiming each robot's body-frame
        command at its current heading before every sub-step (a robot commanded to stand still
        needs no re-aiming: its control body's velocity is zero whatever its heading)."""
        dt = self._substep_dt
        driven = []
        for robot, control, present, (vx, vy, turn) in zip(
            self.robots, self.controls, self.present.tolist(), self._command, strict=True
        ):
            if present:
                control.angular_velocity = turn
                if vx == 0.0 and vy == 0.0:
                    _set_velocity(control, (0.0, 0.0))
                else:
                    driven.append((robot, control, vx, vy))
        for _ in range(self.config.substeps):
            for body, control, vx, vy in driven:
                angle = body.angle
                c, s = math.cos(angle), math.sin(angle)
                _set_velocity(control, (c * vx - s * vy, s * vx + c * vy))
            self.space.step(dt)
        self.kick_timer = np.maximum(self.kick_timer - self.config.dt, 0.0)

    # -------------------------------------------------------------------------------------- state
    def read(self) -> tuple[np.ndarray, np.ndarray]:
        """Robot states (n, 6: x, y, heading in (-pi, pi], vx, vy, turn rate; zeros when absent)
        and ball state (4: x, y, vx, vy)."""
        robots = []
        for body, present in zip(self.robots, self.present.tolist(), strict=True):
            if present:
                (x, y), (vx, vy) = body.position, body.velocity
                robots.append((x, y, wrap_float(body.angle), vx, vy, body.angular_velocity))
            else:
                robots.append((0.0,) * 6)
        (x, y), (vx, vy) = self.ball.position, self.ball.velocity
        return np.array(robots), np.array((x, y, vx, vy))
