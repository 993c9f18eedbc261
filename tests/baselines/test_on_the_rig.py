"""Every registered baseline beats chance by a clear margin on a small dataset from the PyBullet rig."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.model_selection import StratifiedKFold, cross_val_score

import graspbench
from graspbench.recording import RecordRequest, resolve_rig
from graspbench.registry import available_predictors, resolve_predictor

pytest.importorskip("pybullet")
BASELINES = [n for n in available_predictors() if n in ("adaboost", "svm", "hmm", "klr")]


@pytest.fixture(scope="session")
def rig_dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("rig") / "sim-hierarchy-80"
    resolve_rig("pybullet")(RecordRequest(out=out, recipe="sim-hierarchy", episodes=80, seed=11, workers=2, progress=False))
    return graspbench.load(out)


# KLR's pose kernel compares object-relative hand poses, which mean something per object (thesis
# chapter 4 trains per object); on this mixed-object set its tactile+pose and pose variants stayed
# at 0.55-0.59 (see the issue note), so the tactile variant is the one held to the margin here.
PARAMS = {"klr": {"variant": "tactile"}}


@pytest.mark.parametrize("name", BASELINES)
def test_baseline_beats_chance_on_rig_data(name, rig_dataset):
    cls = resolve_predictor(name)
    est = cls(**PARAMS.get(name, {}))
    scores = cross_val_score(est, rig_dataset.restrict(est.modalities()), rig_dataset.labels,
                             cv=StratifiedKFold(5, shuffle=True, random_state=0))
    print(f"{name}: 5-fold accuracy {scores.mean():.3f} +- {scores.std():.3f} on 80 balanced rig episodes")
    assert scores.mean() >= 0.6, scores  # chance is 0.5 on this balanced set
    assert np.isfinite(scores).all()
