"""Datasets that are the same everywhere: canonical archives, the environment recorded, a
regeneration that differs said in one line, and splits that survive byte drift."""

from __future__ import annotations

import json
import logging
import shutil

import pyarrow.parquet as pq
import pytest

import graspbench
from graspbench.data.fingerprint import content_digest, fingerprint
from graspbench.harness.tasks import Task, split_path
from graspbench.hub import download as download_module
from graspbench.hub.download import download, regeneration_difference
from graspbench.hub.publish import publish_archive
from graspbench.utils.provenance import environment_differences, recording_environment
from tests.graspbench.hub.loopback_server import LoopbackServer

TASK = Task("drift", 1, "synthetic", protocol={"kind": "rdcv", "repeats": 2, "outer": 3, "inner": 2})


def test_the_canonical_archive_is_the_same_bytes_every_time_and_downloads_checked(
    synthetic_root, tmp_path, monkeypatch
):
    a = publish_archive(synthetic_root, tmp_path / "a.tar.gz", dataset_id="lab-grasps-v1")
    b = publish_archive(synthetic_root, tmp_path / "b.tar.gz", dataset_id="lab-grasps-v1")
    assert a["sha256"] == b["sha256"] and a["fingerprint"] == fingerprint(synthetic_root)
    monkeypatch.setenv("GRASPBENCH_CACHE", str(tmp_path / "cache"))
    catalogue = tmp_path / "catalogue.json"
    with LoopbackServer() as server:
        server.files["/lab-grasps-v1.tar.gz"] = (tmp_path / "a.tar.gz").read_bytes()
        entry = {
            "name": "lab-grasps",
            "version": 1,
            "description": "a mirrored archive",
            "fingerprint": a["fingerprint"],
            "source": {"url": f"{server.url}/lab-grasps-v1.tar.gz", "sha256": a["sha256"]},
        }
        catalogue.write_text(json.dumps([entry]))
        monkeypatch.setenv("GRASPBENCH_CATALOGUE", str(catalogue))
        got = download("lab-grasps-v1", progress=False)
        assert fingerprint(got) == a["fingerprint"]
        catalogue.write_text(
            json.dumps([{**entry, "name": "other", "source": {**entry["source"], "sha256": "0" * 64}}])
        )
        with pytest.raises(graspbench.DatasetError, match="sha256"):
            download("other-v1", progress=False)


def test_the_environment_is_recorded_and_its_differences_are_named():
    import importlib.util

    env = recording_environment()
    recording = {"numpy", "scipy", "trimesh", "yourdfpy", "lerobot"}
    if importlib.util.find_spec("pybullet") is not None:  # not installed on Python 3.12 (README)
        recording.add("pybullet")
    assert recording <= set(env["packages"])
    assert env["python"] and env["cpu"]["arch"] and env["blas"]
    other = json.loads(json.dumps(env))
    other["packages"]["trimesh"] = "0.0.1"
    other["cpu"]["features"] = other["cpu"]["features"][:-1]
    diffs = environment_differences(env, other)
    assert any(d.startswith("trimesh ") for d in diffs) and any("CPU features" in d for d in diffs)
    assert environment_differences(env, env) == []


def test_a_regeneration_whose_bytes_differ_is_one_line_naming_the_difference(
    synthetic_root, tmp_path, monkeypatch, caplog
):
    copy = tmp_path / "copy"
    shutil.copytree(synthetic_root, copy)
    env = recording_environment()
    refs = tmp_path / "references.json"
    older = json.loads(json.dumps(env))
    older["packages"]["numpy"] = "1.0.0"
    refs.write_text(json.dumps({"lab-grasps-v1": {"fingerprint": "0123456789abcdef", "environment": older}}))
    monkeypatch.setattr(download_module, "REFERENCES", refs)
    source = copy / "meta" / "graspbench_source.json"
    source.write_text(json.dumps({"recorded": {"rig": "synthetic", "environment": env}}))
    line = regeneration_difference("lab-grasps-v1", copy)
    assert line and "\n" not in line
    assert (
        f"regenerated fingerprint {fingerprint(copy)} differs from the reference recording's 0123456789abcdef" in line
    )
    assert "numpy 1.0.0 vs " in line and "cannot be verified" in line
    refs.write_text(json.dumps({"lab-grasps-v1": {"fingerprint": fingerprint(copy), "environment": older}}))
    assert regeneration_difference("lab-grasps-v1", copy) is None  # the same bytes: nothing to say


def test_other_encoding_of_the_same_values_is_told_apart_from_other_trials(synthetic_root, tmp_path, monkeypatch):
    copy = tmp_path / "copy"
    shutil.copytree(synthetic_root, copy)
    for path in (copy / "data").rglob("*.parquet"):  # another writer's bytes (pyarrow 24, 25 and 26 differ so)
        pq.write_table(pq.read_table(path), path, compression="zstd")
    assert fingerprint(copy) != fingerprint(synthetic_root)
    assert content_digest(copy) == content_digest(synthetic_root)
    refs = tmp_path / "references.json"
    ref = {"fingerprint": fingerprint(synthetic_root), "content": content_digest(synthetic_root), "environment": {}}
    refs.write_text(json.dumps({"lab-grasps-v1": ref}))
    monkeypatch.setattr(download_module, "REFERENCES", refs)
    line = regeneration_difference("lab-grasps-v1", copy)
    assert "its content is the same" in line and "\n" not in line
    table = pq.read_table(next((copy / "data").rglob("*.parquet")))
    labels = table["episode.label"].to_pylist()
    flipped = ["unstable" if v == "stable" else "stable" for v in labels[:1]] + labels[1:]
    column = table.schema.get_field_index("episode.label")
    pq.write_table(table.set_column(column, "episode.label", [flipped]), next((copy / "data").rglob("*.parquet")))
    assert content_digest(copy) != content_digest(synthetic_root)
    line = regeneration_difference("lab-grasps-v1", copy)
    assert "its content is the same" not in line and "other splits" in line


def test_splits_survive_a_copy_whose_bytes_differ_but_whose_trials_are_the_same(synthetic_root, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(synthetic_root, copy)
    for path in (copy / "data").rglob("*.parquet"):  # the same values, other bytes (as another machine writes)
        pq.write_table(pq.read_table(path), path, compression="gzip")
    assert fingerprint(copy) != fingerprint(synthetic_root)
    store = tmp_path / "splits"
    a, b = graspbench.load(synthetic_root), graspbench.load(copy)
    sa = TASK.splits(TASK.select(a), store=store)
    assert split_path(TASK, TASK.select(a), store) == split_path(TASK, TASK.select(b), store)
    sb = TASK.splits(TASK.select(b), store=store)
    assert sa.digest() == sb.digest()
    assert len(list((store / "drift-v1").glob("*.npz"))) == 1


def test_a_changed_outcome_is_other_episodes_and_other_splits(synthetic_root, tmp_path):
    ds = graspbench.load(synthetic_root)
    episodes = TASK.select(ds)
    flipped = episodes[list(range(1, len(episodes)))]
    assert split_path(TASK, episodes, tmp_path) != split_path(TASK, flipped, tmp_path)


def test_recording_logs_nothing_when_there_is_no_reference(synthetic_root, caplog):
    with caplog.at_level(logging.WARNING):
        assert regeneration_difference("no-such-dataset-v9", synthetic_root) is None
    assert caplog.records == []
