"""The sensing room: how touch and pose are sensed, and the same grasps sensed again otherwise.

Owns the tactile sensor model (thesis eq. 3.9-3.10), the sensor presets, re-rendering a
recording's stored contacts through another sensor, forward kinematics of the stored hand,
quaternion helpers and test-time pose noise.

May import: graspbench.data, graspbench.errors, graspbench.utils.
"""
