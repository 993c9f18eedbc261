"""The recipes of thesis chapters 3-5 on the real simulation: recipe files, planner, exploration, task labels."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import trimesh

from tests import NO_PYBULLET

pybullet = pytest.importorskip("pybullet", reason=NO_PYBULLET)

from scipy.spatial.transform import Rotation  # noqa: E402

from graspbench.errors import DatasetError  # noqa: E402
from graspbench.rigs import RecordRequest, record  # noqa: E402
from recorders.pybullet_rig import exploration  # noqa: E402
from recorders.pybullet_rig.config import PyBulletRigConfig  # noqa: E402
from recorders.pybullet_rig.objects import thesis_object  # noqa: E402
from recorders.pybullet_rig.planner import ORIENTATIONS, decompose, hypotheses, planned_grasps, surface_points  # noqa: E402
from recorders.pybullet_rig.recipes import RECIPE_DIR, get_recipe, read_recipe, shipped  # noqa: E402
from recorders.pybullet_rig.recorder import episode_count, quotas, select  # noqa: E402
from recorders.pybullet_rig.strategies import plan_grasp  # noqa: E402
from recorders.pybullet_rig.trial import OutcomeTest, TrialSettings, run_trial  # noqa: E402

PHYSICS_ONLY = TrialSettings(sense=False)


def test_every_shipped_recipe_reads_and_names_resolve_to_the_newest_version():
    recipes = shipped()
    assert {
        "sim-hierarchy-v1",
        "sim-hierarchy-v2",
        "sim-real-set-v1",
        "sim-planner-v1",
        "sim-pose-v1",
        "sim-tasks-v1",
        "sim-tasks-v2",
        "sim-hierarchy-v3",
    } <= set(recipes)
    assert get_recipe("sim-hierarchy").id == "sim-hierarchy-v4" and get_recipe("sim-tasks").version == 2
    for recipe in recipes.values():
        assert recipe.thesis_episodes and recipe.default_episodes <= recipe.thesis_episodes
        assert len({c[0] for c in recipe.combos}) >= 4  # the thesis' sets have four objects or more
    assert {c[2] for c in get_recipe("sim-hierarchy-v2").combos} == {"spherical", "box", "sphere", "side", "top"}


def test_a_copied_recipe_file_records_with_its_edits(tmp_path):
    copy = tmp_path / "mine.toml"
    text = (RECIPE_DIR / "sim-real-set-v1.toml").read_text()
    copy.write_text(text.replace('name = "sim-real-set"', 'name = "my-set"').replace("episodes = 180", "episodes = 4"))
    recipe = get_recipe(str(copy))
    assert (recipe.id, recipe.default_episodes, recipe.balance_by) == ("my-set-v1", 4, ("object",))
    copy.write_text("objets = []\n" + text)
    with pytest.raises(ValueError, match="mine.toml: unknown key 'objets'"):
        read_recipe(copy)
    copy.write_text(text.replace('strategies = ["side"]', 'strategies = ["sideways"]'))
    with pytest.raises(ValueError, match="mine.toml: unknown strategy 'sideways'"):
        read_recipe(copy)
    copy.write_text(text.replace('"pitcher"', '"jug"'))
    with pytest.raises(ValueError, match="mine.toml: unknown object 'jug'"):
        read_recipe(copy)
    with pytest.raises(DatasetError, match="nope.toml: no such recipe file"):
        record("pybullet", tmp_path / "x", recipe=str(tmp_path / "nope.toml"))
    assert not (tmp_path / "x").exists()


def test_balance_quotas_share_pairs_between_groups_and_select_fills_each():
    assert quotas([("a",), ("b",), ("c",)], 8) == {
        ("a",): {"stable": 2, "unstable": 2},
        ("b",): {"stable": 1, "unstable": 1},
        ("c",): {"stable": 1, "unstable": 1},
    }
    group = lambda i: ("ab"[i % 2],)  # noqa: E731
    done = dict(enumerate(["stable", "stable", "stable", "unstable", "unstable", "skip", "stable", "unstable"]))
    kept, prefix = select(done, 4, True, group, [("a",), ("b",)])
    assert prefix == 8 and kept == [0, 1, 3, 4]  # a (even): 0 stable, 4 unstable; b (odd): 1 stable, 3 unstable
    assert select({k: v for k, v in done.items() if k < 4}, 4, True, group, [("a",), ("b",)]) == (None, 4)


def test_box_decomposition_splits_where_it_saves_volume():
    body = trimesh.creation.box(extents=(0.06, 0.06, 0.15))
    handle = trimesh.creation.box(extents=(0.02, 0.02, 0.06))
    handle.apply_translation([0, 0, 0.105])
    points = np.vstack([body.sample(1000, seed=1), handle.sample(300, seed=2)])
    boxes = sorted(decompose(points), key=lambda b: b.volume)
    assert len(boxes) == 2  # the cut lands within a twentieth of the box of the join
    assert np.allclose(sorted(boxes[0].extents), [0.02, 0.02, 0.06], atol=0.005)
    assert np.allclose(sorted(boxes[1].extents), [0.06, 0.06, 0.15], atol=0.005)


def test_planner_hypotheses_cover_every_face_of_a_box_part_and_execute_to_contact(client):
    box = thesis_object("box")
    points = surface_points(box)
    (part,) = decompose(points)
    assert np.allclose(sorted(part.extents), sorted(box.params["extents"]), atol=1e-3)
    free = hypotheses([part], points, ORIENTATIONS["standing"], support_cos=1.1)  # no table: all six faces
    assert sorted({h.face for h in free}) == [0, 1, 2, 3, 4, 5]
    standing = hypotheses([part], points, ORIENTATIONS["standing"])
    assert len({h.face for h in standing}) == 5 and all(
        h.approach[2] < 0.7 for h in standing
    )  # not from under the table
    # The hand approaches each free face until contact, then closes on the box.
    _, table = planned_grasps(box, orientations=("standing",), offsets=(0.0,))
    by_face = {h.face: k for k, (_, h, _) in enumerate(table)}
    for face, k in sorted(by_face.items()):
        plan = plan_grasp(
            "planner",
            box,
            box.mesh().vertices,
            np.random.default_rng(k),
            trial_round=k,
            options={"orientations": ["standing"], "offsets_m": [0.0]},
        )
        result = run_trial(pybullet, client, box, plan, PHYSICS_ONLY, rng=np.random.default_rng(k), seed=k)
        assert result.contact, face
        normal = -table[k][1].approach
        palm = np.asarray(plan.wrist_position) + plan.approach * 0.04  # the palm surface (PALM_TOP)
        assert -0.01 < (palm - table[k][1].face_centre) @ normal  # stopped in front of the face, not through it


def test_planner_offsets_move_the_hand_back_along_the_approach(client):
    obj = thesis_object("salt_bottle")
    ends = []
    for offset in (0.0, 0.03):
        plan = plan_grasp(
            "planner",
            obj,
            obj.mesh().vertices,
            np.random.default_rng(0),
            trial_round=0,
            options={"orientations": ["standing"], "offsets_m": [offset], "noise_m": [0.0, 0.0]},
        )
        result = run_trial(
            pybullet,
            client,
            obj,
            plan,
            TrialSettings(outcome=OutcomeTest(kind="lift")),
            rng=np.random.default_rng(0),
            seed=0,
        )
        ends.append(result.frames[0]["wrist_pose"][:3] @ plan.approach)
    assert ends[0] - ends[1] == pytest.approx(0.03, abs=0.004)


def test_exploration_samples_concentrate_as_the_bandwidths_say():
    obj = thesis_object("oval_bottle")
    g_i = exploration.initial_grasp(obj, obj.mesh().vertices)
    rng = np.random.default_rng(0)
    spread = {}
    for sigma, kappa in ((0.01, 500.0), (0.02, 2000.0)):
        samples = [exploration.sample_grasp(g_i, rng, sigma_p_m=sigma, kappa=kappa) for _ in range(2000)]
        positions = np.array([s[0] for s in samples])
        assert np.allclose(positions.mean(axis=0), g_i.position, atol=3 * sigma / np.sqrt(2000) * 2)
        assert np.std(positions - g_i.position, axis=0) == pytest.approx([sigma] * 3, rel=0.08)
        rel = Rotation.from_quat([s[1] for s in samples]) * Rotation.from_quat(g_i.quaternion).inv()
        spread[kappa] = np.std(rel.as_rotvec(), axis=0)  # about 2 / sqrt(kappa) rad per axis
        assert spread[kappa] == pytest.approx([2 / np.sqrt(kappa)] * 3, rel=0.1)
    assert np.all(spread[500.0] / spread[2000.0] == pytest.approx(2.0, rel=0.15))


def test_explored_grasps_come_from_above_a_lying_object_and_are_lifted_5cm(client):
    obj = thesis_object("box")
    recipe = get_recipe("sim-pose-v1")
    options = {**recipe.options["explore"], "lying_fraction": 1.0}
    plan = plan_grasp("explore", obj, obj.mesh().vertices, np.random.default_rng(3), options=options)
    assert plan.approach[2] < -0.9  # lying: the initial grasp points down onto the object
    assert Rotation.from_quat(plan.object_orientation).apply([0, 0, 1])[2] == pytest.approx(0, abs=1e-9)
    result = run_trial(pybullet, client, obj, plan, recipe.settings, rng=np.random.default_rng(3), seed=3)
    assert result.contact and result.meta.stage in ("reached", "lifted")
    assert result.meta.label == ("stable" if result.meta.stage == "lifted" else "unstable")


def _mug_trial(client, strategy: str):
    mug = thesis_object("mug")
    rng = np.random.default_rng([7, 0])
    plan = plan_grasp(strategy, mug, mug.mesh().vertices, rng, gap_range=(0.0, 0.02), lateral_m=0.0)
    settings = TrialSettings(outcome=OutcomeTest(kind="tasks"), sense=False)
    return run_trial(pybullet, client, mug, plan, settings, rng=rng, seed=0)


def test_a_mug_held_from_the_side_affords_pouring_and_one_covered_from_above_does_not(client):
    side = _mug_trial(client, "side")
    top = _mug_trial(client, "top")
    # Both grasps hold through the 90 (and 180) degree rotation ...
    assert side.meta.stage == top.meta.stage == "rotated"
    handover, pour, dishwash = side.meta.task_labels
    assert pour == 1 and dishwash == 1
    # ... but the hand over the opening blocks pouring and dishwashing.
    assert top.meta.task_labels.tolist() == [1, 0, 0]


def test_dishwashing_is_for_mugs_and_hand_over_needs_free_height():
    from recorders.pybullet_rig.trial import task_labels

    plan = plan_grasp(
        "side", thesis_object("bottle"), thesis_object("bottle").mesh().vertices, np.random.default_rng(0)
    )
    held = {"Tr": True, "R90": True, "R180": True}
    test = get_recipe("sim-tasks-v2").settings.outcome
    assert task_labels(held, plan, "bottle", test, free_height=0.1).tolist() == [1, 1, 0]
    assert task_labels(held, plan, "cup", test, free_height=0.1).tolist() == [1, 1, 1]
    assert task_labels(held, plan, "cup", test, free_height=0.01).tolist() == [0, 1, 1]


def test_a_per_object_balanced_recording_shows_its_balance_in_info(tmp_path, capsys):
    from graspbench.cli.main import main

    out = tmp_path / "pose"
    record("pybullet", out, episodes=8, seed=2, progress=False, recipe="sim-pose-v1", workers=2)
    assert main(["info", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["labels_by_object"] == {
        f"{o}@1.00": {"stable": 1, "unstable": 1} for o in ("box", "cylindrical_bottle", "oval_bottle", "spray_bottle")
    }
    assert summary["labels_by_strategy"] == {"explore": {"stable": 4, "unstable": 4}}
    assert main(["validate", str(out)]) == 0
    from graspbench.data import lift_poses

    assert lift_poses.read(out).index.tolist() == list(range(8))
    assert main(["info", str(out)]) == 0
    assert "box@1.00 2 (1/1)" in capsys.readouterr().out
    shutil.rmtree(out)


def test_every_recipe_has_a_catalogue_entry_that_regenerates_it_at_its_default_size():
    from graspbench.hub.catalogue import SHIPPED

    by_recipe = {e.recipe["recipe"]: e for e in SHIPPED if e.recipe.get("rig") == "pybullet"}
    for rid, recipe in shipped().items():
        assert by_recipe[rid].id == rid and by_recipe[rid].recipe["episodes"] == recipe.default_episodes


def test_lift_poses_are_kept_before_and_after_the_lift(client):
    from graspbench.data import lift_poses

    obj = thesis_object("cylindrical_bottle")
    recipe = get_recipe("sim-pose-v1")
    plan = plan_grasp("explore", obj, obj.mesh().vertices, np.random.default_rng(0), options=recipe.options["explore"])
    result = run_trial(pybullet, client, obj, plan, recipe.settings, rng=np.random.default_rng(0), seed=0)
    poses = result.lift_poses
    assert set(poses) == set(lift_poses.COLUMNS)
    assert poses["wrist_after"][2] - poses["wrist_before"][2] == pytest.approx(0.05, abs=0.003)  # the 5 cm lift
    if result.meta.stage == "lifted":  # held: the object went up with the hand, within the tracker's noise
        assert poses["object_after"][2] - poses["object_before"][2] == pytest.approx(0.05, abs=0.012)


def test_thesis_size_is_one_flag_away():
    recipe = get_recipe("sim-pose-v1")
    thesis = PyBulletRigConfig(thesis_size=True)
    assert episode_count(recipe, RecordRequest(out=None), PyBulletRigConfig()) == 160
    assert episode_count(recipe, RecordRequest(out=None), thesis) == 584
    assert episode_count(recipe, RecordRequest(out=None, episodes=10), thesis) == 10


@pytest.mark.slow
def test_the_v1_recipe_file_still_records_the_reference_sim_hierarchy_bytes(tmp_path):
    """sim-hierarchy-v1 must not move when recipes or strategies change: about 4 min. The bytes are the
    reference's of graspbench/hub/references.json, in the locked environment ./dev installs; where the
    environment is another, the content digest (values, not encoding) must still agree."""
    from graspbench.data.fingerprint import content_digest, fingerprint
    from graspbench.hub.download import reference_of, regeneration_difference

    out = tmp_path / "sim-hierarchy-v1"
    record("pybullet", out, seed=0, progress=False, recipe="sim-hierarchy-v1", workers=2)
    ref = reference_of("sim-hierarchy-v1")
    assert content_digest(out) == ref["content"], regeneration_difference("sim-hierarchy-v1", out)
    assert fingerprint(out) == ref["fingerprint"], regeneration_difference("sim-hierarchy-v1", out)
