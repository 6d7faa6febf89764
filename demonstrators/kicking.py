"""Scripted passes and shots: approach the ball, turn around it, (dribble,) kick.

Both behaviours share one controller, `BallToTarget`, and differ only in where the ball should go
and how hard it is kicked:

- `PassPolicy` (phases ``wait, approach, turn, dribble, kick, after``): the target is the
  receiver; the kick speed is chosen so the ball arrives at the receiver at a gentle speed, from
  the rolling deceleration of the ball.
- `ShootPolicy` (phases ``wait, approach, turn, kick, after``): the target is a point inside the
  opponent goal mouth, offset from the centre (never the centre every time); kicked hard.

The controller acts on the agent's own noisy observation only. Each phase's handler hands on
to the next phase of `phases` when it is done, so a behaviour with other phases (avoid, clear)
reuses the approach and the turn by listing them. The sub-goals it declares
(`demonstrators.subgoals`): the approach ends at the ball (`APPROACH_END`), the turn with the
target lined up (`turned_to`).

- **Wait**: stand still for a moment, as a demonstration starts on a signal (so the observer
  sees the start of the motion).
- **Approach**: drive to the ball along a path that curves (random curvature) and straightens
  near the ball, decelerating to stop a few centimetres from it; keep the initial heading until
  `TURN_IN` (0.6 m) from the ball, then turn towards it so as to face it squarely on arrival (as
  the paper's demonstrators must have: its Table I makes "angle to ball 0" part of the approach's
  goal, so the angle changed on the way in).
- **Turn**: orbit the ball at that gap, keeping it at the kicker, until the target lines up
  behind the ball (the angle between ball and target directions is within a tolerance).
- **Dribble**: push the ball briefly towards the target.
- **Kick**: fire as soon as the ball sits in the kick zone and the target is straight ahead.
- **After**: stop and watch the ball.

Every episode draws its own style (documented ranges in `Style`) so 41 demonstrations are 41
different trajectories: approach speed, curvature and braking, stopping gap, orbit speed,
alignment tolerance, dribble speed and duration, arrival speed (pass) or aim and power (shot).
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from demonstrators.ego import EgoReader, EgoView, command
from demonstrators.subgoals import SubGoal
from msl_env import SoccerConfig
from msl_env.geometry import wrap_angle

TURN_IN = 0.6
"""Distance (m) from the ball at which the approach starts turning to face it."""

APPROACH_END = SubGoal("approach", {"ball_distance": (0.065, 0.055), "ball_angle": (0.0, 0.17)})
"""At the ball: the approach stops when its own view puts the ball within `Style.gap` (3-7 cm)
+ 3 cm and 0.12 rad; its last sample is one step (up to 2 cm, a few hundredths of a rad) before
that, and the camera errs by about a centimetre."""


def turned_to(variable: str, tolerance: float, value: float = 0.0) -> SubGoal:
    """The end of a turn around the ball that brings `variable` (a ``ball_X_angle``) to
    `value`: the ball still at the kicker (the orbit keeps `Style.gap`; the approach's 0.12 rad
    bearing rule no longer holds while orbiting)."""
    return SubGoal(
        "turn",
        {
            variable: (value, tolerance),
            "ball_distance": (0.055, 0.05),
            "ball_angle": (0.0, 0.25),
        },
    )


@dataclass(frozen=True)
class Style:
    """One episode's way of playing, drawn uniformly from the ranges in `draw`."""

    start_delay: float
    approach_speed: float
    curvature: float
    braking: float
    gap: float
    orbit_speed: float
    tolerance: float
    dribble_speed: float
    dribble_time: float
    arrival_speed: float
    aim: float
    power: float

    @classmethod
    def draw(cls, rng: np.random.Generator) -> Style:
        return cls(
            start_delay=rng.uniform(0.5, 1.0),  # s standing still before the play starts
            approach_speed=rng.uniform(1.2, 2.0),  # m/s
            curvature=rng.uniform(-0.7, 0.7),  # rad of initial heading offset
            braking=rng.uniform(1.2, 1.8),  # m/s^2 planned deceleration
            gap=rng.uniform(0.03, 0.07),  # m stopping gap to the ball
            orbit_speed=rng.uniform(0.6, 1.0),  # m/s tangential speed while turning
            tolerance=rng.uniform(0.03, 0.06),  # rad alignment tolerance
            dribble_speed=rng.uniform(0.3, 0.6),  # m/s
            dribble_time=rng.uniform(0.4, 0.9),  # s
            arrival_speed=rng.uniform(0.6, 1.2),  # m/s at the receiver (pass)
            aim=rng.uniform(-0.5, 0.5),  # m from the goal centre along the goal line (shot)
            power=rng.uniform(0.75, 1.0),  # fraction of the maximum kick speed (shot)
        )


class BallToTarget:
    """Approach, turn around the ball until the target lines up, optionally dribble, kick."""

    phases: tuple[str, ...] = ("wait", "approach", "turn", "dribble", "kick", "after")
    """In order: each phase's handler `_<phase>` hands on to the next one when it is done."""
    subgoals: tuple[SubGoal, ...] = (APPROACH_END,)
    overshoot: ClassVar[dict[str, tuple[float, float]]] = {
        "gap": (-0.02, 0.02),
        "tolerance": (0.0, 0.03),
    }
    """Style fields an imperfect demonstrator perturbs, by how much at strength 1
    (`demonstrators.imperfect`): it stops at another gap and accepts a rougher alignment."""

    def __init__(self, agent: str = "passer", config: SoccerConfig | None = None):
        self.config = config or SoccerConfig()
        self.reader = EgoReader(agent, self.config)
        self.dt = self.config.dt
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)
        self.style = Style.draw(self.rng)
        self.phase = self.phases[0]
        self._phase_time = 0.0
        self._aligned_steps = 0
        self._start_gap: float | None = None
        self._start_bearing = 0.0
        self._kick_fired = False

    # --------------------------------------------------------------- what differs per behaviour
    def target(self, view: EgoView) -> complex | None:
        raise NotImplementedError

    def kick_power(self, view: EgoView, target: complex) -> float:
        raise NotImplementedError

    # --------------------------------------------------------------------------------- control
    def act(self, observation: np.ndarray) -> np.ndarray:
        view = self.reader.read(observation)
        velocity, turn, kick = self._handle(view)
        self._phase_time += self.dt
        return command(velocity, turn, kick, self.config)

    def _handle(self, view: EgoView):
        """(velocity, turn rate, kick) of the current phase's handler, `_<phase>`."""
        return getattr(self, f"_{self.phase}")(view)

    def _enter(self, phase: str) -> None:
        self.phase = phase
        self._phase_time = 0.0
        self._aligned_steps = 0

    def _advance(self, view: EgoView):
        """Enter the phase after the current one (in `phases`) and act in it."""
        self._enter(self.phases[self.phases.index(self.phase) + 1])
        return self._handle(view)

    def _face_ball(self, view: EgoView) -> float:
        return 4.0 * view.ball_bearing

    def _wait(self, view: EgoView):
        if self._phase_time >= self.style.start_delay:
            return self._advance(view)
        return 0j, 0.0, 0.0

    def _approach(self, view: EgoView):
        if view.ball is None:
            return 0j, 2.0, 0.0  # look around for the ball
        s = self.style
        remaining = view.ball_gap - s.gap
        if self._start_gap is None:
            self._start_gap = max(view.ball_gap, 0.5)
            self._start_bearing = view.ball_bearing
        if remaining < 0.03 and abs(view.ball_bearing) < 0.12 and abs(view.velocity) < 0.35:
            return self._advance(view)
        progress = min(1.0, max(remaining, 0.0) / self._start_gap)  # 1 at the start, 0 at the ball
        speed = min(s.approach_speed, math.sqrt(2.0 * s.braking * max(remaining, 0.0)))
        velocity = cmath.rect(speed, view.ball_bearing + s.curvature * progress)
        # keep the initial heading until `TURN_IN` m from the ball, then turn to face it
        allowed = self._start_bearing * min(1.0, max(remaining, 0.0) / TURN_IN)
        return velocity, 3.0 * (view.ball_bearing - allowed), 0.0

    def _misalignment(self, view: EgoView) -> float | None:
        target = self.target(view)
        if target is None or view.ball is None:
            return None
        return float(wrap_angle(cmath.phase(target) - view.ball_bearing))

    def _turn(self, view: EgoView):
        delta = self._misalignment(view)
        if delta is None:
            return 0j, self._face_ball(view) if view.ball is not None else 2.0, 0.0
        s = self.style
        if view.ball_gap - s.gap > 0.25:
            self._enter("approach")  # the ball got away: approach again
            self._start_gap = None
            return self._approach(view)
        self._aligned_steps = self._aligned_steps + 1 if abs(delta) < s.tolerance else 0
        if self._aligned_steps >= 2:
            return self._advance(view)
        # circle the ball at the gap, keeping it at the kicker
        tangential = min(s.orbit_speed, 0.3 + 2.0 * abs(delta)) * (-1.0 if delta > 0 else 1.0)
        radial = 2.0 * (view.ball_gap - s.gap)
        velocity = cmath.rect(1.0, view.ball_bearing) * complex(radial, tangential)
        turn = -tangential / abs(view.ball) + self._face_ball(view)
        return velocity, turn, 0.0

    def _dribble(self, view: EgoView):
        delta = self._misalignment(view)
        if delta is None:
            return 0j, 0.0, 0.0
        s = self.style
        if self._phase_time >= s.dribble_time:
            return self._advance(view)
        velocity = complex(s.dribble_speed, -1.5 * delta)
        return velocity, self._face_ball(view) + 2.0 * delta, 0.0

    def _kick(self, view: EgoView):
        if self._kick_fired:
            return self._advance(view)
        delta = self._misalignment(view)
        if delta is None:
            return 0j, 0.0, 0.0
        r = self.config.robot
        in_zone = (
            view.ball_gap <= r.kick_zone_depth - 0.02
            and abs(view.ball_bearing) < r.kick_zone_half_angle - 0.1
        )
        target = self.target(view)
        if in_zone and view.kick_ready and abs(cmath.phase(target)) < self.kick_tolerance(target):
            self._kick_fired = True  # the label of this step stays "kick"; "after" follows
            return 0j, 0.0, self.kick_power(view, target)
        if view.ball_gap - self.style.gap > 0.25:
            self._enter("approach")
            return self._approach(view)
        # creep onto the ball while keeping the target straight ahead
        velocity = complex(0.25, -1.5 * delta)
        return velocity, 3.0 * cmath.phase(target), 0.0

    def kick_tolerance(self, target: complex) -> float:
        """Largest heading error (rad) at which the kick fires."""
        return self.style.tolerance + 0.02

    def _after(self, view: EgoView):
        return 0j, (2.0 * view.ball_bearing if view.ball is not None else 0.0), 0.0


class PassPolicy(BallToTarget):
    """Pass to the receiver; the ball should arrive at `Style.arrival_speed`."""

    subgoals = (APPROACH_END, turned_to("ball_receiver_angle", 0.08))
    """The turn stops within `Style.tolerance` (0.03-0.06 rad) in its own view."""

    def __init__(
        self, agent: str = "passer", config: SoccerConfig | None = None, receiver: str = "receiver"
    ):
        self.receiver = receiver
        super().__init__(agent, config)

    def target(self, view: EgoView) -> complex | None:
        return view.robots.get(self.receiver)

    def kick_power(self, view: EgoView, target: complex) -> float:
        c = self.config
        travel = max(abs(target - view.ball) - c.robot.radius - c.ball.radius, 0.0)
        speed = math.sqrt(self.style.arrival_speed**2 + 2.0 * c.ball.rolling_deceleration * travel)
        return min(speed / c.robot.max_kick_speed, 1.0)


class ShootPolicy(BallToTarget):
    """Shoot into the opponent goal, aiming `Style.aim` metres off the centre of the mouth."""

    phases = ("wait", "approach", "turn", "kick", "after")
    subgoals = (APPROACH_END, turned_to("ball_goal_angle", 0.16))
    """The turn lines up the aim, up to 0.5 m off the goal's centre (0.14 rad from 3.5 m), within
    `Style.tolerance`."""

    def target(self, view: EgoView) -> complex | None:
        goal, own = view.goals.get("opponent_goal"), view.goals.get("own_goal")
        if goal is None or own is None:
            return goal
        along_line = (goal - own) / abs(goal - own) * 1j  # the goal line's direction
        return goal + self.style.aim * along_line

    def kick_power(self, view: EgoView, target: complex) -> float:
        return self.style.power

    def kick_tolerance(self, target: complex) -> float:
        """No wider than the angle at which the ball still passes inside the post on the aim's
        side (an 8 m shot 0.08 rad off lands 0.64 m wide of its aim)."""
        f, b = self.config.field, self.config.ball
        margin = f.goal_width / 2 - b.radius - f.post_radius - abs(self.style.aim)
        return min(super().kick_tolerance(target), max(margin, 0.05) / max(abs(target), 1.0))
