"""Scored result records (one file per submission and task) and the static site rendered from them.

Not built yet: submissions and the leaderboard land with issue 9.
"""
