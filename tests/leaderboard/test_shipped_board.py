"""The leaderboard shipped as data, rendered: the page built from the committed records in a fresh
clone shows every current task with every shipped baseline and floor that may read it (those of
what ``leaderboard.refresh.PENDING`` names aside), checked in headless Chromium. The records
themselves: test_shipped_records.py.
"""

from __future__ import annotations

import shutil

import pytest

from graspbench.predictors.registry import make_predictor
from leaderboard.site import _entry_file, build_site, records_in
from tests.leaderboard.test_shipped_records import BOARD, _expected

CHROMIUM, DRIVER = shutil.which("chromium"), shutil.which("chromedriver")


@pytest.mark.skipif(not (CHROMIUM and DRIVER), reason="needs chromium and chromedriver (./dev installs them)")
def test_the_shipped_board_renders_every_task_with_every_baseline_and_floor(tmp_path):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    records = records_in(BOARD / "records")
    index = build_site(records, tmp_path / "site", figures=False)  # the tables; entry figures: test_site_in_a_browser
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", f"--user-data-dir={tmp_path / 'chromium'}"):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(DRIVER), options=options)
    try:
        driver.get(index.as_uri())
        # Read in one script: a WebDriver round trip per cell costs more than the page's build.
        tables = driver.execute_script(
            """return [...document.querySelectorAll('table.board')].map(t => ({
                heads: [...t.querySelectorAll('thead th')].map(th => th.title),
                rows: [...t.querySelectorAll('tbody tr')].map(tr => [...tr.querySelectorAll('td')].map(
                    td => [td.innerText, td.dataset.sort === undefined ? null : td.dataset.sort]))}))"""
        )
        shown: dict[str, set[str]] = {}
        for table in tables:
            heads = table["heads"][1:-1]
            for cells in table["rows"]:
                name = cells[0][0].split()[0]
                for task, (text, sort) in zip(heads, cells[1:-1]):
                    if sort != "-1":
                        assert ("[" in text or "no interval (a single score)" in text) and "repeats" in text, (
                            f"{task} {name}: {text!r}"
                        )
                        assert "variants 0." in text or "sensor-shift" not in task, f"{task} {name}: {text!r}"
                        shown.setdefault(task, set()).add(name)
        for task, names in _expected().items():
            cards = {make_predictor(n).card.name for n in names}
            assert cards <= shown.get(task, set()), f"{task}: the page lacks {sorted(cards - shown.get(task, set()))}"
        floors = driver.find_elements("css selector", "tr.floor")
        assert floors, "the floors are reference rows of the page"
        shifted = next(
            r for r in records if r["task"]["name"] == "sim-sensor-shift-soft" and r["predictor"]["name"] == "svm"
        )
        driver.get((index.parent / _entry_file(shifted)).as_uri())
        rows = driver.execute_script(
            """const h = [...document.querySelectorAll('h2')].find(h => h.innerText.startsWith('Under each'));
            return h ? [...h.nextElementSibling.nextElementSibling.querySelectorAll('tr')].slice(1).map(
                tr => tr.innerText) : []"""
        )
        assert len(rows) == 7 and all(r.startswith("sensor_") for r in rows), rows  # the 7 shifted sensors
    finally:
        driver.quit()
