"""The batched writer: the recorder's dataset written from its checkpoints in one batch is the
dataset lerobot's per-episode ``save_episode`` writes, byte for byte; its statistics are
lerobot's bit for bit; lerobot's own dataset tools run on it; a SIGKILL in the middle of the
batch, then ``--resume``, gives the uninterrupted recording's fingerprint."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)

import graspbench  # noqa: E402
from graspbench.data.episode_stats import episode_stats  # noqa: E402
from graspbench.data.fingerprint import fingerprint  # noqa: E402
from graspbench.rigs import RecordRequest, record  # noqa: E402

TRIALS, SEED = 6, 5


@pytest.fixture(scope="module")
def checkpoints(tmp_path_factory):
    from recorders.pybullet_rig.recipes import get_recipe
    from recorders.pybullet_rig.recorder import run_and_save

    folder = tmp_path_factory.mktemp("batched") / "trials"
    folder.mkdir()
    recipe = get_recipe("sim-hierarchy-v3")
    for i in range(TRIALS):
        run_and_save(recipe, SEED, i, str(folder))
    return recipe, folder


def _write(checkpoints, out, batched):
    from recorders.pybullet_rig.config import PyBulletRigConfig
    from recorders.pybullet_rig.recorder import _write as write

    recipe, folder = checkpoints
    request = RecordRequest(out=out, progress=False, seed=SEED)
    return write(out, list(range(TRIALS)), folder, recipe, request, PyBulletRigConfig(), batched=batched)


def _same_stats(a: dict, b: dict) -> list[str]:
    """Where two statistics dicts differ in a value, a dtype or a shape (empty: bit for bit the same)."""
    out = [f"{k}: only in one" for k in a.keys() ^ b.keys()]
    for key in a.keys() & b.keys():
        for stat in a[key].keys() | b[key].keys():
            x, y = a[key].get(stat), b[key].get(stat)
            if x is None or y is None or x.dtype != y.dtype or x.shape != y.shape or not np.array_equal(x, y, True):
                out.append(f"{key}.{stat}")
    return out


def test_a_batched_write_is_the_per_episode_write_byte_for_byte(checkpoints, tmp_path):
    one = _write(checkpoints, tmp_path / "per-episode", batched=False)
    batch = _write(checkpoints, tmp_path / "batched", batched=True)
    assert fingerprint(batch) == fingerprint(one)
    stats = [json.loads((root / "meta" / "stats.json").read_text()) for root in (one, batch)]
    assert stats[0] == stats[1] and "observation.tactile.finger1_proximal" in stats[0]
    for name in ("info.json", "graspbench_card.md"):
        if (one / "meta" / name).exists():
            assert (one / "meta" / name).read_bytes() == (batch / "meta" / name).read_bytes()
    a, b = graspbench.load(one), graspbench.load(batch)
    assert a.episodes.equals(b.episodes) and len(a) == TRIALS
    for pad, frames in a.tactile(final=False).items():
        np.testing.assert_array_equal(frames.values, b.tactile(final=False)[pad].values)
    assert graspbench.validate(batch) == [] or all("only one class" in p.message for p in graspbench.validate(batch))


def test_the_statistics_are_lerobots_bit_for_bit_on_recorded_and_awkward_columns(checkpoints, tmp_path):
    from lerobot.datasets.compute_stats import compute_episode_stats
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = _write(checkpoints, tmp_path / "rec", batched=True)
    lr = LeRobotDataset("local/rec", root=root)
    table = lr.hf_dataset.with_format("numpy")[:]
    features = {k: v for k, v in lr.features.items() if k in table}
    for e in range(TRIALS):
        rows = table["episode_index"] == e
        episode = {k: np.asarray(v)[rows] for k, v in table.items()}
        assert _same_stats(episode_stats(episode, features), compute_episode_stats(episode, features)) == []
    rng = np.random.default_rng(0)
    awkward = {
        "wide": rng.normal(size=(400, 37)).astype(np.float32),  # many frames
        "constant": np.full((50, 4), 2.5, np.float32),  # every bin edge the same value
        "steps": rng.integers(0, 3, size=(30, 5)).astype(np.float32),  # ties on the bin edges
        "tiny": (1 + rng.normal(size=(20, 3)) * 1e-7).astype(np.float32),  # a range below float32's step
        "ints": rng.integers(-5, 5, size=(25,)).astype(np.int64),  # a scalar integer feature
        "pair": rng.normal(size=(2, 6)),  # the fewest frames that take quantiles
        "single": rng.normal(size=(1, 6)),  # one frame: lerobot's own path
        "name": np.array(["a"] * 25),
        "unobserved": np.full((12, 3), np.nan, np.float32),  # the synthetic rig's unseen object pose
    }
    kinds = {k: {"dtype": "string" if k == "name" else str(v.dtype)} for k, v in awkward.items()}
    assert _same_stats(episode_stats(awkward, kinds), compute_episode_stats(awkward, kinds)) == []


def test_lerobots_dataset_tools_delete_split_and_merge_a_batched_recording(checkpoints, tmp_path):
    from lerobot.datasets.dataset_tools import delete_episodes, merge_datasets, split_dataset
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = _write(checkpoints, tmp_path / "rec", batched=True)
    ds = LeRobotDataset("local/rec", root=root)
    kept = delete_episodes(ds, episode_indices=[1], output_dir=tmp_path / "deleted", repo_id="local/deleted")
    assert kept.meta.total_episodes == TRIALS - 1
    parts = split_dataset(ds, splits={"train": [0, 1, 2, 3], "val": [4, 5]}, output_dir=tmp_path / "split")
    assert {k: v.meta.total_episodes for k, v in parts.items()} == {"train": 4, "val": 2}
    merged = merge_datasets(list(parts.values()), output_repo_id="local/merged", output_dir=tmp_path / "merged")
    assert merged.meta.total_episodes == TRIALS and merged.meta.total_frames == ds.meta.total_frames
    again = LeRobotDataset("local/merged", root=tmp_path / "merged")
    np.testing.assert_array_equal(
        np.stack(again.hf_dataset["observation.tactile.finger1_proximal"]),
        np.stack(ds.hf_dataset["observation.tactile.finger1_proximal"]),
    )


def test_a_sigkill_in_the_middle_of_the_batch_then_resume_gives_the_uninterrupted_fingerprint(tmp_path):
    args = ["--rig", "pybullet", "--recipe", "sim-hierarchy-v3", "--episodes", "6", "--seed", "2", "--no-progress"]
    args += ["--unbalanced"]
    whole = record(
        "pybullet", tmp_path / "whole", episodes=6, seed=2, progress=False, recipe="sim-hierarchy-v3", balanced=False
    )
    out = tmp_path / "killed"
    # The third episode's contacts are being written: the process kills itself there, a real SIGKILL
    # in the middle of the batch, with three episodes in the half-written dataset.
    killer = textwrap.dedent(
        f"""
        import os, signal, sys
        from graspbench.data import contacts
        from graspbench.cli.main import main
        original, calls = contacts.write_episode, []
        def write_episode(*a, **k):
            calls.append(1)
            if len(calls) == 3:
                os.kill(os.getpid(), signal.SIGKILL)
            return original(*a, **k)
        contacts.write_episode = write_episode
        sys.exit(main(["record", *{args!r}, "--out", {str(out)!r}]))
        """
    )
    killed = subprocess.run([sys.executable, "-c", killer], capture_output=True, text=True)
    assert killed.returncode == -9, killed.stderr[-2000:]
    writing = out.with_name(out.name + ".writing")
    assert writing.is_dir() and not out.exists()  # killed inside the write, nothing published
    cmd = [sys.executable, "-m", "graspbench.cli.main", "record", *args, "--out", str(out), "--resume"]
    resumed = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ})
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert fingerprint(out) == fingerprint(whole) and not writing.exists()
