"""Stored splits never leak, are the same for every predictor and run; metrics match hand computations."""

import numpy as np
import pytest

import graspbench
from graspbench.harness.metrics import corrected_ttest, expected_calibration_error, fold_scores, tpr_at_fpr
from graspbench.harness.tasks import TASKS, Task, get_task

PROTOCOLS = {
    "rdcv": {"kind": "rdcv", "repeats": 3, "outer": 3, "inner": 3},
    "rdcv-grouped": {"kind": "rdcv", "repeats": 2, "outer": 3, "inner": 2, "group_by": "object_id"},
    "kfold": {"kind": "kfold", "folds": 4, "inner": 3},
    "holdout": {"kind": "holdout", "repeats": 5, "test_size": 0.25, "inner": 3},
    "logo": {"kind": "logo", "group_by": "object_class", "inner": 2},
    "transfer": {
        "kind": "transfer",
        "train": {"object_class": ["box", "cylinder"]},
        "test": {"object_class": "sphere"},
        "inner": 3,
    },
    "learning_curve": {
        "kind": "learning_curve",
        "sizes_per_class": [3, 5],
        "repeats": 2,
        "test_size": 0.25,
        "inner": 2,
    },
}


def task_for(name: str, seed: int = 0) -> Task:
    return Task(f"test-{name}", 1, "synthetic", protocol=PROTOCOLS[name], seed=seed)


@pytest.mark.parametrize("name", PROTOCOLS)
def test_no_test_episode_reaches_its_training_or_inner_selection_data(name, synthetic_root, tmp_path):
    ds = graspbench.load(synthetic_root)
    task = task_for(name)
    episodes = task.select(ds)
    s = task.splits(episodes, store=tmp_path)
    groups = {f: episodes.episode_field(f) for f in ("object_id", "object_class")}
    assert len(s) > 0
    for u in range(len(s)):
        train, test = s.train(u), s.test(u)
        assert len(train) and len(test)
        assert not set(train) & set(test)
        assert (s.inner[u][test] == -1).all() and (s.inner[u][s.outer[u] == -1] == -1).all()
        folds = s.inner_folds(u)
        assert len(folds) >= 2
        inner_tests = np.concatenate([te for _, te in folds])
        assert sorted(inner_tests) == list(range(len(train)))  # inner folds partition the training episodes
        for tr, te in folds:
            assert not set(tr) & set(te)
        group_by = task.protocol.group_by
        if group_by:
            g = groups[group_by]
            assert not set(g[train]) & set(g[test]), "a group on both sides of an outer split"
            for tr, te in folds:
                assert not set(g[train][tr]) & set(g[train][te]), "a group on both sides of an inner split"
    if name == "transfer":
        classes = episodes.episode_field("object_class")
        assert set(classes[s.train(0)]) == {"box", "cylinder"} and set(classes[s.test(0)]) == {"sphere"}
    if name == "learning_curve":
        y = episodes.labels
        for u in range(len(s)):
            assert np.bincount(y[s.train(u)]).tolist() == [int(s.tag[u])] * 2


def test_splits_are_stored_once_and_served_identically(synthetic_root, tmp_path):
    ds = graspbench.load(synthetic_root)
    task = task_for("rdcv")
    first = task.splits(task.select(ds), store=tmp_path)
    files = list(tmp_path.rglob("*.npz"))
    assert len(files) == 1
    mtime = files[0].stat().st_mtime_ns
    again = task.splits(task.select(ds), store=tmp_path)
    assert files[0].stat().st_mtime_ns == mtime  # served from the store, not redrawn
    assert again.digest() == first.digest()
    fresh = task.draw(task.select(ds))  # the same seed draws the same splits anywhere
    assert fresh.digest() == first.digest()
    assert task_for("rdcv", seed=1).draw(task.select(ds)).digest() != first.digest()
    y = task.select(ds).labels
    for u in range(len(first)):  # stratified: every outer test fold holds both classes
        assert set(y[first.test(u)]) == {0, 1}


def test_stored_splits_of_another_protocol_are_refused(synthetic_root, tmp_path):
    ds = graspbench.load(synthetic_root)
    task = task_for("rdcv")
    task.splits(task.select(ds), store=tmp_path)
    changed = Task(task.name, task.version, task.dataset, protocol={**task.protocol.to_dict(), "outer": 4})
    with pytest.raises(graspbench.DatasetError, match="another protocol"):
        changed.splits(changed.select(ds), store=tmp_path)


def test_shipped_tasks_are_versioned_and_select_episodes(synthetic_root):
    assert all(t.id.startswith("graspbench/") and t.id.endswith(f"-v{t.version}") for t in TASKS.values())
    assert get_task("sim-hierarchy-L1").id == "graspbench/sim-hierarchy-L1-v2"  # a name alone: the newest
    ds = graspbench.load(synthetic_root)
    l3 = get_task("sim-hierarchy-L3-cylinder-side").select(ds)
    assert set(l3.episode_field("object_class")) == {"cylinder"} and set(l3.episode_field("strategy")) == {"side"}
    assert (
        len(l3) == ((ds.episode_field("object_class") == "cylinder") & (ds.episode_field("strategy") == "side")).sum()
    )
    with pytest.raises(graspbench.GraspbenchError, match="unknown task"):
        get_task("no-such-task")


def test_a_superseded_task_stays_loadable_and_says_why(synthetic_root):
    old = get_task("sim-hierarchy-L3-cylinder-side-v1")
    assert old.deprecated and "superseded by v2" in old.deprecated
    with pytest.warns(DeprecationWarning, match="sim-hierarchy-L3-cylinder-side-v1 is deprecated: superseded"):
        picked = old.select(graspbench.load(synthetic_root))
    assert set(picked.episode_field("strategy")) == {"side"}


def test_corrected_ttest_matches_a_hand_computed_example():
    a = [0.80, 0.70, 0.90, 0.75]
    b = [0.60, 0.65, 0.70, 0.70]
    # d = (0.20, 0.05, 0.20, 0.05): mean 0.125, sample variance 0.0075;
    # corrected variance (1/4 + 0.2/0.8) * 0.0075 = 0.00375; t = 0.125 / sqrt(0.00375) = 2.04124;
    # two-sided p with 3 degrees of freedom = 0.13386 (scipy.stats.t.sf(2.04124, 3) * 2).
    out = corrected_ttest(a, b, test_fraction=0.2)
    assert out["t"] == pytest.approx(2.041241, abs=1e-6)
    assert out["p"] == pytest.approx(0.13386, abs=1e-4)
    naive_t = 0.125 / np.sqrt(0.0075 / 4)  # 2.887: the naive test would call this nearly significant
    assert out["t"] < naive_t


def test_fold_scores_match_hand_computations():
    y = np.array([0, 0, 0, 1, 1, 1])
    p = np.array([0.1, 0.4, 0.8, 0.3, 0.7, 0.9])
    pred = (p > 0.5).astype(int)
    s = fold_scores(y, pred, p)
    assert s["accuracy"] == pytest.approx(4 / 6)
    assert s["tpr"] == pytest.approx(2 / 3) and s["tnr"] == pytest.approx(2 / 3)
    assert s["roc_auc"] == pytest.approx(6 / 9)  # 0.3 beats 1, 0.7 beats 2, 0.9 beats 3 of the unstable
    assert s["brier"] == pytest.approx(np.mean((p - y) ** 2))
    # At FPR <= 5% no unstable grasp may pass: the threshold above 0.8 keeps only 0.9, TPR 1/3.
    assert tpr_at_fpr(y, p, 0.05) == pytest.approx(1 / 3)
    # Bins (10 wide): 0.1|0.3|0.4|0.7|0.8|0.9 each alone: mean |y - p| = (0.1+0.7+0.4+0.3+0.8+0.1)/6.
    assert expected_calibration_error(y, p) == pytest.approx(2.4 / 6)
