"""``msl-learn discover DEMOS.npz --out DIR``: attention, segmentation and discovery on a
recorded data set, with an empty repertoire or a given one (``--repertoire``). Writes the module
specs and the inferred result as JSON, the per-episode online decisions, the discovery score
against the demonstrators' declared sub-goals (when they declared any), and the paper's
Fig. 4(a)/7(a) (attention over an episode) and Fig. 4(b)/7(b) (information) as PNG."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from demonstrators import DemonstrationSet
from learner.act.modules import load_modules
from learner.act.repertoire import Repertoire
from learner.discovery.outcome import infer_result
from learner.discovery.resting import with_rests
from learner.discovery.result_module import with_result_module
from learner.discovery.scoring import score_discovery
from learner.discovery.segmentation import score_set
from learner.discovery.watching import discovery_summary, stable_since, watch
from learner.loop.config import RunConfig
from learner.observe.feature_noise import CameraNoise
from learner.report.figures import attention_figure, information_figure
from msl_env import SoccerConfig
from msl_env.files import atomic_write_text


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("demos", help="a .npz data set from `msl-learn observe`")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--repertoire", help="a repertoire whose modules suppress attention")
    parser.add_argument("--episode", type=int, default=0, help="episode of the attention figure")


def main(args: argparse.Namespace) -> int:
    dataset = DemonstrationSet.load(args.demos)
    if not 0 <= args.episode < dataset.n_episodes:
        raise ValueError(f"--episode {args.episode} out of range 0..{dataset.n_episodes - 1}")
    config = RunConfig()
    existing = load_modules(Repertoire(args.repertoire)) if args.repertoire else []
    camera = CameraNoise.from_sensor(SoccerConfig.from_dict(dataset.metadata["env_config"]).sensor)
    watched = watch(dataset, existing, config.watch, config.discovery, camera, len(existing) + 1)
    traces, decisions, found = watched.traces, watched.decisions, watched.found
    specs = with_rests(traces, found.specs, config.watch)
    result = infer_result(traces, config.discovery, dataset.behavior)
    result, specs = with_result_module(
        result, traces, [m.spec for m in existing], specs, config.watch, config.discovery
    )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for spec in specs:
        atomic_write_text(out / f"{spec.name}.json", spec.to_json())
    if result is not None:
        atomic_write_text(out / "result.json", result.to_json())
    reused = [m.spec for m in existing]
    score = score_discovery(specs, dataset, reused=reused)
    report = {
        "demos": str(Path(args.demos).resolve()),
        "reused": [spec.to_dict() for spec in reused],
        "rounds": discovery_summary(found),
        "online": decisions,
        "stable_since_episode": stable_since(decisions),
        "nothing_new_because": found.reason,
        "segmentation": score_set(dataset, traces, existing, config.watch),
        "candidates": list(config.discovery.variables),
        "score": None if score is None else score.to_dict(),
    }
    atomic_write_text(out / "discovery.json", json.dumps(report, indent=2, default=float))
    _figures(dataset, traces[args.episode], args.episode, found, existing, config, out)
    for spec in specs:
        goals = ", ".join(
            f"{v.name} {v.role} {'' if v.arbitrary else f'{v.centre:.3f}'}" for v in spec.variables
        )
        print(
            f"{spec.name}: {goals}  (I = {spec.information:.4f}, recurrence {spec.recurrence:.2f})"
        )
    if not specs:
        print(f"nothing warranted yet: {found.reason}")
    if result is None:
        print("no result inferred: the final states share nothing the rest of the episodes lack")
    print(f"remarkable share: {np.round([r.remarkable_share for r in found.rounds], 4).tolist()}")
    if score is not None:
        print(f"against the declared sub-goals: {score.summary()}")
    return 0


def _figures(dataset, trace, episode, found, existing, config, out: Path) -> None:
    """The paper's Fig. 4(a)/7(a) for `episode` and Fig. 4(b)/7(b)."""
    labels = dataset.phase_labels("passer", episode)
    boundaries = [(t, labels[t]) for t in range(1, len(labels)) if labels[t] != labels[t - 1]]
    attention_figure(
        trace.A,
        trace.suppressed(existing, config.watch),
        config.watch.threshold,
        boundaries,
        f"{dataset.behavior}: attention, episode {episode}",
        out / "attention.png",
    )
    single = {s.space[0]: s.corrected for s in found.rounds[0].scores if len(s.space) == 1}
    chosen = [("+".join(r.chosen.space), r.chosen.corrected) for r in found.rounds if r.chosen]
    information_figure(single, chosen, f"{dataset.behavior}: information", out / "information.png")
