"""The configuration of a run: every section of the method under one `RunConfig`.

A run folder's ``config.json`` is `RunConfig.to_dict()`; `RunConfig.from_dict` rebuilds it (and
any TOML or ``--set`` override of it) through `msl_env.settings.from_dict`, which refuses an
unknown key by name.
"""

from __future__ import annotations

import dataclasses
from dataclasses import asdict, dataclass, field
from typing import Any

from demonstrators.recorder import DEFAULT_CAST
from learner.act.dqn import DQNConfig
from learner.act.options import HierarchyConfig
from learner.act.practice import PracticeConfig
from learner.discovery.config import DiscoveryConfig
from learner.observe.watcher import WatchConfig
from msl_env import SoccerConfig
from msl_env.settings import from_dict

STOPS = ("record", "discover", "train")
"""The stages after which a run may stop (`RunConfig.stop_after`)."""


@dataclass(frozen=True)
class RunConfig:
    """One run of the whole system; saved as ``config.json`` in the run folder."""

    behaviors: tuple[str, ...] = ("pass", "shoot")
    """Behaviours watched and acquired, in order."""
    episodes: int = 41
    """Demonstrations recorded per behaviour (the paper's 41); given `demos` have their own."""
    seed: int = 0
    """Seed of everything (recording, training, evaluation)."""
    demonstrator: str | None = None
    """A user's demonstrator (registered name or ``module:Class``) instead of the scripted one."""
    demos: str | None = None
    """Demonstrations to watch instead of recording them: a folder of ``<behavior>.npz`` files,
    or a comma-separated list of ``.npz`` files (each one's metadata names its behaviour), as
    ``msl-learn observe`` or ``teach`` writes them (`learner.loop.demos`)."""
    eval_trials: int = 100
    """Seeded attempts of every evaluation."""
    watch: WatchConfig = field(default_factory=WatchConfig)
    discovery: DiscoveryConfig = field(default_factory=DiscoveryConfig)
    dqn: DQNConfig = field(default_factory=DQNConfig)
    practice: PracticeConfig = field(default_factory=PracticeConfig)
    hierarchy: HierarchyConfig = field(default_factory=HierarchyConfig)
    env: SoccerConfig = field(default_factory=SoccerConfig)
    """The world: field, robots, camera (``--set env.sensor.noise_scale=2``,
    ``--set env.sensor.occlusion=false``); demonstrations are recorded and practised in it."""
    media: bool = True
    """Render GIFs of the learned behaviours."""
    stop_after: str | None = None
    """Stop every behaviour after this stage (``record``, ``discover``, ``train``; None: the
    whole loop). A run that stops after discovery watches each later behaviour with the specs
    found before it, untrained, suppressing attention by their proxy values."""

    def __post_init__(self) -> None:
        if not self.behaviors:
            raise ValueError("behaviors must name at least one behaviour")
        if len(set(self.behaviors)) != len(self.behaviors):
            raise ValueError(f"behaviors {self.behaviors} name a behaviour twice")
        unknown = [b for b in self.behaviors if b not in DEFAULT_CAST]
        if unknown and self.demonstrator is None and self.demos is None:
            raise ValueError(
                f"unknown behaviour {unknown[0]!r}; known: {sorted(DEFAULT_CAST)} (or give a "
                "demonstrator of your own, which then plays every behaviour, or demos)"
            )
        if self.demos is not None and self.demonstrator is not None:
            raise ValueError(
                f"demos {self.demos!r} and demonstrator {self.demonstrator!r} exclude each "
                "other: given demonstrations are not recorded"
            )
        if self.stop_after not in (None, *STOPS):
            raise ValueError(f"stop_after must be one of {STOPS} or None, got {self.stop_after!r}")
        for name in ("episodes", "eval_trials"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be a positive int, got {value!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be a non-negative int, got {self.seed!r}")

    @classmethod
    def quick(cls, **overrides: Any) -> RunConfig:
        """The smoke-test profile: fewer demonstrations, budgets and trials (about 2 minutes), and
        no second training on a narrowed goal (`PracticeConfig.narrow_below`)."""
        base = cls(
            episodes=12,
            eval_trials=20,
            dqn=DQNConfig(
                frames=3_000, init_random_frames=500, eval_every=10**9, checkpoint_every=1_024
            ),
            hierarchy=HierarchyConfig(episodes=40),
            practice=PracticeConfig(narrow_below=None),  # its modules' failures are the budget's
            media=False,
        )
        return dataclasses.replace(base, **overrides)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def with_settings(self, settings: dict[str, Any]) -> RunConfig:
        """This configuration with dotted fields replaced (``{"dqn.frames": 30000,
        "env.sensor.occlusion": False}``); an unknown name raises ValueError naming it."""
        data = self.to_dict()
        for key, value in settings.items():
            *path, name = key.split(".")
            node = data
            for part in path:
                if not isinstance(node.get(part), dict):
                    raise ValueError(f"unknown setting {key!r}: {part!r} is not a section")
                node = node[part]
            if name not in node:
                raise ValueError(f"unknown setting {key!r}: no field {name!r} there")
            node[name] = value
        return RunConfig.from_dict(data)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunConfig:
        """Rebuild a saved configuration (unknown keys raise ValueError naming them)."""
        return from_dict(cls, data)
