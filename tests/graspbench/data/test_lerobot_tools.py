"""The schema survives the lerobot dataset tools a user would run (lerobot-edit-dataset's operations).

This is why tactile pads are stored flat: lerobot's tools fail on 2-D features.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspbench

pytestmark = pytest.mark.filterwarnings(
    # lerobot's tools hit the same datasets/numpy deprecation the writer silences (see writer.py).
    "ignore:Conversion of an array with ndim > 0:DeprecationWarning"
)


@pytest.fixture
def lerobot_dataset(synthetic_root):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset("local/synthetic", root=synthetic_root)


def _same_episodes(a, b, rows_a):
    """Episode fields, final frames and sequences of ``b`` equal rows ``rows_a`` of ``a``."""
    ea, eb = a.episodes.iloc[rows_a].reset_index(drop=True), b.episodes
    for col in ("object_id", "label", "stage", "seed", "length"):
        assert list(ea[col]) == list(eb[col]), col
    np.testing.assert_array_equal(a[rows_a].tactile()["finger3_distal"], b.tactile()["finger3_distal"])
    np.testing.assert_array_equal(
        a[rows_a].sequence("observation.state").values, b.sequence("observation.state").values
    )


def test_delete_episodes(lerobot_dataset, synthetic_root, tmp_path):
    from lerobot.datasets.dataset_tools import delete_episodes

    delete_episodes(lerobot_dataset, [0, 7, 20], output_dir=tmp_path / "del", repo_id="local/del")
    before, after = graspbench.load(synthetic_root), graspbench.load(tmp_path / "del")
    keep = [i for i in range(len(before)) if i not in (0, 7, 20)]
    assert len(after) == len(keep)
    _same_episodes(before, after, keep)
    assert graspbench.validate(tmp_path / "del") == []
    assert after.hand == before.hand


def test_split_dataset(lerobot_dataset, synthetic_root, tmp_path):
    from lerobot.datasets.dataset_tools import split_dataset

    split_dataset(lerobot_dataset, {"train": list(range(0, 30)), "test": list(range(30, 36))}, output_dir=tmp_path)
    before = graspbench.load(synthetic_root)
    test_part = graspbench.load(tmp_path / "test")
    _same_episodes(before, test_part, list(range(30, 36)))
    assert graspbench.validate(tmp_path / "train") == []


def test_merge_datasets(lerobot_dataset, synthetic_root, tmp_path):
    from lerobot.datasets.dataset_tools import merge_datasets, split_dataset

    parts = split_dataset(lerobot_dataset, {"a": list(range(0, 18)), "b": list(range(18, 36))}, output_dir=tmp_path)
    merge_datasets([parts["a"], parts["b"]], output_repo_id="local/merged", output_dir=tmp_path / "merged")
    before, merged = graspbench.load(synthetic_root), graspbench.load(tmp_path / "merged")
    _same_episodes(before, merged, list(range(36)))
    assert graspbench.validate(tmp_path / "merged") == []


def test_lerobots_dataset_viewer_opens_a_graspbench_dataset(synthetic_root, tmp_path):
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    viz = shutil.which("lerobot-dataset-viz", path=str(Path(sys.executable).parent))
    assert viz, "lerobot installs lerobot-dataset-viz next to python"
    done = subprocess.run(
        [
            viz,
            "--repo-id",
            "local/synthetic",
            "--root",
            str(synthetic_root),
            "--episode-index",
            "2",
            "--save",
            "1",
            "--output-dir",
            str(tmp_path),
            "--num-workers",
            "0",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    (recording,) = tmp_path.glob("*.rrd")
    assert recording.stat().st_size > 10_000  # rerun's recording of every frame's tactile, state and action
