"""Named layouts of the observation and state vectors: the one source of truth for their indices.

An agent's observation is what its omni-directional camera and odometry give it, egocentric:

==========================  ===================================================================
``ball.distance``           ball surface to robot surface, m (fill ``FILL_DISTANCE`` if unseen)
``ball.bearing``            direction of the ball's centre, rad in (-pi, pi], 0 = straight ahead
``ball.visible``            1.0 if seen this step, else 0.0
``<robot>.distance``        for each other robot, surface to surface, m
``<robot>.bearing``         its direction, rad
``<robot>.heading``         its heading relative to the observing robot's heading, rad
``<robot>.visible``
``opponent_goal.distance``  robot surface to the centre of the goal mouth (+x goal), m
``opponent_goal.bearing``
``opponent_goal.visible``
``own_goal.*``              the same for the -x goal
``odometry.vx`` / ``vy``    the robot's own body-frame velocity, m/s (x forward, y left)
``odometry.turn_rate``      the robot's own turn rate, rad/s
``kicker.ready``            1.0 when the kicker is charged
==========================  ===================================================================

`<robot>` are the two other agents in the order of `AGENTS`, so every agent's vector has the same
length while the names say who is who. Unseen objects get the documented fill values
(``FILL_DISTANCE`` for distances, 0 for angles) and ``visible = 0``.

Use `observation_layout(agent).decode(obs)` (works on one vector or a (T, D) batch) instead of
indexing by number.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

AGENTS: tuple[str, ...] = ("passer", "receiver", "observer")
"""The three robots, in the order used by every array in the package."""
GOALS: tuple[str, ...] = ("opponent_goal", "own_goal")
"""The +x goal the team attacks, and the -x goal it defends."""
FILL_DISTANCE: float = -1.0
"""Distance reported for an object that is not seen (occluded or out of range)."""
FILL_ANGLE: float = 0.0
"""Bearing and heading reported for an object that is not seen."""

BALL_FIELDS = ("distance", "bearing", "visible")
ROBOT_FIELDS = ("distance", "bearing", "heading", "visible")
GOAL_FIELDS = ("distance", "bearing", "visible")
SELF_FIELDS = ("odometry.vx", "odometry.vy", "odometry.turn_rate", "kicker.ready")

ROBOT_STATE_FIELDS = ("x", "y", "heading", "vx", "vy", "turn_rate", "present")
BALL_STATE_FIELDS = ("x", "y", "vx", "vy")


def other_agents(agent: str) -> tuple[str, ...]:
    """The robots `agent` sees, in observation order."""
    _check_agent(agent)
    return tuple(a for a in AGENTS if a != agent)


def _check_agent(agent: str) -> None:
    if agent not in AGENTS:
        raise ValueError(f"unknown agent {agent!r}; the agents are {AGENTS}")


@dataclass(frozen=True)
class VectorLayout:
    """Names of the entries of a flat vector, with decoding by name."""

    names: tuple[str, ...]

    @property
    def size(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        try:
            return self._positions()[name]
        except KeyError:
            raise KeyError(f"{name!r} is not in this layout; known names: {self.names}") from None

    def _positions(self) -> dict[str, int]:
        return _positions(self.names)

    def decode(self, vector: np.ndarray) -> dict[str, np.ndarray]:
        """Map every name to its column of `vector` (shape (D,) or (..., D))."""
        vector = np.asarray(vector)
        if vector.shape[-1] != self.size:
            raise ValueError(f"expected a vector of length {self.size}, got shape {vector.shape}")
        return {name: vector[..., i] for i, name in enumerate(self.names)}

    def get(self, vector: np.ndarray, name: str) -> np.ndarray:
        """One named entry of `vector` (shape (D,) or (..., D))."""
        return np.asarray(vector)[..., self.index(name)]


@cache
def _positions(names: tuple[str, ...]) -> dict[str, int]:
    return {name: i for i, name in enumerate(names)}


@cache
def observation_layout(agent: str) -> VectorLayout:
    """The layout of `agent`'s observation vector."""
    names = [f"ball.{f}" for f in BALL_FIELDS]
    for other in other_agents(agent):
        names += [f"{other}.{f}" for f in ROBOT_FIELDS]
    for goal in GOALS:
        names += [f"{goal}.{f}" for f in GOAL_FIELDS]
    names += list(SELF_FIELDS)
    return VectorLayout(tuple(names))


@cache
def state_layout() -> VectorLayout:
    """The layout of the true global state returned by `state()` (world frame, SI units)."""
    names = [f"{a}.{f}" for a in AGENTS for f in ROBOT_STATE_FIELDS]
    names += [f"ball.{f}" for f in BALL_STATE_FIELDS]
    return VectorLayout(tuple(names))
