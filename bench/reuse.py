"""Reuse: env steps to acquire the shot with the pass repertoire against an empty repertoire.

Two runs of the whole loop (`learner.loop.loop.run`, ``RunConfig()`` defaults but no media), each in
a folder of its own:

- with the pass repertoire: ``behaviors=("pass", "shoot")``: the shots are watched with the two
  pass modules learned, discovery asks only for what they do not explain, only the new modules
  are trained, then the hierarchy over every module and the kick;
- empty repertoire: ``behaviors=("shoot",)`` with ``seed=1000``: the loop seeds its k-th
  behaviour with ``seed + 1000 k``, so both runs watch the same 41 shots (``record("shoot", 41,
  seed=1000)``) and evaluate on the same seeds (a new module's training seed is its index
  among the behaviour's new modules, so LM3 trains with a different seed in the two runs);
  everything the shot needs is learned from nothing.

Compared: ``summary.json``'s ``behaviors.shoot.training_env_steps`` (`learner.loop.loop`: the new
modules' practice decisions x 2 control steps, plus the hierarchy's env steps; recording and
watching take no env steps of the observer's), the modules each run trained, and the shot's
success (the env's true success, ``eval_trials`` = 100 seeded attempts, the same seeds in both
runs; the inferred result reached in brackets). The ratio printed is empty / with repertoire.
The pass run's own cost is printed but not charged to the shot: it is what the repertoire cost
once.

The two runs are independent and go in parallel (``--jobs``, one torch thread each). Run it
(about 11 minutes: 645 s on a shared 2-core machine; ``--quick`` uses ``RunConfig.quick()``: 12
demonstrations, 3,000 decisions per module, 40 hierarchy attempts, 20 trials; a minute or
two)::

    .venv/bin/python bench/reuse.py [--quick] [--keep DIR] [--jobs 2]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from learner.loop import RunConfig


def _run(root: str, config: RunConfig) -> tuple[dict, float]:
    import contextlib
    import io
    import logging

    import torchrl  # noqa: F401  (its logger exists once imported)

    from learner.loop import run

    logging.getLogger("torchrl").setLevel(logging.WARNING)  # buffer notices, not results

    started = time.perf_counter()
    with contextlib.redirect_stderr(io.StringIO()):  # the loop's progress bars
        summary = run(root, config)
    return summary, time.perf_counter() - started


def _modules(behavior: dict) -> str:
    parts = [f"{name} {e['successes']}/{e['episodes']}" for name, e in behavior["modules"].items()]
    return ", ".join(parts) or "none"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="RunConfig.quick() budgets")
    parser.add_argument("--keep", type=Path, help="keep the two run folders under this folder")
    parser.add_argument("--jobs", type=int, default=2, help="runs in parallel (1 or 2)")
    args = parser.parse_args()
    make = RunConfig.quick if args.quick else RunConfig
    configs = {
        "with pass repertoire": make(behaviors=("pass", "shoot"), media=False),
        "empty repertoire": make(behaviors=("shoot",), seed=1000, media=False),
    }
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="reuse-") as tmp:
        base = args.keep or Path(tmp)
        roots = {k: str(base / k.split()[0]) for k in configs}
        with ProcessPoolExecutor(max_workers=max(1, min(args.jobs, 2))) as pool:
            futures = {k: pool.submit(_run, roots[k], c) for k, c in configs.items()}
            results = {k: f.result() for k, f in futures.items()}
    budget = configs["empty repertoire"]
    print(
        f"shot acquisition, {budget.episodes} shots watched (seed 1000), modules "
        f"DQNConfig(frames={budget.dqn.frames}), hierarchy {budget.hierarchy.episodes} attempts, "
        f"{budget.eval_trials} test attempts"
    )
    steps = {}
    for name, (summary, seconds) in results.items():
        shoot = summary["behaviors"]["shoot"]
        h = shoot["hierarchy"]
        steps[name] = shoot["training_env_steps"]
        print(
            f"  {name:<21} existing {shoot['discovery']['existing']}, new "
            f"{shoot['discovery']['new']} (trained: {_modules(shoot)}); shot "
            f"{h['successes']}/{h['episodes']} (result {h['result_reached']}); env steps "
            f"{steps[name]}  [run {seconds:.0f} s]"
        )
        if "pass" in summary["behaviors"]:
            p = summary["behaviors"]["pass"]
            print(
                f"  {'':<21} (the repertoire: pass modules {_modules(p)}, pass "
                f"{p['hierarchy']['successes']}/{p['hierarchy']['episodes']}, "
                f"{p['training_env_steps']} env steps, not charged to the shot)"
            )
    ratio = steps["empty repertoire"] / steps["with pass repertoire"]
    print(f"empty / with repertoire: {ratio:.2f}x the env steps")
    if args.keep:
        print(f"run folders: {', '.join(roots.values())}")
    print(f"total {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
