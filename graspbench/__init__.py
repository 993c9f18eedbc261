"""graspbench: grasp stability prediction from touch, proprioception and pose.

The core: the grasp-episode schema on LeRobot datasets (:mod:`graspbench.schema`), the writer
and loader, validation, the predictor contract, the registry and the CLI. Rigs live in
``recorders``, reference predictors in ``baselines``, results in ``leaderboard``; this package
never imports them by name.
"""

from graspbench.check import check_predictor
from graspbench.dataset import GraspDataset, Ragged, load
from graspbench.errors import DatasetError, GraspbenchError, ModalityError, RegistryError, SchemaError
from graspbench.hand import HandDescription, PadSpec, sdh_hand
from graspbench.predictor import PredictorCard
from graspbench.registry import available_predictors, resolve_predictor
from graspbench.validate import validate
from graspbench.writer import EpisodeMeta, GraspDatasetWriter

__version__ = "0.1.0"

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
