"""Every finding's verdict on synthetic records: held where the claim is true, not held where it is false,
inconclusive where the data cannot tell (a verdict that cannot fail is a defect).

The records are built for every run of the small plan, with the stored predictions (labels, classes,
P(stable)) drawn so that each unit scores a chosen balanced accuracy (or AUC) around a chosen mean.
A world where every claim is true is the start; each case moves the one quantity its claim is about.
"""

from __future__ import annotations

import numpy as np
import pytest

from experiments.reproduce import findings as F
from experiments.reproduce.plan import MATCHED_L1_SIZE, OBJECTS, POSE_NOISE, SIZES_PER_CLASS, task_of, thesis_runs
from experiments.reproduce.thesis import TABLE_3_3
from graspbench.harness.statistics import HELD, INCONCLUSIVE, NOT_HELD

N_TEST = 100  # test episodes per unit (balanced; a balanced accuracy moves in steps of 0.01)
REPEATS = 6  # every run's repeats here (df 5 where units pair by repeat), enough for each claim to hold
CLASSES = ("bottle", "box", "cylinder", "sphere")
# the real set's objects, table 3.3's seven test objects first (a transfer unit's 400 test episodes cover them)
REAL = tuple(f"{o}@1.00" for o in (*TABLE_3_3, "cylinder", "box"))
LEFT_OUT = {"sim-unknown-object": CLASSES, "sim-real-set-unknown": REAL}  # the logo tasks' groups
TOP = F.noise_variant(POSE_NOISE[-1])


def _unit_predictions(rng, y: np.ndarray, score: float, spread: float):
    """Predictions whose balanced accuracy is ``score`` (rounded to the class sizes); P(stable) sits
    ``spread`` away from 0.5 on the predicted side, jittered so that ranks are defined."""
    score = float(np.clip(score, 0.0, 1.0))
    pred = 1 - y
    for c in (0, 1):
        idx = np.flatnonzero(y == c)
        right = rng.choice(idx, int(round(score * len(idx))), replace=False)
        pred[right] = c
    p = np.where(pred == 1, 0.5 + spread, 0.5 - spread) + rng.uniform(-0.01, 0.01, len(y))
    return pred, np.clip(p, 0.0, 1.0)


class World:
    """Means (and a spread over units) per run key; a case edits them, :meth:`records` draws the records."""

    def __init__(self, sd: float = 0.005, seed: int = 0):
        self.sd, self.seed = sd, seed
        self.mean: dict[str, float] = {}
        self.by_tag: dict[str, dict[str, float]] = {}
        self.variants: dict[str, dict[str, float]] = {}
        self.spread: dict[str, float] = {}
        self.unit_sd: dict[str, float] = {}
        for run in thesis_runs("small"):
            self.mean[run.key] = self._default(run.key)
        self.mean["sim-hierarchy-L1-svm"] = self.mean["sim-hierarchy-L1-adaboost"] = 0.9  # not compared
        for k in self.mean:
            if k.endswith("-nojoints"):
                self.mean[k] = self.mean[k.removesuffix("-nojoints")] - 0.01
        for p, curve in (
            ("svm", {"10": 0.6, "25": 0.66, "50": 0.7, "100": 0.8, "200": 0.82}),
            ("adaboost", {"10": 0.6, "25": 0.66, "50": 0.7, "100": 0.8, "200": 0.82}),
            ("hmm", {"10": 0.7, "25": 0.78, "50": 0.79, "100": 0.8, "200": 0.81}),
            ("floor-joints", dict.fromkeys(("10", "25", "50", "100", "200"), 0.55)),
            ("floor-majority", dict.fromkeys(("10", "25", "50", "100", "200"), 0.5)),
        ):
            self.by_tag[f"sim-sample-size-{p}"] = curve
        for name, groups in LEFT_OUT.items():
            for p in ("svm", "adaboost"):
                self.by_tag[f"{name}-{p}"] = dict.fromkeys(groups, 0.7)
                self.by_tag[f"{name}-{p}-nojoints"] = dict.fromkeys(groups, 0.69)
            for fl in ("floor-joints", "floor-majority"):
                self.by_tag[f"{name}-{fl}"] = dict.fromkeys(groups, 0.5)
        for o in OBJECTS:
            self.variants[f"sim-pose-touch-{o}-klr-pose"] = {F.noise_variant(x): 0.8 - x / 100 for x in POSE_NOISE}
            self.variants[f"sim-pose-touch-{o}-klr-pose"][TOP] = 0.52
            self.variants[f"sim-pose-touch-{o}-klr-tactile+pose"] = {F.noise_variant(x): 0.85 for x in POSE_NOISE}
            self.spread[f"sim-pose-touch-{o}-klr-tactile+pose"] = 0.4
        for name in ("sim-tasks-hand-over", "sim-tasks-pouring", "sim-tasks-dishwashing", "sim-partial-observation"):
            self.variants[f"{name}-bn"] = {"partial_observation": 0.88}

    @staticmethod
    def _default(key: str) -> float:
        rules = [
            ("floor-majority", 0.5),
            ("floor-joints", 0.55),
            ("-L2-", 0.8),
            ("-L3-", 0.9),
            ("hmm-", 0.85),
            ("known-object", 0.85),
            ("real-set-known", 0.85),
            ("real-set-from", 0.6),
            ("natural-object", 0.85),
            ("primitive-to-natural", 0.65),
            ("klr-tactile+pose", 0.9),
            ("klr-pose", 0.8),
            ("klr-tactile", 0.75),
            ("klr-full", 0.97),
            ("klr-partial", 0.8),
            ("-bn", 0.9),
        ]
        return next((v for k, v in rules if k in key), 0.7)

    def records(self) -> dict:
        rng = np.random.default_rng(self.seed)
        out = {}
        for run in thesis_runs("small"):
            out[run.key] = self._record(rng, run)
        return out

    def _record(self, rng, run) -> dict:
        task = task_of(run.task)
        kind = task.protocol.kind
        tags = self.by_tag.get(run.key)
        if kind == "learning_curve":
            layout = [(r, s) for r in range(REPEATS) for s in sorted(tags, key=int)]
        elif kind == "logo":
            layout = [(0, c) for c in sorted(tags)]
        elif kind == "transfer":
            layout = [(0, "")]
        else:
            folds = 1 if kind == "holdout" else 5
            layout = [(r, "") for r in range(REPEATS) for _ in range(folds)]
        sd = self.unit_sd.get(run.key, self.sd)
        units = []
        n_test = 400 if kind == "transfer" else N_TEST
        for i, (repeat, tag) in enumerate(layout):
            y = np.tile([0, 1], n_test // 2)
            noise = rng.normal(0, sd)
            centre = tags[tag] if tags else self.mean[run.key]
            pred, p = _unit_predictions(rng, y, centre + noise, self.spread.get(run.key, 0.2))
            variants = {}
            for name, v in self.variants.get(run.key, {}).items():
                vp, vq = _unit_predictions(rng, y, v + noise, self.spread.get(run.key, 0.2))
                variants[name] = {"pred": vp.tolist(), "p": vq.tolist()}
            units.append(
                {
                    "unit": i, "repeat": repeat, "fold": i % 5, "tag": tag, "status": "ok",
                    "episode_index": list(range(i * n_test % 1560, i * n_test % 1560 + n_test)),
                    "y": y.tolist(), "pred": pred.tolist(), "p": p.tolist(), "variants": variants,
                }
            )  # fmt: skip
        return {
            "task": {"id": run.task, "main_score": task.main_score, "target": task.target},
            "predictor": {"name": run.predictor, "params": run.params},
            "dataset": {"episodes": 120, "fingerprint": "synthetic"},
            "splits": {"digest": run.task, "test_fraction": 0.2},
            "units": units,
        }


EPISODES = {
    # each block of N_TEST episodes belongs to one class, so the known classifier's folds cover all four
    "sim-hierarchy-v3": {"object_class": [CLASSES[(i // N_TEST) % 4] for i in range(1560 + N_TEST)]},
    # blocks of 50: a known unit's 100 test episodes hold two objects, a transfer's 400 the seven test objects
    "sim-real-set-v1": {"object_id": [REAL[(i // 50) % 9] for i in range(1560 + N_TEST)]},
}


def _verdict(fn, world: World, *args):
    f = fn(world.records(), *args)
    assert f.verdict in (HELD, NOT_HELD, INCONCLUSIVE) and f.rows and f.quote
    return f


def _cases():
    """(finding, edit making its claim false, edit making it undecidable); the default world holds them all."""

    def setall(w, part, value, sd=None):
        for k in w.mean:
            if part(k):
                w.mean[k] = value
                if sd is not None:
                    w.unit_sd[k] = sd

    def level3(v, sd=None):
        return lambda w: setall(w, lambda k: "-L3-" in k and "floor" not in k and "hmm" not in k, v, sd)

    def joints(delta, sd=None):
        def edit(w):
            for k in list(w.mean):
                if k.endswith("-nojoints"):
                    w.mean[k] = w.mean[k.removesuffix("-nojoints")] - delta
                    if sd:
                        w.unit_sd[k] = sd
            for name, groups in LEFT_OUT.items():
                for p in ("svm", "adaboost"):
                    w.by_tag[f"{name}-{p}-nojoints"] = dict.fromkeys(groups, 0.7 - delta)

        return edit

    def unknown(v, jitter=0.0, name="sim-unknown-object"):
        def edit(w):
            for p in ("svm", "adaboost"):
                w.by_tag[f"{name}-{p}"] = {c: v + jitter * (-1) ** i for i, c in enumerate(LEFT_OUT[name])}

        return edit

    def curves(hmm_25, oneshot_25):
        def edit(w):
            w.by_tag["sim-sample-size-hmm"]["25"] = hmm_25
            for p in ("svm", "adaboost"):
                w.by_tag[f"sim-sample-size-{p}"]["25"] = oneshot_25

        return edit

    def erg(v, sd=None):
        return lambda w: setall(w, lambda k: k.endswith("-hmm-erg"), v, sd)

    def tp(v, sd=None):
        return lambda w: setall(w, lambda k: k.endswith("klr-tactile+pose"), v, sd)

    def spread(v, sd=None):
        def edit(w):  # separation = (2 accuracy - 1) x 2 spread: touch's 0.75 at 0.2 is touch+pose's 0.9 at 0.125
            for o in OBJECTS:
                w.spread[f"sim-pose-touch-{o}-klr-tactile+pose"] = v
                w.spread[f"sim-pose-touch-{o}-klr-tactile"] = 0.2
                if sd:
                    w.unit_sd[f"sim-pose-touch-{o}-klr-tactile+pose"] = sd

        return edit

    def noisy_pose(v):
        def edit(w):
            for o in OBJECTS:
                w.variants[f"sim-pose-touch-{o}-klr-pose"][TOP] = v

        return edit

    def bn_partial(v, sd=None):
        def edit(w):
            for k in w.variants:
                if k.endswith("-bn"):
                    w.variants[k]["partial_observation"] = v
                    if sd:
                        w.unit_sd[k] = sd

        return edit

    def klr_full(v, sd=None):
        return lambda w: setall(w, lambda k: k.endswith("-klr-full"), v, sd)

    return {
        "floors": (
            F.finding_floors,
            lambda w: setall(w, lambda k: "floor-joints" in k, 0.95),
            lambda w: setall(w, lambda k: "floor-joints" in k and "-L3-" in k, 0.9, 0.15),
        ),
        "hierarchy": (F.finding_hierarchy, level3(0.7), level3(0.8, 0.2)),
        "joints": (F.finding_joints, joints(-0.1), joints(0.02, 0.2)),
        "known-unknown": (F.finding_known_unknown, unknown(0.95), unknown(0.85, 0.1)),
        "real-set": (
            F.finding_real_set,
            unknown(0.95, name="sim-real-set-unknown"),
            unknown(0.8, 0.1, "sim-real-set-unknown"),
        ),
        "sample-size": (F.finding_sample_size, curves(0.6, 0.78), curves(0.7, 0.7)),
        "hmm-topology": (F.finding_hmm_topology, erg(0.95), erg(0.87, 0.2)),
        "pose-touch": (F.finding_pose_touch, tp(0.6), tp(0.78, 0.2)),
        "pose-touch-roc": (F.finding_pose_touch_roc, tp(0.6), tp(0.8, 0.2)),
        "confidence": (F.finding_confidence, spread(0.05), spread(0.125, sd=0.1)),
        "pose-noise": (F.finding_pose_noise, noisy_pose(0.8), noisy_pose(0.6)),
        "partial-observation": (F.finding_partial, bn_partial(0.6), bn_partial(0.78, 0.1)),
        "klr-vs-bn": (F.finding_klr_vs_bn, klr_full(0.8), klr_full(0.9, 0.1)),
    }


CASES = _cases()
NEEDS_EPISODES = ("known-unknown", "real-set")


@pytest.mark.parametrize("name", CASES)
def test_a_finding_is_held_where_its_claim_is_true(name):
    fn = CASES[name][0]
    args = (EPISODES,) if name in NEEDS_EPISODES else ()
    f = _verdict(fn, World(), *args)
    assert f.id == name and f.verdict == HELD, f.statistic


@pytest.mark.parametrize("name", CASES)
def test_a_finding_is_not_held_where_its_claim_is_false(name):
    fn, false, _ = CASES[name]
    w = World()
    false(w)
    args = (EPISODES,) if name in NEEDS_EPISODES else ()
    assert _verdict(fn, w, *args).verdict == NOT_HELD


@pytest.mark.parametrize("name", CASES)
def test_a_finding_is_inconclusive_where_the_data_cannot_tell(name):
    fn, _, undecided = CASES[name]
    w = World()
    undecided(w)
    args = (EPISODES,) if name in NEEDS_EPISODES else ()
    f = _verdict(fn, w, *args)
    assert f.verdict == INCONCLUSIVE, f.statistic


def _planner(rate: float, n: int) -> dict:
    """n analytically stable bottle grasps (a share ``rate`` of them dropped), n unstable, and cups whose
    stable grasps all fail: the cups are shown, not tested."""
    stable = np.arange(2 * n) < n
    held = stable.copy()
    held[: int(round(rate * n))] = False
    objects = ["bottle@1.00"] * (2 * n) + ["white_cup@1.00"] * 20
    return {"dataset": "synthetic", "object_id": objects, "analytic": stable.astype(int).tolist() + [1] * 20,
            "held": held.astype(int).tolist() + [0] * 20}  # fmt: skip


@pytest.mark.parametrize(("rate", "n", "verdict"), [(0.4, 300, HELD), (0.05, 300, NOT_HELD), (0.2, 50, INCONCLUSIVE)])
def test_table_3_11s_verdict_reads_the_wilson_interval_against_a_fifth(rate, n, verdict):
    f = F.finding_analytic(_planner(rate, n))
    assert f.verdict == verdict, f.statistic
    assert f.rows[-2][0] == "bottles (tested)" and f.rows[-2][2].startswith(f"{int(round(rate * n))} / {n}")
    assert f.rows[-1][0] == "all" and f.rows[-1][2].startswith(f"{int(round(rate * n)) + 20} / {n + 20}")


def test_level_1_is_compared_at_a_level_2_nodes_training_size():
    w = World()
    w.by_tag["sim-sample-size-svm"][str(MATCHED_L1_SIZE)] = 0.95  # level 1 at the matched size beats level 2
    f = F.finding_hierarchy(w.records())
    assert f.verdict == NOT_HELD and f"svm: level 2 > level 1 at {MATCHED_L1_SIZE}" in f.statistic
    assert "0.900" not in f.statistic  # the level-1 task's own 0.9 (five times the training grasps) is not compared


def test_every_sub_claim_states_its_detectable_difference():
    f = F.finding_sample_size(World().records())
    assert f.statistic.count("detectable at 80 % power") == 5  # three curves, two loss comparisons
    assert "df 5" in f.statistic  # paired per hold-out: one unit per repeat
    assert f"{SIZES_PER_CLASS[1]} > {SIZES_PER_CLASS[0]}" in f.statistic


def test_records_on_different_splits_are_not_compared():
    records = World().records()
    records["sim-pose-touch-box-floor-joints"]["splits"]["digest"] = "other"
    with pytest.raises(ValueError, match="not on the same splits"):
        F.finding_floors(records)


def _selection(named: float, other: float, n: int = 10) -> dict:
    """Selections on n hold-outs per task: the thesis' haptic variable kept in a share ``named`` of them,
    the other one in a share ``other`` (each chosen set also keeps obcl and npos)."""
    tasks = {}
    for name, var in F.SELECTED_H.items():
        alt = ({"iC", "aNV"} - {var}).pop()
        sets = [["obcl", "npos"] + [var] * (k < named * n) + [alt] * (k >= n - other * n) for k in range(n)]
        tasks[name] = {"task": name, "digest": "synthetic", "selected": sets}
    return {"holdouts": n, "candidates": ["obcl", "npos", "iC", "aNV"], "tasks": tasks}


@pytest.mark.parametrize(
    ("named", "other", "verdict"),
    [(1.0, 0.0, HELD), (0.9, 0.1, HELD), (0.0, 1.0, NOT_HELD), (0.0, 0.0, NOT_HELD), (0.5, 0.4, INCONCLUSIVE)],
)
def test_figure_5_6s_selection_verdict_reads_which_haptic_variable_is_kept(named, other, verdict):
    f = F.finding_selection(_selection(named, other))
    assert f.verdict == verdict, f.statistic
    assert f.rows[0][:2] == ["tasks-hand-over", "iC"] and f.rows[1][1] == "aNV"
    assert f.rows[0][2] == f"{round(named * 10)} / {round(other * 10)} of 10"


@pytest.mark.parametrize(
    ("edit", "failed"),
    [
        (lambda w: w.mean.update({k: 0.9 for k in w.mean if "real-set-from" in k and "floor" not in k}), "box's model"),
        (lambda w: w.by_tag.update({f"sim-real-set-unknown-{p}": dict.fromkeys(REAL, 0.45) for p in F.ONE_SHOT}),
         "unknown > floor-majority"),
    ],
)  # fmt: skip
def test_the_real_sets_variety_and_chance_claims_can_fail_on_their_own(edit, failed):
    w = World()
    edit(w)
    f = F.finding_real_set(w.records(), EPISODES)
    assert f.verdict == NOT_HELD, f.statistic
    bad = [c for c in f.statistic.split("; real set ") if failed in c]
    assert bad, f.statistic
