"""``msl-learn render-demo``: one recorded episode as a GIF.

The GIF replays the *stored true states* with each agent's phase label and the step's events; it
never re-simulates, so it shows exactly what was recorded, whatever the code has become since.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from demonstrators.dataset import DemonstrationSet
from msl_env import SoccerConfig
from msl_env.video import replay, save_gif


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


def episode_frames(dataset: DemonstrationSet, index: int, every: int = 1) -> Iterator[np.ndarray]:
    """The frames of episode `index`: its stored states, phase labels and events (lazy)."""
    episode = dataset.episode(index)
    names = dataset.metadata["phase_names"]
    labels = {a: [names[a][c] for c in codes.tolist()] for a, codes in episode.phases.items()}
    title = f"{dataset.behavior} #{index % dataset.n_episodes}"
    config = SoccerConfig.from_dict(dataset.metadata["env_config"])
    return replay(
        episode.states,
        config,
        events=episode.events,
        event_names=dataset.metadata["event_names"],
        labels=labels,
        title=title,
        every=every,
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
