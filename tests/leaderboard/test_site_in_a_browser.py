"""The leaderboard page in headless Chromium (Debian's chromium + chromium-driver, driven by Selenium).

Built from records of three baselines and the example predictor, opened from the file system: a table
sorts by score, an entry opens, its plots have rendered. The screenshot is kept in
``test-artifacts/`` (or ``$GRASPBENCH_ARTIFACTS``). The records are scored in process: what is under
test here is the page; the sandboxed path that files them is test_submit.py's (a page of sandboxed
records: test_cli.py's demo).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from graspbench.harness.evaluate import evaluate
from graspbench.harness.results import save
from graspbench.harness.tasks import Task
from graspbench.predictors.registry import make_predictor
from leaderboard.site import build_site, records_in

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM, DRIVER = shutil.which("chromium"), shutil.which("chromedriver")
TINY = Task(
    "tiny-board",
    1,
    "synthetic",
    protocol={"kind": "rdcv", "repeats": 2, "outer": 3, "inner": 2},
    seed=0,
    description="two repeats of 3 x 2 folds on the synthetic test dataset",
)

pytestmark = pytest.mark.skipif(
    not (CHROMIUM and DRIVER), reason="needs chromium and chromedriver (./dev installs them)"
)


@pytest.fixture(scope="module")
def site(synthetic_root, tmp_path_factory):
    board = tmp_path_factory.mktemp("board")
    store = tmp_path_factory.mktemp("splits")
    for spec in ("adaboost", "svm", "klr", f"{ROOT / 'examples' / 'total_pressure.py'}:TotalPressure"):
        record = evaluate(make_predictor(spec), TINY, synthetic_root, split_store=store)
        save(record, board / "records" / TINY.name / f"{record['predictor']['name']}.json")
    return build_site(records_in(board / "records"), tmp_path_factory.mktemp("site") / "site")


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp_path_factory.mktemp('chromium')}",
        "--window-size=1400,1000",
    ):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(DRIVER), options=options)
    yield driver
    driver.quit()


def _column(driver, table, col):
    return [
        row.find_elements("tag name", "td")[col].get_attribute("data-sort")
        for row in table.find_elements("css selector", "tbody tr")
    ]


def test_the_page_sorts_opens_an_entry_and_shows_its_plots(site, browser):
    browser.get(site.as_uri())
    assert "graspbench leaderboard" in browser.title
    table = browser.find_element("css selector", "table.board")
    names = _column(browser, table, 0)
    assert sorted(n.split()[0] for n in names) == ["adaboost", "example-total-pressure", "klr", "svm"]
    header = table.find_elements("css selector", "thead th")[1]  # the task's score column
    header.click()
    scores = [float(v) for v in _column(browser, table, 1)]
    assert scores == sorted(scores, reverse=True)
    header.click()
    assert [float(v) for v in _column(browser, table, 1)] == sorted(scores)
    assert browser.find_elements("css selector", "td.best"), "the best entry is marked"

    first = table.find_element("css selector", "tbody tr td.name a")
    name = first.text
    first.click()
    assert name in browser.find_element("tag name", "h1").text
    figures = browser.find_elements("css selector", "figure.plot")
    assert [f.get_attribute("data-figure") for f in figures] == ["roc", "p_stable", "log_odds", "reliability"]
    for figure in figures:  # drawn inline as SVG: laid out at full size, with a curve in it
        svg = figure.find_element("tag name", "svg")
        assert svg.size["width"] > 300 and svg.size["height"] > 200
        curves = svg.find_elements("tag name", "polyline")
        assert curves and all(c.size["width"] > 20 for c in curves[-1:]), figure.get_attribute("data-figure")
    artifacts = Path(os.environ.get("GRASPBENCH_ARTIFACTS", ROOT / "test-artifacts"))
    artifacts.mkdir(parents=True, exist_ok=True)
    shot = artifacts / "leaderboard-entry.png"
    assert browser.save_screenshot(str(shot)) and shot.stat().st_size > 20_000
    browser.back()
    assert browser.save_screenshot(str(artifacts / "leaderboard-index.png"))
