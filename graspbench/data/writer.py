"""Write grasp episodes as a LeRobot v3.0 dataset, through lerobot's own API.

Frames of the current episode are buffered until :meth:`GraspDatasetWriter.save_episode`, because
the per-episode fields (the outcome label above all) are stored as columns of every frame and are
known only once the trial is over. A recording written from its checkpoints saves its episodes
inside :meth:`GraspDatasetWriter.batched`: the same files, byte for byte, at a fraction of the cost.

Examples
--------
>>> import numpy as np, tempfile, pathlib
>>> from graspbench.data.hand import sdh_hand
>>> from graspbench.data.writer import EpisodeMeta, GraspDatasetWriter
>>> root = pathlib.Path(tempfile.mkdtemp()) / "demo"
>>> hand = sdh_hand()
>>> with GraspDatasetWriter.create(root, hand, repo_id="local/demo") as writer:  # doctest: +SKIP
...     for t in range(3):
...         writer.add_frame(
...             tactile={p.name: np.zeros(p.shape, np.float32) for p in hand.pads},
...             state=np.zeros(7), wrist_pose=[0, 0, 0, 0, 0, 0, 1],
...             object_pose=[0, 0, 0, 0, 0, 0, 1], action=np.zeros(7))
...     writer.save_episode(EpisodeMeta(object_id="box@1.00", object_class="box", object_scale=1.0,
...                                     strategy="side", level=3, preshape=np.zeros(7),
...                                     approach=[1, 0, 0], rig="doc", seed=0, label="stable"))
"""

from __future__ import annotations

import logging
import warnings
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from graspbench.data import schema
from graspbench.data.hand import HandDescription
from graspbench.data.value_checks import check_episode_value, check_reading
from graspbench.errors import SchemaError

if TYPE_CHECKING:
    import pyarrow as pa

log = logging.getLogger(__name__)


@dataclass
class EpisodeMeta:
    """The per-episode fields of one grasp trial (see :func:`graspbench.data.schema.episode_fields`)."""

    object_id: str
    object_class: str
    object_scale: float
    strategy: str
    level: int
    preshape: np.ndarray
    approach: np.ndarray
    rig: str
    seed: int
    label: str
    stage: str = "none"
    drift_m: float = float("nan")
    rotation_rad: float = float("nan")
    quality: np.ndarray = field(default_factory=lambda: np.full(3, np.nan, np.float32))
    task_labels: np.ndarray = field(default_factory=lambda: np.full(3, -1, np.int8))
    grip_torque: np.ndarray | None = None  # optional (schema.OPTIONAL_FIELDS): the closing torque set point


class GraspDatasetWriter:
    """Create a graspbench dataset and append episodes to it. Use :meth:`create`."""

    def __init__(self, dataset, hand: HandDescription, optional: tuple[str, ...] = ()):
        self._dataset = dataset
        self.hand = hand
        self._fields = schema.episode_fields(hand, optional)
        self._frames: list[dict[str, np.ndarray]] = []
        self._finalized = False
        self._recorded: dict | None = None
        self._saved = 0

    @classmethod
    def create(
        cls,
        root: str | Path,
        hand: HandDescription,
        *,
        repo_id: str = "local/graspbench",
        fps: int = 30,
        robot_type: str | None = None,
        recorded: dict | None = None,
        optional: tuple[str, ...] = (),
    ) -> GraspDatasetWriter:
        """Start a new dataset at ``root`` (which must not exist yet).

        ``recorded`` (rig, recipe, seed, ...) goes into the dataset card :meth:`finalize` writes;
        ``optional`` names the optional episode fields (:data:`graspbench.data.schema.OPTIONAL_FIELDS`)
        every episode's meta then carries.
        """
        from graspbench.data.lerobot_api import dataset_class

        root = Path(root)
        if root.exists():
            raise FileExistsError(f"{root}: already exists; graspbench never writes into an existing dataset")
        dataset = dataset_class().create(
            repo_id=repo_id,
            fps=fps,
            root=root,
            robot_type=robot_type or hand.name,
            features=schema.lerobot_features(hand, optional),
            use_videos=False,
        )
        writer = cls(dataset, hand, optional)
        writer._recorded = recorded
        return writer

    @property
    def root(self) -> Path:
        return Path(self._dataset.root)

    @property
    def lerobot_dataset(self):
        return self._dataset

    def add_frame(self, *, tactile, state, wrist_pose, object_pose, action) -> None:
        """Buffer one frame; ``tactile`` maps pad name to a ``(rows, cols)`` array in kPa."""
        missing = set(self.hand.pad_names) - set(tactile)
        extra = set(tactile) - set(self.hand.pad_names)
        if missing or extra:
            raise SchemaError(
                f"frame {len(self._frames)}: tactile pads missing {sorted(missing)}, unknown {sorted(extra)}"
            )
        frame: dict[str, np.ndarray] = {}
        for pad in self.hand.pads:
            arr = np.asarray(tactile[pad.name], dtype=np.float32)
            if arr.shape not in (pad.shape, (pad.size,)):
                raise SchemaError(
                    f"frame {len(self._frames)}: field {schema.tactile_key(pad.name)}: shape {arr.shape}, "
                    f"expected {pad.shape}"
                )
            frame[schema.tactile_key(pad.name)] = arr.reshape(pad.size)
        for key, value, n in (
            (schema.STATE, state, self.hand.n_joints),
            (schema.WRIST_POSE, wrist_pose, 7),
            (schema.OBJECT_POSE, object_pose, 7),
            (schema.ACTION, action, self.hand.n_joints),
        ):
            arr = np.asarray(value, dtype=np.float32).reshape(-1)
            if arr.shape != (n,):
                raise SchemaError(f"frame {len(self._frames)}: field {key}: shape {arr.shape}, expected ({n},)")
            frame[key] = arr
        for key, arr in frame.items():
            finding = check_reading(key, arr[None])
            if finding:
                raise SchemaError(f"frame {len(self._frames)}: field {key}: {finding[1]}")
        self._frames.append(frame)

    def save_episode(self, meta: EpisodeMeta) -> int:
        """Write the buffered frames as one episode carrying ``meta``; returns its index."""
        if not self._frames:
            raise SchemaError("save_episode: the episode has no frames")
        columns = {}
        for f in self._fields:
            value = getattr(meta, f.name)
            if value is None:
                raise SchemaError(f"episode {self._dataset.meta.total_episodes}: field {f.key}: missing")
            if f.dtype == "string":
                value = str(value)
                finding = check_episode_value(f, np.array([value]))
            else:
                value = np.asarray(value, dtype=f.dtype).reshape(f.shape)
                finding = check_episode_value(f, value[None])
            if finding:
                raise SchemaError(f"episode {self._dataset.meta.total_episodes}: field {f.key}: {finding[1]}")
            columns[f.key] = value
        from graspbench.data.lerobot_api import suppress_progress_bars

        task = f"grasp the {meta.object_class}"
        for frame in self._frames:
            self._dataset.add_frame({**frame, **columns, "task": task})
        with suppress_progress_bars(), warnings.catch_warnings():
            # datasets' per-episode "Map" bars drown a recorder's own bar; and datasets encodes the
            # (1,)-shaped arrays lerobot requires for scalar features with float(array), which
            # numpy >= 1.25 deprecates (harmless: exactly one element).
            warnings.filterwarnings("ignore", "Conversion of an array with ndim > 0", DeprecationWarning)
            with _no_image_embedding(self._dataset):
                self._dataset.save_episode()
            self._saved += 1
        self._frames = []
        return self._dataset.meta.total_episodes - 1

    @contextmanager
    def batched(self):
        """Save many episodes at once, for a dataset nobody reads before :meth:`finalize` (a recording
        written from its checkpoints, whose interrupted write is started again from them).

        The files are those :meth:`save_episode` writes alone, byte for byte (the tests compare
        the fingerprints); three costs of lerobot 0.4.4's ``save_episode`` go, through its own
        module's names, for the block only: its per-episode statistics are computed by
        :func:`graspbench.data.episode_stats.episode_stats` (the same numbers, vectorised); the
        episode's Arrow table, which lerobot builds with ``datasets.Dataset.from_dict`` (encoding
        every value in Python and fingerprinting a table it never caches) only to write it, is
        built by :func:`arrow_table` (the same table, schema and metadata included); and
        ``meta/info.json`` and ``meta/stats.json``, which lerobot rewrites whole after every episode,
        are written once, on leaving the block. Sequential within a process, like every write here.
        On lerobot 0.7, whose writer keeps these names in two modules, the block saves episode by
        episode (:mod:`graspbench.data.lerobot_api`).
        """
        import datasets

        from graspbench.data.episode_stats import episode_stats
        from graspbench.data.lerobot_api import save_episode_module

        module = save_episode_module()
        if self._dataset.meta.image_keys or self._dataset.meta.video_keys:
            raise SchemaError("batched(): a dataset with images or videos is saved episode by episode")
        original_from_dict = vars(datasets.Dataset)["from_dict"]

        def from_dict(cls, mapping, features=None, info=None, split=None):
            if features is None or info is not None:
                return original_from_dict.__func__(cls, mapping, features=features, info=info, split=split)
            return _EpisodeTable(arrow_table(mapping, features))

        patched = {
            (module, "compute_episode_stats"): episode_stats,
            (module, "write_info"): lambda info, root: None,
            (module, "write_stats"): lambda stats, root: None,
            (datasets.Dataset, "from_dict"): classmethod(from_dict),
        }
        if any(name not in vars(owner) for owner, name in patched):  # another lerobot: its own path, slower
            log.info("batched(): this lerobot's writer lacks a name the batch replaces; saving episode by episode")
            yield self
            return
        try:
            with _swapped(patched):
                yield self
        finally:
            meta = self._dataset.meta
            module.write_info(meta.info, meta.root)
            if meta.stats is not None:
                module.write_stats(meta.stats, meta.root)

    def discard_episode(self) -> None:
        """Drop the buffered frames (for example after a failed trial that should not be kept)."""
        self._frames = []

    def finalize(self) -> None:
        """Close the parquet writers and write the dataset card; the dataset is readable only after this."""
        if not self._finalized:
            self._dataset.finalize()
            self._finalized = True
            if self._saved:
                from graspbench.data.card import note_source, write_card

                if self._recorded:
                    note_source(self.root, recorded=self._recorded)
                write_card(self.root)

    def __enter__(self) -> GraspDatasetWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self._frames:
            log.warning("discarding %d buffered frames of an unsaved episode", len(self._frames))
        self.finalize()


def arrow_table(mapping: dict, features) -> pa.Table:
    """The Arrow table ``datasets.Dataset.from_dict(mapping, features=features)`` holds, for
    numeric, string and fixed-length list features, built column by column from numpy."""
    import pyarrow as pa

    schema = features.arrow_schema
    columns = []
    for spec in schema:
        kind = spec.type
        if pa.types.is_fixed_size_list(kind) and not pa.types.is_nested(kind.value_type):
            values = np.asarray(mapping[spec.name], dtype=kind.value_type.to_pandas_dtype())
            columns.append(pa.FixedSizeListArray.from_arrays(pa.array(values.reshape(-1)), kind.list_size))
        elif pa.types.is_string(kind):
            columns.append(pa.array([str(v) for v in mapping[spec.name]], type=kind))
        elif pa.types.is_integer(kind) or pa.types.is_floating(kind) or pa.types.is_boolean(kind):
            values = np.asarray(mapping[spec.name], dtype=kind.to_pandas_dtype())
            columns.append(pa.array(values.reshape(len(values))))  # lerobot keeps scalars as (1,) arrays
        else:
            raise SchemaError(f"field {spec.name}: Arrow type {kind} is not written by the batched writer")
    return pa.Table.from_arrays(columns, schema=schema)


class _EpisodeTable:
    """What lerobot 0.4.4's ``_save_episode_data`` reads of the ``datasets.Dataset`` it builds: its
    length and, through ``with_format("arrow")[:]``, its Arrow table."""

    def __init__(self, table):
        self.table = table

    def __len__(self) -> int:
        return self.table.num_rows

    def with_format(self, kind: str) -> _EpisodeTable:
        return self

    def __getitem__(self, key):
        return self.table


@contextmanager
def _no_image_embedding(dataset):
    """Skip lerobot 0.4.4's ``embed_images`` in ``save_episode`` when the dataset has no images.

    ``embed_images`` maps every frame through datasets' ``embed_table_storage`` one row at a time,
    rebuilding the features from the Arrow schema per row: about 40% of ``save_episode`` for a
    graspbench episode, and an identity when no feature is an image (nothing to embed). lerobot's
    own ``dataset_tools`` and ``aggregate`` skip it in that case; ``save_episode`` does not.
    Writes are sequential within a process, so swapping the module attribute is safe here.
    """
    from graspbench.data.lerobot_api import save_episode_module

    module = save_episode_module()
    if "embed_images" not in vars(module) or dataset.meta.image_keys:
        yield
        return
    with _swapped({(module, "embed_images"): lambda ds: ds}):
        yield


@contextmanager
def _swapped(patches: dict):
    """``{(owner, name): value}`` set for the block, the originals put back after it."""
    originals = {(owner, name): vars(owner)[name] for owner, name in patches}
    for (owner, name), value in patches.items():
        setattr(owner, name, value)
    try:
        yield
    finally:
        for (owner, name), value in originals.items():
            setattr(owner, name, value)
