"""The observer practising one module's goal in its own body: a gymnasium env over `soccer_v0`.

The observer is the only robot that acts; the passer is absent, and the receiver stands still where
the module's variables mention it (otherwise it is absent too). Each decision holds one motion
primitive (`learner.act.primitives`) for two control steps. Observations are the module's variables
computed from the observer's *own* camera (`learner.observe.features.own_features`), encoded for a
network: an angle as the sine and cosine of its error from the goal centre (or of itself for
``any``), a distance as its error over the variable's scale, clipped to +-5; then where the
bodies those variables are about lie around the robot (`module_inputs`: a relation between two
bodies says where the goal is, not which way to move from here).

Rewards (nothing task-specific: everything derives from the spec):
- +1 and the episode ends when the goal region is reached (every ``reach`` and ``keep``
  variable within tolerance) and, for a goal the demonstrations came to rest in, the observer
  is at rest there too (`reached`);
- -1 and the episode ends when a ``keep`` variable that held at the start is lost (beyond twice
  its tolerance), the ball leaves play, or the ball is out of sight for a second;
- -0.01 per decision;
- shaping by the difference of a potential, ``phi(s') - phi(s)`` (Ng et al. 1999), with
  ``phi`` minus the seconds the body needs at least to close the goal's errors (distances at top
  speed, angles at the top turn rate): a unit-free measure of progress in the robot's own terms
  (the spec's watching-time scales weighed one variable against another arbitrarily). It is
  applied undiscounted: the discounted form ``gamma * phi(s') - phi(s)`` pays
  ``(1 - gamma) * shaping * goal_distance`` per decision for standing still far from the goal,
  which a learner exploits. The difference pays progress only; it sums to
  ``phi(end) - phi(start)`` over any attempt, so it cannot create reward loops (both choices
  measured: docs/method.md, section 7).
The episode is truncated after `time_limit` seconds.

Start states come from two sources (`PracticeConfig.observed_share`): random placements of the
observer around the ball within the module's initiation set (``keep`` variables held), and
configurations like those at the starts of the observed segments
that reached the goal (`ModuleSpec.provenance["starts"]`, demonstrator-centric variables): the
observer is put relative to the ball and the receiver as the demonstrator was.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import ClassVar

import gymnasium
import numpy as np
from gymnasium import spaces

from learner.act.primitives import DECISION_REPEAT, PRIMITIVE_NAMES, primitive_action
from learner.act.steering import steer_clear
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.observe.features import ANGULAR, BODIES, FEATURES, RELATION, relational_features
from msl_env import RobotConfig, SoccerConfig, observation_layout

_FIELD_X, _FIELD_Y = 7.0, 4.5  # where practice balls are placed (inside the 18 x 12 m lines)
ODOMETRY = [
    observation_layout("observer").index(f"odometry.{k}") for k in ("vx", "vy", "turn_rate")
]
"""Columns of the observer's own body-frame velocity (vx, vy, turn rate) in its observation."""


@dataclass(frozen=True)
class PracticeConfig:
    """How practice episodes start, pay and end."""

    time_limit: float = 8.0
    """Seconds before an attempt is truncated (and counted as a failure in evaluations)."""
    step_cost: float = 0.01
    """Reward per decision (negative)."""
    shaping: float = 2.0
    """Shaping reward per second of estimated time-to-goal saved; 0 switches it off."""
    gamma: float = 0.98
    """Discount per decision of the value learner (a 5 s horizon at 10 decisions per second)."""
    observed_share: float = 0.5
    """Share of episodes started like an observed segment (when the spec carries starts)."""
    start_distance: tuple[float, float] = (0.3, 4.0)
    """Range of the observer's surface distance to the ball in random starts, m."""
    lost_sight: float = 1.0
    """Seconds without seeing the ball that end an attempt as a failure."""
    narrow_below: float | None = 0.9
    """A trained module whose success from random starts is below this is trained once more
    without the variables that joined its goal from outside its space and that most of its
    failures left unmet (`learner.act.narrowing`); the better of the two is kept (None:
    never)."""

    def __post_init__(self) -> None:
        if not (self.time_limit > 0 and 0 < self.gamma <= 1 and 0 <= self.observed_share <= 1):
            raise ValueError("time_limit must be > 0, gamma in (0, 1], observed_share in [0, 1]")
        if self.narrow_below is not None and not 0 < self.narrow_below <= 1:
            raise ValueError(f"narrow_below must be in (0, 1] or None, got {self.narrow_below}")


def potential(
    spec: ModuleSpec, features: np.ndarray, robot: RobotConfig, shaping: float
) -> np.ndarray:
    """(T,) phi: minus `shaping` times the seconds the body needs at least to close the goal's
    errors (each distance beyond tolerance at top speed, each angle at the top turn rate);
    unobserved variables count 0."""
    g = spec.goal
    e = spec.errors(features)[:, g.has_goal]
    rate = np.where(g.angular[g.has_goal], robot.max_turn_rate, robot.max_speed)
    excess = _nan_to_zero(np.maximum(np.abs(e) - g.tolerance[g.has_goal], 0.0) / rate)
    seconds = np.zeros(len(e))
    for k in range(excess.shape[1]):  # summed in the variables' order, as one would by hand
        seconds += excess[:, k]
    return -shaping * seconds


def _nan_to_zero(x: np.ndarray) -> np.ndarray:
    """`x` (a fresh array, changed in place) with NaN as 0: what ``np.nan_to_num(x, nan=0.0)``
    gives for the finite-or-NaN values features make, at a fraction of its cost on the one-row
    arrays of every decision."""
    x[np.isnan(x)] = 0.0
    return x


def needs_receiver(spec: ModuleSpec) -> bool:
    return any("receiver" in v.name for v in spec.variables)


def encode(spec: ModuleSpec, features: np.ndarray) -> np.ndarray:
    """(T, n_inputs) network inputs of the spec's variables from (T, F) features (NaN -> 0):
    first the coarse part, per variable (sin, cos) of an angle's error or a distance's error
    over its scale clipped to +-5; then a fine part, ``tanh(error / (2 * tolerance))`` of each
    variable with a goal, which resolves the goal's edge (a held ball 0.05 m off is 0.02 of a
    2.4 m scale, 0.43 of a 0.06 m tolerance)."""
    g = spec.goal
    e = spec.errors(features)
    parts = np.concatenate(
        [np.sin(e), np.cos(e), np.clip(e / g.scale, -5.0, 5.0), np.tanh(e / (2.0 * g.tolerance))],
        axis=1,
    )
    return _nan_to_zero(parts[:, _encoding_order(spec.variables)]).astype(np.float32)


@functools.lru_cache(maxsize=256)
def _encoding_order(variables: tuple[VariableGoal, ...]) -> np.ndarray:
    """Which columns of ``[sin e, cos e, clipped e / scale, tanh(e / 2 tol)]`` (each (T, V))
    `encode` returns, in its order: per variable (sin, cos) of an angle or the clipped
    distance, then the fine part of each variable with a goal."""
    n = len(variables)
    coarse, fine = [], []
    for k, v in enumerate(variables):
        coarse += [k, n + k] if v.name in ANGULAR else [2 * n + k]
        if not v.arbitrary:
            fine.append(3 * n + k)
    return np.array(coarse + fine, dtype=int)


def input_size(spec: ModuleSpec) -> int:
    return sum((2 if v.name in ANGULAR else 1) + (not v.arbitrary) for v in spec.variables)


def _about(name: str) -> list[str]:
    """The bodies feature `name` is about: its own (``goal_angle``: the goal), both of a
    relation (``ball_goal_angle``: the ball and the goal), none for anything else."""
    stem = name.rsplit("_", 1)[0]
    if stem in BODIES:
        return [stem]
    other = stem.removeprefix(RELATION)
    return ["ball", other] if other != stem and other in BODIES else []


def context_columns(spec: ModuleSpec) -> tuple[int, ...]:
    """Feature columns of the bearing and distance of every body the spec's variables are
    about, where they are not variables of the spec: the angle between the ball and the own
    goal says where the robot must get to, not which way to move from here, which depends on
    where the ball lies around the robot (a module on that angle alone, given nothing else,
    reached its goal from 21 of 100 starts)."""
    return _context_columns(tuple(v.name for v in spec.variables))


@functools.lru_cache(maxsize=256)
def _context_columns(variables: tuple[str, ...]) -> tuple[int, ...]:
    """`context_columns` of a spec with these variable names, computed once per spec: the
    practice env and the hierarchy ask for it at every decision."""
    names: list[str] = []
    for variable in variables:
        for body in _about(variable):
            names += [
                n
                for n in (f"{body}_angle", f"{body}_distance")
                if n not in variables and n not in names
            ]
    return tuple(FEATURES.index(n) for n in names)


def module_inputs(spec: ModuleSpec, features: np.ndarray) -> np.ndarray:
    """(T, module_input_size) a module policy's inputs: its variables (`encode`), then where
    the bodies they are about lie (`context_columns`): a bearing as its sine and cosine, a
    distance as log(1 + d), unseen as 0."""
    f = np.atleast_2d(np.asarray(features, dtype=float))
    context = []
    for col in context_columns(spec):
        x = f[:, col]
        if FEATURES[col] in ANGULAR:
            context += [np.sin(x), np.cos(x)]
        else:
            context.append(np.log1p(np.maximum(x, 0.0)))
    if not context:
        return encode(spec, f)
    extra = _nan_to_zero(np.stack(context, axis=1)).astype(np.float32)
    return np.concatenate([encode(spec, f), extra], axis=1)


def rest_speed(spec: ModuleSpec) -> float | None:
    """The translation speed (m/s) below which `spec`'s goal counts as reached, where the
    demonstrations came to rest in it (``provenance["rest_speed"]``,
    `learner.discovery.resting`); None: entering the goal is enough."""
    speed = spec.provenance.get("rest_speed")
    if speed is not None and (
        isinstance(speed, bool) or not isinstance(speed, (int, float)) or not speed > 0
    ):
        raise ValueError(
            f"spec {spec.name!r}: provenance rest_speed must be a speed > 0 (m/s) or None, "
            f"got {speed!r}"
        )
    return speed


def reached(spec: ModuleSpec, features: np.ndarray, odometry: np.ndarray) -> bool:
    """Whether the observer, with its own (F,) `features` and body-frame `odometry` (vx, vy,
    turn rate), has reached `spec`'s goal: inside the region and, for a goal to come to rest
    in (`rest_speed`), translating slower than that."""
    if not spec.in_goal(features[None])[0]:
        return False
    limit = rest_speed(spec)
    return limit is None or math.hypot(odometry[0], odometry[1]) <= limit


def module_input_size(spec: ModuleSpec) -> int:
    return input_size(spec) + sum(
        2 if FEATURES[col] in ANGULAR else 1 for col in context_columns(spec)
    )


class PracticeEnv(gymnasium.Env):
    """One module's practice ground (see the module docstring)."""

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        spec: ModuleSpec,
        config: PracticeConfig | None = None,
        env_config: SoccerConfig | None = None,
        render_mode: str | None = None,
    ):
        from msl_env import soccer_v0

        self.module_spec = spec
        self.config = config or PracticeConfig()
        self.soccer = soccer_v0.parallel_env(
            scenario="free", config=env_config, render_mode=render_mode
        )
        self.render_mode = render_mode
        self.dt = self.soccer.config.dt * DECISION_REPEAT
        self.max_decisions = max(1, round(self.config.time_limit / self.dt))
        self.action_space = spaces.Discrete(len(PRIMITIVE_NAMES))
        self.observation_space = spaces.Box(
            -5.0, 5.0, shape=(module_input_size(spec),), dtype=np.float32
        )
        self._starts = np.asarray(spec.provenance.get("starts", []), dtype=float).reshape(
            -1, len(FEATURES)
        )
        placed_by = [FEATURES.index("ball_distance"), FEATURES.index("ball_angle")]
        unplaceable = np.flatnonzero(~np.isfinite(self._starts[:, placed_by]).all(axis=1))
        if unplaceable.size:
            raise ValueError(
                f"spec {spec.name!r}: observed start {int(unplaceable[0])} has no finite "
                f"ball_distance/ball_angle ({self._starts[unplaceable[0], placed_by].tolist()})"
            )
        self._absent = ["passer"] if needs_receiver(spec) else ["passer", "receiver"]
        rest_speed(spec)  # a bad value names itself now, not at the first success

    # -------------------------------------------------------------------------------- starts
    def _random_start(self, rng: np.random.Generator) -> dict:
        """A random placement of the observer around the ball (and of the receiver), inside the
        module's initiation set: a ``keep`` variable of the ball or the receiver is drawn within
        its tolerance (the demonstrations held it all along, so the module starts with it held),
        every other one uniformly over its documented range."""
        lo, hi = self.config.start_distance
        draws = {
            "ball_distance": (lo, hi),
            "ball_angle": (-math.pi, math.pi),
            "receiver_distance": (2.5, 5.5),
            "receiver_angle": (-math.pi, math.pi),
        }
        for v in self.module_spec.variables:
            if v.role == "keep" and v.name in draws:
                draws[v.name] = (v.centre - v.tolerance, v.centre + v.tolerance)
        return self._place({n: rng.uniform(a, b) for n, (a, b) in draws.items()}, rng)

    def _observed_start(self, rng: np.random.Generator) -> dict:
        """Place the observer as the demonstrator was at the start of an observed segment."""
        f = self._starts[rng.integers(len(self._starts))]
        start = {n: f[i] for i, n in enumerate(FEATURES)}
        if not (np.isfinite(start["receiver_distance"]) and np.isfinite(start["receiver_angle"])):
            start["receiver_distance"], start["receiver_angle"] = (
                rng.uniform(2.5, 5.5),
                rng.uniform(-math.pi, math.pi),
            )
        return self._place(start, rng)

    def _place(self, get: dict[str, float], rng: np.random.Generator) -> dict:
        """Ball at a random spot; observer at `ball_distance` from it with the ball at bearing
        `ball_angle`; receiver at `receiver_distance` and `receiver_angle`, facing the ball."""
        robot, ball_r = self.soccer.config.robot.radius, self.soccer.config.ball.radius
        ball = rng.uniform([-_FIELD_X, -_FIELD_Y], [_FIELD_X, _FIELD_Y])
        side = rng.uniform(-math.pi, math.pi)  # direction from the ball to the observer
        distance = max(get["ball_distance"], 0.005) + robot + ball_r
        observer = ball + distance * np.array([math.cos(side), math.sin(side)])
        heading = side + math.pi - get["ball_angle"]
        poses = {"observer": (*observer, heading)}
        if "receiver" not in self._absent:
            d = max(get["receiver_distance"], 0.5) + 2 * robot
            a = heading + get["receiver_angle"]
            receiver = observer + d * np.array([math.cos(a), math.sin(a)])
            facing = math.atan2(ball[1] - receiver[1], ball[0] - receiver[0])
            poses["receiver"] = (*receiver, facing)
        return {"ball": tuple(ball), "poses": poses}

    def _inside(self, start: dict) -> bool:
        f = self.soccer.config.field
        points = [start["ball"], *[p[:2] for p in start["poses"].values()]]
        return all(
            abs(x) <= f.half_length + 0.4 and abs(y) <= f.half_width + 0.4 for x, y in points
        )

    # ----------------------------------------------------------------------------------- gym
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        source = (options or {}).get("start")
        for _ in range(1000):
            observed = len(self._starts) > 0 and (
                source == "observed"
                or (source is None and rng.random() < self.config.observed_share)
            )
            start = self._observed_start(rng) if observed else self._random_start(rng)
            if self._inside(start):
                break
        obs, _ = self.soccer.reset(
            seed=int(rng.integers(2**31)),
            options={"ball": start["ball"], "poses": start["poses"], "absent": self._absent},
        )
        self._obs = obs["observer"]
        self._features = self._own(self._obs)
        self._decisions = 0
        self._unseen = 0
        self._kept = self.module_spec.kept(self._features)
        self._phi = self.potential(self._features)
        return module_inputs(self.module_spec, self._features)[0], {
            "success": False,
            "observed_start": observed,
        }

    def _own(self, obs: np.ndarray) -> np.ndarray:
        relational = relational_features(obs[None], None, "receiver", agent="observer")[0]
        return np.append(relational, np.nan)  # ball speed is not a practice input

    def step(self, action):
        robot = self.soccer.config.robot
        act = primitive_action(int(action), robot)
        ended = False
        for _ in range(DECISION_REPEAT):
            steered = steer_clear(act, self._obs, robot)
            obs, _, _, _, infos = self.soccer.step(
                {a: steered if a == "observer" else np.zeros(4) for a in self.soccer.agents}
            )
            self._obs = obs["observer"]
            if (
                infos["observer"]["ball_out"]
                or infos["observer"]["goal"]
                or infos["observer"]["own_goal"]
                or not self.soccer.agents
            ):
                ended = True
                break
        self._features = self._own(self._obs)
        self._decisions += 1
        self._unseen = self._unseen + 1 if np.isnan(self._features[0]) else 0
        success = reached(self.module_spec, self._features, self._obs[ODOMETRY])
        failed = (
            ended
            or self._unseen * self.dt >= self.config.lost_sight
            or self.module_spec.lost(self._features, self._kept)
        )
        reward = -self.config.step_cost + self._shaping()
        if success:
            reward += 1.0
        elif failed:
            reward -= 1.0
        truncated = not (success or failed) and self._decisions >= self.max_decisions
        return (
            module_inputs(self.module_spec, self._features)[0],
            float(reward),
            success or failed,
            truncated,
            {"success": success},
        )

    @property
    def features(self) -> np.ndarray:
        """The observer's own variables after the last reset or step."""
        return self._features.copy()

    def potential(self, features: np.ndarray) -> float:
        """phi of one feature vector (see `potential`)."""
        return float(
            potential(
                self.module_spec, features[None], self.soccer.config.robot, self.config.shaping
            )[0]
        )

    def _shaping(self) -> float:
        """phi(s') - phi(s) for the step just taken (phi(s) kept from the step before)."""
        before, self._phi = self._phi, self.potential(self._features)
        return self._phi - before

    def render(self):
        return self.soccer.render()

    def close(self):
        self.soccer.close()
