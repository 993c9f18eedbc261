"""The thesis' findings, each tested on a reproduction's result records: a verdict and its statistic.

Each ``finding_*`` function reads the records of :func:`experiments.reproduce.plan.thesis_runs`
(by run key) and returns a :class:`Finding`: the claim, the verdict (:mod:`graspbench.harness.statistics`:
held / not held / inconclusive, one-sided at 95 %), the statistic behind it, and a table that puts
the thesis' number next to graspbench's (mean and 95 % interval over the units, with the
corrected resampled variance). Records on the same task share splits, so comparisons between
them are paired per unit; comparisons across tasks are not.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from experiments.reproduce import thesis
from experiments.reproduce.plan import CHAPTER5_TASKS, HMM_TOPOLOGIES, OBJECTS, POSE_NOISE, hierarchy_tasks
from graspbench.data.analytic import analytic_labels
from graspbench.harness import statistics
from graspbench.harness.evaluate import PARTIAL
from graspbench.harness.results import unit_values
from graspbench.harness.statistics import Estimate, at_least, combine, greater, margin_test

ONE_SHOT = ("adaboost", "svm")
NON_INFERIORITY = 0.02  # "at least as good": not worse by more than 2 points at one-sided 95 %
NEAR_CHANCE = 0.10  # figure 4.14's "around 50 %": within 10 points of the fold's own chance (chance_scores)


@dataclass
class Finding:
    id: str
    title: str
    thesis: str  # the tables and figures it comes from
    claim: str
    verdict: str
    statistic: str
    columns: list[str]
    rows: list[list[str]]
    runs: list[str] = field(default_factory=list)  # the run keys it reads
    figure: str | list[str] | None = None  # PNG file name(s) next to the report
    note: str = ""

    def to_dict(self) -> dict:
        return asdict(self)


# --- reading records -------------------------------------------------------------------------------
def scores(record: dict, metric: str | None = None, variant: str | None = None) -> np.ndarray:
    return unit_values(record, metric or record["task"]["main_score"], variant)


def estimate(record: dict, metric: str | None = None, variant: str | None = None) -> Estimate:
    """Mean over units with the corrected standard error; one unit (a transfer test): binomial."""
    v = scores(record, metric, variant)
    v = v[np.isfinite(v)]
    if len(v) == 1:
        n = len(record["units"][0]["y"])
        return Estimate(float(v[0]), float(np.sqrt(v[0] * (1 - v[0]) / n)), n)
    return Estimate.of(v, test_fraction=record["splits"]["test_fraction"])


def chance_scores(record: dict) -> np.ndarray:
    """Per unit, the main score of the best constant prediction on that unit's test episodes: 0.5 for
    balanced accuracy, the majority share for accuracy. Chance is measured on the data, not assumed
    (on a node where a quarter hold, a constant already scores 0.75); the best constant of the test
    fold bounds what a majority predictor trained on the training fold can score there."""
    if record["task"]["main_score"] == "balanced_accuracy":
        return np.full(len(record["units"]), 0.5)
    if record["task"]["main_score"] != "accuracy":
        raise ValueError(f"{record['task']['id']}: no chance level defined for {record['task']['main_score']}")
    share = np.array([np.mean(np.asarray(u["y"]) == 1) for u in record["units"]])
    return np.maximum(share, 1 - share)


def pooled(estimates: list[Estimate]) -> Estimate:
    """The mean of several tasks' means (a level of the hierarchy): their errors add in quadrature."""
    return Estimate(
        float(np.mean([e.mean for e in estimates])),
        float(np.sqrt(sum(e.se**2 for e in estimates)) / len(estimates)),
        min(e.n for e in estimates),
    )


def _pair(a: dict, b: dict) -> float:
    """The test fraction of two records on the same splits (an error otherwise: they are not paired)."""
    if a["splits"]["digest"] != b["splits"]["digest"] or len(a["units"]) != len(b["units"]):
        raise ValueError(
            f"{a['task']['id']} {a['predictor']['name']} and {b['task']['id']} {b['predictor']['name']}: "
            "not on the same splits"
        )
    return a["splits"]["test_fraction"]


def _pct(x: float | None) -> str:
    return "—" if x is None else f"{100 * x:.1f}"


def _short(task_id: str) -> str:
    return task_id.removeprefix("graspbench/").removesuffix("-v1")


# --- the findings -------------------------------------------------------------------------------
def finding_hierarchy(records: dict) -> Finding:
    levels = hierarchy_tasks()
    rows, claims, keys = [], [], []
    level_est = {}
    for p in ONE_SHOT:
        level_est[p] = {
            lv: pooled([estimate(records[f"{_short(t)}-{p}"]) for t in tids]) for lv, tids in levels.items()
        }
        claims += [
            greater(level_est[p]["L2"], level_est[p]["L1"], claim=f"{p}: level 2 > level 1"),
            greater(level_est[p]["L3"], level_est[p]["L2"], claim=f"{p}: level 3 > level 2"),
        ]
    for lv, tids in levels.items():
        for t in tids:
            node = _short(t).removeprefix(f"sim-hierarchy-{lv}").lstrip("-") or "root"
            keys += [f"{_short(t)}-{p}" for p in ONE_SHOT]
            rows.append(
                [
                    lv,
                    node,
                    str(records[f"{_short(t)}-svm"]["dataset"]["episodes"]),
                    _pct(thesis.HIERARCHY_ADABOOST[lv].get(node)),
                ]
                + [estimate(records[f"{_short(t)}-{p}"]).text() for p in ONE_SHOT]
            )
        rows.append(
            [f"**{lv} mean**", "", "", f"**{_pct(np.mean(list(thesis.HIERARCHY_ADABOOST[lv].values())))}**"]
            + [f"**{level_est[p][lv].text()}**" for p in ONE_SHOT]
        )
    return Finding(
        "hierarchy",
        "More information raises accuracy",
        "tables 3.4, 3.9",
        "level 1 < level 2 < level 3 (accuracy; each level the mean of its nodes)",
        combine(claims),
        "; ".join(c.text() for c in claims),
        ["level", "node", "grasps", "thesis AdaBoost % (sim.)", "AdaBoost", "SVM"],
        rows,
        keys,
        "hierarchy.png",
        "The thesis' table 3.4 has the three primitives only; graspbench's levels also "
        "hold the two bottles. A node is scored on its own grasps only, so a level-2 or level-3 model "
        "trains on a fifth (or less) of what the root's does (the grasps column); the thesis' nodes "
        "differed in size the same way.",
    )


def finding_known_unknown(records: dict) -> Finding:
    claims, rows, keys = [], [], []
    for p in ONE_SHOT:
        known, unknown = estimate(records[f"sim-known-object-{p}"]), estimate(records[f"sim-unknown-object-{p}"])
        natural, primitive = (
            estimate(records[f"sim-natural-object-{p}"]),
            estimate(records[f"sim-primitive-to-natural-{p}"]),
        )
        claims += [
            greater(known, unknown, claim=f"{p}: known > unknown"),
            greater(natural, primitive, claim=f"{p}: natural object's own model > primitives' model"),
        ]
        keys += [
            f"{t}-{p}"
            for t in ("sim-known-object", "sim-unknown-object", "sim-natural-object", "sim-primitive-to-natural")
        ]
    t = thesis.KNOWN_UNKNOWN["adaboost"]
    prim_t = np.mean([np.mean(v[0][:7]) for v in thesis.PRIMITIVE_TO_NATURAL.values()])
    own_t = np.mean([np.mean(v[1][:7]) for v in thesis.PRIMITIVE_TO_NATURAL.values()])
    for label, run, ref in (
        ("known (one classifier, all objects)", "sim-known-object", _pct(t["all objects in one classifier"])),
        ("unknown (leave the object out)", "sim-unknown-object", _pct(t["unknown"])),
        ("bottles, their own model", "sim-natural-object", _pct(own_t) + " (sim.)"),
        ("bottles, model of the primitives", "sim-primitive-to-natural", _pct(prim_t) + " (sim.)"),
    ):
        rows.append([label, ref] + [estimate(records[f"{run}-{p}"]).text() for p in ONE_SHOT])
    for tag in sorted({u["tag"] for u in records["sim-unknown-object-adaboost"]["units"] if u["tag"]}):
        cells = []
        for p in ONE_SHOT:
            u = next(u for u in records[f"sim-unknown-object-{p}"]["units"] if u["tag"] == tag)
            cells.append(f"{np.mean(np.asarray(u['pred']) == np.asarray(u['y'])):.3f} (n = {len(u['y'])})")
        rows.append([f"unknown: {tag} left out", ""] + cells)
    return Finding(
        "known-unknown",
        "Known objects score higher; a primitive's model transfers worse",
        "tables 3.2, 3.3, 3.5, 3.7, 3.8, 3.10",
        "known > unknown objects; the natural object's own model > a model trained on the primitives",
        combine(claims),
        "; ".join(c.text() for c in claims),
        ["", "thesis % (real unless marked)", "AdaBoost", "SVM"],
        rows,
        keys,
        note="Thesis 'known' here is its single classifier over all real objects (78.6 %); its per-object "
        "classifiers averaged 82.5 %. The primitives' model is trained on box, cylinder and sphere "
        "together (the thesis trained one primitive and strategy at a time, mean of its 7 columns "
        "shown); the transfer is one test, so its interval is binomial over the test grasps.",
    )


def finding_hmm_topology(records: dict) -> Finding:
    lr, erg = HMM_TOPOLOGIES["left-right"], HMM_TOPOLOGIES["ergodic"]
    tasks = sorted({k.removesuffix(f"-{lr}") for k in records if k.endswith(f"-{lr}")})
    claims, rows = [], []
    for t in tasks:
        a, b = records[f"{t}-{lr}"], records[f"{t}-{erg}"]
        c = at_least(
            scores(a),
            scores(b),
            delta=NON_INFERIORITY,
            test_fraction=_pair(a, b),
            claim=f"{t}: left-to-right >= ergodic",
        )
        claims.append(c)
        ref = _hmm_thesis(t)
        rows.append(
            [
                t,
                _pct(ref[0]),
                _pct(ref[1]),
                estimate(a).text(),
                estimate(b).text(),
                f"{c.diff:+.3f} (≥ {c.low:+.3f})",
                c.verdict,
            ]
        )
    return Finding(
        "hmm-topology",
        "Left-to-right HMMs do at least as well as ergodic ones",
        "tables 3.7, 3.9",
        f"accuracy(left-to-right) >= accuracy(ergodic) - {NON_INFERIORITY} (paired per fold)",
        combine(claims),
        "; ".join(c.text() for c in claims),
        ["task", "thesis LR %", "thesis ERG %", "left-to-right", "ergodic", "Δ (lower bound)", "verdict"],
        rows,
        [f"{t}-{s}" for t in tasks for s in (lr, erg)],
    )


def _hmm_thesis(task: str) -> tuple:
    """Table 3.9's (left-to-right, ergodic) rates of a hierarchy node; table 3.7's (real) otherwise."""
    if task.startswith("sim-hierarchy-"):
        level, _, node = task.removeprefix("sim-hierarchy-").partition("-")
        return thesis.HIERARCHY_HMM[level].get(node or "root", (None, None))
    column = {"sim-unknown-object": "unknown", "sim-known-object": "all objects in one classifier"}.get(task)
    if column is None:
        return None, None
    return thesis.KNOWN_UNKNOWN["hmm left-right"][column], thesis.KNOWN_UNKNOWN["hmm ergodic"][column]


def _pose_touch(records: dict, o: str, variant: str) -> dict:
    return records[f"sim-pose-touch-{o}-klr-{variant}"]


def finding_pose_touch(records: dict) -> Finding:
    claims, rows, verdicts = [], [], []
    for o in OBJECTS:
        t, p, tp = (_pose_touch(records, o, v) for v in ("tactile", "pose", "tactile+pose"))
        _pair(tp, t)
        tf = _pair(tp, p)
        best = max((t, p), key=lambda r: estimate(r).mean)
        acc = at_least(
            scores(tp),
            scores(best),
            delta=NON_INFERIORITY,
            test_fraction=tf,
            claim=f"{o}: accuracy(touch+pose) >= accuracy({best['predictor']['params']['variant']})",
        )
        fpr = {k: 1 - scores(r, "tnr") for k, r in (("t", t), ("p", p), ("tp", tp))}
        lower = min(("t", "p"), key=lambda k: np.nanmean(fpr[k]))
        few = at_least(
            -fpr["tp"],
            -fpr[lower],
            delta=NON_INFERIORITY,
            test_fraction=tf,
            claim=f"{o}: FPR({'touch' if lower == 't' else 'pose'}) - FPR(touch+pose) >= 0",
        )
        claims += [acc, few]
        verdicts.append(combine([acc, few]))
        rows.append(
            [o]
            + [estimate(r).text() for r in (t, p, tp)]
            + [f"{np.nanmean(fpr[k]):.3f}" for k in ("t", "p", "tp")]
            + [acc.verdict, few.verdict]
        )
    return Finding(
        "pose-touch",
        "Touch + pose is at least as good as either alone, with fewer false positives",
        "figures 4.11-4.13",
        "per object: accuracy(touch+pose) >= the better single modality - "
        f"{NON_INFERIORITY}; FPR(touch+pose) <= the lower single-modality FPR + {NON_INFERIORITY}",
        combine(claims),  # every object's sub-claims, Holm-corrected together
        "; ".join(c.text() for c in claims),
        ["object", "touch", "pose", "touch + pose", "FPR touch", "FPR pose", "FPR touch + pose", "accuracy ≥", "FPR ≤"],
        rows,
        [f"sim-pose-touch-{o}-klr-{v}" for o in OBJECTS for v in ("tactile", "pose", "tactile+pose")],
        ["pose_touch.png", "pose_touch_roc.png"],
        "Thesis (no numbers in the text): " + thesis.POSE_TOUCH_STATED + ".",
    )


def noise_variant(level: float) -> str:
    return f"pose_noise_{level:g}mm_{level:g}deg"


def finding_pose_noise(records: dict) -> Finding:
    top = noise_variant(POSE_NOISE[-1])
    claims, rows, verdicts = [], [], []
    for o in OBJECTS:
        p, tp = _pose_touch(records, o, "pose"), _pose_touch(records, o, "tactile+pose")
        tf = _pair(p, tp)
        fell = greater(scores(p), scores(p, variant=top), test_fraction=tf, claim=f"{o}: pose-only falls with noise")
        helps = greater(
            scores(tp, variant=top),
            scores(p, variant=top),
            test_fraction=tf,
            claim=f"{o}: touch+pose > pose at {POSE_NOISE[-1]:g} mm/deg",
        )
        tp_top, p_top = estimate(tp, variant=top), estimate(p, variant=top)
        floor = chance_scores(p)
        chance = greater(
            floor + NEAR_CHANCE,
            scores(p, variant=top),
            test_fraction=tf,
            claim=f"{o}: pose-only < chance ({floor.mean():.2f}) + {NEAR_CHANCE:.2f} at {POSE_NOISE[-1]:g} mm/deg",
        )
        above = greater(
            scores(tp, variant=top),
            chance_scores(tp),
            test_fraction=tf,
            claim=f"{o}: touch+pose > chance ({chance_scores(tp).mean():.2f}) at {POSE_NOISE[-1]:g} mm/deg",
        )
        parts = [fell, chance, helps, above]
        claims += parts
        verdicts.append(combine(parts))
        curve = lambda r: " / ".join(
            f"{estimate(r, variant=v).mean:.2f}"
            for v in [None] + [noise_variant(x) for x in POSE_NOISE]  # noqa: E731
        )
        rows.append([o, curve(p), curve(tp), p_top.text(), tp_top.text(), chance.verdict, verdicts[-1]])
    levels = "0 / " + " / ".join(f"{x:g}" for x in POSE_NOISE)
    return Finding(
        "pose-noise",
        "Pose noise drives pose-only accuracy towards chance; touch keeps it up",
        "figure 4.14",
        f"per object, at {POSE_NOISE[-1]:g} mm / {POSE_NOISE[-1]:g}°: pose-only accuracy has fallen (paired "
        f"per fold) to near chance (within {NEAR_CHANCE:.2f} of each fold's best constant prediction, paired), "
        "touch + pose beats pose-only (paired) and "
        "stays above 50 %",
        combine(claims),  # every object's sub-claims, Holm-corrected together
        "; ".join(c.text() for c in claims),
        [
            "object",
            f"pose-only at {levels} mm (= °)",
            f"touch + pose at {levels}",
            f"pose at {POSE_NOISE[-1]:g}",
            f"touch + pose at {POSE_NOISE[-1]:g}",
            f"pose < chance + {NEAR_CHANCE:.2f}",
            "verdict",
        ],
        rows,
        [f"sim-pose-touch-{o}-klr-{v}" for o in OBJECTS for v in ("pose", "tactile+pose")],
        "pose_noise.png",
        "Thesis: " + thesis.POSE_NOISE_STATED + ". Noise here moves the estimated object pose by exactly "
        "d mm and turns it by d° (graspbench.sensing.pose_noise); the thesis drew deviations up to 30 mm / 30°. KLR's "
        "pose kernel also reads the hand's approach angle to gravity (K_a, eq. 4.4), which a wrong object "
        "pose does not move; that may be what keeps pose-only above chance under noise (not separated here).",
    )


def finding_partial(records: dict) -> Finding:
    claims, rows, keys = [], [], []
    for name in CHAPTER5_TASKS:
        bn, kf, kp = records[f"{name}-bn"], records[f"{name}-klr-full"], records[f"{name}-klr-partial"]
        _pair(bn, kf)
        tf = _pair(bn, kp)
        auc = {
            "KLR full": scores(kf),
            "KLR partial": scores(kp),
            "BN full": scores(bn),
            "BN partial": scores(bn, variant=PARTIAL),
        }
        c = greater(
            auc["KLR full"] - auc["KLR partial"],
            auc["BN full"] - auc["BN partial"],
            test_fraction=tf,
            claim=f"{name}: KLR's loss > BN's loss",
        )
        claims.append(c)
        target = bn["task"]["target"]
        ref = thesis.TABLE_5_2[target]
        cells = [f"{r[0]:.2f} / {np.nanmean(v):.3f} ({np.nanstd(v, ddof=1):.3f})" for r, v in zip(ref, auc.values())]
        fin = {k: v[np.isfinite(v)] for k, v in auc.items()}
        tests = [
            margin_test(fin["KLR full"], fin["KLR partial"])["accepted"],
            margin_test(fin["BN full"], fin["BN partial"])["accepted"],
        ]
        rows.append(
            [name]
            + cells
            + [f"{c.diff:+.3f} (≥ {c.low:+.3f})", " / ".join("accepted" if x else "rejected" for x in tests), c.verdict]
        )
        keys += [f"{name}-bn", f"{name}-klr-full", f"{name}-klr-partial"]
    return Finding(
        "partial-observation",
        "The Bayesian network loses less than KLR from full to partial observation",
        "table 5.2",
        "per task: AUC(KLR full) - AUC(KLR partial) > AUC(BN full) - AUC(BN partial) "
        "(paired per hold-out); the thesis' one-sided t-test 'full - 0.07 > partial' is shown per family",
        combine(claims),
        "; ".join(c.text() for c in claims),
        [
            "task",
            "KLR full (thesis / ours)",
            "KLR partial",
            "BN full",
            "BN partial",
            "KLR loss − BN loss",
            "'full − 0.07 > partial': KLR / BN (thesis: accepted / rejected)",
            "verdict",
        ],
        rows,
        keys,
        "partial.png",
        "AUC cells: thesis mean / graspbench mean (sd over hold-outs). KLR partial is a "
        "second KLR trained on object pose only (a discriminative model cannot marginalise).",
    )


def finding_analytic(planner) -> Finding:
    """Table 3.11 from planner grasps recorded without selection: analytically stable, and did they hold?"""
    analytic = analytic_labels(planner.episode_field("quality"))
    held = planner.labels == 1
    objects = np.asarray(planner.episode_field("object_id")).astype(str)
    rows = []
    for name in [*sorted(set(objects)), "all"]:
        mine = (objects == name) if name != "all" else np.ones(len(objects), bool)
        s, u = mine & (analytic == 1), mine & (analytic == 0)
        k, n = int((~held[s]).sum()), int(s.sum())
        lo, hi = statistics.wilson(k, n)
        rows.append(
            [
                name,
                str(int(mine.sum())),
                f"{k} / {n}" + (f" = {k / n:.0%} [{lo:.0%}, {hi:.0%}]" if n else ""),
                f"{int(held[u].sum())} / {int(u.sum())}",
                _pct(_thesis_failed(name)),
            ]
        )
    k, n = int((~held[analytic == 1]).sum()), int((analytic == 1).sum())
    lo, hi = statistics.wilson(k, n)
    verdict = statistics.HELD if lo > 0.05 else statistics.NOT_HELD if hi < 0.05 else statistics.INCONCLUSIVE
    return Finding(
        "analytic",
        "Analytically stable grasps fail physically at a measurable rate",
        "table 3.11",
        "of the analytically stable grasps (thesis 3.2.1's thresholds), more than 5 % fail when lifted "
        "(Wilson 95 % interval above 5 %)",
        verdict,
        f"{k} of {n} analytically stable grasps failed: {k / max(n, 1):.1%}, Wilson 95 % [{lo:.1%}, {hi:.1%}]",
        [
            "object",
            "grasps",
            "analytically stable that failed",
            "analytically unstable that held",
            "thesis % failed (real robot)",
        ],
        rows,
        note=f"{len(objects)} planner grasps of sim-planner-v1 recorded as they came (no balance), seed 0.",
    )


def _thesis_failed(object_id: str) -> float | None:
    for name, rate in thesis.ANALYTIC_FAILED_REAL.items():
        if name.split()[0] in object_id:
            return rate
    return None


def all_findings(records: dict, planner) -> list[Finding]:
    return [
        finding_hierarchy(records),
        finding_known_unknown(records),
        finding_hmm_topology(records),
        finding_pose_touch(records),
        finding_pose_noise(records),
        finding_partial(records),
        finding_analytic(planner),
    ]
