"""Atomic file writes: every file the package saves is complete or absent, never half written.

A writer gets a fresh temporary sibling of the target, opened with ``"x"`` (not `mkstemp`, whose
files are owner-only: the umask applies as for any other file); when the writer returns, the
temporary file is renamed over the target (`os.replace`, atomic on POSIX); when it raises, the
temporary file is removed and the target is untouched. A crash at any moment therefore leaves
the previous version or the new one. Data sets, GIFs, figures, module weights, specs and the
run folder's JSON all go through here.
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

__all__ = ["atomic_open", "atomic_write_text"]


@contextmanager
def atomic_open(path: str | os.PathLike, binary: bool = True) -> Iterator[IO]:
    """``with atomic_open(path) as fh: ...`` writes `path` atomically (parents created)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    try:
        with open(tmp, "xb" if binary else "x") as fh:
            yield fh
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write `text` to `path` atomically."""
    with atomic_open(path, binary=False) as fh:
        fh.write(text)
