"""The PyBullet rig on the real simulation: hand description, tactile patches, labelled trials."""

from __future__ import annotations

import numpy as np
import pytest

from tests import NO_PYBULLET

pybullet = pytest.importorskip("pybullet", reason=NO_PYBULLET)

from graspbench.data.hand import sdh_hand  # noqa: E402
from graspbench.sensing.tactile_model import TactileModel  # noqa: E402
from recorders.pybullet_rig.grasp_plan import PALM_TOP, GraspPlan, palm_frame, support  # noqa: E402
from recorders.pybullet_rig.grasp_plan import quat_from_matrix as _quat_from_matrix  # noqa: E402
from recorders.pybullet_rig.objects import THESIS_REAL_SHAPES, THESIS_SIMULATED, thesis_object  # noqa: E402
from recorders.pybullet_rig.recipes import get_recipe  # noqa: E402
from recorders.pybullet_rig.recorder import simulate  # noqa: E402
from recorders.pybullet_rig.sim_hand import ASSET, SimHand, hand_description  # noqa: E402
from recorders.pybullet_rig.trial import OBJECT_GROUP, TrialSettings, run_trial  # noqa: E402

OPEN = np.deg2rad([-80, 0, -80, 0, -80, 0, 0])


def test_urdf_agrees_with_the_hand_description():
    import yourdfpy

    urdf = yourdfpy.URDF.load(str(ASSET))
    hand = hand_description()
    assert set(urdf.actuated_joint_names) == set(hand.joint_names)
    assert hand.pads == sdh_hand().pads and hand.urdf.endswith("sdh.urdf")
    # Ball preshape (60 deg): the three fingertips stand at 120 deg around the palm normal.
    cfg = {j: 0.0 for j in urdf.actuated_joint_names} | {"preshape": np.pi / 3}
    urdf.update_cfg(cfg)
    tips = [urdf.get_transform(f"finger{f}_distal", "palm")[:3, 3] for f in (1, 2, 3)]
    angles = sorted(np.degrees(np.arctan2(t[1], t[0])) % 360 for t in tips)
    assert np.allclose(np.diff(angles), 120, atol=12)


def test_every_thesis_object_builds_at_every_scale(client):
    for name in THESIS_SIMULATED + THESIS_REAL_SHAPES:
        small, big = thesis_object(name, scale=0.75), thesis_object(name, scale=1.25)
        assert np.allclose(big.extents() / small.extents(), 1.25 / 0.75, rtol=1e-6)
        assert big.mass > small.mass
        from recorders.pybullet_rig.objects import create_body

        body = create_body(pybullet, client, big, [0, 0, 0], [0, 0, 0, 1])
        assert pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[0] == pytest.approx(big.mass)


def test_a_flat_face_pressed_on_a_pad_reads_as_a_filled_patch(client):
    """PyBullet reports at most four contact points; the pad must still read the whole face."""
    p = pybullet
    hand = SimHand(p, client, [0, 0, 0], [0, 0, 0, 1])
    hand.set_preshape(np.zeros(7))
    # A fixed slab whose face stands 0.5 mm in front of the thumb's proximal pad (pad face at x = -0.0285).
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.01, 0.025, 0.05], physicsClientId=client)
    slab = p.createMultiBody(0, col, basePosition=[-0.028 + 0.01, 0, 0.1], physicsClientId=client)
    p.setCollisionFilterGroupMask(slab, -1, OBJECT_GROUP, 0xFFFF, physicsClientId=client)
    p.setGravity(0, 0, 0, physicsClientId=client)
    hand.close(np.array([0.0, 0.0, 0.3, 0.0, 0.0, 0.0]))  # only the thumb's proximal joint pushes
    for _ in range(300):
        hand.reapply_torques()
        p.stepSimulation(physicsClientId=client)
    contacts = [
        c for c in p.getContactPoints(hand.id, slab, physicsClientId=client) if c[3] == hand.links["finger2_proximal"]
    ]
    assert 1 <= len(contacts) <= 4
    image = hand.sense(slab, TactileModel(noise_kpa=0.0), None, object_mask=OBJECT_GROUP)["finger2_proximal"]
    pressed = image > 0.5
    from scipy import ndimage

    assert pressed.mean() > 0.9, image
    assert ndimage.label(pressed)[1] == 1  # one patch, not four blobs
    total_force = sum(c[9] for c in contacts)
    area = hand.description.pad("finger2_proximal").pitch_m ** 2
    assert image.sum() * area * 1000 == pytest.approx(total_force, rel=0.2)  # kPa x m^2 x 1000 = N


def _side_plan(obj, gap):
    approach = np.array([1.0, 0, 0])
    rot = palm_frame(approach, np.cross([0, 0, 1.0], approach))
    wrist = -approach * (support(obj.mesh().vertices, -approach) + gap + PALM_TOP)
    return GraspPlan("side", 3, approach, wrist, _quat_from_matrix(rot), OPEN)


def test_a_centred_side_grasp_on_the_cylinder_is_stable(client):
    obj = thesis_object("cylinder")
    result = run_trial(
        pybullet, client, obj, _side_plan(obj, 0.005), TrialSettings(), rng=np.random.default_rng(0), seed=0
    )
    assert result.contact and result.meta.label == "stable" and result.meta.stage in ("rotated", "pushed")
    assert result.meta.drift_m < 0.02
    assert len(result.frames) >= 3
    final = result.frames[-1]["tactile"]
    assert sum(v.sum() for v in final.values()) > 500  # kPa summed over the pads: really squeezed


def test_a_fingertip_grasp_at_the_end_of_a_lying_box_is_not(client):
    box = thesis_object("box")
    lying = pybullet.getQuaternionFromEuler([np.pi / 2, 0, 0])  # the 16 cm side horizontal
    vertices = box.mesh().vertices @ np.array(pybullet.getMatrixFromQuaternion(lying)).reshape(3, 3).T
    approach = np.array([0, 0, -1.0])
    rot = palm_frame(approach, np.array([1.0, 0, 0]))
    wrist = np.array([0, 0.065, 0]) - approach * (support(vertices, -approach) + 0.06 + PALM_TOP)
    plan = GraspPlan("top", 3, approach, wrist, _quat_from_matrix(rot), OPEN)
    result = run_trial(
        pybullet, client, box, plan, TrialSettings(), rng=np.random.default_rng(0), seed=0, object_orientation=lying
    )
    assert result.contact and result.meta.label == "unstable"


def test_the_same_seed_gives_identical_episodes():
    recipe = get_recipe("sim-hierarchy-v1")
    a, b = simulate(recipe, 7, 3), simulate(recipe, 7, 3)
    assert len(a.frames) == len(b.frames) and a.meta.label == b.meta.label
    for fa, fb in zip(a.frames, b.frames):
        for pad in fa["tactile"]:
            np.testing.assert_array_equal(fa["tactile"][pad], fb["tactile"][pad])
        np.testing.assert_array_equal(fa["state"], fb["state"])
        np.testing.assert_array_equal(fa["object_pose"], fb["object_pose"])
    c = simulate(recipe, 8, 3)
    assert not np.array_equal(c.frames[-1]["state"], a.frames[-1]["state"])


def test_analytic_quality_is_kept_next_to_the_physical_label():
    result = simulate(get_recipe("sim-hierarchy-v1"), 0, 1)
    assert result.meta.quality.shape == (3,) and np.isfinite(result.meta.quality).all()
    assert isinstance(result.analytic_stable, bool)


def test_rendering_all_pads_at_once_equals_rendering_each():
    hand = hand_description()
    model = TactileModel(noise_kpa=0.0)
    rng = np.random.default_rng(0)
    forces = [rng.uniform(0, 0.5, pad.shape) * (rng.uniform() < 0.5) for pad in hand.pads]
    together = model.render_all(hand.pads, forces, None)
    for pad, f, image in zip(hand.pads, forces, together):
        np.testing.assert_array_equal(image, model.render_all([pad], [f], None)[0])
        assert image.max() <= pad.range_kpa


def _frames_equal(a, b):
    assert len(a.frames) == len(b.frames) and a.meta.label == b.meta.label and a.meta.drift_m == b.meta.drift_m
    for fa, fb in zip(a.frames, b.frames):
        for pad in fa["tactile"]:
            np.testing.assert_array_equal(fa["tactile"][pad], fb["tactile"][pad])


def test_skipping_rays_that_cannot_reach_the_object_changes_no_reading(monkeypatch):
    """The ray bound is an optimisation only: every object of the recipe feels the same without it."""
    import recorders.pybullet_rig.trial as trial_module

    recipe = get_recipe("sim-hierarchy-v1")
    cast = []
    real_batch = pybullet.rayTestBatch

    def counting_batch(starts, ends, **kw):
        cast.append(len(starts))
        return real_batch(starts, ends, **kw)

    monkeypatch.setattr(pybullet, "rayTestBatch", counting_batch)
    shapes = set()
    for index in range(5):  # box, cylinder, sphere, bottle, sauce bottle at scale 0.75
        shapes.add(recipe.trial(index, 0)[0].shape)
        cast.clear()
        bounded = simulate(recipe, 0, index)
        with_bound = sum(cast)
        with monkeypatch.context() as m:
            m.setattr(trial_module, "object_bound", lambda *args: None)
            cast.clear()
            unbounded = simulate(recipe, 0, index)
        _frames_equal(bounded, unbounded)
        assert with_bound <= sum(cast)
    assert len(shapes) == 5
    assert with_bound < sum(cast)


def test_the_ray_bound_keeps_every_segment_that_meets_the_shape():
    from recorders.pybullet_rig import quat
    from recorders.pybullet_rig.ray_bounds import RayBound

    rng = np.random.default_rng(3)
    half = np.array([0.02, 0.03, 0.05])
    box = RayBound(np.array([0.01, 0, 0]), np.eye(3), -half, half)
    sphere = RayBound(np.zeros(3), np.eye(3), -np.full(3, 0.03), np.full(3, 0.03), radius=0.03)
    cylinder = RayBound(
        np.zeros(3), np.eye(3), -np.array([0.02, 0.02, 0.05]), np.array([0.02, 0.02, 0.05]), radial=0.02
    )
    inside = {
        "box": lambda x: (np.abs(x - [0.01, 0, 0]) <= half).all(-1),
        "sphere": lambda x: np.linalg.norm(x, axis=-1) <= 0.03,
        "cylinder": lambda x: (np.linalg.norm(x[..., :2], axis=-1) <= 0.02) & (np.abs(x[..., 2]) <= 0.05),
    }
    base_pos, base_orn = np.array([0.3, -0.1, 0.2]), quat.from_axis_angle([1, 2, 3], 0.7)
    rot = quat.matrix(base_orn)
    for name, bound in (("box", box), ("sphere", sphere), ("cylinder", cylinder)):
        local_starts = rng.uniform(-0.07, 0.07, (4000, 3))
        local_ends = local_starts + rng.normal(0, 0.01, (4000, 3))
        t = np.linspace(0, 1, 200)[None, :, None]
        meets = inside[name](local_starts[:, None] + t * (local_ends - local_starts)[:, None]).any(1)
        world = [base_pos + x @ rot.T for x in (local_starts, local_ends)]
        mask = bound.candidates(*world, base_pos, base_orn)
        assert meets.any() and (~mask).any()
        assert mask[meets].all(), name  # conservative: no segment that meets the shape is dropped


def test_dataset_kinematics_put_the_pads_where_pybullet_has_them(client):
    """graspbench.sensing.kinematics (yourdfpy on the stored hand description) agrees with the simulation's pads."""
    from graspbench.sensing.kinematics import pad_transforms
    from recorders.pybullet_rig import quat

    hand = SimHand(pybullet, client, [0.1, -0.2, 0.3], quat.from_axis_angle([1, 1, 0], 0.8))
    hand.set_preshape(np.deg2rad([-50, 20, -30, 10, -70, 35, 45]))
    pybullet.stepSimulation(physicsClientId=client)
    wrist = hand.wrist_pose()
    to_world = np.eye(4)
    to_world[:3, :3], to_world[:3, 3] = quat.matrix(wrist[3:]), wrist[:3]
    predicted = to_world @ pad_transforms(hand.description, hand.joint_angles()[None])[0]
    for T, (origin, rot) in zip(predicted, hand.pad_frames()):
        np.testing.assert_allclose(T[:3, 3], origin, atol=5e-4)
        np.testing.assert_allclose(T[:3, :3], rot, atol=5e-3)


def test_the_ray_bound_drops_no_hit_with_an_offset_centre_of_mass(client):
    """Random rays at every rig shape, its centre of mass moved: each ray PyBullet hits is a candidate."""
    from dataclasses import replace

    from recorders.pybullet_rig.objects import create_body
    from recorders.pybullet_rig.ray_bounds import object_bound

    rng = np.random.default_rng(1)
    for name in THESIS_SIMULATED:
        spec = replace(thesis_object(name, scale=1.0), com_offset=(0.01, -0.015, 0.02))
        body = create_body(
            pybullet, client, spec, [0.05, 0.1, 0.2], list(pybullet.getQuaternionFromEuler([0.3, 0.5, 0.7]))
        )
        starts = rng.uniform(-0.15, 0.15, (3000, 3)) + [0.05, 0.1, 0.2]
        ends = starts + rng.normal(0, 0.03, (3000, 3))
        hit = np.array(
            [h[0] == body for h in pybullet.rayTestBatch(starts.tolist(), ends.tolist(), physicsClientId=client)]
        )
        mask = object_bound(pybullet, client, body).candidates(
            starts, ends, *pybullet.getBasePositionAndOrientation(body, physicsClientId=client)
        )
        assert hit.sum() > 20 and not (hit & ~mask).any(), name
        assert mask.sum() < len(mask) / 2, name  # and it does spare most of the rays
        pybullet.removeBody(body, physicsClientId=client)


def test_the_task_outcome_test_labels_hand_over_pouring_and_dishwashing():
    """sim-tasks: a side grasp on the bottle survives transport and both tilts; a top grasp blocks the top."""
    recipe = get_recipe("sim-tasks-v1")
    side = simulate(recipe, 0, 5)  # bottle, side grasp
    assert recipe.trial(5, 0)[1] == "side" and side.meta.label == "stable"
    assert side.meta.task_labels.tolist() == [1, 1, 1]
    top = simulate(recipe, 0, 10)  # bottle, top grasp: transported, but the hand covers the top
    assert recipe.trial(10, 0)[1] == "top" and top.meta.task_labels[0] == 1
    assert top.meta.task_labels[1:].tolist() == [0, 0]
    assert get_recipe("sim-hierarchy-v1").settings.outcome.kind == "staged"
    assert simulate(get_recipe("sim-hierarchy-v1"), 0, 1).meta.task_labels.tolist() == [-1, -1, -1]
