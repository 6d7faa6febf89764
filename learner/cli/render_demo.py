"""``msl-learn render-demo``: one recorded episode as a GIF.

The GIF replays the *stored true states* with each agent's phase label and the step's events; it
never re-simulates, so it shows exactly what was recorded, whatever the code has become since.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from demonstrators.dataset import DemonstrationSet
from demonstrators.replay import episode_frames
from msl_env.video import save_gif


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dataset", type=Path, help="a .npz written by `msl-learn observe`")
    parser.add_argument("--episode", type=int, default=0, help="episode index (default 0)")
    parser.add_argument("--out", type=Path, required=True, help="the GIF to write (.gif)")
    parser.add_argument(
        "--fps", type=float, default=None, help="frame rate (default: real time, 20 / --every)"
    )
    parser.add_argument("--every", type=int, default=1, help="keep every Nth sample (default 1)")
    parser.add_argument(
        "--scale", type=float, default=1.0, help="size factor (1.0 = 40 px per metre, 800x560)"
    )


def main(args: argparse.Namespace) -> int:
    dataset = DemonstrationSet.load(args.dataset)
    try:
        samples = len(dataset.episode(args.episode))
    except IndexError as err:
        raise ValueError(f"{args.dataset}: {err}") from None
    if args.every < 1:
        raise ValueError(f"--every must be >= 1, got {args.every}")
    fps = args.fps if args.fps is not None else 1.0 / (dataset.metadata["dt"] * args.every)
    frames = episode_frames(dataset, args.episode, args.every)
    path = save_gif(frames, args.out, fps=fps, scale=args.scale)
    count = len(range(0, samples, args.every))
    print(f"wrote {path}: episode {args.episode} of {args.dataset}, {count} frames at {fps:g} fps")
    return 0
