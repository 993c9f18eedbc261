"""The evaluation harness end to end on a dataset written by lerobot: leakage, failures, resume, backends."""

import gzip
import json
import os

import numpy as np
import pytest
from sklearn.model_selection import GridSearchCV

import graspbench
from graspbench.harness.evaluate import evaluate
from graspbench.harness.results import load as load_record
from graspbench.harness.results import rescore, summary
from graspbench.harness.tasks import Task
from graspbench.predictors.checks import check_search_predict
from graspbench.predictors.contract import declared_grid
from tests.graspbench.harness.harness_predictors import FailsForLargeC, FailsOn, Interrupts, Memoriser, Pressure, Spy
from tests.graspbench.harness.test_splits_and_metrics import PROTOCOLS, task_for


@pytest.fixture(autouse=True)
def split_store(tmp_path, monkeypatch):
    monkeypatch.setenv("GRASPBENCH_SPLITS", str(tmp_path / "splits"))


@pytest.fixture(scope="module")
def ds(synthetic_root):
    return graspbench.load(synthetic_root)


@pytest.mark.parametrize("name", PROTOCOLS)
def test_the_predictor_never_sees_a_test_episode_while_it_is_trained_or_tuned(name, ds, tmp_path, monkeypatch):
    log = tmp_path / "spy.log"
    monkeypatch.setenv("SPY_LOG", str(log))
    task = task_for(name)
    record = evaluate(Spy(), task, ds)  # jobs=1: the units run in order, in this process
    calls = [(line.split()[0], [int(e) for e in line.split()[1].split(",")]) for line in log.read_text().splitlines()]
    n_inner = [len(task.splits(task.select(ds)).inner_folds(u)) for u in range(len(record["units"]))]
    # (fit + predict) per grid point and inner fold, then the refit and predict_proba + predict of the test fold
    per_unit = [len(Spy.param_grid["C"]) * k * 2 + 3 for k in n_inner]
    assert len(calls) == sum(per_unit)
    start = 0
    for unit, n in zip(record["units"], per_unit):
        block, start = calls[start : start + n], start + n
        test = set(unit["episode_index"])
        for what, episodes in block[:-2]:
            assert not test & set(episodes), f"{name}: unit {unit['unit']} {what} saw a test episode"
        assert block[-1] == block[-2] == ("predict", unit["episode_index"])  # the test fold is predicted, last
        assert block[-3][0] == "fit" and not test & set(block[-3][1])


def test_a_memoriser_scores_at_chance_on_held_out_folds(ds):
    task = Task("memo", 1, "synthetic", protocol={"kind": "rdcv", "repeats": 6, "outer": 3, "inner": 2})
    record = evaluate(Memoriser(), task, ds)
    accuracy = summary(record)[""]["accuracy"]["mean"]
    assert abs(accuracy - 0.5) < 0.12, accuracy
    assert (Memoriser().fit(ds, ds.labels).predict(ds) == ds.labels).all()  # it does know its training set


def test_a_leave_one_object_out_record_is_summarised_overall_and_per_object(ds):
    record = evaluate(Pressure(), task_for("logo"), ds)
    s = summary(record)
    assert set(s) == {"", "box", "cylinder", "sphere"}
    per_object = [s[o]["accuracy"]["mean"] for o in ("box", "cylinder", "sphere")]
    assert s[""]["accuracy"]["n"] == 3 and s[""]["accuracy"]["mean"] == pytest.approx(np.mean(per_object))


def test_splits_are_identical_across_predictors(ds):
    task = task_for("rdcv")
    a, b = evaluate(Pressure(), task, ds), evaluate(Memoriser(), task, ds)
    assert a["splits"]["digest"] == b["splits"]["digest"]
    assert [u["episode_index"] for u in a["units"]] == [u["episode_index"] for u in b["units"]]


@pytest.mark.parametrize(
    "how, limits, message",
    [
        ("raise", {}, "RuntimeError: deliberate failure"),
        ("nan", {}, "NaN"),
        ("not-proba", {}, "not probabilities"),
        ("sleep", {"time_limit": 3}, "exceeded the time limit of 3 s"),
        ("memory", {"memory_limit_mb": 150}, "exceeded the memory limit of 150 MB"),
    ],
)
def test_a_fold_that_fails_is_recorded_and_the_others_complete(how, limits, message, ds, tmp_path):
    task = Task("fails", 1, "synthetic", protocol={"kind": "kfold", "folds": 3})
    out = tmp_path / "r.json"
    episode = int(ds.episode_index[0])
    record = evaluate(FailsOn(how=how, episode=episode), task, ds, out=out, **limits)
    failed = [u for u in record["units"] if u["status"] == "failed"]
    assert len(failed) == 1 and episode in failed[0]["episode_index"]  # the fold that trains without it
    assert message in failed[0]["message"], failed[0]["message"]
    assert sum(u["status"] == "ok" for u in record["units"]) == 2
    assert record["failed"][0]["message"] == failed[0]["message"]
    assert summary(record)[""]["accuracy"]["n"] == 2
    assert load_record(out)["failed"] == record["failed"]


def test_a_grid_point_that_fails_ranks_last_and_the_fold_goes_on(ds):
    record = evaluate(FailsForLargeC(), task_for("kfold"), ds)
    assert all(u["status"] == "ok" for u in record["units"])
    for u in record["units"]:
        assert np.isnan(u["inner_means"][2]) and u["params"]["C"] in (0.01, 1.0)  # C = 100 failed


def test_an_interrupted_run_resumes_from_the_folds_done(ds, tmp_path, monkeypatch):
    task = Task("resume", 1, "synthetic", protocol={"kind": "rdcv", "repeats": 2, "outer": 3})
    out = tmp_path / "r.json"
    monkeypatch.setenv("STOP", "1")
    Interrupts.fits = 0
    with pytest.raises(KeyboardInterrupt):
        evaluate(Interrupts(), task, ds, out=out)
    partial = out.with_name("r.json.partial.jsonl")
    assert len(partial.read_text().splitlines()) == 1 + 3 and not out.exists()
    monkeypatch.delenv("STOP")
    Interrupts.fits = 0
    record = evaluate(Interrupts(), task, ds, out=out)
    assert Interrupts.fits == 6 - 3  # only the folds not done yet were fitted
    assert record["run"]["resumed_units"] == 3 and len(record["units"]) == 6
    assert not partial.exists()
    full = evaluate(Interrupts(), task, ds)
    assert [u["p"] for u in full["units"]] == [u["p"] for u in record["units"]]  # resuming changed nothing


def test_a_partial_run_of_another_predictor_is_not_resumed(ds, tmp_path):
    task = Task("resume", 1, "synthetic", protocol={"kind": "kfold", "folds": 3})
    out = tmp_path / "r.json"
    out.with_name("r.json.partial.jsonl").write_text(json.dumps({"run_key": "something else"}) + "\n")
    with pytest.raises(graspbench.DatasetError, match="partial run of another"):
        evaluate(Pressure(), task, ds, out=out)


def test_a_record_rescores_from_its_stored_predictions_alone(ds, tmp_path):
    task = task_for("rdcv")
    record = evaluate(Pressure(), task, ds, out=tmp_path / "r.json")
    stored = load_record(tmp_path / "r.json")
    for key in ("summary",):
        stored.pop(key)
    assert rescore(stored)["summary"] == record["summary"]
    prov = record["provenance"]
    assert prov["packages"]["graspbench"] and prov["machine"]["cpus"] and prov["date"]
    assert record["dataset"]["fingerprint"] and record["task"]["id"] == task.id
    assert all(u["params"]["C"] in Pressure.param_grid["C"] for u in record["units"])


def test_a_compact_record_reads_back_exactly_and_its_scores_are_those_of_what_it_stores(ds, tmp_path):
    from graspbench.errors import DatasetError
    from graspbench.harness.results import compacted, is_compact, save

    task = task_for("rdcv")
    record = evaluate(Pressure(), task, ds)
    for u in record["units"]:  # float64 P(stable) (this predictor's are float32, already in their stored form)
        u["p"] = (np.asarray(u["p"], float) * (1 - 1e-3) + 5e-4 / 3).tolist()
    record = rescore(record)
    record["units"][0]["episode_index"] = record["units"][0]["episode_index"][::-1]  # unsorted: kept as int32
    same = lambda a, b: json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)  # noqa: E731 - NaN-aware (summaries)
    save(record, tmp_path / "full.json.gz")  # not in its stored form: every P(stable) kept exact
    assert same(load_record(tmp_path / "full.json.gz"), record)
    compact = compacted(record)
    assert is_compact(compact) and not is_compact(record)
    p = np.concatenate([u["p"] for u in compact["units"][2:]])
    full = np.concatenate([u["p"] for u in record["units"][2:]])
    assert not np.array_equal(p, full)
    assert np.all(np.abs(p - full) <= 2.5e-6 * np.minimum(full, 1 - full))  # the logit's float32 step
    assert same(rescore(compact)["summary"], compact["summary"])  # the scores follow from the stored values
    save(compact, tmp_path / "compact.json.gz")
    assert same(load_record(tmp_path / "compact.json.gz"), compact)
    assert (tmp_path / "compact.json.gz").stat().st_size < (tmp_path / "full.json.gz").stat().st_size
    packed = json.loads(gzip.decompress((tmp_path / "compact.json.gz").read_bytes()))
    assert packed["arrays"] == "graspbench/packed-arrays-v2" and packed["units"][2]["p"]["packed"] == "logit32"
    assert [packed["units"][i]["episode_index"]["packed"] for i in (0, 2)] == ["i32", "mask"]
    packed["arrays"] = "graspbench/packed-arrays-v9"
    (tmp_path / "future.json.gz").write_bytes(gzip.compress(json.dumps(packed).encode()))
    with pytest.raises(DatasetError, match="future.json.gz: arrays packed as 'graspbench/packed-arrays-v9'"):
        load_record(tmp_path / "future.json.gz")


def test_the_stored_form_of_p_keeps_the_ranks_a_grid_on_p_tied_and_is_idempotent():
    """The defect of the v1 grid (1/32768 on P): 1 - 1e-6 and 1 - 1e-7 were one value, so were two
    Platt outputs 1e-7 apart near 0.5 — an AUC moved by 0.0125 on a shipped record."""
    from graspbench.harness.results import stored_p

    crowd = [0.0, 1e-300, 1e-40, 1e-12, 1e-7, 1e-6, 0.3, 0.49981, 0.49981 + 1e-7, 0.5, 0.5 + 1e-12, 0.5 + 1e-6]
    tails = np.array([*crowd, 1 - 1e-6, 1 - 1e-7, 1 - 1e-12, 1 - 2**-53, 1.0])
    stored = stored_p(tails)
    assert np.all(np.diff(stored) > 0), stored  # every rank kept
    assert stored[0] == 0.0 and stored[-1] == 1.0 and stored[9] == 0.5
    assert np.sum(np.diff(np.rint(tails * 2**15)) == 0) == 12  # the v1 grid tied 12 of these 16 neighbours
    rng = np.random.default_rng(0)
    p = np.concatenate(
        [
            rng.random(50_000),
            0.5 + rng.normal(0, 1e-6, 50_000),
            1 - 10.0 ** -rng.uniform(0, 16, 50_000),
            10.0 ** -rng.uniform(0, 300, 50_000),
        ]
    )
    once = stored_p(p)
    assert np.array_equal(stored_p(once), once)  # what is stored is stored again unchanged
    order = np.argsort(p, kind="stable")
    assert np.all(np.diff(once[order]) >= 0)  # no two values swap
    assert np.all(np.abs(once - p) <= 2.5e-6 * np.minimum(p, 1 - p) + 1e-16)


@pytest.mark.parametrize("cls", ["svm", "klr"])
def test_the_inner_loop_chooses_what_gridsearchcv_chooses(cls, ds):
    """The harness's scores equal the naive construction: GridSearchCV on the same inner splits, refit, score."""
    from graspbench.predictors.registry import make_predictor

    est = make_predictor(cls)
    task = Task("naive", 1, "synthetic", protocol={"kind": "rdcv", "repeats": 1, "outer": 3, "inner": 3})
    record = evaluate(est, task, ds)
    splits = task.splits(task.select(ds))
    y = ds.labels
    for u, unit in enumerate(record["units"]):
        train, test = splits.train(u), splits.test(u)
        search = GridSearchCV(est, est.param_grid, cv=splits.inner_folds(u), scoring="accuracy").fit(
            ds[train], y[train]
        )
        assert search.best_params_ == unit["params"]
        np.testing.assert_allclose(search.cv_results_["mean_test_score"], unit["inner_means"], atol=1e-12)
        assert search.score(ds[test], y[test]) == np.mean(np.array(unit["pred"]) == y[test])


@pytest.mark.parametrize("cls", ["svm", "klr", "hmm"])
def test_search_predict_equals_fitting_each_grid_point(cls, ds):
    from sklearn.model_selection import StratifiedKFold

    from graspbench.predictors.registry import make_predictor

    est = make_predictor(cls)
    grid = declared_grid(est)[:: 4 if cls != "hmm" else 6]
    folds = list(StratifiedKFold(3, shuffle=True, random_state=0).split(np.zeros(len(ds)), ds.labels))
    for method in ("predict", "predict_proba"):
        # KLR warm-starts Newton down the regularisation path: the same optimum to Newton's tolerance.
        tolerance = 1e-6 if (cls, method) == ("klr", "predict_proba") else 1e-12
        assert check_search_predict(est, ds, ds.labels, folds, grid, method) <= tolerance


def test_pose_noise_moves_the_object_pose_by_the_stated_amount(ds):
    from graspbench.data import schema
    from graspbench.sensing.pose_noise import with_pose_noise

    view = ds[:5]
    noisy = with_pose_noise(view, 20, 10)
    a, b = view.final_frame(schema.OBJECT_POSE), noisy.final_frame(schema.OBJECT_POSE)
    np.testing.assert_allclose(np.linalg.norm(b[:, :3] - a[:, :3], axis=1), 0.020, atol=1e-6)
    dots = np.abs((a[:, 3:] * b[:, 3:]).sum(1))
    np.testing.assert_allclose(np.degrees(2 * np.arccos(np.clip(dots, -1, 1))), 10, atol=1e-2)
    assert np.array_equal(ds[:5].final_frame(schema.OBJECT_POSE), a)  # the clean dataset is untouched


def test_pose_noise_in_a_worker_leaves_the_workers_shared_store_clean(ds):
    """A worker's views share one store per dataset (unpickled once); noise on one view must not reach it."""
    import pickle

    from graspbench.data import schema
    from graspbench.sensing.pose_noise import with_pose_noise

    in_worker = pickle.loads(pickle.dumps(ds))  # what a joblib or Dask worker holds
    clean = in_worker.final_frame(schema.OBJECT_POSE).copy()
    with_pose_noise(in_worker[:5], 20, 10)
    again = pickle.loads(pickle.dumps(ds))  # the next unit in the same worker
    assert again._store is in_worker._store and not again._store.derived
    np.testing.assert_array_equal(again.final_frame(schema.OBJECT_POSE), clean)


def test_a_dask_cluster_on_loopback_gives_the_same_record(ds):
    from baselines.svm import SVMStability

    task = Task("dask", 1, "synthetic", protocol={"kind": "rdcv", "repeats": 2, "outer": 3, "inner": 2})
    local = evaluate(SVMStability(), task, ds, jobs=2)
    remote = evaluate(SVMStability(), task, ds, jobs=2, backend="dask")
    assert [u["p"] for u in local["units"]] == [u["p"] for u in sorted(remote["units"], key=lambda u: u["unit"])]
    assert remote["run"]["backend"] == "dask"


def test_a_predictor_reading_what_the_task_hides_is_refused(ds):
    from baselines.klr import KLRStability

    task = Task("touch-only", 1, "synthetic", modalities=("tactile", "joints"), protocol={"kind": "kfold", "folds": 3})
    with pytest.raises(graspbench.ModalityError, match="pose"):
        evaluate(KLRStability(), task, ds)


@pytest.mark.smoke  # the room's test in the second environment's run (tests/conftest.py)
def test_evaluate_compare_and_plot_commands(synthetic_root, tmp_path):
    from graspbench.cli.main import main

    task = tmp_path / "task.json"
    task.write_text(json.dumps(Task("cli", 1, "synthetic", protocol=PROTOCOLS["rdcv"]).to_dict()))
    base = ["evaluate", "--task", str(task), "--data", str(synthetic_root), "--quiet"]
    assert main([*base[:1], "adaboost", *base[1:], "--out", str(tmp_path / "a.json"), "--set", "n_estimators=20"]) == 0
    tests_dir = os.path.dirname(__file__)
    spec = f"{tests_dir}/harness_predictors.py:Pressure"
    assert main([*base[:1], spec, *base[1:], "--out", str(tmp_path / "p.json"), "--jobs", "2"]) == 0
    assert main(["compare", str(tmp_path / "a.json"), str(tmp_path / "p.json")]) == 0
    elsewhere = json.loads((tmp_path / "p.json").read_text())
    elsewhere["dataset"].update(fingerprint="0" * 16, content="1" * 16)  # as if scored on another recording
    (tmp_path / "q.json").write_text(json.dumps(elsewhere))
    assert main(["compare", str(tmp_path / "a.json"), str(tmp_path / "q.json")]) == 2  # not paired across copies
    assert main(["plot", str(tmp_path / "a.json"), str(tmp_path / "p.json"), "--out", str(tmp_path / "fig")]) == 0
    figures = sorted(p.name for p in (tmp_path / "fig").iterdir())
    assert figures == ["cli-log_odds.png", "cli-p_stable.png", "cli-reliability.png", "cli-roc.png"]
    assert all((tmp_path / "fig" / f).stat().st_size > 5000 for f in figures)
    assert main(["evaluate", "adaboost", "--task", "no-such-task", "--out", str(tmp_path / "x.json")]) == 2
    assert main(["tasks"]) == 0


def test_partial_observation_is_scored_from_the_same_fitted_model(ds):
    from tests.graspbench.harness.harness_predictors import PartiallyObserving

    task = Task(
        "partial",
        1,
        "synthetic",
        protocol={"kind": "rdcv", "repeats": 2, "outer": 3, "inner": 2},
        partial_modalities=("joints", "object"),
    )
    record = evaluate(PartiallyObserving(), task, ds)
    assert record["failed"] == [] and set(record["variant_summary"]) == {"partial_observation"}
    unit = record["units"][0]
    assert unit["variants"]["partial_observation"]["p"] != unit["p"]  # joints alone, not touch + joints
    assert 0 <= record["variant_summary"]["partial_observation"][""]["accuracy"]["mean"] <= 1
    plain = evaluate(Pressure(), task, ds)  # no predict_proba_partial: full observation only
    assert plain["variant_summary"] == {}
    # The splits do not depend on what is shown at test time.
    no_partial = Task("partial", 1, "synthetic", protocol={"kind": "rdcv", "repeats": 2, "outer": 3, "inner": 2})
    assert evaluate(Pressure(), no_partial, ds)["splits"]["digest"] == plain["splits"]["digest"]


def test_a_task_label_target_selects_labelled_episodes_and_is_what_is_scored(tmp_path):
    """target="pouring": episodes without a pouring label are left out; y is the pouring label, not stability."""
    from dataclasses import replace

    from graspbench.data.synthetic import synthetic_episodes
    from graspbench.data.writer import GraspDatasetWriter
    from graspbench.errors import TaskError

    hand = graspbench.sdh_hand()
    rng = np.random.default_rng(3)
    with GraspDatasetWriter.create(tmp_path / "tasks", hand, repo_id="local/tasks") as writer:
        for i, (frames, meta) in enumerate(synthetic_episodes(40, 3, hand)):
            pouring = -1 if i % 5 == 0 else int(rng.random() < 0.5)  # every fifth episode has no pouring label
            for frame in frames:
                writer.add_frame(**frame)
            writer.save_episode(replace(meta, task_labels=np.array([1, pouring, 0], np.int8)))
    ds = graspbench.load(tmp_path / "tasks")
    task = Task(
        "pour", 1, "tasks", protocol={"kind": "holdout", "repeats": 2, "test_size": 0.25, "inner": 2}, target="pouring"
    )
    episodes = task.select(ds)
    column = np.asarray(ds.episode_field("task_labels"))[:, 1]
    assert len(episodes) == (column >= 0).sum() == 32
    np.testing.assert_array_equal(task.targets(episodes), column[column >= 0])
    assert not np.array_equal(task.targets(episodes), episodes.labels)  # not the stability label
    record = evaluate(Pressure(), task, ds)
    assert record["failed"] == [] and record["task"]["target"] == "pouring"
    wanted = dict(zip(episodes.episode_index.tolist(), task.targets(episodes).tolist()))
    for unit in record["units"]:
        assert unit["y"] == [wanted[e] for e in unit["episode_index"]]
    with pytest.raises(TaskError, match="target 'juggling'"):
        Task("bad", 1, "tasks", target="juggling").select(ds)


def test_the_analytic_target_is_the_label_of_the_recorded_quality(tmp_path, seed):
    """target="analytic" (thesis 3.2.1): y is the analytic label of each episode's quality; an episode
    without a quality (NaN) is not part of the task."""
    from dataclasses import replace

    from graspbench.data.analytic import analytic_labels
    from graspbench.data.synthetic import synthetic_episodes
    from graspbench.data.writer import GraspDatasetWriter

    hand = graspbench.sdh_hand()
    rng = np.random.default_rng(seed)
    with GraspDatasetWriter.create(tmp_path / "analytic", hand, repo_id="local/analytic") as writer:
        for i, (frames, meta) in enumerate(synthetic_episodes(30, seed, hand)):
            quality = (
                np.full(3, np.nan, np.float32)
                if i % 6 == 0
                else np.array([rng.uniform(0, 0.4), 0.01, rng.uniform(0, 0.05)], np.float32)
            )
            for frame in frames:
                writer.add_frame(**frame)
            writer.save_episode(replace(meta, quality=quality))
    ds = graspbench.load(tmp_path / "analytic")
    task = Task("an", 1, "analytic", protocol={"kind": "holdout", "repeats": 2, "test_size": 0.3, "inner": 2},
                target="analytic")  # fmt: skip
    episodes = task.select(ds)
    labels = analytic_labels(ds.episode_field("quality"))
    assert len(episodes) == (labels >= 0).sum() == 25
    np.testing.assert_array_equal(task.targets(episodes), labels[labels >= 0])
    assert not np.array_equal(task.targets(episodes), episodes.labels)  # not the lift
    record = evaluate(Pressure(), task, ds, split_store=tmp_path / "splits")
    assert record["failed"] == [] and record["task"]["target"] == "analytic"
