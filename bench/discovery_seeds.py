"""Discovery on every recording seed, through the command line a user types.

For each recording seed s (default 0-19) and each behaviour (pass, shoot):

- ``msl-learn observe --behavior B --episodes 41 --seed s`` then ``msl-learn discover`` on it
  (empty repertoire), and
- ``msl-learn run --behaviors pass,shoot --seed s --stop-after discover --no-media``: the loop up
  to the end of discovery (the shots watched with the passes' specs suppressing attention).

Counted: crashes (a non-zero exit status or an exception), and Table I
(`learner.report.table_one.recovered`): passes must give the paper's LM1 and LM2, shots LM1 and
LM3, each exactly once (in the loop the shots reuse the passes' LM1: no second approach).

Run (about 15 minutes on 2 cores)::

    python bench/discovery_seeds.py [--seeds 0-19] [--keep DIR]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import tempfile
import time
from pathlib import Path

from learner import cli
from learner.discovery.spec import ModuleSpec
from learner.report.table_one import PAPER_BEHAVIOURS, recovered
from learner.sweep.grid import parse_seeds


def _cli(argv: list[str]) -> tuple[int, str]:
    """Run one command in-process, its output captured; an exception counts as exit 99."""
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = cli.main(argv)
    except BaseException as exc:  # a traceback is exactly what this bench counts
        return 99, f"{type(exc).__name__}: {exc}"
    return code, (err.getvalue().strip().splitlines() or [""])[-1]


def _specs(folder: Path, names: list[str] | None = None) -> list[ModuleSpec]:
    paths = (
        sorted(folder.glob("LM*.json")) if names is None else [folder / f"{n}.json" for n in names]
    )
    return [ModuleSpec.from_json(p.read_text()) for p in paths]


def sweep(seeds: list[int], root: Path) -> dict:
    rows = []
    for seed in seeds:
        row = {"seed": seed}
        for behavior in PAPER_BEHAVIOURS:
            demos, found = root / f"{behavior}{seed}.npz", root / f"{behavior}{seed}"
            code, last = _cli(
                ["observe", "--behavior", behavior, "--seed", str(seed), "--out", str(demos)]
            )
            if code == 0:
                code, last = _cli(["discover", str(demos), "--out", str(found)])
            row[f"discover {behavior}"] = (
                recovered(behavior, _specs(found), []) if code == 0 else f"exit {code}: {last}"
            )
        run = root / f"run{seed}"
        argv = ["run", "--seed", str(seed), "--stop-after", "discover", "--no-media"]
        code, last = _cli([*argv, "--out", str(run)])
        for behavior in PAPER_BEHAVIOURS:
            if code:
                row[f"run {behavior}"] = f"exit {code}: {last}"
                continue
            seen = json.loads((run / "discovery" / f"{behavior}.json").read_text())
            new, reused = (_specs(run / "specs", seen[k]) for k in ("new", "existing"))
            row[f"run {behavior}"] = recovered(behavior, new, reused)
        rows.append(row)
        print(json.dumps(row), flush=True)
    columns = [c for c in rows[0] if c != "seed"]
    return {
        c: {
            "table_one": sum(r[c] is True for r in rows),
            "crashes": sum(isinstance(r[c], str) for r in rows),
            "of": len(rows),
        }
        for c in columns
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", default="0-19", help="a range a-b or a list a,b,c")
    parser.add_argument("--keep", type=Path, help="keep the recordings and outputs here")
    args = parser.parse_args()
    seeds = parse_seeds(args.seeds)
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="seeds-") as tmp:
        root = args.keep or Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        totals = sweep(seeds, root)
    print(f"\n{'path':16} {'Table I':>8} {'crashes':>8}   (of {len(seeds)} recording seeds)")
    for column, t in totals.items():
        print(f"{column:16} {t['table_one']:>8} {t['crashes']:>8}")
    print(f"{time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
