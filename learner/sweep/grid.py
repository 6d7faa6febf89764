"""The runs of a sweep: every recording seed times every point of the settings grid.

A grid names dotted `RunConfig` fields and their values (``env.sensor.noise_scale=0.5,1,2,4``,
``episodes=1,5,10,20,41``, ``env.sensor.occlusion=true,false``); a sweep runs each combination at
each seed, in a folder named after its settings, so a re-run finds every run where it left it.
"""

from __future__ import annotations

import itertools
import json
from dataclasses import dataclass
from typing import Any

from learner.loop.config import RunConfig


@dataclass(frozen=True)
class SweepPoint:
    """One run of a sweep: its settings (dotted names, the seed among them) and its folder."""

    settings: dict[str, Any]

    @property
    def folder(self) -> str:
        """A folder name made of the settings, e.g. ``episodes-10__seed-3``."""
        return "__".join(f"{k}-{_text(v)}" for k, v in self.settings.items())

    def config(self, base: RunConfig) -> RunConfig:
        return base.with_settings(self.settings)


def parse_seeds(text: str) -> list[int]:
    """``0-4`` or ``0,3,7`` as a list of seeds."""
    try:
        if "-" in text.strip("-"):
            low, high = (int(x) for x in text.split("-"))
            seeds = list(range(low, high + 1))
        else:
            seeds = [int(x) for x in text.split(",")]
    except ValueError:
        raise ValueError(f"seeds must be a range a-b or a list a,b,c; got {text!r}") from None
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds {text!r} name no seed or one twice")
    return seeds


def parse_grid(items: list[str]) -> dict[str, list[Any]]:
    """``KEY=V1,V2,...`` items as {key: values}; each value is read as JSON when it parses
    (numbers, true/false), as text otherwise."""
    grid: dict[str, list[Any]] = {}
    for item in items:
        key, sep, raw = item.partition("=")
        if not sep or not key or not raw:
            raise ValueError(f"--grid needs KEY=V1,V2,...; got {item!r}")
        if key == "seed":
            raise ValueError("the seeds are given by --seeds, not --grid")
        if key in grid:
            raise ValueError(f"--grid names {key!r} twice")
        grid[key] = [_value(v) for v in raw.split(",")]
    return grid


def sweep_points(seeds: list[int], grid: dict[str, list[Any]], base: RunConfig) -> list[SweepPoint]:
    """Every grid combination at every seed (seeds innermost), each checked against `base` so a
    bad name or value fails before anything runs."""
    points = []
    for values in itertools.product(*grid.values()):
        for seed in seeds:
            point = SweepPoint({**dict(zip(grid, values, strict=True)), "seed": seed})
            point.config(base)
            points.append(point)
    return points


def _value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def _text(value: Any) -> str:
    return str(value).lower() if isinstance(value, bool) else str(value)
