"""The committed reproduction (docs/thesis) is what its committed records give, byte for byte, and the
check that says so fails on a page its records do not give."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from experiments.reproduce import PAGE, check, rebuild
from graspbench.errors import DatasetError

pytestmark = pytest.mark.both  # the page rebuilt byte for byte under the other environment's numeric stack and lerobot

THESIS = Path(__file__).resolve().parents[2] / "docs" / "thesis"


def test_the_committed_page_rebuilds_from_the_committed_records_and_an_edited_one_does_not(tmp_path):
    built = rebuild(THESIS)  # nothing runs: every record is committed, the page is rebuilt from them
    assert check(THESIS, rebuilt=built) == []
    edited = tmp_path / "thesis"
    shutil.copytree(THESIS, edited, ignore=shutil.ignore_patterns("data"))
    page = edited / PAGE[0]
    text = page.read_text()
    assert "❔ inconclusive" in text
    page.write_text(text.replace("❔ inconclusive", "✅ held", 1))  # a verdict its records do not give
    assert check(edited, rebuilt=built) == [PAGE[0]]  # the same records: the same rebuilt page


def test_a_folder_without_its_records_is_a_one_line_error(tmp_path):
    skip = shutil.ignore_patterns("data", "sim-pose-touch-box-klr-pose.json.gz")
    shutil.copytree(THESIS, tmp_path / "thesis", ignore=skip)
    with pytest.raises(DatasetError, match=r"no record sim-pose-touch-box-klr-pose\.json\.gz \(1 missing\)"):
        check(tmp_path / "thesis")
    with pytest.raises(DatasetError, match="holds no committed reproduction"):
        check(tmp_path)
    shutil.copytree(THESIS, tmp_path / "no-selection", ignore=shutil.ignore_patterns("data", "selection.json"))
    with pytest.raises(DatasetError, match=r"selection\.json: no such file"):
        check(tmp_path / "no-selection")  # figure 5.6's selections are committed, not re-made by a check
