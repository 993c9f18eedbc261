"""The graspbench console script: --help everywhere, info, check, predictors, and the demo job."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from graspbench.cli.main import SUBCOMMANDS

EXAMPLE = f"{Path(__file__).parents[3] / 'examples' / 'total_pressure.py'}:TotalPressure"
BROKEN = f"{Path(__file__).parents[1] / 'predictors' / 'predictors_for_tests.py'}:RowsDontSum"


def graspbench(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "graspbench.cli.main", *map(str, args)], capture_output=True, text=True, cwd=cwd
    )


@pytest.mark.parametrize("command", SUBCOMMANDS)
def test_every_subcommand_has_help(command):
    proc = graspbench(command, "--help")
    assert proc.returncode == 0 and "usage: graspbench " + command in proc.stdout


@pytest.mark.smoke  # the room's test in the second environment's run (tests/conftest.py)
def test_info_summarises_the_dataset(synthetic_root):
    proc = graspbench("info", synthetic_root)
    assert proc.returncode == 0, proc.stderr
    assert "episodes  36" in proc.stdout and "finger1_proximal: 14x6 @ 3.4 mm, 250 kPa" in proc.stdout
    summary = json.loads(graspbench("info", synthetic_root, "--json").stdout)
    assert summary["episodes"] == 36 and sum(summary["labels"].values()) == 36
    assert summary["hand"]["joints"][-1] == "preshape"


def test_info_on_a_missing_dataset_is_one_line(tmp_path):
    proc = graspbench("info", tmp_path / "nope")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().count("\n") == 0 and "no dataset directory" in proc.stderr


def test_check_passes_a_good_predictor_and_names_a_broken_one(synthetic_root):
    good = graspbench("check", EXAMPLE, "--dataset", synthetic_root)
    assert good.returncode == 0 and "check_predictor(TotalPressure): ok" in good.stdout
    bad = graspbench("check", BROKEN, "--dataset", synthetic_root)
    assert bad.returncode == 1 and "FAILED predict_proba_rows_sum_to_one" in bad.stdout


def test_predictors_lists_without_crashing():
    proc = graspbench("predictors")
    assert proc.returncode == 0, proc.stderr


def test_demo_runs_end_to_end_and_reuses_its_dataset(tmp_path):
    out = tmp_path / "demo"
    demo = ("demo", "--rig", "synthetic", "--out", out, "--episodes", 30, "--predictor", EXAMPLE, "--repeats", 1)
    # every shipped baseline and floor costs 3 minutes here, and each sandboxed submission some 20 s: the
    # floor shows the baselines' path (a baseline through the same sandbox: tests/leaderboard/test_cheats.py)
    first = graspbench(*demo, "--baselines", "floor-majority")
    assert first.returncode == 0, first.stderr[-2000:]
    assert "[4/4] graspbench/demo-demo-v1: 1 x 5 outer x 3 inner folds on 30 episodes" in first.stdout
    assert "example-total-pressure" in first.stdout and "floor-majority (floor)" in first.stdout
    assert " svm " not in first.stdout and "adaboost" not in first.stdout
    assert "corrected resampled t-test" in first.stdout  # the comparison table
    s = r"[0-9]+\.[0-9] s"
    assert re.search(
        rf"step times: record {s}, validate {s}, check {s}, score {s}, figures and page {s}; {s} in all",
        first.stdout,
    ), first.stdout[-600:]
    results = tmp_path / "demo-results"
    records = tmp_path / "demo-leaderboard" / "records" / "demo-demo-v1"
    assert sorted(p.name for p in records.iterdir()) == ["example-total-pressure-1.0.json", "floor-majority-1.0.json"]
    assert (results / "figures" / "demo-demo-roc.png").exists()
    index = results / "site" / "index.html"
    assert f"leaderboard: open {index.resolve().as_uri()}" in first.stdout and "floor-majority 1.0" in index.read_text()
    second = graspbench(*demo, "--no-baselines")
    assert second.returncode == 0 and "reusing the dataset" in second.stdout


def test_demo_names_an_unknown_baseline_before_it_records(tmp_path):
    proc = graspbench(
        "demo", "--rig", "synthetic", "--out", tmp_path / "d", "--predictor", EXAMPLE, "--baselines", "svn"
    )
    assert proc.returncode != 0 and "--baselines: svn (did you mean 'svm'?) not among the shipped" in proc.stderr
    assert not (tmp_path / "d").exists()


def test_demo_refuses_to_touch_a_folder_that_is_not_a_dataset(tmp_path):
    (tmp_path / "stuff").mkdir()
    (tmp_path / "stuff" / "keep.txt").write_text("mine")
    proc = graspbench("demo", "--out", tmp_path / "stuff", "--predictor", EXAMPLE)
    assert proc.returncode == 2 and "is not a valid dataset" in proc.stderr
    assert (tmp_path / "stuff" / "keep.txt").read_text() == "mine"
    assert sorted(p.name for p in (tmp_path / "stuff").iterdir()) == ["keep.txt"]
