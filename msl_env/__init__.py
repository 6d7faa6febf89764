"""msl_env: a RoboCup Middle-Size-League field as a PettingZoo parallel environment on pymunk.

Importing the package is cheap (no pymunk, no pygame): it exports the configuration and the named
observation layout, and registers ``msl/Soccer-v0`` so that
``pettingzoo.make("parallel", "msl/Soccer-v0")`` works. The environment itself lives in
`msl_env.soccer_v0`.
"""

from pettingzoo import register as _register

from msl_env.config import BallConfig, FieldConfig, RobotConfig, SensorConfig, SoccerConfig
from msl_env.geometry import polar_to_xy, wrap_angle
from msl_env.layout import (
    AGENTS,
    FILL_ANGLE,
    FILL_DISTANCE,
    GOALS,
    VectorLayout,
    observation_layout,
    other_agents,
    state_layout,
)

ENV_ID = "msl/Soccer-v0"
_register("parallel", ENV_ID, entry_point="msl_env.soccer_v0:parallel_env")
_register("aec", ENV_ID, entry_point="msl_env.soccer_v0:env")

__all__ = [
    "AGENTS",
    "ENV_ID",
    "FILL_ANGLE",
    "FILL_DISTANCE",
    "GOALS",
    "BallConfig",
    "FieldConfig",
    "RobotConfig",
    "SensorConfig",
    "SoccerConfig",
    "VectorLayout",
    "observation_layout",
    "other_agents",
    "polar_to_xy",
    "state_layout",
    "wrap_angle",
]
