"""The thesis' findings, each tested on a reproduction's result records: a verdict and its statistic.

Each ``finding_*`` function reads the records of :func:`experiments.reproduce.plan.thesis_runs`
(by run key) and returns a :class:`Finding`: the thesis' sentence it tests (quoted), the claim as
tested, the verdict (:mod:`graspbench.harness.statistics`: held / not held / inconclusive / underpowered, one-sided
at 95 %, sub-claims combined by intersection-union for held and Holm for not held), the statistic
with each sub-claim's minimal detectable difference at 80 % power, and a table that puts the
thesis' number and the task's floors next to graspbench's (mean and 95 % interval over the units,
with the corrected resampled variance). Records on the same task share splits, so comparisons
between them are paired per unit (on the units both have: a floor may run fewer repeats); across
tasks they are not, and the corrected variances add.

``episodes`` is what the findings need to know of the datasets beyond the records: the object class
of every episode of ``sim-hierarchy-v3`` and the object of every episode of ``sim-real-set-v1`` (to
pair known with unknown objects per object) and the planner trials of table 3.11 (:func:`planner_table`),
so that a report rebuilds from committed files; ``selection`` is what figure 5.6's variable selection
kept per hold-out (:func:`~experiments.reproduce.runner.variable_selection`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

import numpy as np

from experiments.reproduce import thesis
from experiments.reproduce.plan import (
    CHAPTER5_TASKS,
    FLOORS,
    HMM_NODES,
    HMM_TOPOLOGIES,
    OBJECTS,
    POSE_NOISE,
    PRIMITIVES,
    REAL_SET_TASKS,
    SIZES_PER_CLASS,
    hierarchy_tasks,
    short,
)
from graspbench.harness import statistics
from graspbench.harness.evaluate import PARTIAL
from graspbench.harness.results import unit_values
from graspbench.harness.statistics import Comparison, Estimate, at_least, combine, greater, margin_test

ONE_SHOT = ("adaboost", "svm")
NON_INFERIORITY = 0.02  # "at least as good": not worse by more than 2 points at one-sided 95 %
MINOR = 0.05  # table 3.2's "only to a minor effect": the joints add less than 5 points
NEAR_CHANCE = 0.10  # figure 4.14's "around 50 %": within 10 points of the measured chance (floor-majority)
MAX_FPR = 0.2  # figure 4.12's low false-positive region: the ROC up to FPR 0.2 (standardised partial AUC)
CONFIDENT_OBJECTS = ("box", "cylindrical_bottle")  # figure 4.13's two objects where vision adds confidence
ANALYTIC_FAILED = 0.20  # table 3.11: 22.2-38.4 % of analytically stable grasps failed on every bottle


@dataclass
class Finding:
    id: str
    title: str
    thesis: str  # the tables and figures it comes from
    quote: str  # the thesis' sentence, as it states the finding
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


def common(*records: dict) -> list[int]:
    """The unit numbers every record has, on the same splits (a floor may run fewer repeats than the
    model it is compared with; its units are then the first of the model's)."""
    digest = records[0]["splits"]["digest"]
    for r in records[1:]:
        if r["splits"]["digest"] != digest:
            raise ValueError(
                f"{records[0]['task']['id']} {records[0]['predictor']['name']} and {r['task']['id']} "
                f"{r['predictor']['name']}: not on the same splits"
            )
    units = set.intersection(*({u["unit"] for u in r["units"]} for r in records))
    return sorted(units)


def on(record: dict, units: list[int], metric: str | None = None, variant: str | None = None) -> np.ndarray:
    """``metric`` of ``record``'s units ``units``, in that order."""
    v = dict(zip((u["unit"] for u in record["units"]), scores(record, metric, variant)))
    return np.array([v[k] for k in units])


def compare(a: dict, b: dict, *, metric=None, va=None, vb=None, delta=None, claim: str) -> Comparison:
    """A against B (records on the same task), paired per common unit: ``a > b``, or ``a >= b - delta``."""
    units = common(a, b)
    x, y = on(a, units, metric, va), on(b, units, metric, vb)
    ok = np.isfinite(x) & np.isfinite(y)
    tf = a["splits"]["test_fraction"]
    if delta is None:
        return greater(x[ok], y[ok], test_fraction=tf, claim=claim)
    return at_least(x[ok], y[ok], delta=delta, test_fraction=tf, claim=claim)


def by_tag(record: dict, metric: str | None = None) -> dict[str, dict[int, float]]:
    """``{tag: {repeat: score}}``: a learning curve's units by training size, a logo's by group."""
    out: dict[str, dict[int, float]] = {}
    for u, s in zip(record["units"], scores(record, metric)):
        out.setdefault(str(u["tag"]), {})[u["repeat"]] = s
    return out


def floors(records: dict, name: str, metric: str | None = None, of=None) -> str:
    """The task's floors as a table cell: majority (measured chance) and joints only; ``of(record)`` a
    statistic other than the mean of ``metric`` over the units (a partial AUC, a separation)."""
    cells = []
    for f in FLOORS:
        r = records.get(f"{name}-{f}")
        cells.append("—" if r is None else f"{(of(r) if of else estimate(r, metric).mean):.3f}")
    return " / ".join(cells)


FLOOR_COLUMN = "floors: majority / joints"


def _pct(x: float | None) -> str:
    return "—" if x is None else f"{100 * x:.1f}"


def _signed(e: Estimate) -> str:
    """``mean [low, high]`` of a quantity that may be negative (not clipped to [0, 1] as a score is)."""
    low, high = e.interval()
    return f"{e.mean:+.3f} [{low:+.3f}, {high:+.3f}]"


def thesis_effect(c: Comparison, effect: float | None, record: dict | None = None) -> Comparison:
    """``c`` with the thesis' own A - B and, for a test on the splits of one dataset, the dataset size
    behind it (``record``'s episodes); a test between objects or groups takes no ``record``: more
    grasps do not shrink its spread (:meth:`~graspbench.harness.statistics.Comparison.grasps_needed`).
    The one-shot effects are AdaBoost's (the thesis' one-shot tables): they stand for the SVM too."""
    return replace(c, effect=effect, grasps=None if record is None else record["dataset"]["episodes"])


def _column_mean(table: dict, column: int) -> float:
    return float(np.mean([v[column] for v in table.values()]))


# The thesis' effects of chapter 3: AdaBoost on the real robot (tables 3.1-3.3) and in its simulation
# (3.4, 3.5); the HMM's tables 3.6 (real) and 3.9 (simulated).
JOINTS_KNOWN = 0.825 - 0.814  # 3.3.2's averages with and without joint data
JOINTS_UNKNOWN = _column_mean(thesis.TABLE_3_2, 2) - _column_mean(thesis.TABLE_3_2, 3)
ONE_VS_UNKNOWN = (
    thesis.KNOWN_UNKNOWN["adaboost"]["all objects in one classifier"] - thesis.KNOWN_UNKNOWN["adaboost"]["unknown"]
)
# table 3.5's "all classes" column: sim-primitive-to-natural trains on all three primitives
PRIMITIVE_T = float(np.mean([v[0][7] for v in thesis.PRIMITIVE_TO_NATURAL.values()]))
OWN_VS_PRIMITIVE = float(np.mean([v[1][7] for v in thesis.PRIMITIVE_TO_NATURAL.values()])) - PRIMITIVE_T
_UNKNOWN_7 = float(np.mean([thesis.TABLE_3_2[o][2] for o in thesis.TABLE_3_3]))  # table 3.3's seven objects
UNKNOWN_VS_PRIMITIVE = {
    "cylinder": _UNKNOWN_7 - thesis.PRIMITIVE_REAL["adaboost cylinder"],
    "box": _UNKNOWN_7 - thesis.PRIMITIVE_REAL["adaboost box"],
}
SAMPLES_200_50 = float(np.mean([v[3] - v[0] for v in thesis.TABLE_3_1.values()]))
HMM_200_50 = float(np.mean([v[3] - v[0] for v in thesis.TABLE_3_6.values()]))


def _stat(claims: list[Comparison]) -> str:
    """Every sub-claim's test, then what they could detect (:func:`power_summary`)."""
    if not claims:
        return "no sub-claim is counted (see the note), so nothing is tested"
    return "; ".join(c.text() for c in claims) + ". Power: " + power_summary(claims).rstrip(".")


# --- chapter 3 -------------------------------------------------------------------------------------
def thesis_node(node: str) -> str:
    """Table 3.4's name of a v2 hierarchy node (the box's and the sphere's level-3 grasp is the thesis' side grasp)."""
    return {"box-box": "box-side", "sphere-sphere": "sphere-side"}.get(node, node)


def node_of(task_id: str) -> tuple[str, str, str]:
    """(level, object, node) of a hierarchy task: ``sim-hierarchy-L3-cylinder-top`` (or ``sim-analytic-...``)
    is (L3, cylinder, cylinder-top)."""
    level, _, node = short(task_id).removeprefix("sim-hierarchy-").removeprefix("sim-analytic-").partition("-")
    return level, node.split("-")[0] if node else "", node or "root"


def per_episodes(record: dict, groups: dict[str, set[int]], metric: str | None = None) -> dict[str, float]:
    """Per group of episodes, the mean over units of ``metric`` on the unit's test episodes in that group."""
    from graspbench.harness.metrics import METRICS

    m = METRICS[metric or record["task"]["main_score"]]
    arrays = {g: np.fromiter(members, int) for g, members in groups.items()}
    out: dict[str, list[float]] = {}
    for u in record["units"]:
        if u["status"] != "ok":
            continue
        idx, y = np.asarray(u["episode_index"]), np.asarray(u["y"])
        x = np.asarray(u["pred"]) if m.needs == "label" else np.asarray(u["p"], float)
        for g, members in arrays.items():
            mine = np.isin(idx, members)
            if len(np.unique(y[mine])) == 2:
                out.setdefault(g, []).append(m.fn(y[mine], x[mine]))
    return {g: float(np.mean(v)) for g, v in out.items()}


def episodes_of(record: dict) -> set[int]:
    return {int(i) for u in record["units"] for i in u["episode_index"]}


def level_scores(records: dict, suffix: str, label: str = "lift") -> dict[str, dict[str, float]]:
    """Per level, per object: the object's score (its level-3 nodes averaged first, so that an object
    with two level-3 nodes weighs as much as one with one); level 1 is the root classifier scored on each
    level-2 node's grasps (the same spherical grasps: level 2's nodes partition level 1's)."""
    levels = hierarchy_tasks(label)
    out: dict[str, dict[str, list[float]]] = {"L2": {}, "L3": {}}
    for lv in ("L2", "L3"):
        for t in levels[lv]:
            _, obj, _ = node_of(t)
            out[lv].setdefault(obj, []).append(estimate(records[f"{short(t)}-{suffix}"]).mean)
    nodes = {node_of(t)[1]: episodes_of(records[f"{short(t)}-{suffix}"]) for t in levels["L2"]}
    root = per_episodes(records[f"{short(levels['L1'][0])}-{suffix}"], nodes)
    means = {lv: {o: float(np.mean(v)) for o, v in by.items()} for lv, by in out.items()}
    return {"L1": root, **means}


def level_mean(by_object: dict[str, float]) -> Estimate:
    """A level's mean over its objects, with the spread between objects (the nodes are the units)."""
    return Estimate.of(list(by_object.values()), test_fraction=0.0)


def _paired_objects(a: dict[str, float], b: dict[str, float], claim: str, effect: float | None = None) -> Comparison:
    objs = sorted(set(a) & set(b))
    c = greater(np.array([a[o] for o in objs]), np.array([b[o] for o in objs]), test_fraction=0.0, claim=claim)
    return thesis_effect(c, effect)


def thesis_level(lv: str) -> float:
    """Table 3.4's level mean weighed as the test weighs ours: each object once (its nodes averaged first)."""
    by: dict[str, list[float]] = {}
    for node, rate in thesis.HIERARCHY_ADABOOST[lv].items():
        by.setdefault(node.split("-")[0], []).append(rate)
    return float(np.mean([np.mean(v) for v in by.values()]))


def finding_hierarchy(records: dict, label: str = "lift") -> Finding:
    """Table 3.4's trend, on the lift label (``label="lift"``, the benchmark's) or on the thesis' own
    simulated label (``"analytic"``, 3.2.1: the analytic quality within its thresholds)."""
    levels = hierarchy_tasks(label)
    rows, claims, keys = [], [], []
    per = {p: level_scores(records, p, label) for p in (*ONE_SHOT, "floor-joints")}
    root_grasps = records[f"{short(levels['L1'][0])}-svm"]["dataset"]["episodes"]
    for p in ONE_SHOT:
        claims += [
            _paired_objects(
                per[p]["L2"], per[p]["L1"], f"{p}: level 2 > level 1 (paired per object)",
                thesis_level("L2") - thesis_level("L1"),
            ),
            _paired_objects(
                per[p]["L3"], per[p]["L2"], f"{p}: level 3 > level 2 (paired per object)",
                thesis_level("L3") - thesis_level("L2"),
            ),
        ]  # fmt: skip
    context = [
        _paired_objects(per["floor-joints"][b], per["floor-joints"][a], f"floor-joints: level {b[1]} > level {a[1]}")
        for a, b in (("L1", "L2"), ("L2", "L3"))
    ]
    for lv, ts in levels.items():
        for t in ts:
            name = short(t)
            _, obj, node = node_of(t)
            keys += [f"{name}-{p}" for p in ONE_SHOT] + [f"{name}-{f}" for f in FLOORS]
            rows.append(
                [
                    lv,
                    node,
                    str(records[f"{name}-svm"]["dataset"]["episodes"]),
                    _pct(thesis.HIERARCHY_ADABOOST[lv].get(thesis_node(node))),
                ]
                + [estimate(records[f"{name}-{p}"]).text() for p in ONE_SHOT]
                + [floors(records, name)]
            )
            if lv == "L1":
                rows += [
                    ["L1 on", f"{o}'s grasps", "", ""] + [f"{per[p]['L1'].get(o, np.nan):.3f}" for p in ONE_SHOT]
                    + [f"— / {per['floor-joints']['L1'].get(o, np.nan):.3f}"]
                    for o in sorted(per["svm"]["L1"])
                ]  # fmt: skip
        shown = per["svm"][lv]
        rows.append(
            [f"**{lv} mean**", f"{len(shown)} objects", "", f"**{_pct(thesis_level(lv))}**"]
            + [f"**{level_mean(per[p][lv]).text()}**" for p in ONE_SHOT]
            + [f"— / {level_mean(per['floor-joints'][lv]).mean:.3f}"]
        )
    analytic = label == "analytic"
    return Finding(
        "hierarchy-analytic" if analytic else "hierarchy",
        "More information raises the classification rate" + (" (the analytic label)" if analytic else ""),
        "tables 3.4, 3.2.1's analytic label (simulation)" if analytic else "table 3.4 (simulation, the lift label)",
        "A trend that increasing knowledge increases classification rate appears, similar to the experiments "
        "with real data. However, the trend is significantly weaker compared to the real data. (3.3.2)",
        "level 1 < level 2 < level 3 (balanced accuracy), paired per object: level 1 is the root classifier "
        "(spherical grasps of every object) scored on each object's spherical grasps, level 2 that object's own "
        "classifier on the same grasps, level 3 the mean of the object's level-3 nodes; a t-test over the "
        "objects (the nodes are the units)",
        combine(claims),
        _stat(claims),
        ["level", "node", "grasps", "thesis AdaBoost %", "AdaBoost", "SVM", FLOOR_COLUMN],
        rows,
        keys,
        None if analytic else "hierarchy.png",
        (
            ANALYTIC_NOTE
            if analytic
            else "The thesis' column is on its own, analytic label (3.2.1; see the "
            "analytic-label finding below), not the lift. "
        )
        + "Every level-2 and level-3 node of sim-hierarchy-v3 holds 120 grasps (96 in a training fold); the root "
        f"holds {root_grasps} (480 in a training fold), the spherical grasps of all five level-2 nodes, so level 1 "
        "is trained on five times the grasps of level 2 on the same test grasps, as in the thesis (its root "
        "was subsampled to 12,000). A level's mean weighs every object once: the cylinder, the bottle and the "
        "sauce bottle have two level-3 nodes each, averaged first. The tests are at the node level (df 4): "
        "their spread includes the real differences between objects, which more grasps per node do not "
        "remove (more objects would). Two limits: the five level-1 scores come from the same root models, so "
        "part of their error moves every object together and is not in the spread between objects (the "
        "root's own corrected standard error, about 0.016, is as large as the test's); and level 3's grasps "
        "are other strategies than level 2's spherical ones, so level 3 > level 2 is also how hard each "
        "strategy is to predict. The thesis' level means are weighed the same way (each object once): "
        f"{' / '.join(f'{100 * thesis_level(lv):.1f}' for lv in levels)} % (its text's 75.3 / 76.5 / 77.5 "
        "averages the nodes); the simulated box's and sphere's own strategies stand for its side nodes. The "
        "joints-only floor, for "
        f"comparison (not a claim): {'; '.join(c.text() for c in context)}.",
    )


ANALYTIC_NOTE = (
    "The thesis labelled its simulated hierarchy analytically (3.2.1: stable when the grasp wrench space's force "
    "and torque radii and the contacts' distance from the centre of mass are within thresholds, here "
    "graspbench.data.analytic's), so this is its table 3.4's own target; "
    "the same grasps as the lift-label finding, whose selection balances the lift, not this label: a node's "
    "share of analytically stable grasps runs from 0.21 (the bottle) to 0.63 (the sphere). Balanced accuracy "
    "keeps chance at 0.5 whatever the balance, but the baselines are not class-weighted and cut at P = 0.5, "
    "so part of a level's difference is its nodes' balance, not what is known; the records' ROC AUC (which "
    "no cut-off moves) is the check the next pass should run. "
)


def finding_floors(records: dict) -> Finding:
    """Not a thesis finding but the condition for reading the others: touch beats the model without it."""
    claims, rows, keys = [], [], []
    names = [short(t) for t in sum(hierarchy_tasks().values(), [])]
    names += ["sim-known-object", "sim-natural-object", "sim-real-set-known"]
    pairs = [(n, p) for n in names for p in ONE_SHOT] + [(f"sim-pose-touch-{o}", "klr-tactile+pose") for o in OBJECTS]
    for name, p in pairs:
        m, f = records[f"{name}-{p}"], records[f"{name}-floor-joints"]
        c = compare(m, f, claim=f"{name.removeprefix('sim-')}: {p} > floor-joints")
        claims.append(c)
        keys += [f"{name}-{p}", f"{name}-floor-joints"]
        rows.append(
            [
                name.removeprefix("sim-"),
                p,
                estimate(m).text(),
                estimate(f).text(),
                f"{estimate(records[f'{name}-floor-majority']).mean:.3f}",
                f"{c.diff:+.3f} (≥ {c.low:+.3f})",
                c.verdict,
            ]
        )
    return Finding(
        "floors",
        "Touch decides these tasks: every model beats the joints-only floor",
        "— (the benchmark's floors)",
        "— (a task a model without touch wins measures nothing about touch)",
        "per task: score(model) > score(floor-joints), paired per common unit",
        combine(claims),
        _stat(claims),
        ["task", "model", "model score", "floor-joints", "floor-majority", "Δ (lower bound)", "verdict"],
        rows,
        keys,
        note="floor-joints reads only the final joint angles (the hand's closure), through the best of logistic "
        "regression, an RBF SVM and a random forest per fold; floor-majority is the measured chance.",
    )


def finding_joints(records: dict) -> Finding:
    claims, rows, keys = [], [], []
    names = [short(t) for t in hierarchy_tasks()["L2"]] + ["sim-known-object", "sim-unknown-object", *REAL_SET_TASKS]
    for name in names:
        cells = []
        for p in ONE_SHOT:
            w, wo = records[f"{name}-{p}"], records[f"{name}-{p}-nojoints"]
            tag = name.removeprefix("sim-")
            gain = JOINTS_UNKNOWN if "unknown" in name else JOINTS_KNOWN
            benefit = compare(w, wo, delta=NON_INFERIORITY, claim=f"{tag} {p}: with joints >= without")
            minor = compare(wo, w, delta=MINOR, claim=f"{tag} {p}: with joints - without < {MINOR:.2f}")
            on = None if w["task"]["protocol"]["kind"] == "logo" else w  # a logo task is paired per left-out group
            benefit, minor = thesis_effect(benefit, gain, on), thesis_effect(minor, -gain, on)
            claims += [benefit, minor]
            keys += [f"{name}-{p}", f"{name}-{p}-nojoints"]
            cells += [estimate(w).text(), estimate(wo).text(), f"{benefit.diff:+.3f}"]
        rows.append([name.removeprefix("sim-")] + cells + [floors(records, name)])
    rows.insert(
        0, ["thesis (AdaBoost, real): known / unknown", "82.5 / 73.8", "81.4 / 72.7", "+1.1 / +1.1", "", "", "", ""]
    )
    return Finding(
        "joints",
        "Joint data helps, but only a little",
        "table 3.2 (table 3.7's HMM runs are not made here)",
        "The average classification rate for known objects is 82.5% including joint data and 81.4% excluding it "
        "from the measurements. Thus, the inclusion of joint data seems to benefit the recognition but only to a "
        "minor effect. (3.3.2)",
        f"per object (level 2), for one classifier over all objects and for unknown objects: score(with joints) >= "
        f"score(without) - {NON_INFERIORITY}, and score(with) - score(without) < {MINOR} (paired per unit)",
        combine(claims),
        _stat(claims),
        ["task", "AdaBoost w/j", "AdaBoost wo/j", "Δ", "SVM w/j", "SVM wo/j", "Δ", FLOOR_COLUMN],
        rows,
        keys,
        note="The unknown-object rows are paired per left-out object (the hierarchy's 4 classes, df 3; the real "
        "set's 9 objects, df 8). The real set's rows are table 3.2's experiment (its thesis averages are the first "
        "row); the others are the same test on the hierarchy.",
    )


def per_class_scores(record: dict, classes: np.ndarray, metric: str | None = None) -> dict[str, float]:
    """Per object class, the mean over units of ``metric`` on that class's test episodes."""
    groups = {str(c): set(np.flatnonzero(classes == c).tolist()) for c in np.unique(classes)}
    return dict(sorted(per_episodes(record, groups, metric).items()))


def per_group(record: dict) -> dict[str, float]:
    """A leave-one-group-out record's score per left-out group (one unit each)."""
    return {tag: next(iter(v.values())) for tag, v in by_tag(record).items()}


def paired_by_group(a: dict[str, float], b: dict[str, float], claim: str) -> Comparison:
    """``a > b`` paired per group both score (objects or classes: disjoint test sets, no correction)."""
    groups = sorted(set(a) & set(b))
    return greater(np.array([a[g] for g in groups]), np.array([b[g] for g in groups]), test_fraction=0.0, claim=claim)


def finding_known_unknown(records: dict, episodes: dict) -> Finding:
    classes = np.asarray(episodes["sim-hierarchy-v3"]["object_class"])
    claims, rows, keys = [], [], []
    per = {}
    for p in ONE_SHOT:
        known, unknown = records[f"sim-known-object-{p}"], records[f"sim-unknown-object-{p}"]
        k, u = per_class_scores(known, classes), per_group(unknown)
        per[p] = (k, u)
        c = paired_by_group(k, u, f"{p}: known > unknown (paired per object class)")
        claims.append(thesis_effect(c, ONE_VS_UNKNOWN))
        natural, primitive = (
            estimate(records[f"sim-natural-object-{p}"]),
            estimate(records[f"sim-primitive-to-natural-{p}"]),
        )
        c = greater(natural, primitive, claim=f"{p}: the bottles' own model > the primitives' model")
        claims.append(thesis_effect(c, OWN_VS_PRIMITIVE, records[f"sim-natural-object-{p}"]))
        keys += [
            f"{t}-{p}"
            for t in ("sim-known-object", "sim-unknown-object", "sim-natural-object", "sim-primitive-to-natural")
        ]
    t = thesis.KNOWN_UNKNOWN["adaboost"]
    for g in sorted(per["svm"][0]):
        rows.append(
            [f"{g}: known / unknown", ""]
            + [f"{per[p][0].get(g, np.nan):.3f} / {per[p][1].get(g, np.nan):.3f}" for p in ONE_SHOT]
            + [""]
        )
    prim_t, own_t = PRIMITIVE_T, PRIMITIVE_T + OWN_VS_PRIMITIVE
    for label, run, ref in (
        ("known (one classifier, all objects)", "sim-known-object", _pct(t["all objects in one classifier"])),
        ("unknown (leave the object class out)", "sim-unknown-object", _pct(t["unknown"])),
        ("bottles, their own model", "sim-natural-object", _pct(own_t) + " (sim.)"),
        ("bottles, model of the primitives", "sim-primitive-to-natural", _pct(prim_t) + " (sim.)"),
    ):
        rows.append([label, ref] + [estimate(records[f"{run}-{p}"]).text() for p in ONE_SHOT] + [floors(records, run)])
    return Finding(
        "known-unknown",
        "Known objects score higher; a primitive's model transfers worse",
        "tables 3.2, 3.5 (tables 3.7 and 3.10's HMM runs are not made here)",
        "The results show that while the classification rate is lower than with known objects it is still possible "
        "to make predictions of the grasp stability on unknown objects to some extent. (3.3.2)",
        "per object class, known (its grasps in training) > unknown (left out), paired per class; the natural "
        "objects' own model > a model trained on the primitives",
        combine(claims),
        _stat(claims),
        ["", "thesis % (real unless marked)", "AdaBoost", "SVM", FLOOR_COLUMN],
        rows,
        keys,
        note="The known score of a class is the known-object classifier's balanced accuracy on that class's test "
        "grasps (mean over folds); the unknown score is the fold that leaves the class out. Four classes: df 3, "
        "so only a consistent difference can come out held (the detectable difference is in the statistic). "
        "The primitives' model is one test, so its interval is binomial over the test grasps.",
    )


def _object_name(object_id: str) -> str:
    return object_id.split("@", 1)[0]


def finding_real_set(records: dict, episodes: dict) -> Finding:
    """Table 3.2's known and unknown objects and table 3.3's primitive models, on the real set's nine objects."""
    objects = np.asarray(episodes["sim-real-set-v1"]["object_id"])
    claims, keys, per = [], [], {}
    for p in ONE_SHOT:
        known, unknown = records[f"sim-real-set-known-{p}"], records[f"sim-real-set-unknown-{p}"]
        k, u = per_class_scores(known, objects), per_group(unknown)
        m = {name: per_class_scores(records[f"{task}-{p}"], objects) for name, task in PRIMITIVES.items()}
        per[p] = (k, u, m)
        claims.append(
            thesis_effect(paired_by_group(k, u, f"real set {p}: known > unknown (paired per object)"), ONE_VS_UNKNOWN)
        )
        c = compare(
            unknown,
            records["sim-real-set-unknown-floor-majority"],
            claim=f"real set {p}: unknown > floor-majority (paired per left-out object)",
        )
        claims.append(thesis_effect(c, thesis.KNOWN_UNKNOWN["adaboost"]["unknown"] - 0.5))
        for name, by_object in m.items():
            claim = (
                f"real set {p}: unknown (trained on the other 8 objects) > the {name}'s model (paired per test object)"
            )
            claims.append(thesis_effect(paired_by_group(u, by_object, claim), UNKNOWN_VS_PRIMITIVE[name]))
        keys += [f"{t}-{p}" for t in (*REAL_SET_TASKS, *PRIMITIVES.values())]
    fj_known = per_class_scores(records["sim-real-set-known-floor-joints"], objects)
    fj_unknown = per_group(records["sim-real-set-unknown-floor-joints"])
    rows = []
    for g in sorted(per["svm"][0], key=lambda g: list(thesis.TABLE_3_2).index(_object_name(g))):
        t32, t33 = thesis.TABLE_3_2[_object_name(g)], thesis.TABLE_3_3.get(_object_name(g))
        ref = f"{_pct(t32[0])} / {_pct(t32[2])}" + (f"; {_pct(t33[0])} / {_pct(t33[1])}" if t33 else "")
        cells = []
        for p in ONE_SHOT:
            k, u, m = per[p]
            cell = f"{k.get(g, np.nan):.3f} / {u.get(g, np.nan):.3f}"
            if g in m["cylinder"]:
                cell += f"; {m['cylinder'][g]:.3f} / {m['box'].get(g, np.nan):.3f}"
            cells.append(cell)
        rows.append(
            [_object_name(g), ref, *cells, f"0.500 / {fj_known.get(g, np.nan):.3f}; {fj_unknown.get(g, np.nan):.3f}"]
        )
    t = thesis.KNOWN_UNKNOWN["adaboost"]
    for label, name, ref in (
        ("known (one classifier, all objects)", "sim-real-set-known", t["all objects in one classifier"]),
        ("unknown (leave the object out)", "sim-real-set-unknown", t["unknown"]),
        ("the cylinder's model, on the 7 others", PRIMITIVES["cylinder"], thesis.PRIMITIVE_REAL["adaboost cylinder"]),
        ("the box's model, on the 7 others", PRIMITIVES["box"], thesis.PRIMITIVE_REAL["adaboost box"]),
    ):
        rows.append([label, _pct(ref)] + [estimate(records[f"{name}-{p}"]).text() for p in ONE_SHOT])
        rows[-1].append(floors(records, name))
        keys += [f"{name}-{f}" for f in FLOORS]
    return Finding(
        "real-set",
        "The real set's simulated stand-ins: known objects score higher, unknown ones above chance, and variety "
        "beats a primitive",
        "tables 3.2, 3.3",
        "The results show that while the classification rate is lower than with known objects it is still possible "
        "to make predictions of the grasp stability on unknown objects to some extent. ... These results do not "
        "anymore seem adequate for a real system, which again suggests that the variety in the training data is "
        "essential. (3.3.2)",
        "on the nine objects of figure 3.7, per predictor: known (one classifier, the object's other grasps in "
        "training) > unknown (the object left out), paired per object; unknown > floor-majority, paired per "
        "left-out object; and unknown (trained on the 8 other objects) > a model trained on the cylinder or on the "
        "box alone, paired per test object (table 3.3's 7)",
        combine(claims),
        _stat(claims),
        ["object", "thesis % (real): known / unknown; cylinder / box model", "AdaBoost", "SVM", FLOOR_COLUMN],
        rows,
        keys,
        note="Per object: known / unknown, then (on table 3.3's seven objects) the cylinder's / the box's model; "
        "the floors cell is floor-majority (0.500 on every object under balanced accuracy) / floor-joints known; "
        "unknown. "
        "The known score of an object is the one classifier's balanced accuracy on that object's test grasps (mean "
        "over folds), the unknown score the fold that leaves the object out, a primitive's score its model's on "
        "that object's grasps. sim-real-set-v1 has 20 grasps per object, a tenth of the thesis' 200, and the "
        "thesis' known column is a classifier per object (here one over all objects, the thesis' 78.6 % row): "
        "the per-object scores are coarse, and the detectable differences in the statistic say what that costs.",
    )


def holdout_fraction(record: dict) -> float:
    """The share of the grasps a learning curve's hold-out tests on (its protocol's ``test_size``). The
    corrected variance takes it, not the units' n_test / (n_test + n_train): the hold-outs' differences are
    correlated through their overlapping test sets and training pools, and a simulation with a known truth
    (tests/graspbench/harness/test_learning_curve_coverage.py) found that correlation far below this
    fraction (0.006-0.02), so the ratio it gives (0.25) covers, conservatively; the units' own ratios
    (6.24 at 25 per class, 1.56 at 100) have no such derivation and never hold a true gain."""
    return float(record["task"]["protocol"]["test_size"])


def finding_sample_size(records: dict) -> Finding:
    small, large = (str(s) for s in SIZES_PER_CLASS)
    claims, rows, keys = [], [], []
    curves = {}
    for p in (*ONE_SHOT, "hmm"):
        r = records[f"sim-sample-size-{p}"]
        curves[p] = by_tag(r)
        reps = sorted(set(curves[p][small]) & set(curves[p][large]))
        a, b = (np.array([curves[p][s][k] for k in reps]) for s in (large, small))
        c = greater(
            a,
            b,
            test_fraction=holdout_fraction(r),
            claim=f"{p}: {large} > {small} training grasps per class (paired per hold-out)",
        )
        if p != "hmm":  # the thesis claims the gain for AdaBoost (table 3.1); its HMM barely changes (3.6)
            claims.append(thesis_effect(c, SAMPLES_200_50))  # fixed training sizes: more grasps only test more
        keys.append(f"sim-sample-size-{p}")
        tf = holdout_fraction(r)
        rows.append(
            [p]
            + [Estimate.of(list(curves[p][s].values()), test_fraction=tf).text() for s in sorted(curves[p], key=int)]
        )
    f = curves.get("svm", {})
    rows.append(
        ["floors: majority / joints"]
        + [
            " / ".join(f"{np.nanmean(list(by_tag(records[f'sim-sample-size-{fl}'])[s].values())):.3f}" for fl in FLOORS)
            if all(s in by_tag(records[f"sim-sample-size-{fl}"]) for fl in FLOORS)
            else "—"
            for s in sorted(f, key=int)
        ]
    )
    hmm_claims = []
    h = curves["hmm"]
    for p in ONE_SHOT:
        o = curves[p]
        reps = sorted(set(h[small]) & set(h[large]) & set(o[small]) & set(o[large]))
        drop_o = np.array([o[large][k] - o[small][k] for k in reps])
        drop_h = np.array([h[large][k] - h[small][k] for k in reps])
        c = greater(
            drop_o,
            drop_h,
            test_fraction=holdout_fraction(records["sim-sample-size-hmm"]),
            claim=f"{p}'s loss from {large} to {small} per class > the HMM's",
        )
        hmm_claims.append(thesis_effect(c, SAMPLES_200_50 - HMM_200_50))
    return Finding(
        "sample-size",
        "More training grasps raise the rate; the HMM loses less on small sets",
        "tables 3.1, 3.6",
        "In the case of the white bottle data set, where the classification rate is lower, the results show that "
        "more than 200 samples could be useful in increasing the classification performance. (3.3.2) ... Compared "
        "to the one-shot model, the temporal model seems to have better generalization capability in that the "
        "classification rate does not decrease significantly with smaller data sets. (3.3.3)",
        f"per one-shot predictor: score at {large} per class > at {small} per class (the thesis' 200 and 50 "
        f"samples), paired per hold-out; and the one-shot models' loss from {large} to {small} > the HMM's (paired "
        "per hold-out); the variance is corrected with the hold-out's test fraction (0.2)",
        combine(claims + hmm_claims),
        _stat(claims + hmm_claims),
        ["predictor"] + [f"{s} per class" for s in sorted(f, key=int)],
        rows,
        keys + [f"sim-sample-size-{fl}" for fl in FLOORS],
        "sample_size.png",
        "sim-sample-size-v2: every object and strategy of sim-hierarchy-v3, fixed 20 % hold-outs, training sets "
        "of 10-200 grasps per class drawn from the rest. The HMM runs fewer hold-outs than the one-shot models; "
        "the loss comparison uses the hold-outs both have. The HMM's own 100 > 25 is shown, not claimed: the thesis "
        "reports its rate nearly flat (table 3.6: -1.5 points from 200 to 50 samples). The corrected variance takes "
        "the hold-out's test fraction, 0.2 (ratio 0.25): a simulation with a known truth "
        "(tests/graspbench/harness/test_learning_curve_coverage.py: two Gaussian classes in 5 dimensions, a "
        "nearest-class-mean learner, 400-600 grasps, this protocol's 20 hold-outs) covered the true gain with it "
        "at 0.998-1.000 (conservative: the hold-outs' differences correlated at 0.006-0.02); the units' mean "
        "n_test / (n_test + n_train) that the page used before (0.721, ratio 2.58) held no true gain there. "
        "That world is not these records' (AdaBoost and an SVM on 1,560 grasps): the coverage is shown for the "
        "design, not measured on them.",
    )


def finding_hmm_topology(records: dict) -> Finding:
    lr, erg = HMM_TOPOLOGIES["left-right"], HMM_TOPOLOGIES["ergodic"]
    claims, rows = [], []
    for t in HMM_NODES:
        a, b = records[f"{t}-{lr}"], records[f"{t}-{erg}"]
        c = compare(a, b, delta=NON_INFERIORITY, claim=f"{t.removeprefix('sim-')}: left-to-right >= ergodic")
        level, _, node = t.removeprefix("sim-hierarchy-").partition("-")
        ref = thesis.HIERARCHY_HMM[level].get(thesis_node(node), (None, None))
        c = thesis_effect(c, None if ref[0] is None else ref[0] - ref[1], a)
        claims.append(c)
        rows.append(
            [
                t.removeprefix("sim-"),
                _pct(ref[0]),
                _pct(ref[1]),
                estimate(a).text(),
                estimate(b).text(),
                f"{c.diff:+.3f} (≥ {c.low:+.3f})",
                c.verdict,
                floors(records, t),
            ]
        )
    return Finding(
        "hmm-topology",
        "Left-to-right HMMs do at least as well as ergodic ones",
        f"table 3.9 on the hierarchy's {len(HMM_NODES)} level-3 nodes (the quote is table 3.7's, real objects)",
        "LR seems to outperform ERG slightly in both cases but the difference is not significant. (3.3.3)",
        f"score(left-to-right) >= score(ergodic) - {NON_INFERIORITY}, per level-3 node (paired per fold)",
        combine(claims),
        _stat(claims),
        ["task", "thesis LR %", "thesis ERG %", "left-to-right", "ergodic", "Δ (lower bound)", "verdict", FLOOR_COLUMN],
        rows,
        [f"{t}-{s}" for t in HMM_NODES for s in (lr, erg)],
    )


# --- chapter 4 -------------------------------------------------------------------------------------
def _pt(records: dict, o: str, variant: str) -> dict:
    return records[f"sim-pose-touch-{o}-klr-{variant}"]


def above_chance(records: dict, o: str, variant: str) -> tuple[bool, str]:
    """Does KLR on ``variant`` alone ("tactile" or "pose") beat chance (floor-majority, paired per unit) on
    object ``o``? A combination claim "touch + pose >= X" is trivially met where X sits at or below chance
    (anti-learning on a few training grasps): a part whose single modality X does not beat chance is not
    counted."""
    chance, r = records[f"sim-pose-touch-{o}-floor-majority"], _pt(records, o, variant)
    name = {"tactile": "touch", "pose": "pose"}[variant]
    if compare(r, chance, claim=f"{o}: {name} > chance").verdict == statistics.HELD:
        return True, ""
    return False, f"{name} {estimate(r).mean:.3f} not above chance {estimate(chance).mean:.3f}"


def _counted(c: Comparison, ok: bool, why: str) -> str:
    return c.verdict if ok else f"({c.verdict}; not tested: {why})"


def gated(c: Comparison, ok: bool, why: str) -> Comparison:
    """``c`` where its comparator beats chance; else the same claim untested (undecided, infinite bounds):
    a finding cannot hold on a part it could not test, and an untested part cannot fail it."""
    if ok:
        return c
    inf = float("inf")
    return replace(c, claim=f"{c.claim} (not tested: {why})", se=inf, low=-inf, high=inf,
                   verdict=statistics.INCONCLUSIVE, p_against=1.0, p_for=1.0)  # fmt: skip


def finding_pose_touch(records: dict) -> Finding:
    claims, rows, skipped = [], [], []
    for o in OBJECTS:
        t, p, tp = (_pt(records, o, v) for v in ("tactile", "pose", "tactile+pose"))
        parts = [
            compare(tp, x, delta=NON_INFERIORITY, claim=f"{o}: touch+pose >= {name}")
            for x, name in ((t, "touch"), (p, "pose"))
        ]
        gates = [above_chance(records, o, v) for v in ("tactile", "pose")]
        claims += [gated(c, ok, why) for c, (ok, why) in zip(parts, gates)]
        skipped += [f"{o} ({why})" for ok, why in gates if not ok]
        rows.append(
            [o]
            + [estimate(r).text() for r in (t, p, tp)]
            + [_counted(c, ok, why) for c, (ok, why) in zip(parts, gates)]
            + [floors(records, f"sim-pose-touch-{o}")]
        )
    return Finding(
        "pose-touch",
        "Touch + pose is at least as good as either alone",
        "figure 4.11",
        "In summary, visual and tactile data together led to at least as good classification rates as visual or "
        "tactile data alone. (4.3.3)",
        f"per object: score(touch+pose) >= score(touch) - {NON_INFERIORITY} and >= score(pose) - {NON_INFERIORITY} "
        "(paired per fold), each part counted where its single modality beats chance",
        combine(claims),
        _stat(claims),
        ["object", "touch", "pose", "touch + pose", "≥ touch", "≥ pose", FLOOR_COLUMN],
        rows,
        [f"sim-pose-touch-{o}-klr-{v}" for o in OBJECTS for v in ("tactile", "pose", "tactile+pose")],
        "pose_touch.png",
        _gate_note(skipped),
    )


def _gate_note(skipped: list[str]) -> str:
    rule = (
        'A part "touch + pose against X" is tested only where X alone (touch or pose) beats chance '
        "(floor-majority, paired per fold, one-sided 95 %): against a single modality at or below chance, "
        "the combination is not tested, and the part stays undecided (the finding cannot hold on it)."
    )
    return rule + (f" Not tested: {'; '.join(skipped)}." if skipped else "")


def per_repeat(record: dict, fn) -> dict[int, float]:
    """``fn(y, p)`` on each repeat's test predictions pooled over its folds (every episode once)."""
    ys: dict[int, list] = {}
    ps: dict[int, list] = {}
    for u in record["units"]:
        if u["status"] == "ok":
            ys.setdefault(u["repeat"], []).extend(u["y"])
            ps.setdefault(u["repeat"], []).extend(u["p"])
    return {k: float(fn(np.asarray(ys[k]), np.asarray(ps[k], float))) for k in sorted(ys)}


def partial_auc(y: np.ndarray, p: np.ndarray) -> float:
    """McClish's standardised partial AUC up to FPR MAX_FPR (scikit-learn's ``max_fpr``): 0.5 is chance.

    The bootstrap's own count-weighted version on every grasp once (scikit-learn's within 1e-12,
    tests/experiments/test_resampling.py), without the input validation that made scikit-learn's
    1,620 calls 8 s of the thesis page's rebuild."""
    from experiments.reproduce.resampling import partial_auc as counted

    return counted(np.asarray(y) == 1, p, MAX_FPR)  # NaN without both classes, as scikit-learn 1.9 gives


def repeat_scores(record: dict) -> tuple[dict[int, dict[int, float]], dict[int, int]]:
    """({repeat: {episode: P(stable)}}, {episode: label}): each repeat's out-of-fold predictions (ok units)."""
    by: dict[int, dict[int, float]] = {}
    label: dict[int, int] = {}
    for u in record["units"]:
        if u["status"] == "ok":
            row = by.setdefault(u["repeat"], {})
            for e, y, q in zip(u["episode_index"], u["y"], u["p"]):
                row[int(e)], label[int(e)] = float(q), int(y)
    return by, label


def pauc_claim(a: dict, b: dict, claim: str, seed: int = 0) -> Comparison:
    """pAUC(A) > pAUC(B) on the same grasps: the mean over their common repeats of the difference, with a
    stratified bootstrap over grasps (:func:`experiments.reproduce.resampling.bootstrap_pauc_difference`;
    the repeats re-use the grasps, so their spread is not the estimate's), t on n_grasps - 1 df."""
    from experiments.reproduce.resampling import bootstrap_pauc_difference

    (ra, label), (rb, _) = repeat_scores(a), repeat_scores(b)
    reps = sorted(set(ra) & set(rb))  # a failed fold loses its grasps from that repeat only
    grasps = sorted(set.intersection(*(set(ra[k]) & set(rb[k]) for k in reps))) if reps else []
    y = np.array([label[e] for e in grasps], int)
    if min(np.bincount(y, minlength=2), default=0) < 2:  # the bootstrap needs two grasps of each class
        return gated(statistics.from_standard_error(0.0, 1.0, 1, claim=claim), False, "too few scored grasps")
    xa, xb = (np.array([[r[k][e] for e in grasps] for k in reps]) for r in (ra, rb))
    boot = bootstrap_pauc_difference(y, xa, xb, max_fpr=MAX_FPR, seed=seed)
    return statistics.from_standard_error(boot["diff"], boot["se"], boot["n"] - 1, claim=claim)


def finding_pose_touch_roc(records: dict) -> Finding:
    claims, rows, skipped = [], [], []
    for o in OBJECTS:
        t, p, tp = (_pt(records, o, v) for v in ("tactile", "pose", "tactile+pose"))
        pt, pp, ptp = (per_repeat(r, partial_auc) for r in (t, p, tp))  # once each, reused below
        parts = [pauc_claim(tp, x, f"{o}: pAUC(touch+pose) > pAUC({name})") for x, name in ((t, "touch"), (p, "pose"))]
        gates = [above_chance(records, o, v) for v in ("tactile", "pose")]
        claims += [gated(c, ok, why) for c, (ok, why) in zip(parts, gates)]
        skipped += [f"{o} ({why})" for ok, why in gates if not ok]
        pa = [float(np.mean(list(v.values()))) for v in (pt, pp, ptp)]
        tpr = [np.mean(list(per_repeat(r, lambda y, q: _tpr_at(y, q, 0.05)).values())) for r in (t, p, tp)]
        pauc = lambda r: float(np.mean(list(per_repeat(r, partial_auc).values())))  # noqa: E731
        rows.append(
            [o]
            + [f"{e:.3f}" for e in pa]
            + [" / ".join(f"{x:.2f}" for x in tpr)]
            + [_counted(c, ok, why) for c, (ok, why) in zip(parts, gates)]
            + [floors(records, f"sim-pose-touch-{o}", of=pauc)]
        )
    return Finding(
        "pose-touch-roc",
        "Touch + pose accepts fewer unstable grasps",
        "figure 4.12",
        "Furthermore, as seen from the ROC curves, visual and tactile data together provided low false positive rates "
        "compared to using only visual or tactile data for all the objects. (4.3.3)",
        f"per object: the ROC of touch + pose lies above each single modality's where false positives are few: "
        f"standardised partial AUC up to FPR {MAX_FPR} of touch+pose > that of touch and > that of pose (each "
        "repeat's predictions pooled over its folds, the mean over repeats of the difference, with a stratified "
        "bootstrap over the object's grasps), each part counted where its single modality beats chance",
        combine(claims),
        _stat(claims),
        [
            "object",
            "pAUC touch",
            "pAUC pose",
            "pAUC touch + pose",
            "TPR at FPR ≤ 5 %: touch / pose / both",
            "> touch",
            "> pose",
            "pAUC floors: majority / joints",
        ],
        rows,
        [f"sim-pose-touch-{o}-klr-{v}" for o in OBJECTS for v in ("tactile", "pose", "tactile+pose")],
        "pose_touch_roc.png",
        "A fold holds 8 of an object's 40 grasps, too few for a ROC at low FPR, so each repeat's five folds are "
        "pooled (every grasp once; the pAUC columns are the means over repeats). The repeats re-use the same 40 "
        "grasps, so their spread misses which grasps were drawn: the standard error is a stratified bootstrap over "
        "the grasps (2,000 resamples, the same for both models and every repeat), 0.9-2.7 times the per-repeat "
        "one on these records (2.7 on the box against touch, 1.8 on the spray bottle). "
        "It takes the models' scores as fixed (retraining on other grasps is not in it) and runs a little "
        "small at 40 grasps: in a binormal world of fixed models with a small retraining jitter "
        "(tests/experiments/test_resampling.py) a nominal one-sided 95 % bound covered the truth 93 % of the "
        "time, the per-repeat correction 70 %; with retraining's own variation the bootstrap's coverage can "
        "only be lower. pAUC "
        "0.5 is chance, 1 a perfect ranking in the region. " + _gate_note(skipped),
    )


def _tpr_at(y: np.ndarray, p: np.ndarray, max_fpr: float) -> float:
    from graspbench.harness.metrics import tpr_at_fpr

    return tpr_at_fpr(y, p, max_fpr)


def separation(y, p) -> float:
    """Mean P(stable) of the stable test grasps minus that of the unstable ones (how far apart figure 4.13's
    two distributions sit)."""
    y, p = np.asarray(y), np.asarray(p, float)
    return float(p[y == 1].mean() - p[y == 0].mean()) if len(np.unique(y)) == 2 else float("nan")


def mean_separation(record: dict) -> float:
    return float(np.nanmean([separation(u["y"], u["p"]) for u in record["units"] if u["status"] == "ok"]))


def finding_confidence(records: dict) -> Finding:
    claims, rows, skipped = [], [], []
    for o in OBJECTS:
        t, tp, p = (_pt(records, o, v) for v in ("tactile", "tactile+pose", "pose"))
        sep = {
            k: {u["unit"]: separation(u["y"], u["p"]) for u in r["units"] if u["status"] == "ok"}
            for k, r in (("t", t), ("p", p), ("tp", tp))
        }
        units = sorted(set(sep["t"]) & set(sep["tp"]))
        c = greater(
            np.array([sep["tp"][k] for k in units]),
            np.array([sep["t"][k] for k in units]),
            test_fraction=t["splits"]["test_fraction"],
            claim=f"{o}: separation(touch+pose) > separation(touch)",
        )
        ok, why = above_chance(records, o, "tactile")  # the part compares with touch alone
        if o in CONFIDENT_OBJECTS:
            claims.append(gated(c, ok, why))
        skipped += [f"{o} ({why})"] if o in CONFIDENT_OBJECTS and not ok else []
        tf = t["splits"]["test_fraction"]
        rows.append(
            [o]
            + [_signed(Estimate.of(list(sep[k].values()), test_fraction=tf)) for k in ("t", "p", "tp")]
            + [_counted(c, ok, why) if o in CONFIDENT_OBJECTS else f"({c.verdict}; not claimed)"]
            + [floors(records, f"sim-pose-touch-{o}", of=mean_separation)]
        )
    return Finding(
        "confidence",
        "Vision separates stable from unstable with more confidence on the regular objects",
        "figure 4.13",
        "As supported by these distributions, for the box and the cylindrical bottle, stable and unstable cases were "
        "separated with higher confidence by including visual data rather than only using tactile data. (4.3.3)",
        "for the box and the cylindrical bottle: mean P(stable | stable) - mean P(stable | unstable) of touch + pose "
        "> that of touch alone (paired per fold)",
        combine(claims),
        _stat(claims),
        [
            "object",
            "separation touch",
            "separation pose",
            "separation touch + pose",
            "touch + pose > touch",
            "separation floors: majority / joints",
        ],
        rows,
        [f"sim-pose-touch-{o}-klr-{v}" for o in OBJECTS for v in ("tactile", "pose", "tactile+pose")],
        "confidence.png",
        "The thesis claims no difference for the other two objects; theirs are shown, not tested. "
        + _gate_note(skipped),
    )


def noise_variant(level: float) -> str:
    return f"pose_noise_{level:g}mm_{level:g}deg"


def finding_pose_noise(records: dict) -> Finding:
    top = noise_variant(POSE_NOISE[-1])
    claims, rows = [], []
    for o in OBJECTS:
        p, tp = _pt(records, o, "pose"), _pt(records, o, "tactile+pose")
        chance = records[f"sim-pose-touch-{o}-floor-majority"]
        units = common(p, tp, chance)
        floor = on(chance, units)
        tf = p["splits"]["test_fraction"]
        pose_top, tp_top = on(p, units, variant=top), on(tp, units, variant=top)
        parts = [
            greater(on(p, units), pose_top, test_fraction=tf, claim=f"{o}: pose-only falls with noise"),
            greater(
                floor + NEAR_CHANCE,
                pose_top,
                test_fraction=tf,
                claim=f"{o}: pose-only < chance ({floor.mean():.2f}, floor-majority) + {NEAR_CHANCE:.2f} at "
                f"{POSE_NOISE[-1]:g} mm/deg",
            ),
            greater(tp_top, pose_top, test_fraction=tf, claim=f"{o}: touch+pose > pose at {POSE_NOISE[-1]:g} mm/deg"),
            greater(tp_top, floor, test_fraction=tf, claim=f"{o}: touch+pose > chance at {POSE_NOISE[-1]:g} mm/deg"),
        ]
        claims += parts
        curve = lambda r: " / ".join(  # noqa: E731
            f"{estimate(r, variant=v).mean:.2f}" for v in [None] + [noise_variant(x) for x in POSE_NOISE]
        )
        rows.append(
            [
                o,
                curve(p),
                curve(tp),
                estimate(p, variant=top).text(),
                estimate(tp, variant=top).text(),
                f"{floor.mean():.3f}",
                parts[1].verdict,
                combine(parts),
                floors(records, f"sim-pose-touch-{o}"),
            ]
        )
    levels = "0 / " + " / ".join(f"{x:g}" for x in POSE_NOISE)
    return Finding(
        "pose-noise",
        "Pose noise drives pose-only towards chance; touch keeps it up",
        "figure 4.14",
        "For large deviations around 30 mm and 30°, visual data become useless as confirmed by the classification "
        "rates around 50%. For all objects, adding tactile data helped to achieve a better discrimination as "
        "vision-and-tactile-based classifier yielded better classification rates than the vision-based classifier. "
        "(4.3.4)",
        f"per object, at {POSE_NOISE[-1]:g} mm / {POSE_NOISE[-1]:g}°: pose-only has fallen, to within "
        f"{NEAR_CHANCE:.2f} of chance (floor-majority's measured score), touch + pose beats pose-only and "
        "stays above chance (all paired per fold)",
        combine(claims),
        _stat(claims),
        [
            "object",
            f"pose-only at {levels} mm (= °)",
            f"touch + pose at {levels}",
            f"pose at {POSE_NOISE[-1]:g}",
            f"touch + pose at {POSE_NOISE[-1]:g}",
            "chance (floor-majority)",
            f"pose < chance + {NEAR_CHANCE:.2f}",
            "verdict",
            FLOOR_COLUMN,
        ],
        rows,
        [f"sim-pose-touch-{o}-{v}" for o in OBJECTS for v in ("klr-pose", "klr-tactile+pose", "floor-majority")],
        "pose_noise.png",
        "Noise moves the tracked object pose by exactly d mm and turns it by d° (graspbench.sensing.pose_noise); the "
        "object-relative hand pose derived from it moves with it, as in the thesis. The approach angle to gravity "
        "(K_a, eq. 4.4) comes from the arm's kinematics ('Gripper poses are simply obtained from the kinematics of "
        "the robot', 4.2), so it is not perturbed, in the thesis nor here.",
    )


# --- chapter 5 -------------------------------------------------------------------------------------
def _ch5(records: dict, name: str) -> dict[str, np.ndarray]:
    bn, kf, kp = records[f"{name}-bn"], records[f"{name}-klr-full"], records[f"{name}-klr-partial"]
    units = common(bn, kf, kp)
    return {
        "KLR full": on(kf, units),
        "KLR partial": on(kp, units),
        "BN full": on(bn, units),
        "BN partial": on(bn, units, variant=PARTIAL),
    }


def finding_partial(records: dict) -> Finding:
    claims, rows, keys = [], [], []
    for name in CHAPTER5_TASKS:
        bn = records[f"{name}-bn"]
        auc = _ch5(records, name)
        tf = bn["splits"]["test_fraction"]
        ref = thesis.TABLE_5_2.get(bn["task"]["target"])
        c = greater(
            auc["KLR full"] - auc["KLR partial"],
            auc["BN full"] - auc["BN partial"],
            test_fraction=tf,
            claim=f"{name.removeprefix('sim-')}: KLR's loss > BN's loss",
        )
        if ref:  # table 5.2 holds the three task labels; the stability label is the plan's own, shown only
            c = replace(c, effect=(ref[0][0] - ref[1][0]) - (ref[2][0] - ref[3][0]), grasps=bn["dataset"]["episodes"])
            claims.append(c)
        cells = [
            (f"{r[0]:.2f} / " if ref else "— / ") + f"{np.nanmean(v):.3f} ({np.nanstd(v, ddof=1):.3f})"
            for r, v in zip(ref or [None] * 4, auc.values())
        ]
        fin = {k: v[np.isfinite(v)] for k, v in auc.items()}
        tests = [
            margin_test(fin["KLR full"], fin["KLR partial"])["accepted"],
            margin_test(fin["BN full"], fin["BN partial"])["accepted"],
        ]
        rows.append(
            [name.removeprefix("sim-"), bn["task"]["target"]]
            + cells
            + [
                f"{c.diff:+.3f} (≥ {c.low:+.3f})",
                " / ".join("accepted" if x else "rejected" for x in tests),
                c.verdict if ref else f"({c.verdict}; not in table 5.2)",
                floors(records, name),
            ]
        )
        keys += [f"{name}-bn", f"{name}-klr-full", f"{name}-klr-partial"]
    return Finding(
        "partial-observation",
        "The Bayesian network loses less than KLR from full to partial observation",
        "table 5.2",
        "However under partial observation their performance drop was larger compared to the BNs. (5.5)",
        "per task of table 5.2 (hand-over, pouring, dishwashing): AUC(KLR full) - AUC(KLR partial) > AUC(BN full) "
        "- AUC(BN partial) (paired per hold-out); the thesis' one-sided t-test 'full - 0.07 > partial' is shown per "
        "family",
        combine(claims),
        _stat(claims),
        [
            "task",
            "label",
            "KLR full (thesis / ours, sd)",
            "KLR partial",
            "BN full",
            "BN partial",
            "KLR loss − BN loss",
            "'full − 0.07 > partial': KLR / BN (thesis: accepted / rejected)",
            "verdict",
            FLOOR_COLUMN,
        ],
        rows,
        keys,
        "partial.png",
        "The inputs are not equal, and the thesis' were not either: the BN reads the object class (obcl), the "
        "object and action variables and the hand's (touch and joints) through its discretised network; KLR full "
        "reads touch and the object-relative pose, and KLR partial (a second KLR, a discriminative model cannot "
        "marginalise) the pose only. sim-partial-observation-v2 is the stability label on the balanced hierarchy, a "
        "task the plan adds: it is not in table 5.2, so its row is shown and not tested. "
        "Where BN full and BN partial score alike, touch carries nothing the BN uses on that task, and both losses "
        "sit near 0.",
    )


def finding_klr_vs_bn(records: dict) -> Finding:
    claims, rows = [], []
    for name in CHAPTER5_TASKS:
        auc = _ch5(records, name)
        tf = records[f"{name}-bn"]["splits"]["test_fraction"]
        c = greater(
            auc["KLR full"],
            auc["BN full"],
            test_fraction=tf,
            claim=f"{name.removeprefix('sim-')}: AUC(KLR full) > AUC(BN full)",
        )
        ref = thesis.TABLE_5_2.get(records[f"{name}-bn"]["task"]["target"])
        if ref:  # as in finding_partial: table 5.2's three task labels only
            c = replace(c, effect=ref[0][0] - ref[2][0], grasps=records[f"{name}-bn"]["dataset"]["episodes"])
            claims.append(c)
        rows.append(
            [
                name.removeprefix("sim-"),
                f"{ref[0][0]:.2f} / {ref[2][0]:.2f}" if ref else "—",
                f"{np.nanmean(auc['KLR full']):.3f} / {np.nanmean(auc['BN full']):.3f}",
                f"{c.diff:+.3f} (≥ {c.low:+.3f})",
                c.verdict if ref else f"({c.verdict}; not in table 5.2)",
                floors(records, name),
            ]
        )
    return Finding(
        "klr-vs-bn",
        "Under full observation KLR beats the Bayesian network",
        "table 5.2",
        "Under full observations, KLR models performed better than BNs. (5.4)",
        "per task of table 5.2 (hand-over, pouring, dishwashing): AUC(KLR full) > AUC(BN full), paired per hold-out",
        combine(claims),
        _stat(claims),
        ["task", "thesis KLR / BN", "ours KLR / BN", "Δ (lower bound)", "verdict", FLOOR_COLUMN],
        rows,
        [f"{n}-{k}" for n in CHAPTER5_TASKS for k in ("bn", "klr-full")],
        note="sim-partial-observation-v2 (the stability label, a task the plan adds) is not in table 5.2: its row "
        "is shown and not tested.",
    )


SELECTED_H = {"sim-tasks-hand-over": "iC", "sim-tasks-pouring": "aNV", "sim-tasks-dishwashing": "aNV"}  # figure 5.6


def finding_selection(selection: dict) -> Finding:
    """Figure 5.6's haptic variables: which of iC and aNV the variable selection keeps, per task."""
    claims, rows = [], []
    for name, named in SELECTED_H.items():
        other = ({"iC", "aNV"} - {named}).pop()
        chosen = [set(c) for c in selection["tasks"][name]["selected"]]
        a = np.array([named in c for c in chosen], float)
        b = np.array([other in c for c in chosen], float)
        share = f"{name.removeprefix('sim-')}: {named} kept in most selections"
        c = greater(a, np.full(len(a), 0.5), test_fraction=0.2, claim=share)  # overlapping training parts: corrected
        claims.append(c)
        counts = {v: sum(v in c for c in chosen) for v in selection["candidates"]}
        kept = ", ".join(f"{v} {n}" for v, n in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])) if n)
        rows.append(
            [name.removeprefix("sim-"), named, f"{int(a.sum())} / {int(b.sum())} of {len(chosen)}", kept, c.verdict]
        )
    return Finding(
        "selection",
        "The variable selection keeps iC for hand-over and aNV for pouring and dishwashing",
        "5.3.2, table 5.1, figure 5.6",
        "Considering haptic features H, hand-over task selected iC, whereas pouring and dishwashing tasks both "
        "selected aNV. (5.4.1)",
        "per task, over the selections made on its first hold-outs' training parts: the haptic variable the thesis "
        "names is kept in more than half of them (its share over the hold-outs > 0.5, with the corrected resampled "
        "variance: the training parts overlap)",
        combine(claims),
        _stat(claims),
        ["task", "thesis keeps", "kept: named / other", "every variable kept (hold-outs)", "verdict"],
        rows,
        note="The selection is baselines.bayesnet.select_variables (the Markov blanket of S in a network over "
        f"every candidate, then greedy SVM-scored removal, at most two variables per group, obcl and npos always "
        f"kept) over {', '.join(selection['candidates'])} (table 5.1 without cvex, which the datasets cannot give), "
        "on the training part of each hold-out; the other haptic variable's count is shown beside. No model is "
        "scored here, so there are no floors.",
    )


# --- table 3.11 ------------------------------------------------------------------------------------
def planner_table(planner) -> dict:
    """What table 3.11 needs of the unselected planner trials: per grasp, object, analytic label, outcome,
    and the three quality numbers the label is read from (for the thresholds' sensitivity)."""
    from graspbench.data.analytic import analytic_labels

    return {
        "dataset": planner.root.name,
        "object_id": [str(x) for x in planner.episode_field("object_id")],
        "analytic": [int(x) for x in analytic_labels(planner.episode_field("quality"))],
        "held": [int(x) for x in planner.labels],
        "quality": [[round(float(v), 6) for v in q] for q in planner.episode_field("quality")],
    }


CUPS = ("white_cup", "green_cup")  # table 3.11's small, light objects: simulation's labels matched the real ones
# 3.4.3: "for the green cup, 2 out of 8 unstable and 1 out of 21 stable grasps in simulation" flipped on the robot
CUP_AGREEMENT = {"green_cup": (8 - 2 + 21 - 1) / (8 + 21) - (1 - ANALYTIC_FAILED)}


SCALINGS = (0.5, 0.75, 1.0, 1.5, 2.0)  # each quality threshold times these: table 3.11's verdict over them


def threshold_sensitivity(table: dict) -> str:
    """Table 3.11's verdict with each analytic threshold scaled in turn (the other two as they are), from the
    planner trials' recorded quality; empty where the table has none (older records)."""
    from dataclasses import replace as with_field

    from graspbench.data.analytic import QualityThresholds, analytic_labels

    if "quality" not in table:
        return ""
    base = QualityThresholds()
    cells = []
    for name in ("min_force", "min_torque", "max_cmc"):
        verdicts = []
        for k in SCALINGS:
            t = with_field(base, **{name: getattr(base, name) * k})
            # x1 is the headline itself (the stored quality is rounded to 6 decimals)
            labels = table["analytic"] if k == 1 else analytic_labels(table["quality"], t).tolist()
            relabelled = dict(table, analytic=labels)
            verdicts.append(f"×{k:g} {finding_analytic(relabelled, sensitivity=False).verdict}")
        cells.append(f"{name} ({getattr(base, name):g}): " + ", ".join(verdicts))
    return "Sensitivity of the verdict to the thresholds, each scaled with the others kept: " + "; ".join(cells) + "."


def finding_analytic(table: dict, *, sensitivity: bool = True) -> Finding:
    """Table 3.11 per object, as the thesis gives it: each bottle's rate of analytically stable grasps that
    fail, and each cup's agreement of the analytic label with the lift."""
    analytic, held = np.asarray(table["analytic"]), np.asarray(table["held"]) == 1
    objects = np.array([_object_name(o) for o in np.asarray(table["object_id"]).astype(str)])  # scales: one object
    grasps = len(objects)
    rows, claims = [], []
    for name in sorted(set(objects)):
        mine = objects == name
        s, u = mine & (analytic == 1), mine & (analytic == 0)
        k, n = int((~held[s]).sum()), int(s.sum())
        lo, hi = statistics.wilson(k, n)
        wrong = int((held[mine] != (analytic[mine] == 1)).sum())
        thesis_rate = _thesis_failed(name)
        if thesis_rate is not None:
            c = statistics.proportion_above(
                k, n, ANALYTIC_FAILED, claim=f"{_object_name(name)}: more than {ANALYTIC_FAILED:.0%} of its "
                f"analytically stable grasps fail ({k} of {n})",
            )  # fmt: skip
            claims.append(replace(c, effect=thesis_rate - ANALYTIC_FAILED, grasps=grasps))
        elif name in CUPS:
            c = statistics.proportion_above(
                int(mine.sum()) - wrong, int(mine.sum()), 1 - ANALYTIC_FAILED,
                claim=f"{_object_name(name)}: the analytic label agrees with the lift on more than "
                f"{1 - ANALYTIC_FAILED:.0%} of its grasps ({int(mine.sum()) - wrong} of {int(mine.sum())})",
            )  # fmt: skip
            claims.append(replace(c, effect=CUP_AGREEMENT.get(name), grasps=grasps))
        else:
            c = None
        rows.append(
            [
                _object_name(name),
                str(int(mine.sum())),
                f"{k} / {n}" + (f" = {k / n:.0%} [{lo:.0%}, {hi:.0%}]" if n else ""),
                f"{int(held[u].sum())} / {int(u.sum())}",
                f"{int(mine.sum()) - wrong} / {int(mine.sum())}",
                _pct(thesis_rate) if thesis_rate is not None else "similar labels" if c else "—",
                c.verdict if c else "not claimed",
            ]
        )
    return Finding(
        "analytic",
        "A fifth or more of each bottle's analytically stable grasps fail when lifted; on the cups the labels agree",
        "table 3.11",
        "For small and light objects such as the white cup and the green cup, labels in simulation were in general "
        "similar to the labels obtained in the real experiments. For the salt bottle, which was relatively small but "
        "heavier than the cups, 22.2% of the stable grasp hypotheses were labeled as unstable in the real "
        "experiments. This rate was 38.4% for the pink bottle ... and 30.0% for the spray bottle (3.4)",
        f"per bottle, more than {ANALYTIC_FAILED:.0%} of its analytically stable grasps (thesis 3.2.1's thresholds) "
        f"fail when lifted ({ANALYTIC_FAILED:.0%}: below the least of the thesis' three rates, 22.2 %); per cup, the "
        "analytic "
        f'label and the lift agree on more than {1 - ANALYTIC_FAILED:.0%} of its grasps ("in general similar": '
        f"closer than the bottles' least disagreement); each an exact binomial test, one-sided 95 %",
        combine(claims),
        _stat(claims),
        [
            "object",
            "grasps",
            "analytically stable that failed",
            "analytically unstable that held",
            "analytic label = lift",
            "thesis (real robot) % failed",
            "verdict",
        ],
        rows,
        note=f"{grasps} planner grasps of {table['dataset']} recorded as they came (no balance), seed 0. A bottle "
        "with no analytically stable grasp cannot be tested (inconclusive), so on these trials the finding cannot "
        "hold. The thesis' effect of a bottle is its real rate minus the tested fifth (the salt bottle's 22.2 % "
        "leaves 0.022: its part holds only where the simulation drops more than the real robot did); the green "
        "cup's is the thesis' own count, 26 of 29 grasps agreeing (89.7 %), whose exact lower bound (75.4 %) "
        "would not pass the test either; the white cup's sentence gives no number. "
        + (threshold_sensitivity(table) if sensitivity else ""),
    )


def _thesis_failed(object_id: str) -> float | None:
    for name, rate in thesis.ANALYTIC_FAILED_REAL.items():
        if name.split()[0] in object_id:
            return rate
    return None


def power_summary(claims: list[Comparison]) -> str:
    """One sentence on what a finding's undecided sub-claims could detect against the thesis' effects."""
    if not any(c.effect is not None for c in claims):
        return "The thesis gives no effect size for these sub-claims: their power is stated, not judged."
    undecided = [c for c in claims if c.verdict == statistics.INCONCLUSIVE and c.effect is not None]
    weak = [c for c in undecided if c.underpowered()]
    excluded = [c for c in undecided if np.isfinite(c.se) and c.high < c.effect]
    text = (
        f"{len(claims)} sub-claims, {sum(c.effect is not None for c in claims)} with a thesis effect; of the "
        f"{len(undecided)} of those undecided, {len(weak)} could not have detected it (power below about a third "
        f"at the thesis' effect) and {len(excluded)} exclude it (their upper bound is below it)"
    )
    need = [c.grasps_needed() for c in weak]
    if any(n is not None for n in need):
        text += f"; the most data-hungry would need about {max(n for n in need if n is not None):,.0f} grasps"
    if any(n is None for n in need):
        text += "; tests that more grasps alone do not sharpen (between objects, fixed training sizes) have no count"
    return text + "."


def all_findings(records: dict, episodes: dict, selection: dict) -> list[Finding]:
    return [
        finding_floors(records),
        finding_hierarchy(records),
        finding_hierarchy(records, "analytic"),
        finding_joints(records),
        finding_known_unknown(records, episodes),
        finding_real_set(records, episodes),
        finding_sample_size(records),
        finding_hmm_topology(records),
        finding_pose_touch(records),
        finding_pose_touch_roc(records),
        finding_confidence(records),
        finding_pose_noise(records),
        finding_partial(records),
        finding_klr_vs_bn(records),
        finding_selection(selection),
        finding_analytic(episodes["planner"]),
    ]
