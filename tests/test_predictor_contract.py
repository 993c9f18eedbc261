"""The contract over every registered predictor and the shipped example submission.

scikit-learn's own ``parametrize_with_checks`` needs array input, which grasp predictors do not
take; graspbench's ``check_predictor`` runs the same kind of checks on episode input instead.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import graspbench
from graspbench.predictors.registry import available_predictors, resolve_predictor

EXAMPLE = f"{Path(__file__).parents[1] / 'examples' / 'total_pressure.py'}:TotalPressure"
SPECS = [*available_predictors(), EXAMPLE]


@pytest.fixture(scope="module")
def ds(synthetic_root):
    return graspbench.load(synthetic_root)


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: Path(s.split(":")[0]).name if ".py:" in s else s)
def test_predictor_keeps_the_contract(spec, ds):
    cls = resolve_predictor(spec)
    report = graspbench.check_predictor(cls(), ds)
    assert report.ok


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: Path(s.split(":")[0]).name if ".py:" in s else s)
def test_predictor_card_is_complete(spec):
    card = resolve_predictor(spec).card
    assert card.problems() == []
    assert card.license, "a ranked predictor states its licence"


# scikit-learn's own estimator checks need array input. Of the baselines' parts, the kernel logistic
# regression takes arrays and runs them all; the episode-level predictors above take GraspDataset
# views and TwoHMMClassifier takes lists of sequences, which those checks cannot generate: they are
# exempt and covered by check_predictor instead.
from sklearn.utils.estimator_checks import parametrize_with_checks  # noqa: E402

from baselines.klr import KernelLogisticRegression  # noqa: E402


@parametrize_with_checks([KernelLogisticRegression(variant="tactile", n_tactile=2, sigma_t=1.0)])
def test_sklearn_estimator_checks(estimator, check):
    check(estimator)
