"""The leaderboard: signed result records, one file per submission and task, and the site built from them.

Layout (written by ``graspbench submit``, read by ``graspbench leaderboard build|verify``)::

    leaderboard/records/<task name>-v<version>/<predictor name>-<predictor version>.json
    leaderboard/tasks/<task name>-v<version>.json    # definitions of tasks that graspbench does not ship

The code that files, verifies and renders them lives in ``leaderboard.submit``, ``leaderboard.signing``
and ``leaderboard.site``; this folder holds data only.
"""
