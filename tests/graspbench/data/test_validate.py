"""Every kind of bad input gets a one-line problem naming file, episode and field, and nothing changes on disk."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import graspbench
from graspbench.data.dataset import arrow_to_numpy
from graspbench.errors import GraspbenchError
from tests.conftest import tree_digest

DATA = Path("data/chunk-000/file-000.parquet")


def _table(root: Path) -> pa.Table:
    return pq.read_table(root / DATA)


def _write(root: Path, table: pa.Table) -> None:
    pq.write_table(table, root / DATA)


def _list_column(values: np.ndarray) -> pa.Array:
    flat = pa.array(values.reshape(-1))
    return pa.FixedSizeListArray.from_arrays(flat, values.shape[1])


def _set_rows(root: Path, key: str, episode: int, fill) -> None:
    """Overwrite ``key`` on every frame of ``episode`` with ``fill``."""
    table = _table(root)
    width = table.schema.field(key).type.list_size
    values = arrow_to_numpy(table.column(key), (width,), source=key).copy()
    rows = arrow_to_numpy(table.column("episode_index"), (), source="episode_index") == episode
    values[rows] = fill
    _write(root, table.set_column(table.schema.get_field_index(key), key, _list_column(values)))


def _edit_info(root: Path, edit) -> None:
    path = root / "meta/info.json"
    info = json.loads(path.read_text())
    edit(info)
    path.write_text(json.dumps(info, indent=4))


def labels_against_their_rule(root):
    """The synthetic labels follow the staged rule (stable once rotated): under chapter 4's lift rule
    a grasp that lifted is stable, so the dataset's own labels contradict the rule it names."""
    from graspbench.data.card import note_source

    note_source(root, recorded={"outcome_test": "lift"})


def unknown_rule(root):
    from graspbench.data.card import note_source

    note_source(root, recorded={"outcome_test": "wobble"})


def truncated(root):
    data = (root / DATA).read_bytes()
    (root / DATA).write_bytes(data[: len(data) // 2])


def corrupt(root):
    data = bytearray((root / DATA).read_bytes())
    data[:64] = b"this is not parquet at all....." * 2 + b"xx"
    (root / DATA).write_bytes(bytes(data))


def missing_feature(root):
    table = _table(root)
    _write(root, table.drop_columns(["observation.object_pose"]))
    _edit_info(root, lambda info: info["features"].pop("observation.object_pose"))


def extra_feature(root):
    table = _table(root)
    _write(root, table.append_column("observation.temperature", pa.array(np.zeros(len(table), np.float32))))
    _edit_info(
        root,
        lambda info: info["features"].update(
            {"observation.temperature": {"dtype": "float32", "shape": [1], "names": None}}
        ),
    )


def wrong_shape(root):
    table = _table(root)
    values = arrow_to_numpy(table.column("observation.state"), (7,), source="state")[:, :6].copy()
    idx = table.schema.get_field_index("observation.state")
    _write(root, table.set_column(idx, "observation.state", _list_column(values)))


def wrong_dtype(root):
    table = _table(root)
    values = arrow_to_numpy(table.column("observation.state"), (7,), source="state").astype(np.float64)
    idx = table.schema.get_field_index("observation.state")
    _write(root, table.set_column(idx, "observation.state", _list_column(values)))


def nan_reading(root):
    _set_rows(root, "observation.tactile.finger2_distal", 4, np.nan)


def infinite_reading(root):
    _set_rows(root, "observation.state", 5, np.inf)


def negative_pressure(root):
    _set_rows(root, "observation.tactile.finger1_proximal", 6, -3.0)


def no_frames(root):
    table = _table(root)
    episode = arrow_to_numpy(table.column("episode_index"), (), source="episode_index")
    _write(root, table.filter(pa.array(episode != 3)))


def unknown_label(root):
    table = _table(root)
    episode = arrow_to_numpy(table.column("episode_index"), (), source="episode_index")
    labels = np.asarray(table.column("episode.label").to_pylist(), dtype=object)
    labels[episode == 2] = "wobbly"
    idx = table.schema.get_field_index("episode.label")
    _write(root, table.set_column(idx, "episode.label", pa.array(labels.tolist(), pa.string())))


def one_class(root):
    table = _table(root)
    idx = table.schema.get_field_index("episode.label")
    _write(root, table.set_column(idx, "episode.label", pa.array(["stable"] * len(table), pa.string())))


def label_changes_within_episode(root):
    table = _table(root)
    episode = arrow_to_numpy(table.column("episode_index"), (), source="episode_index")
    labels = np.asarray(table.column("episode.label").to_pylist(), dtype=object)
    first_of_1 = np.flatnonzero(episode == 1)[0]
    labels[first_of_1] = "stable" if labels[first_of_1] == "unstable" else "unstable"
    idx = table.schema.get_field_index("episode.label")
    _write(root, table.set_column(idx, "episode.label", pa.array(labels.tolist(), pa.string())))


def bad_info_json(root):
    (root / "meta/info.json").write_text("{ not json")


def not_graspbench(root):
    _edit_info(root, lambda info: info["features"]["observation.state"].pop("graspbench"))


CASES = [
    (truncated, r"^data/chunk-000/file-000.parquet: unreadable parquet"),
    (corrupt, r"^data/chunk-000/file-000.parquet: (field \S+: )?unreadable parquet"),
    (missing_feature, r"^meta/info.json: field observation.object_pose: missing feature$"),
    (extra_feature, r"^meta/info.json: field observation.temperature: unexpected feature$"),
    (
        wrong_shape,
        r"^data/chunk-000/file-000.parquet: field observation.state: wrong shape \(expected 7 values per frame, found 6\)$",  # noqa: E501
    ),
    (wrong_dtype, r"^data/chunk-000/file-000.parquet: field observation.state: dtype float64, schema says float32$"),
    (
        nan_reading,
        r"^data/chunk-000/file-000.parquet: episode 4: field observation.tactile.finger2_distal: NaN reading$",
    ),
    (infinite_reading, r"^data/chunk-000/file-000.parquet: episode 5: field observation.state: infinite reading$"),
    (
        negative_pressure,
        r"^data/chunk-000/file-000.parquet: episode 6: field observation.tactile.finger1_proximal: negative pressure \(-3 kPa\)$",  # noqa: E501
    ),
    (no_frames, r"^data: episode 3: no frames$"),
    (
        unknown_label,
        r"^data/chunk-000/file-000.parquet: episode 2: field episode.label: unknown value 'wobbly' \(expected one of unstable, stable\)$",  # noqa: E501
    ),
    (one_class, r"^data: field episode.label: only one class \('stable'\); a stability dataset needs both$"),
    (
        label_changes_within_episode,
        r"^data/chunk-000/file-000.parquet: episode 1: field episode.label: changes within the episode$",
    ),
    (
        labels_against_their_rule,
        r"^data/chunk-000/file-000.parquet: episode \d+: field episode.label: label 'unstable' with stage 'lifted'; "
        r"the dataset's rule says 'stable' \(stable once at least lifted \(the lift outcome test\)\)$",
    ),
    (unknown_rule, r"^meta/graspbench_source.json: recorded.outcome_test 'wobble': known staged, lift, tasks$"),
    (bad_info_json, r"^meta/info.json: not valid JSON"),
    (not_graspbench, r"^meta/info.json: field observation.state: no graspbench hand description"),
]


def test_a_valid_dataset_has_no_problems(synthetic_root):
    before = tree_digest(synthetic_root)
    assert graspbench.validate(synthetic_root) == []
    assert tree_digest(synthetic_root) == before


def test_labels_that_follow_the_named_rule_validate(dataset_copy):
    from graspbench.data.card import note_source

    note_source(dataset_copy, recorded={"outcome_test": "staged"})  # stable once rotated: the synthetic labels
    assert graspbench.validate(dataset_copy) == []


@pytest.mark.parametrize("corrupt_fn, expected", CASES, ids=[c[0].__name__ for c in CASES])
def test_bad_input_is_named_and_nothing_changes(dataset_copy, corrupt_fn, expected):
    corrupt_fn(dataset_copy)
    before = tree_digest(dataset_copy)
    messages = [str(p) for p in graspbench.validate(dataset_copy)]
    assert any(re.search(expected, m) for m in messages), messages
    assert all("\n" not in m for m in messages)
    # Loading either works or fails with a graspbench error, never a bare exception.
    try:
        ds = graspbench.load(dataset_copy)
        ds.tactile(), ds.final_frame("observation.state"), ds.episodes
    except GraspbenchError as exc:
        assert "\n" not in str(exc) and str(dataset_copy) in str(exc)
    assert tree_digest(dataset_copy) == before


@pytest.mark.parametrize("corrupt_fn, expected", [CASES[0], CASES[6], CASES[9]], ids=["truncated", "nan", "no_frames"])
def test_cli_validate_exits_non_zero_with_one_line_per_problem(dataset_copy, corrupt_fn, expected):
    corrupt_fn(dataset_copy)
    before = tree_digest(dataset_copy)
    proc = subprocess.run(
        [sys.executable, "-m", "graspbench.cli.main", "validate", str(dataset_copy)], capture_output=True, text=True
    )
    assert proc.returncode == 1
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert lines[-1].endswith("problem(s)")
    assert any(re.search(expected, line.removeprefix(f"{dataset_copy}/")) for line in lines), lines
    assert tree_digest(dataset_copy) == before


def test_cli_validate_of_a_good_dataset_exits_zero(synthetic_root):
    proc = subprocess.run(
        [sys.executable, "-m", "graspbench.cli.main", "validate", str(synthetic_root)], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith("valid")
