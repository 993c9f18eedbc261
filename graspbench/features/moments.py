"""Tactile image moments (thesis eq. 3.5 and 4.2.1).

Texel coordinates are indices: x runs along the columns (across the pad), y along the rows, as in
"the horizontal and vertical position on the tactile patch". ``units="metric"`` (not the thesis'
choice) puts them in millimetres from the pad centre and weighs pressure by texel area, so m00 is
the pad's force in newtons: features that mean the same on pads of another pitch (the
sensor-shift track compares both).

Examples
--------
>>> import numpy as np
>>> img = np.zeros((1, 3, 3)); img[0, 1, 2] = 2.0
>>> raw_moments(img).round(3).tolist()  # m00, m01, m10, m11, m20, m02
[[2.0, 2.0, 4.0, 4.0, 8.0, 2.0]]
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin

from graspbench.data import schema


@lru_cache(maxsize=16)
def _basis(shape: tuple[int, int]) -> np.ndarray:
    """``(rows*cols, 6)``: x^p y^q per texel for the six moments (built once per pad shape)."""
    rows, cols = shape
    y, x = np.mgrid[0:rows, 0:cols].astype(float)
    return np.stack([np.ones_like(x), y, x, x * y, x**2, y**2]).reshape(6, -1).T


@lru_cache(maxsize=16)
def _metric_basis(shape: tuple[int, int], pitch_m: float) -> np.ndarray:
    """:func:`_basis` in millimetres from the pad centre, each texel weighted by its area (m^2 x 1000: kPa -> N)."""
    rows, cols = shape
    y, x = np.mgrid[0:rows, 0:cols].astype(float)
    x, y = (x - (cols - 1) / 2) * pitch_m * 1000, (y - (rows - 1) / 2) * pitch_m * 1000
    return np.stack([np.ones_like(x), y, x, x * y, x**2, y**2]).reshape(6, -1).T * pitch_m**2 * 1000


def raw_moments(images: np.ndarray, pitch_m: float | None = None) -> np.ndarray:
    """``(n, 6)`` moments m00, m01, m10, m11, m20, m02 of ``(n, rows, cols)`` pressure images.

    With ``pitch_m``, in metric units (newtons, millimetres from the pad centre) instead of texels.
    """
    basis = _basis(tuple(images.shape[1:])) if pitch_m is None else _metric_basis(tuple(images.shape[1:]), pitch_m)
    return images.reshape(len(images), -1).astype(float) @ basis


def central_moments(images: np.ndarray, pitch_m: float | None = None) -> np.ndarray:
    """``(n, 5)``: (cx, cy, mu20/m00, mu02/m00, mu11/m00); a pad without pressure reads its centre and 0."""
    m = raw_moments(images, pitch_m)
    rows, cols = images.shape[1:]
    centre = ((cols - 1) / 2, (rows - 1) / 2) if pitch_m is None else (0.0, 0.0)
    empty = m[:, 0] <= 0
    inv = 1.0 / np.where(empty, 1.0, m[:, 0])
    # The thesis writes (cx, cy) = (m01/m00, m10/m00) with its own axis naming; here cx is the
    # centroid across the columns (x) and cy along the rows (y).
    cx, cy = m[:, 2] * inv, m[:, 1] * inv
    out = np.column_stack([cx, cy, m[:, 4] * inv - cx * cx, m[:, 5] * inv - cy * cy, m[:, 3] * inv - cx * cy])
    if empty.any():
        out[empty] = (*centre, 0.0, 0.0, 0.0)
    return out


class MomentFeatures(TransformerMixin, BaseEstimator):
    """Per-pad moments with the joint angles, from a :class:`~graspbench.data.dataset.GraspDataset`.

    Parameters
    ----------
    representation : {"raw", "central"}
        6 raw moments per pad (chapter 3: 36 + 7 joints = 43 values) or the 5 normalised central
        moments per pad (chapter 4).
    joints : bool
        Append the joint angles of ``observation.state``.
    frames : {"final", "sequence"}
        ``"final"`` gives an ``(n_episodes, d)`` array; ``"sequence"`` a list of ``(T_i, d)`` arrays.
    units : {"texel", "metric"}
        Texel indices and summed kPa (the thesis), or millimetres and newtons (pitch-independent).
    """

    def __init__(self, representation="raw", joints=True, frames="final", units="texel"):
        self.representation = representation
        self.joints = joints
        self.frames = frames
        self.units = units

    def fit(self, X, y=None):
        return self

    def modalities(self) -> set[str]:
        return (
            {"tactile"}
            | ({"joints"} if self.joints else set())
            | ({"sequence"} if self.frames == "sequence" else set())
        )

    def _per_frame(self, tactile: dict[str, np.ndarray], state: np.ndarray | None, pitches) -> np.ndarray:
        fn = raw_moments if self.representation == "raw" else central_moments
        if self.representation not in ("raw", "central"):
            raise ValueError(f"representation {self.representation!r}: expected 'raw' or 'central'")
        if self.units not in ("texel", "metric"):
            raise ValueError(f"units {self.units!r}: expected 'texel' or 'metric'")
        parts = [
            fn(images, pitch if self.units == "metric" else None) for images, pitch in zip(tactile.values(), pitches)
        ]
        if state is not None:
            parts.append(state.astype(float))
        return np.concatenate(parts, axis=1)

    def transform(self, X):
        keys = [schema.tactile_key(p) for p in X.hand.pad_names]
        if self.frames == "final" and hasattr(X, "memoised"):  # duck-typed views are computed uncached
            needs = {"tactile"} | ({"joints"} if self.joints else set())
            return X.memoised(("moments", self.representation, self.joints, self.units), self._final, needs=needs)
        return self._transform(X, keys)

    def _final(self, X):
        return self._transform(X, [schema.tactile_key(p) for p in X.hand.pad_names])

    def _transform(self, X, keys):
        if self.frames == "final":
            values = X.final_frames(keys + ([schema.STATE] if self.joints else []))
            state = values.pop(schema.STATE) if self.joints else None
            return self._per_frame(values, state, [p.pitch_m for p in X.hand.pads])
        if self.frames != "sequence":
            raise ValueError(f"frames {self.frames!r}: expected 'final' or 'sequence'")
        seqs = {k: X.sequence(k) for k in keys}
        state = X.sequence(schema.STATE) if self.joints else None
        flat = self._per_frame(
            {k: s.values for k, s in seqs.items()},
            state.values if state is not None else None,
            [p.pitch_m for p in X.hand.pads],
        )
        offsets = next(iter(seqs.values())).offsets
        return [flat[offsets[i] : offsets[i + 1]] for i in range(len(offsets) - 1)]
