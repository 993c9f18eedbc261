"""Docstrings: every example runs and prints what it says; the public API's follow numpydoc."""

import doctest
import importlib
import pkgutil

import pytest

import baselines
import experiments
import graspbench
import leaderboard
import recorders

pytestmark = (
    pytest.mark.both
)  # the examples print numbers: numpy's and scikit-learn's versions differ between the environments

MODULES = sorted(
    m.name
    for pkg in (graspbench, baselines, recorders, leaderboard, experiments)
    for m in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + ".")
)

# The functions a user of the package calls first, held to numpydoc's sections: every parameter
# documented under "Parameters" (and none that is not there), and a "Returns" section.
PUBLIC = (
    "graspbench.load",
    "graspbench.check_predictor",
    "graspbench.data.dataset.open_dataset",
    "graspbench.data.dataset.GraspDataset.filter",
    "graspbench.data.dataset.GraspDataset.final_frame",
    "graspbench.data.dataset.GraspDataset.tactile",
    "graspbench.data.dataset.GraspDataset.sequence",
    "graspbench.data.dataset.GraspDataset.episode_field",
    "graspbench.data.validate.validate",
    "graspbench.harness.evaluate.evaluate",
    "graspbench.harness.tasks.get_task",
    "graspbench.harness.splits.draw_splits",
    "graspbench.hub.download.download",
    "graspbench.predictors.registry.resolve_predictor",
    "graspbench.rigs.registry.record",
    "graspbench.utils.plotting.pyplot",
    "leaderboard.submit.submit",
)
CODES = {"PR01", "PR02", "RT01"}  # a parameter not documented, a documented one that is not a parameter, no Returns


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} docstring example(s) of {name} failed (output above)"


@pytest.mark.parametrize("name", PUBLIC)
def test_the_public_api_has_numpydoc_sections(name):
    from numpydoc.validate import validate

    errors = [f"{code}: {message}" for code, message in validate(name)["errors"] if code in CODES]
    assert errors == []
