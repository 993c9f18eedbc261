"""``graspbench submit``: a predictor from a file or an entry point to signed records on a leaderboard.

The scoring side (this module, trusted) and the ingestion side (:mod:`leaderboard.ingest`, the
submitted code, in :mod:`leaderboard.sandbox`) never share a process, as Codabench separates its
ingestion and scoring programs. This side:

1. checks every task's options before any work (dataset, repeats, what the predictor reads);
2. draws (or loads) every task's stored splits;
3. asks a sandbox to *describe* the predictor (card, parameters, grid, modalities; its
   ``check_predictor`` run on the synthetic check data) — the parent never imports submitted code;
4. writes, per task, a label-blind copy of the task's episodes (:mod:`graspbench.data.blind`)
   holding only the modalities the predictor reads and no outcome;
5. runs every unit in a sandbox of its own, giving it that unit's training targets only and its
   test positions, and gets back predictions; checks them, joins them with the test labels it
   alone holds, and scores them into the same result record ``graspbench evaluate`` writes;
6. refuses the submission if any sandbox passed a limit or failed (nothing is written), else signs
   each record (:mod:`leaderboard.signing`) and files it::

    <leaderboard>/records/<task name>-v<version>/<predictor name>-<predictor version>.json
    <leaderboard>/tasks/<task name>-v<version>.json     # the definition of a task that is not shipped

The built-in baselines go the same way (``graspbench submit svm --task ...``), as does ``verify
--rerun``. ``isolate=False`` is for a local trial run only: the record says it was not isolated.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from graspbench.data.blind import write_blind_copy
from graspbench.errors import GraspbenchError, ModalityError, SubmissionError
from graspbench.harness.evaluate import PredictorInfo, assemble, collect, plan_run, unit_entry
from graspbench.harness.results import save
from graspbench.harness.tasks import TASKS, Task, get_task, resolve_data
from graspbench.hub.download import describe_generation, reference_standing
from graspbench.hub.fetch import sha256_of
from graspbench.predictors.checks import small_dataset
from leaderboard import is_shipped_board, sandbox
from leaderboard.signing import sign, signing_key, trust, trusted_keys

DEFAULT_TIME_LIMIT = 4 * 3600.0
DEFAULT_MEMORY_MB = 8000.0


def record_path(leaderboard: Path, task_id: str, predictor: str, version: str) -> Path:
    return Path(leaderboard) / "records" / task_id.removeprefix("graspbench/") / f"{predictor}-{version}.json"


def task_definitions(leaderboard: str | Path) -> dict[str, dict]:
    """Every task a leaderboard may hold: the shipped ones and those in ``<leaderboard>/tasks``."""
    out = {tid: t.to_dict() for tid, t in TASKS.items()}
    for path in sorted((Path(leaderboard) / "tasks").glob("*.json")):
        task = Task.from_dict(json.loads(path.read_text()), source=str(path))
        out.setdefault(task.id, task.to_dict())
    return out


class _Sandboxed:
    """Runs ingestion requests, each in a fresh sandbox with its own scratch, within one budget."""

    def __init__(
        self,
        spec: str,
        read_only: list[Path],
        *,
        deadline: float,
        time_limit: float,
        memory_limit_mb: float,
        isolate: bool,
        echo=None,
    ):
        self.spec, self.read_only, self.deadline, self.time_limit = spec, read_only, deadline, time_limit
        self.memory_limit_mb, self.isolate, self.echo = memory_limit_mb, isolate, echo
        self.peak_mb = 0.0
        self.runs = 0

    def ask(self, request: dict, extra_read_only: list[Path] = ()) -> dict:
        scratch = Path(tempfile.mkdtemp(prefix="graspbench-sandbox-"))
        try:
            (scratch / "request.json").write_text(json.dumps({**request, "predictor": self.spec}))
            left = self.deadline - time.monotonic()
            over = f"exceeded the submission's wall-clock limit of {self.time_limit:g} s"
            if left <= 0:
                raise SubmissionError(over)
            outcome = sandbox.run(
                [sys.executable, "-m", "leaderboard.ingest", str(scratch / "request.json")],
                scratch=scratch,
                read_only=[*self.read_only, *extra_read_only],
                time_limit=left,
                memory_limit_mb=self.memory_limit_mb,
                isolate=self.isolate,
                echo_stderr=self.echo,
            )
            self.peak_mb = max(self.peak_mb, outcome.peak_mb)
            self.runs += 1
            if not outcome.ok:
                lines = [x for x in outcome.stderr.strip().splitlines() if x.strip()]
                why = outcome.reason or (lines[-1] if lines else f"exit code {outcome.returncode}")
                if outcome.reason and outcome.reason.startswith("exceeded the wall-clock"):
                    why = over
                raise SubmissionError(why)
            try:
                return json.loads((scratch / "answer.json").read_text())
            except (OSError, ValueError):
                raise SubmissionError("the sandbox gave no answer") from None
        finally:
            shutil.rmtree(scratch, ignore_errors=True)


ANSWER_KEYS = ("pred", "p", "variants", "params", "inner_means", "select_s", "fit_s", "predict_s")


def _predictions_problem(block, n_test: int, what: str) -> str | None:
    try:
        p, pred = np.asarray(block["p"], float), np.asarray(block["pred"])
    except (KeyError, TypeError, ValueError):
        return f"the unit's answer has no {what}"
    if p.shape != (n_test,) or pred.shape != (n_test,):
        return f"the unit answered {p.size} {what} for {n_test} test episodes"
    if not np.all(np.isfinite(p)) or p.min() < 0 or p.max() > 1 or not np.isin(pred, (0, 1)).all():
        return f"the unit's {what} are not probabilities and 0/1 labels"
    return None


def _checked(answer: dict, n_test: int) -> tuple[bool, object]:
    """The trusted side's own check of what an untrusted unit returned; only the answer's known
    keys are kept (an answer cannot overwrite the labels or episodes the parent joins to it)."""
    if not isinstance(answer, dict):
        return False, "the unit's answer is not a table"
    problem = _predictions_problem(answer, n_test, "predictions")
    variants = answer.get("variants", {})
    if problem is None and not isinstance(variants, dict):
        problem = "the unit's variants are not a table"
    for name, block in variants.items() if problem is None else ():
        problem = problem or _predictions_problem(block, n_test, f"{name} predictions")
    if problem:
        return False, problem
    kept = {k: answer[k] for k in ANSWER_KEYS if k in answer}
    kept["variants"] = {
        str(k): {"pred": list(map(int, v["pred"])), "p": list(map(float, v["p"]))} for k, v in variants.items()
    }
    kept["pred"], kept["p"] = [int(x) for x in answer["pred"]], [float(x) for x in answer["p"]]
    return True, kept


def _unit_request(plan, u: int, blind: Path, info: PredictorInfo) -> dict:
    s = plan.splits
    train, test = s.train(u), s.test(u)
    return {
        "kind": "unit",
        "data": str(blind),
        "modalities": list(info.modalities),
        "train": train.tolist(),
        "test": test.tolist(),
        "y_train": plan.y[train].astype(int).tolist(),
        "folds": [[a.tolist(), b.tolist()] for a, b in s.inner_folds(u)],
        "metric": plan.task.main_score,
        "variants": [list(v) for v in plan.variants],
        "partial": plan.partial,
        "sensors": [list(x) for x in plan.sensors],
    }


def refuse_other_data(spec: str, tasks: list[Task], root: Path, leaderboard: Path) -> None:
    """Raise when ``leaderboard`` is the shipped records' folder and ``root`` is not the reference
    data of every task's dataset: that page ranks the reference copy only, so a record on a user's
    own recording is refused there before any work (any other folder files it, labelled)."""
    if not is_shipped_board(leaderboard):
        return
    for task in tasks:
        standing = reference_standing(task.dataset, root)
        if standing["reference"] is None:
            raise SubmissionError(
                f"{spec}: {root} is {describe_generation(task.dataset, None)} (fingerprint "
                f"{standing['fingerprint']}, content {standing['content']}), and {leaderboard} is the shipped "
                f"leaderboard, which files records on its tasks' reference data only: submit to a leaderboard "
                f"of your own (--leaderboard DIR), where the record says which copy it was scored on; nothing was run"
            )


def submit(
    spec: str,
    tasks: list,
    *,
    data=None,
    leaderboard: str | Path = "my-leaderboard",
    repeats: int | None = None,
    jobs: int = 1,
    time_limit: float = DEFAULT_TIME_LIMIT,
    memory_limit_mb: float = DEFAULT_MEMORY_MB,
    fold_time_limit: float | None = None,
    fold_memory_limit_mb: float | None = None,
    split_store: str | Path | None = None,
    progress: bool = False,
    isolate: bool = True,
) -> list[Path]:
    """Run the submission ``spec`` on ``tasks`` in the sandbox and file its signed records.

    Parameters
    ----------
    spec : str
        An installed predictor's name or ``path/to/file.py:Class``.
    tasks : list
        Task ids, task files or :class:`~graspbench.harness.tasks.Task` objects (one dataset for all).
    data : str or Path, optional
        The tasks' dataset (default: ``$GRASPBENCH_DATA/<dataset>`` or the downloaded copy).
    leaderboard : str or Path
        The leaderboard folder records are filed in (default ``./my-leaderboard``). The shipped
        records' folder (:data:`leaderboard.SHIPPED_BOARD`) takes records on each task's reference
        data only; any other folder files a record on another copy, which says so.
    repeats : int, optional
        Score on the first R repeats (default: the predictor's budget, else every repeat).
    jobs : int
        Units run in parallel, each in a sandbox of its own.
    time_limit, memory_limit_mb : float
        Wall-clock seconds for the whole submission, and MB of resident memory for each sandbox.
    fold_time_limit, fold_memory_limit_mb : float, optional
        The same per unit (a unit past them fails, and so the submission).
    split_store : str or Path, optional
        Where splits are stored (default ``$GRASPBENCH_SPLITS``).
    progress : bool
        Show progress.
    isolate : bool
        False only for a local trial run without bubblewrap (its records say so).

    Returns
    -------
    list of Path
        The filed records, one per task.
    """
    deadline = time.monotonic() + time_limit
    leaderboard = Path(leaderboard)
    if isolate and sandbox.isolation_problem():
        raise SubmissionError(
            f"{spec}: cannot isolate the submission: {sandbox.isolation_problem()}; "
            "nothing was run (a local trial run may pass isolate=False / --unisolated)"
        )
    if ".py:" in spec:  # a file: recorded by absolute path, so the record can be re-run from anywhere
        path, _, cls = spec.rpartition(":")
        spec = f"{Path(path).resolve()}:{cls}"
    tasks = [t if isinstance(t, Task) else get_task(t) for t in tasks]
    opened = {}
    for task in tasks:  # every task's options, before any work
        dataset = resolve_data(task, data)
        opened.setdefault(dataset.root.resolve(), dataset)
    if len(opened) != 1:
        raise SubmissionError(
            f"{spec}: the tasks name different datasets ({', '.join(map(str, opened))}); submit them separately"
        )
    ((root, dataset),) = opened.items()
    refuse_other_data(spec, tasks, root, leaderboard)
    code_dir = [Path(spec.rpartition(":")[0]).parent] if ".py:" in spec else []
    check_data = small_dataset().root
    box = _Sandboxed(
        spec,
        code_dir,
        deadline=deadline,
        time_limit=time_limit,
        memory_limit_mb=memory_limit_mb,
        isolate=isolate,
        echo=sys.stderr if progress else None,
    )
    try:
        described = box.ask({"kind": "describe", "check_data": str(check_data)}, [check_data])
    except SubmissionError as exc:
        raise SubmissionError(f"{spec}: {exc}; nothing was written to {leaderboard}") from None
    info = PredictorInfo(**{**described["info"], "modalities": tuple(described["info"]["modalities"])})
    plans = []
    for task in tasks:
        try:
            plans.append(
                plan_run(
                    info,
                    task,
                    dataset,
                    repeats=repeats,
                    partial="predict_proba_partial" in described["capabilities"],
                    split_store=split_store,
                )
            )
        except (ModalityError, GraspbenchError) as exc:
            raise SubmissionError(f"{spec}: {exc}; nothing was run") from None
    work_dir = Path(tempfile.mkdtemp(prefix="graspbench-submission-"))
    records = []
    try:
        for plan in plans:
            blind = write_blind_copy(
                plan.X,
                work_dir / f"{plan.task.name}-v{plan.task.version}",
                modalities=info.modalities,
                contacts=plan.task.sensor_shift is not None,
            )

            def work(u, plan=plan, blind=blind):
                start = time.perf_counter()
                try:
                    outcome = _checked(box.ask(_unit_request(plan, u, blind, info), [blind]), len(plan.splits.test(u)))
                except SubmissionError as exc:
                    outcome = (False, str(exc))
                return unit_entry(plan, u, outcome, time.perf_counter() - start)

            done, resumed, wall = collect(plan, work, jobs=jobs, backend="threading", progress=progress)
            record = assemble(
                plan,
                info,
                done,
                {
                    "jobs": jobs,
                    "backend": "sandbox",
                    "time_limit": fold_time_limit,
                    "memory_limit_mb": fold_memory_limit_mb,
                    "wall_s": wall,
                    "resumed_units": resumed,
                },
            )
            if record["failed"]:
                first = record["failed"][0]
                raise SubmissionError(
                    f"{spec}: {len(record['failed'])} of {len(record['units'])} folds failed on "
                    f"{plan.task.id} (first, repeat {first['repeat']} fold {first['fold']}: "
                    f"{first['message']}); nothing was written to {leaderboard}"
                )
            records.append(record)
    finally:
        shutil.rmtree(work_dir, ignore_errors=True)
    key, _ = signing_key()
    if not trusted_keys(leaderboard):  # a leaderboard of the user's own: it trusts the user's key
        trust(leaderboard, key)
    files = {f: sha256_of(Path(f)) for f in described["files"] if Path(f).is_file()}
    written = []
    for plan, record in zip(plans, records):
        record["submission"] = {
            "spec": spec,
            "class": described["class"],
            "code": files,
            "isolation": sandbox.isolation() if isolate else {"tool": "NOT isolated: a local trial run"},
            "sandbox": {
                "runs": box.runs,
                "peak_mb": box.peak_mb,
                "time_limit": time_limit,
                "memory_limit_mb": memory_limit_mb,
            },
        }
        card = record["predictor"]["card"]
        if plan.task.id not in TASKS:
            save(plan.task.to_dict(), leaderboard / "tasks" / f"{plan.task.name}-v{plan.task.version}.json")
        written.append(save(sign(record, key), record_path(leaderboard, plan.task.id, card["name"], card["version"])))
    return written
