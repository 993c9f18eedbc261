"""check_predictor passes a predictor that keeps the contract and names each check a broken one fails."""

from __future__ import annotations

import pytest

import graspbench
from graspbench.check import PredictorCheckError
from tests.graspbench import predictors_for_tests as p


@pytest.fixture(scope="module")
def ds(synthetic_root):
    return graspbench.load(synthetic_root)


def test_a_good_predictor_passes_every_check(ds):
    report = graspbench.check_predictor(p.Good(), ds)
    assert report.ok and not any(r.status == "skipped" for r in report.results)
    assert len(report.results) >= 12


@pytest.mark.parametrize(
    "cls, failed",
    [
        (p.RowsDontSum, "predict_proba_rows_sum_to_one"),
        (p.LogicInInit, "clone_and_get_params"),
        (p.FitReturnsNone, "fit_returns_self_within_modalities"),
        (p.ReadsPoseUndeclared, "fit_returns_self_within_modalities"),
        (p.BatchNormalises, "predict_proba_batch_independent"),
        (p.WrongClasses, "classes_"),
    ],
)
def test_a_broken_predictor_fails_the_named_check(ds, cls, failed):
    report = graspbench.check_predictor(cls(), ds, raise_on_failure=False)
    assert failed in report.failed, str(report)
    with pytest.raises(PredictorCheckError, match=failed):
        graspbench.check_predictor(cls(), ds)


def test_reading_an_undeclared_modality_is_reported_as_such(ds):
    report = graspbench.check_predictor(p.ReadsPoseUndeclared(), ds, raise_on_failure=False)
    detail = next(r.detail for r in report.results if r.name == "fit_returns_self_within_modalities")
    assert "outside its declared modalities" in detail and "pose" in detail


def test_missing_card_fails_has_card_and_blocks_the_data_checks(ds):
    report = graspbench.check_predictor(p.NoCard(), ds, raise_on_failure=False)
    assert {"has_card", "declares_modalities"} <= set(report.failed)
    statuses = {r.name: r.status for r in report.results}
    assert statuses["fit_returns_self_within_modalities"] == "skipped"


def test_default_dataset_is_built_when_none_is_given():
    report = graspbench.check_predictor(p.Good())
    assert report.ok
