"""Protocols: how a task's splits are drawn. One frozen dataclass per kind, registered by name.

A task file names its protocol as a table, ``protocol = {kind = "rdcv", repeats = 100, outer = 5,
inner = 5}``; :func:`protocol_from_dict` finds the class registered for ``kind`` and refuses a key
the class does not have. Each protocol yields its *units* (repeat, fold, training and test
positions, tag) for the task's targets; :func:`graspbench.harness.splits.draw_splits` stores them.
A new kind is a new class with :func:`register_protocol`; a name registered twice is an error.

Folds are stratified by label and, where a protocol names ``group_by``, grouped (no group on both
sides of a split); scikit-learn's splitters draw them. Every protocol may choose hyperparameters
on ``inner`` folds of its training part (0: no inner loop).

Examples
--------
>>> p = protocol_from_dict({"kind": "rdcv", "repeats": 2, "outer": 5, "inner": 3})
>>> p, p.repeats_total
(RepeatedDoubleCV(inner=3, group_by=None, repeats=2, outer=5), 2)
>>> protocol_from_dict({"kind": "rdcv", "folds": 3})
Traceback (most recent call last):
...
graspbench.errors.TaskError: protocol rdcv: unknown key 'folds' (it takes inner, group_by, repeats, outer)
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import asdict, dataclass, field, fields
from typing import ClassVar

import numpy as np
from sklearn.model_selection import LeaveOneGroupOut as _LOGO
from sklearn.model_selection import StratifiedGroupKFold, StratifiedKFold, StratifiedShuffleSplit

from graspbench.errors import DatasetError, TaskError

PROTOCOLS: dict[str, type[Protocol]] = {}
# Keys of the protocol tables of graspbench before protocols were typed (they now live on the task
# or the predictor's card); a stored split file may still carry them.
LEGACY_KEYS = frozenset({"repeats_for", "partial_modalities", "train_sensor", "test_sensors"})

Unit = tuple[int, int, np.ndarray, np.ndarray, str]  # repeat, fold, train positions, test positions, tag


def register_protocol(kind: str):
    """Class decorator: make a :class:`Protocol` subclass the one named ``kind`` in task files."""

    def decorate(cls):
        if kind in PROTOCOLS:
            raise TaskError(
                f"protocol kind {kind!r} is registered twice ({PROTOCOLS[kind].__qualname__} and {cls.__qualname__})"
            )
        cls.kind = kind
        PROTOCOLS[kind] = cls
        return cls

    return decorate


@dataclass(frozen=True)
class Protocol:
    """Base of every protocol: the inner folds that choose hyperparameters inside each training part."""

    kind: ClassVar[str] = ""
    inner: int = 0
    group_by: str | None = None  # an episode field: no value of it on both sides of any split

    @property
    def repeats_total(self) -> int | None:
        """How many repeats the protocol draws (None: one pass over fixed groups, nothing to choose)."""
        return getattr(self, "repeats", None)

    def units(self, y: np.ndarray, groups: np.ndarray | None, masks: dict | None, seed: int) -> Iterator[Unit]:
        """The units for targets ``y``; ``groups`` the codes of ``group_by`` per episode (or None),
        ``masks`` the ``"train"``/``"test"`` rows of a transfer."""
        raise NotImplementedError

    def to_dict(self) -> dict:
        """The protocol as a task file's table (``kind`` first; ``group_by`` only when set)."""
        d = {"kind": self.kind, **asdict(self)}
        if d.get("group_by") is None:
            d.pop("group_by")
        for k, v in d.items():
            if isinstance(v, tuple):
                d[k] = list(v)
        return d


def protocol_from_dict(d: dict | Protocol, *, source: str = "protocol", legacy: bool = False) -> Protocol:
    """The protocol a task file's table describes; ``legacy`` drops the keys of untyped protocols."""
    if isinstance(d, Protocol):
        return d
    if not isinstance(d, dict) or "kind" not in d:
        raise TaskError(f"{source}: a protocol is a table with a 'kind' ({', '.join(PROTOCOLS)})")
    kind = d["kind"]
    cls = PROTOCOLS.get(kind)
    if cls is None:
        raise TaskError(f"{source}: unknown protocol kind {kind!r}; known: {', '.join(PROTOCOLS)}")
    names = [f.name for f in fields(cls)]
    values = {k: v for k, v in d.items() if k != "kind" and not (legacy and k in LEGACY_KEYS)}
    unknown = [k for k in values if k not in names]
    if unknown:
        where = "" if source == "protocol" else f"{source}: "
        raise TaskError(f"{where}protocol {kind}: unknown key {unknown[0]!r} (it takes {', '.join(names)})")
    try:
        return cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in values.items()})
    except (TypeError, ValueError) as exc:
        raise TaskError(f"{source}: protocol {kind}: {exc}") from None


def _codes(groups) -> np.ndarray | None:
    return None if groups is None else np.unique(np.asarray(groups).astype(str), return_inverse=True)[1]


def assign_folds(y: np.ndarray, groups: np.ndarray | None, k: int, seed: int, what: str) -> np.ndarray:
    """Fold number per position: stratified, grouped when ``groups`` is given."""
    n_groups = len(np.unique(groups)) if groups is not None else len(y)
    k = min(k, n_groups, np.bincount(y, minlength=2).min() if groups is None else n_groups)
    if k < 2:
        raise DatasetError(f"{what}: too few episodes (or groups) of each class for 2 folds")
    splitter = (
        StratifiedKFold(k, shuffle=True, random_state=seed)
        if groups is None
        else StratifiedGroupKFold(k, shuffle=True, random_state=seed)
    )
    out = np.empty(len(y), dtype=np.int8)
    for f, (_, test) in enumerate(splitter.split(np.zeros(len(y)), y, groups)):
        out[test] = f
    return out


@register_protocol("rdcv")
@dataclass(frozen=True)
class RepeatedDoubleCV(Protocol):
    """Repeated double cross-validation (Filzmoser et al. 2009, thesis 4.3.2): ``repeats`` x ``outer``
    stratified folds, each training part with ``inner`` folds for the hyperparameters."""

    inner: int = 5
    repeats: int = 100
    outer: int = 5

    def units(self, y, groups, masks, seed):
        idx = np.arange(len(y))
        codes = _codes(groups)
        for r in range(self.repeats):
            folds = assign_folds(y, codes, self.outer, seed + r, f"outer folds of repeat {r}")
            for f in range(folds.max() + 1):
                yield r, f, idx[folds != f], idx[folds == f], ""


@register_protocol("kfold")
@dataclass(frozen=True)
class KFold(Protocol):
    """One stratified ``folds``-fold cross-validation."""

    folds: int = 10

    @property
    def repeats_total(self) -> int:
        return 1

    def units(self, y, groups, masks, seed):
        idx = np.arange(len(y))
        folds = assign_folds(y, _codes(groups), self.folds, seed, "outer folds of repeat 0")
        for f in range(folds.max() + 1):
            yield 0, f, idx[folds != f], idx[folds == f], ""


@register_protocol("holdout")
@dataclass(frozen=True)
class Holdout(Protocol):
    """``repeats`` stratified random hold-outs of ``test_size`` (thesis chapter 5: 50 of 20 %)."""

    repeats: int = 50
    test_size: float = 0.2

    def units(self, y, groups, masks, seed):
        idx = np.arange(len(y))
        for r in range(self.repeats):
            train, test = next(StratifiedShuffleSplit(1, test_size=self.test_size, random_state=seed + r).split(idx, y))
            yield r, 0, train, test, ""


@register_protocol("logo")
@dataclass(frozen=True)
class LeaveOneGroupOut(Protocol):
    """Leave one value of episode field ``group_by`` out per fold (unknown objects); the inner
    folds are grouped by the same field."""

    group_by: str | None = "object_class"

    @property
    def repeats_total(self) -> None:
        return None

    def units(self, y, groups, masks, seed):
        if groups is None:
            raise TaskError("protocol logo needs group_by")
        names, codes = np.unique(np.asarray(groups).astype(str), return_inverse=True)
        idx = np.arange(len(y))
        for f, (train, test) in enumerate(_LOGO().split(idx, y, codes)):
            yield 0, f, train, test, str(names[codes[test[0]]])


@register_protocol("transfer")
@dataclass(frozen=True)
class Transfer(Protocol):
    """Train on the episodes matching ``train``, test on those matching ``test`` (episode-field criteria)."""

    train: dict = field(default_factory=dict)
    test: dict = field(default_factory=dict)

    @property
    def repeats_total(self) -> None:
        return None

    def units(self, y, groups, masks, seed):
        if masks is None:
            raise TaskError("protocol transfer needs train and test selections")
        idx = np.arange(len(y))
        yield 0, 0, idx[masks["train"]], idx[masks["test"]], ""


@register_protocol("learning_curve")
@dataclass(frozen=True)
class LearningCurve(Protocol):
    """``repeats`` hold-outs of ``test_size``; from each training part, training sets of
    ``sizes_per_class`` episodes per class (a size the training part cannot fill is not drawn)."""

    sizes_per_class: tuple[int, ...] = (50, 100, 150, 200)
    repeats: int = 20
    test_size: float = 0.2

    def units(self, y, groups, masks, seed):
        idx = np.arange(len(y))
        rng = np.random.default_rng(seed)
        drawn = 0
        for r in range(self.repeats):
            train, test = next(StratifiedShuffleSplit(1, test_size=self.test_size, random_state=seed + r).split(idx, y))
            perm = rng.permutation(train)
            for size in self.sizes_per_class:
                chosen = np.concatenate([perm[y[perm] == c][: int(size)] for c in (0, 1)])
                if min((y[chosen] == c).sum() for c in (0, 1)) < int(size):
                    continue
                drawn += 1
                yield r, 0, np.sort(chosen), test, str(size)
        if not drawn:
            raise DatasetError(
                f"learning curve: no training size in {list(self.sizes_per_class)} fits "
                f"{np.bincount(y, minlength=2).tolist()} episodes per class"
            )
