"""Check a dataset on disk against the grasp-episode schema, reading only, one line per problem.

Every problem names the file, and where it can the episode and the field:
``data/chunk-000/file-000.parquet: episode 3: field observation.tactile.finger1_distal: NaN reading``.
Files are opened read-only; nothing on disk is created, changed or removed.

Examples
--------
>>> from graspbench.data.validate import validate
>>> for problem in validate("path/to/dataset"):  # doctest: +SKIP
...     print(problem)
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from graspbench.data import contacts, schema
from graspbench.data.card import read_source
from graspbench.data.dataset import arrow_to_numpy
from graspbench.data.outcome import STABLE_FROM, label_of, rule_text
from graspbench.data.value_checks import check_episode_value, check_reading
from graspbench.errors import GraspbenchError

# Columns lerobot adds to every frame.
LEROBOT_COLUMNS = {
    "timestamp": ("float32", ()),
    "frame_index": ("int64", ()),
    "episode_index": ("int64", ()),
    "index": ("int64", ()),
    "task_index": ("int64", ()),
}


@dataclass(frozen=True)
class Problem:
    file: str
    message: str
    episode: int | None = None
    field: str | None = None

    def __str__(self) -> str:
        parts = [self.file]
        if self.episode is not None:
            parts.append(f"episode {self.episode}")
        if self.field is not None:
            parts.append(f"field {self.field}")
        return ": ".join(parts + [self.message])


def _rel(root: Path, path: Path) -> str:
    try:
        return str(path.relative_to(root))
    except ValueError:
        return str(path)


def _arrow_dtype(t: pa.DataType) -> str:
    while pa.types.is_list(t) or pa.types.is_large_list(t) or pa.types.is_fixed_size_list(t):
        t = t.value_type
    return "string" if pa.types.is_string(t) or pa.types.is_large_string(t) else t.to_pandas_dtype().__name__


def _read_episodes_meta(root: Path) -> tuple[dict[int, int], list[Problem]]:
    lengths: dict[int, int] = {}
    problems = []
    files = sorted((root / "meta" / "episodes").glob("chunk-*/file-*.parquet"))
    if not files:
        return lengths, [Problem("meta/episodes", "no episode metadata files")]
    for path in files:
        try:
            table = pq.read_table(path, columns=["episode_index", "length"])
        except (pa.ArrowInvalid, OSError, KeyError) as exc:
            problems.append(Problem(_rel(root, path), f"unreadable parquet ({str(exc).splitlines()[0]})"))
            continue
        for ep, n in zip(table.column(0).to_pylist(), table.column(1).to_pylist()):
            lengths[int(ep)] = int(n)
    return lengths, problems


def iter_problems(root: str | Path) -> Iterator[Problem]:
    """Yield every schema problem of the dataset at ``root``."""
    root = Path(root)
    info_path = root / "meta" / "info.json"
    if not root.is_dir():
        yield Problem(".", "no such dataset directory")  # like every problem's file: relative to root
        return
    try:
        info = json.loads(info_path.read_text())
    except FileNotFoundError:
        yield Problem("meta/info.json", "missing (not a LeRobot dataset?)")
        return
    except (OSError, ValueError) as exc:
        yield Problem("meta/info.json", f"not valid JSON ({exc})")
        return
    try:
        hand = schema.hand_from_info(info, source="meta/info.json")
    except GraspbenchError as exc:
        yield Problem("meta/info.json", str(exc).split(": ", 1)[-1])
        return

    expected = {
        k: (v["dtype"], tuple(v["shape"]))
        for k, v in schema.lerobot_features(hand, schema.present_optional(info)).items()
    }
    declared = info.get("features", {})
    for key in sorted(set(expected) - set(declared)):
        yield Problem("meta/info.json", "missing feature", field=key)
    for key in sorted(set(declared) - set(expected) - set(LEROBOT_COLUMNS)):
        yield Problem("meta/info.json", "unexpected feature", field=key)
    for key in sorted(set(expected) & set(declared)):
        got = (declared[key].get("dtype"), tuple(declared[key].get("shape", ())))
        if got != expected[key]:
            yield Problem(
                "meta/info.json",
                f"declared {got[0]} {got[1]}, schema says {expected[key][0]} {expected[key][1]}",
                field=key,
            )

    meta_lengths, meta_problems = _read_episodes_meta(root)
    yield from meta_problems

    files = sorted((root / "data").glob("chunk-*/file-*.parquet"))
    if not files:
        yield Problem("data", "no parquet files (dataset not finalized?)")
        return
    fields = {f.key: f for f in schema.episode_fields(hand, schema.present_optional(info))}
    rows_per_episode: dict[int, int] = {}
    labels: set[str] = set()
    for path in files:
        rel = _rel(root, path)
        try:
            parquet = pq.ParquetFile(path)
            file_schema = parquet.schema_arrow
        except (pa.ArrowInvalid, OSError) as exc:
            yield Problem(rel, f"unreadable parquet ({str(exc).splitlines()[0]})")
            continue
        columns = set(file_schema.names)
        for key in sorted(set(expected) - columns):
            yield Problem(rel, "missing column", field=key)
        for key in sorted(columns - set(expected) - set(LEROBOT_COLUMNS)):
            yield Problem(rel, "unexpected column", field=key)
        try:
            episode = arrow_to_numpy(parquet.read(columns=["episode_index"]).column(0), (), source=rel)
        except (pa.ArrowInvalid, OSError, KeyError) as exc:
            yield Problem(rel, f"unreadable parquet ({str(exc).splitlines()[0]})")
            continue
        for ep, n in zip(*np.unique(episode, return_counts=True)):
            rows_per_episode[int(ep)] = rows_per_episode.get(int(ep), 0) + int(n)
        starts = np.concatenate(([True], episode[1:] != episode[:-1]))
        for key in sorted(set(expected) & columns):
            dtype, shape = expected[key]
            got_dtype = _arrow_dtype(file_schema.field(key).type)
            if got_dtype != dtype:
                yield Problem(rel, f"dtype {got_dtype}, schema says {dtype}", field=key)
                continue
            try:
                values = arrow_to_numpy(
                    parquet.read(columns=[key]).column(0), () if shape == (1,) else shape, source=rel
                )
            except GraspbenchError as exc:
                yield Problem(rel, f"wrong shape ({str(exc).split(': ')[-1]})", field=key)
                continue
            except (pa.ArrowInvalid, OSError) as exc:
                yield Problem(rel, f"unreadable parquet ({str(exc).splitlines()[0]})", field=key)
                break  # the rest of a corrupt file would only repeat this
            if key in fields:
                finding = check_episode_value(fields[key], values)
                varies = values[1:] != values[:-1]
                varies = varies.reshape(len(varies), -1).any(axis=1) if varies.ndim > 1 else varies
                if values.dtype.kind == "f":  # NaN marks "unknown" in episode fields and never equals itself
                    same_nan = np.isnan(values[1:]) & np.isnan(values[:-1])
                    varies &= ~(same_nan.reshape(len(same_nan), -1).all(axis=1) if same_nan.ndim > 1 else same_nan)
                varies &= ~starts[1:]
                if varies.any():
                    yield Problem(rel, "changes within the episode", episode=int(episode[1:][varies][0]), field=key)
                if key == schema.EPISODE_PREFIX + "label":
                    labels.update(values.astype(str).tolist())
            else:
                finding = check_reading(key, values)
            if finding:
                bad, message = finding
                yield Problem(rel, message, episode=int(episode[bad][0]), field=key)

    for ep in sorted(set(meta_lengths) | set(rows_per_episode)):
        n_meta, n_data = meta_lengths.get(ep), rows_per_episode.get(ep, 0)
        if n_data == 0:
            yield Problem("data", "no frames", episode=ep)
        elif n_meta is None:
            yield Problem("meta/episodes", "frames in data but no episode metadata", episode=ep)
        elif n_meta != n_data:
            yield Problem("data", f"{n_data} frames, meta/episodes says {n_meta}", episode=ep)
    yield from _contact_problems(root, hand, rows_per_episode)
    yield from _outcome_problems(root, files)
    known = labels & set(schema.LABELS)
    if len(known) == 1:
        yield Problem(
            "data", f"only one class ({known.pop()!r}); a stability dataset needs both", field="episode.label"
        )


def _outcome_problems(root: Path, files: list[Path]) -> Iterator[Problem]:
    """Every episode's label is what its stage gives by the outcome rule the dataset names
    (:mod:`graspbench.data.outcome`); a dataset that names none is not checked."""
    try:
        test = read_source(root).get("recorded", {}).get("outcome_test")
    except ValueError as exc:
        yield Problem("meta/graspbench_source.json", f"not valid JSON ({exc})")
        return
    if test is None:
        return
    if test not in STABLE_FROM:
        yield Problem("meta/graspbench_source.json", f"recorded.outcome_test {test!r}: known {', '.join(STABLE_FROM)}")
        return
    label_key, stage_key = schema.EPISODE_PREFIX + "label", schema.EPISODE_PREFIX + "stage"
    for path in files:
        try:
            table = pq.read_table(path, columns=["episode_index", label_key, stage_key])
        except (pa.ArrowInvalid, OSError, KeyError):
            continue  # the file's own problems are reported above
        episodes, labels, stages = (table.column(i).to_pylist() for i in range(3))
        seen = set()
        for ep, label, stage in zip(episodes, labels, stages):
            if ep in seen or stage not in schema.STAGES:
                continue
            seen.add(ep)
            if label != label_of(stage, test):
                yield Problem(
                    _rel(root, path),
                    f"label {label!r} with stage {stage!r}; the dataset's rule says {label_of(stage, test)!r} "
                    f"({rule_text(test)})",
                    episode=int(ep),
                    field=label_key,
                )
                return  # one is enough to say the labels do not follow the rule


def _contact_problems(root: Path, hand, rows_per_episode: dict[int, int]) -> Iterator[Problem]:
    """A dataset that kept its contacts (:mod:`graspbench.data.contacts`) keeps them for every frame."""
    if not (root / contacts.CONTACTS_DIR).exists():
        return
    sizes = [p.size for p in hand.pads]
    try:
        contacts.recorded_sensor(root)
        for ep, n in sorted(rows_per_episode.items()):
            contacts.read_episode(root, ep, pad_sizes=sizes, n_frames=n)
    except GraspbenchError as exc:
        path, _, message = str(exc).partition(": ")
        yield Problem(_rel(root, Path(path)), message)


def validate(root: str | Path) -> list[Problem]:
    """All schema problems of the dataset at ``root``, reading only.

    Parameters
    ----------
    root : str or Path
        The dataset folder.

    Returns
    -------
    list of Problem
        One per problem, each naming the file and where it can the episode and field (empty: valid).
    """
    return list(iter_problems(root))
