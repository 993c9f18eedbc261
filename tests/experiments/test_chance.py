"""Chance is measured on the data: the pose-noise finding reads it from the task's majority floor, so on an
unbalanced node, where a constant prediction already scores 0.75, "near chance" means near 0.75 (a fixed
60 % threshold called pose-only at the majority rate "not near chance")."""

from __future__ import annotations

import numpy as np
import pytest

from experiments.reproduce.findings import finding_pose_noise, noise_variant
from experiments.reproduce.plan import OBJECTS, POSE_NOISE
from graspbench.harness.statistics import HELD, NOT_HELD

N_UNITS, N_TEST = 20, 40


def _record(rng, predictor: str, accuracy: float, noisy_accuracy: float, *, positives: float = 0.75) -> dict:
    """A record whose units predict each test episode right with the given probability (pose noise:
    ``noisy_accuracy``); where it is exactly the positive share, the prediction is the constant 1."""

    def predict(y, acc):
        if acc == positives:
            return np.ones_like(y)
        return np.where(rng.random(len(y)) < acc, y, 1 - y)

    units = []
    for i in range(N_UNITS):
        y = (np.arange(N_TEST) < positives * N_TEST).astype(int)
        variants = {noise_variant(x): {"pred": predict(y, noisy_accuracy).tolist()} for x in POSE_NOISE}
        units.append(
            {"unit": i, "repeat": i // 5, "status": "ok", "y": y.tolist(), "pred": predict(y, accuracy).tolist(),
             "variants": variants}
        )  # fmt: skip
    return {
        "task": {"id": "synthetic-node", "main_score": "accuracy"},
        "predictor": {"name": predictor, "params": {}},
        "splits": {"digest": "same", "test_fraction": 0.2},
        "units": units,
    }


def _records(seed: int, pose_noisy: float) -> dict:
    rng = np.random.default_rng(seed)
    out = {}
    for o in OBJECTS:
        out[f"sim-pose-touch-{o}-klr-pose"] = _record(rng, "klr", 0.95, pose_noisy)
        out[f"sim-pose-touch-{o}-klr-tactile+pose"] = _record(rng, "klr", 0.97, 0.95)
        out[f"sim-pose-touch-{o}-floor-majority"] = _record(rng, "floor-majority", 0.75, 0.75)
    return out


@pytest.mark.smoke  # the room's test in the second environment's run (tests/conftest.py)
def test_pose_only_at_the_majority_rate_is_near_chance(seed):
    f = finding_pose_noise(_records(seed, pose_noisy=0.75))  # the constant 1 on a node where 3 in 4 hold
    assert f.verdict == HELD, f.statistic
    assert all(row[-3] == HELD for row in f.rows) and "chance (0.75, floor-majority)" in f.statistic


def test_pose_only_that_keeps_its_accuracy_under_noise_is_not_near_chance(seed):
    f = finding_pose_noise(_records(seed, pose_noisy=0.95))
    assert f.verdict == NOT_HELD, f.statistic
    assert all(row[-3] == NOT_HELD for row in f.rows)
