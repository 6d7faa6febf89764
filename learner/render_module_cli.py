"""``msl-learn render-module DIR NAME --out FILE.gif``: a trained module (or a stored
hierarchy, by its name, e.g. PASS) acting on the field, as a GIF (the paper's Figs. 5-6)."""

from __future__ import annotations

import argparse
from pathlib import Path

from learner.hierarchy import HierarchyConfig, load_hierarchy
from learner.modules import load_module
from learner.repertoire import Repertoire
from learner.report.media import module_frames
from msl_env.video import save_gif


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("repertoire", help="a repertoire folder, or a run folder holding one")
    parser.add_argument("name", help="module or hierarchy name (see `msl-learn show`)")
    parser.add_argument("--out", required=True, help="GIF file to write")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--start", choices=("observed", "random"), default="observed", help="module start states"
    )


def main(args: argparse.Namespace) -> int:
    root = Path(args.repertoire)
    if (root / "repertoire" / "repertoire.json").exists():
        root = root / "repertoire"
    repertoire = Repertoire(root)
    kind = (
        repertoire.network_info(args.name).get("kind") if args.name in repertoire.names() else None
    )
    if kind is None:
        raise ValueError(f"no module {args.name!r} in {root}; modules: {repertoire.names()}")
    if kind == "hierarchy":
        modules = [
            load_module(repertoire, n)
            for n in repertoire.names()
            if repertoire.network_info(n).get("kind") == "mlp"
        ]
        hierarchy = load_hierarchy(
            repertoire, args.name, modules, HierarchyConfig(), render_mode="rgb_array"
        )
        state, done = hierarchy.task.reset(args.seed), False
        while not done:
            state, _, terminated, truncated, _ = hierarchy.task.step(hierarchy.choose(state))
            done = terminated or truncated
        frames = hierarchy.task.frames[::2]
    else:
        frames = module_frames(load_module(repertoire, args.name), args.seed, start=args.start)
    save_gif(frames, args.out, fps=10)
    print(f"wrote {args.out} ({len(frames)} frames)")
    return 0
