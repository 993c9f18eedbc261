"""The PyBullet rig: an SDH-style hand with six tactile pads grasping the thesis' objects."""

from __future__ import annotations

import sys

from graspbench.errors import GraspbenchError


def require_pybullet():
    """The ``pybullet`` module, or a one-line :class:`~graspbench.errors.GraspbenchError` saying where it runs.

    pybullet has prebuilt wheels up to Python 3.11 only, so graspbench installs it in the 3.11
    environment alone (pyproject.toml's ``record`` extra; README, "Two environments").
    """
    try:
        import pybullet
    except ImportError:
        here = f"{sys.version_info.major}.{sys.version_info.minor}"
        raise GraspbenchError(
            f"the PyBullet rig needs pybullet, which graspbench installs on Python 3.11 only (this is {here}): "
            "record in the 3.11 environment (./dev builds it as .venv)"
        ) from None
    return pybullet
