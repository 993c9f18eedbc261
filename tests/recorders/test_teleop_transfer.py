"""Teleoperated and simulated recordings fit one pipeline: a PyBullet recording and a teleoperated
session over the bridge (the same recipe's hand, sensor and outcome settings, the same 50 fps and
robot type) merge with lerobot's own ``merge_datasets``, and a transfer task trains a predictor on
the simulated episodes and scores it on the teleoperated ones through the harness."""

from __future__ import annotations

import numpy as np
import pytest

from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)

import graspbench  # noqa: E402
from graspbench.data.outcome import label_of  # noqa: E402
from graspbench.harness.evaluate import evaluate  # noqa: E402
from graspbench.harness.tasks import Task  # noqa: E402
from graspbench.predictors.registry import make_predictor  # noqa: E402
from graspbench.rigs import record  # noqa: E402
from recorders.net.bridge import Bridge, _rig  # noqa: E402
from recorders.net.client import NetRig  # noqa: E402
from recorders.teleop.keys import ScriptedKeysTeleop, ScriptedKeysTeleopConfig  # noqa: E402
from recorders.teleop.robot import GraspRigRobot, GraspRigRobotConfig  # noqa: E402
from recorders.teleop.session import SessionConfig, run_session  # noqa: E402

RECIPE = "sim-hierarchy-v3"
TOKEN = "transfer-test-token"


def _teleoperated(tmp_path):
    steps = (["w"] * 30 + ["c"] + [""] * 320 + ["k"] * 3) * 4 + ["q"]
    with Bridge(_rig("pybullet", 100, RECIPE), token=TOKEN) as bridge:
        robot = GraspRigRobot(
            GraspRigRobotConfig(
                rig=NetRig(f"{bridge.address[0]}:{bridge.address[1]}", token=TOKEN), calibration_dir=tmp_path / "cal"
            )
        )
        teleop = ScriptedKeysTeleop(ScriptedKeysTeleopConfig(steps=steps, calibration_dir=tmp_path / "cal"))
        cfg = SessionConfig(
            out=tmp_path / "teleop", objects=("sphere@1.00", "box@1.00"), per_object=2, rig_name="net:pybullet"
        )
        return run_session(robot, teleop, cfg, screen=lambda lines: None)


def test_a_predictor_trained_on_simulation_is_scored_on_teleoperated_trials(tmp_path, monkeypatch):
    from lerobot.datasets.dataset_tools import merge_datasets
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    sim = record(
        "pybullet",
        tmp_path / "sim",
        recipe=RECIPE,
        objects=("sphere", "box"),
        scales=(1.0,),
        episodes=16,
        progress=False,
    )
    teleop = _teleoperated(tmp_path)
    a, b = graspbench.load(sim), graspbench.load(teleop)
    assert a.info["fps"] == b.info["fps"] == 50 and a.info["robot_type"] == b.info["robot_type"]
    assert (b.episodes.label == [label_of(s, "staged") for s in b.episodes.stage]).all()  # the recipe's rule

    merged = tmp_path / "sim+teleop"
    merge_datasets(
        [LeRobotDataset("local/sim", root=sim), LeRobotDataset("local/teleop", root=teleop)],
        output_repo_id="local/sim+teleop",
        output_dir=merged,
    )
    ds = graspbench.load(merged)
    assert [p for p in graspbench.validate(merged) if "only one class" not in p.message] == []
    assert sorted(ds.episodes.rig.value_counts().items()) == [("net:pybullet", 4), ("pybullet", 16)]

    task = Task(
        "sim-to-teleop",
        1,
        merged.name,
        {},
        ("tactile", "joints", "sequence"),
        {"kind": "transfer", "train": {"rig": ["pybullet"]}, "test": {"rig": ["net:pybullet"]}, "inner": 3},
        main_score="accuracy",
    )
    scored = {
        name: evaluate(make_predictor(name), task, ds, split_store=tmp_path / "splits", progress=False)
        for name in ("svm", "floor-majority")
    }
    for name, r in scored.items():
        (unit,) = r["units"]
        assert unit["status"] == "ok", (name, unit)
        assert unit["y"] == (ds.episodes.label[ds.episodes.rig == "net:pybullet"] == "stable").astype(int).tolist()
        assert len(unit["pred"]) == 4 and np.isfinite(r["summary"][""]["accuracy"]["mean"])
    print(
        "\nsim -> teleop accuracy: svm "
        + f"{scored['svm']['summary']['']['accuracy']['mean']:.2f}, majority floor "
        + f"{scored['floor-majority']['summary']['']['accuracy']['mean']:.2f} (4 teleoperated trials)"
    )
