"""Features: moments by hand-computed examples, pose algebra, and no held-out statistic in a fit."""

from __future__ import annotations

import numpy as np
import pytest

import graspbench
from baselines.hmm import HMMStability
from baselines.svm import SVMStability
from graspbench.features import MomentFeatures, PoseFeatures, central_moments, raw_moments, relative_pose


def test_raw_and_central_moments_of_a_known_image():
    img = np.zeros((1, 14, 6))
    img[0, 3, 1] = 1.0
    img[0, 5, 1] = 3.0  # two texels in column 1, rows 3 and 5
    m00, m01, m10, m11, m20, m02 = raw_moments(img)[0]
    assert (m00, m01, m10, m11, m20, m02) == (4.0, 3 + 15, 4.0, 3 + 15, 4.0, 9 + 75)
    cx, cy, mu20, mu02, mu11 = central_moments(img)[0]
    assert cx == 1.0 and cy == 4.5 and mu20 == 0.0 and mu11 == 0.0
    assert mu02 == pytest.approx((1 * 1.5**2 + 3 * 0.5**2) / 4)
    assert central_moments(np.zeros((1, 13, 6)))[0].tolist() == [2.5, 6.0, 0.0, 0.0, 0.0]


@pytest.mark.smoke  # the room's test in the second environment's run (tests/conftest.py)
def test_moment_features_shapes(synthetic_root):
    ds = graspbench.load(synthetic_root)
    assert MomentFeatures().fit_transform(ds).shape == (36, 43)  # thesis 3.1: 6 x 6 + 7
    assert MomentFeatures(representation="central", joints=False).fit_transform(ds).shape == (36, 30)
    seqs = MomentFeatures(frames="sequence").fit_transform(ds)
    assert [len(s) for s in seqs] == list(ds.lengths)
    np.testing.assert_allclose(np.stack([s[-1] for s in seqs]), MomentFeatures().fit_transform(ds), rtol=1e-6)


def test_relative_pose_and_approach_angle():
    hand = np.array([[0.0, 0.0, 0.3, 1.0, 0.0, 0.0, 0.0]])  # palm turned upside down: approach along -z
    obj = np.array([[0.0, 0.0, 0.1, 0.0, 0.0, 0.7071068, 0.7071068]])  # object yawed 90 deg
    rel = relative_pose(hand, obj)[0]
    np.testing.assert_allclose(rel[:3], [0, 0, 0.2], atol=1e-6)
    assert np.linalg.norm(rel[3:]) == pytest.approx(1.0) and rel[6] >= 0

    class View:
        def final_frames(self, keys):
            return {"observation.wrist_pose": hand, "observation.object_pose": obj}

    assert PoseFeatures().fit_transform(View())[0, 7] == pytest.approx(0.0, abs=1e-6)  # approach = gravity


def test_no_statistic_of_a_held_out_fold_reaches_the_fitted_transformers(synthetic_root):
    ds = graspbench.load(synthetic_root)
    train, test = np.arange(0, 24), np.arange(24, 36)
    features = MomentFeatures().fit_transform(ds)
    svm = SVMStability().fit(ds[train], ds.labels[train])
    scaler = svm.scaler_
    np.testing.assert_allclose(scaler.mean_, features[train].mean(axis=0))
    assert not np.allclose(scaler.mean_, features.mean(axis=0))  # the whole set would have differed

    hmm = HMMStability(n_states=2, n_mix=1).fit(ds[train], ds.labels[train])
    frames = np.concatenate(MomentFeatures(frames="sequence").fit_transform(ds[train]))
    np.testing.assert_allclose(hmm.scaler_.model_.mean_, frames.mean(axis=0))
    scaled = hmm.scaler_.model_.transform(frames)
    np.testing.assert_allclose(hmm.pca_.models_[0].mean_, scaled[:, :36].mean(axis=0), atol=1e-9)
    # Predicting on the held-out fold leaves the fitted statistics as they were.
    before = hmm.scaler_.model_.mean_.copy()
    hmm.predict_proba(ds[test])
    np.testing.assert_array_equal(hmm.scaler_.model_.mean_, before)


def test_sequence_transforms_equal_scikit_learns(synthetic_root):
    ds = graspbench.load(synthetic_root)
    hmm = HMMStability(n_states=2, n_mix=1).fit(ds, ds.labels)
    seqs = MomentFeatures(frames="sequence").fit_transform(ds)
    ours = hmm.pca_.transform(hmm.scaler_.transform(seqs))
    scaled = [hmm.scaler_.model_.transform(s) for s in seqs]
    theirs = [
        np.concatenate([m.transform(s[:, g]) for m, g in zip(hmm.pca_.models_, hmm.pca_.groups_)], axis=1)
        for s in scaled
    ]
    for a, b in zip(ours, theirs):
        np.testing.assert_allclose(a, b, atol=1e-10)


def test_grasp_variables_of_table_5_1(synthetic_root):
    from graspbench.features.grasp_variables import VARIABLES, grasp_variables

    ds = graspbench.load(synthetic_root)
    names = ["obcl", "size", "dir", "npos", "rad", "fcon", "iG", "iC"]
    v = grasp_variables(ds, names)
    assert {k: a.shape[1:] for k, a in v.items() if k != "obcl"} == {
        "size": (1,),
        "dir": (4,),
        "npos": (3,),
        "rad": (1,),
        "fcon": (7,),
        "iG": (30,),
        "iC": (12,),
    }
    assert set(v["obcl"]) == set(ds.episodes["object_class"])
    np.testing.assert_allclose(np.linalg.norm(v["dir"], axis=1), 1) and np.testing.assert_allclose(
        np.linalg.norm(v["npos"], axis=1), 1
    )
    assert {n for n, var in VARIABLES.items() if var.before_execution} == {"obcl", "size", "dir", "npos", "rad"}
    # computed once per dataset, sliced per view: a view reads the same rows as the whole
    half = grasp_variables(ds[10:20], names)
    for name in names:
        np.testing.assert_array_equal(half[name], v[name][10:20])
    # a view without touch cannot read the haptic variables
    with pytest.raises(graspbench.ModalityError):
        grasp_variables(ds.restrict(["object", "pose"]), ["iC"])
    with pytest.raises(graspbench.DatasetError, match="names no URDF"):  # the synthetic hand has no kinematics
        grasp_variables(ds, ["pC"])


def test_spatial_pressure_of_one_pressed_texel():
    """Pressure on a single texel: pC is that texel's centre, aNV its normal, pG zero."""
    from graspbench.data import schema
    from graspbench.data.hand import sdh_hand
    from graspbench.features.grasp_variables import spatial_pressure
    from graspbench.sensing.kinematics import texel_geometry

    hand = sdh_hand(urdf="package://recorders/pybullet_rig/assets/sdh.urdf")
    joints = np.deg2rad([[-40, 20, -30, 10, -60, 30, 60]])

    class OneFrame:  # any object with the reading methods works
        def __init__(self):
            self.hand = hand

        def final_frames(self, keys):
            out = {schema.tactile_key(p.name): np.zeros((1, p.size), np.float32) for p in hand.pads}
            out[schema.tactile_key("finger2_distal")][0, 40] = 120.0
            out[schema.STATE] = joints
            return {k: out[k] for k in keys}

    parts = spatial_pressure(OneFrame())
    centres, normals = texel_geometry(hand, joints)
    texel = sum(p.size for p in hand.pads[:3]) + 40  # finger2_distal is the fourth pad
    np.testing.assert_allclose(parts["pC"][0], centres[0, texel], atol=1e-12)
    np.testing.assert_allclose(parts["aNV"][0], normals[0, texel], atol=1e-12)
    np.testing.assert_allclose(parts["pG"][0], 0, atol=1e-15)


def test_metric_moments_read_the_same_force_and_place_on_pads_of_another_pitch():
    from graspbench.features.moments import central_moments, raw_moments

    coarse = np.zeros((1, 4, 4))
    coarse[0, 1:3, 1:3] = 10.0  # 10 kPa over the middle 2 x 2 texels of a 4 mm pitch pad: 16 mm^2 x 4
    fine = np.zeros((1, 8, 8))
    fine[0, 2:6, 2:6] = 10.0  # the same patch on a 2 mm pitch pad of the same size
    a, b = raw_moments(coarse, 0.004), raw_moments(fine, 0.002)
    assert a[0, 0] == pytest.approx(10.0 * 64e-6 * 1000) and b[0, 0] == pytest.approx(a[0, 0])  # force in N
    np.testing.assert_allclose(central_moments(coarse, 0.004)[0, :2], [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(central_moments(fine, 0.002)[0, :2], [0.0, 0.0], atol=1e-12)
    assert raw_moments(coarse)[0, 0] != raw_moments(fine)[0, 0]  # in texel units they differ
