"""``graspbench leaderboard verify``: every record of a leaderboard checked, optionally by re-running it.

Each record is checked by :func:`leaderboard.signing.verify_record` against the task definitions the
leaderboard may hold (:func:`leaderboard.submit.task_definitions`) and the fingerprint of its dataset
(``--data``, else the dataset path the record names, when it is there). With ``rerun``, each
submission is run again through :func:`leaderboard.submit.submit` on the same task, splits and
repeats, and its main score must lie within the protocol's noise of the recorded one: within two
standard errors of the difference of the two means over repeats (exactly equal when a protocol has
a single repeat and the predictor is deterministic, as every shipped baseline is).
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

from graspbench.data.fingerprint import fingerprint
from graspbench.harness.results import load, main_score
from graspbench.harness.tasks import Task
from leaderboard.signing import verify_record
from leaderboard.submit import submit, task_definitions


def _reproduces(a: dict, b: dict) -> bool:
    sa, sb = main_score(a), main_score(b)
    se = math.sqrt(sa["std"] ** 2 / max(sa["n"], 1) + sb["std"] ** 2 / max(sb["n"], 1))
    return abs(sa["mean"] - sb["mean"]) <= 2 * se + 1e-9


def verify_leaderboard(folder: Path, *, data: str | None = None, rerun: bool = False) -> list[str]:
    """One line per problem, ``<record file>: <problem>``; empty when everything verifies."""
    tasks = task_definitions(folder)
    given = fingerprint(data) if data else None
    out = []
    for path in sorted((folder / "records").rglob("*.json")):
        record = load(path)
        claimed = Path(record["dataset"]["path"])
        fp = (
            given
            if given is not None
            else (fingerprint(claimed) if (claimed / "meta" / "info.json").is_file() else None)
        )
        problems = verify_record(record, tasks=tasks, fingerprint=fp)
        if rerun and not problems:
            task = Task.from_dict({k: v for k, v in record["task"].items() if k != "id"})
            with tempfile.TemporaryDirectory() as tmp:
                (again,) = submit(
                    record["submission"]["spec"],
                    [task],
                    data=data or claimed,
                    leaderboard=tmp,
                    repeats=record["splits"]["repeats"],
                )
                fresh = load(again)
            if not _reproduces(record, fresh):
                problems.append(
                    f"re-run main score {main_score(fresh)['mean']:.4f} is not within the protocol's noise "
                    f"of the recorded {main_score(record)['mean']:.4f}"
                )
        out += [f"{path}: {p}" for p in problems]
    return out
