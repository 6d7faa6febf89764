"""One episode of `soccer_v0` played by the scripted cast, told as it happens.

`play("pass", seed)` plays the scenario through the parallel API with the policies of
`demonstrators.recorder.default_cast` and keeps every true state, event and phase label, plus
one log line per event onset (an event that lasts several steps, like ``ball_at_receiver``, is
logged once; a kick names the kicker) and the outcome in words (``msl-learn env``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from demonstrators.policy import make_policy
from demonstrators.recorder import DEFAULT_CAST, default_cast
from msl_env import soccer_v0
from msl_env.config import SoccerConfig
from msl_env.events import EVENT_NAMES
from msl_env.layout import AGENTS

RESULTS = {
    "pass": "the receiver has the ball under control",
    "shoot": "the ball is in the goal",
    "receive": "the passer has held the rolling ball under control for 0.5 s",
    "avoid": "the passer went around the robot and has held the ball for 0.5 s",
    "mark": "the passer has marked the ball (between it and the own goal) for 0.5 s",
    "clear": "the passer cleared the ball to the left flank",
}
"""What success means, per scenario, in words."""


@dataclass(frozen=True)
class Played:
    """One played episode: what happened, and what is needed to draw it again."""

    config: SoccerConfig
    cast: dict[str, str]
    states: np.ndarray
    """(T + 1, S) true states, the reset state first."""
    events: np.ndarray
    """(T + 1, E) bool events of the step that led to each state (all False at reset)."""
    labels: dict[str, list[str]]
    """agent -> the phase it acted in from each state (the last repeats the final phase)."""
    log: list[str]
    """One line per event onset, with its time."""
    outcome: str
    success: bool


def play(scenario: str = "pass", seed: int = 0, max_cycles: int | None = None) -> Played:
    """Play one `scenario` episode from `seed` with the default cast."""
    if scenario not in DEFAULT_CAST:
        raise ValueError(
            f"no scripted cast for scenario {scenario!r}; choose {sorted(DEFAULT_CAST)}"
        )
    env = soccer_v0.parallel_env(scenario=scenario, max_cycles=max_cycles)
    cast = default_cast(scenario)
    policies = {a: make_policy(cast[a], a) for a in AGENTS}
    observations, _ = env.reset(seed=seed)
    for k, agent in enumerate(AGENTS):
        policies[agent].reset(seed=seed + k)
    dt = env.config.dt
    states, events = [env.state()], [np.zeros(len(EVENT_NAMES), dtype=bool)]
    labels: dict[str, list[str]] = {a: [] for a in AGENTS}
    log: list[str] = []
    truncated = False
    while env.agents:
        actions = {a: policies[a].act(observations[a]) for a in env.agents}
        for agent in AGENTS:
            labels[agent].append(policies[agent].phase)
        observations, _, _, truncations, infos = env.step(actions)
        truncated = any(truncations.values())
        now = env.events
        for name in EVENT_NAMES:
            if name != "kicked" and now[name] and not events[-1][EVENT_NAMES.index(name)]:
                kickers = [a for a, info in infos.items() if info["kicked"]]
                by = f" by {', '.join(kickers)}" if name == "ball_kicked" else ""
                log.append(f"t={env.num_cycles * dt:5.2f} s  {name}{by}")
        states.append(env.state())
        events.append(np.array([now[n] for n in EVENT_NAMES], dtype=bool))
    for agent in AGENTS:
        labels[agent].append(labels[agent][-1])
    env.close()

    last = dict(zip(EVENT_NAMES, events[-1].tolist(), strict=True))
    when = f"after {env.num_cycles * dt:.2f} s ({env.num_cycles} steps)"
    if last["success"]:
        outcome = f"success {when}: {RESULTS[scenario]}"
    elif truncated:
        outcome = f"no result {when}: truncated at max_cycles = {env.config.max_cycles}"
    else:
        ended = [n for n in ("ball_out", "goal", "own_goal") if last[n]]
        outcome = f"failure {when}: {', '.join(ended)}"
    return Played(
        config=env.config,
        cast=cast,
        states=np.asarray(states),
        events=np.asarray(events),
        labels=labels,
        log=log,
        outcome=outcome,
        success=bool(last["success"]),
    )
