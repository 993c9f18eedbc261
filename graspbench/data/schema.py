"""The grasp-episode schema: which LeRobot features a graspbench dataset has, and what they mean.

Layout (``graspbench/episode-v1``)
----------------------------------
Per frame, from first contact until the hand is static before lifting (the last frame is the
static frame the one-shot predictors of the thesis see):

``observation.tactile.<pad>``  float32 ``(rows*cols,)``, kPa, row-major, one feature per pad.
    Stored flat because lerobot's dataset tools fail on 2-D features; the loader returns
    ``(rows, cols)`` arrays using the hand description.
``observation.state``          float32 ``(n_joints,)``, hand joint angles in radians.
``observation.wrist_pose``     float32 ``(7,)``, wrist position (m) and quaternion (x, y, z, w), world.
``observation.object_pose``    float32 ``(7,)``, tracked object pose, same convention.
``action``                     float32 ``(n_joints,)``, commanded joint targets in radians.

Per episode, as ``episode.<field>`` columns holding the same value on every frame of the episode
(LeRobot 0.4.4 has no per-episode metadata API; ordinary columns survive ``LeRobotDataset``,
``datasets.load_dataset("parquet", ...)`` and lerobot's dataset tools, which rewrite the
per-episode tables). See :data:`EPISODE_FIELDS`.

Per dataset, the hand description (pads, texel pitch, pad poses, joint names, URDF pointer) and
the schema version live inside the ``observation.state`` feature entry of ``meta/info.json``
under the key ``"graspbench"``: lerobot drops unknown top-level keys of ``info.json`` but copies
feature entries whole, so the description travels with every tool that copies features.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspbench.data.hand import HandDescription
from graspbench.errors import SchemaError

SCHEMA_VERSION = "graspbench/episode-v1"

TACTILE_PREFIX = "observation.tactile."
STATE = "observation.state"
WRIST_POSE = "observation.wrist_pose"
OBJECT_POSE = "observation.object_pose"
ACTION = "action"
EPISODE_PREFIX = "episode."
POSE_NAMES = ("x", "y", "z", "qx", "qy", "qz", "qw")

LABELS = ("unstable", "stable")  # index = integer class used by predictors (1 = stable)
# Highest stage of the staged outcome test (thesis 3.4.3); "none" when the hand never reached the pose.
STAGES = ("none", "reached", "lifted", "transported", "rotated", "pushed")
QUALITY_NAMES = ("epsilon_force", "epsilon_torque", "epsilon_cmc")  # thesis 3.2.1, NaN if unknown
TASK_NAMES = ("hand_over", "pouring", "dishwashing")  # thesis 5.2.2; 1 good, 0 bad, -1 unknown


@dataclass(frozen=True)
class EpisodeField:
    name: str
    dtype: str  # numpy dtype name or "string"
    shape: tuple[int, ...]
    doc: str
    names: tuple[str, ...] | None = None
    choices: tuple[str, ...] | None = None

    @property
    def key(self) -> str:
        return EPISODE_PREFIX + self.name


# Fields a recording has only when its rig records them (declared in its meta/info.json): a v1-v3
# dataset has none, so its bytes and fingerprint stay what they were.
OPTIONAL_FIELDS = ("grip_torque",)


def optional_fields(hand: HandDescription) -> dict[str, EpisodeField]:
    """Every optional per-episode field by name."""
    flexion = tuple(n for n in hand.joint_names if "preshape" not in n)
    return {
        "grip_torque": EpisodeField(
            "grip_torque",
            "float32",
            (len(flexion),),
            "closing torque set point per flexion joint, N.m: what the controller commanded (v4 recipes)",
            flexion,
        ),
    }


def present_optional(info: dict) -> tuple[str, ...]:
    """The optional fields a dataset's parsed ``meta/info.json`` declares."""
    features = info.get("features", {})
    return tuple(n for n in OPTIONAL_FIELDS if EPISODE_PREFIX + n in features)


def episode_fields(hand: HandDescription, optional: tuple[str, ...] = ()) -> tuple[EpisodeField, ...]:
    """The per-episode fields, in storage order, with the ``optional`` ones named; ``preshape`` has one
    entry per hand joint."""
    unknown = set(optional) - set(OPTIONAL_FIELDS)
    if unknown:
        raise SchemaError(f"no optional episode field {sorted(unknown)[0]!r}; known: {', '.join(OPTIONAL_FIELDS)}")
    extra = tuple(optional_fields(hand)[n] for n in OPTIONAL_FIELDS if n in optional)
    return _required_fields(hand) + extra


def _required_fields(hand: HandDescription) -> tuple[EpisodeField, ...]:
    return (
        EpisodeField("object_id", "string", (1,), "object instance, e.g. 'cylinder@1.25'"),
        EpisodeField("object_class", "string", (1,), "shape class, e.g. 'cylinder', 'bottle'"),
        EpisodeField("object_scale", "float32", (1,), "scale factor of the object model"),
        EpisodeField("strategy", "string", (1,), "grasp strategy, e.g. 'spherical', 'side', 'top'"),
        EpisodeField("level", "int64", (1,), "information-hierarchy level of the strategy (1-3)"),
        EpisodeField("preshape", "float32", (hand.n_joints,), "preshape joint angles, rad", hand.joint_names),
        EpisodeField("approach", "float32", (3,), "unit approach vector, world frame", ("x", "y", "z")),
        EpisodeField("rig", "string", (1,), "rig that recorded the episode, e.g. 'pybullet'"),
        EpisodeField("seed", "int64", (1,), "random seed of the trial"),
        EpisodeField("label", "string", (1,), "stability label", choices=LABELS),
        EpisodeField("stage", "string", (1,), "highest outcome stage reached", choices=STAGES),
        EpisodeField("drift_m", "float32", (1,), "object translation relative to the hand during the test"),
        EpisodeField("rotation_rad", "float32", (1,), "object rotation relative to the hand during the test"),
        EpisodeField("quality", "float32", (3,), "analytic grasp quality, NaN if the rig has none", QUALITY_NAMES),
        EpisodeField("task_labels", "int8", (3,), "task success: 1 good, 0 bad, -1 unknown", TASK_NAMES),
    )


def tactile_key(pad: str) -> str:
    return TACTILE_PREFIX + pad


def frame_features(hand: HandDescription) -> dict[str, dict]:
    """LeRobot feature specs for the per-frame readings of ``hand``."""
    feats: dict[str, dict] = {}
    for pad in hand.pads:
        feats[tactile_key(pad.name)] = {
            "dtype": "float32",
            "shape": (pad.size,),
            "names": [f"r{r}c{c}" for r in range(pad.rows) for c in range(pad.cols)],
        }
    feats[STATE] = {
        "dtype": "float32",
        "shape": (hand.n_joints,),
        "names": list(hand.joint_names),
        "graspbench": {"schema": SCHEMA_VERSION, "hand": hand.to_dict()},
    }
    feats[WRIST_POSE] = {"dtype": "float32", "shape": (7,), "names": list(POSE_NAMES)}
    feats[OBJECT_POSE] = {"dtype": "float32", "shape": (7,), "names": list(POSE_NAMES)}
    feats[ACTION] = {"dtype": "float32", "shape": (hand.n_joints,), "names": list(hand.joint_names)}
    return feats


def lerobot_features(hand: HandDescription, optional: tuple[str, ...] = ()) -> dict[str, dict]:
    """All LeRobot feature specs of a graspbench dataset recorded with ``hand`` (and the ``optional`` fields)."""
    feats = frame_features(hand)
    for f in episode_fields(hand, optional):
        feats[f.key] = {"dtype": f.dtype, "shape": f.shape, "names": list(f.names) if f.names else None}
    return feats


def hand_from_info(info: dict, *, source: str) -> HandDescription:
    """Recover the hand description from a parsed ``meta/info.json``."""
    features = info.get("features")
    if not isinstance(features, dict):
        raise SchemaError(f"{source}: no 'features' table")
    entry = features.get(STATE)
    if not isinstance(entry, dict):
        raise SchemaError(f"{source}: field {STATE}: missing (not a graspbench dataset?)")
    gb = entry.get("graspbench")
    if not isinstance(gb, dict) or "hand" not in gb:
        raise SchemaError(f"{source}: field {STATE}: no graspbench hand description (not a graspbench dataset?)")
    if gb.get("schema") != SCHEMA_VERSION:
        raise SchemaError(f"{source}: schema {gb.get('schema')!r} is not {SCHEMA_VERSION!r}")
    return HandDescription.from_dict(gb["hand"], source=source)


def label_to_int(labels: np.ndarray) -> np.ndarray:
    """Map label strings to predictor classes: 1 = stable, 0 = unstable."""
    return (np.asarray(labels) == "stable").astype(np.int64)
