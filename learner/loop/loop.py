"""The online learning loop: one behaviour after another, each reusing what came before.

For each behaviour in `RunConfig.behaviors` (default: pass, then shoot) the stages of
`learner.loop.stages` run in turn (record, discover, train, integrate, media), the next behaviour
starting with the grown repertoire. Everything lands in the run folder (`learner.loop.storage`);
`run(resume=True)` (``msl-learn run --resume RUN``) skips the stages its ledger marks done. The
report (`learner.report.write_report`) is written from the finished folder.
"""

from __future__ import annotations

import time
from pathlib import Path

from learner import seeds
from learner.act.cores import two_cores
from learner.act.training import one_thread
from learner.loop.config import RunConfig
from learner.loop.demos import given_demos
from learner.loop.stages import BehaviorStages
from learner.loop.storage import RunFolder


def run(
    root: str | Path,
    config: RunConfig | None = None,
    resume: bool = False,
    second_core: bool = True,
) -> dict:
    """Run (or resume) the whole loop into `root`; returns the summary. With `second_core`,
    every evaluation shares its attempts with a worker process (`learner.act.cores`: the same
    outcomes, in about half the wall)."""
    folder = RunFolder(root)
    if resume:
        config = RunConfig.from_dict(folder.read_json("config.json"))
    elif folder.done():
        raise ValueError(f"{folder.root} already holds a run; use --resume or another folder")
    config = config or RunConfig()
    if config.demos is not None and not resume:
        given_demos(config.demos, config.behaviors)  # every file checked before anything is learned
    folder.write_json(config.to_dict(), "config.json")
    env_config = config.env
    summary = (resume and folder.read_json_if_any("summary.json")) or {}
    summary.setdefault("behaviors", {})
    with one_thread(), two_cores(second_core):
        for index, behavior in enumerate(config.behaviors):
            started = time.perf_counter()
            seed = config.seed + seeds.BEHAVIOR_STRIDE * index
            stages = BehaviorStages(folder, config, env_config, behavior, seed)
            summary["behaviors"][behavior] = stages.run()
            summary["seconds"] = summary.get("seconds", 0.0) + time.perf_counter() - started
            folder.write_json(summary, "summary.json")
    return summary
