"""The two-loop grasp adaptation: the loops' decisions, and a run end to end on small datasets."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from experiments.adaptation import adapt, run, scenes  # noqa: E402
from graspbench.data.synthetic import write_synthetic_dataset  # noqa: E402


def test_the_two_loops_reject_before_and_after_execution():
    partial = np.array([0.2, 0.9, 0.8, 0.7])
    full = np.array([0.9, 0.3, 0.6, 0.9])
    # 0: rejected before execution; 1: executed, rejected after closing; 2: accepted by both
    assert adapt(partial, full) == {"lifted": 2, "rejected_partial": 1, "rejected_full": 1}
    assert adapt(np.array([0.1, 0.2]), np.array([0.9, 0.9])) == {
        "lifted": None,
        "rejected_partial": 2,
        "rejected_full": 0,
    }


def test_adaptation_runs_on_recorded_scenes(tmp_path):
    train = write_synthetic_dataset(tmp_path / "train", n_episodes=40, seed=5)
    scene_data = write_synthetic_dataset(tmp_path / "scenes", n_episodes=40, seed=6)
    groups = scenes(scene_data, 2)
    assert groups and all(len(g) == 2 for g in groups)
    ids = np.asarray(scene_data.episode_field("object_id"))
    assert all(len(set(ids[g])) == 1 for g in groups)  # one object instance per scene
    result = run(train, scene_data, per_scene=2)
    s = result["summary"]
    assert s["scenes"] == len(groups) == len(result["scenes"])
    lifted = [r for r in result["scenes"] if r["lifted"] is not None]
    assert s["scenes_with_no_accepted_grasp"] == s["scenes"] - len(lifted)
    assert all(r["rejected_partial"] + r["rejected_full"] == r["lifted"] for r in lifted)
    assert 0 <= s["first_hypothesis_success_rate"] <= 1 and s["target"] == "label"
    with pytest.raises(
        SystemExit, match="pouring label takes fewer than two values"
    ):  # synthetic data has no task labels
        run(train, scene_data, per_scene=2, target="pouring")
