"""``report.html`` of a quick run in a real browser (headless Chromium, `tests.browser`): it loads
from ``file://`` without a console error, the timeline and the player move one cursor both ways
(canvas pixels compared before and after), and the page shows Table I and the success rates that
the run folder holds."""

from __future__ import annotations

import base64
import io
import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from learner.loop.storage import RunFolder
from learner.loop.sweep import Sweep, SweepRun, write_sweep
from learner.report import write_report
from learner.report.page_data import discovered_specs
from learner.report.table_one import PAPER_TABLE_I, best_match
from tests.browser import BROWSER_MISSING, chromium, plot_x

pytestmark = pytest.mark.skipif(BROWSER_MISSING is not None, reason=str(BROWSER_MISSING))


@pytest.fixture(scope="module")
def browser():
    with chromium() as driver:
        yield driver


@pytest.fixture(scope="module")
def page(browser, quick_run: Path):
    browser.get((quick_run / "report.html").as_uri())
    return browser


def pixels(driver, canvas) -> np.ndarray:
    """The canvas's pixels (H, W, 4), as the page drew them."""
    url = driver.execute_script("return arguments[0].toDataURL('image/png')", canvas)
    png = base64.b64decode(url.split(",", 1)[1])
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))


def changed(before: np.ndarray, after: np.ndarray) -> int:
    return int(np.any(before != after, axis=2).sum())


def section(page, behavior: str):
    return page.find_element("css selector", f"section[data-behavior='{behavior}']")


def test_the_page_loads_without_a_console_error(page) -> None:
    errors = [e for e in page.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == []
    assert page.find_element("tag name", "h1").text.startswith("Learning soccer behaviours")


def test_scrubbing_the_timeline_moves_the_player(page, quick_run: Path) -> None:
    """A click at 60 % of the timeline's plot moves the cursor to about 60 % of the episode:
    the slider and clock follow and the field is redrawn (robots elsewhere); dragging on to 90 %
    moves it again."""
    from selenium.webdriver.common.action_chains import ActionChains

    pass_ = section(page, "pass")
    field = pass_.find_element("css selector", "canvas.field")
    timeline = pass_.find_element("css selector", "canvas.timeline")
    slider = pass_.find_element("css selector", "input.scrub")
    samples = int(slider.get_attribute("max")) + 1
    assert int(slider.get_attribute("value")) == 0
    before = pixels(page, field)
    ActionChains(page).move_to_element_with_offset(
        timeline, plot_x(timeline, 0.6), 0
    ).click().perform()
    at = int(slider.get_attribute("value"))
    assert abs(at - 0.6 * (samples - 1)) <= 2
    assert f"sample {at}" in pass_.find_element("css selector", ".time").text
    assert changed(before, pixels(page, field)) > 500
    middle = pixels(page, field)
    step = plot_x(timeline, 0.9) - plot_x(timeline, 0.6)
    ActionChains(page).click_and_hold().move_by_offset(step, 0).release().perform()
    assert abs(int(slider.get_attribute("value")) - 0.9 * (samples - 1)) <= 2
    assert changed(middle, pixels(page, field)) > 500


def test_the_player_moves_the_timeline_cursor(page) -> None:
    """The slider (keyboard) and Play both move the cursor drawn on the timeline; another
    episode from the picker redraws the timeline and restarts at sample 0."""
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.select import Select
    from selenium.webdriver.support.wait import WebDriverWait

    shoot = section(page, "shoot")
    timeline = shoot.find_element("css selector", "canvas.timeline")
    slider = shoot.find_element("css selector", "input.scrub")
    before = pixels(page, timeline)
    for _ in range(20):
        slider.send_keys(Keys.ARROW_RIGHT)
    assert int(slider.get_attribute("value")) == 20
    assert changed(before, pixels(page, timeline)) > 100
    shoot.find_element("css selector", "button.play").click()
    WebDriverWait(page, 10).until(lambda _: int(slider.get_attribute("value")) > 25)
    shoot.find_element("css selector", "button.play").click()  # pause
    before = pixels(page, timeline)
    Select(shoot.find_element("css selector", "select.episode")).select_by_index(3)
    assert int(slider.get_attribute("value")) == 0
    assert changed(before, pixels(page, timeline)) > 1000
    assert [e for e in page.get_log("browser") if e["level"] == "SEVERE"] == []


def test_table_one_and_the_success_rates_are_those_of_the_run(page, quick_run: Path) -> None:
    """Table I's 'ours' column names the discovered module that matches each paper module; every
    success-rate row of every behaviour is the evaluation that summary.json holds."""
    folder = RunFolder(quick_run)
    summary = json.loads((quick_run / "summary.json").read_text())
    specs = discovered_specs(folder, list(summary["behaviors"]))
    for paper in PAPER_TABLE_I:
        row = page.find_element("css selector", f"#table-one-table tr[data-paper='{paper}']")
        match = best_match(specs, paper)
        assert row.find_element("css selector", ".ours").text == (
            match.name if match else "no match"
        )
    for behavior, entry in summary["behaviors"].items():
        expected = {f"module {m} (random starts)": ev for m, ev in entry["modules"].items()}
        expected[f"integrated {behavior} (env success)"] = entry["hierarchy"]
        rows = section(page, behavior).find_elements(
            "css selector", "table.success tr[data-learner]"
        )
        shown = {
            r.get_attribute("data-learner"): [
                r.find_element("css selector", f".{k}").text
                for k in ("successes", "trials", "rate")
            ]
            for r in rows
        }
        assert shown == {
            k: [str(ev["successes"]), str(ev["episodes"]), f"{ev['success_rate']:.2f}"]
            for k, ev in expected.items()
        }


def test_a_sweep_in_the_folder_is_aggregated_on_the_page(browser, tmp_path: Path) -> None:
    """A folder holding only a sweep.json: one row per configuration, repeats pooled."""
    runs = [
        SweepRun(f"s{seed}", {"seed": seed, "watch.threshold": t}, {"pass.integrated": rate})
        for seed, t, rate in [(0, 0.2, 0.8), (1, 0.2, 0.9), (0, 0.3, 0.5)]
    ]
    write_sweep(RunFolder(tmp_path).sweep(), Sweep(runs, "two thresholds"))
    write_report(tmp_path)
    browser.get((tmp_path / "report.html").as_uri())
    cells = browser.find_elements("css selector", "#sweep-groups td[data-metric='pass.integrated']")
    assert [c.text for c in cells] == [
        "0.850 ± 0.071 (0.800–0.900, n 2)",
        "0.500 ± 0.000 (0.500–0.500, n 1)",
    ]
    assert [e for e in browser.get_log("browser") if e["level"] == "SEVERE"] == []
