"""The numbers a sweep measures on one finished run, read from the run folder's own files.

Per behaviour B (None where the run did not measure it: a discovery-only run trains nothing, a
behaviour outside the paper has no Table I, a user's demonstrator declares no sub-goals):

=====================  =========================================================================
``B.table_one``        1 when the repertoire after watching B holds the paper's modules of B
                       (`learner.report.table_one.recovered`), else 0
``B.recall``           discovery's recall of the declared sub-goals (`learner.discovery.scoring`)
``B.precision``        the share of B's new modules that belong to a declared sub-goal
``B.segmentation_f1``  remarkable points against the true phase boundaries
``B.module_min``       the lowest success rate of B's new modules (random starts)
``B.integrated``       the integrated behaviour's success rate (the env's own success)
``B.env_steps``        env steps spent acquiring B (practice of its new modules and hierarchy)
=====================  =========================================================================

and ``wall``, the run's seconds.
"""

from __future__ import annotations

from pathlib import Path

from learner.loop.storage import RunFolder
from learner.report.table_one import recovered


def run_metrics(root: str | Path) -> dict[str, float | None]:
    """Every metric of the finished run in `root`."""
    folder = RunFolder(root)
    summary = folder.read_json("summary.json")
    out: dict[str, float | None] = {}
    for behavior, entry in summary["behaviors"].items():
        out.update({f"{behavior}.{k}": v for k, v in _behavior(folder, behavior, entry).items()})
    out["wall"] = round(float(summary.get("seconds", 0.0)), 1)
    return out


def _behavior(folder: RunFolder, behavior: str, entry: dict) -> dict[str, float | None]:
    disc = folder.read_json_if_any("discovery", f"{behavior}.json")
    if disc is None:  # stopped after recording
        return {}
    new = [folder.read_spec(n) for n in disc["new"]]
    reused = [folder.read_spec(n) for n in disc["existing"] if folder.spec(n).exists()]
    found = recovered(behavior, new, reused)
    score = disc.get("score")
    modules = [m["success_rate"] for m in entry.get("modules", {}).values()]
    hierarchy = entry.get("hierarchy")
    trained = "stopped_after" not in entry or entry["stopped_after"] != "discover"
    return {
        "table_one": None if found is None else float(found),
        "recall": score["recall"] if score else None,
        "precision": score["module_precision"] if score else None,
        "segmentation_f1": (disc.get("segmentation") or {}).get("f1"),
        "module_min": min(modules) if modules else None,
        "integrated": hierarchy["success_rate"] if hierarchy else None,
        "env_steps": float(entry.get("training_env_steps", 0)) if trained else None,
    }
