"""Steering clear of robots, and looking past them: the observer's two innate motion reflexes.

A motion primitive is a fixed body-frame command (`learner.act.primitives`), and a module moves
with the primitives its practice taught it, where the robots its variables do not mention were
absent. Executed beside another robot, it would drive straight into it: the suite's ``avoid``
puts one on the way to the ball, and an attempt ends at the touch. Real Middle-Size-League
robots leave that to their motion layer, below whatever chooses where to go; so does the
observer here. At every control step, before a primitive's command goes to the drive
(`steer_clear`), for each robot the observer's own camera sees, the command's speed towards it
is capped at what the robot can still brake within the gap (``v^2 = 2 a (gap - margin)``, at
`BRAKING` of the drive's acceleration limit), and the speed taken off goes sideways, to the
side the command already leaned to: the observer slides around a robot in its way instead of
stopping at it. A command away from every robot, or with nothing near, is unchanged; the turn
and the kicker are never touched. The detour itself is not learned: its discovery finds no
module (docs/method.md, section 6, "avoid").

The omni-directional camera sees all around, so an object within its range is unseen only when
a robot hides it, and turning does not bring it back. A module whose variables are unseen has
nothing to act on; instead of standing still, the observer steps sideways past the nearest
robot it sees (`look_past`), which moves the line of sight off it. Where no robot is seen the
object is out of range, and `look_past` has nothing to offer.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from msl_env import RobotConfig, observation_layout, other_agents

BRAKING = 0.5
"""Share of the drive's acceleration limit the cap assumes for braking: the drive has the rest
to make up for the command changing only once per control step, and for the camera's noise."""
MARGIN = 0.05
"""Bumper gap (m) at which the speed towards a robot is capped to zero."""
SIDESTEP_SPEED = 0.4
"""Speed of `look_past`, a share of the drive's top speed: a robot's width (0.5 m) in half a
second, slow enough that the drive brakes from it within a decision."""


@functools.cache
def _robot_columns(agent: str) -> tuple[tuple[int, int, int], ...]:
    """(distance, bearing, visible) columns of every other robot in `agent`'s observation."""
    layout = observation_layout(agent)
    return tuple(
        (layout.index(f"{r}.distance"), layout.index(f"{r}.bearing"), layout.index(f"{r}.visible"))
        for r in other_agents(agent)
    )


def steer_clear(
    action: np.ndarray, observation: np.ndarray, robot: RobotConfig, agent: str = "observer"
) -> np.ndarray:
    """`action` (normalised vx, vy, turn, kick of `soccer_v0`) with its translation capped
    towards every robot seen in `observation` (this module's docstring); `action` itself when
    nothing needs capping."""
    velocity = complex(float(action[0]), float(action[1])) * robot.max_speed
    if velocity == 0:
        return action
    braking = BRAKING * robot.max_acceleration
    capped = False
    for distance, bearing, visible in _robot_columns(agent):
        if observation[visible] < 0.5:
            continue
        toward = complex(math.cos(observation[bearing]), math.sin(observation[bearing]))
        relative = velocity * toward.conjugate()  # x: towards the robot, y: to its left
        allowed = math.sqrt(2.0 * braking * max(float(observation[distance]) - MARGIN, 0.0))
        if relative.real <= allowed:
            continue
        side = 1.0 if relative.imag >= 0.0 else -1.0
        sideways = side * math.sqrt(max(abs(velocity) ** 2 - allowed**2, 0.0))
        velocity = complex(allowed, sideways) * toward
        capped = True
    if not capped:
        return action
    out = np.array(action, dtype=np.float32, copy=True)
    out[0], out[1] = velocity.real / robot.max_speed, velocity.imag / robot.max_speed
    return np.clip(out, -1.0, 1.0)


def look_past(observation: np.ndarray, agent: str = "observer") -> np.ndarray | None:
    """A command (normalised as `steer_clear`'s) stepping sideways, to the left, past the
    nearest robot seen in `observation`; None when no robot is seen."""
    seen = [
        (float(observation[distance]), float(observation[bearing]))
        for distance, bearing, visible in _robot_columns(agent)
        if observation[visible] >= 0.5
    ]
    if not seen:
        return None
    _, bearing = min(seen)
    side = bearing + math.pi / 2
    return np.array(
        [SIDESTEP_SPEED * math.cos(side), SIDESTEP_SPEED * math.sin(side), 0.0, 0.0], np.float32
    )
