"""Configuration of the simulated RoboCup Middle-Size-League world.

Every quantity is in SI units (m, s, rad, kg). The defaults describe the field and robots of the
paper's experiments (an 18 m x 12 m field, omni-directional robots with a kicker and an
omni-directional camera); each field's docstring says where its value comes from. The dataclasses
are frozen so that a configuration can be shared, hashed and saved as plain data.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from dataclasses import field as dc_field
from typing import Any

from msl_env.settings import from_dict


def _check_positive(owner: object, *names: str) -> None:
    for name in names:
        value = getattr(owner, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(
                f"{type(owner).__name__}.{name} must be a positive number, got {value!r}"
            )


@dataclass(frozen=True)
class FieldConfig:
    """Geometry of the playing field, the goals and the boundary walls."""

    length: float = 18.0
    """Length of the playing area along x (goal line to goal line), m."""
    width: float = 12.0
    """Width of the playing area along y (touch line to touch line), m."""
    goal_width: float = 2.0
    """Inner width of each goal mouth (post centre to post centre), m (MSL rules: 2 m)."""
    goal_depth: float = 0.6
    """Depth of the net box behind each goal line, m."""
    post_radius: float = 0.06
    """Radius of a goal post, m; thick enough that a ball cannot pass through it between two
    physics sub-steps at the maximum kick speed."""
    margin: float = 1.0
    """Distance from the outer field lines to the boundary walls, m; robots and the ball may
    leave the playing area into this margin but never the model field."""
    wall_thickness: float = 0.5
    """Thickness of the boundary walls, m (thick walls: a fast ball cannot tunnel)."""
    net_thickness: float = 0.04
    """Radius of the net-box segments, m."""

    def __post_init__(self) -> None:
        _check_positive(self, *[f.name for f in fields(self)])
        if self.goal_depth >= self.margin:
            raise ValueError(
                f"FieldConfig.goal_depth ({self.goal_depth}) must be smaller than the margin "
                f"({self.margin}) so the net box fits inside the boundary walls"
            )
        if self.goal_width >= self.width:
            raise ValueError(
                f"FieldConfig.goal_width {self.goal_width} must be < width {self.width}"
            )

    @property
    def half_length(self) -> float:
        return self.length / 2.0

    @property
    def half_width(self) -> float:
        return self.width / 2.0


@dataclass(frozen=True)
class RobotConfig:
    """An omni-directional MSL robot with a kicker (paper, section IV-A)."""

    radius: float = 0.25
    """Radius of the circular body, m."""
    mass: float = 30.0
    """Mass, kg (a typical MSL robot)."""
    max_speed: float = 2.5
    """Top translational speed, m/s; a normalised command of norm 1 asks for this speed."""
    max_acceleration: float = 3.0
    """Translational acceleration limit, m/s^2: the drive's traction force is mass times this.
    Full speed from rest is reached after max_speed / max_acceleration = 0.83 s."""
    max_turn_rate: float = 6.0
    """Top turn rate, rad/s."""
    max_angular_acceleration: float = 20.0
    """Angular acceleration limit, rad/s^2 (full turn rate after 0.3 s)."""
    kick_zone_depth: float = 0.12
    """The kicker reaches a ball whose surface is at most this far in front of the body, m."""
    kick_zone_half_angle: float = 0.35
    """Half-angle of the kick zone around the heading, rad (about 20 degrees)."""
    max_kick_speed: float = 8.0
    """Ball speed given by a full-power kick, m/s; the kick action in (0, 1] scales it."""
    kick_cooldown: float = 0.5
    """Time before the kicker can fire again, s (the solenoid recharges)."""
    elasticity: float = 0.25
    """Bumper elasticity; pymunk multiplies it with the ball's (ball-robot restitution 0.2)."""
    friction: float = 0.3
    """Coulomb friction coefficient of the bumper."""

    def __post_init__(self) -> None:
        _check_positive(
            self,
            "radius",
            "mass",
            "max_speed",
            "max_acceleration",
            "max_turn_rate",
            "max_angular_acceleration",
            "kick_zone_depth",
            "kick_zone_half_angle",
            "max_kick_speed",
            "kick_cooldown",
        )

    @property
    def moment(self) -> float:
        """Moment of inertia of a uniform disc, kg m^2."""
        return 0.5 * self.mass * self.radius**2


@dataclass(frozen=True)
class BallConfig:
    """A size-5 soccer ball rolling on the carpet."""

    radius: float = 0.11
    """Radius, m (FIFA size 5)."""
    mass: float = 0.43
    """Mass, kg (FIFA size 5)."""
    rolling_deceleration: float = 0.8
    """Deceleration of a free rolling ball by rolling resistance, m/s^2 (a rolling-resistance
    coefficient of about 0.08 on carpet). A full-power 8 m/s kick would roll 40 m on an open
    field; a 5 m pass arriving at 1 m/s needs about 3 m/s."""
    elasticity: float = 0.8
    """Elasticity; multiplied with the other shape's (walls 0.8 -> 0.64)."""
    friction: float = 0.4
    """Coulomb friction coefficient of the ball's surface."""

    def __post_init__(self) -> None:
        _check_positive(self, "radius", "mass", "rolling_deceleration", "elasticity")


@dataclass(frozen=True)
class SensorConfig:
    """The omni-directional camera every robot carries, and its odometry.

    Noise is Gaussian with a standard deviation that grows linearly with the distance to the
    object, as the resolution of a catadioptric camera falls off with range.
    """

    noise: bool = True
    """Switch all measurement noise on or off."""
    distance_noise: float = 0.005
    """Distance noise std at zero range, m."""
    distance_noise_per_m: float = 0.005
    """Additional distance noise std per metre of range (5 mm per m: 3 cm at 5 m, about what a
    well-calibrated MSL omnicam with ball tracking achieves; at twice this the angle from a
    watched robot to the ball it stands at is only known to +-0.3 rad)."""
    bearing_noise: float = 0.005
    """Bearing noise std, rad (about 0.3 degrees)."""
    bearing_noise_per_m: float = 0.0
    """Additional bearing noise std per metre of range, rad/m."""
    heading_noise: float = 0.015
    """Noise std of the observed heading of another robot, rad."""
    odometry_noise: float = 0.02
    """Noise std of the robot's own odometry velocities, m/s and rad/s."""
    ball_range: float = 12.0
    """The ball is not detected beyond this centre distance, m."""
    robot_range: float = 15.0
    """Other robots are not detected beyond this centre distance, m."""
    goal_range: float = 40.0
    """Goals are not detected beyond this distance, m (default: always, they are large)."""
    occlusion: bool = True
    """The ball or a robot whose centre direction lies inside the silhouette of a nearer robot is
    not seen (a goal is never occluded: it is much wider than a robot)."""
    noise_scale: float = 1.0
    """Multiplies every noise std above (a sweep's sensor-noise axis: x 0.5 ... x 4)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type == "float" and not (math.isfinite(value) and value >= 0):
                raise ValueError(f"SensorConfig.{f.name} must be finite and >= 0, got {value!r}")
        _check_positive(self, "ball_range", "robot_range", "goal_range")


@dataclass(frozen=True)
class SoccerConfig:
    """Everything that defines one `soccer_v0` world."""

    field: FieldConfig = dc_field(default_factory=FieldConfig)
    """Field and goal geometry."""
    robot: RobotConfig = dc_field(default_factory=RobotConfig)
    """The robot body, drive and kicker (all three robots are identical)."""
    ball: BallConfig = dc_field(default_factory=BallConfig)
    """The ball."""
    sensor: SensorConfig = dc_field(default_factory=SensorConfig)
    """The omni-directional camera and odometry."""
    control_hz: float = 20.0
    """Control (and observation) rate, Hz."""
    substeps: int = 10
    """Physics sub-steps per control step (200 Hz physics by default): at 10.5 m/s relative speed
    a sub-step moves the ball 5 cm, far less than the 0.17 m it would need to pass a post."""
    max_cycles: int = 400
    """Episode truncation after this many control steps (20 s at 20 Hz)."""

    def __post_init__(self) -> None:
        _check_positive(self, "control_hz")
        if not (isinstance(self.substeps, int) and self.substeps >= 1):
            raise ValueError(f"SoccerConfig.substeps must be an int >= 1, got {self.substeps!r}")
        if not (isinstance(self.max_cycles, int) and self.max_cycles >= 1):
            raise ValueError(
                f"SoccerConfig.max_cycles must be an int >= 1, got {self.max_cycles!r}"
            )

    @property
    def dt(self) -> float:
        """Duration of one control step, s."""
        return 1.0 / self.control_hz

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SoccerConfig:
        """Rebuild a configuration saved with `to_dict` (unknown keys raise ValueError)."""
        return from_dict(cls, data)
