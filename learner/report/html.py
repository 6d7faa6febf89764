"""``report.html``: the place to look at a run, one self-contained file.

The page (``static/report.html``, ``report.css`` and ``report.js``, package data) gets the run's
data (`learner.report.page_data`) as one compact JSON block, and its CSS and JavaScript inline:
it needs no network and works from ``file://``. Images are relative links to the run folder's own
figures and GIFs. Per behaviour it plays the recorded episodes on a canvas, with the attention
timeline under the field and one cursor for both; Table I beside the paper's, success rates,
learning curves, the GIFs, and a sweep's aggregate when the folder holds one.
"""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path
from typing import Any

from learner.loop.storage import RunFolder
from learner.report.page_data import page_data
from msl_env.files import atomic_write_text

MARKERS = ("/*msl:css*/", "/*msl:js*/", "/*msl:data*/")
"""Where the template takes the CSS, the JavaScript and the data, in this order."""


def render_page(data: dict[str, Any]) -> str:
    """The page's HTML with `data` (JSON-ready) inlined."""
    static = resources.files("learner.report") / "static"
    page = (static / "report.html").read_text(encoding="utf-8")
    css = (static / "report.css").read_text(encoding="utf-8")
    js = (static / "report.js").read_text(encoding="utf-8")
    # "<" only ever occurs inside JSON strings, where \u003c means the same: no "</script>"
    payload = json.dumps(_finite(data), separators=(",", ":"), allow_nan=False)
    for marker, text in zip(MARKERS, (css, js, payload.replace("<", "\\u003c")), strict=True):
        if page.count(marker) != 1:
            raise RuntimeError(f"the report template must hold {marker} once")
        page = page.replace(marker, text)
    return page


def write_page(folder: RunFolder) -> Path:
    """Write ``report.html`` of the run in `folder`; returns its path."""
    path = folder.path("report.html")
    atomic_write_text(path, render_page(page_data(folder)))
    return path


def _finite(value: Any) -> Any:
    """`value` with NaN and infinities as None (JSON has neither)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value
