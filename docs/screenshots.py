"""Regenerate the screenshots in docs/: the report in the browser its tests drive, and
``msl-learn teach`` in the window its test drives (the same scripted keys, SDL's dummy driver).

    PYTHONPATH=. SDL_VIDEODRIVER=dummy .venv/bin/python docs/screenshots.py RUN_DIR

RUN_DIR is a run folder whose report is written; the committed pictures come from
``msl-learn run --out runs/seen --no-media --stop-after discover`` (41 passes, 41 shots).
Writes docs/report-player.png, docs/report-table-one.png and docs/teach.png.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS.parent))  # the tests' browser and key script

import pygame  # noqa: E402
import pytest  # noqa: E402
from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.support.select import Select  # noqa: E402

from learner import cli  # noqa: E402
from tests.browser import BROWSER_MISSING, chromium, plot_x  # noqa: E402
from tests.keys import KeyScript  # noqa: E402

EPISODE, AT = 2, 0.55
"""The pass episode shown, and where in it the cursor stands (share of the plot's width)."""


def report(run: Path) -> None:
    if BROWSER_MISSING:
        raise SystemExit(BROWSER_MISSING)
    with chromium(1000, 1400) as driver:
        driver.get((run / "report.html").as_uri())
        section = driver.find_element("css selector", "section[data-behavior='pass']")
        Select(section.find_element("css selector", "select.episode")).select_by_index(EPISODE)
        timeline = section.find_element("css selector", "canvas.timeline")
        ActionChains(driver).move_to_element_with_offset(
            timeline, plot_x(timeline, AT), 0
        ).click().perform()
        player = section.find_element("css selector", ".player")
        driver.execute_script("arguments[0].scrollIntoView()", player)
        player.screenshot(str(DOCS / "report-player.png"))
        driver.find_element("css selector", "#table-one").screenshot(
            str(DOCS / "report-table-one.png")
        )


def teach() -> None:
    """One taught pass: forward, a left turn and on; the window as it is at frame 30."""
    script = (
        KeyScript()
        .tap(pygame.K_RETURN)
        .hold(pygame.K_w, 18)
        .hold(pygame.K_q, 14)
        .hold(pygame.K_w, 10)
        .tap(pygame.K_RETURN)
    )

    def snapshot(frame: int) -> None:
        if frame == 30:
            pygame.image.save(pygame.display.get_surface(), str(DOCS / "teach.png"))

    script.on_frame = snapshot
    with tempfile.TemporaryDirectory() as tmp, pytest.MonkeyPatch.context() as monkeypatch:
        script.install(monkeypatch)
        assert cli.main(["teach", "--episodes", "1", "--out", f"{tmp}/pass.npz"]) == 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    report(Path(sys.argv[1]))
    teach()
    print(f"wrote {', '.join(p.name for p in sorted(DOCS.glob('*.png')))} in {DOCS}")
