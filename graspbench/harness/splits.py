"""The splits a protocol draws: generated once from a seed, stored, and served to every predictor.

A split set is a table of *units*. Unit ``u`` has a repeat number, a fold number, a tag (the
training size of a learning curve, or ""), and two rows over the task's episodes:

- ``outer[u, i]``: 0 = training episode, 1 = test episode, -1 = not used by this unit;
- ``inner[u, i]``: the inner-selection fold of training episode ``i`` (-1 outside the training set).

The outer loop scores a predictor fitted on the training episodes; the inner folds choose its
hyperparameters from those training episodes alone (Filzmoser et al. 2009, thesis 4.3.2).
Folds are stratified by label and, where a protocol names ``group_by``, grouped (no group
appears on both sides of a split): scikit-learn's splitters draw them.

The protocols (:mod:`graspbench.harness.protocols`) say how units are drawn; this module stores them.

Examples
--------
>>> import numpy as np
>>> y = np.array([0, 1] * 10)
>>> s = draw_splits({"kind": "rdcv", "repeats": 2, "outer": 5, "inner": 3}, y, groups={}, seed=0)
>>> s.outer.shape, sorted(set(s.inner[0].tolist()) - {-1})
((10, 20), [0, 1, 2])
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspbench.errors import DatasetError
from graspbench.harness.protocols import Protocol, assign_folds, protocol_from_dict


@dataclass
class Splits:
    """The stored splits of one task on one dataset (see the module docstring)."""

    episode_index: np.ndarray  # (n,) dataset episode indices, the column order of outer/inner
    repeat: np.ndarray  # (U,)
    fold: np.ndarray  # (U,)
    tag: np.ndarray  # (U,) str
    outer: np.ndarray  # (U, n) int8
    inner: np.ndarray  # (U, n) int8
    meta: dict

    def __len__(self) -> int:
        return len(self.repeat)

    def train(self, u: int) -> np.ndarray:
        return np.flatnonzero(self.outer[u] == 0)

    def test(self, u: int) -> np.ndarray:
        return np.flatnonzero(self.outer[u] == 1)

    def inner_folds(self, u: int) -> list[tuple[np.ndarray, np.ndarray]]:
        """Inner (train, test) pairs as positions *within* ``train(u)``, as GridSearchCV's ``cv`` takes them."""
        fold_of = self.inner[u][self.train(u)]
        return [(np.flatnonzero(fold_of != k), np.flatnonzero(fold_of == k)) for k in np.unique(fold_of[fold_of >= 0])]

    def test_fraction(self) -> float:
        """Mean n_test / (n_train + n_test) of the units (the corrected t-test's ratio)."""
        used = (self.outer >= 0).sum(1)
        return float(np.mean((self.outer == 1).sum(1) / used))

    def digest(self) -> str:
        h = hashlib.sha256()
        for a in (self.episode_index, self.outer, self.inner):
            h.update(np.ascontiguousarray(a).tobytes())
        return h.hexdigest()[:16]

    # --- storage --------------------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".partial.npz")
        np.savez_compressed(
            tmp,
            episode_index=self.episode_index,
            repeat=self.repeat,
            fold=self.fold,
            tag=self.tag.astype(str),
            outer=self.outer,
            inner=self.inner,
            meta=np.array(json.dumps(self.meta, sort_keys=True)),
        )
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> Splits:
        try:
            with np.load(path, allow_pickle=False) as z:
                return cls(
                    z["episode_index"],
                    z["repeat"],
                    z["fold"],
                    z["tag"],
                    z["outer"],
                    z["inner"],
                    json.loads(str(z["meta"])),
                )
        except (OSError, ValueError, KeyError) as exc:
            raise DatasetError(f"{path}: unreadable split file ({exc})") from None


class _Builder:
    def __init__(self, y, inner_k, seed, inner_groups):
        self.y, self.inner_k, self.seed, self.inner_groups = y, inner_k, seed, inner_groups
        self.rows: list[tuple[int, int, str, np.ndarray, np.ndarray]] = []

    def add(self, repeat: int, fold: int, train: np.ndarray, test: np.ndarray, tag: str = "") -> None:
        n = len(self.y)
        outer = np.full(n, -1, np.int8)
        outer[train], outer[test] = 0, 1
        inner = np.full(n, -1, np.int8)
        if self.inner_k:
            g = self.inner_groups[train] if self.inner_groups is not None else None
            seed = self.seed + 7919 * (len(self.rows) + 1)  # its own stream per unit, fixed by the task seed
            inner[train] = assign_folds(
                self.y[train], g, self.inner_k, seed, f"inner folds of repeat {repeat} fold {fold}"
            )
        self.rows.append((repeat, fold, tag, outer, inner))


def draw_splits(
    protocol: Protocol | dict,
    y: np.ndarray,
    *,
    groups: dict[str, np.ndarray],
    seed: int,
    masks: dict[str, np.ndarray] | None = None,
    episode_index: np.ndarray | None = None,
) -> Splits:
    """Draw the units of ``protocol`` for labels ``y``.

    Parameters
    ----------
    protocol : Protocol or dict
        The protocol (a task file's table is turned into one by
        :func:`~graspbench.harness.protocols.protocol_from_dict`).
    y : ndarray
        The targets, 1 or 0 per episode.
    groups : dict
        Maps an episode field name to its per-episode values (for ``group_by``).
    seed : int
        The task's seed: the same seed draws the same splits.
    masks : dict, optional
        Maps ``"train"``/``"test"`` to boolean rows (for ``transfer``).
    episode_index : ndarray, optional
        The dataset episode indices of ``y``'s positions (stored with the splits).

    Returns
    -------
    Splits
        The units, with the protocol and seed in ``meta``.
    """
    protocol = protocol_from_dict(protocol)
    y = np.asarray(y, dtype=np.int64)
    values = None
    if protocol.group_by:
        if protocol.group_by not in groups:
            raise KeyError(f"protocol group_by {protocol.group_by!r}: no such episode field")
        values = np.asarray(groups[protocol.group_by]).astype(str)
    codes = None if values is None else np.unique(values, return_inverse=True)[1]
    b = _Builder(y, int(protocol.inner), seed, codes)
    for repeat, fold, train, test, tag in protocol.units(y, values, masks, seed):
        b.add(repeat, fold, train, test, tag)
    repeat, fold, tag, outer, inner = zip(*b.rows)
    return Splits(
        np.arange(len(y)) if episode_index is None else np.asarray(episode_index),
        np.array(repeat),
        np.array(fold),
        np.array(tag, dtype=str),
        np.stack(outer),
        np.stack(inner),
        {"protocol": protocol.to_dict(), "seed": seed},
    )
