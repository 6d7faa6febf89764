"""``msl-learn env``: one episode of `soccer_v0` played by the scripted cast, told as it happens.

``msl-learn env --scenario pass --seed 0 --gif pass.gif`` plays the scenario through the parallel
API with the policies of `demonstrators.recorder.default_cast`, prints every event when it starts
(an event that lasts several steps, like ``ball_at_receiver``, is printed once; a kick names the
kicker) and then the outcome. ``--gif`` replays the episode's true states into a GIF with every
robot's phase. The env never imports `demonstrators`; only this demo does, for its cast.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from demonstrators.policy import make_policy
from demonstrators.recorder import DEFAULT_CAST, default_cast
from msl_env import soccer_v0
from msl_env.config import SoccerConfig
from msl_env.events import EVENT_NAMES
from msl_env.layout import AGENTS
from msl_env.video import replay, save_gif

RESULTS = {
    "pass": "the receiver has the ball under control",
    "shoot": "the ball is in the goal",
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


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--scenario", default="pass", choices=sorted(DEFAULT_CAST), help="(default pass)"
    )
    parser.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    parser.add_argument(
        "--max-cycles", type=int, default=None, help="truncate after N control steps"
    )
    parser.add_argument("--gif", type=Path, default=None, help="also save the episode as a GIF")


def main(args: argparse.Namespace) -> int:
    played = play(args.scenario, args.seed, args.max_cycles)
    cast = ", ".join(f"{a}={p}" for a, p in played.cast.items())
    print(f"soccer_v0 scenario {args.scenario!r}, seed {args.seed}: {cast}")
    for line in played.log:
        print(f"  {line}")
    print(played.outcome)
    if args.gif is not None:
        frames = replay(
            played.states,
            played.config,
            events=played.events,
            labels=played.labels,
            title=f"{args.scenario} seed {args.seed}",
        )
        path = save_gif(frames, args.gif, fps=played.config.control_hz)
        print(f"wrote {path} ({len(played.states)} frames)")
    return 0
