"""Features every predictor can use, as scikit-learn transformers over grasp episodes.

- :mod:`.moments`: tactile image moments (thesis eq. 3.5) and the normalised central moments of
  chapter 4.2.1, per pad, with the joint angles, for the final frame or every frame.
- :mod:`.pose`: the object-relative hand pose and the approach angle to gravity (chapter 4).
- :mod:`.sequence`: scaling and PCA for frame sequences, fitted on training episodes only.
"""

from graspbench.features.moments import MomentFeatures, central_moments, raw_moments
from graspbench.features.pose import PoseFeatures, relative_pose
from graspbench.features.sequence import SequencePCA, SequenceScaler

__all__ = ["MomentFeatures", "PoseFeatures", "SequencePCA", "SequenceScaler", "central_moments",
           "raw_moments", "relative_pose"]
