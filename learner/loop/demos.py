"""Demonstrations given to a run instead of recorded (``msl-learn run --demos``).

`RunConfig.demos` names a folder of ``<behavior>.npz`` files, or a comma-separated list of
``.npz`` files whose ``metadata["behavior"]`` says which behaviour each one shows: sets recorded
by ``msl-learn observe`` or taught by a person (``msl-learn teach``). `given_demos` reads and
checks all of them before anything is learned, so a wrong file stops the run at its start, by
name; the record stage then copies each behaviour's set into the run folder.
"""

from __future__ import annotations

from pathlib import Path

from demonstrators.dataset import DemonstrationSet


def given_demos(spec: str, behaviors: tuple[str, ...]) -> dict[str, Path]:
    """Behaviour -> the file of its demonstrations, one for each of `behaviors`.

    Raises ValueError naming the file that is missing, not a demonstration set, shows a
    behaviour the run does not watch, is named after another behaviour than the one it shows
    (in a folder), or shows a behaviour another file already shows; and naming a behaviour
    without a file."""
    names = [p.strip() for p in spec.split(",") if p.strip()]
    in_folder = len(names) == 1 and Path(names[0]).is_dir()
    files = sorted(Path(names[0]).glob("*.npz")) if in_folder else [Path(p) for p in names]
    if not files:
        raise ValueError(f"demos {spec!r} names no .npz file")
    found: dict[str, Path] = {}
    for path in files:
        if path.suffix != ".npz":
            raise ValueError(f"demos: {str(path)!r} is not a .npz file")
        if not path.is_file():
            raise ValueError(f"demos: {path} does not exist")
        behavior = DemonstrationSet.load(path).behavior
        if in_folder and path.stem != behavior:
            raise ValueError(
                f"demos: {path} shows {behavior!r}, not the {path.stem!r} its name says"
            )
        if behavior not in behaviors:
            raise ValueError(
                f"demos: {path} shows {behavior!r}, which this run does not watch "
                f"(behaviors: {', '.join(behaviors)})"
            )
        if behavior in found:
            raise ValueError(f"demos: {found[behavior]} and {path} both show {behavior!r}")
        found[behavior] = path
    missing = [b for b in behaviors if b not in found]
    if missing:
        raise ValueError(
            f"demos {spec!r} hold no {missing[0]!r} demonstrations (they show "
            f"{', '.join(sorted(found))}): give them, or choose the behaviors"
        )
    return found
