"""The reproduction's verdicts on real harness records of the PyBullet rig's grasps."""

from __future__ import annotations

import numpy as np
import pytest

from experiments.reproduce import figures, report
from experiments.reproduce.findings import (
    estimate,
    finding_analytic,
    finding_confidence,
    finding_pose_noise,
    finding_pose_touch,
    finding_pose_touch_roc,
    noise_variant,
    planner_table,
)
from experiments.reproduce.plan import OBJECTS, POSE_NOISE
from graspbench.data.analytic import analytic_labels
from graspbench.harness.evaluate import evaluate
from graspbench.harness.statistics import HELD, INCONCLUSIVE, NOT_HELD
from graspbench.harness.tasks import Task
from graspbench.predictors.registry import make_predictor
from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)


@pytest.fixture(scope="module")
def klr_records(mixed, tmp_path_factory):
    """KLR on touch, pose and both over the whole recording, with pose noise, reused for every object."""
    task = Task(
        "pose-touch-mixed",
        1,
        mixed.root.name,
        {},
        ("tactile", "pose", "joints", "sequence"),
        {"kind": "rdcv", "repeats": 2, "outer": 5, "inner": 3},
    )
    store = tmp_path_factory.mktemp("splits")
    records = {}
    for variant in ("tactile", "pose", "tactile+pose"):
        r = evaluate(
            make_predictor("klr", variant=variant),
            task,
            mixed,
            split_store=store,
            pose_noise=list(POSE_NOISE) if variant != "tactile" else None,
        )
        for o in OBJECTS:
            records[f"sim-pose-touch-{o}-klr-{variant}"] = r
    for floor in ("floor-majority", "floor-joints"):
        r = evaluate(make_predictor(floor), task, mixed, split_store=store)
        for o in OBJECTS:
            records[f"sim-pose-touch-{o}-{floor}"] = r
    return records


def _follows(verdict: str, parts: list[str]) -> None:
    """A finding holds exactly when every part holds, and fails only where a part fails (Holm across
    the parts may leave a single borderline failure inconclusive for the finding)."""
    assert (verdict == HELD) == all(v == HELD for v in parts), (verdict, parts)
    assert verdict != NOT_HELD or NOT_HELD in parts, (verdict, parts)


def test_the_pose_touch_verdicts_follow_their_per_object_parts(klr_records):
    verdicts = (HELD, NOT_HELD, INCONCLUSIVE)
    for finding in (finding_pose_touch, finding_pose_touch_roc):
        f = finding(klr_records)
        assert f.verdict in verdicts and len(f.rows) == len(OBJECTS)
        parts = [v for row in f.rows for v in row[-3:-1]]  # each object's two parts, before its floors
        counted = [v for v in parts if v in verdicts]  # the rest: "(...; not tested: touch not above chance)"
        assert all(v in counted or "not tested" in v for v in parts)
        _follows(f.verdict, counted + [INCONCLUSIVE] * (len(parts) - len(counted)))  # an untested part: undecided
    f = finding_pose_touch(klr_records)
    joints = estimate(klr_records["sim-pose-touch-box-floor-joints"]).mean
    assert f.rows[0][-1] == f"0.500 / {joints:.3f}"  # the floors beside the scores: balanced accuracy's chance is 0.5
    assert all(f"{o}: touch+pose >= pose" in f.statistic for o in OBJECTS)  # an untested part is stated too


def test_figure_4_13s_separation_is_read_from_the_stored_probabilities(klr_records):
    f = finding_confidence(klr_records)
    tp = klr_records["sim-pose-touch-box-klr-tactile+pose"]
    sep = [np.mean(np.asarray(u["p"])[np.asarray(u["y"]) == 1]) - np.mean(np.asarray(u["p"])[np.asarray(u["y"]) == 0])
           for u in tp["units"]]  # fmt: skip
    assert f.rows[0][3].startswith(f"{np.mean(sep):+.3f}")  # signed: a separation may be negative
    assert "not claimed" in f.rows[1][-2]  # the oval bottle: the thesis claims nothing there


def test_the_pose_noise_verdict_reads_the_noisy_variants_of_the_same_folds(klr_records):
    f = finding_pose_noise(klr_records)
    _follows(f.verdict, [row[-2] for row in f.rows])
    pose = klr_records["sim-pose-touch-box-klr-pose"]
    top = noise_variant(POSE_NOISE[-1])
    direct = np.mean([np.mean(np.asarray(u["variants"][top]["pred"]) == np.asarray(u["y"])) for u in pose["units"]])
    assert estimate(pose, variant=top).mean == pytest.approx(direct)
    assert len(f.rows[0][1].split(" / ")) == len(POSE_NOISE) + 1
    if estimate(pose, variant=top).mean >= estimate(pose).mean:  # pose-only did not fall: the finding cannot hold
        assert f.verdict != HELD


def test_table_3_11s_rate_is_counted_from_the_recorded_quality(mixed):
    from experiments.reproduce.findings import ANALYTIC_FAILED
    from graspbench.harness.statistics import proportion_above

    f = finding_analytic(planner_table(mixed))
    stable = analytic_labels(mixed.episode_field("quality")) == 1
    objects = np.array([o.split("@")[0] for o in np.asarray(mixed.episode_field("object_id")).astype(str)])
    rows = {r[0]: r for r in f.rows}
    for name in set(objects):
        mine = objects == name
        k, n = int((mixed.labels[stable & mine] == 0).sum()), int((stable & mine).sum())
        row = rows[name]
        assert row[1] == str(int(mine.sum())) and row[2].startswith(f"{k} / {n}")
        if "bottle" in name and row[-1] != "not claimed":  # a bottle of the thesis: its own exact binomial test
            assert row[-1] == proportion_above(k, n, ANALYTIC_FAILED, claim="").verdict
    tested = [r[-1] for r in f.rows if r[-1] != "not claimed"]
    assert (f.verdict == HELD) == (bool(tested) and all(v == HELD for v in tested))


def test_the_report_carries_every_verdict_and_its_figures(klr_records, mixed, tmp_path):
    findings = [
        finding_pose_touch(klr_records),
        finding_pose_noise(klr_records),
        finding_analytic(planner_table(mixed)),
    ]
    meta = {
        "scale": "test",
        "command": "graspbench reproduce thesis",
        "date": "today",
        "version": "0",
        "git": "abc",
        "machine": "here",
        "datasets": [mixed.root.name],
        "wall_min": 0.1,
    }
    path = report.write(findings, [], {}, meta, tmp_path)
    text = path.read_text()
    for f in findings:
        assert f"## {f.title} — {report.MARK[f.verdict]}" in text and f"[{f.title}](#{f.id})" in text
    assert (tmp_path / "findings.json").stat().st_size > 0
    for png in (
        figures.pose_touch(klr_records, tmp_path),
        figures.pose_noise(klr_records, tmp_path),
    ):
        assert png.stat().st_size > 10_000 and f"]({png.name})" in text
    for png in (figures.roc(klr_records, tmp_path), figures.confidence(klr_records, tmp_path)):
        assert png.stat().st_size > 10_000


def _on_mixed(mixed, store, predictor, protocol, modalities=("tactile", "joints", "sequence"), partial=(), **params):
    task = Task(f"reproduce-{predictor}", 1, mixed.root.name, {}, modalities, protocol, partial_modalities=partial)
    return evaluate(make_predictor(predictor, **params), task, mixed, split_store=store)


def test_table_5_2s_comparison_pairs_the_bn_and_klr_hold_outs(mixed, tmp_path):
    from experiments.reproduce.findings import finding_partial
    from experiments.reproduce.plan import CHAPTER5_TASKS

    holdout = {"kind": "holdout", "repeats": 2, "test_size": 0.25, "inner": 3}
    mods, partial = ("object", "pose", "joints", "tactile"), ("object", "pose")
    runs = {
        "bn": _on_mixed(mixed, tmp_path, "bn", holdout, mods, partial),
        "klr-full": _on_mixed(mixed, tmp_path, "klr", holdout, mods, partial),
        "klr-partial": _on_mixed(mixed, tmp_path, "klr", holdout, mods, partial, variant="pose"),
    }
    for r in runs.values():
        r["task"]["target"] = "hand_over"  # the thesis row it is printed next to
    f = finding_partial({f"{name}-{k}": r for name in CHAPTER5_TASKS for k, r in runs.items()})
    _follows(f.verdict, [row[-2] for row in f.rows])  # the verdict, before the floors
    loss_klr = np.nanmean(estimate(runs["klr-full"]).mean - estimate(runs["klr-partial"]).mean)
    loss_bn = estimate(runs["bn"]).mean - estimate(runs["bn"], variant="partial_observation").mean
    assert f.rows[0][6].startswith(f"{loss_klr - loss_bn:+.3f}")
