"""scikit-learn transformers from grasp episodes to feature arrays, for every predictor to use.

:class:`MomentFeatures` (thesis eq. 3.5 and chapter 4's central moments, with the joints),
:class:`PoseFeatures` (object-relative hand pose), :class:`SequenceScaler` and
:class:`SequencePCA` for frame sequences, and table 5.1's grasp variables
(:mod:`graspbench.features.grasp_variables`).

May import: graspbench.data, graspbench.sensing, graspbench.errors, graspbench.utils.
"""

from graspbench.features.moments import MomentFeatures, central_moments, raw_moments
from graspbench.features.pose import PoseFeatures, relative_pose
from graspbench.features.sequence import SequencePCA, SequenceScaler

__all__ = [
    "MomentFeatures",
    "PoseFeatures",
    "SequencePCA",
    "SequenceScaler",
    "central_moments",
    "raw_moments",
    "relative_pose",
]
