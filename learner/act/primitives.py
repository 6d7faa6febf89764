"""The observer's innate actions: motion primitives for the omni-directional body, and the kick.

A learned module chooses one primitive per decision (held for `DECISION_REPEAT` control steps,
10 decisions per second at 20 Hz). The set is small but enough to approach a ball along any
path, circle it while keeping it at the kicker, and line up with anything: translations in the
four body directions at two speeds forward, turns in place, orbits (sideways motion with the
counter-rotation that keeps a point 0.41 m ahead, the ball at the kicker, in front), and
forward arcs. Orbits also come slow (0.03 rad per decision): the fast ones move 0.15 rad
per decision, more than a 0.07 rad alignment goal is wide. There are no slow turns in place:
they lose a kept ball within a second (docs/method.md, section 7). Values are normalised
commands (x forward, y left, turn counter-clockwise) of `soccer_v0`'s action space.

The kick is a primitive too (it is never discovered, see `learner.observe.motion`): `kick_action`
fires the kicker at a given fraction of its full power while standing still.
"""

from __future__ import annotations

import numpy as np

from msl_env import RobotConfig

DECISION_REPEAT = 2
"""Control steps per decision of a learned module (10 Hz at the default 20 Hz control rate)."""
ORBIT_RADIUS = 0.41
"""Centre distance of the point an orbit keeps ahead: robot radius + 5 cm + ball radius."""


def _orbit(side: float, robot: RobotConfig, lateral: float = 0.25) -> tuple[float, float, float]:
    """Sideways at `lateral` of the top speed (0.25: 0.625 m/s) with the counter-rotation that
    keeps a point `ORBIT_RADIUS` ahead in front."""
    turn = lateral * robot.max_speed / ORBIT_RADIUS / robot.max_turn_rate
    return (0.0, side * lateral, -side * turn)


def motion_primitives(robot: RobotConfig | None = None) -> dict[str, tuple[float, float, float]]:
    """Name -> normalised (vx, vy, turn) of every motion primitive, in action-index order."""
    robot = robot or RobotConfig()
    return {
        "stop": (0.0, 0.0, 0.0),
        "forward": (0.6, 0.0, 0.0),
        "forward_slow": (0.15, 0.0, 0.0),
        "back": (-0.3, 0.0, 0.0),
        "left": (0.0, 0.3, 0.0),
        "right": (0.0, -0.3, 0.0),
        "turn_left": (0.0, 0.0, 0.3),
        "turn_right": (0.0, 0.0, -0.3),
        "orbit_left": _orbit(1.0, robot),
        "orbit_right": _orbit(-1.0, robot),
        "orbit_left_slow": _orbit(1.0, robot, 0.05),
        "orbit_right_slow": _orbit(-1.0, robot, 0.05),
        "arc_left": (0.4, 0.0, 0.25),
        "arc_right": (0.4, 0.0, -0.25),
    }


PRIMITIVE_NAMES: tuple[str, ...] = tuple(motion_primitives())


def primitive_action(index: int, robot: RobotConfig | None = None) -> np.ndarray:
    """The env action (4,) of motion primitive `index` (kicker idle)."""
    if not 0 <= index < len(PRIMITIVE_NAMES):
        raise ValueError(f"primitive index {index} out of range 0..{len(PRIMITIVE_NAMES) - 1}")
    vx, vy, turn = motion_primitives(robot)[PRIMITIVE_NAMES[index]]
    return np.array([vx, vy, turn, -1.0], dtype=np.float32)


def kick_action(power: float) -> np.ndarray:
    """Stand still and fire the kicker at `power` in (0, 1] of its full speed."""
    if not 0.0 < power <= 1.0:
        raise ValueError(f"kick power must be in (0, 1], got {power}")
    return np.array([0.0, 0.0, 0.0, power], dtype=np.float32)
