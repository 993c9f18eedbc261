"""Every registered baseline beats chance by a clear margin on small datasets from the PyBullet rig."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.model_selection import StratifiedKFold, cross_val_score

from graspbench.predictors.registry import available_predictors, resolve_predictor
from tests import NO_PYBULLET
from tests.conftest import record_rig

pytest.importorskip("pybullet", reason=NO_PYBULLET)
BASELINES = [n for n in available_predictors() if n in ("adaboost", "svm", "hmm", "klr", "gru")]


@pytest.fixture(scope="session")
def cylinder(tmp_path_factory):
    """60 balanced side and top grasps on the cylinder: one object, as chapter 4's KLR is trained."""
    return record_rig(
        tmp_path_factory, "cylinder-60", episodes=60, seed=5, objects=("cylinder",), strategies=("side", "top")
    )


def _score(est, ds):
    return cross_val_score(
        est, ds.restrict(est.modalities()), ds.labels, cv=StratifiedKFold(5, shuffle=True, random_state=0)
    )


# KLR's pose kernel compares object-relative hand poses, which mean something per object: on the
# mixed set its tactile+pose variant stayed at 0.55-0.59, so there the tactile variant is held to
# the margin, and the default (tactile+pose) is held to it on one object.
MIXED_PARAMS = {"klr": {"variant": "tactile"}}


@pytest.mark.parametrize("name", BASELINES)
def test_baseline_beats_chance_on_mixed_rig_data(name, mixed):
    scores = _score(resolve_predictor(name)(**MIXED_PARAMS.get(name, {})), mixed)
    print(f"{name}: 5-fold accuracy {scores.mean():.3f} +- {scores.std():.3f} on 80 balanced mixed rig episodes")
    assert np.isfinite(scores).all() and scores.mean() >= 0.6, scores  # chance is 0.5


def test_klr_touch_and_pose_beats_chance_on_one_object(cylinder):
    scores = _score(resolve_predictor("klr")(), cylinder)
    print(f"klr tactile+pose: 5-fold accuracy {scores.mean():.3f} +- {scores.std():.3f} on 60 cylinder episodes")
    assert scores.mean() >= 0.6, scores
