"""The run folder: the one owner of its layout, and the ledger of finished stages.

```
RUN/
  config.json            the RunConfig (every parameter)
  state.json             finished stages (resume skips them) and their wall seconds
  summary.json           success rates, env steps, wall time
  demos/<behavior>.npz   the recorded demonstrations (with ground truth)
  watch/<behavior>.npz   A, A_hat, remarkable samples, recognised kicks, goal entries per episode
  discovery/<behavior>.json   every selection round, online decisions, the result, the
                              repertoire it entered and the kick powers it showed
  specs/<module>.json, specs/result_<behavior>.json   module specs and results
  training/<module>.json learning curve and evaluation
  hierarchy/<behavior>.json   curve, evaluation, options (its modules, behaviours, kick powers)
  repertoire/            modules and hierarchies (`learner.act.repertoire` layout)
  checkpoints/<module>.pt     module training checkpoints
  media/<name>.gif       modules and integrated behaviours
  figures/*.png, report.md, report.html   (written by `learner.report`)
  sweep.json             a sweep's runs and their metrics, if any (`learner.loop.sweep`)
```

Every write is atomic (`msl_env.files`), so a killed run leaves each file complete or absent.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from learner.act.repertoire import Repertoire
from learner.discovery.spec import ModuleSpec
from msl_env.files import atomic_open, atomic_write_text


class RunFolder:
    """Paths, JSON files and the stage ledger of one run."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.repertoire = Repertoire(self.root / "repertoire")

    # -------------------------------------------------------------------------------- paths
    def path(self, *parts: str) -> Path:
        """A path inside the run (its parent folder created)."""
        p = self.root.joinpath(*parts)
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def demos(self, behavior: str) -> Path:
        return self.path("demos", f"{behavior}.npz")

    def watched(self, behavior: str) -> Path:
        return self.path("watch", f"{behavior}.npz")

    def spec(self, name: str) -> Path:
        return self.path("specs", f"{name}.json")

    def read_spec(self, name: str) -> ModuleSpec:
        """The spec of module `name` (an error naming the file when it is missing or damaged)."""
        return ModuleSpec.from_json(self.root.joinpath("specs", f"{name}.json").read_text())

    def result(self, behavior: str) -> Path:
        return self.path("specs", f"result_{behavior}.json")

    def checkpoint(self, module: str) -> Path:
        return self.path("checkpoints", f"{module}.pt")

    def media(self, name: str) -> Path:
        return self.path("media", f"{name}.gif")

    def media_if_any(self, name: str) -> Path | None:
        """The GIF of `name` if the run made one (nothing created)."""
        path = self.root / "media" / f"{name}.gif"
        return path if path.exists() else None

    def sweep(self) -> Path:
        return self.root / "sweep.json"

    def figure(self, name: str) -> Path:
        return self.path("figures", f"{name}.png")

    # --------------------------------------------------------------------------- JSON files
    def write_json(self, data: Any, *parts: str) -> None:
        atomic_write_text(self.path(*parts), json.dumps(data, indent=2, default=_json_default))

    def read_json(self, *parts: str) -> Any:
        """The JSON file at `parts`; a missing or damaged one raises an error naming it."""
        path = self.root.joinpath(*parts)
        try:
            return json.loads(path.read_text())
        except FileNotFoundError:
            raise FileNotFoundError(
                f"{path} is missing: {self.root} is not a complete run folder"
            ) from None
        except (json.JSONDecodeError, UnicodeDecodeError) as err:
            raise ValueError(f"{path} is damaged (not JSON: {err})") from None

    def read_json_if_any(self, *parts: str) -> Any:
        """The JSON at `parts`, or None when the file is not there (yet)."""
        return self.read_json(*parts) if self.root.joinpath(*parts).exists() else None

    def discovery(self, behavior: str) -> dict:
        return self.read_json("discovery", f"{behavior}.json")

    def training(self, module: str) -> dict:
        return self.read_json("training", f"{module}.json")

    def hierarchy(self, behavior: str) -> dict:
        return self.read_json("hierarchy", f"{behavior}.json")

    def write_arrays(self, path: Path, arrays: dict[str, np.ndarray]) -> None:
        with atomic_open(path) as fh:
            np.savez_compressed(fh, **arrays)

    def copy_in(self, source: Path, path: Path) -> None:
        """Copy the file `source` (from outside the run) to `path`, byte for byte."""
        with open(source, "rb") as src, atomic_open(path) as fh:
            shutil.copyfileobj(src, fh)

    # ------------------------------------------------------------------------------- ledger
    def _ledger(self) -> dict:
        ledger = self.read_json_if_any("state.json") or {"done": []}
        if not isinstance(ledger, dict) or not isinstance(ledger.get("done"), list):
            raise ValueError(f"{self.root / 'state.json'} is damaged: no list of finished stages")
        return ledger

    def done(self) -> set[str]:
        return set(self._ledger()["done"])

    def stage_seconds(self) -> dict[str, float]:
        """Wall seconds of every finished stage, as its run measured them."""
        return dict(self._ledger().get("seconds", {}))

    def mark(self, stage: str, seconds: float) -> None:
        """Record `stage` as finished after `seconds` of wall."""
        ledger = self._ledger()
        ledger["done"] = sorted({*ledger["done"], stage})
        ledger["seconds"] = {**ledger.get("seconds", {}), stage: round(seconds, 2)}
        atomic_write_text(self.root / "state.json", json.dumps(ledger, indent=2))


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if dataclasses.is_dataclass(value):
        return dataclasses.asdict(value)
    raise TypeError(f"cannot serialise {type(value).__name__}")
