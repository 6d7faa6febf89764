"""``msl-learn render-module DIR NAME --out FILE.gif``: a trained module (or a stored
hierarchy, by its name, e.g. PASS) acting on the field, as a GIF (the paper's Figs. 5-6)."""

from __future__ import annotations

import argparse
from pathlib import Path

from learner.act.hierarchy import load_hierarchy
from learner.act.modules import load_module, load_modules
from learner.act.options import HierarchyConfig
from learner.act.recording import hierarchy_frames, module_frames
from learner.act.repertoire import Repertoire
from learner.cli.arguments import seed
from msl_env.video import save_gif


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("repertoire", help="a repertoire folder, or a run folder holding one")
    parser.add_argument("name", help="module or hierarchy name (see `msl-learn show`)")
    parser.add_argument("--out", required=True, help="GIF file to write")
    parser.add_argument("--seed", type=seed, default=0)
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
        hierarchy = load_hierarchy(
            repertoire,
            args.name,
            load_modules(repertoire),
            HierarchyConfig(),
            render_mode="rgb_array",
        )
        frames = hierarchy_frames(hierarchy, args.seed)[::2]
    else:
        frames = module_frames(load_module(repertoire, args.name), args.seed, start=args.start)
    save_gif(frames, args.out, fps=10)
    print(f"wrote {args.out} ({len(frames)} frames)")
    return 0
