"""A label-blind copy of a dataset view: what an untrusted predictor may be given, and nothing else.

Codabench separates an ingestion program, which runs a submission on inputs without labels, from a
scoring program, which alone holds the reference labels. This module writes the ingestion side's
input: the frames and per-episode fields of the view's episodes that belong to the given
modalities, and no outcome field at all (label, stage, drift, rotation, analytic quality, task
labels, the trial's seed). It is not a LeRobot dataset: no ``meta/episodes`` (LeRobot's
per-episode statistics summarise every column, outcomes included), no ``meta/stats.json``, no
card, no lift poses; only ``meta/info.json`` (features narrowed to what is kept, the hand
description kept) and one parquet file, which :func:`graspbench.data.dataset.open_dataset` reads.
With ``contacts=True`` the episodes' stored contacts come too (the sensor-shift track renders
them through other sensors; contacts hold forces and gaps, no outcome).

Episodes keep their dataset episode indices, in the view's order, so positions in the copy are
positions in the view.

Examples
--------
>>> from graspbench.data.synthetic import write_synthetic_dataset
>>> import tempfile, pathlib
>>> tmp = pathlib.Path(tempfile.mkdtemp())
>>> ds = write_synthetic_dataset(tmp / "full", n_episodes=6)
>>> blind = open_dataset(write_blind_copy(ds, tmp / "blind", modalities={"tactile"}))
>>> len(blind), "episode.label" in blind.info["features"]
(6, False)
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from graspbench.data import contacts as contacts_store
from graspbench.data import schema
from graspbench.data.dataset import GraspDataset, open_dataset  # noqa: F401 - open_dataset: the docstring's reader
from graspbench.data.modalities import OUTCOME, episode_field_modality, feature_modality

FRAME_COLUMNS = ("episode_index", "frame_index", "timestamp", "index", "task_index")


def _kept(key: str, modalities: set[str]) -> bool:
    if key in FRAME_COLUMNS:
        return True
    if key.startswith(schema.EPISODE_PREFIX):
        modality = episode_field_modality(key[len(schema.EPISODE_PREFIX) :])
    else:
        modality = feature_modality(key)
    return modality != OUTCOME and modality in modalities


def _arrow(values: np.ndarray) -> pa.Array:
    if values.dtype.kind in "US":
        return pa.array(values.astype(str).tolist())
    if values.ndim == 1:
        return pa.array(values)
    flat = pa.array(np.ascontiguousarray(values).reshape(-1))
    return pa.FixedSizeListArray.from_arrays(flat, int(np.prod(values.shape[1:])))


def write_blind_copy(view: GraspDataset, dest: str | Path, *, modalities, contacts: bool = False) -> Path:
    """Write the label-blind copy of ``view``'s episodes restricted to ``modalities`` into ``dest``.

    Parameters
    ----------
    view : GraspDataset
        The episodes, in the order positions will refer to (an unrestricted or restricted view).
    dest : str or Path
        A folder that must not exist yet.
    modalities : iterable of str
        The modalities whose columns are kept (outcomes are never kept).
    contacts : bool
        Also copy the episodes' stored contacts (``contacts/``), for the sensor-shift track.

    Returns
    -------
    Path
        ``dest``.
    """
    dest = Path(dest)
    if dest.exists():
        raise FileExistsError(f"{dest}: already exists")
    modalities = set(modalities)
    store = view._store
    keys = [k for k in store.features if k not in FRAME_COLUMNS and _kept(k, modalities)]
    starts, stops = store.offsets[view._pos], store.offsets[view._pos + 1]
    rows = np.concatenate([np.arange(a, b) for a, b in zip(starts, stops)]) if len(starts) else np.zeros(0, int)
    columns = store.columns([*FRAME_COLUMNS, *keys])
    if view.fps and "timestamp" in columns and columns["timestamp"].dtype != np.float32:
        columns["timestamp"] = columns["timestamp"].astype(np.float32)
    table = pa.table({k: _arrow(columns[k][rows]) for k in (*FRAME_COLUMNS, *keys)})
    (dest / "data" / "chunk-000").mkdir(parents=True)
    pq.write_table(table, dest / "data" / "chunk-000" / "file-000.parquet")
    info = json.loads(json.dumps(store.info))
    kept = {*FRAME_COLUMNS, *keys, schema.STATE}  # the state entry carries the hand description
    info["features"] = {k: v for k, v in info["features"].items() if k in kept}
    info["total_episodes"], info["total_frames"] = int(len(view)), int(len(rows))
    info["graspbench_blind"] = {"modalities": sorted(modalities), "outcomes": "removed"}
    (dest / "meta").mkdir()
    (dest / "meta" / "info.json").write_text(json.dumps(info, indent=1))
    if contacts and contacts_store.has_contacts(store.root):
        (dest / contacts_store.CONTACTS_DIR).mkdir()
        shutil.copy2(store.root / contacts_store.CONTACTS_DIR / "sensor.json", dest / contacts_store.CONTACTS_DIR)
        for episode in view.episode_index:
            shutil.copy2(
                contacts_store.episode_path(store.root, int(episode)), contacts_store.episode_path(dest, int(episode))
            )
    return dest
