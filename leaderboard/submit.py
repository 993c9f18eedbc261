"""``graspbench submit``: a predictor from a file or an entry point to signed records on a leaderboard.

The parent process never imports the submitted code. It draws (or loads) every task's stored
splits, then runs :mod:`leaderboard.ingest` in the sandbox (:mod:`leaderboard.sandbox`: no
network, the dataset, split store and leaderboard read-only, wall-clock / memory / process limits),
which checks the card, runs ``check_predictor`` and the harness, and writes records to a scratch
folder. Back in the parent, a submission whose process passed a limit, exited with an error or
left any fold failed is refused with its message and nothing is written. Otherwise each record
gets the submission block (spec, sha256 of each code file, what the sandbox isolated) and its
digests (:mod:`leaderboard.signing`), and is moved into the leaderboard folder::

    <leaderboard>/records/<task name>-v<version>/<predictor name>-<predictor version>.json
    <leaderboard>/tasks/<task name>-v<version>.json     # the definition of a task that is not shipped

The built-in baselines are submitted the same way (``graspbench submit svm --task ...``).
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

from graspbench.errors import SubmissionError
from graspbench.harness.results import load as load_record
from graspbench.harness.results import save
from graspbench.harness.tasks import TASKS, Task, get_task, resolve_data, split_path
from graspbench.hub.fetch import sha256_of
from graspbench.predictors.checks import small_dataset
from leaderboard import sandbox
from leaderboard.signing import sign

DEFAULT_TIME_LIMIT = 4 * 3600.0
DEFAULT_MEMORY_MB = 8000.0


def record_path(leaderboard: Path, task_id: str, predictor: str, version: str) -> Path:
    return Path(leaderboard) / "records" / task_id.removeprefix("graspbench/") / f"{predictor}-{version}.json"


def task_definitions(leaderboard: str | Path) -> dict[str, dict]:
    """Every task a leaderboard may hold: the shipped ones and those in ``<leaderboard>/tasks``."""
    out = {tid: t.to_dict() for tid, t in TASKS.items()}
    for path in sorted((Path(leaderboard) / "tasks").glob("*.json")):
        task = Task.from_dict(json.loads(path.read_text()))
        out.setdefault(task.id, task.to_dict())
    return out


def submit(
    spec: str,
    tasks: list,
    *,
    data=None,
    leaderboard: str | Path = "leaderboard",
    repeats: int | None = None,
    jobs: int = 1,
    time_limit: float = DEFAULT_TIME_LIMIT,
    memory_limit_mb: float = DEFAULT_MEMORY_MB,
    fold_time_limit: float | None = None,
    fold_memory_limit_mb: float | None = None,
    split_store: str | Path | None = None,
    progress: bool = False,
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
        The leaderboard folder records are filed in.
    repeats : int, optional
        Score on the first R repeats (default: the predictor's budget, else every repeat).
    jobs : int
        Parallel folds inside the sandbox.
    time_limit, memory_limit_mb : float
        Wall-clock seconds and MB of resident memory for the whole submission.
    fold_time_limit, fold_memory_limit_mb : float, optional
        The same per fold (a fold past them is recorded as failed).
    split_store : str or Path, optional
        Where splits are stored (default ``$GRASPBENCH_SPLITS``).
    progress : bool
        Echo the sandbox's progress bars.

    Returns
    -------
    list of Path
        The filed records, one per task.
    """
    leaderboard = Path(leaderboard)
    if ".py:" in spec:  # a file: recorded by absolute path, so the record can be re-run from anywhere
        path, _, cls = spec.rpartition(":")
        spec = f"{Path(path).resolve()}:{cls}"
    tasks = [t if isinstance(t, Task) else get_task(t) for t in tasks]
    opened = {}
    for task in tasks:
        dataset = resolve_data(task, data)
        opened.setdefault(dataset.root.resolve(), dataset)
    if len(opened) != 1:
        raise SubmissionError(
            f"{spec}: the tasks name different datasets ({', '.join(map(str, opened))}); submit them separately"
        )
    ((root, dataset),) = opened.items()
    for task in tasks:  # drawn here, by graspbench, before the submission can see the store
        task.splits(task.select(dataset), store=split_store)
    store = split_path(tasks[0], root, split_store).parent.parent
    check_data = small_dataset().root  # check_predictor's data, written once per process by graspbench
    scratch = Path(tempfile.mkdtemp(prefix="graspbench-submission-"))
    try:
        request = {
            "predictor": spec,
            "tasks": [t.to_dict() for t in tasks],
            "data": str(root),
            "scratch": str(scratch),
            "split_store": str(store),
            "repeats": repeats,
            "jobs": jobs,
            "fold_time_limit": fold_time_limit,
            "fold_memory_limit_mb": fold_memory_limit_mb,
            "progress": progress,
            "check_data": str(check_data),
        }
        (scratch / "request.json").write_text(json.dumps(request))
        leaderboard.mkdir(parents=True, exist_ok=True)
        env = {**os.environ, "HF_HUB_OFFLINE": "1", "PYTHONPATH": os.pathsep.join(sys.path)}
        outcome = sandbox.run(
            [sys.executable, "-m", "leaderboard.ingest", str(scratch / "request.json")],
            read_only=[root, store, leaderboard.resolve(), check_data],
            time_limit=time_limit,
            memory_limit_mb=memory_limit_mb,
            env=env,
            echo_stderr=sys.stderr if progress else None,
        )
        if not outcome.ok:
            why = outcome.reason or (outcome.stderr.strip().splitlines() or [f"exit code {outcome.returncode}"])[-1]
            raise SubmissionError(f"{spec}: submission ended: {why}; nothing was written to {leaderboard}")
        code = json.loads((scratch / "code.json").read_text())
        files = {f: sha256_of(Path(f)) for f in code["files"] if Path(f).is_file()}
        records = [load_record(scratch / f"{i}.json") for i in range(len(tasks))]
        for task, record in zip(tasks, records):
            if record["failed"]:
                first = record["failed"][0]
                raise SubmissionError(
                    f"{spec}: {len(record['failed'])} of {len(record['units'])} folds failed on "
                    f"{task.id} (first, repeat {first['repeat']} fold {first['fold']}: "
                    f"{first['message']}); nothing was written to {leaderboard}"
                )
        written = []
        for task, record in zip(tasks, records):
            record["submission"] = {
                "spec": spec,
                "class": code["class"],
                "code": files,
                "isolation": sandbox.isolation(),
                "sandbox": {
                    "wall_s": outcome.wall_s,
                    "peak_mb": outcome.peak_mb,
                    "time_limit": time_limit,
                    "memory_limit_mb": memory_limit_mb,
                },
            }
            card = record["predictor"]["card"]
            if task.id not in TASKS:
                save(task.to_dict(), leaderboard / "tasks" / f"{task.name}-v{task.version}.json")
            written.append(save(sign(record), record_path(leaderboard, task.id, card["name"], card["version"])))
        return written
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
