"""The commands the leaderboard room adds to ``graspbench`` (entry points in ``graspbench.commands``)."""
