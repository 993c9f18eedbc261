"""The chapter-5 command: table, t-tests and figures from real harness runs (small, on synthetic data)."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from experiments.chapter5 import margin_test, run, table_markdown  # noqa: E402
from graspbench.data.synthetic import write_synthetic_dataset  # noqa: E402
from graspbench.harness.tasks import Task  # noqa: E402


def test_the_margin_test_accepts_a_large_drop_and_rejects_a_small_one():
    rng = np.random.default_rng(0)
    full = 0.9 + rng.normal(0, 0.01, 50)
    assert margin_test(full, 0.7 + rng.normal(0, 0.01, 50))["accepted"]
    assert not margin_test(full, 0.88 + rng.normal(0, 0.01, 50))["accepted"]


def test_chapter5_writes_the_table_and_the_figures(tmp_path):
    ds = write_synthetic_dataset(tmp_path / "data", n_episodes=40, seed=2)
    task = Task(
        "c5",
        1,
        "synthetic",
        modalities=("object", "pose", "joints", "tactile"),
        main_score="roc_auc",
        protocol={"kind": "holdout", "repeats": 3, "test_size": 0.3, "inner": 2},
        partial_modalities=("object", "pose"),
    )
    table = run([task], data=ds, out=tmp_path / "out", jobs=1, progress=False)
    rows = json.loads((tmp_path / "out" / "table.json").read_text())
    assert [r["task"] for r in rows] == ["graspbench/c5-v1"]
    assert {k: v[2] for k, v in rows[0]["aucs"].items()} == {
        c: 3 for c in ("KLR full", "KLR partial", "BN full", "BN partial")
    }
    assert "graspbench `graspbench/c5-v1`" in table.read_text() and "thesis table 5.2" not in table.read_text()
    # a task predicting the pouring label gets table 5.2's pouring row under it
    text = table_markdown([{**rows[0], "target": "pouring"}])
    assert text.index("graspbench `graspbench/c5-v1`") < text.index("thesis table 5.2, pouring | 0.98 (0.01)")
    for figure in ("roc", "dag", "npos", "iC"):
        assert (tmp_path / "out" / f"c5-{figure}.png").stat().st_size > 5000
