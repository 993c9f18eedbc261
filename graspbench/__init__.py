"""graspbench: grasp stability prediction from touch, proprioception and pose.

The core: the grasp-episode schema on LeRobot datasets (:mod:`graspbench.data.schema`), the writer
and loader, validation, the predictor contract, the registry and the CLI. Rigs live in
``recorders``, reference predictors in ``baselines``, results in ``leaderboard``; this package
never imports them by name.
"""

from graspbench.data.dataset import GraspDataset, Ragged
from graspbench.data.hand import HandDescription, PadSpec, sdh_hand
from graspbench.data.validate import validate
from graspbench.data.writer import EpisodeMeta, GraspDatasetWriter
from graspbench.errors import DatasetError, GraspbenchError, ModalityError, RegistryError, SchemaError
from graspbench.hub.resolve import load
from graspbench.predictors.checks import check_predictor
from graspbench.predictors.contract import PredictorCard
from graspbench.predictors.registry import available_predictors, resolve_predictor
from graspbench.version import __version__ as __version__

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
