"""``msl-learn sweep --out DIR --seeds 0-4 [--grid KEY=V1,V2 ...]``: many runs of the loop on Ray.

Every recording seed times every point of the grid (dotted `RunConfig` fields, e.g.
``--grid env.sensor.noise_scale=0.5,1,2,4 --grid episodes=1,5,10,20,41``) is one run in its own
folder under DIR, executed as a Ray task (`learner.sweep.runner`; a local cluster on this
machine's cores, or ``--address`` to join one). The base configuration takes the flags of
``msl-learn run`` (``--quick``, ``--config``, ``--set``, ``--stop-after discover`` for a
discovery-only sweep, ...; GIFs are off unless ``--media``). A re-run skips finished runs and
resumes interrupted ones. The aggregate lands in DIR: ``sweep.json``, ``sweep.md``, one curve
figure per swept setting, and ``report.html``."""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

from learner.cli.run import add_config_arguments, build_config
from learner.loop.storage import RunFolder
from learner.report.html import write_page
from learner.sweep.grid import parse_grid, parse_seeds, sweep_points
from learner.sweep.runner import INSTALL, run_sweep
from learner.sweep.summary import write_summary


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, help="the sweep's folder")
    parser.add_argument("--seeds", default="0-4", help="recording seeds: a-b or a,b,c (0-4)")
    parser.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="KEY=V1,V2",
        help="a setting and its values, e.g. --grid episodes=5,10,41 (repeatable)",
    )
    parser.add_argument("--address", help="a Ray cluster to join (default: a local one)")
    parser.add_argument("--cpus", type=int, help="CPUs of the local Ray cluster (default: all)")
    parser.add_argument("--media", action="store_true", help="render the GIFs of every run")
    parser.add_argument("--description", default="", help="one line saying what is swept")
    add_config_arguments(parser)


def main(args: argparse.Namespace) -> int:
    if importlib.util.find_spec("ray") is None:
        print(f"msl-learn sweep: error: {INSTALL}", file=sys.stderr)
        return 2
    base = build_config(args)
    if not args.media:
        base = base.with_settings({"media": False})
    points = sweep_points(parse_seeds(args.seeds), parse_grid(args.grid), base)
    out = Path(args.out)
    failures = []

    def done(point, result) -> None:
        if isinstance(result, str):
            failures.append(point.folder)
            print(f"{point.folder}: failed: {result}", file=sys.stderr)
        else:
            shown = {k: v for k, v in result.items() if v is not None}
            print(f"{point.folder}: {', '.join(f'{k} {v:g}' for k, v in shown.items())}")

    runs = run_sweep(out, base, points, args.address, args.cpus, on_done=done)
    finished = [r for r in runs if r is not None]
    if finished:
        description = args.description or f"{len(points)} runs: seeds {args.seeds}" + "".join(
            f", {g}" for g in args.grid
        )
        for path in write_summary(out, finished, description):
            print(f"wrote {path}")
        print(f"wrote {write_page(RunFolder(out))}")
    if failures:
        print(f"{len(failures)} of {len(points)} runs failed: {failures}", file=sys.stderr)
        return 1
    return 0
