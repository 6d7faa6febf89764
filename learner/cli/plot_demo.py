"""``msl-learn plot-demo``: one recorded episode's sensor values (paper Fig. 3(b)), as a figure.

See `learner.report.demo_figure` for what is drawn and why.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from demonstrators.dataset import DemonstrationSet
from learner.report.demo_figure import plot_demo


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dataset", type=Path, help="a .npz written by `msl-learn observe`")
    parser.add_argument("--episode", type=int, default=0, help="episode index (default 0)")
    parser.add_argument(
        "--out", type=Path, required=True, help="the figure to write (.png, .pdf, .svg, ...)"
    )


def main(args: argparse.Namespace) -> int:
    dataset = DemonstrationSet.load(args.dataset)
    try:
        dataset.episode(args.episode)
    except IndexError as err:
        raise ValueError(f"{args.dataset}: {err}") from None
    path = plot_demo(dataset, args.episode, args.out)
    print(f"wrote {path}: episode {args.episode} of {args.dataset}")
    return 0
