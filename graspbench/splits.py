"""The splits a protocol draws: generated once from a seed, stored, and served to every predictor.

A split set is a table of *units*. Unit ``u`` has a repeat number, a fold number, a tag (the
training size of a learning curve, or ""), and two rows over the task's episodes:

- ``outer[u, i]``: 0 = training episode, 1 = test episode, -1 = not used by this unit;
- ``inner[u, i]``: the inner-selection fold of training episode ``i`` (-1 outside the training set).

The outer loop scores a predictor fitted on the training episodes; the inner folds choose its
hyperparameters from those training episodes alone (Filzmoser et al. 2009, thesis 4.3.2).
Folds are stratified by label and, where a protocol names ``group_by``, grouped (no group
appears on both sides of a split): scikit-learn's splitters draw them.

Protocols (``kind``): ``rdcv`` (repeated double cross-validation: ``repeats`` x ``outer`` folds, each
with ``inner`` folds), ``kfold`` (one repeat), ``holdout`` (``repeats`` random ``test_size`` hold-outs),
``logo`` (leave one ``group_by`` value out), ``transfer`` (train on episodes matching ``train``,
test on those matching ``test``), ``learning_curve`` (``repeats`` hold-outs, training sets of
``sizes_per_class`` per class drawn from the training part).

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
from sklearn.model_selection import (LeaveOneGroupOut, StratifiedGroupKFold, StratifiedKFold,
                                     StratifiedShuffleSplit)

from graspbench.errors import DatasetError

PROTOCOL_KINDS = ("rdcv", "kfold", "holdout", "logo", "transfer", "learning_curve")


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
        np.savez_compressed(tmp, episode_index=self.episode_index, repeat=self.repeat, fold=self.fold,
                            tag=self.tag.astype(str), outer=self.outer, inner=self.inner,
                            meta=np.array(json.dumps(self.meta, sort_keys=True)))
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> Splits:
        try:
            with np.load(path, allow_pickle=False) as z:
                return cls(z["episode_index"], z["repeat"], z["fold"], z["tag"], z["outer"], z["inner"],
                           json.loads(str(z["meta"])))
        except (OSError, ValueError, KeyError) as exc:
            raise DatasetError(f"{path}: unreadable split file ({exc})") from None


def _stratified(k: int, groups: np.ndarray | None, seed: int):
    if groups is None:
        return StratifiedKFold(k, shuffle=True, random_state=seed)
    return StratifiedGroupKFold(k, shuffle=True, random_state=seed)


def _assign_folds(y, groups, k, seed, what: str) -> np.ndarray:
    """Fold number per position: stratified, grouped when ``groups`` is given."""
    n_groups = len(np.unique(groups)) if groups is not None else len(y)
    k = min(k, n_groups, np.bincount(y, minlength=2).min() if groups is None else n_groups)
    if k < 2:
        raise DatasetError(f"{what}: too few episodes (or groups) of each class for 2 folds")
    out = np.empty(len(y), dtype=np.int8)
    for f, (_, test) in enumerate(_stratified(k, groups, seed).split(np.zeros(len(y)), y, groups)):
        out[test] = f
    return out


class _Builder:
    def __init__(self, y, groups, inner_k, seed, inner_groups):
        self.y, self.groups, self.inner_k, self.seed, self.inner_groups = y, groups, inner_k, seed, inner_groups
        self.rows: list[tuple[int, int, str, np.ndarray, np.ndarray]] = []

    def add(self, repeat: int, fold: int, train: np.ndarray, test: np.ndarray, tag: str = "") -> None:
        n = len(self.y)
        outer = np.full(n, -1, np.int8)
        outer[train], outer[test] = 0, 1
        inner = np.full(n, -1, np.int8)
        if self.inner_k:
            g = self.inner_groups[train] if self.inner_groups is not None else None
            seed = self.seed + 7919 * (len(self.rows) + 1)  # its own stream per unit, fixed by the task seed
            inner[train] = _assign_folds(self.y[train], g, self.inner_k, seed, f"inner folds of repeat {repeat} fold {fold}")
        self.rows.append((repeat, fold, tag, outer, inner))


def draw_splits(protocol: dict, y: np.ndarray, *, groups: dict[str, np.ndarray], seed: int,
                masks: dict[str, np.ndarray] | None = None, episode_index: np.ndarray | None = None) -> Splits:
    """Draw the units of ``protocol`` for labels ``y``.

    ``groups`` maps an episode field name to its per-episode values (for ``group_by``);
    ``masks`` maps ``"train"``/``"test"`` to boolean rows (for ``transfer``).
    """
    kind = protocol.get("kind")
    if kind not in PROTOCOL_KINDS:
        raise ValueError(f"protocol kind {kind!r}: expected one of {', '.join(PROTOCOL_KINDS)}")
    y = np.asarray(y, dtype=np.int64)
    group_by = protocol.get("group_by")
    g = None
    if group_by:
        if group_by not in groups:
            raise KeyError(f"protocol group_by {group_by!r}: no such episode field")
        g = np.unique(np.asarray(groups[group_by]).astype(str), return_inverse=True)[1]
    b = _Builder(y, g, int(protocol.get("inner", 0)), seed, g)
    idx = np.arange(len(y))
    rng = np.random.default_rng(seed)
    if kind in ("rdcv", "kfold"):
        repeats = int(protocol.get("repeats", 100)) if kind == "rdcv" else 1
        k = int(protocol.get("outer" if kind == "rdcv" else "folds", 5 if kind == "rdcv" else 10))
        for r in range(repeats):
            folds = _assign_folds(y, g, k, seed + r, f"outer folds of repeat {r}")
            for f in range(folds.max() + 1):
                b.add(r, f, idx[folds != f], idx[folds == f])
    elif kind == "holdout":
        frac = float(protocol.get("test_size", 0.2))
        for r in range(int(protocol.get("repeats", 50))):
            train, test = next(StratifiedShuffleSplit(1, test_size=frac, random_state=seed + r).split(idx, y))
            b.add(r, 0, train, test)
    elif kind == "logo":
        if g is None:
            raise ValueError("protocol logo needs group_by")
        for f, (train, test) in enumerate(LeaveOneGroupOut().split(idx, y, g)):
            b.add(0, f, train, test, tag=str(np.unique(np.asarray(groups[group_by]).astype(str))[g[test[0]]]))
    elif kind == "transfer":
        if masks is None:
            raise ValueError("protocol transfer needs train and test selections")
        b.add(0, 0, idx[masks["train"]], idx[masks["test"]])
    elif kind == "learning_curve":
        frac = float(protocol.get("test_size", 0.2))
        for r in range(int(protocol.get("repeats", 20))):
            train, test = next(StratifiedShuffleSplit(1, test_size=frac, random_state=seed + r).split(idx, y))
            perm = rng.permutation(train)
            for size in protocol.get("sizes_per_class", (50, 100, 150, 200)):
                chosen = np.concatenate([perm[y[perm] == c][: int(size)] for c in (0, 1)])
                if min((y[chosen] == c).sum() for c in (0, 1)) < int(size):
                    continue  # fewer than `size` of a class in the training part: that size is not drawn
                b.add(r, 0, np.sort(chosen), test, tag=str(size))
        if not b.rows:
            raise DatasetError(f"learning curve: no training size in {protocol.get('sizes_per_class')} fits "
                               f"{np.bincount(y, minlength=2).tolist()} episodes per class")
    repeat, fold, tag, outer, inner = zip(*b.rows)
    return Splits(np.arange(len(y)) if episode_index is None else np.asarray(episode_index), np.array(repeat),
                  np.array(fold), np.array(tag, dtype=str), np.stack(outer), np.stack(inner),
                  {"protocol": protocol, "seed": seed})
