"""Ways to produce graspbench datasets: the PyBullet rig and real/teleoperated rig drivers.

Not built yet: the PyBullet rig (issue 3) and the real-rig recorder (issue 10) land here. Until
then datasets come from :class:`graspbench.data.writer.GraspDatasetWriter` directly.
"""
