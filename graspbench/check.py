"""``check_predictor``: run the predictor contract on a small valid dataset and name what fails.

Submitters run it in their own CI; ``graspbench submit`` runs it before scoring. Each check has a
name; a failed check says what it saw.

Examples
--------
>>> import graspbench
>>> report = graspbench.check_predictor(MyPredictor(), raise_on_failure=False)  # doctest: +SKIP
>>> report.failed  # doctest: +SKIP
['predict_proba_rows_sum_to_one']
"""

from __future__ import annotations

import pickle
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from sklearn.base import clone

from graspbench.dataset import GraspDataset
from graspbench.errors import GraspbenchError, ModalityError
from graspbench.modalities import PREDICTOR_MODALITIES
from graspbench.predictor import predictor_card, predictor_modalities

_CACHE: dict[tuple[int, int], GraspDataset] = {}


class PredictorCheckError(GraspbenchError, AssertionError):
    """Raised by :func:`check_predictor` when a check fails; the message names every failed check."""


@dataclass
class CheckResult:
    name: str
    status: str  # "passed", "failed" or "skipped"
    detail: str = ""


@dataclass
class CheckReport:
    predictor: str
    results: list[CheckResult] = field(default_factory=list)

    @property
    def failed(self) -> list[str]:
        return [r.name for r in self.results if r.status == "failed"]

    @property
    def ok(self) -> bool:
        return not self.failed

    def __str__(self) -> str:
        lines = [f"check_predictor({self.predictor}): {'ok' if self.ok else 'FAILED ' + ', '.join(self.failed)}"]
        lines += [f"  {r.status:7s} {r.name}" + (f": {r.detail}" if r.detail else "") for r in self.results]
        return "\n".join(lines)


def small_dataset(n_episodes: int = 48, seed: int = 0) -> GraspDataset:
    """A small valid synthetic dataset (written once per process into a temporary folder)."""
    key = (n_episodes, seed)
    if key not in _CACHE:
        from graspbench.synthetic import write_synthetic_dataset

        root = Path(tempfile.mkdtemp(prefix="graspbench-check-")) / "synthetic"
        _CACHE[key] = write_synthetic_dataset(root, n_episodes=n_episodes, seed=seed)
    return _CACHE[key]


def _split(ds: GraspDataset) -> tuple[np.ndarray, np.ndarray]:
    """Two thirds for training, stratified, deterministic."""
    y = ds.labels
    train = np.zeros(len(y), dtype=bool)
    for c in np.unique(y):
        idx = np.flatnonzero(y == c)
        train[idx[: max(1, 2 * len(idx) // 3)]] = True
    return np.flatnonzero(train), np.flatnonzero(~train)


def check_predictor(predictor, dataset: GraspDataset | None = None, *, raise_on_failure: bool = True) -> CheckReport:
    """Run the predictor contract on ``predictor`` (an unfitted instance).

    Parameters
    ----------
    predictor : estimator
        An instance with its default (or chosen) parameters; it is cloned, never fitted in place.
    dataset : GraspDataset, optional
        Data to check on; defaults to a small synthetic dataset with both classes.
    raise_on_failure : bool
        Raise :class:`PredictorCheckError` naming the failed checks (the default), or just return
        the report.
    """
    report = CheckReport(type(predictor).__name__)
    add = report.results.append

    def run(name: str, fn, *, needs: tuple[str, ...] = ()):
        blocked = [n for n in needs if n in report.failed or any(r.name == n and r.status == "skipped" for r in report.results)]
        if blocked:
            add(CheckResult(name, "skipped", f"needs {', '.join(blocked)}"))
            return None
        try:
            value = fn()
        except Exception as exc:  # a check's job is to report any failure of the code under test
            add(CheckResult(name, "failed", f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"))
            return None
        if isinstance(value, str):
            add(CheckResult(name, "failed", value))
            return None
        add(CheckResult(name, "passed"))
        return value if value is not None else True

    def card_ok():
        card = predictor_card(predictor)
        problems = card.problems()
        return "; ".join(problems) if problems else None

    def declared():
        modalities = predictor_modalities(predictor)
        unknown = sorted(modalities - set(PREDICTOR_MODALITIES))
        if unknown:
            return f"unknown or forbidden modalities {unknown}; allowed: {', '.join(PREDICTOR_MODALITIES)}"
        return modalities or "no modalities declared"

    run("has_card", card_ok)
    modalities = run("declares_modalities", declared)

    def clone_ok():
        twin = clone(predictor)  # raises if __init__ changes or drops its parameters
        a, b = predictor.get_params(deep=False), twin.get_params(deep=False)
        if a.keys() != b.keys():
            return f"get_params differs after clone: {sorted(a)} vs {sorted(b)}"
        return None

    run("clone_and_get_params", clone_ok)

    full = dataset if dataset is not None else small_dataset()
    train_idx, test_idx = _split(full)
    view = full.restrict(modalities) if modalities else full
    X_train, X_test = view[train_idx], view[test_idx]
    y_train = full.labels[train_idx]

    def unfitted():
        try:
            clone(predictor).predict_proba(X_test)
        except ModalityError:
            raise
        except Exception:
            return None
        return "predict_proba on an unfitted predictor returned instead of raising (NotFittedError expected)"

    run("unfitted_predict_raises", unfitted, needs=("clone_and_get_params",))

    def fit():
        est = clone(predictor)
        try:
            out = est.fit(X_train, y_train)
        except ModalityError as exc:
            return f"read outside its declared modalities: {exc}"
        if out is not est:
            return f"fit returned {type(out).__name__}, not self"
        return est

    fitted = run("fit_returns_self_within_modalities", fit, needs=("clone_and_get_params", "declares_modalities"))
    fit_needs = ("fit_returns_self_within_modalities",)

    def classes():
        got = np.asarray(getattr(fitted, "classes_", None))
        want = np.unique(y_train)
        if got.shape != want.shape or not np.array_equal(got, want):
            return f"classes_ is {got!r}, expected {want!r}"
        return None

    run("classes_", classes, needs=fit_needs)
    proba = run("predict_proba_runs", lambda: np.asarray(fitted.predict_proba(X_test), dtype=float), needs=fit_needs)
    proba_needs = ("predict_proba_runs",)

    def shape():
        want = (len(test_idx), len(np.unique(y_train)))
        return None if proba.shape == want else f"shape {proba.shape}, expected {want}"

    run("predict_proba_shape", shape, needs=proba_needs)

    def unit_interval():
        if not np.isfinite(proba).all():
            return "non-finite probabilities"
        if (proba < 0).any() or (proba > 1).any():
            return f"probabilities outside [0, 1] (min {proba.min():.3g}, max {proba.max():.3g})"
        return None

    run("predict_proba_in_unit_interval", unit_interval, needs=("predict_proba_shape",))

    def sums():
        worst = float(np.abs(proba.sum(axis=1) - 1).max())
        return None if worst <= 1e-6 else f"rows sum to 1 within {worst:.3g}, tolerance 1e-6"

    run("predict_proba_rows_sum_to_one", sums, needs=("predict_proba_shape",))

    def predict():
        pred = np.asarray(fitted.predict(X_test))
        if pred.shape != (len(test_idx),):
            return f"predict returned shape {pred.shape}, expected ({len(test_idx)},)"
        outside = set(pred.tolist()) - set(np.asarray(fitted.classes_).tolist())
        return f"predict returned labels {sorted(outside)} not in classes_" if outside else None

    run("predict_labels_in_classes", predict, needs=fit_needs)

    def batch_independent():
        # A prediction must not depend on which other episodes share the batch (no test-batch statistics).
        single = np.asarray(fitted.predict_proba(X_test[:1]), dtype=float)
        diff = float(np.abs(single - proba[:1]).max())
        return None if diff <= 1e-6 else f"episode 0 scored {single[0]} alone but {proba[0]} in a batch"

    run("predict_proba_batch_independent", batch_independent, needs=("predict_proba_shape",))

    def pickles():
        again = pickle.loads(pickle.dumps(fitted))
        diff = float(np.abs(np.asarray(again.predict_proba(X_test), dtype=float) - proba).max())
        return None if diff <= 1e-9 else f"unpickled predictor differs by {diff:.3g}"

    run("pickle_roundtrip", pickles, needs=("predict_proba_shape",))

    if raise_on_failure and not report.ok:
        details = "; ".join(f"{r.name} ({r.detail})" for r in report.results if r.status == "failed")
        raise PredictorCheckError(f"{report.predictor} failed {len(report.failed)} check(s): {details}")
    return report
