"""The predictors room: the predictor contract, its card, the registry and ``check_predictor``.

A predictor is a scikit-learn classifier over :class:`~graspbench.data.dataset.GraspDataset`
views with a :class:`~graspbench.predictors.contract.PredictorCard`; predictors are found by
entry point (``graspbench.predictors``) or ``path/to/file.py:Class``.

May import: graspbench.data, graspbench.errors, graspbench.utils.
"""
