"""The sensor-shift command: table and figure from real harness runs on a small recording of the rig."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)

import graspbench  # noqa: E402
from experiments.sensor_shift import drops, run, shift_tasks  # noqa: E402
from graspbench.rigs import record  # noqa: E402


def test_the_track_writes_a_train_by_test_table_and_its_figure(tmp_path):
    data = tmp_path / "rig-20"
    record("pybullet", data, episodes=20, seed=9, progress=False, recipe="sim-hierarchy-v1", workers=2)
    tasks = shift_tasks(["thesis", "coarse"], repeats=1, outer=3, inner=2)
    assert [t.sensor_shift.train for t in tasks] == ["thesis", "coarse", "randomised"]
    table_md = run(
        data=graspbench.load(data), out=tmp_path / "out", jobs=1, predictors=("svm-raw",), tasks=tasks, progress=False
    )
    table = json.loads((tmp_path / "out" / "table.json").read_text())
    acc = table["accuracy"]["svm-raw"]
    assert set(acc) == {"thesis", "coarse", "randomised"} and all(set(acc[a]) >= {"thesis", "coarse"} for a in acc)
    d = drops(table, "svm-raw")
    assert d.shape == (3, 2) and np.allclose(np.diag(d[:2]), 0.0) and np.isfinite(d).all()
    text = table_md.read_text()
    assert "| train \\ test | thesis | coarse |" in text and "| randomised |" in text
    assert (tmp_path / "out" / "sensor-shift.png").stat().st_size > 5000
    # a second run reuses the records (same dataset fingerprint and task)
    stamp = (tmp_path / "out" / "records" / "sim-sensor-shift-coarse-svm-raw.json").stat().st_mtime_ns
    run(data=graspbench.load(data), out=tmp_path / "out", jobs=1, predictors=("svm-raw",), tasks=tasks, progress=False)
    assert (tmp_path / "out" / "records" / "sim-sensor-shift-coarse-svm-raw.json").stat().st_mtime_ns == stamp
