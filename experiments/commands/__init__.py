"""The commands the experiments room adds to ``graspbench`` (entry points in ``graspbench.commands``)."""
