"""A sweep's aggregate: ``sweep.json`` (the format `learner.loop.sweep` reads), ``sweep.md`` (mean
+- spread of every metric per configuration, the seeds pooled) and one figure per swept setting
(each metric's mean and spread against the setting's values, one line per combination of the
other settings): recovery against the number of demonstrations, the sensor noise, occlusion."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from learner.loop.sweep import REPEAT, Group, Sweep, SweepRun, aggregate, write_sweep
from msl_env.files import atomic_open, atomic_write_text

CURVE_METRICS = ("table_one", "recall", "segmentation_f1", "integrated")
"""The per-behaviour metrics drawn against each swept setting (when measured)."""


def write_summary(out: str | Path, runs: list[SweepRun], description: str) -> list[Path]:
    """Write ``sweep.json``, ``sweep.md`` and the curves into `out`; returns the files."""
    out = Path(out)
    sweep = Sweep(runs, description)
    write_sweep(out / "sweep.json", sweep)
    groups = aggregate(sweep)
    written = [out / "sweep.json", out / "sweep.md"]
    atomic_write_text(out / "sweep.md", markdown(sweep, groups))
    for setting in sweep.varied:
        if setting != REPEAT:
            path = out / f"sweep_{setting}.png"
            if _curves(sweep, groups, setting, path):
                written.append(path)
    return written


def markdown(sweep: Sweep, groups: list[Group]) -> str:
    """One row per configuration: its settings, its runs and every metric's mean +- sd."""
    settings = [k for k in sweep.varied if k != REPEAT]
    metrics = sweep.metric_names
    lines = [
        f"# Sweep: {sweep.description}",
        "",
        f"{len(sweep.runs)} runs in {len(groups)} configurations; every cell is the mean +- "
        "standard deviation over the seeds that measured it (n).",
        "",
        "| " + " | ".join([*settings, "runs", *metrics]) + " |",
        "|" + "---|" * (len(settings) + 1 + len(metrics)),
    ]
    for group in groups:
        cells = [json.dumps(group.settings.get(k)) for k in settings] + [str(len(group.runs))]
        for name in metrics:
            stat = group.metrics.get(name)
            cells.append("" if stat is None else f"{stat.mean:.3g} +- {stat.sd:.2g} ({stat.n})")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _curves(sweep: Sweep, groups: list[Group], setting: str, path: Path) -> bool:
    """The curve figure of one swept setting; False when there is nothing to draw."""
    names = [
        m
        for m in sweep.metric_names
        if "." in m
        and m.split(".", 1)[1] in CURVE_METRICS
        and any(m in g.metrics for g in groups)  # a discovery-only sweep measures no success
    ]
    if not names:
        return False
    others = [k for k in sweep.varied if k not in (setting, REPEAT)]
    fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names), 3.0), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        lines: dict[str, list[tuple]] = {}
        for g in groups:
            if name in g.metrics:
                label = ", ".join(f"{k}={g.settings.get(k)}" for k in others) or "mean +- sd"
                lines.setdefault(label, []).append((g.settings.get(setting), g.metrics[name]))
        for label, points in lines.items():
            xs = [_x(x) for x, _ in points]
            ax.errorbar(
                xs,
                [s.mean for _, s in points],
                yerr=[s.sd for _, s in points],
                marker="o",
                capsize=3,
                label=label,
            )
        ax.set_title(name, fontsize=9)
        ax.set_xlabel(setting, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    with atomic_open(path) as fh:
        fig.savefig(fh, format="png", dpi=110)
    plt.close(fig)
    return True


def _x(value) -> float | str:
    """A setting's value on the x axis (booleans as 0/1)."""
    if isinstance(value, bool):
        return float(value)
    return value
