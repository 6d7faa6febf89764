"""The observer attempting a behaviour with its options: modules, behaviours and kicks.

Each learned module is an option (Sutton, Precup & Singh 1999): it can start anywhere, follows
its greedy policy, and terminates when its goal is reached as its practice judged it (the region,
at rest where the demonstrations came to rest: `BehaviorModule.reached`), after `option_time_limit`
seconds, when its inputs become unobservable, or when it loses a ``keep`` variable it started
holding (`ModuleSpec.lost`: where its practice ended as a failure, so its policy means nothing
beyond; the ball pushed off the kicker by the approach's momentum is then approached again
rather than chased for the rest of the option's time). The kick is a primitive option at each of
`kick_powers` (the loop offers those nearest to the kicks the demonstrations showed,
`learner.act.observed_kicks`), available when the ball is within 0.3 m ahead: the robot lines
up (stops moving sideways and creeps onto the ball: its kicker's own short approach), fires,
and watches until the play ends (the environment's episode ends: ball received, in a goal or
out) or `kick_wait` seconds pass, and the attempt then ends (a kick commits). A behaviour
learned before can be an option too (`learner.act.option_set.LearnedBehavior`: its own
hierarchy's greedy policy over its own options, until its result holds). An option that ran k
decisions returns the discounted sum of its rewards (an SMDP step).

The other robots play the parts they played in the demonstrations (`partners`: the receiver
receives); the observer takes the demonstrator's place.

An option can only be chosen in its initiation set (`OptionsTask.available`): a module not
already at its goal, a behaviour whose result does not hold yet, a kick with the ball just ahead.

The state is what the observer knows of its own situation (`learner.act.option_set.OptionSet`):
every module's value (squashed by tanh) and goal flag, every behaviour option's value and result
flag, and the encoded variables of every module, behaviour result and of the result. The reward
is the *observed result reproduced* (`learner.discovery.outcome`): +1 when the attempt's final
state is in the result region in the observer's own view (the result was inferred from the
demonstrations' final states), -`step_cost` per decision. The true scenario success of the
environment is recorded for evaluation only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from learner.act.dqn import DQNConfig
from learner.act.modules import BehaviorModule
from learner.act.option_set import Evaluations, LearnedBehavior, OptionSet
from learner.act.practice import ODOMETRY
from learner.act.primitives import DECISION_REPEAT, kick_action, primitive_action
from learner.act.steering import look_past, steer_clear
from learner.discovery.spec import ModuleSpec
from learner.observe.features import relational_features
from msl_env import AGENTS, SoccerConfig, observation_layout
from msl_env.scenarios import resolve_options


@dataclass(frozen=True)
class HierarchyConfig:
    """The option set and the higher-level learner."""

    kick_powers: tuple[float, ...] = (0.3, 0.4, 0.5, 0.65, 0.8, 1.0)
    """Kick options, as fractions of the full kick speed (2.4 to 8 m/s)."""
    observed_kicks: bool = True
    """Offer only the `kick_powers` nearest to the kicks the demonstrations showed
    (`learner.act.observed_kicks`; none when they showed none); False: every one."""
    option_time_limit: float = 6.0
    """Seconds after which a module option is interrupted."""
    episode_time_limit: float = 20.0
    """Seconds after which an attempt is truncated."""
    kick_wait: float = 5.0
    """Seconds to watch the ball after a kick before the attempt ends."""
    step_cost: float = 0.001
    """Reward per decision (negative): 0.1 over a 10 s attempt (0.2 at the time limit), so it
    mostly breaks ties."""
    gamma: float = 0.995
    """Discount per decision (0.1 s; a 20 s horizon, the attempt's time limit): with a shorter
    horizon a 4 s turn to the goal was worth no more than kicking at once (docs/method.md)."""
    episodes: int = 600
    """Training attempts at most (training stops earlier at `stop_at`)."""
    hidden: tuple[int, ...] = (64, 64)
    lr: float = 1e-3
    batch_size: int = 64
    updates_per_episode: int = 8
    eps_start: float = 1.0
    eps_end: float = 0.05
    eps_fraction: float = 0.6
    tau: float = 0.02
    eval_every: int = 50
    """Training attempts between learning-curve points (0: only after the last)."""
    eval_episodes: int = 20
    """Greedy attempts per learning-curve point, each point on starts of its own."""
    stop_at: float | None = 0.9
    """Training stops before `episodes` once a learning-curve point reaches this success and
    `confirm_episodes` further attempts reach it too (None: every attempt). Lower than the
    modules' 0.95: an integrated behaviour is capped by its modules' precision (shots at
    0.85-0.95), so at 0.95 most hierarchies spent all their attempts; over six recording seeds
    0.9 cut the hierarchies' env steps by 41 % (passes) and 24 % (shots) for 3 and 1.5 points
    of success on average (docs/method.md section 7, "The hierarchy's budget")."""
    confirm_episodes: int = 100
    """Attempts of the confirmation that a curve point high enough to stop is no fluke."""
    loss_function: str = "smooth_l1"
    """TD-error loss, as for modules (`learner.act.dqn.DQNConfig.loss_function`)."""
    grad_clip: float = 10.0
    """Maximum gradient norm per update, as for modules."""
    behavior_options: float | None = 0.5
    """A behaviour learned before is an option of a later one when that one's demonstrations
    enter its result region in at least this share of them (`learner.observe.explained.
    entered_share`; None: never): where it is a part of what they do."""
    module_options: float | None = 0.5
    """A module learned for an earlier behaviour is an option of a later one when that one's
    demonstrations enter its goal in at least this share of them (None: every module; the
    behaviour's own new modules always are): a module the demonstrator did not use only widens
    what the higher level must explore. Shots entered the pass's turn in 15-27 % of them at four
    recording seeds, and their greedy hierarchy had dithered between facing the receiver and
    the goal (docs/method.md section 7, "Options from what the demonstrations used")."""

    def learner(self) -> DQNConfig:
        """The higher level's value learner: the modules' `DQNConfig` with these settings (its
        exploration is per attempt, `learner.act.hierarchy.Hierarchy.train`)."""
        return DQNConfig(
            hidden=self.hidden,
            lr=self.lr,
            batch_size=self.batch_size,
            updates_per_batch=self.updates_per_episode,
            tau=self.tau,
            loss_function=self.loss_function,
            grad_clip=self.grad_clip,
        )


_BALL = [
    observation_layout("observer").index(f"ball.{k}") for k in ("distance", "bearing", "visible")
]


class OptionsTask:
    """The observer attempting a behaviour with its options (no rendering, no gym: the higher
    level runs few, long steps, so its collection loop is written out below)."""

    def __init__(
        self,
        modules: list[BehaviorModule],
        result: ModuleSpec,
        scenario: str,
        config: HierarchyConfig,
        env_config: SoccerConfig | None = None,
        render_mode: str | None = None,
        partners: dict[str, str] | None = None,
        behaviors: Sequence[LearnedBehavior] = (),
    ):
        from demonstrators import make_policy
        from msl_env import soccer_v0

        self.partner_names = dict(partners or {})
        self.partners = {a: make_policy(name, a) for a, name in self.partner_names.items()}
        self.scenario = scenario
        self.config = config
        self.soccer = soccer_v0.parallel_env(
            scenario=scenario, config=env_config, render_mode=render_mode
        )
        self.options = OptionSet(tuple(modules), tuple(behaviors), result, config.kick_powers)
        self.n_options = len(self.options)
        self.decision_dt = self.soccer.config.dt * DECISION_REPEAT
        self.frames: list[np.ndarray] = []
        self.render_mode = render_mode
        self._own_for: np.ndarray | None = None  # the observation `_own` was computed from
        self._evaluations = Evaluations()  # what the state at `_own` is made of, so far

    def __reduce__(self):
        """Pickled as what it is built from (a fresh world on the other side: the second core's
        evaluations, `learner.act.cores`)."""
        arguments = (self.modules, self.result, self.scenario, self.config, self.soccer.config)
        return type(self), (*arguments, self.render_mode, self.partner_names, self.behaviors)

    @property
    def modules(self) -> list[BehaviorModule]:
        return list(self.options.modules)

    @property
    def result(self) -> ModuleSpec:
        return self.options.result

    @property
    def behaviors(self) -> tuple[LearnedBehavior, ...]:
        return self.options.behaviors

    @property
    def option_names(self) -> list[str]:
        return self.options.names

    def state_size(self) -> int:
        return self.options.state_size()

    # ---------------------------------------------------------------------------------- state
    def _features(self) -> np.ndarray:
        """The observer's own variables now (computed once per control step: an option's end
        reads them for the state, the initiation sets and the result; read-only)."""
        if self._own_for is not self._obs:
            relational = relational_features(self._obs[None], None, "receiver", agent="observer")
            self._own, self._own_for = np.append(relational[0], np.nan), self._obs
            self._evaluations = Evaluations()
        return self._own

    def state(self) -> np.ndarray:
        f = self._features()
        return self.options.state(f, self._kick_available(), self._evaluations)

    # ---------------------------------------------------------------------------------- reset
    def reset(self, seed: int) -> np.ndarray:
        """A scenario start with the observer where the demonstrator would start; the passer is
        absent, the `partners` play their parts (as they did in the demonstrations) and any
        other robot stands still."""
        rng = np.random.default_rng(seed)
        start = resolve_options({"scenario": self.scenario}, self.scenario, self.soccer.config, rng)
        poses = {a: tuple(start.poses[AGENTS.index(a)]) for a in AGENTS}
        poses["observer"] = poses.pop("passer")
        obs, _ = self.soccer.reset(
            seed=int(rng.integers(2**31)),
            options={
                "scenario": self.scenario,
                "poses": poses,
                "ball": tuple(start.ball[:2]),
                "absent": ["passer"],
            },
        )
        self._obs = obs["observer"]
        self._partner_obs = {a: obs[a] for a in self.partners}
        for k, policy in enumerate(self.partners.values()):
            policy.reset(seed=seed + k)
        self.elapsed = 0.0
        self.env_steps = 0
        self.success = False
        self.reached = False
        self.kicked = False
        self.frames = []
        self._record()
        return self.state()

    def _record(self) -> None:
        if self.render_mode == "rgb_array":
            self.frames.append(self.soccer.render())

    def _control(self, action: np.ndarray) -> bool:
        """One control step of the observer, its command steered clear of the robots it sees
        (`learner.act.steering`); True when the episode is over."""
        actions = {a: np.zeros(4, np.float32) for a in self.soccer.agents}
        actions["observer"] = steer_clear(action, self._obs, self.soccer.config.robot)
        for agent, policy in self.partners.items():
            actions[agent] = policy.act(self._partner_obs[agent])
        obs, _, _, _, infos = self.soccer.step(actions)
        self._obs = obs["observer"]
        self._partner_obs = {a: obs[a] for a in self.partners if a in obs}
        self.env_steps += 1
        self.elapsed += self.soccer.config.dt
        info = infos["observer"]
        self.kicked = info["kicked"]
        self.success = self.success or info["success"]
        self._record()
        return not self.soccer.agents or info["ball_out"] or info["goal"] or info["own_goal"]

    # ----------------------------------------------------------------------------------- step
    def step(self, option: int) -> tuple[np.ndarray, float, bool, bool, int]:
        """Run `option` to its end: (state, discounted reward, terminated, truncated, decisions)."""
        reward, discount, decisions, over = self._run(*self.options.kind(option))
        truncated = not over and self.elapsed >= self.config.episode_time_limit
        if over or truncated:  # the result is judged on the final state, as it was inferred
            self.reached = self._reached()
            if self.reached:
                reward += discount * 1.0
        return self.state(), reward, over, truncated, decisions

    def _run(self, kind: str, option) -> tuple[float, float, int, bool]:
        """Run one option of `kind` ("module", "behavior" or "kick"): (discounted reward, the
        discount after it, decisions, the episode is over)."""
        if kind == "module":
            return self._run_module(option)
        if kind == "behavior":
            return self._run_behavior(option)
        return self._run_kick(option)

    def _run_module(self, module: BehaviorModule) -> tuple[float, float, int, bool]:
        c = self.config
        reward, discount, decisions, over = 0.0, 1.0, 0, False
        limit = round(c.option_time_limit / self.decision_dt)
        held = module.spec.kept(self._features())
        hidden = False
        while decisions < limit and not over:
            f = self._features()
            hidden = bool(np.isnan(f[module.spec.columns]).any())
            if hidden or module.reached(f, self._obs[ODOMETRY]) or module.spec.lost(f, held):
                break
            act = primitive_action(module.act(f[None]), self.soccer.config.robot)
            for _ in range(DECISION_REPEAT):
                over = over or self._control(act)
            reward += discount * -c.step_cost
            discount *= c.gamma
            decisions += 1
        if decisions == 0 and hidden:  # what it acts on is hidden: look past the robot in the way
            return -c.step_cost, discount, 1, self._idle(look_past(self._obs))
        if decisions == 0:  # nothing to do (already at the goal): stand still one decision
            return -c.step_cost, discount, 1, self._idle()
        return reward, discount, decisions, over

    def _run_behavior(self, behavior: LearnedBehavior) -> tuple[float, float, int, bool]:
        """The behaviour's own greedy choices, each run to its end, until its result holds, the
        episode ends (a kick commits) or the attempt's time is up."""
        reward, discount, decisions, over = 0.0, 1.0, 0, False
        while not over and self.elapsed < self.config.episode_time_limit:
            f = self._features()
            if behavior.in_goal(f):
                break
            choice = behavior.choose(f, self._kick_available(), self._evaluations)
            r, d, k, over = self._run(*behavior.options.kind(choice))
            reward, discount, decisions = reward + discount * r, discount * d, decisions + k
        if decisions == 0:  # its result already holds: stand still one decision
            return -self.config.step_cost, discount, 1, self._idle()
        return reward, discount, decisions, over

    def _run_kick(self, power: float) -> tuple[float, float, int, bool]:
        c = self.config
        if not self._kick_available():
            return -c.step_cost, 1.0, 1, self._idle()  # outside its initiation set: wasted
        over = self._line_up()
        over = over or self._control(kick_action(power))
        kicked = self.kicked
        over = over or self._control(primitive_action(0, self.soccer.config.robot))
        if not kicked:
            return -c.step_cost, 1.0, 1, over
        # the ball is away: watch it until the play ends or `kick_wait` passes; a kick commits
        still = primitive_action(0, self.soccer.config.robot)
        waited = 0.0
        while not over and waited < c.kick_wait:
            over = self._control(still)
            waited += self.soccer.config.dt
        return -c.step_cost, 1.0, max(1, round(waited / self.decision_dt)), True

    def available(self) -> np.ndarray:
        """(n_options,) bool: the options whose initiation set holds the current state
        (`learner.act.option_set.OptionSet.mask`): a module unless its goal already holds (it
        would terminate at once), a behaviour unless its result holds, a kick when the ball is
        within 0.3 m ahead. At least one option is always available."""
        f = self._features()
        return self.options.mask(f, self._kick_available(), self._evaluations)

    def _kick_available(self) -> bool:
        """The kick's initiation set: the ball seen within 0.3 m ahead (within 30 degrees)."""
        d, bearing, visible = (self._obs[i] for i in _BALL)
        return visible > 0.5 and d <= 0.3 and abs(bearing) <= 0.5

    def _line_up(self, limit: float = 1.5) -> bool:
        """The kick primitive's own approach (at most `limit` s): stop sideways motion and
        turning, and creep forward without pushing (0.25 m/s while the ball is more than 3 cm
        away), strafing at most 0.1 m/s to centre the ball, until the ball sits in the kick zone
        with the robot moving straight. The kicker launches the ball with the robot's velocity
        added: a module may end while orbiting sideways at 0.6 m/s, which would send a 2.4 m/s
        pass 14 degrees off its line."""
        robot = self.soccer.config.robot
        waited, over = 0.0, False
        while not over and waited < limit:
            d, bearing, visible = (self._obs[i] for i in _BALL)
            _, vy, turn = (self._obs[i] for i in ODOMETRY)
            if visible < 0.5 or abs(bearing) > 1.2:
                break  # no ball ahead to kick
            in_zone = (
                d <= robot.kick_zone_depth - 0.02
                and abs(bearing) < robot.kick_zone_half_angle - 0.05
            )
            if in_zone and abs(vy) < 0.15 and abs(turn) < 0.3:
                break
            centre = d + robot.radius + self.soccer.config.ball.radius
            lateral = float(np.clip(centre * math.sin(bearing), -0.1, 0.1))
            forward = 0.25 if d > 0.03 else 0.0
            creep = np.array(
                [forward / robot.max_speed, lateral / robot.max_speed, 0.0, -1.0], np.float32
            )
            over = self._control(creep)
            waited += self.soccer.config.dt
        return over

    def _idle(self, command: np.ndarray | None = None) -> bool:
        """Stand still (or hold `command`) for one decision: an option that had nothing to do
        still takes time."""
        command = primitive_action(0, self.soccer.config.robot) if command is None else command
        over = False
        for _ in range(DECISION_REPEAT):
            over = over or self._control(command)
        return over

    def _reached(self) -> bool:
        return bool(self.result.in_goal(self._features()[None])[0])
