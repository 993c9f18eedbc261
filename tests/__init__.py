"""graspbench's test suite (``./dev test``)."""

# Why a PyBullet test is skipped where it is: graspbench installs pybullet on Python 3.11 only (README,
# "Two environments"). Modules that need it call ``pytest.importorskip("pybullet", reason=NO_PYBULLET)``.
NO_PYBULLET = "needs pybullet: the PyBullet rig is installed and tested in the Python 3.11 environment only"
