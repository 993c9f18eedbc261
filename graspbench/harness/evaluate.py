"""The evaluation harness: a predictor on a task's stored splits, fold by fold, into a result record.

For every unit of the task's splits (:mod:`graspbench.harness.splits`) the harness

1. chooses hyperparameters from the predictor's ``param_grid`` on the unit's inner folds, inside
   the training episodes only (:mod:`graspbench.harness.search`);
2. fits a clone with them on all training episodes;
3. predicts the test episodes (labels and P(stable)), also under every test-time variant
   (pose noise, :mod:`graspbench.sensing.pose_noise`; partial observation, a task's ``partial_modalities``),
   and checks the output is a probability per class.

The predictor sees only the modalities it declares, within those the task allows. Units run in
parallel through joblib (``loky`` on one machine; ``dask`` on a cluster given by its scheduler
address, or a local one). Each finished unit is appended to ``<out>.partial.jsonl``, so an
interrupted run resumes from the units already done. A unit whose predictor raises, returns
NaN or non-probabilities, or passes the time or memory limit is recorded as failed with its
message; the other units go on.

Examples
--------
>>> from graspbench.harness.tasks import Task
>>> Task("demo", 1, "mine", protocol={"kind": "kfold", "folds": 5}).id
'graspbench/demo-v1'
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from joblib import Parallel, delayed, parallel_config
from sklearn.base import clone

from graspbench.data.dataset import GraspDataset
from graspbench.errors import DatasetError, ModalityError
from graspbench.harness.limits import run_limited
from graspbench.harness.metrics import get_metric
from graspbench.harness.results import FORMAT, rescore, save
from graspbench.harness.search import select
from graspbench.harness.splits import Splits
from graspbench.harness.tasks import Task, resolve_data
from graspbench.hub.download import reference_standing
from graspbench.predictors.contract import declared_grid, has_capability, predictor_card, predictor_modalities
from graspbench.sensing.pose_noise import with_pose_noise
from graspbench.sensing.rerender import training_sensor, with_sensor
from graspbench.utils.provenance import provenance

BACKENDS = ("loky", "threading", "sequential", "dask")
PARTIAL = "partial_observation"


def _params(predictor) -> dict:
    return {
        k: v if isinstance(v, (int, float, str, bool, type(None))) else repr(v)
        for k, v in predictor.get_params(deep=False).items()
    }


def _check_proba(p: np.ndarray, n: int) -> str | None:
    if p.shape != (n, 2):
        return f"predict_proba returned shape {p.shape}, expected ({n}, 2)"
    if not np.all(np.isfinite(p)):
        return "predict_proba returned NaN or inf"
    if p.min() < -1e-9 or p.max() > 1 + 1e-9 or np.abs(p.sum(1) - 1).max() > 1e-6:
        return "predict_proba rows are not probabilities (outside [0, 1] or not summing to 1)"
    return None


def _predictions(model, X, *, partial: bool = False) -> dict:
    proba = np.asarray(model.predict_proba_partial(X) if partial else model.predict_proba(X), float)
    problem = _check_proba(proba, len(X))
    if problem:
        raise ValueError(problem)
    pred = np.asarray(model.classes_)[proba.argmax(axis=1)] if partial else np.asarray(model.predict(X))
    if not np.isin(pred, model.classes_).all():
        raise ValueError(f"predict returned labels outside classes_ {list(model.classes_)}")
    return {"pred": pred.astype(int).tolist(), "p": proba[:, list(model.classes_).index(1)].tolist()}


def unit_work(predictor, X, y, train, test, folds, metric_name, variants, partial=None, sensors=()):
    metric = get_metric(metric_name)
    t0 = time.perf_counter()
    chosen, inner_means = select(predictor, X[train], y[train], folds, metric)
    t1 = time.perf_counter()
    model = clone(predictor).set_params(**chosen).fit(X[train], y[train])
    t2 = time.perf_counter()
    out = _predictions(model, X[test])
    t3 = time.perf_counter()
    out["variants"] = {}
    for name, position_mm, angle_deg in variants:
        out["variants"][name] = _predictions(model, with_pose_noise(X[test], position_mm, angle_deg))
    if partial is not None:  # the same fitted model, shown only what is known before the grasp is executed
        out["variants"][PARTIAL] = _predictions(model, X[test].restrict(partial), partial=True)
    for name, preset in sensors:  # the same fitted model, the test grasps felt through another sensor
        out["variants"][name] = _predictions(model, with_sensor(X, preset)[test])
    out.update(params=chosen, inner_means=inner_means, select_s=t1 - t0, fit_s=t2 - t1, predict_s=t3 - t2)
    return out


def run_unit(
    predictor,
    X,
    y,
    splits: Splits,
    u: int,
    metric: str,
    variants,
    time_limit,
    memory_limit_mb,
    partial=None,
    sensors=(),
) -> dict:
    """One unit's record entry (``status`` ``"ok"`` or ``"failed"`` with ``message``)."""
    start = time.perf_counter()
    outcome = run_limited(
        unit_work,
        (predictor, X, y, splits.train(u), splits.test(u), splits.inner_folds(u), metric, variants, partial, sensors),
        time_limit=time_limit,
        memory_limit_mb=memory_limit_mb,
    )
    return _entry(splits, y, u, outcome, time.perf_counter() - start)


def sensor_variants(task: Task) -> tuple[tuple[str, bool] | None, list[tuple[str, str]]]:
    """The training sensor of a sensor-shift task and its test-time sensors (see :mod:`graspbench.sensing.rerender`).

    A task's ``sensor_shift.train`` (a preset of :data:`graspbench.sensing.sensors.PRESETS`, or
    ``"randomised"``) renders every episode the predictor is fitted and scored on; each of
    ``sensor_shift.test`` is a variant ``"sensor_<preset>"``: the test episodes of the same fold
    through that sensor, scored by the same fitted model.
    """
    if task.sensor_shift is None:
        return None, []
    preset, randomise = training_sensor(task.sensor_shift.train)
    return (preset, randomise), [(f"sensor_{b}", b) for b in task.sensor_shift.test if randomise or b != preset]


def refuse_hidden(predictor, task: Task) -> None:
    """Raise :class:`ModalityError` when ``predictor`` reads a modality ``task`` hides, naming the
    values of the card's ``options`` that would read only what the task allows."""
    card = predictor_card(predictor)
    hidden = set(predictor_modalities(predictor)) - set(task.modalities)
    if not hidden:
        return
    fits = []
    for param, values in card.options.items():
        for value in values:
            try:
                variant = clone(predictor).set_params(**{param: value})
            except (ValueError, TypeError):
                continue
            if not set(predictor_modalities(variant)) - set(task.modalities):
                fits.append(f"--set {param}={json.dumps(value) if not isinstance(value, str) else value}")
    hint = f"; {' or '.join(fits)} reads only what it allows" if fits else ""
    raise ModalityError(
        f"{card.name} reads {sorted(hidden)}, which task {task.id} hides (it allows {', '.join(task.modalities)}){hint}"
    )


def noise_variants(levels) -> list[tuple[str, float, float]]:
    """``[("pose_noise_10mm_10deg", 10, 10), ...]`` from ``[(mm, deg), ...]`` or ``[mm, ...]`` (deg = mm)."""
    out = []
    for level in levels or ():
        mm, deg = (level, level) if np.isscalar(level) else level
        out.append((f"pose_noise_{mm:g}mm_{deg:g}deg", float(mm), float(deg)))
    return out


@contextlib.contextmanager
def _backend(backend: str, jobs: int, scheduler: str | None):
    if backend not in BACKENDS:
        raise ValueError(f"backend {backend!r}: expected one of {', '.join(BACKENDS)}")
    if backend != "dask":
        with parallel_config(backend=backend, n_jobs=1 if backend == "sequential" else jobs):
            yield
        return
    from distributed import Client, LocalCluster

    with contextlib.ExitStack() as stack:
        if scheduler:
            client = stack.enter_context(Client(scheduler))
        else:  # a cluster on loopback with one single-threaded worker per job
            cluster = stack.enter_context(
                LocalCluster(
                    n_workers=jobs, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
                )
            )
            client = stack.enter_context(Client(cluster))
        with parallel_config(backend="dask", n_jobs=-1, wait_for_workers_timeout=60):
            yield client


@dataclass(frozen=True)
class PredictorInfo:
    """What the harness records and decides by about a predictor, without holding it: its card,
    class, parameters, grid and the modalities it reads. A sandboxed submission's is reported by
    its sandbox (the trusted side never imports the submitted code)."""

    card: dict
    cls: str
    params: dict
    grid: list
    modalities: tuple[str, ...]

    @classmethod
    def of(cls, predictor) -> PredictorInfo:
        return cls(
            predictor_card(predictor).to_dict(),
            f"{type(predictor).__module__}:{type(predictor).__qualname__}",
            _params(predictor),
            declared_grid(predictor),
            tuple(sorted(predictor_modalities(predictor))),
        )

    @property
    def name(self) -> str:
        return self.card["name"]

    def budget(self, kind: str) -> int | None:
        budget = self.card.get("budget") or {}
        value = budget.get(kind, budget.get("*"))
        return None if value is None else int(value)

    def to_dict(self) -> dict:
        return {
            "card": self.card,
            "cls": self.cls,
            "params": self.params,
            "grid": self.grid,
            "modalities": list(self.modalities),
        }


@dataclass
class RunPlan:
    """One run laid out before any fold is fitted: the task's episodes, stored splits, the units to
    score, what the predictor is shown (``X``), the targets, and the test-time variants."""

    task: Task
    dataset: GraspDataset
    episodes: GraspDataset
    splits: Splits
    units: list[int]
    X: GraspDataset
    y: np.ndarray
    variants: list
    partial: list[str] | None
    sensors: list
    key: str


def plan_run(
    info: PredictorInfo,
    task: Task,
    data=None,
    *,
    repeats: int | None = None,
    pose_noise=None,
    partial: bool = False,
    split_store=None,
) -> RunPlan:
    """Everything :func:`evaluate` decides before it fits anything (``partial``: the predictor
    answers partial observation, its card's capability ``predict_proba_partial``)."""
    hidden = set(info.modalities) - set(task.modalities)
    if hidden:
        raise ModalityError(
            f"{info.name} reads {sorted(hidden)}, which task {task.id} hides (it allows {', '.join(task.modalities)})"
        )
    if pose_noise and "pose" not in info.modalities:
        raise ModalityError(f"pose noise changes only the pose, which {info.name} does not read")
    dataset = data if isinstance(data, GraspDataset) else resolve_data(task, data)
    episodes = task.select(dataset)
    splits = task.splits(episodes, store=split_store)
    trained_on, sensors = sensor_variants(task)
    if trained_on is not None:
        episodes = with_sensor(episodes, trained_on[0], randomise=trained_on[1], seed=task.seed)
    if task.protocol.repeats_total is None:  # one pass over fixed groups (logo, transfer): nothing to choose
        repeats = None
    if repeats is None:  # a slow predictor's card may budget fewer repeats than the task stores
        budget = info.budget(task.protocol.kind)
        if budget is not None and task.protocol.repeats_total is not None:
            repeats = min(budget, splits.repeat.max() + 1)
    if repeats is not None and not 1 <= repeats <= splits.repeat.max() + 1:
        raise DatasetError(f"--repeats {repeats}: task {task.id} stores {splits.repeat.max() + 1} repeats")
    units = [u for u in range(len(splits)) if repeats is None or splits.repeat[u] < repeats]
    variants = noise_variants(pose_noise)
    wanted = set(info.modalities)
    shown = sorted(set(task.partial_modalities) & wanted) if task.partial_modalities and partial else None
    X, y = episodes.restrict(wanted), task.targets(episodes)
    blob = json.dumps(
        [task.id, splits.digest(), info.cls.rpartition(":")[2], info.params, units, variants + [shown] + sensors],
        sort_keys=True,
        default=str,
    )
    key = hashlib.sha256(blob.encode()).hexdigest()[:16]
    return RunPlan(task, dataset, episodes, splits, units, X, y, variants, shown, sensors, key)


def collect(
    plan: RunPlan,
    work,
    *,
    out: str | Path | None = None,
    jobs: int = 1,
    backend: str = "loky",
    scheduler: str | None = None,
    progress: bool = False,
) -> tuple[dict[int, dict], int, float]:
    """Run ``work(u)`` (a unit's record entry) for every unit not done yet, in parallel; resume from
    ``<out>.partial.jsonl``. Returns the entries by unit, how many were resumed, and the wall time."""
    partial = Path(str(out) + ".partial.jsonl") if out else None
    done = _resume(partial, plan.key)
    todo = [u for u in plan.units if u not in done]
    resumed = len(plan.units) - len(todo)
    start = time.perf_counter()
    if todo:
        with _backend(backend, jobs, scheduler):
            results = Parallel(return_as="generator_unordered")(delayed(work)(u) for u in todo)
            bar = _bar(len(plan.units), len(done), plan.task.id, progress)
            for entry in results:
                done[entry["unit"]] = entry
                if partial:
                    with open(partial, "a") as f:
                        f.write(json.dumps(entry) + "\n")
                bar.update(1)
            bar.close()
    return done, resumed, time.perf_counter() - start


def assemble(plan: RunPlan, info: PredictorInfo, done: dict[int, dict], run: dict) -> dict:
    """The result record of a finished run (scored by :func:`graspbench.harness.results.rescore`)."""
    splits, units = plan.splits, plan.units
    record = {
        "format": FORMAT,
        "task": {**plan.task.to_dict(), "id": plan.task.id},
        # the copy by name and identity, not by a local path (meaningless on any other machine); whether
        # it is the task's reference data decides whether a leaderboard ranks the record
        "dataset": {**reference_standing(plan.task.dataset, plan.dataset.root), "episodes": len(plan.episodes)},
        "splits": {
            "digest": splits.digest(),
            "units": len(units),
            "test_fraction": splits.test_fraction(),
            "repeats": int(splits.repeat[units].max() + 1),
            "repeats_stored": int(splits.repeat.max() + 1),
        },
        "predictor": {
            "name": info.name,
            "card": info.card,
            "class": info.cls,
            "params": info.params,
            "grid": info.grid,
        },
        "run": {**run, "variants": plan.variants, "partial_modalities": plan.partial, "sensors": plan.sensors},
        "provenance": provenance(),
        "units": [done[u] for u in units],
    }
    return rescore(record)


def unit_entry(plan: RunPlan, u: int, status_and_result: tuple[bool, object], wall_s: float) -> dict:
    """A unit's record entry from its work's outcome (``(True, result)`` or ``(False, message)``),
    the labels joined here, on the trusted side (a sandboxed unit returns predictions only)."""
    return _entry(plan.splits, plan.y, u, status_and_result, wall_s)


def _entry(splits: Splits, y, u: int, status_and_result: tuple[bool, object], wall_s: float) -> dict:
    """The entry both paths file: the unit's place and labels from the splits, then its work's result
    (which cannot overwrite them)."""
    test = splits.test(u)
    entry = {
        "unit": int(u),
        "repeat": int(splits.repeat[u]),
        "fold": int(splits.fold[u]),
        "tag": str(splits.tag[u]),
        "episode_index": splits.episode_index[test].tolist(),
        "y": y[test].astype(int).tolist(),
        "wall_s": wall_s,
    }
    ok, result = status_and_result
    if ok:
        entry.update({k: v for k, v in result.items() if k not in entry}, status="ok", message="")
    else:
        entry.update(status="failed", message=str(result))
    return entry


def evaluate(
    predictor,
    task: Task,
    data=None,
    *,
    out: str | Path | None = None,
    repeats: int | None = None,
    jobs: int = 1,
    backend: str = "loky",
    scheduler: str | None = None,
    time_limit: float | None = None,
    memory_limit_mb: float | None = None,
    pose_noise=None,
    progress: bool = False,
    split_store=None,
) -> dict:
    """Score ``predictor`` on ``task``'s stored splits, fold by fold, into a result record.

    Parameters
    ----------
    predictor : estimator
        An unfitted predictor (cloned per fold, never fitted in place).
    task : Task
        The task (:func:`graspbench.harness.tasks.get_task`).
    data : GraspDataset or str or Path, optional
        The task's dataset; default ``$GRASPBENCH_DATA/<dataset>``, then the downloaded copy.
    out : str or Path, optional
        Where to write the record; ``<out>.partial.jsonl`` keeps finished folds so a rerun resumes.
    repeats : int, optional
        Score on the first R repeats of the stored splits (default: the card's budget, else all).
    jobs : int
        Folds run in parallel.
    backend : str
        joblib backend: ``loky``, ``threading``, ``sequential`` or ``dask``.
    scheduler : str, optional
        A Dask scheduler's address (``dask`` backend; default a local cluster of ``jobs`` workers).
    time_limit, memory_limit_mb : float, optional
        Per fold: seconds, and MB it may add to its process, before the fold is recorded as failed.
    pose_noise : list, optional
        Test-time pose noise levels, mm (= degrees) or ``(mm, deg)`` pairs, scored as variants.
    progress : bool
        Show a progress bar.
    split_store : str or Path, optional
        Where splits are stored (default ``$GRASPBENCH_SPLITS``).

    Returns
    -------
    dict
        The result record (``graspbench/result-v2``): every fold's predictions, scores and provenance.
    """
    refuse_hidden(predictor, task)  # before any data is read: what the task hides, and what would fit
    info = PredictorInfo.of(predictor)
    plan = plan_run(
        info,
        task,
        data,
        repeats=repeats,
        pose_noise=pose_noise,
        partial=has_capability(predictor, "predict_proba_partial"),
        split_store=split_store,
    )

    def work(u):
        return run_unit(
            predictor,
            plan.X,
            plan.y,
            plan.splits,
            u,
            task.main_score,
            plan.variants,
            time_limit,
            memory_limit_mb,
            plan.partial,
            plan.sensors,
        )

    done, resumed, wall = collect(
        plan, work, out=out, jobs=jobs, backend=backend, scheduler=scheduler, progress=progress
    )
    record = assemble(
        plan,
        info,
        done,
        {
            "jobs": jobs,
            "backend": backend,
            "time_limit": time_limit,
            "memory_limit_mb": memory_limit_mb,
            "wall_s": wall,
            "resumed_units": resumed,
        },
    )
    if out:
        save(record, out)
        Path(str(out) + ".partial.jsonl").unlink(missing_ok=True)
    return record


def _resume(partial: Path | None, key: str) -> dict[int, dict]:
    if partial is None:
        return {}
    if not partial.exists():
        partial.parent.mkdir(parents=True, exist_ok=True)
        partial.write_text(json.dumps({"run_key": key}) + "\n")
        return {}
    lines = partial.read_text().splitlines()
    try:
        header = json.loads(lines[0])
    except (IndexError, ValueError):
        raise DatasetError(f"{partial}: not a graspbench partial run; remove it to start afresh") from None
    if header.get("run_key") != key:
        raise DatasetError(
            f"{partial}: a partial run of another task, predictor or parameters; remove it or choose another --out"
        )
    done = {}
    for line in lines[1:]:
        try:
            entry = json.loads(line)
        except ValueError:
            continue  # the line being written when the run was stopped
        done[entry["unit"]] = entry
    # Rewrite what survived, so that a line cut short by the interruption is not appended to.
    partial.write_text("".join(json.dumps(x) + "\n" for x in [header, *done.values()]))
    return done


def _bar(total: int, initial: int, desc: str, enabled: bool):
    from graspbench.utils.progress import progress_bar

    return progress_bar(total=total, initial=initial, desc=desc, unit="fold", enabled=enabled, leave=False)
