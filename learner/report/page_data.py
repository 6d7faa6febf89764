"""What the report shows, as plain data read from the run folder (through `RunFolder`): the one
source of ``report.md`` and of the interactive ``report.html``.

The episodes are made compact for the page, which must stay small for 41 episodes per
behaviour: the player's true states every `STATE_STRIDE` samples (the page interpolates), the
passer, receiver, observer and ball as whole centimetres and centiradians, attention in
thousandths, and sample indices for everything that happens at a sample (remarkable points,
recognised kicks, goal entries, events, phase boundaries).
"""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

import numpy as np

from demonstrators import DemonstrationSet
from learner.act.primitives import DECISION_REPEAT
from learner.discovery.spec import ModuleSpec
from learner.loop.storage import RunFolder
from learner.loop.sweep import aggregate, read_sweep
from learner.report.demo_figure import phase_boundaries
from learner.report.table_one import PAPER_TABLE_I, best_match, describe
from msl_env import AGENTS, SoccerConfig
from msl_env.render import AGENT_COLOURS, CENTRE_CIRCLE_RADIUS, GOAL_AREA

STATE_STRIDE = 2
"""The player stores every 2nd true state (10 Hz), the timeline every sample (20 Hz)."""
CENTI = 100
"""States in centimetres and centiradians."""
MILLI = 1000
"""Attention in thousandths."""
EVENTS = ("ball_kicked", "ball_received", "goal", "own_goal", "ball_out")
"""The env's events the player shows (ground truth, as recorded)."""


def success_rows(behavior: str, entry: dict) -> list[dict[str, Any]]:
    """The behaviour's evaluations: each new module from random starts, then the integrated
    behaviour (the env's own success)."""
    rows = [
        _row(f"module {name} (random starts)", ev) for name, ev in entry.get("modules", {}).items()
    ]
    if entry.get("hierarchy"):
        rows.append(_row(f"integrated {behavior} (env success)", entry["hierarchy"]))
    return rows


def _row(learner: str, ev: dict) -> dict[str, Any]:
    return {
        "learner": learner,
        "successes": ev["successes"],
        "trials": ev["episodes"],
        "rate": ev["success_rate"],
    }


def curves(folder: RunFolder, behavior: str, entry: dict) -> tuple[dict, dict]:
    """(success, mean return) learning curves, learner -> [(env steps, value)], of the new
    modules and the hierarchy (which records no return)."""
    success, returns = {}, {}
    for name in entry.get("modules", {}):
        points = folder.training(name)["stats"]["curve"]
        success[name] = [(DECISION_REPEAT * p["frames"], p["success_rate"]) for p in points]
        returns[name] = [(DECISION_REPEAT * p["frames"], p["mean_return"]) for p in points]
    if entry.get("hierarchy"):
        points = folder.hierarchy(behavior)["stats"]["curve"]
        success[f"hierarchy {behavior}"] = [(p["env_steps"], p["success_rate"]) for p in points]
    return success, returns


def table_one(specs: list[ModuleSpec]) -> list[dict[str, Any]]:
    """The paper's modules, each beside the discovered module that matches it (or None)."""
    rows = []
    for paper, variables in PAPER_TABLE_I.items():
        ours = best_match(specs, paper)
        rows.append(
            {
                "paper": paper,
                "paper_goals": [[k, str(v)] for k, v in variables.items()],
                "ours": ours.name if ours else None,
                "goals": [list(g) for g in describe(ours)] if ours else [],
            }
        )
    return rows


def discovered_specs(folder: RunFolder, behaviors: list[str]) -> list[ModuleSpec]:
    """Every module the run discovered, behaviour by behaviour (read from ``specs/``, so a run
    that stopped after discovery has them too)."""
    names = [
        name
        for b in behaviors
        for name in (folder.read_json_if_any("discovery", f"{b}.json") or {}).get("new", [])
    ]
    return [folder.read_spec(name) for name in names]


def modules(specs: list[ModuleSpec]) -> list[dict[str, Any]]:
    return [
        {
            "name": s.name,
            "behavior": s.behavior,
            "goals": [list(g) for g in describe(s)],
            "information": round(s.information, 4),
            "recurrence": round(s.recurrence, 2),
        }
        for s in specs
    ]


def page_data(folder: RunFolder) -> dict[str, Any]:
    """Everything ``report.html`` shows, JSON-ready."""
    config = folder.read_json_if_any("config.json") or {}
    summary = folder.read_json_if_any("summary.json") or {"behaviors": {}}
    specs = discovered_specs(folder, list(summary["behaviors"]))
    threshold = config.get("watch", {}).get("threshold", 0.2)
    behaviors = [
        _behavior(folder, b, entry, threshold) for b, entry in summary["behaviors"].items()
    ]
    return {
        "run": {
            "folder": folder.root.resolve().name,
            "behaviors": list(summary["behaviors"]),
            "seed": config.get("seed"),
            "seconds": round(summary.get("seconds", 0.0), 1),
        },
        "colours": {a: "#{:02x}{:02x}{:02x}".format(*AGENT_COLOURS[a]) for a in AGENTS},
        "table_one": table_one(specs),
        "modules": modules(specs),
        "behaviors": behaviors,
        "sweep": _sweep(folder),
    }


def _behavior(folder: RunFolder, behavior: str, entry: dict, threshold: float) -> dict:
    disc = folder.read_json_if_any("discovery", f"{behavior}.json") or {}
    success, _ = curves(folder, behavior, entry)
    out: dict[str, Any] = {
        "name": behavior,
        "threshold": threshold,
        "existing": disc.get("existing", []),
        "new": disc.get("new", []),
        "stable_since": disc.get("stable_since_episode"),
        "result": [list(g) for g in describe(ModuleSpec.from_dict(disc["result"]))]
        if disc.get("result")
        else None,
        "nothing_new_because": disc.get("nothing_new_because") if not disc.get("new") else None,
        "not_integrated_because": entry.get("not_integrated_because"),
        "segmentation": disc.get("segmentation"),
        "success": success_rows(behavior, entry),
        "env_steps": entry.get("training_env_steps"),
        "curves": [
            {"name": name, "x": [x for x, _ in points], "y": [round(y, 3) for _, y in points]}
            for name, points in success.items()
        ],
        "media": [
            str(path.relative_to(folder.root))
            for name in [*disc.get("new", []), behavior]
            if (path := folder.media_if_any(name)) is not None
        ],
        "figures": [
            str(path.relative_to(folder.root))
            for name in ("sensors", "attention", "information")
            if (path := folder.figure(f"{name}_{behavior}")).exists()
        ],
        "episodes": [],
    }
    demos = folder.demos(behavior)
    if not demos.exists():
        return out
    dataset = DemonstrationSet.load(demos)
    field = SoccerConfig.from_dict(dataset.metadata["env_config"])
    traces = {}
    if folder.watched(behavior).exists():
        with np.load(folder.watched(behavior)) as watched:
            traces = dict(watched)
    out.update(
        field=_field(field),
        dt=dataset.metadata["dt"],
        stride=STATE_STRIDE,
        people=dataset.metadata.get("people", []),
        phases_known=dataset.phases_known("passer"),
        episodes=[_episode(dataset, i, traces) for i in range(dataset.n_episodes)],
    )
    return out


def _field(config: SoccerConfig) -> dict[str, float]:
    f, r = config.field, config.robot
    return {
        "length": f.length,
        "width": f.width,
        "margin": f.margin,
        "goal_width": f.goal_width,
        "goal_depth": f.goal_depth,
        "post_radius": f.post_radius,
        "robot_radius": r.radius,
        "kick_half_angle": r.kick_zone_half_angle,
        "ball_radius": config.ball.radius,
        "centre_circle": CENTRE_CIRCLE_RADIUS,
        "goal_area": list(GOAL_AREA),
    }


def _episode(dataset: DemonstrationSet, index: int, traces: dict[str, np.ndarray]) -> dict:
    episode = dataset.episode(index)
    names = dataset.metadata["state_fields"]
    columns = [names.index(f"{a}.{k}") for a in AGENTS for k in ("x", "y", "heading")]
    columns += [names.index("ball.x"), names.index("ball.y")]
    states = np.round(episode.states[::STATE_STRIDE, columns] * CENTI).astype(int)
    present = [bool(episode.states[0, names.index(f"{a}.present")] > 0.5) for a in AGENTS]
    event_names = dataset.metadata["event_names"]
    out: dict[str, Any] = {
        "samples": len(episode),
        "success": episode.success,
        "present": present,
        "states": states.ravel().tolist(),
        "events": {
            e: np.flatnonzero(episode.events[:, event_names.index(e)]).tolist()
            for e in EVENTS
            if e in event_names
        },
        "phases": phase_boundaries(dataset, index) if dataset.phases_known("passer") else [],
    }
    for key, name in (("A", "A"), ("A_hat", "A_hat")):
        if f"{name}_{index}" in traces:
            values = np.nan_to_num(traces[f"{name}_{index}"], nan=0.0)
            out[key] = np.round(values * MILLI).astype(int).tolist()
    for key in ("remarkable", "kicks", "goal_entries"):
        if f"{key}_{index}" in traces:
            out[key] = np.flatnonzero(traces[f"{key}_{index}"]).tolist()
    return out


def _sweep(folder: RunFolder) -> dict[str, Any] | None:
    if not folder.sweep().exists():
        return None
    sweep = read_sweep(folder.sweep())
    names = sweep.metric_names
    return {
        "description": sweep.description,
        "varied": sweep.varied,
        "metrics": names,
        "groups": [
            {
                "settings": g.settings,
                "runs": g.runs,
                "metrics": {
                    m: {k: round(v, 4) for k, v in vars(s).items()} for m, s in g.metrics.items()
                },
            }
            for g in aggregate(sweep)
        ],
        "runs": [asdict(r) for r in sweep.runs],
    }
