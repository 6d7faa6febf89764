"""Headless Chromium for the report's browser tests (and ``docs/screenshots.py``): Debian's
``chromium`` driven through its matching ``chromedriver`` by Selenium.

Selenium rather than Playwright: Playwright drives a browser build of its own, which cannot be
downloaded here, while Debian's chromedriver is made for exactly the Debian chromium beside it;
the Selenium package is pure Python. `BROWSER_MISSING` says in one line why no browser can run
(the tests then skip); `.ci/run` installs both packages, so CI always has one.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--force-device-scale-factor=1",
)
"""Headless, and no connection of its own: this network refuses them."""


def _missing() -> str | None:
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "no browser test: the selenium package is not installed (the dev extra has it)"
    for path in (CHROMIUM, CHROMEDRIVER):
        if not path.exists():
            return f"no browser test: {path} is missing (apt-get install chromium chromium-driver)"
    return None


BROWSER_MISSING = _missing()


@contextmanager
def chromium(width: int = 1200, height: int = 900) -> Iterator:
    """A Selenium WebDriver on a fresh headless Chromium profile that keeps the console log."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="msl-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for flag in (*FLAGS, f"--user-data-dir={profile}", f"--window-size={width},{height}"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=options)
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def plot_x(timeline, share: float) -> int:
    """The offset from a report timeline's centre, in CSS pixels, of `share` of its time axis
    (the page puts the axis' place on the canvas as ``data-plot-left`` and ``-width``)."""
    scale = timeline.size["width"] / int(timeline.get_attribute("width"))
    left = float(timeline.get_attribute("data-plot-left"))
    width = float(timeline.get_attribute("data-plot-width"))
    return round((left + share * width) * scale - timeline.size["width"] / 2)
