"""Every finding's verdict on synthetic records (tests/experiments/verdict_world.py): held where the claim
is true, not held where it is false, inconclusive (or underpowered) where the data cannot tell (a verdict
that cannot fail is a defect)."""

from __future__ import annotations

import pytest

from experiments.reproduce import findings as F
from experiments.reproduce.plan import OBJECTS, SIZES_PER_CLASS
from graspbench.harness.statistics import HELD, INCONCLUSIVE, NOT_HELD, UNDERPOWERED
from tests.experiments.verdict_world import EPISODES, LEFT_OUT, REAL, TOP, World


def _verdict(fn, world: World, *args):
    f = fn(world.records(), *args)
    assert f.verdict in (HELD, NOT_HELD, INCONCLUSIVE, UNDERPOWERED) and f.rows and f.quote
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
        "hierarchy-analytic": (lambda r: F.finding_hierarchy(r, "analytic"), level3(0.7), level3(0.8, 0.2)),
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
        "partial-observation": (F.finding_partial, bn_partial(0.6), bn_partial(0.73, 0.1)),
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
    # undecided: underpowered where every undecided sub-claim has a thesis effect it could not have seen
    assert f.verdict in (INCONCLUSIVE, UNDERPOWERED), f.statistic


def _planner(rates: dict[str, float], n: int, cup_agreement: float = 0.95) -> dict:
    """Per bottle, n analytically stable grasps (a share ``rates[bottle]`` of them dropped) and n unstable
    ones that drop; two cups of 40 grasps whose analytic label agrees with the lift on a share ``cup_agreement``."""
    objects, analytic, held = [], [], []
    for bottle, rate in rates.items():
        dropped = int(round(rate * n))
        objects += [f"{bottle}@1.00"] * (2 * n)
        analytic += [1] * n + [0] * n
        held += [0] * dropped + [1] * (n - dropped) + [0] * n
    for cup in ("white_cup", "green_cup"):
        agree = int(round(cup_agreement * 40))
        objects += [f"{cup}@1.00"] * 40
        analytic += [1] * 40
        held += [1] * agree + [0] * (40 - agree)
    return {"dataset": "synthetic", "object_id": objects, "analytic": analytic, "held": held}


BOTTLES = ("salt_bottle", "pink_bottle", "spray_bottle")


@pytest.mark.parametrize(
    ("rates", "n", "cups", "verdict"),
    [
        (dict.fromkeys(BOTTLES, 0.4), 300, 0.95, HELD),
        (dict.fromkeys(BOTTLES, 0.05), 300, 0.95, NOT_HELD),
        (dict.fromkeys(BOTTLES, 0.4), 300, 0.5, NOT_HELD),  # the cups' labels disagree: their sentence fails
        (dict.fromkeys(BOTTLES, 0.2), 50, 0.95, INCONCLUSIVE),
    ],
)
def test_table_3_11s_verdict_is_per_bottle_and_per_cup_by_the_exact_binomial_bound(rates, n, cups, verdict):
    f = F.finding_analytic(_planner(rates, n, cups))
    assert f.verdict == verdict, f.statistic
    rows = {r[0]: r for r in f.rows}
    assert rows["salt_bottle"][2].startswith(f"{int(round(rates['salt_bottle'] * n))} / {n}")
    assert rows["white_cup"][4] == f"{int(round(cups * 40))} / 40"


def test_every_sub_claim_states_its_detectable_difference():
    f = F.finding_sample_size(World().records())
    assert f.statistic.count("detectable at 80 % power") == 4  # two one-shot curves, two loss comparisons
    assert f.statistic.count("; the thesis' effect ") == 4  # each beside the thesis' own (tables 3.1, 3.6)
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
