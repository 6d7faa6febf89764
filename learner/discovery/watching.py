"""Watching a recorded set online, with a discovery decision after every episode.

`watch` feeds each episode to the observer one sample at a time (`learner.observe.Watcher`:
attention, suppression by the modules already learned), and after each episode adds it to the
online discovery (`OnlineDiscovery`) and logs whether a new module is warranted yet.
The last decision is the discovery over every watched episode.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

from demonstrators import DemonstrationSet
from learner.discovery.config import DiscoveryConfig
from learner.discovery.selection import DiscoveryResult, OnlineDiscovery
from learner.observe.feature_noise import CameraNoise
from learner.observe.suppression import ValueModule
from learner.observe.watcher import EpisodeTrace, WatchConfig, Watcher


@dataclass
class Watched:
    """What watching a set gave: every episode's trace, the decision logged after each episode
    (``episode``, ``warranted``, ``spaces``) and the last decision's full result."""

    traces: list[EpisodeTrace]
    decisions: list[dict]
    found: DiscoveryResult


def watch(
    dataset: DemonstrationSet,
    existing: list[ValueModule],
    watch_config: WatchConfig,
    discovery: DiscoveryConfig,
    camera: CameraNoise,
    first_index: int = 1,
    on_episode: Callable[[int], None] | None = None,
) -> Watched:
    """Watch the recorded episodes online, the `existing` modules suppressing attention; new
    modules are named from ``LM{first_index}``. `on_episode(i)` follows each episode."""
    if dataset.n_episodes == 0:
        raise ValueError(f"the {dataset.behavior!r} demonstrations hold no episode to watch")
    watcher = Watcher(watch_config, camera, list(existing))
    online = OnlineDiscovery(watch_config, discovery, list(existing), dataset.behavior, first_index)
    decisions = []
    for i in range(dataset.n_episodes):
        for row in dataset.episode(i).observations:
            watcher.observe(row)
        online.add(watcher.end_episode())
        found = online.result()
        decisions.append(
            {
                "episode": i + 1,
                "warranted": len(found.specs),
                "spaces": [list(s.variable_names) for s in found.specs],
            }
        )
        if on_episode is not None:
            on_episode(i)
    return Watched(watcher.traces, decisions, found)


def stable_since(decisions: list[dict]) -> int | None:
    """The first episode after which the discovered spaces never changed again."""
    if not decisions:
        return None
    final = decisions[-1]["spaces"]
    since = decisions[-1]["episode"]
    for entry in reversed(decisions):
        if entry["spaces"] != final:
            break
        since = entry["episode"]
    return since


def discovery_summary(result: DiscoveryResult, top: int = 12) -> list[dict]:
    """Every selection round as JSON: the share of remarkable samples, the `top` scores, each
    single variable's information, the chosen space and its spec."""
    return [
        {
            "remarkable_share": r.remarkable_share,
            "scores": [asdict(s) for s in r.scores[:top]],
            "single": {s.space[0]: s.corrected for s in r.scores if len(s.space) == 1},
            "chosen": asdict(r.chosen) if r.chosen else None,
            "spec": r.spec.to_dict() if r.spec else None,
        }
        for r in result.rounds
    ]
