"""Signing and verifying leaderboard records.

A signed record carries a digest per part — the task definition, the dataset fingerprint, the
splits, the predictor and its card, the submission's code, the summary, and every unit (one outer
fold of one repeat: its test episodes, labels, predictions, chosen hyperparameters) — and one digest
over all parts. :func:`verify_record` recomputes them and names each part that changed, recomputes
the summary from the stored predictions (so an edited score is caught even if its digest was
re-forged), and checks the task against its current definition and the fingerprint against a dataset.

The digests detect edits; they are not signatures by a key, so they do not prove who ran a
submission. That is what re-running it (``graspbench leaderboard verify --rerun``) is for.

Examples
--------
>>> part_digest({"a": 1}) == part_digest({"a": 1.0})
False
"""

from __future__ import annotations

import hashlib
import json

from graspbench.harness.results import rescore


def part_digest(obj) -> str:
    text = json.dumps(obj, sort_keys=True, allow_nan=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _parts(record: dict) -> dict[str, str]:
    parts = {
        "task": record["task"],
        "dataset.fingerprint": record["dataset"]["fingerprint"],
        "splits": record["splits"],
        "predictor": record["predictor"],
        "submission.code": record.get("submission", {}).get("code"),
        "summary": record["summary"],
    }
    out = {k: part_digest(v) for k, v in parts.items()}
    out.update({f"units[{i}]": part_digest(u) for i, u in enumerate(record["units"])})
    return out


def sign(record: dict) -> dict:
    """The record with its ``verification`` block (part digests and their digest)."""
    parts = _parts(record)
    return {**record, "verification": {"parts": parts, "digest": part_digest(parts)}}


def verify_record(record: dict, *, tasks: dict | None = None, fingerprint: str | None = None) -> list[str]:
    """Problems with ``record`` (empty when it verifies).

    ``tasks`` maps task ids to their current definitions (:meth:`Task.to_dict`); ``fingerprint``
    is that of the dataset the record claims.
    """
    block = record.get("verification")
    if not block:
        return ["not signed (no verification block)"]
    problems = []
    now = _parts(record)
    for key in sorted(set(now) | set(block["parts"]), key=lambda k: (k.startswith("units"), len(k), k)):
        if now.get(key) != block["parts"].get(key):
            where = ""
            if key.startswith("units[") and key in now and key in block["parts"]:
                u = record["units"][int(key[6:-1])]
                where = f" (repeat {u['repeat']}, fold {u['fold']}: its predictions, labels or scores)"
            problems.append(f"{key} changed since the record was signed{where}")
    if part_digest(block["parts"]) != block["digest"]:
        problems.append("verification.digest does not match its parts")
    if part_digest(rescore(record)["summary"]) != part_digest(record["summary"]):
        problems.append("summary does not follow from the stored predictions")
    task_id = record["task"]["id"]
    if tasks is not None:
        current = tasks.get(task_id)
        if current is None:
            problems.append(f"task {task_id} is not a known task version")
        else:
            keys = (set(current) | set(record["task"])) - {"id"}
            differing = sorted(k for k in keys if current.get(k) != record["task"].get(k))
            if differing:
                problems.append(f"task {task_id} differs from its current definition in {', '.join(differing)}")
    if fingerprint is not None and record["dataset"]["fingerprint"] != fingerprint:
        problems.append(
            f"dataset fingerprint {record['dataset']['fingerprint']} does not match the dataset's {fingerprint}"
        )
    return problems
