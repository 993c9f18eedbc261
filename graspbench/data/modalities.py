"""What a predictor may see: the modality vocabulary and which data belongs to which modality.

A predictor declares the modalities it reads; a benchmark task declares the ones it allows. A
:class:`~graspbench.data.dataset.GraspDataset` view restricted to a set raises ``ModalityError`` on
anything outside it, so a predictor cannot read what it did not declare.

- ``tactile``: the pressure arrays ``observation.tactile.*`` (the thesis' H).
- ``joints``: hand joint angles and commanded targets (``observation.state``, ``action``; fcon), and
  where a recording has it the closing torque set point (``episode.grip_torque``, v4).
- ``pose``: wrist and tracked object poses (chapter 4's vision).
- ``object``: object identity, class and scale (the thesis' O).
- ``grasp``: strategy, level, preshape and approach vector (the thesis' G).
- ``sequence``: every frame from first contact, not just the final static frame (eq. 3.1 vs 3.2).

Outcome fields (label, stage, drift, rotation, analytic quality, task labels) belong to no
modality: predictors receive the label as ``y`` and never see the rest.
"""

from __future__ import annotations

from graspbench.data import schema
from graspbench.errors import ModalityError

TACTILE = "tactile"
JOINTS = "joints"
POSE = "pose"
OBJECT = "object"
GRASP = "grasp"
SEQUENCE = "sequence"
OUTCOME = "outcome"  # never granted to predictors; present in unrestricted views

ALL_MODALITIES = (TACTILE, JOINTS, POSE, OBJECT, GRASP, SEQUENCE, OUTCOME)
PREDICTOR_MODALITIES = (TACTILE, JOINTS, POSE, OBJECT, GRASP, SEQUENCE)

_FEATURES = {
    schema.STATE: JOINTS,
    schema.ACTION: JOINTS,
    schema.WRIST_POSE: POSE,
    schema.OBJECT_POSE: POSE,
}
_EPISODE_FIELDS = {
    "object_id": OBJECT,
    "object_class": OBJECT,
    "object_scale": OBJECT,
    "strategy": GRASP,
    "level": GRASP,
    "preshape": GRASP,
    "approach": GRASP,
    "rig": GRASP,
    "seed": OUTCOME,
    "label": OUTCOME,
    "stage": OUTCOME,
    "drift_m": OUTCOME,
    "rotation_rad": OUTCOME,
    "quality": OUTCOME,
    "task_labels": OUTCOME,
    "grip_torque": JOINTS,  # commanded, as the joint targets in ``action`` are
}


def feature_modality(key: str) -> str:
    """The modality of per-frame feature ``key``."""
    if key.startswith(schema.TACTILE_PREFIX):
        return TACTILE
    try:
        return _FEATURES[key]
    except KeyError:
        raise ModalityError(f"{key!r} is not a graspbench reading") from None


def episode_field_modality(name: str) -> str:
    """The modality of per-episode field ``name``."""
    try:
        return _EPISODE_FIELDS[name]
    except KeyError:
        raise KeyError(f"no episode field {name!r}") from None
