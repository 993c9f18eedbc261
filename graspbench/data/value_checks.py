"""Value checks shared by the writer (refuse bad frames) and the validator (find them on disk).

Each check takes a whole column block (``(n_rows, ...)`` array) and returns ``(bad_rows, problem)``
— a boolean mask over rows and a short description — or None, so validation stays columnar and
can still name the first offending episode.
"""

from __future__ import annotations

import numpy as np

from graspbench.data import schema

Finding = tuple[np.ndarray, str] | None


def _rows(mask: np.ndarray) -> np.ndarray:
    return mask.reshape(len(mask), -1).any(axis=1) if mask.ndim > 1 else mask


def check_reading(key: str, values: np.ndarray) -> Finding:
    """Problems of a block of per-frame readings of feature ``key``."""
    values = np.asarray(values)
    if values.dtype.kind == "f":
        nan = np.isnan(values)
        if nan.any():
            return _rows(nan), "NaN reading"
        inf = np.isinf(values)
        if inf.any():
            return _rows(inf), "infinite reading"
    if key.startswith(schema.TACTILE_PREFIX):
        negative = values < 0
        if negative.any():
            return _rows(negative), f"negative pressure ({float(values.min()):.3g} kPa)"
    return None


def check_episode_value(f: schema.EpisodeField, values: np.ndarray) -> Finding:
    """Problems of a block of values of episode field ``f``."""
    values = np.asarray(values)
    if f.choices is not None:
        bad = ~np.isin(values.astype(str), f.choices)
        if bad.any():
            return bad, f"unknown value {str(values[bad][0])!r} (expected one of {', '.join(f.choices)})"
    if f.name == "level":
        bad = (values < 1) | (values > 3)
        if bad.any():
            return bad, f"level {int(values[bad][0])} outside 1-3"
    if f.name == "task_labels":
        bad = ~np.isin(values, (-1, 0, 1))
        if bad.any():
            return _rows(bad), "task labels must be -1, 0 or 1"
    if f.name in ("object_scale", "preshape", "approach"):
        bad = ~np.isfinite(values)
        if bad.any():
            return _rows(bad), "NaN or infinite value"
    return None
