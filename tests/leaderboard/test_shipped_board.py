"""The leaderboard shipped as data: the records committed under ``leaderboard/records/`` verify
(signature by a committed key, scores recomputed from the stored fold predictions, the task as
defined today, the metric version), every current task has a record of every shipped baseline
and floor that may read it (but those of the tracks ``leaderboard.refresh.PENDING_TRACKS`` names,
with why), and the page built from them in a fresh clone shows each of them in headless Chromium.
The records' total size is printed (``-s``) and bounded.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from graspbench.harness.evaluate import refuse_hidden
from graspbench.harness.tasks import get_task
from graspbench.predictors.registry import make_predictor
from leaderboard.audit import record_files, verify_leaderboard
from leaderboard.refresh import PENDING_TRACKS, shipped_predictors
from leaderboard.site import build_site, records_in

ROOT = Path(__file__).resolve().parents[2]
BOARD = ROOT / "leaderboard"
CHROMIUM, DRIVER = shutil.which("chromium"), shutil.which("chromedriver")
SIZE_BUDGET = 8_000_000  # bytes: the folder must stay small enough to live in the repository


def _expected() -> dict[str, set[str]]:
    """Per shipped task id, the shipped predictors that may read it (the ones refresh files)."""
    from graspbench.harness.tasks import all_tasks

    out = {}
    for name in all_tasks():
        task = get_task(name)
        if task.deprecated or task.track in PENDING_TRACKS:
            continue
        ok = set()
        for spec in shipped_predictors():
            try:
                refuse_hidden(make_predictor(spec), task)
            except Exception:  # noqa: BLE001 - it reads what the task hides: refresh files nothing
                continue
            ok.add(spec)
        out[task.id] = ok
    return out


def test_the_committed_records_verify_and_are_small():
    problems, checked = verify_leaderboard(BOARD, report=True)
    assert checked["records"] > 0, "no record is shipped under leaderboard/records/"
    assert problems == [], "\n".join(problems)
    size = sum(p.stat().st_size for p in record_files(BOARD))
    print(f"\n{checked['records']} committed records, {size / 1e6:.2f} MB in leaderboard/records/")
    assert size < SIZE_BUDGET, f"the committed records take {size / 1e6:.2f} MB, over {SIZE_BUDGET / 1e6:.0f} MB"


def test_a_pending_track_is_a_current_track_and_says_why():
    from graspbench.harness.tasks import all_tasks

    tracks = {t.track for t in all_tasks().values() if not t.deprecated}
    assert all(track in tracks and why for track, why in PENDING_TRACKS.items()), PENDING_TRACKS


def test_every_shipped_task_has_every_baseline_and_floor():
    filed: dict[str, set[str]] = {}
    for record in records_in(BOARD / "records"):
        filed.setdefault(record["task"]["id"], set()).add(record["submission"]["spec"])
    expected = _expected()
    assert expected, "no current task"
    missing = {task: sorted(names - filed.get(task, set())) for task, names in expected.items()}
    assert not any(missing.values()), f"records missing: { {t: m for t, m in missing.items() if m} }"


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
                        assert "[" in text and "repeats" in text, f"{task} {name}: {text!r}"
                        shown.setdefault(task, set()).add(name)
        for task, names in _expected().items():
            cards = {make_predictor(n).card.name for n in names}
            assert cards <= shown.get(task, set()), f"{task}: the page lacks {sorted(cards - shown.get(task, set()))}"
        floors = driver.find_elements("css selector", "tr.floor")
        assert floors, "the floors are reference rows of the page"
    finally:
        driver.quit()
