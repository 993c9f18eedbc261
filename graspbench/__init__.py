"""graspbench: grasp stability prediction from touch, proprioception and pose.

The core: the grasp-episode schema on LeRobot datasets (:mod:`graspbench.data.schema`), the writer
and loader, validation, the predictor contract, the registry and the CLI. Rigs live in
``recorders``, reference predictors in ``baselines``, results in ``leaderboard``; this package
never imports them by name.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from graspbench.version import __version__ as __version__

# Where each public name lives. They load on first use (PEP 562), not on ``import graspbench``: the
# predictor checks pull in scikit-learn and SciPy (about 1.3 s of imports), which every console
# command, every sandboxed unit and every worker process would otherwise pay before its first line.
_EXPORTS = {
    "GraspDataset": "graspbench.data.dataset",
    "Ragged": "graspbench.data.dataset",
    "HandDescription": "graspbench.data.hand",
    "PadSpec": "graspbench.data.hand",
    "sdh_hand": "graspbench.data.hand",
    "validate": "graspbench.data.validate",
    "EpisodeMeta": "graspbench.data.writer",
    "GraspDatasetWriter": "graspbench.data.writer",
    "DatasetError": "graspbench.errors",
    "GraspbenchError": "graspbench.errors",
    "ModalityError": "graspbench.errors",
    "RegistryError": "graspbench.errors",
    "SchemaError": "graspbench.errors",
    "load": "graspbench.hub.resolve",
    "check_predictor": "graspbench.predictors.checks",
    "PredictorCard": "graspbench.predictors.contract",
    "available_predictors": "graspbench.predictors.registry",
    "resolve_predictor": "graspbench.predictors.registry",
}

if TYPE_CHECKING:  # what type checkers and IDEs see: the same names, imported eagerly
    from graspbench.data.dataset import GraspDataset, Ragged
    from graspbench.data.hand import HandDescription, PadSpec, sdh_hand
    from graspbench.data.validate import validate
    from graspbench.data.writer import EpisodeMeta, GraspDatasetWriter
    from graspbench.errors import DatasetError, GraspbenchError, ModalityError, RegistryError, SchemaError
    from graspbench.hub.resolve import load
    from graspbench.predictors.checks import check_predictor
    from graspbench.predictors.contract import PredictorCard
    from graspbench.predictors.registry import available_predictors, resolve_predictor


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'graspbench' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # once loaded, a plain attribute
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))


__all__ = [
    "DatasetError",
    "EpisodeMeta",
    "GraspDataset",
    "GraspDatasetWriter",
    "GraspbenchError",
    "HandDescription",
    "ModalityError",
    "PadSpec",
    "PredictorCard",
    "Ragged",
    "RegistryError",
    "SchemaError",
    "available_predictors",
    "check_predictor",
    "load",
    "resolve_predictor",
    "sdh_hand",
    "validate",
]
