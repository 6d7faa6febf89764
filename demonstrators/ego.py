"""What a robot knows from its own observation, as body-frame positions (complex numbers).

Policies reason in the robot's own frame: x forward, y left, a point as the complex number
x + iy (rotation is multiplication, a bearing is `cmath.phase`). `EgoReader` turns an observation
vector into an `EgoView` by name, never by magic index.
"""

from __future__ import annotations

import cmath
from dataclasses import dataclass

import numpy as np

from msl_env import GOALS, SoccerConfig, observation_layout, other_agents


@dataclass(frozen=True)
class EgoView:
    """One observation, decoded. Positions are centres in the body frame; None when unseen."""

    ball: complex | None
    ball_gap: float
    """Ball surface to robot surface, m (nan when unseen)."""
    robots: dict[str, complex | None]
    robot_headings: dict[str, float]
    goals: dict[str, complex | None]
    velocity: complex
    """Own body-frame velocity from odometry, m/s."""
    turn_rate: float
    kick_ready: bool

    @property
    def ball_bearing(self) -> float:
        return cmath.phase(self.ball) if self.ball is not None else float("nan")


class EgoReader:
    """Decodes `agent`'s observations into `EgoView`s."""

    def __init__(self, agent: str, config: SoccerConfig | None = None):
        config = config or SoccerConfig()
        self.agent = agent
        self.layout = observation_layout(agent)
        self.others = other_agents(agent)
        self.robot_radius = config.robot.radius
        self.ball_radius = config.ball.radius
        idx = self.layout.index
        self._ball = (idx("ball.distance"), idx("ball.bearing"), idx("ball.visible"))
        self._robots = {
            o: (idx(f"{o}.distance"), idx(f"{o}.bearing"), idx(f"{o}.heading"), idx(f"{o}.visible"))
            for o in self.others
        }
        self._goals = {
            g: (idx(f"{g}.distance"), idx(f"{g}.bearing"), idx(f"{g}.visible")) for g in GOALS
        }
        self._self = (
            idx("odometry.vx"),
            idx("odometry.vy"),
            idx("odometry.turn_rate"),
            idx("kicker.ready"),
        )

    def read(self, observation: np.ndarray) -> EgoView:
        o = np.asarray(observation, dtype=float).tolist()
        r, rb = self.robot_radius, self.ball_radius
        d, b, v = self._ball
        ball = cmath.rect(o[d] + r + rb, o[b]) if o[v] > 0.5 else None
        robots, headings = {}, {}
        for name, (d, b, h, v) in self._robots.items():
            robots[name] = cmath.rect(o[d] + 2 * r, o[b]) if o[v] > 0.5 else None
            headings[name] = o[h]
        goals = {
            g: cmath.rect(o[d] + r, o[b]) if o[v] > 0.5 else None
            for g, (d, b, v) in self._goals.items()
        }
        vx, vy, w, ready = self._self
        return EgoView(
            ball=ball,
            ball_gap=o[self._ball[0]] if ball is not None else float("nan"),
            robots=robots,
            robot_headings=headings,
            goals=goals,
            velocity=complex(o[vx], o[vy]),
            turn_rate=o[w],
            kick_ready=o[ready] > 0.5,
        )


def command(velocity: complex, turn_rate: float, kick: float, config: SoccerConfig) -> np.ndarray:
    """A normalised action from a body-frame velocity (m/s), turn rate (rad/s) and kick power."""
    r = config.robot
    return np.clip(
        np.array(
            [
                velocity.real / r.max_speed,
                velocity.imag / r.max_speed,
                turn_rate / r.max_turn_rate,
                kick,
            ]
        ),
        -1.0,
        1.0,
    ).astype(np.float32)
