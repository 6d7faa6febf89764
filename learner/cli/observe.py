"""``msl-learn observe``: record demonstrations to a ``.npz`` data set.

``msl-learn observe --behavior pass --episodes 41 --seed 0 --out demos/pass.npz`` plays 41 passes
with the scripted cast (a progress bar goes to stderr) and writes them atomically. A user's own
demonstrator plays the passer with ``--demonstrator package.module:Class``; with it, a behaviour
name the package does not know is recorded in the ``free`` scenario (no result, no early end).
``--style imperfect --strength 0.5`` has the scripted passer act its behaviour out imperfectly
(`demonstrators.imperfect`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tqdm import tqdm

from demonstrators.recorder import DEFAULT_CAST, STYLES, record
from learner.cli.arguments import seed


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--behavior",
        default="pass",
        help=f"one of {sorted(DEFAULT_CAST)}, or any name with --demonstrator (default pass)",
    )
    parser.add_argument("--episodes", type=int, default=41, help="how many (default 41)")
    parser.add_argument("--seed", type=seed, default=0, help="seed of the whole set (default 0)")
    parser.add_argument("--out", type=Path, required=True, help="the .npz file to write")
    parser.add_argument(
        "--demonstrator",
        default=None,
        help="the passer's policy: a registered name or package.module:Class",
    )
    parser.add_argument(
        "--max-cycles", type=int, default=None, help="truncate episodes after N control steps"
    )
    parser.add_argument(
        "--style",
        default="scripted",
        choices=STYLES,
        help="how the passer acts: as scripted or imperfectly (default scripted)",
    )
    parser.add_argument(
        "--strength",
        type=float,
        default=0.5,
        help="how imperfect, in [0, 1], with --style imperfect (default 0.5)",
    )


def main(args: argparse.Namespace) -> int:
    if args.behavior not in DEFAULT_CAST and args.demonstrator is None:
        raise ValueError(
            f"unknown behaviour {args.behavior!r}; known: {sorted(DEFAULT_CAST)}, "
            "or give --demonstrator package.module:Class for your own"
        )
    if args.out.suffix != ".npz":
        raise ValueError(f"--out must be a .npz file, got {str(args.out)!r}")
    with tqdm(
        total=args.episodes, desc=f"observe {args.behavior}", unit="episode", file=sys.stderr
    ) as bar:
        dataset = record(
            args.behavior,
            episodes=args.episodes,
            seed=args.seed,
            demonstrator=args.demonstrator,
            max_cycles=args.max_cycles,
            on_episode=lambda _: bar.update(),
            style=args.style,
            strength=args.strength,
        )
    path = dataset.save(args.out)
    style = "" if args.style == "scripted" else f" imperfect ({args.strength:g})"
    print(
        f"wrote {path}: {dataset.n_episodes}{style} {args.behavior} demonstrations, "
        f"{len(dataset.observations)} samples, {int(dataset.success.sum())} successful"
    )
    return 0
