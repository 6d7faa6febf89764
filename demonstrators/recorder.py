"""Run demonstrations in `soccer_v0` and record what the observer saw (plus ground truth).

`record("pass", episodes=41, seed=0)` plays 41 passes with the scripted passer, receiver and
watching observer and returns a `DemonstrationSet`. Every episode's environment seed and policy
seeds derive from `seed` through `numpy.random.SeedSequence`, so the same arguments always give
the same data set, and any episode can be replayed alone from its stored seeds.

A `Director` (a person at the keyboard, `demonstrators.keyboard`) may decide when each episode
starts and whether it is kept: an episode it discards is dropped and the next one starts from the
next seed, so the stored seeds still replay every kept episode. Without one, every episode starts
at once and runs until the env ends it.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Mapping
from typing import Protocol

import numpy as np

from demonstrators.dataset import DemonstrationSet
from demonstrators.imperfect import Imperfect
from demonstrators.policy import UNKNOWN_PHASE, Policy, make_policy
from msl_env import AGENTS, SoccerConfig, observation_layout, state_layout
from msl_env.events import EVENT_NAMES
from msl_env.scenarios import SCENARIOS

DEFAULT_CAST: dict[str, dict[str, str]] = {
    "pass": {"passer": "pass", "receiver": "receive", "observer": "watch"},
    "shoot": {"passer": "shoot", "receiver": "idle", "observer": "watch"},
    "receive": {"passer": "intercept", "receiver": "idle", "observer": "watch"},
    "avoid": {"passer": "avoid", "receiver": "idle", "observer": "watch"},
    "mark": {"passer": "mark", "receiver": "idle", "observer": "watch"},
    "clear": {"passer": "clear", "receiver": "idle", "observer": "watch"},
}
"""Which registered policy plays each agent, per behaviour."""
STYLES: tuple[str, ...] = ("scripted", "imperfect")
"""How the demonstrator acts: as scripted, or imperfectly (`demonstrators.imperfect`)."""


class Verdict(enum.Enum):
    """What a `Director` says before each step of an episode."""

    PLAY = "play"
    """go on"""
    KEEP = "keep"
    """end the episode here and keep it"""
    DISCARD = "discard"
    """drop the episode; the next one starts from the next seed"""
    QUIT = "quit"
    """drop the episode and stop recording (the episodes kept so far are the set)"""


class Director(Protocol):
    """Decides when each episode starts and ends (a person at the keyboard)."""

    def ready(self, env, index: int) -> bool:
        """Called after the reset of the episode that would be kept as number `index`; True
        plays it, False stops recording."""

    def verdict(self) -> Verdict:
        """Called before every step of the episode."""


def default_cast(behavior: str) -> dict[str, str]:
    """The policies that act out `behavior`; unknown behaviours get idle partners and a watcher."""
    return dict(DEFAULT_CAST.get(behavior, {"receiver": "idle", "observer": "watch"}))


def record(
    behavior: str,
    episodes: int = 41,
    seed: int = 0,
    demonstrator: str | Policy | None = None,
    cast: Mapping[str, str] | None = None,
    scenario: str | None = None,
    config: SoccerConfig | None = None,
    max_cycles: int | None = None,
    on_episode: Callable[[int], None] | None = None,
    style: str = "scripted",
    strength: float = 0.5,
    director: Director | None = None,
    render_mode: str | None = None,
) -> DemonstrationSet:
    """Record `episodes` demonstrations of `behavior`.

    `demonstrator` (a registered policy name, ``module:Class``, or a ready policy whose `name`
    goes into the metadata) plays the passer, overriding the default for the behaviour; `cast`
    overrides any agent's policy. `scenario` defaults to the behaviour's own scenario or
    ``free`` for a behaviour the env does not know. `on_episode(i)` is called after each kept
    episode (progress bars). `style` ``imperfect`` has the passer act out its scripted behaviour
    imperfectly at `strength` in [0, 1] (`demonstrators.imperfect`; ignored when scripted).
    `director` decides when episodes start and end (see `Director`); a policy whose `person`
    attribute is true is recorded as played by a person (``metadata["people"]``).
    `render_mode` is the env's (``"human"``: a window)."""
    if not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes must be a positive int, got {episodes!r}")
    if style not in STYLES:
        raise ValueError(f"unknown style {style!r}; styles are {STYLES}")
    from msl_env import soccer_v0  # the env (and pymunk) only when recording

    roles = default_cast(behavior)
    given = {}
    if isinstance(demonstrator, str):
        roles["passer"] = demonstrator
    elif demonstrator is not None:
        given["passer"] = demonstrator
        roles["passer"] = getattr(demonstrator, "name", type(demonstrator).__qualname__)
    roles.update(cast or {})
    if "passer" not in roles:
        raise ValueError(f"no demonstrator for behaviour {behavior!r}: pass demonstrator=...")
    scenario = scenario or (behavior if behavior in SCENARIOS else "free")
    env = soccer_v0.parallel_env(
        scenario=scenario, config=config, max_cycles=max_cycles, render_mode=render_mode
    )
    policies: dict[str, Policy] = {a: given.get(a) or make_policy(roles[a], a) for a in AGENTS}
    if style == "imperfect":
        policies["passer"] = Imperfect(policies["passer"], strength, env.config)
    phase_names = {a: list(p.phases) for a, p in policies.items()}

    # one child seed per attempt, spawned as needed: the same seeds as spawn(episodes) when every
    # attempt is kept, and a discarded attempt's seed is simply not stored
    seeds = np.random.SeedSequence(seed)
    env_seeds, policy_seeds = [], []
    rows = _Rows(phase_names)
    try:
        while len(env_seeds) < episodes:
            env_seed, policy_seed = (int(x) for x in seeds.spawn(1)[0].generate_state(2, np.uint32))
            verdict = rows.play(env, policies, env_seed, policy_seed, director, len(env_seeds))
            if verdict is Verdict.QUIT:
                break
            if verdict is Verdict.KEEP:
                env_seeds.append(env_seed)
                policy_seeds.append(policy_seed)
                if on_episode is not None:
                    on_episode(len(env_seeds) - 1)
    finally:
        env.close()
    if not env_seeds:
        raise ValueError(f"no {behavior} episode was kept: there is no demonstration to record")

    metadata = {
        "behavior": behavior,
        "scenario": scenario,
        "seed": seed,
        "policies": roles,
        "style": style,
        "strength": float(strength) if style == "imperfect" else 0.0,
        "phase_names": phase_names,
        "phases_reported": {a: names != [UNKNOWN_PHASE] for a, names in phase_names.items()},
        "people": [a for a in AGENTS if getattr(policies[a], "person", False) is True],
        "observer_fields": list(observation_layout("observer").names),
        "state_fields": list(state_layout().names),
        "event_names": list(EVENT_NAMES),
        "subgoals": {
            a: [goal.to_json() for goal in p.subgoals]
            for a, p in policies.items()
            if getattr(p, "subgoals", ())
        },
        "env_config": env.config.to_dict(),
        "dt": env.config.dt,
    }
    return rows.dataset(
        np.array(env_seeds, dtype=np.int64), np.array(policy_seeds, dtype=np.int64), metadata
    )


class _Rows:
    """The samples of every recorded episode, appended as they are played."""

    def __init__(self, phase_names: dict[str, list[str]]):
        self.phase_names = phase_names
        self.observations: list[np.ndarray] = []
        self.states: list[np.ndarray] = []
        self.events: list[np.ndarray] = []
        self.phases: dict[str, list[int]] = {a: [] for a in AGENTS}
        self.starts, self.success = [0], []

    def play(
        self,
        env,
        policies: dict[str, Policy],
        env_seed: int,
        policy_seed: int,
        director: Director | None = None,
        index: int = 0,
    ) -> Verdict:
        """One episode: sample t is the observation, state and phases from which step t acts
        (its events are those of the step that led to it); the last sample repeats the final
        phase. Returns KEEP when the episode's rows were added; a discarded episode (or one the
        director ends before its first step: nothing was shown) leaves no row."""
        obs, _ = env.reset(seed=env_seed)
        for k, agent in enumerate(AGENTS):
            policies[agent].reset(seed=policy_seed + k)
        if director is not None and not director.ready(env, index):
            return Verdict.QUIT
        events = np.zeros(len(EVENT_NAMES), dtype=bool)
        last_phase = {}
        done = False
        while True:
            self.observations.append(obs["observer"])
            self.states.append(env.state())
            self.events.append(events)
            verdict = Verdict.PLAY if done or director is None else director.verdict()
            if verdict is Verdict.KEEP and not last_phase:
                verdict = Verdict.DISCARD
            if verdict in (Verdict.DISCARD, Verdict.QUIT):
                self._drop()
                return verdict
            if done or verdict is Verdict.KEEP:
                for agent in AGENTS:
                    self.phases[agent].append(last_phase[agent])
                break
            actions = {a: policies[a].act(obs[a]) for a in env.agents}
            for agent in AGENTS:
                last_phase[agent] = _phase_index(policies[agent], self.phase_names[agent])
                self.phases[agent].append(last_phase[agent])
            obs, _, _terminations, _truncations, infos = env.step(actions)
            events = np.array([infos["observer"][e] for e in EVENT_NAMES], dtype=bool)
            done = not env.agents
        self.success.append(bool(events[EVENT_NAMES.index("success")]))
        self.starts.append(len(self.observations))
        return Verdict.KEEP

    def _drop(self) -> None:
        """Forget the rows of the episode being played."""
        start = self.starts[-1]
        for rows in (self.observations, self.states, self.events, *self.phases.values()):
            del rows[start:]

    def dataset(
        self, env_seeds: np.ndarray, policy_seeds: np.ndarray, metadata: dict
    ) -> DemonstrationSet:
        return DemonstrationSet(
            observations=np.asarray(self.observations, dtype=np.float32),
            states=np.asarray(self.states, dtype=np.float32),
            phases={a: np.asarray(r, dtype=np.int16) for a, r in self.phases.items()},
            events=np.asarray(self.events, dtype=bool),
            starts=np.asarray(self.starts, dtype=np.int64),
            env_seeds=env_seeds,
            policy_seeds=policy_seeds,
            success=np.asarray(self.success, dtype=bool),
            metadata=metadata,
        )


def _phase_index(policy: Policy, names: list[str]) -> int:
    """Index of the policy's current phase in `names`, a phase it never declared added at the
    end (a user's policy need not declare its phases)."""
    phase = policy.phase
    if phase not in names:
        names.append(phase)
    return names.index(phase)
