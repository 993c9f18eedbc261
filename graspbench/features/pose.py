"""Pose features of chapter 4: the object-relative hand pose and the approach angle to gravity.

Examples
--------
>>> import numpy as np
>>> hand = np.array([[0.1, 0, 0, 0, 0, 0, 1.0]]); obj = np.array([[0, 0, 0, 0, 0, 0, 1.0]])
>>> relative_pose(hand, obj)[0].tolist()
[0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin

from graspbench.data import schema
from graspbench.sensing.quaternions import qmul, rotate


def relative_pose(hand: np.ndarray, obj: np.ndarray) -> np.ndarray:
    """``(n, 7)`` hand pose in the object frame: position and unit quaternion with w >= 0."""
    q_obj = obj[:, 3:] / np.linalg.norm(obj[:, 3:], axis=1, keepdims=True)
    q_hand = hand[:, 3:] / np.linalg.norm(hand[:, 3:], axis=1, keepdims=True)
    inv = q_obj * np.array([-1, -1, -1, 1.0])
    pos = rotate(inv, hand[:, :3] - obj[:, :3])
    q = qmul(inv, q_hand)
    q *= np.where(q[:, 3:] < 0, -1.0, 1.0)  # q and -q are one orientation
    return np.concatenate([pos, q], axis=1)


def approach_angle(hand: np.ndarray) -> np.ndarray:
    """Angle (rad) between the palm's approach axis (its z) and gravity (world -z)."""
    q = hand[:, 3:] / np.linalg.norm(hand[:, 3:], axis=1, keepdims=True)
    z = rotate(q, np.tile([0.0, 0.0, 1.0], (len(q), 1)))
    return np.arccos(np.clip(-z[:, 2], -1, 1))


class PoseFeatures(TransformerMixin, BaseEstimator):
    """``(n, 8)``: object-relative hand position (3), quaternion (4) and approach angle (1), final frame."""

    def fit(self, X, y=None):
        return self

    def modalities(self) -> set[str]:
        return {"pose"}

    def transform(self, X):
        if not hasattr(X, "memoised"):  # any object with final_frames() works, uncached
            return self._transform(X)
        return X.memoised(("pose",), self._transform, needs={"pose"})

    @staticmethod
    def _transform(X):
        frames = X.final_frames([schema.WRIST_POSE, schema.OBJECT_POSE])
        hand, obj = frames[schema.WRIST_POSE].astype(float), frames[schema.OBJECT_POSE].astype(float)
        return np.concatenate([relative_pose(hand, obj), approach_angle(hand)[:, None]], axis=1)
