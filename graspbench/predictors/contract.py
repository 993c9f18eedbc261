"""The predictor contract: a scikit-learn classifier over grasp episodes, with a metadata card.

A predictor is a class following scikit-learn's estimator API:

- ``__init__`` only stores its keyword arguments (``clone`` and ``set_params`` rely on it);
- ``fit(X, y)`` returns ``self``; ``X`` is a :class:`~graspbench.data.dataset.GraspDataset` view, ``y``
  its labels (1 = stable, 0 = unstable); fitted attributes end in ``_``, ``classes_`` among them;
- ``predict_proba(X)`` returns one row per episode, columns in the order of ``classes_``;
- a class attribute ``card`` (a :class:`PredictorCard`) says what it is, which modalities it
  reads, which optional methods it offers (``capabilities``: see :data:`CAPABILITIES`) and how
  many repeats of a protocol it is scored on by default (``budget``).

:func:`graspbench.check_predictor` runs the contract on a small dataset and names what fails.

Examples
--------
>>> from sklearn.base import BaseEstimator, ClassifierMixin
>>> from sklearn.linear_model import LogisticRegression
>>> class TotalPressure(ClassifierMixin, BaseEstimator):
...     card = PredictorCard(name="total-pressure", version="1", modalities=("tactile",))
...     def __init__(self, class_weight=None):
...         self.class_weight = class_weight
...     def _features(self, X):
...         return np.stack([v.sum(axis=(1, 2)) for v in X.tactile().values()], axis=1)
...     def fit(self, X, y):
...         self.model_ = LogisticRegression(class_weight=self.class_weight).fit(self._features(X), y)
...         self.classes_ = self.model_.classes_
...         return self
...     def predict_proba(self, X):
...         return self.model_.predict_proba(self._features(X))
...     def predict(self, X):
...         return self.classes_[self.predict_proba(X).argmax(axis=1)]
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np  # noqa: F401  (used by the docstring example)
from sklearn.model_selection import ParameterGrid

from graspbench.data.modalities import PREDICTOR_MODALITIES
from graspbench.errors import RegistryError

#: The optional methods a predictor may offer, each used only when its card declares it (and each
#: checked by :func:`graspbench.check_predictor`): a method the card does not name is never called.
CAPABILITIES = {
    "modalities": "modalities() -> set: what it reads with its current parameters (a subset of the card's)",
    "search_predict": "search_predict(X, y, folds, grid, method): every grid point's out-of-fold predictions at "
    "once; must equal fitting a clone per point and fold (graspbench.harness.search)",
    "predict_proba_partial": "predict_proba_partial(X): P(class) from a view restricted to what is known before "
    "the grasp is executed (object, grasp, pose); chapter 5's partial observation",
}


KINDS = ("predictor", "baseline", "floor", "probe")


@dataclass(frozen=True)
class PredictorCard:
    """What a predictor is, who made it, what it reads and offers (after MTEB's ``ModelMeta``).

    Parameters
    ----------
    name, version : str
        The predictor's registry name and version (a leaderboard entry is both).
    modalities : tuple of str
        Every modality it may read (see :mod:`graspbench.data.modalities`).
    capabilities : tuple of str
        The optional methods it offers, from :data:`CAPABILITIES`.
    budget : dict
        Protocol kind (``"rdcv"``, ``"holdout"``, ... or ``"*"`` for any) -> the most repeats of a
        task it is scored on by default, for a predictor whose fits are slow; a run's ``--repeats``
        overrides it. Empty: every repeat the task stores.
    options : dict
        Parameter -> the values that change what it reads, e.g. ``{"variant": ("tactile", "pose")}``:
        a task that hides a modality names the value that would fit it.
    kind : {"predictor", "baseline", "floor", "probe"}
        A submission, a shipped baseline, a reference floor (what a model without the sense being
        studied scores; the leaderboard shows it as a reference row) or a single-modality probe.
    """

    name: str
    version: str
    modalities: tuple[str, ...]
    authors: tuple[str, ...] = ()
    contact: str = ""
    license: str = ""
    reference: str = ""
    citation: str = ""
    training_data: str = "the benchmark task's training folds only"
    description: str = ""
    capabilities: tuple[str, ...] = ()
    budget: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)
    kind: str = "predictor"

    def to_dict(self) -> dict:
        d = asdict(self)
        d["modalities"] = list(self.modalities)
        d["authors"] = list(self.authors)
        d["capabilities"] = list(self.capabilities)
        d["options"] = {k: list(v) for k, v in self.options.items()}
        return d

    def repeats_for(self, kind: str) -> int | None:
        """The budget's repeats for a protocol kind (None: no budget, every stored repeat)."""
        value = self.budget.get(kind, self.budget.get("*"))
        return None if value is None else int(value)

    def problems(self) -> list[str]:
        """What is wrong with this card (empty when it is complete enough to rank)."""
        out = []
        for key in ("name", "version"):
            if not str(getattr(self, key)).strip():
                out.append(f"card.{key} is empty")
        if self.kind not in KINDS:
            out.append(f"card.kind is {self.kind!r}; one of {', '.join(KINDS)}")
        unknown = sorted(set(self.modalities) - set(PREDICTOR_MODALITIES))
        if unknown:
            out.append(f"card.modalities has unknown {unknown}; known: {', '.join(PREDICTOR_MODALITIES)}")
        unknown = sorted(set(self.capabilities) - set(CAPABILITIES))
        if unknown:
            out.append(f"card.capabilities has unknown {unknown}; known: {', '.join(CAPABILITIES)}")
        bad = [k for k, v in self.budget.items() if not (isinstance(v, int) and v >= 1)]
        if bad:
            out.append(f"card.budget[{bad[0]!r}] must be a whole number of repeats >= 1")
        return out


def predictor_card(predictor_or_class) -> PredictorCard:
    card = getattr(predictor_or_class, "card", None)
    if not isinstance(card, PredictorCard):
        name = getattr(predictor_or_class, "__name__", type(predictor_or_class).__name__)
        raise RegistryError(f"{name}: no `card` class attribute of type graspbench.PredictorCard")
    return card


def has_capability(predictor, name: str) -> bool:
    """Whether the card of ``predictor`` declares the optional method ``name`` (see :data:`CAPABILITIES`)."""
    return name in predictor_card(predictor).capabilities


def predictor_modalities(predictor) -> frozenset[str]:
    """The modalities ``predictor`` reads with its current parameters (its ``modalities()`` where the
    card declares that capability, else the card's modalities)."""
    if has_capability(predictor, "modalities"):
        return frozenset(predictor.modalities())
    return frozenset(predictor_card(predictor).modalities)


REQUIRED_METHODS = ("fit", "predict_proba", "predict", "get_params", "set_params")


def contract_problems(cls) -> list[str]:
    """Static problems of a predictor class (before any data is seen)."""
    if not isinstance(cls, type):
        return [f"{cls!r} is not a class"]
    out = [f"missing method {m}()" for m in REQUIRED_METHODS if not callable(getattr(cls, m, None))]
    card = getattr(cls, "card", None)
    if not isinstance(card, PredictorCard):
        out.append("no `card` class attribute of type graspbench.PredictorCard")
    else:
        out.extend(card.problems())
        out.extend(
            f"card declares capability {c!r} but the class has no {c}() method"
            for c in card.capabilities
            if c in CAPABILITIES and not callable(getattr(cls, c, None))
        )
        out.extend(
            f"{c}() is defined but the card does not declare it in capabilities (it would never be called)"
            for c in CAPABILITIES
            if callable(getattr(cls, c, None)) and c not in card.capabilities
        )
    return out


def grid_points(param_grid) -> list[dict]:
    """The points of a ``param_grid`` as ``GridSearchCV`` takes it (``[{}]`` for none)."""
    return list(ParameterGrid(param_grid)) if param_grid else [{}]


def declared_grid(predictor) -> list[dict]:
    """The grid points of ``predictor.param_grid`` (``[{}]`` when it declares none)."""
    return grid_points(getattr(predictor, "param_grid", None))


def predict_column(model, X, method: str) -> np.ndarray:
    """Labels, or the P(stable) column of ``predict_proba`` (found through ``classes_``)."""
    if method == "predict":
        return np.asarray(model.predict(X))
    proba = np.asarray(model.predict_proba(X), float)
    return proba[:, list(model.classes_).index(1)]
