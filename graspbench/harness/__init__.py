"""The harness room: tasks and their stored splits, protocols, the inner search, evaluation into
result records, metrics, statistics and figures.

Tasks are declared in ``tracks/*.toml`` (:mod:`graspbench.harness.tasks`), protocols are typed
and registered by kind (:mod:`graspbench.harness.protocols`).

May import: graspbench.data, graspbench.sensing, graspbench.hub, graspbench.predictors, graspbench.errors,
graspbench.utils.
"""
