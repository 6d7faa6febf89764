"""The run report: ``report.md`` with Table I next to the paper's, the figures of the paper
regenerated from this run, learning curves, success rates with their trial counts, and links to
the GIFs; then the interactive ``report.html`` (`learner.report.html`) from the same data."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from demonstrators import DemonstrationSet
from learner.discovery.spec import ModuleSpec
from learner.loop.storage import RunFolder
from learner.report.demo_figure import plot_demo
from learner.report.figures import attention_figure, information_figure, learning_curves
from learner.report.html import write_page
from learner.report.page_data import curves, discovered_specs, modules, success_rows, table_one
from learner.report.table_one import describe
from msl_env.files import atomic_write_text


def _goals(goals: list[list[str]]) -> str:
    return "<br>".join(f"{n}: {g}" for n, g in goals)


def _table_one(specs: list[ModuleSpec]) -> list[str]:
    lines = [
        "| paper module | paper: variable = goal | ours | our variables (goal, role) |",
        "|---|---|---|---|",
    ]
    for row in table_one(specs):
        paper = "<br>".join(f"{k} = {v}" for k, v in row["paper_goals"])
        if row["ours"]:
            lines.append(
                f"| {row['paper']} | {paper} | {row['ours']} (match) | {_goals(row['goals'])} |"
            )
        else:
            lines.append(f"| {row['paper']} | {paper} | no match | |")
    lines += [
        "",
        "All discovered modules (roles: reach = changed on the way in, keep = held all along,",
        "any = Table I's arbitrary):",
        "",
        "| module | behaviour | variables (goal, role) | information (nats) | recurrence |",
        "|---|---|---|---|---|",
    ]
    for m in modules(specs):
        lines.append(
            f"| {m['name']} | {m['behavior']} | {_goals(m['goals'])} | {m['information']:.4f} "
            f"| {m['recurrence']:.2f} |"
        )
    return lines


def _figures(
    folder: RunFolder,
    behavior: str,
    disc: dict,
    threshold: float,
    dataset: DemonstrationSet | None,
) -> list[str]:
    """Fig. 3(b) (the observed sensor values of episode 0), Figs. 4(a)/7(a) (attention over it)
    and 4(b)/7(b) (information)."""
    root, lines = folder.root, []
    watched = folder.watched(behavior)
    if dataset is not None:
        fig = plot_demo(dataset, 0, folder.figure(f"sensors_{behavior}"))
        lines += [f"![sensor values]({fig.relative_to(root)})", ""]
    if dataset is not None and watched.exists():
        labels = dataset.phase_labels("passer", 0)
        boundaries = [(t, labels[t]) for t in range(1, len(labels)) if labels[t] != labels[t - 1]]
        with np.load(watched) as w:
            A, A_hat = w["A_0"], w["A_hat_0"]
        title = f"{behavior}: degree of attention, episode 0"
        fig = attention_figure(
            A, A_hat, threshold, boundaries, title, folder.figure(f"attention_{behavior}")
        )
        lines += [f"![attention]({fig.relative_to(root)})", ""]
    single = disc["rounds"][0].get("single", {}) if disc["rounds"] else {}
    chosen = [
        ("+".join(r["chosen"]["space"]), r["chosen"]["corrected"])
        for r in disc["rounds"]
        if r["chosen"]
    ]
    fig = information_figure(
        single, chosen, f"{behavior}: information", folder.figure(f"information_{behavior}")
    )
    return [*lines, f"![information]({fig.relative_to(root)})", ""]


def _score(score: dict | None) -> list[str]:
    """The discovery score against the demonstrators' declared sub-goals, as a table."""
    if not score:
        return []
    lines = [
        f"Discovery against the demonstrators' declared sub-goals "
        f"(`msl-learn score`): recall {score['recall']:.2f}, module precision "
        f"{score['module_precision']:.2f}, variable precision "
        f"{score['variable_precision']:.2f}.",
        "",
        "| declared sub-goal | variables | recovered by | true end states held |",
        "|---|---|---|---|",
    ]
    for goal in score["subgoals"]:
        lines.append(
            f"| {goal['phase']} | {', '.join(goal['variables'])} | "
            f"{goal['recovered_by'] or 'none'} | {goal['held']:.0%} |"
        )
    return [*lines, ""]


def _entered(learned: str, shares: dict | None, kind: str, offered: list | None) -> list[str]:
    """What of the repertoire these demonstrations used (`learned` entered in `shares` of
    them) and the options the hierarchy got from it; nothing when nothing was learned before."""
    if not shares:
        return []
    listed = ", ".join(f"{name} {share:.0%}" for name, share in shares.items())
    given = ", ".join(offered) if offered else "none"
    return [
        f"{learned} these demonstrations entered: {listed}; {kind} of this hierarchy: {given}.",
        "",
    ]


def _behavior(folder: RunFolder, behavior: str, entry: dict, threshold: float) -> list[str]:
    lines = [f"## {behavior}", ""]
    demos = folder.demos(behavior)
    dataset = DemonstrationSet.load(demos) if demos.exists() else None
    if dataset is not None:
        people = dataset.metadata.get("people", [])
        by = f"taught by a person ({', '.join(people)})" if people else "scripted demonstrators"
        lines += [f"{dataset.n_episodes} demonstrations, {by}.", ""]
    disc = folder.read_json_if_any("discovery", f"{behavior}.json")
    if disc:
        seg = disc.get("segmentation")
        result = ModuleSpec.from_dict(disc["result"]) if disc.get("result") else None
        lines += [
            f"Repertoire before watching: {disc['existing'] or 'empty'}; new modules: "
            f"{disc['new'] or 'none'}; the choice stopped changing after episode "
            f"{disc['stable_since_episode']}.",
            "",
            f"Inferred result (the hierarchy's reward): "
            f"{_goals(describe(result)) if result else 'none'}.",
            "",
        ]
        share = disc.get("attention_share")
        if share:
            lines += [
                f"Attention above the threshold in the {share['samples']} samples that known "
                f"modules explain: {share['before']:.1%} before suppression, "
                f"{share['after']:.1%} after.",
                "",
            ]
        seen = disc.get("kick_powers_seen")
        if seen is not None:
            spread = f" at {min(seen):.2f}-{max(seen):.2f} of the full kick speed" if seen else ""
            offered = entry.get("kick_options")
            lines += [
                f"Kicks seen: {len(seen)}{spread}; kick options of this hierarchy: "
                f"{', '.join(f'{p:.2f}' for p in offered) if offered else 'none'}.",
                "",
            ]
        lines += _entered(
            "Modules learned before whose goal",
            disc.get("modules_entered"),
            "module options",
            entry.get("module_options"),
        )
        lines += _entered(
            "Behaviours learned before whose result",
            disc.get("behaviors_entered"),
            "options",
            entry.get("behavior_options"),
        )
        if not disc["new"] and disc.get("nothing_new_because"):
            lines += [f"No new module: {disc['nothing_new_because']}.", ""]
        if seg:
            lines += [
                f"Segmentation against the true phases (within {seg['margin_s']} s): precision "
                f"{seg['precision']:.2f}, recall {seg['recall']:.2f}, F1 {seg['f1']:.2f} "
                f"({seg['boundaries']} boundaries).",
                "",
            ]
        lines += _score(disc.get("score"))
        lines += _figures(folder, behavior, disc, threshold, dataset)
    lines += ["| learner | successes | trials | rate |", "|---|---|---|---|"]
    for row in success_rows(behavior, entry):
        lines.append(
            f"| {row['learner']} | {row['successes']} | {row['trials']} | {row['rate']:.2f} |"
        )
    for name, how in entry.get("narrowed", {}).items():
        unmet = ", ".join(f"{v} ({how['unmet'][v]})" for v in how["dropped"])
        lines += [
            f"{name} reached its goal from {how['success_before']:.0%} of random starts and was "
            f"trained again without the joined variables its {how['failures']} failures left "
            f"unmet: {unmet}; {how['success_narrowed']:.0%} then, the {how['kept']} goal kept.",
            "",
        ]
    if not entry.get("hierarchy") and entry.get("not_integrated_because"):
        lines += [f"Not integrated: {entry['not_integrated_because']}.", ""]
    if entry.get("hierarchy_stopped_because"):
        lines += [f"The hierarchy stopped early: {entry['hierarchy_stopped_because']}.", ""]
    success, returns = curves(folder, behavior, entry)
    lines += ["", f"Env steps to acquire {behavior}: {entry.get('training_env_steps')}.", ""]
    stages = entry.get("stage_seconds")
    if stages:
        walls = ", ".join(f"{stage} {seconds:.0f} s" for stage, seconds in stages.items())
        lines += [f"Wall per stage: {walls}.", ""]
    fig = learning_curves(
        success,
        returns,
        "env steps",
        f"{behavior}: learning curves",
        folder.figure(f"curves_{behavior}"),
    )
    lines += [f"![curves]({fig.relative_to(folder.root)})", ""]
    for name in [*(disc or {}).get("new", []), behavior]:
        gif = folder.media_if_any(name)
        if gif is not None:
            lines += [f"![{name}]({gif.relative_to(folder.root)})", ""]
    return lines


def write_report(root: str | Path) -> Path:
    """Assemble the report of the run in `root` from its saved artefacts."""
    folder = RunFolder(root)
    config = folder.read_json_if_any("config.json") or {}
    summary = folder.read_json_if_any("summary.json") or {"behaviors": {}}
    specs = discovered_specs(folder, list(summary["behaviors"]))
    threshold = config.get("watch", {}).get("threshold", 0.2)
    lines = [
        "# Learning soccer behaviours by watching: run report",
        "",
        f"Behaviours: {', '.join(config.get('behaviors', []))}; seed {config.get('seed')}; "
        f"wall time {summary.get('seconds', 0.0):.0f} s; the interactive report.html beside "
        "this file plays every episode.",
        "",
        "## Discovered modules (the paper's Table I)",
        "",
        *_table_one(specs),
        "",
    ]
    for behavior, entry in summary["behaviors"].items():
        lines += _behavior(folder, behavior, entry, threshold)
    text = "\n".join(lines) + "\n"
    atomic_write_text(folder.path("report.md"), text)
    write_page(folder)
    return folder.root / "report.md"
