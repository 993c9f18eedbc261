"""The leaderboard shipped as data: the records committed under ``leaderboard/records/`` verify
(signature by a committed key, scores and every test-time variant's scores recomputed from the
stored fold predictions, the task as defined today, the metric version), are stored compactly,
and every current task has a record of every shipped baseline and floor that may read it (but
those ``leaderboard.refresh.PENDING`` names, with why). The records' total
size is printed (``-s``) and bounded. The page built from them: test_shipped_board.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from graspbench.harness.evaluate import refuse_hidden
from graspbench.harness.tasks import get_task
from graspbench.predictors.registry import make_predictor
from leaderboard.audit import record_files, verify_leaderboard
from leaderboard.refresh import ON_V1_GRID, PENDING, on_v1_grid, pending, shipped_predictors
from leaderboard.site import records_in

ROOT = Path(__file__).resolve().parents[2]
BOARD = ROOT / "leaderboard"
# bytes: the folder must stay small enough to live in the repository. P(stable) takes 4 bytes a value
# (its logit as float32; 2 on the v1 grid, which tied values) and hardly compresses (115,050 distinct
# values in a sensor-shift record's 124,800): the sensor-shift track, 8 sensors x 10 repeats, is most of it.
SIZE_BUDGET = 15_000_000


def _expected() -> dict[str, set[str]]:
    """Per shipped task id, the shipped predictors that may read it (the ones refresh files)."""
    from graspbench.harness.tasks import all_tasks

    out = {}
    for name in all_tasks():
        task = get_task(name)
        if task.deprecated or pending(task.track, "*"):
            continue
        ok = set()
        for spec in shipped_predictors():
            if pending(task.track, spec):
                continue
            try:
                refuse_hidden(make_predictor(spec), task)
            except Exception:  # noqa: BLE001 - it reads what the task hides: refresh files nothing
                continue
            ok.add(spec)
        out[task.id] = ok
    return out


@pytest.mark.both  # every record rescored with the other environment's numpy and scipy
def test_the_committed_records_verify_and_are_small():
    # what the records show by themselves; a dataset regenerated here on another CPU than the reference's
    # (the canary's finding) sits at the records' dataset path with other bytes, and is no evidence either way
    problems, checked = verify_leaderboard(BOARD, report=True, local_data=False, rescore="all")
    assert checked["records"] > 0, "no record is shipped under leaderboard/records/"
    assert checked["rescored"] == checked["records"]  # every record's scores recomputed (vectorised: seconds)
    assert problems == [], "\n".join(problems)
    size = sum(p.stat().st_size for p in record_files(BOARD))
    print(f"\n{checked['records']} committed records, {size / 1e6:.2f} MB in leaderboard/records/")
    assert size < SIZE_BUDGET, f"the committed records take {size / 1e6:.2f} MB, over {SIZE_BUDGET / 1e6:.0f} MB"


def _per_unit_scikit_learn(units, variant, names):
    """The scores of the path verify ran before it was vectorised: scikit-learn's metrics fold by fold."""
    from graspbench.harness.results import unit_scores

    scores = [unit_scores(u, variant) for u in units]
    return {m: np.array([np.nan if s is None else s[m] for s in scores]) for m in names}


@pytest.mark.both  # scikit-learn, the reference, differs between the environments
@pytest.mark.parametrize(
    "which", ["one per track", pytest.param("all", marks=pytest.mark.slow)]
)  # scikit-learn on every fold of every record takes ~2 min on 2 cores (one per task, 36 s): the default
# suite compares one record of each track (every protocol kind, every metric, the test-time variants)
def test_the_vectorised_summaries_are_scikit_learns_on_the_committed_records(which, monkeypatch):
    from graspbench.harness import results

    seen, chosen = set(), []
    for path in record_files(BOARD):
        track = get_task(f"graspbench/{path.parent.name}").track
        if which == "all" or track not in seen:
            seen.add(track)
            chosen.append(path)
    for path in chosen:
        record = results.load(path)
        fast = results.rescore(record)
        with monkeypatch.context() as m:
            m.setattr(results, "_units_scores", _per_unit_scikit_learn)
            slow = results.rescore(record)
        for key in ("summary", "variant_summary"):
            assert _close(fast[key], slow[key]), f"{path}: {key} differs from scikit-learn's"


def _close(a, b, tol=1e-12) -> bool:
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_close(a[k], b[k], tol) for k in a)
    if isinstance(a, float):
        return (np.isnan(a) and np.isnan(b)) or abs(a - b) <= tol * max(1.0, abs(b))
    return a == b


def test_the_committed_records_store_their_predictions_compactly():
    """Filed by refresh: P(stable) in its stored form (the scores recomputed from it), the arrays
    packed; packed as v1 (P on the 1/32768 grid) only where ``ON_V1_GRID`` says why."""
    from graspbench.harness.results import PACKED, PACKED_V1, is_compact, load_with_packing

    kept = set()
    for path in record_files(BOARD):
        record, packing = load_with_packing(path)
        track, spec = get_task(record["task"]["id"]).track, record["submission"]["spec"]
        if packing == PACKED_V1 and on_v1_grid(track, spec):
            kept.add((track, spec))
            continue
        assert packing == PACKED, f"{path}: packed as {packing}"
        assert is_compact(record), f"{path}: P(stable) not in its stored form"
    declared = {(track, spec) for track, per in ON_V1_GRID.items() for spec in per}
    assert kept == declared, f"ON_V1_GRID names {sorted(declared - kept)} with no v1 record left: drop them"


def test_what_is_pending_names_a_current_track_and_a_shipped_predictor_and_says_why():
    from graspbench.harness.tasks import all_tasks

    tracks = {t.track for t in all_tasks().values() if not t.deprecated}
    names = set(shipped_predictors()) | {"*"}
    assert all(track in tracks for track in PENDING), PENDING
    assert all(name in names and why for per in PENDING.values() for name, why in per.items()), PENDING


def test_every_shipped_task_has_every_baseline_and_floor():
    filed: dict[str, set[str]] = {}
    for record in records_in(BOARD / "records"):
        filed.setdefault(record["task"]["id"], set()).add(record["submission"]["spec"])
    expected = _expected()
    assert expected, "no current task"
    missing = {task: sorted(names - filed.get(task, set())) for task, names in expected.items()}
    assert not any(missing.values()), f"records missing: { {t: m for t, m in missing.items() if m} }"


def test_a_changed_variant_score_is_caught():
    from graspbench.harness.results import load
    from leaderboard.signing import trusted_keys, verify_record

    (path,) = [p for p in record_files(BOARD) if "sensor-shift-soft" in str(p) and "floor-majority" in p.name]
    record = load(path)
    assert verify_record(record, keys=trusted_keys(BOARD)) == []
    record["variant_summary"]["sensor_dead"][""]["balanced_accuracy"]["mean"] += 0.1
    problems = verify_record(record, keys=trusted_keys(BOARD))
    assert problems == ["variant_summary does not follow from the stored predictions (a test-time variant's scores)"]
