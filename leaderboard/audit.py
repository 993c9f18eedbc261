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
from graspbench.harness.results import data_generation, load, main_score
from graspbench.harness.tasks import Task
from graspbench.hub.download import cached_copy, describe_generation, reference_generation
from leaderboard import is_shipped_board
from leaderboard.signing import trusted_keys, verify_record
from leaderboard.submit import submit, task_definitions


def _reproduces(a: dict, b: dict) -> bool:
    sa, sb = main_score(a), main_score(b)
    se = math.sqrt(sa["std"] ** 2 / max(sa["n"], 1) + sb["std"] ** 2 / max(sb["n"], 1))
    return abs(sa["mean"] - sb["mean"]) <= 2 * se + 1e-9


def record_files(folder: Path) -> list[Path]:
    """Every filed record of a leaderboard folder (plain or gzipped JSON)."""
    records = Path(folder) / "records"
    return sorted([*records.rglob("*.json"), *records.rglob("*.json.gz")])


def _rerun(record: dict, data) -> dict:
    """The record's predictor on the record's task and splits again: in the sandbox for a submission,
    in process for a shipped predictor the maintainers scored there (its record says which)."""
    task = Task.from_dict({k: v for k, v in record["task"].items() if k != "id"})
    repeats = record["splits"]["repeats"]
    if record.get("submission", {}).get("scored") == "in process":
        from graspbench.harness.evaluate import evaluate
        from graspbench.predictors.registry import make_predictor

        return evaluate(make_predictor(record["submission"]["spec"]), task, data, repeats=repeats)
    with tempfile.TemporaryDirectory() as tmp:
        (again,) = submit(record["submission"]["spec"], [task], data=data, leaderboard=tmp, repeats=repeats)
        return load(again)


def signed_records(folder: Path) -> tuple[list[tuple[Path, dict]], list[str]]:
    """The records of a leaderboard folder that verify as filed (every signed part, and the signature
    against the folder's trusted keys; the scores are not recomputed), as ``(file, record)``, and one
    line per record left out. What ``leaderboard build`` renders and ``rescore`` may re-sign: a record
    edited after signing never reaches a page, nor a new signature."""
    keys, kept, left_out = trusted_keys(folder), [], []
    for path in record_files(folder):
        record = load(path)
        problems = verify_record(record, keys=keys, rescore_scores=False)
        if problems:
            left_out.append(f"{path}: {problems[0]}")
        else:
            kept.append((path, record))
    return kept, left_out


RESCORE = ("all", "one per task")


def verify_leaderboard(
    folder: Path,
    *,
    data: str | None = None,
    rerun: bool = False,
    report: bool = False,
    local_data: bool = True,
    rescore: str = "all",
):
    """One line per problem, ``<record file>: <problem>``; empty when everything verifies.

    With ``report``, also what was checked: ``(problems, {"records", "keys", "fingerprints", "rescored",
    "other data"})``, the last the lines of records scored on a copy that is not their dataset's
    reference data (a problem in the shipped folder, which files reference data only; elsewhere
    labelled, never ranked among reference entries).
    ``local_data=False`` leaves out the comparison with the local copy of a record's dataset (a copy
    regenerated on another CPU has other bytes: the records cannot be checked against it).
    ``rescore="one per task"`` recomputes the scores of each task's first record only (about 1 s a
    record, sklearn's metrics on every fold); every record's signed parts are checked either way.
    """
    if rescore not in RESCORE:
        raise ValueError(f"rescore={rescore!r}: expected one of {', '.join(RESCORE)}")
    folder = Path(folder)
    tasks = task_definitions(folder)
    keys = trusted_keys(folder)
    given = fingerprint(data) if data else None
    out, fingerprints, files, rescored, n_rescored = [], 0, record_files(folder), set(), 0
    other_data, shipped = [], is_shipped_board(folder)
    for path in files:
        record = load(path)
        scores_too = rescore == "all" or record["task"]["id"] not in rescored
        rescored.add(record["task"]["id"])
        n_rescored += scores_too
        name = record["task"]["dataset"]
        generation = data_generation(record)
        # the local copy of the record's dataset, when this machine's is the same reference copy (an
        # earlier reference copy, or a user's own recording, is not compared with today's cache)
        claimed = cached_copy(name) if local_data and given is None and generation is not None else None
        if claimed is not None and generation != reference_generation(name, fingerprint(claimed)):
            claimed = None
        fp = given if given is not None else (fingerprint(claimed) if claimed is not None else None)
        fingerprints += fp is not None
        problems = verify_record(record, tasks=tasks, fingerprint=fp, keys=keys, rescore_scores=scores_too)
        if record["dataset"].get("name", name) != name:
            problems.append(f"dataset.name {record['dataset']['name']} is not the task's dataset {name}")
        said = record["dataset"].get("reference")
        if "content" in record["dataset"] and (said is None) != (generation is None):
            problems.append(
                f"the record says it was scored on {describe_generation(name, said)}, "
                f"but references.json now makes its copy {describe_generation(name, generation)}"
            )
        if generation is None:
            line = (
                f"scored on {describe_generation(name, None)} (fingerprint {record['dataset']['fingerprint']}"
                f"{', content ' + record['dataset']['content'] if record['dataset'].get('content') else ''}): "
                "no page ranks it among reference entries"
            )
            if shipped:
                problems.append(line + "; the shipped leaderboard files reference data only")
            else:
                other_data.append(f"{path}: {line}")
        if rerun and not problems:
            fresh = _rerun(record, data or claimed)  # None: the task's own resolution finds the copy
            if not _reproduces(record, fresh):
                problems.append(
                    f"re-run main score {main_score(fresh)['mean']:.4f} is not within the protocol's noise "
                    f"of the recorded {main_score(record)['mean']:.4f}"
                )
        out += [f"{path}: {p}" for p in problems]
    if report:
        return out, {
            "records": len(files),
            "keys": len(keys),
            "fingerprints": fingerprints,
            "rescored": n_rescored,
            "other data": other_data,
        }
    return out


def rescore_leaderboard(folder: Path) -> list[str]:
    """Score every filed record again with today's metric set and version, and re-sign it (the
    explicit step after a metric is added; verifying never re-scores). Every record must verify as
    filed (its parts and its signature against the folder's trusted keys) before any is re-signed:
    re-signing an edited record would make the edit valid. Nothing is written when one does not."""
    from graspbench.errors import SubmissionError
    from graspbench.harness.results import rescore, save
    from leaderboard.signing import sign, signing_key

    kept, left_out = signed_records(folder)
    if left_out:
        raise SubmissionError(f"{left_out[0]}; not re-signed, nothing was written")
    key, where = signing_key()
    lines = []
    for path, record in kept:
        before = record.get("metrics", {"version": 1})["version"]
        again = sign(rescore({k: v for k, v in record.items() if k != "verification"}, upgrade=True), key)
        save(again, path)
        lines.append(f"{path}: metric version {before} -> {again['metrics']['version']}, signed with {where}")
    return lines
