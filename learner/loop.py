"""The online learning loop: watch, discover, practise, integrate, report; one behaviour at a time.

For each behaviour in `RunConfig.behaviors` (default: pass, then shoot):

1. **watch** the demonstrations (recorded with the scripted cast, or a user's demonstrator) one
   sample at a time (`learner.watcher.Watcher`), with attention suppressed by the modules already
   in the repertoire; after every episode the observer asks whether a new module is warranted
   yet (`learner.discovery.OnlineDiscovery`: each episode's counts are added to the
   histograms once) and logs the answer;
2. **discover**: the new modules are the last decision's, then the behaviour's result is
   inferred (`learner.outcome`);
3. **train** each new module by DQN in the observer's body (`learner.modules`), into the
   repertoire (`learner.repertoire`);
4. **integrate**: train the options hierarchy over *every* module in the repertoire and the kick
   (`learner.hierarchy`), evaluate it over `eval_trials` seeded attempts, and store it;
5. the next behaviour starts with the grown repertoire.

Everything lands in the run folder (layout in docs/architecture.md). Every stage writes its
outputs atomically and is recorded in ``state.json`` when done, so `run(resume=True)` (``msl-learn
run --resume RUN``) skips finished stages; module training also resumes mid-way from its
checkpoint.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from demonstrators import DemonstrationSet, record
from learner.discovery import DiscoveryConfig, DiscoveryResult, OnlineDiscovery
from learner.feature_noise import CameraNoise
from learner.features import FEATURES, KIND, feature_index
from learner.hierarchy import Hierarchy, HierarchyConfig, OptionsTask, save_hierarchy
from learner.modules import (
    BehaviorModule,
    DQNConfig,
    evaluate,
    load_module,
    save_module,
    train_module,
)
from learner.outcome import infer_result
from learner.practice import PracticeConfig
from learner.primitives import DECISION_REPEAT
from learner.repertoire import Repertoire, atomic_write_text
from learner.segmentation import SegmentationScore, remarkable_points, score, true_boundaries
from learner.spec import ModuleSpec
from learner.watcher import EpisodeTrace, WatchConfig, Watcher
from msl_env import SoccerConfig

CANDIDATES = tuple(name for name in FEATURES if KIND[name] != "speed")
"""Default candidate variables: the geometric relations (the paper's kind of state variable).
``ball_speed`` is a feature but not a default candidate: with it, discovery adds "ball at rest"
to the approach and the turn (docs/method.md)."""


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
    discovery: DiscoveryConfig = field(
        default_factory=lambda: DiscoveryConfig(variables=CANDIDATES)
    )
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


_SECTIONS = {
    "watch": WatchConfig,
    "discovery": DiscoveryConfig,
    "dqn": DQNConfig,
    "practice": PracticeConfig,
    "hierarchy": HierarchyConfig,
}


def config_from_dict(data: dict[str, Any]) -> RunConfig:
    """Rebuild a saved RunConfig (nested sections and tuples restored)."""
    from learner.attention import AttentionConfig
    from learner.motion import MotionConfig
    from learner.suppression import SuppressionConfig

    kwargs = dict(data)
    for key, cls in _SECTIONS.items():
        if key in kwargs:
            section = dict(kwargs[key])
            if key == "watch":
                section["attention"] = AttentionConfig(**section["attention"])
                section["suppression"] = SuppressionConfig(**section["suppression"])
                section["motion"] = MotionConfig(**section["motion"])
            kwargs[key] = cls(
                **{k: tuple(v) if isinstance(v, list) else v for k, v in section.items()}
            )
    kwargs["behaviors"] = tuple(kwargs.get("behaviors", ()))
    return RunConfig(**kwargs)


class RunFolder:
    """Paths and the stage ledger of a run."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.repertoire = Repertoire(self.root / "repertoire")

    def path(self, *parts: str) -> Path:
        p = self.root.joinpath(*parts)
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def done(self) -> set[str]:
        ledger = self.root / "state.json"
        return set(json.loads(ledger.read_text())["done"]) if ledger.exists() else set()

    def mark(self, stage: str) -> None:
        done = sorted(self.done() | {stage})
        atomic_write_text(self.root / "state.json", json.dumps({"done": done}, indent=2))

    def write_json(self, data: Any, *parts: str) -> None:
        atomic_write_text(self.path(*parts), json.dumps(data, indent=2, default=_json_default))

    def read_json(self, *parts: str) -> Any:
        return json.loads(self.root.joinpath(*parts).read_text())


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if dataclasses.is_dataclass(value):
        return asdict(value)
    raise TypeError(f"cannot serialise {type(value).__name__}")


def _progress(iterable: Iterable, desc: str, total: int | None = None):
    return tqdm(iterable, desc=desc, total=total, leave=False, dynamic_ncols=True)


# ------------------------------------------------------------------------------------ stages
def watch(
    dataset: DemonstrationSet,
    existing: list[BehaviorModule],
    config: RunConfig,
    camera: CameraNoise,
    first_index: int = 1,
) -> tuple[list[EpisodeTrace], list[dict], DiscoveryResult]:
    """Watch the recorded episodes online; after each, log whether a new module is warranted
    (`OnlineDiscovery`: the episode's counts are added once). Returns the traces, the logged
    decisions and the last decision's full result (the discovery over every episode)."""
    if dataset.n_episodes == 0:
        raise ValueError(f"the {dataset.behavior!r} demonstrations hold no episode to watch")
    watcher = Watcher(config.watch, camera, list(existing))
    online = OnlineDiscovery(
        config.watch, config.discovery, list(existing), dataset.behavior, first_index
    )
    decisions = []
    for i in _progress(range(dataset.n_episodes), f"watch {dataset.behavior}"):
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
    return watcher.traces, decisions, found


def segmentation_summary(
    dataset: DemonstrationSet,
    traces: list[EpisodeTrace],
    existing: list,
    watch: WatchConfig,
    margin: int = 10,
) -> dict:
    """The remarkable points against the demonstrator's true phase boundaries (ground truth the
    learner never used), within `margin` samples."""
    total = SegmentationScore(0, 0, 0)
    for i, trace in enumerate(traces):
        points = remarkable_points(trace, existing, watch)
        total = total + score(
            points, true_boundaries(dataset.episode(i).phases["passer"], margin), margin
        )
    return {
        "precision": total.precision,
        "recall": total.recall,
        "f1": total.f1,
        "boundaries": total.true_positives + total.false_negatives,
        "margin_s": margin * dataset.metadata["dt"],
    }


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


def with_observed_starts(
    traces: list[EpisodeTrace], specs: list[ModuleSpec], watch: WatchConfig
) -> list[ModuleSpec]:
    """`specs` carrying, as ``provenance["starts"]``, the demonstrator's variables at the start
    of each observed segment that reached the spec's goal: the last remarkable sample at least
    two windows before the arrival (or the episode's first acting sample), or the first sample
    after it with the ball seen (a start is placed relative to it) and the goal not yet
    reached; a segment without such a sample gives no start. A start may lie outside the
    module's initiation set (a turn's segment often starts on the approach's last stretch,
    before the ball is held); practice enforces only the kept variables that held at the
    start. Moving the starts into the initiation set was measured and reverted: the turn
    reached 73 and 81 of 100 trials instead of 95 and 99 (seeds 0 and 1). Practice starts half
    its attempts like these (`PracticeConfig.observed_share`)."""
    window = watch.attention.window
    ball = [feature_index("ball_distance"), feature_index("ball_angle")]
    remarkable_of = [trace.remarkable([], watch) for trace in traces]  # the same for every spec
    out = []
    for spec in specs:
        starts = []
        for trace, remarkable in zip(traces, remarkable_of, strict=True):
            goal = spec.in_goal(trace.features)
            arrivals = np.flatnonzero(goal & remarkable)
            if arrivals.size == 0:
                continue
            t = int(arrivals[0])
            before = np.flatnonzero(remarkable[: max(t - 2 * window, 0)])
            acting = np.flatnonzero(trace.acting(watch))
            s = int(before[-1]) if before.size else int(acting[0]) if acting.size else 0
            f = trace.features[s : t + 1]
            placeable = np.flatnonzero(np.isfinite(f[:, ball]).all(axis=1) & ~goal[s : t + 1])
            if placeable.size:
                starts.append(f[int(placeable[0])].tolist())
        out.append(dataclasses.replace(spec, provenance={**spec.provenance, "starts": starts}))
    return out


def run(root: str | Path, config: RunConfig | None = None, resume: bool = False) -> dict:
    """Run (or resume) the whole loop into `root`; returns the summary."""
    torch.set_num_threads(1)
    folder = RunFolder(root)
    if resume:
        config = config_from_dict(folder.read_json("config.json"))
    elif folder.done():
        raise ValueError(f"{folder.root} already holds a run; use --resume or another folder")
    config = config or RunConfig()
    folder.write_json(config.to_dict(), "config.json")
    env_config = SoccerConfig()
    has_summary = resume and (folder.root / "summary.json").exists()
    summary = folder.read_json("summary.json") if has_summary else {}
    summary.setdefault("behaviors", {})
    for index, behavior in enumerate(config.behaviors):
        started = time.perf_counter()
        stages = _Stages(folder, config, env_config, behavior, seed=config.seed + 1000 * index)
        summary["behaviors"][behavior] = stages.run()
        summary["seconds"] = summary.get("seconds", 0.0) + time.perf_counter() - started
        folder.write_json(summary, "summary.json")
    from learner.report.report import write_report

    write_report(folder.root)
    return summary


class _Stages:
    """The stages of one behaviour; each is skipped when the ledger says it is done."""

    def __init__(
        self,
        folder: RunFolder,
        config: RunConfig,
        env_config: SoccerConfig,
        behavior: str,
        seed: int,
    ):
        self.folder, self.config, self.env_config = folder, config, env_config
        self.behavior, self.seed = behavior, seed

    def _once(self, stage: str, work) -> None:
        name = f"{self.behavior}:{stage}"
        if name not in self.folder.done():
            work()
            self.folder.mark(name)

    def run(self) -> dict:
        self._once("record", self.record)
        dataset = DemonstrationSet.load(self.folder.path("demos", f"{self.behavior}.npz"))
        self._once("discover", lambda: self.discover(dataset))
        disc = self.folder.read_json("discovery", f"{self.behavior}.json")
        modules = {}
        for k, name in enumerate(disc["new"]):
            self._once(f"train:{name}", lambda name=name, k=k: self.train(name, k))
            modules[name] = self.folder.read_json("training", f"{name}.json")["evaluation"]
        self._once("hierarchy", lambda: self.integrate(dataset))
        if self.config.media:
            from learner.report.media import render_behavior

            self._once(
                "media",
                lambda: render_behavior(self.folder, self.behavior, self.env_config, self.config),
            )
        return {
            "discovery": {k: disc[k] for k in ("existing", "new", "stable_since_episode")},
            "modules": modules,
            "hierarchy": self.folder.read_json("hierarchy", f"{self.behavior}.json")["evaluation"],
            "training_env_steps": _acquisition_steps(self.folder, self.behavior, disc["new"]),
        }

    def record(self) -> None:
        with tqdm(total=self.config.episodes, desc=f"record {self.behavior}", leave=False) as bar:
            dataset = record(
                self.behavior,
                self.config.episodes,
                seed=self.seed,
                demonstrator=self.config.demonstrator,
                on_episode=lambda _: bar.update(),
            )
        dataset.save(self.folder.path("demos", f"{self.behavior}.npz"))

    def discover(self, dataset: DemonstrationSet) -> None:
        config, folder = self.config, self.folder
        existing = [load_module(folder.repertoire, n) for n in _module_names(folder)]
        camera = CameraNoise.from_sensor(self.env_config.sensor)
        traces, decisions, found = watch(dataset, existing, config, camera, len(existing) + 1)
        result = infer_result(traces, config.discovery, self.behavior)
        if result is None:
            raise ValueError(f"no common result found in the {self.behavior!r} demonstrations")
        specs = with_observed_starts(traces, found.specs, config.watch)
        for spec in specs:
            atomic_write_text(folder.path("specs", f"{spec.name}.json"), spec.to_json())
        atomic_write_text(folder.path("specs", f"result_{self.behavior}.json"), result.to_json())
        summary = {
            "behavior": self.behavior,
            "existing": [m.name for m in existing],
            "new": [s.name for s in specs],
            "rounds": discovery_summary(found),
            "online": decisions,
            "stable_since_episode": stable_since(decisions),
            "result": result.to_dict(),
            "segmentation": segmentation_summary(dataset, traces, existing, config.watch),
        }
        folder.write_json(summary, "discovery", f"{self.behavior}.json")
        _save_traces(folder, self.behavior, traces, existing, config)

    def train(self, name: str, index: int) -> None:
        config, folder = self.config, self.folder
        spec = ModuleSpec.from_json(folder.path("specs", f"{name}.json").read_text())
        with tqdm(total=config.dqn.frames, desc=f"train {name}", leave=False) as bar:
            module = train_module(
                spec,
                config.dqn,
                config.practice,
                self.env_config,
                seed=self.seed + index,
                checkpoint=folder.path("checkpoints", f"{name}.pt"),
                on_progress=bar.update,
            )
        evaluation = evaluate(
            module,
            config.eval_trials,
            seed=30_000 + self.seed,
            practice=config.practice,
            env_config=self.env_config,
        )
        save_module(folder.repertoire, module, evaluation)
        folder.write_json(
            {
                "stats": asdict(module.stats),
                "evaluation": evaluation,
                "env_steps": module.stats.frames * DECISION_REPEAT,
            },
            "training",
            f"{name}.json",
        )

    def integrate(self, dataset: DemonstrationSet) -> None:
        """Train the hierarchy over every learned module; the other robots play the parts they
        played in the demonstrations."""
        config, folder = self.config, self.folder
        modules = [load_module(folder.repertoire, n) for n in _module_names(folder)]
        result = ModuleSpec.from_json(
            folder.path("specs", f"result_{self.behavior}.json").read_text()
        )
        partners = {
            a: p for a, p in dataset.metadata["policies"].items() if a not in ("passer", "observer")
        }
        task = OptionsTask(
            modules,
            result,
            dataset.metadata["scenario"],
            config.hierarchy,
            self.env_config,
            partners=partners,
        )
        hierarchy = Hierarchy(task)
        with tqdm(
            total=config.hierarchy.episodes, desc=f"integrate {self.behavior}", leave=False
        ) as bar:
            hierarchy.train(
                seed=self.seed,
                on_episode=lambda _: bar.update(),
                eval_every=max(config.hierarchy.episodes // 6, 1),
            )
        evaluation = hierarchy.evaluate(config.eval_trials, seed=40_000 + self.seed)
        _save_hierarchy(folder, self.behavior, hierarchy, result, evaluation, partners)


def _module_names(folder: RunFolder) -> list[str]:
    """Learned modules of the repertoire (hierarchies are stored there too, as ``kind``)."""
    return [
        n
        for n in folder.repertoire.names()
        if folder.repertoire.network_info(n).get("kind") == "mlp"
    ]


def _save_traces(
    folder: RunFolder, behavior: str, traces: list[EpisodeTrace], existing: list, config: RunConfig
) -> None:
    """A_hat, A and remarkable samples of every watched episode, for the figures."""
    arrays = {}
    for i, t in enumerate(traces):
        arrays[f"A_{i}"] = t.A
        arrays[f"A_hat_{i}"] = t.suppressed(existing, config.watch)
        arrays[f"remarkable_{i}"] = t.remarkable(existing, config.watch)
    path = folder.path("watch", f"{behavior}.npz")
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, **arrays)
    tmp.replace(path)


def _save_hierarchy(
    folder: RunFolder,
    behavior: str,
    hierarchy: Hierarchy,
    result: ModuleSpec,
    evaluation: dict,
    partners: dict[str, str],
) -> None:
    info = save_hierarchy(
        folder.repertoire, behavior.upper(), hierarchy, result, evaluation, partners
    )
    folder.write_json(
        {"stats": asdict(hierarchy.stats), "evaluation": evaluation, "options": info["options"]},
        "hierarchy",
        f"{behavior}.json",
    )


def _acquisition_steps(folder: RunFolder, behavior: str, new_modules: list[str]) -> int:
    """Env steps spent acquiring `behavior`: its new modules' practice plus its hierarchy."""
    steps = sum(folder.read_json("training", f"{n}.json")["env_steps"] for n in new_modules)
    return int(steps + folder.read_json("hierarchy", f"{behavior}.json")["stats"]["env_steps"])
