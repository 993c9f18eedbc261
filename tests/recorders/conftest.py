"""Fixtures shared by the rig tests."""

import pytest

from tests import NO_PYBULLET


@pytest.fixture
def client():
    """A headless PyBullet physics server of the test's own, disconnected afterwards."""
    pybullet = pytest.importorskip("pybullet", reason=NO_PYBULLET)
    c = pybullet.connect(pybullet.DIRECT)
    yield c
    pybullet.disconnect(c)
