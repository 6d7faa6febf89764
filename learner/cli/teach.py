"""``msl-learn teach``: a person drives the passer with the keyboard; the episodes are recorded
exactly like scripted ones.

``msl-learn teach --behavior pass --episodes 5 --out demos/pass.npz`` opens the field in a
window on the behaviour's scenario (``--scenario`` for another; a behaviour the env does not
know plays in ``free``). The receiver and the observer play their registered parts
(`demonstrators.recorder.default_cast`), and the observer watches through its camera as usual.
The keys (`demonstrators.keyboard`) are printed at the start and shown in the window. The set is
written when N episodes are kept, or with the ones kept so far when the person stops (Esc);
``msl-learn discover demos/pass.npz`` and ``msl-learn run --demos demos/`` take it like any
recorded set (its phases are unknown, so no segmentation score is given for it).
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from learner.cli.arguments import seed
from msl_env.scenarios import SCENARIOS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--behavior", default="pass", help="what is taught (default pass)")
    parser.add_argument("--episodes", type=int, default=41, help="episodes to keep (default 41)")
    parser.add_argument("--out", type=Path, required=True, help="the .npz file to write")
    parser.add_argument(
        "--scenario",
        choices=SCENARIOS,
        help="start distribution (default: the behaviour's own, else free)",
    )
    parser.add_argument("--seed", type=seed, default=0, help="seed of the starts (default 0)")
    parser.add_argument(
        "--max-cycles", type=int, default=None, help="end episodes after N control steps"
    )


def main(args: argparse.Namespace) -> int:
    if not re.fullmatch(r"[A-Za-z0-9_-]+", args.behavior):
        raise ValueError(
            f"--behavior must be a plain name (letters, digits, _ or -), got {args.behavior!r}"
        )
    if args.out.suffix != ".npz":
        raise ValueError(f"--out must be a .npz file, got {str(args.out)!r}")
    import pygame

    from demonstrators.keyboard import CONTROLS, KeyboardPolicy
    from demonstrators.recorder import record

    person = KeyboardPolicy(args.episodes)
    print(f"teach {args.behavior}: you drive the passer (red) in the window. Keys:")
    for keys, meaning in CONTROLS:
        print(f"  {keys:<24}{meaning}")
    try:
        dataset = record(
            args.behavior,
            episodes=args.episodes,
            seed=args.seed,
            demonstrator=person,
            scenario=args.scenario,
            max_cycles=args.max_cycles,
            director=person,
            render_mode="human",
            on_episode=lambda i: print(f"kept episode {i + 1} of {args.episodes}", flush=True),
        )
    except pygame.error as err:
        raise OSError(f"cannot open the teaching window ({err}): teach needs a display") from None
    path = dataset.save(args.out)
    stopped = "" if dataset.n_episodes == args.episodes else " (stopped early)"
    print(
        f"wrote {path}: {dataset.n_episodes} {args.behavior} demonstrations by a person"
        f"{stopped}, {int(dataset.success.sum())} successful"
    )
    return 0
