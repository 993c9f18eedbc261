"""Recordings of the PyBullet rig that several baseline tests share (made once per session)."""

from __future__ import annotations

import pytest

import graspbench
from graspbench.recording import RecordRequest, resolve_rig


def record_rig(tmp_path_factory, name, **kw) -> graspbench.GraspDataset:
    out = tmp_path_factory.mktemp("rig") / name
    resolve_rig("pybullet")(RecordRequest(out=out, recipe="sim-hierarchy-v1", workers=2, progress=False, **kw))
    return graspbench.load(out)


@pytest.fixture(scope="session")
def mixed(tmp_path_factory):
    """80 balanced episodes over all five objects, three scales and three strategies."""
    pytest.importorskip("pybullet")
    return record_rig(tmp_path_factory, "mixed-80", episodes=80, seed=11)
