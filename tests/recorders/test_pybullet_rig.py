"""The PyBullet rig on the real simulation: hand description, tactile patches, labelled trials."""

from __future__ import annotations

import numpy as np
import pytest

pybullet = pytest.importorskip("pybullet")

from graspbench.hand import sdh_hand  # noqa: E402
from recorders.pybullet_rig.objects import THESIS_REAL_SHAPES, THESIS_SIMULATED, thesis_object  # noqa: E402
from recorders.pybullet_rig.recipes import get_recipe  # noqa: E402
from recorders.pybullet_rig.recorder import simulate  # noqa: E402
from recorders.pybullet_rig.sim_hand import ASSET, SimHand, hand_description  # noqa: E402
from recorders.pybullet_rig.strategies import PALM_TOP, GraspPlan, _quat_from_matrix, palm_frame, support  # noqa: E402
from recorders.pybullet_rig.tactile import TactileModel  # noqa: E402
from recorders.pybullet_rig.trial import OBJECT_GROUP, TrialSettings, run_trial  # noqa: E402

OPEN = np.deg2rad([-80, 0, -80, 0, -80, 0, 0])


@pytest.fixture
def client():
    c = pybullet.connect(pybullet.DIRECT)
    yield c
    pybullet.disconnect(c)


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
    contacts = [c for c in p.getContactPoints(hand.id, slab, physicsClientId=client) if c[3] == hand.links["finger2_proximal"]]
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
    result = run_trial(pybullet, client, obj, _side_plan(obj, 0.005), TrialSettings(), rng=np.random.default_rng(0), seed=0)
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
    result = run_trial(pybullet, client, box, plan, TrialSettings(), rng=np.random.default_rng(0), seed=0,
                       object_orientation=lying)
    assert result.contact and result.meta.label == "unstable"


def test_the_same_seed_gives_identical_episodes():
    recipe = get_recipe("sim-hierarchy")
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
    result = simulate(get_recipe("sim-hierarchy"), 0, 1)
    assert result.meta.quality.shape == (3,) and np.isfinite(result.meta.quality).all()
    assert isinstance(result.analytic_stable, bool)


def test_rendering_all_pads_at_once_equals_rendering_each():
    hand = hand_description()
    model = TactileModel(noise_kpa=0.0)
    rng = np.random.default_rng(0)
    forces = [rng.uniform(0, 0.5, pad.shape) * (rng.uniform() < 0.5) for pad in hand.pads]
    together = model.render_all(hand.pads, forces, None)
    for pad, f, image in zip(hand.pads, forces, together):
        np.testing.assert_array_equal(image, model.render(pad, f, None))
        assert image.max() <= pad.range_kpa
