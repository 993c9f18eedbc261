"""The predictor contract: a scikit-learn classifier over grasp episodes, with a metadata card.

A predictor is a class following scikit-learn's estimator API:

- ``__init__`` only stores its keyword arguments (``clone`` and ``set_params`` rely on it);
- ``fit(X, y)`` returns ``self``; ``X`` is a :class:`~graspbench.dataset.GraspDataset` view, ``y``
  its labels (1 = stable, 0 = unstable); fitted attributes end in ``_``, ``classes_`` among them;
- ``predict_proba(X)`` returns one row per episode, columns in the order of ``classes_``;
- a class attribute ``card`` (a :class:`PredictorCard`) says what it is and which modalities it
  reads; a predictor whose modalities depend on its parameters overrides ``modalities()``.

:func:`graspbench.check_predictor` runs the contract on a small dataset and names what fails.

Examples
--------
>>> from sklearn.base import BaseEstimator, ClassifierMixin
>>> from sklearn.linear_model import LogisticRegression
>>> class TotalPressure(ClassifierMixin, BaseEstimator):
...     card = PredictorCard(name="total-pressure", version="1", modalities=("tactile",))
...     def __init__(self, C=1.0):
...         self.C = C
...     def _features(self, X):
...         return np.stack([v.sum(axis=(1, 2)) for v in X.tactile().values()], axis=1)
...     def fit(self, X, y):
...         self.model_ = LogisticRegression(C=self.C).fit(self._features(X), y)
...         self.classes_ = self.model_.classes_
...         return self
...     def predict_proba(self, X):
...         return self.model_.predict_proba(self._features(X))
...     def predict(self, X):
...         return self.classes_[self.predict_proba(X).argmax(axis=1)]
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np  # noqa: F401  (used by the docstring example)

from graspbench.errors import RegistryError
from graspbench.modalities import PREDICTOR_MODALITIES


@dataclass(frozen=True)
class PredictorCard:
    """What a predictor is, who made it, and what it reads (after MTEB's ``ModelMeta``)."""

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

    def to_dict(self) -> dict:
        d = asdict(self)
        d["modalities"] = list(self.modalities)
        d["authors"] = list(self.authors)
        return d

    def problems(self) -> list[str]:
        """What is wrong with this card (empty when it is complete enough to rank)."""
        out = []
        for key in ("name", "version"):
            if not str(getattr(self, key)).strip():
                out.append(f"card.{key} is empty")
        if not self.modalities:
            out.append("card.modalities is empty")
        unknown = sorted(set(self.modalities) - set(PREDICTOR_MODALITIES))
        if unknown:
            out.append(f"card.modalities has unknown {unknown}; known: {', '.join(PREDICTOR_MODALITIES)}")
        return out


def predictor_card(predictor_or_class) -> PredictorCard:
    card = getattr(predictor_or_class, "card", None)
    if not isinstance(card, PredictorCard):
        name = getattr(predictor_or_class, "__name__", type(predictor_or_class).__name__)
        raise RegistryError(f"{name}: no `card` class attribute of type graspbench.PredictorCard")
    return card


def predictor_modalities(predictor) -> frozenset[str]:
    """The modalities ``predictor`` reads with its current parameters."""
    method = getattr(predictor, "modalities", None)
    if callable(method):
        return frozenset(method())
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
    return out
