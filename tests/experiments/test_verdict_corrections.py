"""The corrected verdicts of the thesis page: one test per defect the skeptical review found, each on
synthetic records where the old rule gives the wrong verdict, through the same finding function.

Only names the old code also has are imported here (verdict strings, not new constants), so that
this file runs against the parent commit and fails there by an assertion, not by an import.
"""

from __future__ import annotations

import numpy as np

from experiments.reproduce import findings as F
from experiments.reproduce.plan import OBJECTS, hierarchy_tasks, short
from tests.experiments.verdict_world import World

HELD, NOT_HELD, INCONCLUSIVE = "held", "not held", "inconclusive"
TASK_LABELS = ("sim-tasks-hand-over", "sim-tasks-pouring", "sim-tasks-dishwashing")


def test_1_table_5_2_is_decided_on_its_three_task_labels_not_on_the_plans_stability_label():
    """KLR loses more than the BN on hand-over, pouring and dishwashing (the thesis' direction), but not on
    sim-partial-observation, the stability label the plan adds: the old rule let that task fail table 5.2."""
    w = World()
    w.mean["sim-partial-observation-klr-partial"] = 0.97  # KLR loses nothing there ...
    w.variants["sim-partial-observation-bn"]["partial_observation"] = 0.6  # ... and the BN loses 0.3
    f = F.finding_partial(w.records())
    assert f.verdict == HELD, f.statistic
    assert "partial-observation: KLR's loss" not in f.statistic
    assert all(name.removeprefix("sim-") in f.statistic for name in TASK_LABELS)


def _planner(failed: dict[str, tuple[int, int]]) -> dict:
    """Per bottle (failed, analytically stable) grasps; every analytically unstable grasp drops; cups agree."""
    objects, analytic, held = [], [], []
    for bottle, (k, n) in failed.items():
        objects += [f"{bottle}@1.00"] * (2 * n)
        analytic += [1] * n + [0] * n
        held += [0] * k + [1] * (n - k) + [0] * n
    for cup in ("white_cup", "green_cup"):
        objects += [f"{cup}@1.00"] * 40
        analytic += [1] * 40
        held += [1] * 40
    return {"dataset": "synthetic", "object_id": objects, "analytic": analytic, "held": held}


def test_2_table_3_11_is_per_bottle_the_pooled_rate_is_one_bottles():
    """The salt bottle fails often, the pink bottle seldom: pooled, 62 of 200 (31 %) clears a fifth; per
    bottle, as the thesis gives its rates, the pink bottle's 2 of 100 does not."""
    f = F.finding_analytic(_planner({"salt_bottle": (60, 100), "pink_bottle": (2, 100)}))
    assert f.verdict == NOT_HELD, f.statistic
    assert "pink_bottle" in f.statistic and "salt_bottle" in f.statistic


def _learning_curve_world(gain_sd: float) -> dict:
    w = World()
    for p in ("svm", "adaboost"):
        w.by_tag[f"sim-sample-size-{p}"].update({"25": 0.6, "100": 0.8})
        w.unit_sd[f"sim-sample-size-{p}"] = gain_sd
    records = w.records()
    for p in ("svm", "adaboost", "hmm"):  # as the harness stores a learning curve: the units' mean n_test share
        records[f"sim-sample-size-{p}"]["splits"]["test_fraction"] = 0.721
    return records


def test_3_the_learning_curves_gain_is_corrected_with_the_holdouts_test_fraction():
    """Six hold-outs, a true gain of 0.2 on each: with the hold-out's fraction (0.2, ratio 0.25) it holds;
    the units' mean n_test / (n_test + n_train) (0.721, ratio 2.58) left it inconclusive."""
    records = _learning_curve_world(0.06)
    for p in ("svm", "adaboost"):
        by = F.by_tag(records[f"sim-sample-size-{p}"])
        assert np.mean([by["100"][k] - by["25"][k] for k in by["25"]]) > 0.15
    f = F.finding_sample_size(records)
    assert f.verdict == HELD, f.statistic


def test_4_level_1_is_the_spherical_root_on_the_same_grasps_not_the_all_strategy_curve():
    """The root classifier beats every object's own on the same spherical grasps (0.9 against 0.8), while the
    all-strategy learning curve at the matched size is low (0.6): level 2 > level 1 fails."""
    w = World()
    w.mean["sim-hierarchy-L1-svm"] = w.mean["sim-hierarchy-L1-adaboost"] = 0.9
    for p in ("svm", "adaboost"):
        w.by_tag[f"sim-sample-size-{p}"]["50"] = 0.6
    f = F.finding_hierarchy(w.records())
    assert f.verdict == NOT_HELD, f.statistic


def _anti_learned_touch() -> World:
    w = World()
    for o in OBJECTS:
        w.mean[f"sim-pose-touch-{o}-klr-tactile"] = 0.42  # below chance: anti-learning on few grasps
    return w


def test_6_a_combination_claim_does_not_count_where_touch_alone_is_below_chance():
    """Touch alone at 0.42 on every object: touch + pose >= touch (figure 4.11) and a larger separation than
    touch's (figure 4.13) are met by any model; the old rule called both findings held."""
    records = _anti_learned_touch().records()
    for fn in (F.finding_pose_touch, F.finding_confidence):
        f = fn(records)
        assert f.verdict == INCONCLUSIVE, (fn.__name__, f.statistic)
        assert "not tested" in " ".join(str(c) for row in f.rows for c in row)


def test_7_level_means_weigh_objects_once_and_are_tested_between_objects():
    """Objects with two level-3 nodes (cylinder, bottle, sauce bottle) gain 0.1 at level 3, the box and the
    sphere lose 0.05: eight nodes pooled as fixed effects gave "level 3 > level 2, held" (df 99); per object
    (each weighed once) the gain is +0.04 with a spread between objects that cannot tell it from none."""
    w = World()
    w.mean["sim-hierarchy-L1-svm"] = w.mean["sim-hierarchy-L1-adaboost"] = 0.7
    for p in ("svm", "adaboost"):
        w.by_tag[f"sim-sample-size-{p}"]["50"] = 0.7
    for t in hierarchy_tasks()["L3"]:
        single = any(o in t for o in ("-box-box", "-sphere-sphere"))
        for p in ("svm", "adaboost"):
            w.mean[f"{short(t)}-{p}"] = 0.75 if single else 0.9
    records = w.records()
    f = F.finding_hierarchy(records)
    assert f.verdict != HELD, f.statistic
    l3 = [c for c in f.statistic.split("; ") if "level 3 > level 2" in c]
    assert len(l3) == 2 and all("df 4" in c for c in l3), f.statistic
    assert np.isclose(float(l3[0].split("Δ = ")[1].split()[0]), 0.04, atol=0.01)


def _fixed_scores_units(scores: np.ndarray, y: np.ndarray, rng, repeats: int = 10, jitter: float = 0.005) -> list:
    """Cross-validation units of one model over the same 40 grasps: each grasp's score fixed up to a small
    jitter per repeat (a retrained model ranks the grasps nearly the same)."""
    units = []
    for r in range(repeats):
        order = rng.permutation(len(y))
        for k in range(5):
            idx = np.sort(order[k::5])
            p = 1 / (1 + np.exp(-(scores[idx] + rng.normal(0, jitter, len(idx)))))
            units.append(
                {"unit": len(units), "repeat": r, "fold": k, "tag": "", "status": "ok",
                 "episode_index": idx.tolist(), "y": y[idx].tolist(), "pred": (p > 0.5).astype(int).tolist(),
                 "p": p.tolist(), "variants": {}}
            )  # fmt: skip
    return units


def test_5_figure_4_12s_partial_auc_is_bootstrapped_over_grasps_not_over_repeats():
    """Touch + pose is touch plus noise (no better in truth) on 40 grasps; its pAUC on this draw of grasps
    happens to be higher. The repeats re-score the same grasps, so their spread is tiny and the old rule
    called the gain held; resampling the grasps cannot tell it from none."""
    rng = np.random.default_rng(5)
    y = np.tile([0, 1], 20)
    touch = 1.6 * y + rng.normal(0, 1, 40)
    pose = 1.6 * y + rng.normal(0, 1, 40)
    both = touch + rng.normal(0, 0.6, 40)
    records = World().records()
    for o in OBJECTS:
        for variant, s in (("tactile", touch), ("pose", pose), ("tactile+pose", both)):
            records[f"sim-pose-touch-{o}-klr-{variant}"]["units"] = _fixed_scores_units(s, y, rng)
        for floor in ("floor-majority", "floor-joints"):
            units = _fixed_scores_units(np.zeros(40), y, rng, jitter=0.0)
            for u in units:
                u["pred"] = [1] * len(u["y"])
            records[f"sim-pose-touch-{o}-{floor}"]["units"] = units
    from sklearn.metrics import roc_auc_score

    assert roc_auc_score(y, both, max_fpr=0.2) > roc_auc_score(y, touch, max_fpr=0.2)  # this draw favours it
    f = F.finding_pose_touch_roc(records)
    touch_verdicts = [row[5] for row in f.rows]
    assert touch_verdicts == [INCONCLUSIVE] * len(OBJECTS), f.statistic


def test_8_the_analytic_hierarchy_reads_its_own_records_not_the_lift_labels():
    """Level 3 falls below level 2 on the analytic label only: the analytic finding fails, the lift's holds."""
    from experiments.reproduce.plan import hierarchy_tasks as tasks

    assert [short(t) for t in tasks("analytic")["L1"]] == ["sim-analytic-L1"]
    assert sum(len(v) for v in tasks("analytic").values()) == sum(len(v) for v in tasks().values()) == 14
    w = World()
    for t in tasks("analytic")["L3"]:
        for p in ("svm", "adaboost"):
            w.mean[f"{short(t)}-{p}"] = 0.7
    records = w.records()
    assert F.finding_hierarchy(records, "analytic").verdict == NOT_HELD
    assert F.finding_hierarchy(records).verdict == HELD
