"""A sweep's aggregate: many runs of the loop that differ in their settings, in one file.

A sweep (seeds, or a parameter grid times seeds) writes ``sweep.json`` into a run folder with
`write_sweep`; the report (`learner.report`) shows it when the folder holds one:

```
{"format": "msl-sweep", "format_version": 1, "description": "20 recording seeds",
 "runs": [{"folder": "seed-0", "settings": {"seed": 0, "watch.threshold": 0.2},
           "metrics": {"pass.integrated": 0.88, "pass.env_steps": 276988, ...}}, ...]}
```

`folder` is the run's folder relative to the one holding the file, `settings` the values that
define the run (dotted `RunConfig` names), `metrics` any named numbers measured on it (None:
not measured in that run). Runs whose settings differ only in ``seed`` are repeats: `aggregate`
pools them into one group, with each metric's count, mean, spread and range.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from msl_env.files import atomic_write_text

FORMAT = "msl-sweep"
FORMAT_VERSION = 1
REPEAT = "seed"
"""The setting whose values make repeats of one configuration."""


@dataclass(frozen=True)
class SweepRun:
    folder: str
    settings: dict[str, Any]
    metrics: dict[str, float | None]


@dataclass(frozen=True)
class Statistic:
    """One metric over a group's runs that measured it."""

    n: int
    mean: float
    sd: float
    low: float
    high: float


@dataclass(frozen=True)
class Group:
    """The runs of one configuration (settings without the seed)."""

    settings: dict[str, Any]
    runs: list[str]
    metrics: dict[str, Statistic]


@dataclass(frozen=True)
class Sweep:
    runs: list[SweepRun]
    description: str = ""

    @property
    def varied(self) -> list[str]:
        """The settings whose values differ between runs, in first-seen order."""
        names = dict.fromkeys(k for r in self.runs for k in r.settings)
        return [k for k in names if len({json.dumps(r.settings.get(k)) for r in self.runs}) > 1]

    @property
    def metric_names(self) -> list[str]:
        return list(dict.fromkeys(m for r in self.runs for m in r.metrics))


def write_sweep(path: Path, sweep: Sweep) -> None:
    """Write `sweep` as ``sweep.json`` at `path` (atomically)."""
    data = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "description": sweep.description,
        "runs": [asdict(r) for r in sweep.runs],
    }
    atomic_write_text(path, json.dumps(data, indent=2))


def read_sweep(path: Path) -> Sweep:
    """The sweep at `path`; a file that is not one raises ValueError naming it and the fault."""
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"{path} is damaged (not JSON: {err})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"{path} is not a {FORMAT!r} file")
    if data.get("format_version") != FORMAT_VERSION:
        raise ValueError(
            f"{path} has format version {data.get('format_version')!r}, "
            f"this package reads {FORMAT_VERSION}"
        )
    runs = data.get("runs")
    if not isinstance(runs, list) or not runs:
        raise ValueError(f"{path} lists no runs")
    out = []
    for k, run in enumerate(runs):
        try:
            folder, settings, metrics = run["folder"], run["settings"], run["metrics"]
        except (TypeError, KeyError) as err:
            raise ValueError(f"{path}: run {k} lacks {err}") from None
        bad = [m for m, v in metrics.items() if v is not None and not _number(v)]
        if not isinstance(settings, dict) or bad:
            raise ValueError(f"{path}: run {k} ({folder}) has a metric that is not a number: {bad}")
        out.append(SweepRun(str(folder), settings, metrics))
    return Sweep(out, str(data.get("description", "")))


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def aggregate(sweep: Sweep) -> list[Group]:
    """The sweep's runs pooled by configuration (their settings without `REPEAT`), in order."""
    groups: dict[str, list[SweepRun]] = {}
    for run in sweep.runs:
        key = {k: v for k, v in run.settings.items() if k != REPEAT}
        groups.setdefault(json.dumps(key, sort_keys=True), []).append(run)
    out = []
    for key, members in groups.items():
        metrics = {}
        for name in dict.fromkeys(m for r in members for m in r.metrics):
            values = [r.metrics[name] for r in members if r.metrics.get(name) is not None]
            if values:
                mean = sum(values) / len(values)
                sd = math.sqrt(sum((v - mean) ** 2 for v in values) / max(len(values) - 1, 1))
                metrics[name] = Statistic(len(values), mean, sd, min(values), max(values))
        out.append(Group(json.loads(key), [r.folder for r in members], metrics))
    return out
