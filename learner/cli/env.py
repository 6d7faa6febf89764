"""``msl-learn env``: one episode of `soccer_v0` played by the scripted cast, told as it happens.

``msl-learn env --scenario pass --seed 0 --gif pass.gif`` plays the scenario
(`demonstrators.play.play`), prints every event when it starts and then the outcome; ``--gif``
replays the episode's true states into a GIF with every robot's phase.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from demonstrators.play import play
from demonstrators.recorder import DEFAULT_CAST
from learner.cli.arguments import seed
from msl_env.video import replay, save_gif


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--scenario", default="pass", choices=sorted(DEFAULT_CAST), help="(default pass)"
    )
    parser.add_argument("--seed", type=seed, default=0, help="episode seed (default 0)")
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
