"""``msl-learn run``: the whole online learning loop into a run folder.

Configuration comes from the `learner.loop.config.RunConfig` dataclasses, in this order: the default
(or ``--quick``) profile, a TOML file (``--config``, tables named like the sections: ``[dqn]``,
``[hierarchy]``, ...), then ``--set section.field=value`` flags, then the named flags below.
"""

from __future__ import annotations

import argparse
import json
import tomllib
from pathlib import Path
from typing import Any

from learner.cli.arguments import seed
from learner.loop import RunConfig, run
from learner.loop.config import STOPS
from learner.report import write_report


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="runs/latest", help="run folder (default: runs/latest)")
    parser.add_argument("--resume", metavar="RUN_DIR", help="continue an interrupted run")
    add_config_arguments(parser)
    parser.add_argument("--seed", type=seed, help="seed of the whole run (default 0)")
    add_one_core_argument(parser)


def add_one_core_argument(parser: argparse.ArgumentParser) -> None:
    """``--one-core``: no second process for the evaluations (`learner.act.cores`)."""
    parser.add_argument(
        "--one-core",
        action="store_true",
        help="keep every evaluation in this process (default: share each with a second one; "
        "the outcomes are the same)",
    )


def add_config_arguments(parser: argparse.ArgumentParser) -> None:
    """The flags that make a `RunConfig` (`build_config`), shared with ``msl-learn sweep``."""
    parser.add_argument("--quick", action="store_true", help="the ~2 minute smoke-test profile")
    parser.add_argument("--config", metavar="TOML", help="a TOML file of RunConfig sections")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="SECTION.FIELD=VALUE",
        help="override one field, e.g. --set dqn.frames=30000 (repeatable)",
    )
    parser.add_argument("--behaviors", help="comma-separated behaviours (default: pass,shoot)")
    parser.add_argument("--episodes", type=int, help="demonstrations per behaviour (default 41)")
    parser.add_argument("--demonstrator", help="a registered policy or module:Class to watch")
    parser.add_argument(
        "--demos",
        metavar="DIR_OR_FILES",
        help="watch these instead of recording: a folder of <behavior>.npz, or a.npz,b.npz",
    )
    parser.add_argument("--eval-trials", type=int, help="seeded attempts per evaluation")
    parser.add_argument("--no-media", action="store_true", help="skip the GIFs")
    parser.add_argument(
        "--stop-after",
        choices=STOPS,
        help="stop every behaviour after this stage (discover: a discovery-only run)",
    )


def _merge(base: dict[str, Any], updates: dict[str, Any]) -> dict[str, Any]:
    """`base` with `updates` laid over it, table by table (`RunConfig.from_dict` then refuses
    any key that is not a setting)."""
    out = dict(base)
    for key, value in updates.items():
        if isinstance(out.get(key), dict) and isinstance(value, dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def _read_toml(path: Path) -> dict[str, Any]:
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"{path} is not valid TOML: {err}") from None
    except UnicodeDecodeError as err:
        raise ValueError(f"{path} is not a text file: {err}") from None


def build_config(args: argparse.Namespace) -> RunConfig:
    config = RunConfig.quick() if args.quick else RunConfig()
    data = config.to_dict()
    if args.config:
        data = _merge(data, _read_toml(Path(args.config)))
    for item in args.set:
        key, sep, raw = item.partition("=")
        if not sep:
            raise ValueError(f"--set needs SECTION.FIELD=VALUE, got {item!r}")
        try:
            value = json.loads(raw)
        except json.JSONDecodeError:
            value = raw
        nested: Any = value
        for part in reversed(key.split(".")):
            nested = {part: nested}
        data = _merge(data, nested)
    named = {
        "behaviors": tuple(args.behaviors.split(",")) if args.behaviors else None,
        "episodes": args.episodes,
        "demonstrator": args.demonstrator,
        "demos": args.demos,
        "eval_trials": args.eval_trials,
        "media": False if args.no_media else None,
        "stop_after": args.stop_after,
    }
    data.update({k: v for k, v in named.items() if v is not None})
    return RunConfig.from_dict(data)


def main(args: argparse.Namespace) -> int:
    if args.resume:
        summary = run(args.resume, resume=True, second_core=not args.one_core)
        root = args.resume
    else:
        config = build_config(args)
        if args.seed is not None:
            config = config.with_settings({"seed": args.seed})
        summary = run(args.out, config, second_core=not args.one_core)
        root = args.out
    for behavior, entry in summary["behaviors"].items():
        print(f"{behavior}: {_outcome(entry)}")
    report = write_report(root)
    print(f"report: {report} and {report.with_suffix('.html')} (open it in a browser)")
    return 0


def _outcome(entry: dict) -> str:
    """One behaviour's line of the run's summary."""
    if "discovery" not in entry:
        return f"stopped after {entry['stopped_after']}"
    found = f"new modules {entry['discovery']['new']}"
    h = entry["hierarchy"]
    if h:
        return f"{found}, integrated success {h['successes']}/{h['episodes']}"
    if entry.get("stopped_after"):
        return f"{found}, stopped after {entry['stopped_after']}"
    return f"{found}, not integrated: {entry['not_integrated_because']}"
