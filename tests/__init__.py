"""graspbench's test suite (``./dev test``)."""

# Why a PyBullet test is skipped where it is: graspbench installs pybullet on Python 3.11 only (README,
# "Two environments"). Modules that need it call ``pytest.importorskip("pybullet", reason=NO_PYBULLET)``.
NO_PYBULLET = "needs pybullet: the PyBullet rig is installed and tested in the Python 3.11 environment only"

# The scripted teleoperation sessions (a LeRobot teleoperator driving the simulated rig over the
# bridge) ask for a 300 Hz stream from a rig whose world steps 1/100 s per frame: the world runs about
# three times faster than real time and the session keeps up as far as the CPU allows (frames carry
# the rig's clock; a frame the session is too slow for is dropped and counted, as for a slow client
# of real hardware). Measured alone on a 2-core AMD EPYC: two trials took 8.3 s at 100 Hz, 4.1 s at
# 300 Hz. The real-time 100 Hz path keeps its tests: tests/recorders/test_net_rig.py and
# tests/recorders/test_terminal_keyboard.py (the bridge and the recording CLI in processes of their own).
SCRIPTED_STREAM_HZ = 300.0
