"""Discovery over the behaviour suite, scored against what the demonstrators really did.

For every behaviour of the suite (pass, shoot, receive, avoid, mark, clear), every style
(scripted; imperfect at each ``--strengths``) and every recording seed, through the command line
a user types:

    msl-learn observe --behavior B --style S [--strength X] --episodes 41 --seed s --out D.npz
    msl-learn discover D.npz --out DIR        (empty repertoire)

and reads from ``DIR/discovery.json`` the discovery score (`learner.discovery.scoring`: recall of
the declared sub-goals, module and variable precision) and the segmentation F1 against the true
phases. Prints one Markdown row per behaviour and style, mean and min over the seeds, and the
share of seeds at which recall and module precision both reach 0.9 (the issue's aim).

The defaults were tuned on recording seeds 0-1 (and looked at on 2-4); report on others::

    python bench/discovery_suite.py --seeds 101-105 [--strengths 0.5] [--keep DIR]

About 12 minutes on 2 cores for 5 seeds at one strength.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from learner import cli
from learner.sweep.grid import parse_seeds

BEHAVIORS = ("pass", "shoot", "receive", "avoid", "mark", "clear")
AIM = 0.9


def _cli(argv: list[str]) -> None:
    """Run one command in-process, quietly; a failure stops the bench with its message."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        code = cli.main(argv)
    if code:
        raise SystemExit(f"msl-learn {' '.join(argv)} failed: {out.getvalue().strip()}")


def measure(behavior: str, style: list[str], seed: int, root: Path) -> dict:
    tag = f"{behavior}-{'-'.join(style[1::2])}-{seed}"
    demos, found = root / f"{tag}.npz", root / tag
    if not demos.exists():  # a kept recording is reused: the re-run measures discovery alone
        argv = ["observe", "--behavior", behavior, "--episodes", "41", "--seed", str(seed)]
        _cli([*argv, *style, "--out", str(demos)])
    _cli(["discover", str(demos), "--out", str(found)])
    report = json.loads((found / "discovery.json").read_text())
    score = report["score"]
    return {
        "recall": score["recall"],
        "module_precision": score["module_precision"],
        "variable_precision": score["variable_precision"],
        "f1": report["segmentation"]["f1"],
        "modules": len(score["modules"]),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", default="101-105", help="a range a-b or a list a,b,c")
    parser.add_argument("--strengths", default="0.5", help="imperfect strengths, a list a,b")
    parser.add_argument("--behaviors", default=",".join(BEHAVIORS))
    parser.add_argument(
        "--keep", type=Path, help="keep the recordings and outputs here (a re-run reuses them)"
    )
    args = parser.parse_args()
    seeds = parse_seeds(args.seeds)
    styles = [["--style", "scripted"]] + [
        ["--style", "imperfect", "--strength", s] for s in args.strengths.split(",")
    ]
    started = time.perf_counter()
    rows = []
    with tempfile.TemporaryDirectory(prefix="suite-") as tmp:
        root = args.keep or Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        for behavior in args.behaviors.split(","):
            for style in styles:
                runs = [measure(behavior, style, seed, root) for seed in seeds]
                label = " ".join(style[1::2])
                rows.append((behavior, label, runs))
                print(json.dumps({"behavior": behavior, "style": label, "runs": runs}), flush=True)
    print(
        "\n| behaviour | style | recall | module precision | variable precision | "
        "segmentation F1 | seeds at the aim |\n|---|---|---|---|---|---|---|"
    )
    everything = []
    for behavior, label, runs in rows:
        cells = []
        for key in ("recall", "module_precision", "variable_precision", "f1"):
            values = np.array([r[key] for r in runs])
            cells.append(f"{values.mean():.2f} (min {values.min():.2f})")
        at_aim = sum(r["recall"] >= AIM and r["module_precision"] >= AIM for r in runs)
        everything += runs
        print(f"| {behavior} | {label} | {' | '.join(cells)} | {at_aim}/{len(runs)} |")
    overall = {k: np.mean([r[k] for r in everything]) for k in everything[0]}
    print(
        f"| all | | {overall['recall']:.2f} | {overall['module_precision']:.2f} | "
        f"{overall['variable_precision']:.2f} | {overall['f1']:.2f} | |"
    )
    print(f"\nseeds {seeds}; {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
