"""Tactile image moments (thesis eq. 3.5 and 4.2.1).

Texel coordinates are indices: x runs along the columns (across the pad), y along the rows, as in
"the horizontal and vertical position on the tactile patch".

Examples
--------
>>> import numpy as np
>>> img = np.zeros((1, 3, 3)); img[0, 1, 2] = 2.0
>>> raw_moments(img).round(3).tolist()  # m00, m01, m10, m11, m20, m02
[[2.0, 2.0, 4.0, 4.0, 8.0, 2.0]]
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin

from graspbench import schema


def _grids(shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    rows, cols = shape
    y, x = np.mgrid[0:rows, 0:cols]
    return x.astype(float), y.astype(float)


def raw_moments(images: np.ndarray) -> np.ndarray:
    """``(n, 6)`` moments m00, m01, m10, m11, m20, m02 of ``(n, rows, cols)`` pressure images."""
    x, y = _grids(images.shape[1:])
    f = images.reshape(len(images), -1).astype(float)
    basis = np.stack([np.ones_like(x), y, x, x * y, x**2, y**2]).reshape(6, -1)  # m_pq = sum x^p y^q f
    return f @ basis.T


def central_moments(images: np.ndarray) -> np.ndarray:
    """``(n, 5)``: (cx, cy, mu20/m00, mu02/m00, mu11/m00); a pad without pressure reads its centre and 0."""
    m00, m01, m10, m11, m20, m02 = raw_moments(images).T
    rows, cols = images.shape[1:]
    safe = np.where(m00 > 0, m00, 1.0)
    # The thesis writes (cx, cy) = (m01/m00, m10/m00); with x along the columns that pair is (y, x),
    # so cx is returned as the column centroid and cy as the row centroid, which is what it means.
    cx = np.where(m00 > 0, m10 / safe, (cols - 1) / 2)
    cy = np.where(m00 > 0, m01 / safe, (rows - 1) / 2)
    mu20 = np.where(m00 > 0, m20 / safe - cx**2, 0.0)
    mu02 = np.where(m00 > 0, m02 / safe - cy**2, 0.0)
    mu11 = np.where(m00 > 0, m11 / safe - cx * cy, 0.0)
    return np.stack([cx, cy, mu20, mu02, mu11], axis=1)


class MomentFeatures(TransformerMixin, BaseEstimator):
    """Per-pad moments with the joint angles, from a :class:`~graspbench.dataset.GraspDataset`.

    Parameters
    ----------
    representation : {"raw", "central"}
        6 raw moments per pad (chapter 3: 36 + 7 joints = 43 values) or the 5 normalised central
        moments per pad (chapter 4).
    joints : bool
        Append the joint angles of ``observation.state``.
    frames : {"final", "sequence"}
        ``"final"`` gives an ``(n_episodes, d)`` array; ``"sequence"`` a list of ``(T_i, d)`` arrays.
    """

    def __init__(self, representation="raw", joints=True, frames="final"):
        self.representation = representation
        self.joints = joints
        self.frames = frames

    def fit(self, X, y=None):
        return self

    def modalities(self) -> set[str]:
        return {"tactile"} | ({"joints"} if self.joints else set()) | ({"sequence"} if self.frames == "sequence" else set())

    def _per_frame(self, tactile: dict[str, np.ndarray], state: np.ndarray | None) -> np.ndarray:
        fn = raw_moments if self.representation == "raw" else central_moments
        if self.representation not in ("raw", "central"):
            raise ValueError(f"representation {self.representation!r}: expected 'raw' or 'central'")
        parts = [fn(images) for images in tactile.values()]
        if state is not None:
            parts.append(state.astype(float))
        return np.concatenate(parts, axis=1)

    def transform(self, X):
        keys = [schema.tactile_key(p) for p in X.hand.pad_names]
        if self.frames == "final":
            values = X.final_frames(keys + ([schema.STATE] if self.joints else []))
            state = values.pop(schema.STATE) if self.joints else None
            return self._per_frame(values, state)
        if self.frames != "sequence":
            raise ValueError(f"frames {self.frames!r}: expected 'final' or 'sequence'")
        seqs = {k: X.sequence(k) for k in keys}
        state = X.sequence(schema.STATE) if self.joints else None
        flat = self._per_frame({k: s.values for k, s in seqs.items()}, state.values if state is not None else None)
        offsets = next(iter(seqs.values())).offsets
        return [flat[offsets[i]:offsets[i + 1]] for i in range(len(offsets) - 1)]
