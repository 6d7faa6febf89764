"""The receive behaviour: intercept a rolling ball, absorb it at the kicker, hold it.

`InterceptPolicy` (registered as ``intercept``; ``receive`` is the pass receiver of
`demonstrators.supporting`), phases ``wait, intercept, control, hold``:

- **Wait**: stand still for a moment (as on a start signal).
- **Intercept**: face the ball and move sideways onto its path (the point of the path closest
  to the robot, from the ego-motion compensated ball velocity, `msl_env.tracking`), until the
  ball is `InterceptStyle.cushion_at` from the bumper.
- **Control**: stay on the path and give way, backing off at a fraction of the ball's closing
  speed, so it meets the kicker softly; creep after it if it stops short or bounces off. Ends
  when the ball rests at the kicker: within `InterceptStyle.gap` + 3 cm, within 0.25 rad of the
  heading, its ground speed under 0.3 m/s.
- **Hold**: keep the ball at the kicker, facing it.

Every episode draws its own `InterceptStyle`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from demonstrators.ego import EgoReader, EgoView, command
from demonstrators.subgoals import SubGoal
from demonstrators.supporting import closing_speed, onto_path
from msl_env import SoccerConfig
from msl_env.tracking import BallTracker


@dataclass(frozen=True)
class InterceptStyle:
    """One episode's way of receiving, drawn uniformly from the ranges in `draw`."""

    start_delay: float
    side_speed: float
    cushion_at: float
    cushion: float
    gap: float

    @classmethod
    def draw(cls, rng: np.random.Generator) -> InterceptStyle:
        return cls(
            start_delay=rng.uniform(0.5, 1.0),  # s standing still
            side_speed=rng.uniform(1.5, 2.2),  # m/s top sideways speed onto the path
            cushion_at=rng.uniform(0.5, 0.9),  # m ball gap at which the control starts
            cushion=rng.uniform(0.3, 0.6),  # fraction of the closing speed given way
            gap=rng.uniform(0.01, 0.04),  # m ball gap held at the kicker
        )


class InterceptPolicy:
    """Intercept a rolling ball, bring it under control at the kicker, hold it."""

    phases: tuple[str, ...] = ("wait", "intercept", "control", "hold")
    subgoals: tuple[SubGoal, ...] = (
        SubGoal("intercept", {"ball_distance": (0.75, 0.27), "ball_angle": (0.0, 0.15)}),
        SubGoal(
            "control",
            {"ball_distance": (0.04, 0.05), "ball_angle": (0.0, 0.25), "ball_speed": (0.4, 0.45)},
        ),
    )
    """On the path, facing the ball, as it comes within `InterceptStyle.cushion_at` (0.5-0.9 m,
    the last sample one step of the ball, about 0.1 m, before); under control, at the kicker
    within the gap (1-4 cm) + 3 cm, the ball rolling with the robot as it gives way."""
    overshoot: ClassVar[dict[str, tuple[float, float]]] = {
        "gap": (0.0, 0.03),
        "cushion": (-0.2, 0.0),
    }
    """Style fields an imperfect demonstrator perturbs, by how much at strength 1
    (`demonstrators.imperfect`)."""

    def __init__(self, agent: str = "passer", config: SoccerConfig | None = None):
        self.config = config or SoccerConfig()
        self.reader = EgoReader(agent, self.config)
        self.tracker = BallTracker(self.config.dt)
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)
        self.style = InterceptStyle.draw(self.rng)
        self.phase = self.phases[0]
        self._phase_time = 0.0
        self.tracker.reset()

    def act(self, observation: np.ndarray) -> np.ndarray:
        view = self.reader.read(observation)
        odometry = np.array([view.velocity.real, view.velocity.imag, view.turn_rate])
        seen = None if view.ball is None else np.array([view.ball.real, view.ball.imag])
        tracked = self.tracker.update(seen, odometry)
        ball_velocity = None if tracked is None else complex(*tracked)
        velocity, turn = getattr(self, f"_{self.phase}")(view, ball_velocity)
        self._phase_time += self.config.dt
        return command(velocity, turn, 0.0, self.config)

    def _enter(self, phase: str) -> None:
        self.phase = phase
        self._phase_time = 0.0

    def _wait(self, view: EgoView, ball_velocity: complex | None):
        if self._phase_time >= self.style.start_delay:
            self._enter("intercept")
            return self._intercept(view, ball_velocity)
        return 0j, 0.0

    def _intercept(self, view: EgoView, ball_velocity: complex | None):
        if view.ball is None:
            return 0j, 2.0  # look around for the ball
        if view.ball_gap < self.style.cushion_at:
            self._enter("control")
            return self._control(view, ball_velocity)
        face = 4.0 * view.ball_bearing
        if ball_velocity is None or closing_speed(view.ball, ball_velocity) < 0.3:
            return 0j, face
        return onto_path(view.ball, ball_velocity, self.style.side_speed), face

    def _control(self, view: EgoView, ball_velocity: complex | None):
        if view.ball is None or ball_velocity is None:
            return 0j, 0.0
        s = self.style
        face = 4.0 * view.ball_bearing
        toward = view.ball / abs(view.ball)
        if (
            view.ball_gap < s.gap + 0.03
            and abs(view.ball_bearing) < 0.25
            and abs(ball_velocity - view.velocity) < 0.3
        ):
            self._enter("hold")
            return self._hold(view, ball_velocity)
        closing = closing_speed(view.ball, ball_velocity)
        if closing > 0.3:  # still coming: stay on its path and give way
            side = onto_path(view.ball, ball_velocity, s.side_speed)
            return side - toward * s.cushion * closing, face
        return toward * min(0.4, 1.5 * max(view.ball_gap - s.gap, 0.0)), face  # creep after it

    def _hold(self, view: EgoView, ball_velocity: complex | None):
        if view.ball is None:
            return 0j, 0.0
        toward = view.ball / abs(view.ball)
        forward = float(np.clip(2.0 * (view.ball_gap - self.style.gap), -0.2, 0.3))
        return toward * forward, 4.0 * view.ball_bearing
