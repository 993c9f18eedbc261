"""Load a graspbench dataset: per-episode arrays in bulk, metadata as a DataFrame, filters, views.

Reads are columnar: each requested feature is read once from the parquet files with pyarrow and
kept as one ``(n_frames, ...)`` numpy array shared by every view of the dataset; final frames and
sequences are slices of it, never a Python loop over frames.

A :class:`GraspDataset` is also the ``X`` a predictor is fitted on: it has ``shape``, ``len`` and
numpy-style indexing, so scikit-learn's splitters and ``GridSearchCV`` can subset it, and a view can
be restricted to the modalities a predictor declared (reading another raises ``ModalityError``).

Examples
--------
>>> import graspbench
>>> ds = graspbench.load("path/to/dataset")  # doctest: +SKIP
>>> ds.episodes[["object_class", "strategy", "label"]].head()  # doctest: +SKIP
>>> ds.final_frame("observation.tactile.finger1_distal").shape  # doctest: +SKIP
(2000, 13, 6)
>>> stable_cylinders = ds.filter(object_class="cylinder", label="stable")  # doctest: +SKIP
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from graspbench.data import schema
from graspbench.data.fingerprint import disk_state
from graspbench.data.hand import HandDescription
from graspbench.data.modalities import ALL_MODALITIES, SEQUENCE, episode_field_modality, feature_modality
from graspbench.errors import DatasetError, ModalityError, SchemaError


@dataclass(frozen=True)
class Ragged:
    """Variable-length sequences stored back to back: episode ``i`` is ``values[offsets[i]:offsets[i+1]]``."""

    values: np.ndarray
    offsets: np.ndarray

    def __len__(self) -> int:
        return len(self.offsets) - 1

    def __getitem__(self, i: int) -> np.ndarray:
        return self.values[self.offsets[i] : self.offsets[i + 1]]

    @property
    def lengths(self) -> np.ndarray:
        return np.diff(self.offsets)

    def split(self) -> list[np.ndarray]:
        return np.split(self.values, self.offsets[1:-1])


def arrow_to_numpy(column: pa.ChunkedArray | pa.Array, shape: tuple[int, ...], *, source: str) -> np.ndarray:
    """Convert a parquet column (scalar, list or fixed-size list) to an ``(n, *shape)`` array."""
    arr = column.combine_chunks() if isinstance(column, pa.ChunkedArray) else column
    n = len(arr)
    if pa.types.is_list(arr.type) or pa.types.is_large_list(arr.type) or pa.types.is_fixed_size_list(arr.type):
        flat = arr.flatten()
        size = int(np.prod(shape))
        if len(flat) != n * size:
            raise SchemaError(f"{source}: expected {size} values per frame, found {len(flat) / max(n, 1):g}")
        values = flat.to_numpy(zero_copy_only=False)
        return values.reshape((n, *shape))
    if pa.types.is_string(arr.type) or pa.types.is_large_string(arr.type):
        return np.asarray(arr.to_pylist(), dtype=str)
    return arr.to_numpy(zero_copy_only=False)


_OPEN_STORES: dict[tuple, _Store] = {}  # per process: the stores unpickled in a worker, by on-disk state


def _reopen(state: tuple) -> _Store:
    """A worker's store for a dataset: opened once per process and kept, with its columns and memo."""
    if state not in _OPEN_STORES:
        _OPEN_STORES.clear()  # one dataset at a time per worker is the harness's pattern; free the last
        _OPEN_STORES[state] = _Store(Path(state[0]))
    return _OPEN_STORES[state]


class _Store:
    """The column cache shared by all views of one dataset on disk.

    Pickled (to a joblib or Dask worker) it travels as the dataset's path and on-disk state; the
    worker opens it once and keeps it, so its columns are read and its features extracted once
    per worker rather than once per task. A derived store (test-time pose noise) travels whole.
    """

    derived = False

    def __reduce__(self):
        if self.derived:
            return object.__reduce__(self)
        return _reopen, (disk_state(self.root),)

    def __init__(self, root: Path):
        self.root = root
        info_path = root / "meta" / "info.json"
        try:
            self.info = json.loads(info_path.read_text())
        except FileNotFoundError:
            raise DatasetError(f"{info_path}: missing (not a LeRobot dataset?)") from None
        except (OSError, ValueError) as exc:
            raise DatasetError(f"{info_path}: unreadable ({exc})") from None
        self.hand = schema.hand_from_info(self.info, source=str(info_path))
        self.features: dict[str, dict] = self.info["features"]
        self.files = sorted((root / "data").glob("chunk-*/file-*.parquet"))
        if not self.files:
            raise DatasetError(f"{root / 'data'}: no parquet files (dataset not finalized?)")
        self._columns: dict[str, np.ndarray] = {}
        self.memo: dict = {}  # per-episode arrays derived from the columns (GraspDataset.memoised)
        episode_index = self.column("episode_index")
        if len(episode_index) == 0:
            raise DatasetError(f"{root}: dataset has no frames")
        change = np.flatnonzero(np.diff(episode_index)) + 1
        self.offsets = np.concatenate(([0], change, [len(episode_index)])).astype(np.int64)
        self.episode_index = episode_index[self.offsets[:-1]]
        if len(np.unique(self.episode_index)) != len(self.episode_index):
            raise SchemaError(f"{root}: episode frames are not contiguous in the data files")

    def derive(self, columns: dict[str, np.ndarray]) -> _Store:
        """A copy with ``columns`` replaced (test-time pose noise): pickled whole, with its own feature memo.

        Not ``copy.copy``: that goes through ``__reduce__``, which reopens the store of the
        dataset on disk and would hand back (and let the caller overwrite) the very store shared
        by every view of it in this process.
        """
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        new._columns = {**self._columns, **columns}
        new.memo = {}
        new.derived = True
        return new

    def shape_of(self, key: str) -> tuple[int, ...]:
        if key.startswith(schema.TACTILE_PREFIX):
            return self.hand.pad(key[len(schema.TACTILE_PREFIX) :]).shape
        spec = self.features.get(key)
        if spec is None:
            raise KeyError(f"{self.root}: no feature {key!r}")
        shape = tuple(spec["shape"])
        return () if shape == (1,) else shape

    def column(self, key: str) -> np.ndarray:
        return self.columns([key])[key]

    def columns(self, keys: Iterable[str]) -> dict[str, np.ndarray]:
        """Read every key not cached yet in one pass per file (pyarrow decodes columns in parallel)."""
        keys = list(dict.fromkeys(keys))
        missing = [k for k in keys if k not in self._columns]
        if missing:
            parts: dict[str, list[np.ndarray]] = {k: [] for k in missing}
            for path in self.files:
                try:
                    parquet = pq.ParquetFile(path)
                    absent = [k for k in missing if k not in parquet.schema_arrow.names]
                    if absent:
                        raise SchemaError(f"{path}: field {absent[0]}: missing column")
                    table = parquet.read(columns=missing)
                except (pa.ArrowInvalid, OSError) as exc:
                    raise DatasetError(f"{path}: unreadable parquet ({str(exc).splitlines()[0]})") from None
                for k in missing:
                    shape = self.shape_of(k) if k in self.features else ()
                    parts[k].append(arrow_to_numpy(table.column(k), shape, source=f"{path}: field {k}"))
            for k, chunks in parts.items():
                self._columns[k] = np.concatenate(chunks) if len(chunks) > 1 else chunks[0]
        return {k: self._columns[k] for k in keys}


class GraspDataset:
    """A graspbench dataset, or a view of some of its episodes. Use :func:`graspbench.load`.

    Parameters
    ----------
    modalities : iterable of str or None
        When given, only these modalities can be read (see :mod:`graspbench.data.modalities`).
    """

    def __init__(self, store: _Store, positions: np.ndarray | None = None, modalities: Iterable[str] | None = None):
        self._store = store
        n = len(store.episode_index)
        self._pos = np.arange(n) if positions is None else np.asarray(positions, dtype=np.int64)
        self.modalities = frozenset(ALL_MODALITIES if modalities is None else modalities)
        unknown = self.modalities - set(ALL_MODALITIES)
        if unknown:
            raise ModalityError(f"unknown modalities {sorted(unknown)}; known: {', '.join(ALL_MODALITIES)}")

    # --- identity -----------------------------------------------------------------------------
    @property
    def root(self) -> Path:
        return self._store.root

    @property
    def hand(self) -> HandDescription:
        return self._store.hand

    @property
    def info(self) -> dict:
        return self._store.info

    @property
    def fps(self) -> float:
        return float(self._store.info["fps"])

    def __repr__(self) -> str:
        return f"GraspDataset({str(self.root)!r}, episodes={len(self)}, modalities={sorted(self.modalities)})"

    # --- the sequence protocol scikit-learn uses -----------------------------------------------
    def __len__(self) -> int:
        return len(self._pos)

    @property
    def shape(self) -> tuple[int]:
        return (len(self._pos),)

    def __getitem__(self, key) -> GraspDataset:
        if isinstance(key, tuple):  # sklearn's _safe_indexing passes (indices, Ellipsis)
            key = key[0]
        if isinstance(key, (int, np.integer)):
            key = [int(key)]
        return GraspDataset(self._store, self._pos[key], self.modalities)

    def restrict(self, modalities: Iterable[str]) -> GraspDataset:
        """A view that can read only ``modalities`` (a subset of this view's)."""
        modalities = frozenset(modalities)
        hidden = modalities - self.modalities
        if hidden:
            raise ModalityError(f"cannot widen a view to {sorted(hidden)}")
        return GraspDataset(self._store, self._pos, modalities)

    def _require(self, modality: str, what: str) -> None:
        if modality not in self.modalities:
            raise ModalityError(f"{what} needs modality {modality!r}, this view allows {sorted(self.modalities)}")

    # --- per-episode arrays --------------------------------------------------------------------
    @property
    def lengths(self) -> np.ndarray:
        return np.diff(self._store.offsets)[self._pos]

    @property
    def episode_index(self) -> np.ndarray:
        return self._store.episode_index[self._pos]

    def final_frame(self, key: str) -> np.ndarray:
        """The static frame before lifting of every episode.

        Parameters
        ----------
        key : str
            A per-frame feature, e.g. ``"observation.state"`` or ``"observation.tactile.finger1_distal"``.

        Returns
        -------
        ndarray
            ``(n_episodes, *shape)``; tactile pads as ``(rows, cols)`` images in kPa.
        """
        return self.final_frames([key])[key]

    def final_frames(self, keys: Iterable[str]) -> dict[str, np.ndarray]:
        """Final frames of several features, read together (faster than one at a time)."""
        keys = list(keys)
        for key in keys:
            self._require(feature_modality(key), key)
        last = self._store.offsets[self._pos + 1] - 1
        return {k: v[last] for k, v in self._store.columns(keys).items()}

    def memoised(self, key, compute, *, needs: Iterable[str]) -> np.ndarray:
        """``compute(all episodes)[this view]``, computed once per dataset and kept with its columns.

        For stateless per-episode features (tactile moments, pose features): every fold and every
        grid point of an evaluation reads the same rows, so the harness extracts them once per
        dataset. ``needs`` are the modalities ``compute`` reads; this view must allow them.
        """
        for modality in needs:
            self._require(modality, f"feature {key!r}")
        memo = self._store.memo
        if key not in memo:
            memo[key] = np.asarray(compute(GraspDataset(self._store)))
        return memo[key][self._pos]

    def sequence(self, key: str) -> Ragged:
        """Every frame of every episode, as one :class:`Ragged` block (needs the ``sequence`` modality).

        Parameters
        ----------
        key : str
            A per-frame feature, e.g. ``"observation.state"``.

        Returns
        -------
        Ragged
            The frames back to back; episode ``i`` is ``values[offsets[i]:offsets[i + 1]]``.
        """
        self._require(feature_modality(key), key)
        self._require(SEQUENCE, f"the sequence of {key}")
        starts, stops = self._store.offsets[self._pos], self._store.offsets[self._pos + 1]
        column = self._store.column(key)
        if len(self._pos) == len(self._store.episode_index) and np.array_equal(self._pos, np.arange(len(self._pos))):
            values = column
        else:
            lengths = stops - starts
            new_starts = np.cumsum(lengths) - lengths
            values = column[np.arange(lengths.sum()) + np.repeat(starts - new_starts, lengths)]
        return Ragged(values, np.concatenate(([0], np.cumsum(stops - starts))))

    def tactile(self, *, final: bool = True) -> dict[str, np.ndarray | Ragged]:
        """Readings of every pad, keyed by pad name.

        Parameters
        ----------
        final : bool
            The static frame before the lift (default), or every frame (needs ``sequence``).

        Returns
        -------
        dict
            Pad name -> ``(n_episodes, rows, cols)`` array, or -> :class:`Ragged` of ``(rows, cols)`` frames.
        """
        keys = [schema.tactile_key(p) for p in self.hand.pad_names]
        if final:
            return dict(zip(self.hand.pad_names, self.final_frames(keys).values()))
        self._store.columns(keys)
        return {p: self.sequence(k) for p, k in zip(self.hand.pad_names, keys)}

    @property
    def optional_fields(self) -> tuple[str, ...]:
        """The optional episode fields this recording has (:data:`graspbench.data.schema.OPTIONAL_FIELDS`)."""
        return schema.present_optional(self._store.info)

    def episode_field(self, name: str) -> np.ndarray:
        """One per-episode field of every episode.

        Parameters
        ----------
        name : str
            A field of :func:`graspbench.data.schema.episode_fields`, e.g. ``"object_class"`` or ``"approach"``.

        Returns
        -------
        ndarray
            ``(n_episodes, *shape)``, e.g. ``(n_episodes, 3)`` for ``"approach"``.
        """
        self._require(episode_field_modality(name), f"episode field {name!r}")
        if name in schema.OPTIONAL_FIELDS and name not in self.optional_fields:
            raise DatasetError(f"{self.root}: recorded without episode field {name!r} (a v4 recipe records it)")
        return self._store.column(schema.EPISODE_PREFIX + name)[self._store.offsets[self._pos]]

    @property
    def labels(self) -> np.ndarray:
        """Stability classes, 1 = stable, 0 = unstable (never hidden: the harness passes them as y)."""
        return schema.label_to_int(self._store.column(schema.EPISODE_PREFIX + "label")[self._store.offsets[self._pos]])

    @cached_property
    def episodes(self) -> pd.DataFrame:
        """Episode metadata, one row per episode; vector fields hold one array per row."""
        data: dict[str, object] = {"episode_index": self.episode_index, "length": self.lengths}
        for f in schema.episode_fields(self.hand, self.optional_fields):
            if episode_field_modality(f.name) not in self.modalities:
                continue
            values = self.episode_field(f.name)
            data[f.name] = list(values) if values.ndim > 1 else values
        return pd.DataFrame(data)

    def filter(self, **criteria) -> GraspDataset:
        """Episodes whose fields match: ``filter(object_class="box", level=3, label=["stable"])``.

        Parameters
        ----------
        **criteria
            Episode field -> an accepted value or a list of them; ``object`` is short for ``object_id``.

        Returns
        -------
        GraspDataset
            A view of the matching episodes, with this view's modalities.
        """
        mask = np.ones(len(self), dtype=bool)
        names = {f.name for f in schema.episode_fields(self.hand, self.optional_fields)}
        for name, wanted in criteria.items():
            name = "object_id" if name == "object" else name
            if name not in names:
                raise KeyError(f"no episode field {name!r}; fields: {', '.join(sorted(names))}")
            values = self.episode_field(name)
            wanted = list(wanted) if isinstance(wanted, (list, tuple, set, np.ndarray)) else [wanted]
            mask &= np.isin(values, np.asarray(wanted, dtype=values.dtype if values.dtype.kind != "U" else str))
        return GraspDataset(self._store, self._pos[mask], self.modalities)

    @property
    def lerobot(self):
        """The same data as a ``lerobot`` ``LeRobotDataset`` (all episodes, for torch users)."""
        from graspbench.data.lerobot_api import dataset_class

        return dataset_class()(f"local/{self.root.name}", root=self.root)


def open_dataset(path: str | Path, *, modalities: Iterable[str] | None = None) -> GraspDataset:
    """Open the graspbench dataset in the local folder ``path`` (the one holding ``meta/`` and ``data/``).

    :func:`graspbench.load` also takes catalogued names and URLs and downloads them first.

    Parameters
    ----------
    path : str or Path
        The dataset root.
    modalities : iterable of str, optional
        Restrict what the returned view can read (see :mod:`graspbench.data.modalities`).

    Returns
    -------
    GraspDataset
        A view of every episode.
    """
    path = Path(path).expanduser()
    if not path.is_dir():
        raise DatasetError(f"{path}: no dataset directory here")
    return GraspDataset(_Store(path), modalities=modalities)
