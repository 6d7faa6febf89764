"""The run report: ``report.md`` (and a plain ``report.html``) with Table I next to the paper's,
the figures of the paper regenerated from this run, learning curves, success rates with their
trial counts, and links to the GIFs."""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np

from demonstrators import DemonstrationSet
from learner.act.primitives import DECISION_REPEAT
from learner.discovery.spec import ModuleSpec
from learner.loop.storage import RunFolder
from learner.report.demo_figure import plot_demo
from learner.report.figures import attention_figure, information_figure, learning_curves
from learner.report.table_one import PAPER_TABLE_I, describe, matches
from msl_env.files import atomic_write_text


def _goals(spec: ModuleSpec) -> str:
    return "<br>".join(f"{n}: {g}" for n, g in describe(spec))


def _table_one(specs: list[ModuleSpec]) -> list[str]:
    lines = [
        "| paper module | paper: variable = goal | ours | our variables (goal, role) |",
        "|---|---|---|---|",
    ]
    for paper_name, variables in PAPER_TABLE_I.items():
        paper = "<br>".join(f"{k} = {v}" for k, v in variables.items())
        found = [s for s in specs if matches(s, paper_name)]
        if found:
            lines.append(
                f"| {paper_name} | {paper} | {found[0].name} (match) | {_goals(found[0])} |"
            )
        else:
            lines.append(f"| {paper_name} | {paper} | no match | |")
    lines += [
        "",
        "All discovered modules (roles: reach = changed on the way in, keep = held all along,",
        "any = Table I's arbitrary):",
        "",
        "| module | behaviour | variables (goal, role) | information (nats) | recurrence |",
        "|---|---|---|---|---|",
    ]
    for s in specs:
        lines.append(
            f"| {s.name} | {s.behavior} | {_goals(s)} | {s.information:.4f} | {s.recurrence:.2f} |"
        )
    return lines


def _figures(folder: RunFolder, behavior: str, disc: dict, threshold: float) -> list[str]:
    """Fig. 3(b) (the observed sensor values of episode 0), Figs. 4(a)/7(a) (attention over it)
    and 4(b)/7(b) (information)."""
    root, lines = folder.root, []
    demos, watched = folder.demos(behavior), folder.watched(behavior)
    dataset = DemonstrationSet.load(demos) if demos.exists() else None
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


def _row(name: str, evaluation: dict) -> str:
    ev = evaluation
    return f"| {name} | {ev['successes']} | {ev['episodes']} | {ev['success_rate']:.2f} |"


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


def _behavior(folder: RunFolder, behavior: str, entry: dict, threshold: float) -> list[str]:
    lines = [f"## {behavior}", ""]
    disc = folder.read_json_if_any("discovery", f"{behavior}.json")
    if disc:
        seg = disc.get("segmentation")
        result = ModuleSpec.from_dict(disc["result"]) if disc.get("result") else None
        lines += [
            f"Repertoire before watching: {disc['existing'] or 'empty'}; new modules: "
            f"{disc['new'] or 'none'}; the choice stopped changing after episode "
            f"{disc['stable_since_episode']}.",
            "",
            f"Inferred result (the hierarchy's reward): {_goals(result) if result else 'none'}.",
            "",
        ]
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
        lines += _figures(folder, behavior, disc, threshold)
    lines += ["| learner | successes | trials | rate |", "|---|---|---|---|"]
    curves, returns = {}, {}
    for name, ev in entry.get("modules", {}).items():
        lines.append(_row(f"module {name} (random starts)", ev))
        points = folder.training(name)["stats"]["curve"]
        curves[name] = [(DECISION_REPEAT * p["frames"], p["success_rate"]) for p in points]
        returns[name] = [(DECISION_REPEAT * p["frames"], p["mean_return"]) for p in points]
    h = entry.get("hierarchy")
    if not h and entry.get("not_integrated_because"):
        lines += [f"Not integrated: {entry['not_integrated_because']}.", ""]
    if h:
        lines.append(_row(f"integrated {behavior} (env success)", h))
        curves[f"hierarchy {behavior}"] = [
            (p["env_steps"], p["success_rate"])
            for p in folder.hierarchy(behavior)["stats"]["curve"]
        ]
    lines += ["", f"Env steps to acquire {behavior}: {entry.get('training_env_steps')}.", ""]
    fig = learning_curves(
        curves,
        returns,
        "env steps",
        f"{behavior}: learning curves",
        folder.figure(f"curves_{behavior}"),
    )
    lines += [f"![curves]({fig.relative_to(folder.root)})", ""]
    for name in [*(disc or {}).get("new", []), behavior]:
        gif = folder.root / "media" / f"{name}.gif"
        if gif.exists():
            lines += [f"![{name}]({gif.relative_to(folder.root)})", ""]
    return lines


def write_report(root: str | Path) -> Path:
    """Assemble the report of the run in `root` from its saved artefacts."""
    folder = RunFolder(root)
    config = folder.read_json_if_any("config.json") or {}
    summary = folder.read_json_if_any("summary.json") or {"behaviors": {}}
    specs = [folder.repertoire.spec(n) for n in folder.repertoire.module_names()]
    threshold = config.get("watch", {}).get("threshold", 0.2)
    lines = [
        "# Learning soccer behaviours by watching: run report",
        "",
        f"Behaviours: {', '.join(config.get('behaviors', []))}; {config.get('episodes')} "
        f"demonstrations each; seed {config.get('seed')}; "
        f"wall time {summary.get('seconds', 0.0):.0f} s.",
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
    atomic_write_text(folder.path("report.html"), _html(text))
    return folder.root / "report.md"


def _html(markdown: str) -> str:
    """A plain rendering of the report's own markdown subset (headings, tables, images)."""
    out = [
        "<!doctype html><meta charset='utf-8'><title>run report</title>",
        "<body style='font-family:sans-serif'>",
    ]
    table = False
    for line in markdown.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if set("".join(cells)) <= {"-"}:
                continue
            if not table:
                out.append("<table border=1 cellspacing=0 cellpadding=3>")
                table = True
            row = "".join(f"<td>{html.escape(c).replace('&lt;br&gt;', '<br>')}</td>" for c in cells)
            out.append(f"<tr>{row}</tr>")
            continue
        if table:
            out.append("</table>")
            table = False
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append(f"<h{level}>{html.escape(line.lstrip('#').strip())}</h{level}>")
        elif line.startswith("!["):
            src = line[line.index("(") + 1 : -1]
            out.append(f"<p><img src='{html.escape(src)}' style='max-width:900px'></p>")
        elif line:
            out.append(f"<p>{html.escape(line)}</p>")
    if table:
        out.append("</table>")
    return "\n".join(out) + "\n</body>\n"
