"""What the second core buys: evaluations and whole loops, one core against two, same outcomes.

`learner.act.cores` splits every evaluation's seeded attempts between this process and a
worker, and trains a behaviour's independent modules side by side. This machine's wall varies by
a fifth from one minute to the next, so each measurement alternates the two settings on the same
work (best of ``--rounds``) and prints the ratio; it also checks that both give the same
outcomes.

- ``--from-run RUN``: the 100-trial evaluation of every module and hierarchy stored in RUN's
  repertoire;
- ``--loop``: the ``--quick`` profile of the whole loop (pass, then shoot) at ``--seed``;
- ``--lag SPEC``: one module's training on two cores with its learning-curve points decided
  at once (``eval_lag=0``, each point split between the cores while training waits) against
  decided `DQNConfig.eval_lag` frames later (each point whole in the worker meanwhile); it
  checks that the curves and the weights kept are the same.

Run it::

    .venv/bin/python bench/two_cores.py --from-run runs/latest [--loop] [--rounds 3]
    .venv/bin/python bench/two_cores.py --lag runs/latest/specs/LM3.json --rounds 1
"""

from __future__ import annotations

import argparse
import json
import logging
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import torch
from timing import best_of

from learner.act import HierarchyConfig, Repertoire, evaluate, load_hierarchy, load_modules
from learner.act.cores import two_cores
from learner.act.dqn import DQNConfig
from learner.act.training import train_module
from learner.discovery.spec import ModuleSpec
from learner.loop import RunConfig, run


def alternated(rounds: int, work: Callable[[], object]) -> tuple[float, float, bool]:
    """Best wall of `work` on one core and on two, alternating; whether the outcomes agree."""
    one = two = float("inf")
    outcomes = []
    for _ in range(rounds):
        t, out = best_of(1, work)
        one = min(one, t)
        with two_cores():
            t2, out2 = best_of(1, work)
        two = min(two, t2)
        outcomes.append(out == out2)
    return one, two, all(outcomes)


def evaluations(run_dir: Path, rounds: int) -> None:
    repertoire = Repertoire(run_dir / "repertoire")
    modules = load_modules(repertoire)
    names = [m.name for m in modules]
    for module in modules:
        one, two, same = alternated(rounds, lambda m=module: evaluate(m, 100, seed=123_000))
        print(f"module {module.name:8s} one {one:6.2f} s  two {two:6.2f} s  x{one / two:.2f}  "
              f"same outcomes: {same}")  # fmt: skip
    hierarchies = [n for n in repertoire.names() if n not in names]
    for name in hierarchies:
        hierarchy = load_hierarchy(repertoire, name, modules, HierarchyConfig())
        one, two, same = alternated(rounds, lambda h=hierarchy: h.evaluate(100, seed=456_000))
        print(f"hierarchy {name:5s} one {one:6.2f} s  two {two:6.2f} s  x{one / two:.2f}  "
              f"same outcomes: {same}  (modules {names})")  # fmt: skip


def loops(seed: int, rounds: int) -> None:
    """The quick loop alternately with and without the second core (fresh folders)."""
    walls: dict[bool, list[float]] = {False: [], True: []}
    results = {}
    for _ in range(rounds):
        for second in (False, True):
            folder = Path(tempfile.mkdtemp(prefix="two-cores-"))
            started = time.perf_counter()
            summary = run(folder / "run", RunConfig.quick(seed=seed), second_core=second)
            walls[second].append(time.perf_counter() - started)
            for entry in summary["behaviors"].values():
                entry.pop("stage_seconds")
            results[second] = json.dumps(summary["behaviors"], sort_keys=True)
            shutil.rmtree(folder)
    one, two = min(walls[False]), min(walls[True])
    print(f"quick loop, seed {seed}: one {one:.1f} s  two {two:.1f} s  x{one / two:.2f}  "
          f"same outcomes: {results[False] == results[True]}  (all: {walls})")  # fmt: skip


def lagged(spec_path: Path, seed: int, rounds: int) -> None:
    """A module trained with its curve points decided at once and decided later, alternately."""
    spec = ModuleSpec.from_json(spec_path.read_text())
    lag = DQNConfig().eval_lag
    walls: dict[int, list[float]] = {0: [], lag: []}
    trained = {}
    for _ in range(rounds):
        for eval_lag in (0, lag):
            config = DQNConfig(frames=40_000, eval_lag=eval_lag)
            with two_cores():
                started = time.perf_counter()
                trained[eval_lag] = train_module(spec, config, seed=seed)
                walls[eval_lag].append(time.perf_counter() - started)
    at_once, later = trained[0], trained[lag]
    weights = later.network.state_dict()
    same = at_once.stats.curve == later.stats.curve and all(
        torch.equal(weights[k], v) for k, v in at_once.network.state_dict().items()
    )
    one, two = min(walls[0]), min(walls[lag])
    print(f"{spec.name} seed {seed}: decided at once {one:.1f} s ({at_once.stats.frames} frames)  "
          f"{lag} frames later {two:.1f} s ({later.stats.frames} frames)  x{one / two:.2f}  "
          f"same curve and weights: {same}  (all: {walls})")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--from-run", type=Path, help="a finished run folder")
    parser.add_argument("--loop", action="store_true", help="also time the --quick loop")
    parser.add_argument("--lag", type=Path, help="a module spec JSON to train twice")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    torch.set_num_threads(1)
    logging.getLogger("torchrl").setLevel(logging.WARNING)  # no INFO line per replay buffer
    if args.from_run:
        evaluations(args.from_run, args.rounds)
    if args.loop:
        loops(args.seed, args.rounds)
    if args.lag:
        lagged(args.lag, args.seed, args.rounds)


if __name__ == "__main__":
    main()
