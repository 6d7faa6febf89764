"""Every run of a sweep as a task on Ray: finished runs skipped, interrupted ones resumed.

Each run is `learner.loop.run` in its own folder under the sweep's; when it finishes, the task
writes the run's metrics (`learner.sweep.metrics`) to ``metrics.json`` there, atomically, so a
sweep killed at any moment keeps every finished run and a re-run starts only the others (a run
with a ``config.json`` but no metrics resumes from its ledger). Ray is an optional extra
(``pip install -e ".[distributed]"``): `ray.init()` starts a local cluster on the machine's
cores unless an `address` joins an existing one; every task asks for one CPU (a run trains on
one thread, `learner.act.training.one_thread`).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from learner.loop import run
from learner.loop.config import RunConfig
from learner.loop.storage import RunFolder
from learner.loop.sweep import SweepRun
from learner.sweep.grid import SweepPoint
from learner.sweep.metrics import run_metrics
from msl_env.files import atomic_write_text

METRICS = "metrics.json"
INSTALL = 'Ray is not installed: pip install -e ".[distributed]" (or pip install "ray>=2.61")'


def run_sweep(
    out: str | Path,
    base: RunConfig,
    points: list[SweepPoint],
    address: str | None = None,
    cpus: int | None = None,
    on_done: Callable[[SweepPoint, dict | str], None] | None = None,
) -> list[SweepRun | None]:
    """Run every point (skipping finished ones) and return their `SweepRun`s in order; None
    where a run failed (`on_done` gets its error message instead of its metrics)."""
    try:
        import ray
    except ImportError:
        raise ImportError(INSTALL) from None
    out = Path(out)
    results: dict[str, dict | str] = {}
    todo = []
    for point in points:
        _check_settings(out / point.folder, point.config(base))
        finished = out / point.folder / METRICS
        if finished.exists():
            results[point.folder] = json.loads(finished.read_text())
            if on_done is not None:
                on_done(point, results[point.folder])
        else:
            todo.append(point)
    if todo:
        started = not ray.is_initialized()
        if started:
            ray.init(
                address=address,
                num_cpus=cpus if address is None else None,
                include_dashboard=False,
                log_to_driver=False,
                configure_logging=False,
            )
        task = ray.remote(num_cpus=1)(run_one)
        refs = {task.remote(str(out / p.folder), p.config(base).to_dict()): p for p in todo}
        try:
            while refs:
                (ref,), _ = ray.wait(list(refs), num_returns=1)
                point = refs.pop(ref)
                try:
                    results[point.folder] = ray.get(ref)
                except ray.exceptions.RayTaskError as err:
                    results[point.folder] = _one_line(err)
                if on_done is not None:
                    on_done(point, results[point.folder])
        finally:
            if started:
                ray.shutdown()
    return [
        SweepRun(p.folder, p.settings, results[p.folder])
        if isinstance(results[p.folder], dict)
        else None
        for p in points
    ]


def run_one(root: str, config: dict) -> dict:
    """One run of the loop into `root` (resumed if it was started), its metrics written; on
    one core (Ray gives each run one CPU)."""
    folder = RunFolder(root)
    started = folder.root.joinpath("config.json").exists()
    run_config = None if started else RunConfig.from_dict(config)
    run(root, run_config, resume=started, second_core=False)
    metrics = run_metrics(root)
    atomic_write_text(folder.root / METRICS, json.dumps(metrics, indent=2))
    return metrics


def _check_settings(root: Path, config: RunConfig) -> None:
    """A run folder already there must hold a run of exactly these settings."""
    saved = root / "config.json"
    if saved.exists() and json.loads(saved.read_text()) != json.loads(json.dumps(config.to_dict())):
        raise ValueError(
            f"{root} holds a run of other settings than this sweep's; use another --out or "
            "delete that folder"
        )


def _one_line(err: Exception) -> str:
    """A task's error as its last line (Ray's message holds the worker's whole traceback)."""
    lines = [line for line in str(err).strip().splitlines() if line.strip()]
    return lines[-1] if lines else type(err).__name__
