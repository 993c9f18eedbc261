"""The maintainers' refresh of the shipped leaderboard: every baseline and floor on every current task.

    GRASPBENCH_SIGNING_KEY=maintainer-key.pem python -m leaderboard.refresh [--track hierarchy ...]
        [--task T ...] [--jobs 2] [--max-repeats R] [--leaderboard leaderboard]

Each shipped predictor whose card kind is ``baseline`` or ``floor`` and that reads only what a
task allows is scored on the task's stored splits at the repeats its card budgets (every stored
repeat without a budget), in process by :func:`graspbench.harness.evaluate.evaluate`: these are
the package's own predictors, and the sandbox gives them the very same fold predictions
(``tests/leaderboard/test_cheats.py`` holds it to that). Each record is signed with the
maintainers' key and filed compactly as ``<leaderboard>/records/<task>/<name>-<version>.json.gz``:
P(stable) as the float32 of its logit, the scores recomputed from the stored values
(:func:`graspbench.harness.results.compacted`), the arrays packed, gzipped. A record already filed
for the same task, predictor version, dataset fingerprint and repeats is kept (put in that form
and signed again if it was filed at full precision); one packed as v1 (P on a 1/32768 grid) is
scored again unless ``ON_V1_GRID`` keeps it, with why. The datasets are the tasks'
catalogue copies (``graspbench download NAME --regenerate`` first).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from graspbench.harness.evaluate import evaluate, refuse_hidden
from graspbench.harness.results import PACKED_V1, compacted, is_compact, load, load_with_packing, main_score, save
from graspbench.harness.tasks import all_tasks, resolve_data
from graspbench.predictors.registry import available_predictors, make_predictor
from leaderboard.signing import sign, signing_key

SHIPPED_KINDS = ("baseline", "floor")
# Records not committed yet, and why: per track, the shipped predictors whose records on it are
# pending ("*": the whole track, which refresh then skips unless named). tests/leaderboard/
# test_shipped_records.py holds every other (current task, shipped predictor that may read it) to a
# committed record.
PENDING: dict[str, dict[str, str]] = {}


# Records still packed as v1 (P(stable) on a 1/32768 grid, which tied probabilities crowded near 0, 0.5
# or 1: docs/predictors.md measures what it moved), per track and predictor, and why. Nothing else
# of v1 is kept: refresh scores such a record again, since the full-precision values are gone.
ON_V1_GRID: dict[str, dict[str, str]] = {
    "sensor-shift": {
        "hmm": "the two-HMM's records on coarse, nonlinear and dead were filed on the v1 grid only; re-filing "
        "one is a re-run, 34-44 min here (delete it, then `python -m leaderboard.refresh --track sensor-shift "
        "--predictor hmm --task T`)",
        "gru": "the GRU's records on nonlinear, dead, misaligned and randomised were filed on the v1 grid only; "
        "re-filing one is a re-run, 4-20 min here (as the two-HMM's)",
    },
}


def on_v1_grid(track: str, predictor: str) -> str | None:
    """Why the records of ``predictor`` on ``track`` may stay packed as v1 (None: they may not)."""
    return ON_V1_GRID.get(track, {}).get(predictor)


def pending(track: str, predictor: str) -> str | None:
    """Why the records of ``predictor`` on ``track`` are not committed (None: they must be)."""
    why = PENDING.get(track, {})
    return why.get("*") or why.get(predictor)


def shipped_predictors() -> list[str]:
    return [name for name in available_predictors() if make_predictor(name).card.kind in SHIPPED_KINDS]


def record_file(folder: Path, task, predictor) -> Path:
    card = predictor.card
    return folder / "records" / f"{task.name}-v{task.version}" / f"{card.name}-{card.version}.json.gz"


def refresh(
    folder: Path, tasks, names, *, jobs: int = 2, max_repeats: int | None = None, progress: bool = True
) -> list[Path]:
    key, where = signing_key()
    written = []
    for task in tasks:
        dataset = resolve_data(task, None)
        fingerprint = _fingerprint(dataset)
        for name in names:
            predictor = make_predictor(name)
            try:
                refuse_hidden(predictor, task)
            except Exception:  # noqa: BLE001 - it reads what the task hides: no record
                continue
            path = record_file(folder, task, predictor)
            repeats = _repeats(predictor, task, max_repeats)
            action = filed_action(path, task, name, fingerprint, repeats)
            if action != "score":
                if action == "compact":  # filed at full precision: the same units compacted, signed again
                    old = load(path)
                    save(sign(compacted({k: v for k, v in old.items() if k != "verification"}), key), path)
                written.append(path)
                continue
            start = time.perf_counter()
            record = evaluate(predictor, task, dataset, repeats=repeats, jobs=jobs, progress=progress)
            record["submission"] = {
                "spec": name,
                "scored": "in process",
                "class": record["predictor"]["class"],
                "isolation": {
                    "tool": "none needed: a predictor shipped with graspbench, scored in process by graspbench evaluate"
                },
            }
            record = compacted(record)
            save(sign(record, key), path)
            written.append(path)
            if progress:
                print(
                    f"{task.id} {name}: {task.main_score} {main_score(record)['mean']:.3f} over "
                    f"{record['splits']['repeats']} repeats ({time.perf_counter() - start:.0f} s) -> {path}"
                )
    if progress:
        print(f"signed with {where}")
    return written


def filed_action(path: Path, task, name: str, fingerprint: str, repeats: int | None) -> str:
    """What refresh does with the record filed at ``path``: ``"keep"`` it (same task, dataset and
    repeats, stored compactly, or packed as v1 where ``ON_V1_GRID`` says why), ``"compact"`` it
    (the same but at full precision) or ``"score"`` the predictor again (none filed, another task
    version, dataset or repeat count, or packed as v1 undeclared: its full-precision values are gone)."""
    if not path.exists():
        return "score"
    old, packing = load_with_packing(path)
    v1 = packing == PACKED_V1
    if (
        (v1 and not on_v1_grid(task.track, name))
        or old["dataset"]["fingerprint"] != fingerprint
        or old["task"]["id"] != task.id
        or (repeats is not None and old["splits"]["repeats"] != repeats)
    ):
        return "score"
    return "keep" if v1 or is_compact(old) else "compact"


def _repeats(predictor, task, cap: int | None) -> int | None:
    """The card's budget for the task's protocol, at most ``cap`` (None: evaluate's default)."""
    total = task.protocol.repeats_total
    if cap is None or total is None:
        return None
    budget = (predictor.card.budget or {}).get(task.protocol.kind, (predictor.card.budget or {}).get("*"))
    return min(cap, budget or total, total)


def _fingerprint(dataset) -> str:
    from graspbench.data.fingerprint import fingerprint

    return fingerprint(dataset.root)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m leaderboard.refresh", description=__doc__.split("\n\n")[0])
    parser.add_argument("--track", action="append", help="only these tracks (repeatable)")
    parser.add_argument("--task", action="append", help="only these task ids or names (repeatable)")
    parser.add_argument("--predictor", action="append", help="only these predictors (repeatable)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument(
        "--max-repeats", type=int, help="at most this many repeats per record (the page shows how many of the task's)"
    )
    parser.add_argument("--leaderboard", type=Path, default=Path(__file__).parent)
    args = parser.parse_args(argv)
    tasks = [
        t
        for t in all_tasks().values()
        if not t.deprecated
        and (t.track in args.track if args.track else not pending(t.track, "*") or args.task)
        and (not args.task or t.id in args.task or t.name in args.task)
    ]
    if not args.track and not args.task:
        for track, why in PENDING.items():
            if "*" in why:
                print(f"skipping the {track} track (--track {track} to refresh it): {why['*']}")
    names = args.predictor or shipped_predictors()
    paths = refresh(args.leaderboard, tasks, names, jobs=args.jobs, max_repeats=args.max_repeats)
    print(f"{len(paths)} records under {args.leaderboard / 'records'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
