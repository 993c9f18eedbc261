"""graspbench record --rig pybullet: valid datasets, determinism across workers, resume after SIGKILL, Dask."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)

import graspbench  # noqa: E402
from graspbench.errors import DatasetError  # noqa: E402
from graspbench.rigs import record  # noqa: E402

EPISODES, SEED = 8, 3


def _record(out, **kw):
    return record("pybullet", out, episodes=EPISODES, seed=SEED, progress=False, **{"recipe": "sim-hierarchy-v1", **kw})


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    return _record(tmp_path_factory.mktemp("rec") / "ref")


def _assert_same(a_root, b_root):
    a, b = graspbench.load(a_root), graspbench.load(b_root)
    assert list(a.episodes.seed) == list(b.episodes.seed)
    assert list(a.episodes.label) == list(b.episodes.label)
    for pad, arr in a.tactile(final=False).items():
        np.testing.assert_array_equal(arr.values, b.tactile(final=False)[pad].values)
    np.testing.assert_array_equal(
        a.sequence("observation.object_pose").values, b.sequence("observation.object_pose").values
    )


def test_the_recipe_gives_a_valid_balanced_dataset(reference):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    assert graspbench.validate(reference) == []
    ds = graspbench.load(reference)
    assert len(ds) == EPISODES and ds.labels.sum() == EPISODES // 2
    assert set(ds.episodes.rig) == {"pybullet"} and ds.hand.urdf.endswith("sdh.urdf")
    assert len(set(ds.episodes.seed)) == EPISODES  # no trial twice
    assert (ds.final_frame("observation.tactile.finger2_proximal").sum(axis=(1, 2)) >= 0).all()
    lr = LeRobotDataset("local/ref", root=reference)
    assert lr.meta.total_episodes == EPISODES and tuple(lr[0]["observation.tactile.finger1_proximal"].shape) == (84,)
    assert not reference.with_name("ref.recording").exists()


def test_two_workers_record_the_same_dataset(reference, tmp_path):
    _assert_same(reference, _record(tmp_path / "two", workers=2))


def test_sigkill_then_resume_loses_and_duplicates_nothing(reference, tmp_path):
    out = tmp_path / "killed"
    cmd = [
        sys.executable,
        "-m",
        "graspbench.cli.main",
        "record",
        "--rig",
        "pybullet",
        "--recipe",
        "sim-hierarchy-v1",
        "--episodes",
        str(EPISODES),
        "--seed",
        str(SEED),
        "--out",
        str(out),
        "--no-progress",
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    trials = out.with_name("killed.recording") / "trials"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(trials.glob("*.npz"))) < 3:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = sorted(trials.glob("*.npz"))
    assert len(finished) >= 3 and not out.exists()
    again = subprocess.run(cmd, capture_output=True, text=True)
    assert again.returncode == 2 and "pass --resume" in again.stderr  # refuses to start over silently
    resumed = subprocess.run(cmd + ["--resume"], capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    _assert_same(reference, out)
    assert not trials.exists()


def test_resume_refuses_a_different_recording(tmp_path):
    work = tmp_path / "x.recording" / "trials"
    work.mkdir(parents=True)
    import json

    (work.parent / "manifest.json").write_text(json.dumps({"recipe": "sim-hierarchy-v1", "seed": 99}))
    with pytest.raises(DatasetError, match="different"):
        _record(tmp_path / "x", resume=True)
    with pytest.raises(DatasetError, match="nothing to resume"):
        _record(tmp_path / "y", resume=True)


def test_recording_on_a_dask_cluster_on_loopback(reference, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        _assert_same(reference, _record(tmp_path / "dask", scheduler=cluster.scheduler_address))


def test_a_users_mesh_file_can_be_recorded(tmp_path):
    import trimesh

    mesh = tmp_path / "capsule.obj"
    mesh.write_text(trimesh.exchange.obj.export_obj(trimesh.creation.capsule(height=0.1, radius=0.03)))
    out = record(
        "pybullet",
        tmp_path / "mine",
        objects=(str(mesh),),
        episodes=2,
        progress=False,
        strategies=("side",),
        balanced=False,
    )
    ds = graspbench.load(out)
    assert len(ds) == 2 and set(ds.episodes.object_id) == {"capsule@1.00"}
    problems = [str(p) for p in graspbench.validate(out)]
    assert problems in (
        [],
        ["data: field episode.label: only one class ('stable'); a stability dataset needs both"],
        ["data: field episode.label: only one class ('unstable'); a stability dataset needs both"],
    )


def _card_balance(card: str) -> dict[tuple[str, str], tuple[int, int, int]]:
    section = card.split("## Label balance per object and strategy", 1)[1].split("\n## ", 1)[0]
    rows = [line.strip("| ").split(" | ") for line in section.strip().splitlines()[2:]]
    return {(r[0], r[1]): (int(r[2]), int(r[3]), int(r[4])) for r in rows}


def test_the_card_of_a_fresh_recording_counts_what_is_in_it(reference):
    card = (reference / "README.md").read_text()
    header = card.split("---", 2)[1]
    for tag in ("- LeRobot", "- tactile", "- robotics", "license: cc-by-4.0", "data_files: data/*/*.parquet"):
        assert tag in header
    eps = graspbench.load(reference).episodes
    expected = {}
    for (obj, strategy), group in eps.groupby(["object_id", "strategy"]):
        stable = int((group.label == "stable").sum())
        expected[(obj, strategy)] = (stable, len(group) - stable, len(group))
    assert _card_balance(card) == expected and sum(v[2] for v in expected.values()) == EPISODES
    assert "- numeric kernels: pinned (OPENBLAS_CORETYPE=Haswell; NPY_DISABLE_CPU_FEATURES=" in card
    assert f"- episodes: {EPISODES} ({EPISODES // 2} stable, {EPISODES // 2} unstable)" in card
    assert "- recipe: `sim-hierarchy-v1`" in card and f"- seed: `{SEED}`" in card


def test_regenerating_a_catalogued_dataset_records_it_from_its_recipe(reference, tmp_path, monkeypatch):
    from graspbench.data.fingerprint import fingerprint
    from graspbench.hub.download import download

    catalogue = tmp_path / "catalogue.json"
    catalogue.write_text(
        json.dumps(
            [
                {
                    "name": "tiny-hierarchy",
                    "version": 1,
                    "description": "eight trials",
                    "recipe": {"rig": "pybullet", "recipe": "sim-hierarchy-v1", "episodes": EPISODES, "seed": SEED},
                }
            ]
        )
    )
    monkeypatch.setenv("GRASPBENCH_CATALOGUE", str(catalogue))
    monkeypatch.setenv("GRASPBENCH_CACHE", str(tmp_path / "cache"))
    path = download("tiny-hierarchy", regenerate=True, workers=1, progress=False)
    assert path == tmp_path / "cache" / "datasets" / "tiny-hierarchy-v1"
    _assert_same(reference, path)  # the recipe and seed give the same trials
    card = (path / "README.md").read_text()
    assert "# tiny-hierarchy-v1" in card and "- kind: `regenerated`" in card
    assert f"- fingerprint: `{fingerprint(path)}`" in card
    assert download("tiny-hierarchy", progress=False) == path  # now cached: no recording, no network
