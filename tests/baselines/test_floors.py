"""The reference floors are predictors like the others, and read only what their names say."""

from __future__ import annotations

import numpy as np
import pytest

import graspbench
from graspbench.harness.evaluate import evaluate
from graspbench.harness.tasks import Task
from graspbench.predictors.registry import available_predictors, resolve_predictor

FLOORS = ("floor-majority", "floor-joints", "floor-object-grasp")
PROBES = ("probe-touch", "probe-touch-joints", "probe-pose")


@pytest.fixture(scope="module")
def ds(synthetic_root):
    return graspbench.load(synthetic_root)


@pytest.mark.parametrize("name", FLOORS + PROBES)
def test_each_floor_is_registered_and_keeps_the_contract(name, ds):
    assert name in available_predictors()
    cls = resolve_predictor(name)
    assert cls.card.kind in ("floor", "probe") and cls.card.problems() == []
    assert graspbench.check_predictor(cls(), ds).ok


def test_no_floor_reads_touch():
    for name in FLOORS:
        assert "tactile" not in resolve_predictor(name).card.modalities
    assert resolve_predictor("floor-majority").card.modalities == ()


def test_balanced_accuracy_ranks_the_majority_class_at_chance_on_an_unbalanced_selection(ds, tmp_path):
    # A selection with about three unstable grasps for each stable one: accuracy rewards the
    # majority class, balanced accuracy does not.
    y = ds.labels
    keep = np.concatenate([np.flatnonzero(y == 0), np.flatnonzero(y == 1)[: max(3, (y == 0).sum() // 3)]])
    unbalanced = ds[np.sort(keep)]
    share = 1 - unbalanced.labels.mean()
    assert share > 0.7
    task = Task(
        "unbalanced",
        1,
        "synthetic",
        protocol={"kind": "rdcv", "repeats": 3, "outer": 3, "inner": 0},
        main_score="balanced_accuracy",
    )
    record = evaluate(resolve_predictor("floor-majority")(), task, unbalanced, split_store=tmp_path)
    summary = record["summary"][""]
    assert summary["balanced_accuracy"]["mean"] == pytest.approx(0.5, abs=1e-9)  # every fold: TPR 0, TNR 1
    assert summary["accuracy"]["mean"] == pytest.approx(share, abs=0.05)
    joints = evaluate(resolve_predictor("floor-joints")(), task, unbalanced, split_store=tmp_path)
    assert joints["splits"]["digest"] == record["splits"]["digest"]


def test_the_object_grasp_prior_learns_a_per_cell_rate_and_nothing_else(ds):
    prior = resolve_predictor("floor-object-grasp")().fit(ds, ds.labels)
    p = prior.predict_proba(ds)[:, 1]
    keys = prior._keys(ds)
    for key in set(keys):  # one probability per (object class, scale, strategy)
        assert len({round(float(v), 9) for v, k in zip(p, keys) if k == key}) == 1
