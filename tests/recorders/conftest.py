"""Fixtures shared by the rig tests."""

import pytest

pybullet = pytest.importorskip("pybullet")


@pytest.fixture
def client():
    """A headless PyBullet physics server of the test's own, disconnected afterwards."""
    c = pybullet.connect(pybullet.DIRECT)
    yield c
    pybullet.disconnect(c)
