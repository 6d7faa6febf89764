"""The supporting cast of a demonstration: the receiver of a pass and the watching observer.

- `ReceivePolicy` (phases ``wait, intercept, control``): faces the ball; once the ball rolls
  towards it, moves sideways onto the ball's predicted path (ball velocity from an ego-motion
  compensated tracker, `msl_env.tracking`); when the ball arrives it stops and, if the ball
  bounced off, creeps after it so it stays at the kicker.
- `WatchPolicy` (phase ``watch``): keeps the play (the midpoint of the demonstrator and the
  ball) in front of its camera, drifting slowly sideways (a random speed per episode, so each
  demonstration is seen from a moving, different viewpoint) and keeping 2.5-6 m from the ball.
"""

from __future__ import annotations

import cmath

import numpy as np

from demonstrators.ego import EgoReader, command
from msl_env import SoccerConfig
from msl_env.tracking import BallTracker


class ReceivePolicy:
    phases: tuple[str, ...] = ("wait", "intercept", "control")

    def __init__(self, agent: str = "receiver", config: SoccerConfig | None = None):
        self.config = config or SoccerConfig()
        self.reader = EgoReader(agent, self.config)
        self.tracker = BallTracker(self.config.dt)
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        self.phase = "wait"
        self.tracker.reset()

    def act(self, observation: np.ndarray) -> np.ndarray:
        view = self.reader.read(observation)
        odometry = np.array([view.velocity.real, view.velocity.imag, view.turn_rate])
        ball_velocity = self.tracker.update(
            None if view.ball is None else np.array([view.ball.real, view.ball.imag]), odometry
        )
        if view.ball is None:
            return command(0j, 0.0, 0.0, self.config)
        face = 4.0 * view.ball_bearing
        if view.ball_gap < 0.3:
            self.phase = "control"
        if self.phase == "control":
            creep = 0.3 if view.ball_gap > 0.03 and abs(view.ball_bearing) < 0.5 else 0.0
            return command(complex(creep, 0.0), face, 0.0, self.config)
        if ball_velocity is not None:
            v = complex(*ball_velocity)
            if closing_speed(view.ball, v) > 0.5:
                self.phase = "intercept"
                return command(onto_path(view.ball, v, 1.5), face, 0.0, self.config)
        return command(0j, face, 0.0, self.config)


def closing_speed(ball: complex, velocity: complex) -> float:
    """How fast a ball at body-frame `ball` moving at `velocity` comes closer, m/s."""
    return -(velocity.real * ball.real + velocity.imag * ball.imag) / abs(ball)


def onto_path(ball: complex, velocity: complex, top_speed: float) -> complex:
    """The body-frame velocity that moves a robot sideways onto a rolling ball's path: towards
    the point of the path closest to it (its body-y offset), at most `top_speed`."""
    t = max(0.0, -(ball.real * velocity.real + ball.imag * velocity.imag) / abs(velocity) ** 2)
    meet = ball + velocity * t
    lateral = complex(0.0, meet.imag)
    speed = min(top_speed, 2.5 * abs(lateral))
    return cmath.rect(speed, cmath.phase(lateral)) if abs(lateral) > 0.02 else 0j


class WatchPolicy:
    phases: tuple[str, ...] = ("watch",)

    def __init__(
        self,
        agent: str = "observer",
        config: SoccerConfig | None = None,
        demonstrator: str = "passer",
    ):
        self.config = config or SoccerConfig()
        self.reader = EgoReader(agent, self.config)
        self.demonstrator = demonstrator
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        self.phase = "watch"
        self.drift = float(np.random.default_rng(seed).uniform(-0.25, 0.25))

    def act(self, observation: np.ndarray) -> np.ndarray:
        view = self.reader.read(observation)
        points = [p for p in (view.ball, view.robots.get(self.demonstrator)) if p is not None]
        if not points:
            return command(0j, 1.5, 0.0, self.config)  # look around
        focus = sum(points) / len(points)
        turn = 3.0 * cmath.phase(focus)
        forward = 0.0
        if view.ball is not None:
            distance = abs(view.ball)
            forward = 0.5 * (distance - min(max(distance, 2.5), 6.0))
        return command(complex(forward, self.drift), turn, 0.0, self.config)
