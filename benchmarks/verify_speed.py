"""Claim: the vectorised scores (:func:`graspbench.harness.metrics.many_fold_scores`) give every
shipped record's summaries as the per-unit scikit-learn path does (to 1e-12) and rescore the
shipped leaderboard at least 20x faster.

Measured side by side in one run on the committed records under ``leaderboard/records/``: for each
record, the per-unit path (:func:`graspbench.harness.metrics.fold_scores`, scikit-learn's metrics on
every fold, what ``leaderboard verify`` ran before) and the vectorised one, each over every
metric of the record's metric set and every test-time variant; then the whole
``verify_leaderboard(rescore="all")`` with the vectorised path.

    python benchmarks/verify_speed.py [--limit N]

Last line: ``records=... units=... per_unit_s=... vectorised_s=... speedup=... max_abs_diff=... verify_all_s=...``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from graspbench.harness.metrics import METRICS
from graspbench.harness.results import _units_scores, load, metric_set, unit_scores
from leaderboard.audit import record_files, verify_leaderboard

BOARD = Path(__file__).resolve().parents[1] / "leaderboard"


def per_unit(record: dict, variant: str | None, names: list[str]) -> dict[str, np.ndarray]:
    scores = [unit_scores(u, variant) for u in record["units"]]  # scikit-learn, fold by fold
    return {m: np.array([np.nan if s is None else s[m] for s in scores]) for m in names}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--limit", type=int, default=0, help="only the first N records (0: all)")
    args = parser.parse_args()
    files = record_files(BOARD)[: args.limit or None]
    records = [load(p) for p in files]
    jobs = []
    for r in records:
        names = [m for m in metric_set(r)["names"] if m in METRICS]
        variants = sorted({v for u in r["units"] if u["status"] == "ok" for v in u.get("variants", {})})
        jobs += [(r, v, names) for v in [None, *variants]]
    units = sum(len(r["units"]) for r, _, _ in jobs)

    start = time.perf_counter()
    slow = [per_unit(r, v, names) for r, v, names in jobs]
    per_unit_s = time.perf_counter() - start
    start = time.perf_counter()
    fast = [_units_scores(r["units"], v, names) for r, v, names in jobs]
    vectorised_s = time.perf_counter() - start

    worst = 0.0
    for a, b in zip(slow, fast):
        for m in a:
            both_nan = np.isnan(a[m]) & np.isnan(b[m])
            if not np.array_equal(np.isnan(a[m]), np.isnan(b[m])):
                raise SystemExit(f"NaN where the other path has a number: {m}")
            if (~both_nan).any():
                worst = max(worst, float(np.max(np.abs(a[m][~both_nan] - b[m][~both_nan]))))
    print(f"{len(records)} records, {len(jobs)} prediction sets (variants included), {units} units")
    print(
        f"per-unit scikit-learn: {per_unit_s:.2f} s; vectorised: {vectorised_s:.3f} s; x{per_unit_s / vectorised_s:.0f}"
    )
    print(f"largest difference between the two over every unit and metric: {worst:.2e}")
    start = time.perf_counter()
    problems = verify_leaderboard(BOARD, local_data=False, rescore="all")
    verify_s = time.perf_counter() - start
    print(f"verify_leaderboard(rescore='all'): {verify_s:.1f} s, {len(problems)} problems")
    print(
        f"records={len(records)} units={units} per_unit_s={per_unit_s:.2f} vectorised_s={vectorised_s:.3f} "
        f"speedup={per_unit_s / vectorised_s:.1f} max_abs_diff={worst:.1e} verify_all_s={verify_s:.1f}"
    )
    if worst > 1e-12 or problems:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
