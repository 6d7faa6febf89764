"""The configuration of a run: every section of the method under one `RunConfig`.

A run folder's ``config.json`` is `RunConfig.to_dict()`; `RunConfig.from_dict` rebuilds it (and
any TOML or ``--set`` override of it) through `msl_env.settings.from_dict`, which refuses an
unknown key by name.
"""

from __future__ import annotations

import dataclasses
from dataclasses import asdict, dataclass, field
from typing import Any

from learner.act.dqn import DQNConfig
from learner.act.options import HierarchyConfig
from learner.act.practice import PracticeConfig
from learner.discovery.config import DiscoveryConfig
from learner.observe.watcher import WatchConfig
from msl_env.settings import from_dict


@dataclass(frozen=True)
class RunConfig:
    """One run of the whole system; saved as ``config.json`` in the run folder."""

    behaviors: tuple[str, ...] = ("pass", "shoot")
    """Behaviours watched and acquired, in order."""
    episodes: int = 41
    """Demonstrations watched per behaviour (the paper's 41)."""
    seed: int = 0
    """Seed of everything (recording, training, evaluation)."""
    demonstrator: str | None = None
    """A user's demonstrator (registered name or ``module:Class``) instead of the scripted one."""
    eval_trials: int = 100
    """Seeded attempts of every evaluation."""
    watch: WatchConfig = field(default_factory=WatchConfig)
    discovery: DiscoveryConfig = field(default_factory=DiscoveryConfig)
    dqn: DQNConfig = field(default_factory=DQNConfig)
    practice: PracticeConfig = field(default_factory=PracticeConfig)
    hierarchy: HierarchyConfig = field(default_factory=HierarchyConfig)
    media: bool = True
    """Render GIFs of the learned behaviours."""

    @classmethod
    def quick(cls, **overrides: Any) -> RunConfig:
        """The smoke-test profile: fewer demonstrations, budgets and trials (about 2 minutes)."""
        base = cls(
            episodes=12,
            eval_trials=20,
            dqn=DQNConfig(
                frames=3_000, init_random_frames=500, eval_every=10**9, checkpoint_every=1_024
            ),
            hierarchy=HierarchyConfig(episodes=40),
            media=False,
        )
        return dataclasses.replace(base, **overrides)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunConfig:
        """Rebuild a saved configuration (unknown keys raise ValueError naming them)."""
        return from_dict(cls, data)
