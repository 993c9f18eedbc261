"""The closed loop (thesis algorithms 1 and 2) on the real PyBullet rig: gating the lift drops less."""

from __future__ import annotations

import json

import pytest

from experiments import closed_loop
from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)


def test_the_replay_counts_what_each_policy_does():
    p = [[0.9, 0.2, 0.7], [0.1, 0.3, 0.2]]
    holds = [[False, False, True], [True, False, True]]
    assert closed_loop.replay(p, holds, threshold=None).to_dict() == {
        "scenes": 2,
        "attempts": 4,
        "lifts": 4,
        "drops": 2,
        "successes": 2,
        "drops_per_100_lifts": 50.0,
        "attempts_per_success": 2.0,
        "unsolved": 0,
    }
    gated = closed_loop.replay(p, holds, threshold=0.5)  # lifts 0.9 (drops) and 0.7; nothing in scene 2
    assert (gated.lifts, gated.drops, gated.successes, gated.attempts, gated.unsolved) == (2, 1, 1, 6, 1)
    oracle = closed_loop.replay(p, holds, threshold=None, oracle=True)
    assert (oracle.drops, oracle.successes, oracle.attempts) == (0, 2, 4)


def test_gating_with_a_trained_baseline_drops_fewer_objects_than_open_loop(mixed, tmp_path):
    from graspbench.cli.main import main

    out = tmp_path / "operate"  # scenes with seed 1000: trials the training recording (seed 11) never ran
    assert (
        main(
            [
                "operate",
                "--rig",
                "pybullet",
                "--predictor",
                "svm",
                "--train",
                str(mixed.root),
                "--scenes",
                "20",
                "--max-attempts",
                "3",
                "--seed",
                "1000",
                "--workers",
                "2",
                "--out",
                str(out),
                "--no-progress",
            ]
        )
        == 0
    )
    result = json.loads((out / "closed_loop.json").read_text())
    open_loop, gated, oracle = (result["policies"][k] for k in ("open loop", "svm gating", "oracle"))
    assert result["n_scenes"] >= 15 and open_loop["drops"] > 0  # each object instance's grasps cut into scenes of 3
    assert gated["drops_per_100_lifts"] < open_loop["drops_per_100_lifts"]
    assert gated["drops"] < open_loop["drops"]  # same scenes, same seed: fewer objects on the floor
    assert oracle["drops"] == 0 and oracle["successes"] >= gated["successes"]
    assert (out / "tradeoff.png").stat().st_size > 0 and "svm gating" in (out / "closed_loop.md").read_text()
    sweep = result["sweep"]["svm"]
    assert sweep[0]["lifts"] >= sweep[-1]["lifts"]  # a higher threshold lifts less
