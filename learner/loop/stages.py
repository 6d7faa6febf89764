"""The stages of acquiring one behaviour, each resumable: record, discover, train, integrate,
media.

1. **record** the demonstrations (the scripted cast, or a user's demonstrator), or copy the
   given ones (`RunConfig.demos`, `learner.loop.demos`);
2. **discover**: watch them online (`learner.discovery.watching.watch`: attention suppressed by
   the modules already in the repertoire, a decision after every episode); the new modules
   are the last decision's; the behaviour's result is inferred (`learner.discovery.outcome`);
3. **train** each new module by DQN in the observer's body (`learner.act.training`), two at a
   time on the machine's two cores (`learner.act.cores`), into the repertoire;
4. **integrate**: train the options hierarchy over *every* module of the repertoire and the
   kick (`learner.act.hierarchy`), evaluate it, and store it;
5. **media**: GIFs of the new modules and of the integrated behaviour.

Each stage writes its outputs atomically into the run folder (`learner.loop.storage`) and is
recorded in its ledger, with its wall seconds, when done, so a resumed run skips it; module
training also resumes mid-way from its checkpoint.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from functools import partial
from pathlib import Path

from tqdm import tqdm

from demonstrators import DemonstrationSet, record
from learner import seeds
from learner.act.cores import in_turn
from learner.act.hierarchy import Hierarchy, load_behavior, load_hierarchy, save_hierarchy
from learner.act.modules import BehaviorModule, evaluate, load_module, load_modules, save_module
from learner.act.narrowing import narrowed, unreachable_joins
from learner.act.observed_kicks import kick_options, kick_powers_seen
from learner.act.options import HierarchyConfig, OptionsTask
from learner.act.primitives import DECISION_REPEAT
from learner.act.recording import hierarchy_frames, module_frames
from learner.act.training import train_module
from learner.discovery.observed_starts import with_observed_starts
from learner.discovery.outcome import infer_result
from learner.discovery.resting import with_rests
from learner.discovery.result_module import with_result_module
from learner.discovery.scoring import discovery_score
from learner.discovery.segmentation import score_set
from learner.discovery.spec import ModuleSpec
from learner.discovery.watching import discovery_summary, stable_since, watch
from learner.loop.config import RunConfig
from learner.loop.demos import given_demos
from learner.loop.storage import RunFolder
from learner.observe.explained import attention_share, entered_share
from learner.observe.feature_noise import CameraNoise
from learner.observe.watcher import EpisodeTrace
from msl_env import SoccerConfig
from msl_env.files import atomic_write_text
from msl_env.video import save_gif

NO_RESULT = (
    "no result was inferred: the demonstrations' final states share nothing that the rest of "
    "the trajectories lack, so there is nothing for a hierarchy to reproduce"
)
NEVER_REACHED = (
    "no attempt reached the inferred result by the end of the exploration, so training stopped "
    "there: without one reward there is nothing for the hierarchy's values to learn"
)


def _bar(total: int, desc: str, position: int = 0) -> tqdm:
    return tqdm(total=total, desc=desc, leave=False, dynamic_ncols=True, position=position)


class BehaviorStages:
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

    def _once(self, stage: str, work: Callable[[], None]) -> None:
        name = f"{self.behavior}:{stage}"
        if name not in self.folder.done():
            started = time.perf_counter()
            work()
            self.folder.mark(name, time.perf_counter() - started)

    def run(self) -> dict:
        """Every stage in turn (up to `RunConfig.stop_after`); returns the behaviour's entry of
        the run summary, with the wall seconds of each of its stages."""
        entry = self._stages()
        prefix = f"{self.behavior}:"
        entry["stage_seconds"] = {
            stage.removeprefix(prefix): seconds
            for stage, seconds in self.folder.stage_seconds().items()
            if stage.startswith(prefix)
        }
        return entry

    def _stages(self) -> dict:
        self._once("record", self.record)
        if self.config.stop_after == "record":
            return {"stopped_after": "record"}
        dataset = DemonstrationSet.load(self.folder.demos(self.behavior))
        self._once("discover", lambda: self.discover(dataset))
        disc = self.folder.discovery(self.behavior)
        entry = {
            "discovery": {
                k: disc.get(k)
                for k in (
                    "existing",
                    "new",
                    "stable_since_episode",
                    "attention_share",
                    "modules_entered",
                    "behaviors_entered",
                )
            },
            "result": None if disc["result"] is None else _result_names(disc["result"]),
            "modules": {},
            "hierarchy": None,
            "training_env_steps": 0,
        }
        if self.config.stop_after == "discover":
            return {**entry, "stopped_after": "discover"}
        self.train(disc["new"])
        for name in disc["new"]:
            training = self.folder.training(name)
            entry["modules"][name] = training["evaluation"]
            if training.get("narrowed"):
                entry.setdefault("narrowed", {})[name] = training["narrowed"]
        integrated = disc["result"] is not None and self.config.stop_after != "train"
        if integrated:
            self._once("hierarchy", lambda: self.integrate(dataset))
            stored = self.folder.hierarchy(self.behavior)
            entry["hierarchy"] = stored["evaluation"]
            entry["module_options"] = stored.get("modules")
            entry["kick_options"] = stored.get("kick_powers")
            entry["behavior_options"] = stored.get("behaviors", [])
            if stored["stats"].get("never_reached"):
                entry["hierarchy_stopped_because"] = NEVER_REACHED
        elif disc["result"] is None:
            entry["not_integrated_because"] = NO_RESULT
        if self.config.media and self.config.stop_after is None:
            self._once("media", lambda: self.media(disc["new"], integrated))
        entry["training_env_steps"] = self._acquisition_steps(disc["new"], integrated)
        if self.config.stop_after is not None:
            entry["stopped_after"] = self.config.stop_after
        return entry

    def _known_modules(self) -> list:
        """What the observer already knows when it watches this behaviour: every trained module
        of the repertoire, and, in a run that stops before training, the specs discovered for
        the behaviours before it (their proxy values stand in for a learned value,
        `learner.discovery.spec`)."""
        trained = load_modules(self.folder.repertoire)
        names = {m.name for m in trained}
        untrained = []
        for behavior in self.config.behaviors[: self.config.behaviors.index(self.behavior)]:
            for name in self.folder.discovery(behavior)["new"]:
                if name not in names:
                    untrained.append(self.folder.read_spec(name))
        return trained + untrained

    # ------------------------------------------------------------------------------- stages
    def record(self) -> None:
        if self.config.demos is not None:
            given = given_demos(self.config.demos, self.config.behaviors)
            self.folder.copy_in(given[self.behavior], self.folder.demos(self.behavior))
            return
        with _bar(self.config.episodes, f"record {self.behavior}") as bar:
            dataset = record(
                self.behavior,
                self.config.episodes,
                seed=self.seed,
                demonstrator=self.config.demonstrator,
                config=self.env_config,
                on_episode=lambda _: bar.update(),
            )
        dataset.save(self.folder.demos(self.behavior))

    def discover(self, dataset: DemonstrationSet) -> None:
        config, folder = self.config, self.folder
        existing = self._known_modules()
        recorded_in = SoccerConfig.from_dict(dataset.metadata["env_config"])  # given demos too
        camera = CameraNoise.from_sensor(recorded_in.sensor)
        with _bar(dataset.n_episodes, f"watch {self.behavior}") as bar:
            watched = watch(
                dataset,
                existing,
                config.watch,
                config.discovery,
                camera,
                len(existing) + 1,
                on_episode=lambda _: bar.update(),
            )
        result = infer_result(watched.traces, config.discovery, self.behavior)
        specs = with_observed_starts(watched.traces, watched.found.specs, config.watch)
        specs = with_rests(watched.traces, specs, config.watch)
        result, specs = with_result_module(
            result,
            watched.traces,
            [_spec_of(m) for m in existing],
            specs,
            config.watch,
            config.discovery,
        )
        for spec in specs:
            atomic_write_text(folder.spec(spec.name), spec.to_json())
        if result is not None:
            atomic_write_text(folder.result(self.behavior), result.to_json())
        summary = {
            "behavior": self.behavior,
            "existing": [m.name for m in existing],
            "new": [s.name for s in specs],
            "rounds": discovery_summary(watched.found),
            "online": watched.decisions,
            "stable_since_episode": stable_since(watched.decisions),
            "result": None if result is None else result.to_dict(),
            "nothing_new_because": watched.found.reason if not specs else None,
            "segmentation": score_set(dataset, watched.traces, existing, config.watch),
            "score": discovery_score(specs, dataset, [_spec_of(m) for m in existing]),
            "attention_share": attention_share(watched.traces, existing, config.watch),
            "kick_powers_seen": [
                round(float(p), 3)
                for p in kick_powers_seen(watched.traces, recorded_in.robot.max_kick_speed)
            ],
            "modules_entered": {
                m.name: entered_share(watched.traces, m, config.watch) for m in existing
            },
            "behaviors_entered": {
                name: entered_share(watched.traces, folder.repertoire.spec(name), config.watch)
                for name in folder.repertoire.behavior_names()
                if name != self.behavior.upper()  # a repertoire grown before may hold it
            },
        }
        folder.write_json(summary, "discovery", f"{self.behavior}.json")
        self._save_traces(watched.traces, existing)

    def train(self, names: list[str]) -> None:
        """Train each of the new modules `names` not trained yet (the k-th from seed
        ``seed + k``), two at a time on two cores (`learner.act.cores.in_turn`), and store them
        in their order."""
        folder, config = self.folder, self.config
        todo = [
            (k, name)
            for k, name in enumerate(names)
            if f"{self.behavior}:train:{name}" not in folder.done()
        ]
        tasks = [
            partial(
                trained_module,
                folder.read_spec(name),
                config,
                self.env_config,
                self.seed + k,
                folder.checkpoint(name),
                seeds.MODULE_EVALUATION + self.seed,
                bar_position=position % 2,
            )
            for position, (k, name) in enumerate(todo)
        ]
        for (_, name), trained in zip(todo, in_turn(tasks), strict=True):
            save_module(folder.repertoire, trained.module, trained.evaluation)
            folder.write_json(
                {
                    "stats": asdict(trained.module.stats),
                    "evaluation": trained.evaluation,
                    "env_steps": trained.env_steps,
                    "narrowed": trained.narrowed,
                },
                "training",
                f"{name}.json",
            )
            folder.mark(f"{self.behavior}:train:{name}", trained.seconds)

    def integrate(self, dataset: DemonstrationSet) -> None:
        """Train the hierarchy over this behaviour's new modules, the modules learned before
        whose goal the demonstrations entered often enough (`HierarchyConfig.module_options`)
        and the behaviours learned before whose result they entered often enough
        (`HierarchyConfig.behavior_options`); the other robots play the parts they played in
        the demonstrations."""
        config, folder = self.config, self.folder
        modules = load_modules(folder.repertoire)
        behaviors = [
            load_behavior(folder.repertoire, name, modules) for name in self._behavior_options()
        ]
        used = set(self._module_options([m.name for m in modules]))
        hierarchy_config = self._kick_options(config.hierarchy)
        result = ModuleSpec.from_json(folder.result(self.behavior).read_text())
        partners = {
            a: p for a, p in dataset.metadata["policies"].items() if a not in ("passer", "observer")
        }
        task = OptionsTask(
            [m for m in modules if m.name in used],
            result,
            dataset.metadata["scenario"],
            hierarchy_config,
            self.env_config,
            partners=partners,
            behaviors=behaviors,
        )
        hierarchy = Hierarchy(task, seed=self.seed)
        with _bar(hierarchy_config.episodes, f"integrate {self.behavior}") as bar:
            hierarchy.train(seed=self.seed, on_episode=lambda _: bar.update())
        evaluation = hierarchy.evaluate(
            config.eval_trials, seed=seeds.HIERARCHY_EVALUATION + self.seed
        )
        info = save_hierarchy(
            folder.repertoire, self.behavior.upper(), hierarchy, result, evaluation, partners
        )
        folder.write_json(
            {
                "stats": asdict(hierarchy.stats),
                "evaluation": evaluation,
                "options": info["options"],
                "modules": [m.name for m in task.modules],
                "behaviors": info["behaviors"],
                "kick_powers": info["kick_powers"],
            },
            "hierarchy",
            f"{self.behavior}.json",
        )

    def media(self, new_modules: list[str], integrated: bool, tries: int = 5) -> None:
        """``media/<module>.gif`` for the behaviour's new modules (from an observed start) and
        ``media/<behavior>.gif`` (the integrated behaviour, when there is one)."""
        folder, config = self.folder, self.config
        for name in new_modules:
            module = load_module(folder.repertoire, name)
            frames = module_frames(module, seed=config.seed, env_config=self.env_config)
            save_gif(frames, folder.media(name), fps=10)
        if not integrated:
            return
        hierarchy = load_hierarchy(
            folder.repertoire,
            self.behavior.upper(),
            load_modules(folder.repertoire),
            config.hierarchy,
            self.env_config,
            "rgb_array",
        )
        frames = hierarchy_frames(hierarchy, seeds.MEDIA + config.seed, tries)
        save_gif(frames[::2], folder.media(self.behavior), fps=10)

    # ------------------------------------------------------------------------------ helpers
    def _kick_options(self, config: HierarchyConfig) -> HierarchyConfig:
        """`config` with the kick powers this behaviour's demonstrations showed
        (`HierarchyConfig.observed_kicks`; every one for a discovery summary written before
        the powers were recorded)."""
        seen = self.folder.discovery(self.behavior).get("kick_powers_seen")
        if not config.observed_kicks or seen is None:
            return config
        return replace(config, kick_powers=kick_options(seen, config.kick_powers))

    def _module_options(self, names: list[str]) -> list[str]:
        """The modules among `names` that this behaviour's hierarchy runs as options: its new
        ones, and those learned before whose goal its demonstrations entered in
        `HierarchyConfig.module_options` of them (every one for a discovery summary written
        before the shares were recorded)."""
        share = self.config.hierarchy.module_options
        disc = self.folder.discovery(self.behavior)
        entered = disc.get("modules_entered")
        if share is None or entered is None:
            return [n for n in names if n in set(disc["existing"]) | set(disc["new"])]
        return [n for n in names if n in disc["new"] or entered.get(n, 0.0) >= share]

    def _behavior_options(self) -> list[str]:
        """The behaviours learned before that this one's hierarchy may run as options: those
        whose result its demonstrations entered in `HierarchyConfig.behavior_options` of them."""
        share = self.config.hierarchy.behavior_options
        entered = self.folder.discovery(self.behavior).get("behaviors_entered") or {}
        stored = self.folder.repertoire.behavior_names()
        if share is None:
            return []
        return [name for name, s in entered.items() if s >= share and name in stored]

    def _save_traces(self, traces: list[EpisodeTrace], existing: list) -> None:
        """A_hat, A, remarkable samples, recognised kicks and entries into existing modules'
        goals of every watched episode, for the figures and the report's timeline."""
        watch_config = self.config.watch
        arrays = {}
        for i, t in enumerate(traces):
            arrays[f"A_{i}"] = t.A
            arrays[f"A_hat_{i}"] = t.suppressed(existing, watch_config)
            arrays[f"remarkable_{i}"] = t.remarkable(existing, watch_config)
            arrays[f"kicks_{i}"] = t.kicks
            arrays[f"goal_entries_{i}"] = t.goal_entries(existing, watch_config)
        self.folder.write_arrays(self.folder.watched(self.behavior), arrays)

    def _acquisition_steps(self, new_modules: list[str], integrated: bool) -> int:
        """Env steps spent acquiring the behaviour: its new modules' practice plus its
        hierarchy."""
        steps = sum(self.folder.training(n)["env_steps"] for n in new_modules)
        if integrated:
            steps += self.folder.hierarchy(self.behavior)["stats"]["env_steps"]
        return int(steps)


@dataclass
class TrainedModule:
    """A module as the loop trained it: its evaluation, the env steps and wall seconds of all
    its practice, and, when it was trained again on a narrowed goal, how (``narrowed``)."""

    module: BehaviorModule
    evaluation: dict
    env_steps: int
    seconds: float
    narrowed: dict | None = None


def trained_module(
    spec: ModuleSpec,
    config: RunConfig,
    env_config: SoccerConfig,
    seed: int,
    checkpoint: Path,
    evaluation_seed: int,
    bar_position: int = 0,
) -> TrainedModule:
    """`spec` trained from `seed` (resumed from `checkpoint`) and evaluated over
    `config.eval_trials` starts from `evaluation_seed`; below `PracticeConfig.narrow_below`,
    trained once more without the joins its failures left unmet (`learner.act.narrowing`,
    checkpointed beside `checkpoint`), keeping the better: a picklable task for either core."""
    started = time.perf_counter()
    practise = partial(
        _practised,
        config=config,
        env_config=env_config,
        seed=seed,
        evaluation_seed=evaluation_seed,
        bar_position=bar_position,
    )
    module, evaluation = practise(spec, checkpoint)
    env_steps, narrowing = module.stats.frames * DECISION_REPEAT, None
    below = config.practice.narrow_below
    short = below is not None and evaluation["success_rate"] < below
    dropped = unreachable_joins(spec, evaluation) if short else []
    if dropped:
        again, again_evaluation = practise(
            narrowed(spec, dropped),
            checkpoint.with_name(f"{checkpoint.stem}-narrowed{checkpoint.suffix}"),
        )
        env_steps += again.stats.frames * DECISION_REPEAT
        kept = again_evaluation["success_rate"] > evaluation["success_rate"]
        narrowing = {
            "dropped": dropped,
            "unmet": evaluation["unmet"],
            "failures": evaluation["failures"],
            "success_before": evaluation["success_rate"],
            "success_narrowed": again_evaluation["success_rate"],
            "kept": "narrowed" if kept else "discovered",
        }
        if kept:
            module, evaluation = again, again_evaluation
    return TrainedModule(module, evaluation, env_steps, time.perf_counter() - started, narrowing)


def _practised(
    spec: ModuleSpec,
    checkpoint: Path,
    config: RunConfig,
    env_config: SoccerConfig,
    seed: int,
    evaluation_seed: int,
    bar_position: int,
) -> tuple[BehaviorModule, dict]:
    """`spec` trained and evaluated as `trained_module` says."""
    with _bar(config.dqn.frames, f"train {spec.name}", bar_position) as bar:
        module = train_module(
            spec,
            config.dqn,
            config.practice,
            env_config,
            seed=seed,
            checkpoint=checkpoint,
            on_progress=bar.update,
        )
    evaluation = evaluate(
        module,
        config.eval_trials,
        seed=evaluation_seed,
        practice=config.practice,
        env_config=env_config,
        unmet=True,
    )
    return module, evaluation


def _result_names(result: dict) -> list[str]:
    """The variables of an inferred result, from its spec's dict."""
    return [v["name"] for v in result["variables"]]


def _spec_of(module: BehaviorModule | ModuleSpec) -> ModuleSpec:
    """The spec of a known module (a trained one, or the spec standing in for it)."""
    return module if isinstance(module, ModuleSpec) else module.spec
