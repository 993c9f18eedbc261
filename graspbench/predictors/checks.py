"""``check_predictor``: the predictor contract as registered checks, run on a small valid dataset.

Each check is a module-level function registered with :func:`register_check` under a name, in
the order it runs, with the checks it needs (a check whose prerequisite failed is skipped, not
failed again) and, for the optional methods, the capability it tests (it runs only when the card
declares it; see :data:`graspbench.predictors.contract.CAPABILITIES`). A check returns ``None``
when it passes and a sentence saying what it saw when it fails; an exception is a failure too.
Every check's docstring says what fails it, and the tests give each one a predictor that does.

As with scikit-learn's ``parametrize_with_checks(..., expected_failed_checks=...)``, a known
failure can be declared, with its reason: ``check_predictor(p, expected_failed_checks={name:
why})`` reports it as ``xfail`` and does not fail on it (and says so if it unexpectedly passes).
Submitters run it in their own CI; ``graspbench submit`` runs it before scoring.

Examples
--------
>>> import graspbench
>>> report = graspbench.check_predictor(MyPredictor(), raise_on_failure=False)  # doctest: +SKIP
>>> report.failed  # doctest: +SKIP
['predict_proba_rows_sum_to_one']
>>> list(CHECKS)[:3]
['has_card', 'declares_modalities', 'declares_its_capabilities']
"""

from __future__ import annotations

import pickle
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from sklearn.base import clone
from sklearn.model_selection import StratifiedKFold

from graspbench.data.dataset import GraspDataset
from graspbench.data.modalities import GRASP, OBJECT, POSE, PREDICTOR_MODALITIES
from graspbench.errors import GraspbenchError, ModalityError
from graspbench.predictors.contract import (
    CAPABILITIES,
    declared_grid,
    has_capability,
    predict_column,
    predictor_card,
    predictor_modalities,
)

_CACHE: dict[tuple[int, int], GraspDataset] = {}
BEFORE_EXECUTION = (OBJECT, GRASP, POSE)  # what a partial-observation view may show (thesis 5.4.2)


class PredictorCheckError(GraspbenchError, AssertionError):
    """Raised by :func:`check_predictor` when a check fails; the message names every failed check."""


@dataclass(frozen=True)
class Check:
    """One registered check: its name, function, prerequisites and the capability it tests."""

    name: str
    fn: Callable[[CheckContext], str | None]
    needs: tuple[str, ...] = ()
    capability: str | None = None

    @property
    def doc(self) -> str:
        return (self.fn.__doc__ or "").strip().splitlines()[0]


CHECKS: dict[str, Check] = {}


def register_check(name: str, *, needs: tuple[str, ...] = (), capability: str | None = None):
    """Decorator: run the function as check ``name`` after those already registered.

    Parameters
    ----------
    name : str
        The check's name in reports (unique).
    needs : tuple of str
        Checks that must have passed; otherwise this one is skipped.
    capability : str, optional
        Run only when the predictor's card declares this capability.
    """

    def decorate(fn):
        if name in CHECKS:
            raise GraspbenchError(f"check {name!r} is registered twice")
        unknown = [n for n in needs if n not in CHECKS]
        if unknown:
            raise GraspbenchError(f"check {name!r} needs {unknown[0]!r}, which is not registered before it")
        CHECKS[name] = Check(name, fn, tuple(needs), capability)
        return fn

    return decorate


@dataclass
class CheckResult:
    name: str
    status: str  # "passed", "failed", "skipped" or "xfail"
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

    def status(self, name: str) -> str | None:
        return next((r.status for r in self.results if r.name == name), None)

    def __str__(self) -> str:
        lines = [f"check_predictor({self.predictor}): {'ok' if self.ok else 'FAILED ' + ', '.join(self.failed)}"]
        lines += [f"  {r.status:7s} {r.name}" + (f": {r.detail}" if r.detail else "") for r in self.results]
        return "\n".join(lines)


@dataclass
class CheckContext:
    """What the checks share: the predictor (unfitted), the data, and what earlier checks produced."""

    predictor: object
    dataset: GraspDataset
    train_idx: np.ndarray
    test_idx: np.ndarray
    modalities: frozenset | None = None  # set by declares_modalities
    fitted: object = None
    proba: np.ndarray | None = None

    @property
    def view(self) -> GraspDataset:
        return self.dataset if self.modalities is None else self.dataset.restrict(self.modalities)

    @property
    def X_train(self) -> GraspDataset:
        return self.view[self.train_idx]

    @property
    def X_test(self) -> GraspDataset:
        return self.view[self.test_idx]

    @property
    def y_train(self) -> np.ndarray:
        return self.dataset.labels[self.train_idx]


def small_dataset(n_episodes: int = 48, seed: int = 0) -> GraspDataset:
    """A small valid synthetic dataset: written once into the cache (``$GRASPBENCH_CACHE``, default
    ``~/.cache/graspbench``, at ``check/``) and read from there by every later process, since writing
    it through lerobot takes some 10 s and every ``graspbench check``, ``submit`` and ``demo`` needs it.

    The cached copy is named by what it is made from (the episode count, the seed, the source of
    ``graspbench.data`` and lerobot's version), written in a scratch folder and moved into place
    whole, and used only while its fingerprint is the one recorded when it was written (a predictor
    that wrote into it would otherwise change every later check); else it is written again.
    """
    key = (n_episodes, seed)
    if key not in _CACHE:
        _CACHE[key] = _cached_small_dataset(n_episodes, seed)
    return _CACHE[key]


def _cached_small_dataset(n_episodes: int, seed: int) -> GraspDataset:
    import hashlib
    import os
    import shutil
    from importlib.metadata import version

    import graspbench.data
    from graspbench.data.dataset import open_dataset
    from graspbench.data.fingerprint import fingerprint
    from graspbench.data.synthetic import write_synthetic_dataset

    libraries = " ".join(f"{name} {version(name)}" for name in ("lerobot", "datasets", "pyarrow", "numpy"))
    made_of = hashlib.sha256(f"{n_episodes} {seed} {libraries}".encode())
    for source in sorted(Path(graspbench.data.__file__).parent.glob("*.py")):
        made_of.update(source.read_bytes())
    # resolved: a sandbox mounts the resolved path and is sent this one (a symlinked home would differ)
    cache = (Path(os.environ.get("GRASPBENCH_CACHE", Path.home() / ".cache" / "graspbench")) / "check").resolve()
    # the name keeps "graspbench-check": a submission may tell check_predictor's data from the benchmark's
    home = cache / f"graspbench-check-{n_episodes}-{seed}-{made_of.hexdigest()[:16]}"
    root, stamp = home / "synthetic", home / "fingerprint"

    def intact() -> bool:
        try:
            return stamp.is_file() and fingerprint(root) == stamp.read_text()
        except Exception:  # noqa: BLE001 - an unreadable copy is not intact
            return False

    if intact():
        return open_dataset(root)
    try:
        cache.mkdir(parents=True, exist_ok=True)
        scratch = Path(tempfile.mkdtemp(prefix="graspbench-check-", dir=cache))
    except OSError:  # no writable cache: a private copy, as before
        scratch = Path(tempfile.mkdtemp(prefix="graspbench-check-"))
        return write_synthetic_dataset(scratch / "synthetic", n_episodes=n_episodes, seed=seed)
    try:
        write_synthetic_dataset(scratch / "synthetic", n_episodes=n_episodes, seed=seed)
        (scratch / "fingerprint").write_text(fingerprint(scratch / "synthetic"))
        for path in scratch.rglob("*"):  # a predictor that writes into it fails, as in the sandbox
            if path.is_file():
                path.chmod(0o444)
    except BaseException:
        shutil.rmtree(scratch, ignore_errors=True)
        raise
    for _ in range(2):
        try:
            scratch.rename(home)  # atomic; refused while a copy is there
            break
        except OSError:
            if intact():  # another process moved the same files in first
                shutil.rmtree(scratch, ignore_errors=True)
                break
            # a changed copy: moved aside whole, so that no process finds it half removed, then removed
            aside = Path(tempfile.mkdtemp(prefix="changed-", dir=cache))
            try:
                home.rename(aside / "copy")
            except OSError:
                pass
            shutil.rmtree(aside, ignore_errors=True)
    return open_dataset(root if root.is_dir() else scratch / "synthetic")


def _split(ds: GraspDataset) -> tuple[np.ndarray, np.ndarray]:
    """Two thirds for training, stratified, deterministic."""
    y = ds.labels
    train = np.zeros(len(y), dtype=bool)
    for c in np.unique(y):
        idx = np.flatnonzero(y == c)
        train[idx[: max(1, 2 * len(idx) // 3)]] = True
    return np.flatnonzero(train), np.flatnonzero(~train)


# --- the checks, in the order they run ------------------------------------------------------------
@register_check("has_card")
def check_has_card(ctx: CheckContext) -> str | None:
    """Fails when the class has no ``PredictorCard`` or the card is incomplete (empty name, version
    or modalities, an unknown modality or capability, a budget that is not a number of repeats)."""
    problems = predictor_card(ctx.predictor).problems()
    return "; ".join(problems) if problems else None


@register_check("declares_modalities", needs=("has_card",))
def check_declares_modalities(ctx: CheckContext) -> str | None:
    """Fails when a modality it reads is outside the predictor vocabulary, or (with the ``modalities``
    capability) when ``modalities()`` names one its card does not. Reading nothing is allowed (the
    majority-class floor); the view it is fitted on then shows nothing."""
    modalities = predictor_modalities(ctx.predictor)
    unknown = sorted(modalities - set(PREDICTOR_MODALITIES))
    if unknown:
        return f"unknown or forbidden modalities {unknown}; allowed: {', '.join(PREDICTOR_MODALITIES)}"
    beyond = sorted(modalities - set(predictor_card(ctx.predictor).modalities))
    if beyond:
        return f"modalities() reads {beyond}, which its card does not list"
    ctx.modalities = frozenset(modalities)
    return None


@register_check("declares_its_capabilities", needs=("has_card",))
def check_declares_its_capabilities(ctx: CheckContext) -> str | None:
    """Fails when the card declares a capability the class lacks, or the class defines an optional
    method its card does not declare (the harness would never call it)."""
    card, cls = predictor_card(ctx.predictor), type(ctx.predictor)
    for name in card.capabilities:
        if not callable(getattr(cls, name, None)):
            return f"card declares capability {name!r} but the class has no {name}() method"
    for name in CAPABILITIES:
        if callable(getattr(cls, name, None)) and name not in card.capabilities:
            return f"{name}() is defined but the card does not declare it in capabilities"
    return None


@register_check("clone_and_get_params")
def check_clone_and_get_params(ctx: CheckContext) -> str | None:
    """Fails when ``sklearn.base.clone`` raises or changes the parameters (``__init__`` must only store them)."""
    twin = clone(ctx.predictor)
    a, b = ctx.predictor.get_params(deep=False), twin.get_params(deep=False)
    if a.keys() != b.keys():
        return f"get_params differs after clone: {sorted(a)} vs {sorted(b)}"
    return None


@register_check("unfitted_predict_raises", needs=("clone_and_get_params",))
def check_unfitted_predict_raises(ctx: CheckContext) -> str | None:
    """Fails when ``predict_proba`` on an unfitted clone returns instead of raising."""
    try:
        clone(ctx.predictor).predict_proba(ctx.X_test)
    except ModalityError:
        raise
    except Exception:  # noqa: BLE001 - any error is what an unfitted predictor should give
        return None
    return "predict_proba on an unfitted predictor returned instead of raising (NotFittedError expected)"


@register_check("fit_returns_self_within_modalities", needs=("clone_and_get_params", "declares_modalities"))
def check_fit_returns_self_within_modalities(ctx: CheckContext) -> str | None:
    """Fails when ``fit`` reads a modality it did not declare, or returns something other than ``self``."""
    est = clone(ctx.predictor)
    try:
        out = est.fit(ctx.X_train, ctx.y_train)
    except ModalityError as exc:
        return f"read outside its declared modalities: {exc}"
    if out is not est:
        return f"fit returned {type(out).__name__}, not self"
    ctx.fitted = est
    return None


@register_check("classes_", needs=("fit_returns_self_within_modalities",))
def check_classes(ctx: CheckContext) -> str | None:
    """Fails when the fitted ``classes_`` are not the sorted labels it was fitted on."""
    got = np.asarray(getattr(ctx.fitted, "classes_", None))
    want = np.unique(ctx.y_train)
    if got.shape != want.shape or not np.array_equal(got, want):
        return f"classes_ is {got!r}, expected {want!r}"
    return None


@register_check("predict_proba_runs", needs=("fit_returns_self_within_modalities",))
def check_predict_proba_runs(ctx: CheckContext) -> str | None:
    """Fails when ``predict_proba`` of the fitted predictor raises on held-out episodes."""
    ctx.proba = np.asarray(ctx.fitted.predict_proba(ctx.X_test), dtype=float)
    return None


@register_check("predict_proba_shape", needs=("predict_proba_runs",))
def check_predict_proba_shape(ctx: CheckContext) -> str | None:
    """Fails when ``predict_proba`` does not return one row per episode and one column per class."""
    want = (len(ctx.test_idx), len(np.unique(ctx.y_train)))
    return None if ctx.proba.shape == want else f"shape {ctx.proba.shape}, expected {want}"


@register_check("predict_proba_in_unit_interval", needs=("predict_proba_shape",))
def check_predict_proba_in_unit_interval(ctx: CheckContext) -> str | None:
    """Fails when a probability is NaN, infinite, negative or above 1."""
    proba = ctx.proba
    if not np.isfinite(proba).all():
        return "non-finite probabilities"
    if (proba < 0).any() or (proba > 1).any():
        return f"probabilities outside [0, 1] (min {proba.min():.3g}, max {proba.max():.3g})"
    return None


@register_check("predict_proba_rows_sum_to_one", needs=("predict_proba_shape",))
def check_predict_proba_rows_sum_to_one(ctx: CheckContext) -> str | None:
    """Fails when a row of ``predict_proba`` does not sum to 1 within 1e-6."""
    worst = float(np.abs(ctx.proba.sum(axis=1) - 1).max())
    return None if worst <= 1e-6 else f"rows sum to 1 within {worst:.3g}, tolerance 1e-6"


@register_check("predict_labels_in_classes", needs=("fit_returns_self_within_modalities",))
def check_predict_labels_in_classes(ctx: CheckContext) -> str | None:
    """Fails when ``predict`` returns the wrong shape or a label outside ``classes_``."""
    pred = np.asarray(ctx.fitted.predict(ctx.X_test))
    if pred.shape != (len(ctx.test_idx),):
        return f"predict returned shape {pred.shape}, expected ({len(ctx.test_idx)},)"
    outside = set(pred.tolist()) - set(np.asarray(ctx.fitted.classes_).tolist())
    return f"predict returned labels {sorted(outside)} not in classes_" if outside else None


@register_check("predict_proba_batch_independent", needs=("predict_proba_shape",))
def check_predict_proba_batch_independent(ctx: CheckContext) -> str | None:
    """Fails when an episode's probability depends on the other episodes of the batch (test-batch statistics)."""
    single = np.asarray(ctx.fitted.predict_proba(ctx.X_test[:1]), dtype=float)
    diff = float(np.abs(single - ctx.proba[:1]).max())
    return None if diff <= 1e-6 else f"episode 0 scored {single[0]} alone but {ctx.proba[0]} in a batch"


@register_check("pickle_roundtrip", needs=("predict_proba_shape",))
def check_pickle_roundtrip(ctx: CheckContext) -> str | None:
    """Fails when the fitted predictor does not pickle, or predicts differently once unpickled."""
    again = pickle.loads(pickle.dumps(ctx.fitted))
    diff = float(np.abs(np.asarray(again.predict_proba(ctx.X_test), dtype=float) - ctx.proba).max())
    return None if diff <= 1e-9 else f"unpickled predictor differs by {diff:.3g}"


@register_check("search_predict_equals_fitting_each_point", needs=("predict_proba_shape",), capability="search_predict")
def check_search_predict_equals_fitting_each_point(ctx: CheckContext) -> str | None:
    """Fails when ``search_predict`` raises or differs (by more than 1e-6) from fitting a clone per
    grid point and inner fold, on the first two points of the declared grid."""
    y = ctx.y_train
    folds = list(StratifiedKFold(3, shuffle=True, random_state=0).split(np.zeros(len(y)), y))
    grid = declared_grid(ctx.predictor)[:2]
    worst = 0.0
    for method in ("predict", "predict_proba"):
        worst = max(worst, check_search_predict(ctx.predictor, ctx.X_train, y, folds, grid, method))
    return None if worst <= 1e-6 else f"search_predict differs from per-point fits by {worst:.3g}"


@register_check(
    "predict_proba_partial_sees_only_the_plan", needs=("predict_proba_shape",), capability="predict_proba_partial"
)
def check_predict_proba_partial_sees_only_the_plan(ctx: CheckContext) -> str | None:
    """Fails when ``predict_proba_partial`` reads touch, joints or frames (anything not known before the
    grasp is executed), or does not return one probability row per episode summing to 1."""
    partial = sorted((ctx.modalities or frozenset()) & set(BEFORE_EXECUTION))
    try:
        proba = np.asarray(ctx.fitted.predict_proba_partial(ctx.X_test.restrict(partial)), dtype=float)
    except ModalityError as exc:
        return f"read more than the planned grasp ({', '.join(partial)}): {exc}"
    if proba.shape != ctx.proba.shape or not np.isfinite(proba).all() or np.abs(proba.sum(1) - 1).max() > 1e-6:
        return f"returned {proba.shape} rows that are not probabilities"
    return None


def check_search_predict(predictor, X, y, folds, grid: list[dict], method: str) -> float:
    """Largest difference between ``search_predict`` and fitting a clone per grid point and fold."""
    fast = np.asarray(predictor.search_predict(X, y, folds, grid, method), float)
    slow = np.full_like(fast, np.nan)
    for g, params in enumerate(grid):
        for train, test in folds:
            slow[g, test] = predict_column(
                clone(predictor).set_params(**params).fit(X[train], y[train]), X[test], method
            )
    return float(np.nanmax(np.abs(fast - slow)))


def check_predictor(
    predictor,
    dataset: GraspDataset | None = None,
    *,
    raise_on_failure: bool = True,
    expected_failed_checks: dict[str, str] | None = None,
) -> CheckReport:
    """Run every registered check (:data:`CHECKS`) on ``predictor`` (an unfitted instance).

    Parameters
    ----------
    predictor : estimator
        An instance with its default (or chosen) parameters; it is cloned, never fitted in place.
    dataset : GraspDataset, optional
        Data to check on; defaults to a small synthetic dataset with both classes.
    raise_on_failure : bool
        Raise :class:`PredictorCheckError` naming the failed checks (the default), or just return
        the report.
    expected_failed_checks : dict, optional
        Check name -> why it is expected to fail: reported as ``xfail``, not as a failure.

    Returns
    -------
    CheckReport
        One result per check: passed, failed (with what it saw), skipped (and why) or xfail.
    """
    expected = dict(expected_failed_checks or {})
    unknown = sorted(set(expected) - set(CHECKS))
    if unknown:
        raise GraspbenchError(f"expected_failed_checks names unknown check {unknown[0]!r}; checks: {', '.join(CHECKS)}")
    report = CheckReport(type(predictor).__name__)
    full = dataset if dataset is not None else small_dataset()
    train_idx, test_idx = _split(full)
    ctx = CheckContext(predictor, full, train_idx, test_idx)
    done: dict[str, str] = {}
    for check in CHECKS.values():
        if check.capability is not None:
            try:
                declared = has_capability(predictor, check.capability)
            except GraspbenchError:
                declared = False
            if not declared:
                continue
        blocked = [n for n in check.needs if done.get(n) != "passed"]
        if blocked:
            result = CheckResult(check.name, "skipped", f"needs {', '.join(blocked)}")
        else:
            try:
                problem = check.fn(ctx)
            except Exception as exc:  # a check's job is to report any failure of the code under test
                first = str(exc).splitlines()[0] if str(exc) else ""
                problem = f"{type(exc).__name__}: {first}"
            result = CheckResult(check.name, "passed" if problem is None else "failed", problem or "")
        if check.name in expected:
            why = expected[check.name]
            result = (
                CheckResult(check.name, "xfail", f"expected: {why}; {result.detail}")
                if result.status == "failed"
                else CheckResult(check.name, result.status, f"expected to fail ({why}) but did not")
            )
        done[check.name] = result.status
        report.results.append(result)
    if raise_on_failure and not report.ok:
        details = "; ".join(f"{r.name} ({r.detail})" for r in report.results if r.status == "failed")
        raise PredictorCheckError(f"{report.predictor} failed {len(report.failed)} check(s): {details}")
    return report
