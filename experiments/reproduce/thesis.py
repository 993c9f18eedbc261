"""The thesis' own numbers, quoted from Bekiroglu (2012) for the side-by-side report.

Percentages are the thesis' classification rates (as fractions here); AUCs are table 5.2's.
Figures 4.11-4.14 are plots whose values the text does not give: for them only the stated
findings are quoted. Real-robot numbers (tables 3.2, 3.3, 3.7, 3.8, 3.11) are not the same
measurement as graspbench's simulated ones; the report says which is which.
"""

from __future__ import annotations

# Table 3.4 (AdaBoost, simulated) and table 3.9 (HMM, simulated; left-to-right, ergodic).
HIERARCHY_ADABOOST = {
    "L1": {"root": 0.753},
    "L2": {"cylinder": 0.735, "box": 0.792, "sphere": 0.770},
    "L3": {"cylinder-side": 0.807, "cylinder-top": 0.676, "box-side": 0.835, "sphere-side": 0.785},
}
HIERARCHY_HMM = {
    "L1": {"root": (0.649, 0.646)},
    "L2": {"cylinder": (0.702, 0.702), "box": (0.621, 0.590), "sphere": (0.774, 0.769)},
    "L3": {
        "cylinder-side": (0.693, 0.643),
        "cylinder-top": (0.695, 0.693),
        "box-side": (0.686, 0.690),
        "sphere-side": (0.628, 0.632),
    },
}
# Tables 3.2 and 3.7 (real objects), averages with joint data as the text gives them.
KNOWN_UNKNOWN = {
    "adaboost": {"known": 0.825, "unknown": 0.738, "all objects in one classifier": 0.786},
    "hmm left-right": {"known": 0.824, "unknown": 0.775, "all objects in one classifier": 0.783},
    "hmm ergodic": {"known": 0.817, "unknown": 0.770, "all objects in one classifier": 0.765},
}
# Table 3.2 (AdaBoost, real) per object: known with joints, without; unknown with joints, without.
TABLE_3_2 = {
    "cylinder": (0.889, 0.903, 0.804, 0.819),
    "deformable_cylinder": (0.910, 0.890, 0.760, 0.765),
    "cone": (0.795, 0.810, 0.730, 0.680),
    "orange_bottle": (0.770, 0.785, 0.725, 0.720),
    "shampoo": (0.825, 0.760, 0.700, 0.715),
    "pitcher": (0.845, 0.780, 0.710, 0.660),
    "white_bottle": (0.760, 0.735, 0.750, 0.760),
    "blue_bottle": (0.740, 0.750, 0.685, 0.690),
    "box": (0.890, 0.910, 0.780, 0.730),
}
# Tables 3.1 (AdaBoost) and 3.6 (HMM), real, classification rate at 50 / 100 / 150 / 200 samples.
TABLE_3_1 = {"deformable_cylinder": (0.746, 0.850, 0.848, 0.890), "white_bottle": (0.646, 0.680, 0.685, 0.755)}
TABLE_3_6 = {"deformable_cylinder": (0.867, 0.850, 0.854, 0.870), "white_bottle": (0.783, 0.820, 0.748, 0.750)}
# Table 3.3 (AdaBoost, real) per test object: the cylinder's model, the box's.
TABLE_3_3 = {
    "deformable_cylinder": (0.760, 0.735),
    "cone": (0.660, 0.695),
    "orange_bottle": (0.645, 0.610),
    "shampoo": (0.665, 0.640),
    "pitcher": (0.710, 0.620),
    "white_bottle": (0.735, 0.695),
    "blue_bottle": (0.585, 0.650),
}
# Table 3.3 (AdaBoost, real) and 3.8 (HMM, real): trained on one primitive, tested on the other objects.
PRIMITIVE_REAL = {
    "adaboost cylinder": 0.680,
    "adaboost box": 0.664,
    "hmm cylinder left-right": 0.646,
    "hmm cylinder ergodic": 0.623,
}
# Table 3.5 (AdaBoost, simulated): rows hamburger sauce, bottle; columns primitive x strategy, then
# "all classes"; the second list of each row is the natural object's own model (italic in the thesis).
PRIMITIVE_TO_NATURAL = {
    "sauce_bottle": (
        [0.715, 0.740, 0.629, 0.768, 0.736, 0.614, 0.627, 0.734],
        [0.787, 0.835, 0.724, 0.787, 0.820, 0.787, 0.835, 0.787],
    ),
    "bottle": (
        [0.686, 0.774, 0.562, 0.726, 0.769, 0.594, 0.669, 0.697],
        [0.747, 0.820, 0.652, 0.747, 0.820, 0.747, 0.820, 0.747],
    ),
}
# Table 5.2 (mean (sd) of AUC over 50 hold-outs): KLR full, KLR partial, BN full, BN partial.
TABLE_5_2 = {
    "hand_over": ((0.97, 0.01), (0.90, 0.01), (0.90, 0.04), (0.86, 0.01)),
    "pouring": ((0.98, 0.01), (0.90, 0.01), (0.88, 0.02), (0.86, 0.02)),
    "dishwashing": ((0.98, 0.01), (0.87, 0.02), (0.92, 0.01), (0.86, 0.02)),
}
# Table 3.11 text (real robot): analytically stable grasps that failed when lifted.
ANALYTIC_FAILED_REAL = {"salt bottle": 0.222, "pink bottle": 0.384, "spray bottle": 0.300}

POSE_TOUCH_STATED = (
    "visual and tactile data together led to at least as good classification rates as visual or "
    "tactile data alone ... [and] provided low false positive rates compared to using only visual or "
    "tactile data for all the objects (4.3.3)"
)
POSE_NOISE_STATED = (
    "for large deviations around 30 mm and 30°, visual data become useless as confirmed by the "
    "classification rates around 50%. For all objects, adding tactile data helped (4.3.4)"
)
