"""Reuse: env steps to acquire behaviours with a growing repertoire against an empty one.

For each recording seed s, runs of the whole loop (`learner.loop.loop.run`, ``RunConfig()``
defaults but no media), each in a folder of its own:

- the growing repertoire: ``behaviors=(b_0, b_1, ...)``, seed s: each behaviour is watched with
  every module learned before it, discovery asks only for what they do not explain, only the new
  modules are trained, then the hierarchy over every module of the repertoire and the kicks;
- an empty repertoire per behaviour: ``behaviors=(b_k,)`` with seed ``s + 1000 k``. The loop seeds
  its k-th behaviour with ``s + 1000 k`` (`learner.seeds.BEHAVIOR_STRIDE`), so both watch the same
  demonstrations, train their k-th new module from the same seed and evaluate on the same
  starts; everything the behaviour needs is learned from nothing. The first behaviour of the
  growing run *is* its empty run (same seed, nothing known yet), so it is not run twice.

Compared per behaviour: the modules each run trained (their success over 100 random starts), the
integrated success (the env's true success over ``eval_trials`` seeded attempts, the same
attempts in both runs) and ``summary.json``'s ``training_env_steps`` (the new modules' practice
plus the hierarchy's attempts; watching costs the observer no env steps). Printed: a Markdown
table per seed, the totals and their ratio (empty / growing), and the growing run's wall.

The runs are independent and go ``--jobs`` at a time, one core each (the longest, the growing
runs, first); ``--keep DIR`` keeps the folders, and a re-run with the same ``--keep`` reads the
runs that finished from their summaries instead of running them again. The issue's comparison
over the suite of six (about 100 minutes of one core per seed; seed 9656 took 55 minutes on the
two cores)::

    .venv/bin/python bench/reuse.py --behaviors pass,shoot,receive,avoid,mark,clear \\
        --seeds 9656,2121,1034 --keep /tmp/reuse-suite

The default, pass then shoot at seed 0, takes about 10 minutes; ``--quick`` uses
``RunConfig.quick()`` (12 demonstrations, 3,000 decisions per module, 40 hierarchy attempts, 20
trials).
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from tempfile import TemporaryDirectory

from learner.loop import RunConfig
from learner.seeds import BEHAVIOR_STRIDE


def _run(root: str, config: RunConfig) -> tuple[dict, float]:
    """The summary of the loop run into `root` (resumed from its ledger when a run was there
    before: a finished one returns at once) and the wall seconds its stages took."""
    import contextlib
    import io
    import logging

    import torchrl  # noqa: F401  (its logger exists once imported)

    from learner.loop import run

    logging.getLogger("torchrl").setLevel(logging.WARNING)  # buffer notices, not results
    resume = (Path(root) / "config.json").exists()  # finished: read back; killed: goes on
    with contextlib.redirect_stderr(io.StringIO()):  # the loop's progress bars
        summary = run(root, None if resume else config, resume=resume, second_core=False)
    return summary, float(summary["seconds"])


def _modules(behavior: dict) -> str:
    parts = [f"{name} {e['successes']}/{e['episodes']}" for name, e in behavior["modules"].items()]
    return ", ".join(parts) or "none"


def _integrated(behavior: dict) -> str:
    h = behavior.get("hierarchy")
    return "not integrated" if h is None else f"{h['successes']}/{h['episodes']}"


def _runs(behaviors: tuple[str, ...], seed: int, make) -> dict[str, RunConfig]:
    """Run name -> configuration of one seed's comparison (the growing run first)."""
    runs = {f"s{seed}-growing": make(behaviors=behaviors, seed=seed, media=False)}
    for k, behavior in enumerate(behaviors[1:], start=1):
        runs[f"s{seed}-empty-{behavior}"] = make(
            behaviors=(behavior,), seed=seed + BEHAVIOR_STRIDE * k, media=False
        )
    return runs


def _compare(behaviors: tuple[str, ...], seed: int, results: dict) -> tuple[int, int]:
    """Print one seed's table; returns its (growing, empty) total env steps."""
    growing, wall = results[f"s{seed}-growing"]
    print(f"\nrecording seed {seed} (growing run {wall:.0f} s on one core)\n")
    print(
        "| behaviour | growing: new modules | integrated | env steps "
        "| empty: modules | integrated | env steps |"
    )
    print("|---|---|---|---|---|---|---|")
    totals = [0, 0]
    for k, behavior in enumerate(behaviors):
        mine = growing["behaviors"][behavior]
        alone = mine if k == 0 else results[f"s{seed}-empty-{behavior}"][0]["behaviors"][behavior]
        totals[0] += mine["training_env_steps"]
        totals[1] += alone["training_env_steps"]
        print(
            f"| {behavior} | {_modules(mine)} | {_integrated(mine)} | "
            f"{mine['training_env_steps']:,} | {_modules(alone)} | {_integrated(alone)} | "
            f"{alone['training_env_steps']:,} |"
        )
    print(
        f"| all | | | {totals[0]:,} | | | {totals[1]:,} |\n"
        f"empty / growing: {totals[1] / max(1, totals[0]):.2f}x the env steps"
    )
    return totals[0], totals[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--behaviors", default="pass,shoot", help="comma-separated, in order")
    parser.add_argument("--seeds", default="0", help="comma-separated recording seeds")
    parser.add_argument("--quick", action="store_true", help="RunConfig.quick() budgets")
    parser.add_argument("--keep", type=Path, help="keep (and reuse) the run folders here")
    parser.add_argument("--jobs", type=int, default=2, help="runs at a time (one core each)")
    args = parser.parse_args()
    behaviors = tuple(b.strip() for b in args.behaviors.split(",") if b.strip())
    seed_list = [int(s) for s in args.seeds.split(",")]
    make = RunConfig.quick if args.quick else RunConfig
    configs = {}
    for seed in seed_list:
        configs.update(_runs(behaviors, seed, make))
    started = time.perf_counter()
    with TemporaryDirectory(prefix="reuse-") as tmp:
        base = args.keep or Path(tmp)
        base.mkdir(parents=True, exist_ok=True)
        order = sorted(configs, key=lambda name: "growing" not in name)  # the longest first
        with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            futures = {k: pool.submit(_run, str(base / k), configs[k]) for k in order}
            results = {k: f.result() for k, f in futures.items()}
    budget = make()
    print(
        f"{', '.join(behaviors)}: {budget.episodes} demonstrations each, modules "
        f"DQNConfig(frames={budget.dqn.frames}), hierarchies {budget.hierarchy.episodes} "
        f"attempts at most, {budget.eval_trials} test attempts"
    )
    totals = [_compare(behaviors, seed, results) for seed in seed_list]
    fewer = sum(growing < empty for growing, empty in totals)
    print(f"\nthe growing repertoire needs fewer env steps at {fewer} of {len(totals)} seeds")
    if args.keep:
        print(f"run folders under {args.keep}")
    print(f"total {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
