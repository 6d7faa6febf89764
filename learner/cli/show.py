"""``msl-learn show DIR``: the modules of a repertoire (or of a run folder's repertoire)."""

from __future__ import annotations

import argparse
from pathlib import Path

from learner.act.repertoire import Repertoire
from learner.report.table_one import describe


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("repertoire", help="a repertoire folder, or a run folder holding one")


def main(args: argparse.Namespace) -> int:
    root = Path(args.repertoire)
    if (
        not (root / "repertoire.json").exists()
        and (root / "repertoire" / "repertoire.json").exists()
    ):
        root = root / "repertoire"
    if not (root / "repertoire.json").exists():
        raise FileNotFoundError(f"{args.repertoire} holds no repertoire (no repertoire.json)")
    repertoire = Repertoire(root)
    print(f"{'module':8} {'kind':10} {'behaviour':9} {'success':>9}  goal")
    for name in repertoire.names():
        spec = repertoire.spec(name)
        kind = repertoire.network_info(name).get("kind", "?")
        ev = repertoire.stats(name).get("evaluation", {})
        success = f"{ev['successes']}/{ev['episodes']}" if ev else "-"
        goal = "; ".join(f"{n}: {g}" for n, g in describe(spec))
        print(f"{name:8} {kind:10} {spec.behavior:9} {success:>9}  {goal}")
    return 0
