"""What the maintainers' refresh does with a record already filed: keep it, compact it, or score
the predictor again (``leaderboard.refresh.filed_action``), on committed records and altered copies."""

from __future__ import annotations

import gzip
import json
import shutil

import numpy as np

from graspbench.harness.results import PACKED_V1, compacted, is_compact, load, rescore, save
from graspbench.harness.tasks import get_task
from leaderboard.refresh import ON_V1_GRID, filed_action
from tests.leaderboard.test_shipped_records import BOARD


def _filed(name: str, task_dir: str):
    path = BOARD / "records" / task_dir / name
    record = load(path)
    return path, record, get_task(record["task"]["id"])


def _as_v1(record: dict, path):
    """``record`` written as the first packing wrote it: P(stable) on the 1/32768 grid, marker v1."""
    units = [
        {**u, "p": (np.rint(np.asarray(u["p"]) * 2**15) / 2**15).tolist()} if u["status"] == "ok" else u
        for u in record["units"]
    ]
    blob = {**rescore({**record, "units": units}), "arrays": PACKED_V1}
    path.write_bytes(gzip.compress(json.dumps(blob).encode()))
    return path


def test_a_compact_record_is_kept_and_anything_else_of_its_kind_is_scored_again(tmp_path):
    path, record, task = _filed("svm-1.1.json.gz", "sim-tasks-pouring-v1")
    fp, repeats = record["dataset"]["fingerprint"], record["splits"]["repeats"]
    assert is_compact(record) and filed_action(path, task, "svm", fp, repeats) == "keep"
    assert filed_action(path, task, "svm", fp, None) == "keep"  # evaluate's default repeats: whatever was filed
    assert filed_action(tmp_path / "none.json.gz", task, "svm", fp, repeats) == "score"
    assert filed_action(path, task, "svm", "0" * 16, repeats) == "score"  # another dataset
    assert filed_action(path, task, "svm", fp, repeats + 1) == "score"  # another repeat count


def test_a_full_precision_record_is_compacted_and_an_undeclared_v1_record_is_scored_again(tmp_path):
    path, record, task = _filed("svm-1.1.json.gz", "sim-tasks-pouring-v1")
    fp, repeats = record["dataset"]["fingerprint"], record["splits"]["repeats"]
    full = {
        **record,
        "units": [
            {**u, "p": (np.asarray(u["p"]) * (1 - 1e-3) + 1e-4 / 3).tolist()} if u["status"] == "ok" else u
            for u in record["units"]
        ],
    }
    save(rescore(full), tmp_path / "full.json.gz")
    assert filed_action(tmp_path / "full.json.gz", task, "svm", fp, repeats) == "compact"
    assert is_compact(compacted(load(tmp_path / "full.json.gz")))
    v1 = _as_v1(record, tmp_path / "v1.json.gz")
    assert "svm" not in ON_V1_GRID.get(task.track, {})
    assert filed_action(v1, task, "svm", fp, repeats) == "score"  # the grid's values cannot be un-rounded


def test_a_v1_record_that_on_v1_grid_declares_is_kept_as_filed(tmp_path):
    track, per = next(iter(ON_V1_GRID.items()))
    name = next(iter(per))
    filed = [
        p for p in (BOARD / "records").glob(f"*/{name}-*.json.gz") if get_task(load(p)["task"]["id"]).track == track
    ]
    path = next(p for p in filed if not is_compact(load(p)))  # one still on the v1 grid
    record = load(path)
    copy = shutil.copy(path, tmp_path / path.name)
    assert filed_action(copy, get_task(record["task"]["id"]), name, record["dataset"]["fingerprint"], None) == "keep"
    assert filed_action(copy, get_task(record["task"]["id"]), "svm", record["dataset"]["fingerprint"], None) == "score"
