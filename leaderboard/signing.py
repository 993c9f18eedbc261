"""Signing and verifying leaderboard records: part digests for content, an Ed25519 signature for trust.

A signed record carries a digest per part — the task definition, the dataset fingerprint, the
splits, the predictor and its card, the submission's code, the metric set and version, the summary,
and every unit (one outer fold of one repeat: its test episodes, labels, predictions, chosen
hyperparameters) — one digest over all parts, and an Ed25519 signature of that digest by the key
that accepted it (``cryptography``'s implementation). :func:`verify_record` recomputes the digests
and names each part that changed, checks the signature with the key the leaderboard trusts,
recomputes the summary from the stored predictions *with the metric set the record was scored with*
(so an edited score is caught, and a metric added later breaks no filed record), and checks the task
against its current definition and the fingerprint against a dataset.

Keys. A leaderboard folder trusts the public keys in its ``keys.json``::

    {"keys": [{"id": "...", "public_key": "<base64, 32 bytes>", "added": "2026-12-15", "retired": null}]}

The signing key is the PEM file named by ``$GRASPBENCH_SIGNING_KEY`` (the maintainers'); without one,
``graspbench submit`` signs with the user's own key (``~/.config/graspbench/signing-key.pem``, made
on first use), which a new leaderboard folder then trusts and a maintained one does not. A new key:
``graspbench leaderboard keygen --out KEY.pem`` writes it and prints the entry to add to
``keys.json``; to rotate, add the new key and set the old one's ``retired`` date: records it signed
before that date still verify, later ones do not.

Examples
--------
>>> part_digest({"a": 1}) == part_digest({"a": 1.0})
False
"""

from __future__ import annotations

import base64
import datetime as _dt
import hashlib
import json
import math
import os
from pathlib import Path

from cryptography.exceptions import InvalidSignature
from cryptography.hazmat.primitives import serialization
from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PrivateKey, Ed25519PublicKey

from graspbench.errors import SubmissionError
from graspbench.harness.results import rescore

KEY_ENV = "GRASPBENCH_SIGNING_KEY"
USER_KEY = Path.home() / ".config" / "graspbench" / "signing-key.pem"
KEYS_FILE = "keys.json"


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
        "metrics": record.get("metrics"),
        "summary": record["summary"],
    }
    if "content" in record["dataset"]:  # records filed since they name their copy: its name, content and standing
        parts["dataset.identity"] = {k: record["dataset"].get(k) for k in ("name", "content", "reference")}
    out = {k: part_digest(v) for k, v in parts.items()}
    out.update({f"units[{i}]": part_digest(u) for i, u in enumerate(record["units"])})
    return out


# --- keys -----------------------------------------------------------------------------------------
def public_text(key: Ed25519PublicKey) -> str:
    raw = key.public_bytes(serialization.Encoding.Raw, serialization.PublicFormat.Raw)
    return base64.b64encode(raw).decode()


def key_id(public: str) -> str:
    return hashlib.sha256(public.encode()).hexdigest()[:12]


def generate_key(path: str | Path) -> dict:
    """Write a new Ed25519 private key (PEM, mode 600) to ``path``; returns its ``keys.json`` entry."""
    path = Path(path)
    if path.exists():
        raise SubmissionError(f"{path}: already exists; graspbench never overwrites a key")
    key = Ed25519PrivateKey.generate()
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "wb") as f:
        f.write(
            key.private_bytes(
                serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8, serialization.NoEncryption()
            )
        )
    public = public_text(key.public_key())
    return {"id": key_id(public), "public_key": public, "added": _dt.date.today().isoformat(), "retired": None}


def load_key(path: str | Path) -> Ed25519PrivateKey:
    path = Path(path)
    try:
        key = serialization.load_pem_private_key(path.read_bytes(), password=None)
    except (OSError, ValueError) as exc:
        raise SubmissionError(f"{path}: not a readable PEM signing key ({exc})") from None
    if not isinstance(key, Ed25519PrivateKey):
        raise SubmissionError(f"{path}: not an Ed25519 key")
    return key


def signing_key() -> tuple[Ed25519PrivateKey, str]:
    """The key submissions are signed with: ``$GRASPBENCH_SIGNING_KEY``, else the user's own (made once)."""
    path = Path(os.environ[KEY_ENV]) if os.environ.get(KEY_ENV) else USER_KEY
    if not path.exists():
        if os.environ.get(KEY_ENV):
            raise SubmissionError(f"{path}: no such signing key (set by ${KEY_ENV})")
        generate_key(path)
    return load_key(path), str(path)


def trusted_keys(folder: str | Path) -> list[dict]:
    path = Path(folder) / KEYS_FILE
    if not path.is_file():
        return []
    try:
        return list(json.loads(path.read_text())["keys"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise SubmissionError(f"{path}: unreadable key list ({exc})") from None


def trust(folder: str | Path, key: Ed25519PrivateKey) -> None:
    """Add ``key``'s public half to a leaderboard folder's ``keys.json`` (for a folder of the user's own)."""
    public = public_text(key.public_key())
    keys = trusted_keys(folder)
    if any(k["public_key"] == public for k in keys):
        return
    keys.append(
        {
            "id": key_id(public),
            "public_key": public,
            "added": _dt.date.today().isoformat(),
            "retired": None,
            "note": "added by graspbench submit for a leaderboard of its own",
        }
    )
    Path(folder).mkdir(parents=True, exist_ok=True)
    (Path(folder) / KEYS_FILE).write_text(json.dumps({"keys": keys}, indent=1) + "\n")


# --- signing and verifying --------------------------------------------------------------------------
def sign(record: dict, key: Ed25519PrivateKey | None = None) -> dict:
    """The record with its ``verification`` block (part digests, their digest and its signature)."""
    parts = _parts(record)
    digest = part_digest(parts)
    block = {"parts": parts, "digest": digest}
    if key is not None:
        public = public_text(key.public_key())
        block["signature"] = {
            "algorithm": "ed25519",
            "key_id": key_id(public),
            "signed": _dt.date.today().isoformat(),
            "value": base64.b64encode(key.sign(digest.encode())).decode(),
        }
    return {**record, "verification": block}


def _signature_problem(block: dict, keys: list[dict]) -> str | None:
    sig = block.get("signature")
    if not sig:
        return "signature: none (the record is not signed by a key)"
    entry = next((k for k in keys if k["id"] == sig.get("key_id")), None)
    if entry is None:
        return f"signature: by key {sig.get('key_id')}, which this leaderboard does not trust (its keys.json)"
    if entry.get("retired") and sig.get("signed", "") > entry["retired"]:
        return f"signature: by key {entry['id']} after it was retired on {entry['retired']}"
    try:
        public = Ed25519PublicKey.from_public_bytes(base64.b64decode(entry["public_key"]))
        public.verify(base64.b64decode(sig["value"]), block["digest"].encode())
    except (InvalidSignature, ValueError, TypeError):
        return "signature: does not match the record's digest (the record or its signature was changed)"
    return None


def _as_today(task: dict) -> dict:
    from graspbench.errors import TaskError
    from graspbench.harness.tasks import Task

    try:
        return Task.from_dict(task).to_dict()
    except TaskError:
        return dict(task)


# How far a score recomputed from the stored predictions may sit from the one filed: another numpy
# or scikit-learn computes a log loss's last bits differently (1-2 float64 steps between the 3.11 and
# 3.12 environments, on 3 of 220 shipped records). The summary itself is a signed part, so an edited
# score is caught there whatever this tolerance.
RESCORE_RTOL = 1e-12


def _same_scores(a, b) -> bool:
    """``a`` and ``b`` have the same keys and items, and floats equal to :data:`RESCORE_RTOL` (NaN equals NaN)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same_scores(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same_scores(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=RESCORE_RTOL, abs_tol=RESCORE_RTOL)
    return type(a) is type(b) and a == b


def verify_record(
    record: dict,
    *,
    tasks: dict | None = None,
    fingerprint: str | None = None,
    keys: list[dict] | None = None,
    rescore_scores: bool = True,
) -> list[str]:
    """Problems with ``record`` (empty when it verifies).

    ``tasks`` maps task ids to their current definitions (:meth:`Task.to_dict`); ``fingerprint``
    is that of the dataset the record claims; ``keys`` the public keys the leaderboard trusts
    (None: the signature is not checked); ``rescore_scores=False`` leaves out recomputing the
    summaries from the stored predictions (the signed parts, predictions included, are still checked).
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
    if keys is not None:
        problem = _signature_problem(block, keys)
        if problem:
            problems.append(problem)
    again = rescore(record) if rescore_scores else record
    if not _same_scores(again["summary"], record["summary"]):
        problems.append("summary does not follow from the stored predictions (with the record's metric version)")
    if not _same_scores(again.get("variant_summary") or {}, record.get("variant_summary") or {}):
        # not a signed part (records signed before it was checked stay valid); its units are
        problems.append("variant_summary does not follow from the stored predictions (a test-time variant's scores)")
    task_id = record["task"]["id"]
    if tasks is not None:
        current = tasks.get(task_id)
        if current is None:
            problems.append(f"task {task_id} is not a known task version")
        else:
            filed = _as_today(record["task"])  # a field added to tasks since takes its default
            keys_ = (set(current) | set(filed)) - {"id"}
            differing = sorted(k for k in keys_ if current.get(k) != filed.get(k))
            if differing:
                problems.append(f"task {task_id} differs from its current definition in {', '.join(differing)}")
    if fingerprint is not None and record["dataset"]["fingerprint"] != fingerprint:
        problems.append(
            f"dataset fingerprint {record['dataset']['fingerprint']} does not match the dataset's {fingerprint}"
        )
    return problems
