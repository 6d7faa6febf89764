"""``msl-learn score DIR``: how well discovery recovered what the demonstrators really did.

DIR is a run folder (``msl-learn run``: every behaviour's new modules against its recorded
demonstrations, the modules reused from earlier behaviours counting for recall) or the folder
of ``msl-learn discover`` (its modules against the data set it watched, or ``--demos``). Prints
recall and precision per behaviour against the sub-goals the demonstrators declared
(`learner.discovery.scoring`) and writes them to ``DIR/score.json``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from demonstrators import DemonstrationSet
from learner.discovery.scoring import DiscoveryScore, score_discovery
from learner.discovery.spec import ModuleSpec
from learner.loop.storage import RunFolder
from msl_env.files import atomic_write_text


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("folder", help="a run folder or a `msl-learn discover --out` folder")
    parser.add_argument(
        "--demos", help="the data set a discover folder watched (default: the one it names)"
    )


def main(args: argparse.Namespace) -> int:
    root = Path(args.folder)
    if not root.is_dir():
        raise FileNotFoundError(f"{root} is not a folder")
    if (root / "discovery.json").exists():
        scores = {"": _discover_folder(root, args.demos)}
    elif (root / "demos").is_dir() and (root / "specs").is_dir():
        scores = _run_folder(RunFolder(root))
    else:
        raise ValueError(
            f"{root} is neither a run folder (demos/ and specs/) nor a discover folder "
            "(discovery.json)"
        )
    out = {}
    for behavior, score in scores.items():
        label = f"{behavior}: " if behavior else ""
        if score is None:
            print(f"{label}no declared sub-goals to score against (a person or a user's class)")
        else:
            print(f"{label}{score.summary()}")
        out[behavior or "discovery"] = None if score is None else score.to_dict()
    atomic_write_text(root / "score.json", json.dumps(out, indent=2, default=float))
    return 0


def _discover_folder(root: Path, demos: str | None) -> DiscoveryScore | None:
    report = json.loads((root / "discovery.json").read_text())
    path = demos or report.get("demos")
    if path is None:
        raise ValueError(f"{root / 'discovery.json'} names no data set: pass --demos")
    specs = [ModuleSpec.from_json(p.read_text()) for p in sorted(root.glob("LM*.json"))]
    reused = [ModuleSpec.from_dict(d) for d in report.get("reused", [])]
    return score_discovery(specs, DemonstrationSet.load(path), reused=reused)


def _run_folder(folder: RunFolder) -> dict[str, DiscoveryScore | None]:
    scores = {}
    for demos in sorted(folder.root.glob("demos/*.npz")):
        behavior = demos.stem
        discovery = folder.read_json_if_any("discovery", f"{behavior}.json")
        if discovery is None:  # recorded, not watched yet
            continue
        scores[behavior] = score_discovery(
            [folder.read_spec(n) for n in discovery["new"]],
            DemonstrationSet.load(demos),
            reused=[folder.read_spec(n) for n in discovery["existing"] if folder.spec(n).exists()],
        )
    return scores
