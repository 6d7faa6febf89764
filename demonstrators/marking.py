"""The mark behaviour: stand between the ball and the own goal, facing the ball.

`MarkPolicy` (phases ``wait, position, hold``):

- **Wait**: stand still for a moment (as on a start signal).
- **Position**: drive to the marking spot, `MarkStyle.distance` from the ball (surface to
  surface) on the line from the ball to the centre of the own goal mouth, braking to stop
  there; keep the initial heading until `demonstrators.kicking.TURN_IN` from the spot, then turn
  to face the ball (as the approach does). Ends at the spot (within 5 cm), the ball within
  0.1 rad of the heading, the robot slower than 0.3 m/s.
- **Hold**: stay on the spot, facing the ball.

Every episode draws its own `MarkStyle`.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from demonstrators.ego import EgoReader, EgoView, command
from demonstrators.kicking import TURN_IN
from demonstrators.subgoals import SubGoal
from msl_env import SoccerConfig
from msl_env.geometry import wrap_float


@dataclass(frozen=True)
class MarkStyle:
    """One episode's way of marking, drawn uniformly from the ranges in `draw`."""

    start_delay: float
    distance: float
    speed: float
    braking: float
    arrive: float

    @classmethod
    def draw(cls, rng: np.random.Generator) -> MarkStyle:
        return cls(
            start_delay=rng.uniform(0.5, 1.0),  # s standing still
            distance=rng.uniform(1.5, 2.0),  # m from the ball, surface to surface
            speed=rng.uniform(1.2, 2.0),  # m/s
            braking=rng.uniform(1.2, 1.8),  # m/s^2 planned deceleration
            arrive=rng.uniform(0.03, 0.05),  # m from the spot that counts as there
        )


class MarkPolicy:
    """Take the marking spot between the ball and the own goal and hold it."""

    phases: tuple[str, ...] = ("wait", "position", "hold")
    subgoals: tuple[SubGoal, ...] = (
        SubGoal(
            "position",
            {
                "ball_distance": (1.75, 0.35),
                "ball_angle": (0.0, 0.15),
                "ball_own_goal_angle": (math.pi, 0.15),
            },
        ),
    )
    overshoot: ClassVar[dict[str, tuple[float, float]]] = {
        "arrive": (0.0, 0.1),
        "distance": (-0.15, 0.15),
    }
    """Style fields an imperfect demonstrator perturbs, by how much at strength 1
    (`demonstrators.imperfect`): it stops less precisely, nearer or farther."""

    def __init__(self, agent: str = "passer", config: SoccerConfig | None = None):
        self.config = config or SoccerConfig()
        self.reader = EgoReader(agent, self.config)
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)
        self.style = MarkStyle.draw(self.rng)
        self.phase = self.phases[0]
        self._phase_time = 0.0
        self._start_bearing: float | None = None

    def act(self, observation: np.ndarray) -> np.ndarray:
        view = self.reader.read(observation)
        velocity, turn = getattr(self, f"_{self.phase}")(view)
        self._phase_time += self.config.dt
        return command(velocity, turn, 0.0, self.config)

    def spot(self, view: EgoView) -> complex | None:
        """The marking spot (the robot's centre there) in the body frame."""
        goal = view.goals.get("own_goal")
        if view.ball is None or goal is None:
            return None
        reach = self.style.distance + self.config.robot.radius + self.config.ball.radius
        return view.ball + reach * (goal - view.ball) / abs(goal - view.ball)

    def _wait(self, view: EgoView):
        if self._phase_time >= self.style.start_delay:
            self.phase, self._phase_time = "position", 0.0
            return self._position(view)
        return 0j, 0.0

    def _position(self, view: EgoView):
        spot = self.spot(view)
        if spot is None:
            return 0j, 2.0  # look around for the ball
        if self._start_bearing is None:
            self._start_bearing = view.ball_bearing
        s = self.style
        remaining = abs(spot)
        if remaining < s.arrive and abs(view.ball_bearing) < 0.1 and abs(view.velocity) < 0.3:
            self.phase, self._phase_time = "hold", 0.0
            return self._hold(view)
        speed = min(s.speed, math.sqrt(2.0 * s.braking * remaining), 3.0 * remaining)
        allowed = self._start_bearing * min(1.0, remaining / TURN_IN)
        return cmath.rect(speed, cmath.phase(spot)), 4.0 * wrap_float(view.ball_bearing - allowed)

    def _hold(self, view: EgoView):
        spot = self.spot(view)
        if spot is None:
            return 0j, 0.0
        correction = cmath.rect(min(0.3, 2.0 * abs(spot)), cmath.phase(spot))
        return correction, 4.0 * view.ball_bearing
