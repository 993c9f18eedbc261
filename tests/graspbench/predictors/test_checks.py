"""check_predictor passes a predictor that keeps the contract and names each check a broken one fails."""

from __future__ import annotations

import contextlib
import os

import pytest

import graspbench
from graspbench.predictors.checks import CHECKS, PredictorCheckError
from tests.graspbench.predictors import predictors_for_tests as p


@pytest.fixture(scope="module")
def ds(synthetic_root):
    return graspbench.load(synthetic_root)


def test_a_good_predictor_passes_every_check(ds):
    report = graspbench.check_predictor(p.Good(), ds)
    assert report.ok and not any(r.status == "skipped" for r in report.results)
    assert len(report.results) >= 12


# Every registered check and a predictor that fails it: a check that cannot fail checks nothing.
BROKEN = {
    "has_card": p.NoCard,
    "declares_modalities": p.UnknownModality,
    "declares_its_capabilities": p.UndeclaredHook,
    "clone_and_get_params": p.LogicInInit,
    "unfitted_predict_raises": p.PredictsUnfitted,
    "fit_returns_self_within_modalities": p.FitReturnsNone,
    "classes_": p.WrongClasses,
    "predict_proba_runs": p.ProbaRaises,
    "predict_proba_shape": p.ThreeColumns,
    "predict_proba_in_unit_interval": p.NegativeProba,
    "predict_proba_rows_sum_to_one": p.RowsDontSum,
    "predict_labels_in_classes": p.LabelsOutsideClasses,
    "predict_proba_batch_independent": p.BatchNormalises,
    "pickle_roundtrip": p.Unpicklable,
    "search_predict_equals_fitting_each_point": p.WrongSearch,
    "predict_proba_partial_sees_only_the_plan": p.PeeksInPartial,
}


def test_every_registered_check_has_a_predictor_that_fails_it():
    assert set(BROKEN) == set(CHECKS)
    assert all(CHECKS[name].doc.startswith("Fails when") for name in CHECKS)


@pytest.mark.parametrize("failed", list(BROKEN))
def test_a_broken_predictor_fails_the_named_check(ds, failed):
    cls = BROKEN[failed]
    report = graspbench.check_predictor(cls(), ds, raise_on_failure=False)
    assert failed in report.failed, str(report)
    with pytest.raises(PredictorCheckError, match=failed):
        graspbench.check_predictor(cls(), ds)


def test_an_expected_failure_is_reported_as_xfail_and_an_unexpected_pass_is_said(ds):
    report = graspbench.check_predictor(
        p.BatchNormalises(), ds, expected_failed_checks={"predict_proba_batch_independent": "known: issue 99"}
    )
    assert report.ok and report.status("predict_proba_batch_independent") == "xfail"
    report = graspbench.check_predictor(p.Good(), ds, expected_failed_checks={"pickle_roundtrip": "thought so"})
    assert report.status("pickle_roundtrip") == "passed"
    assert "expected to fail (thought so) but did not" in str(report)
    with pytest.raises(graspbench.GraspbenchError, match="unknown check 'no_such_check'"):
        graspbench.check_predictor(p.Good(), ds, expected_failed_checks={"no_such_check": "?"})


def test_capability_checks_run_only_for_what_the_card_declares(ds):
    plain = graspbench.check_predictor(p.Good(), ds)
    assert plain.status("search_predict_equals_fitting_each_point") is None
    from baselines.svm import SVMStability

    svm = graspbench.check_predictor(SVMStability(), ds)
    assert svm.status("search_predict_equals_fitting_each_point") == "passed"


def test_reading_an_undeclared_modality_is_reported_as_such(ds):
    report = graspbench.check_predictor(p.ReadsPoseUndeclared(), ds, raise_on_failure=False)
    detail = next(r.detail for r in report.results if r.name == "fit_returns_self_within_modalities")
    assert "outside its declared modalities" in detail and "pose" in detail


def test_missing_card_fails_has_card_and_blocks_the_data_checks(ds):
    report = graspbench.check_predictor(p.NoCard(), ds, raise_on_failure=False)
    assert "has_card" in report.failed
    statuses = {r.name: r.status for r in report.results}
    assert statuses["declares_modalities"] == statuses["fit_returns_self_within_modalities"] == "skipped"


def test_default_dataset_is_built_when_none_is_given():
    report = graspbench.check_predictor(p.Good())
    assert report.ok


def test_the_check_dataset_is_written_once_and_rewritten_when_it_was_changed(tmp_path, monkeypatch):
    from graspbench.data.fingerprint import fingerprint
    from graspbench.predictors.checks import _cached_small_dataset

    monkeypatch.setenv("GRASPBENCH_CACHE", str(tmp_path))
    first = _cached_small_dataset(12, 3)
    assert "graspbench-check" in str(first.root)  # what a submission may tell the check's data by
    written = {p: p.stat().st_mtime_ns for p in first.root.rglob("*") if p.is_file()}
    again = _cached_small_dataset(12, 3)  # another process's call: read, not written
    assert again.root == first.root and {p: p.stat().st_mtime_ns for p in written} == written
    data = next((first.root / "data").rglob("*.parquet"))
    with pytest.raises(PermissionError) if os.geteuid() else contextlib.nullcontext():  # root writes anyway
        data.write_bytes(b"")
    data.chmod(0o644)
    data.write_bytes(data.read_bytes()[:-8])  # a predictor that wrote into it all the same
    healed = _cached_small_dataset(12, 3)
    assert healed.root == first.root and fingerprint(healed.root) == (healed.root.parent / "fingerprint").read_text()
    assert len(healed) == 12
    assert sorted(p.name for p in (tmp_path / "check").iterdir()) == [first.root.parent.name]  # no scratch left
