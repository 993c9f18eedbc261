"""The sensor-shift track: stored contacts, re-rendering through sensor presets, and the harness tasks."""

from __future__ import annotations

import pickle
from dataclasses import replace

import numpy as np
import pytest

from tests import NO_PYBULLET

pybullet = pytest.importorskip("pybullet", reason=NO_PYBULLET)

import graspbench  # noqa: E402
from graspbench.data import contacts, schema  # noqa: E402
from graspbench.errors import DatasetError  # noqa: E402
from graspbench.harness.evaluate import evaluate  # noqa: E402
from graspbench.harness.tasks import TASKS, Task  # noqa: E402
from graspbench.rigs import record  # noqa: E402
from graspbench.sensing.rerender import recorded_model, with_sensor  # noqa: E402
from graspbench.sensing.sensors import PRESETS, preset_pads, render_episode  # noqa: E402
from graspbench.sensing.tactile_model import TactileModel  # noqa: E402
from recorders.pybullet_rig.sim_hand import SimHand  # noqa: E402
from recorders.pybullet_rig.trial import OBJECT_GROUP  # noqa: E402


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """24 balanced episodes of the real rig, written with their contacts."""
    out = tmp_path_factory.mktemp("shift") / "rig-24"
    record("pybullet", out, episodes=24, seed=4, progress=False, recipe="sim-hierarchy-v1", workers=2)
    return graspbench.load(out)


def _tactile(view):
    return {p: s.values for p, s in view.tactile(final=False).items()}


def test_rendering_with_the_recordings_own_sensor_reproduces_every_stored_frame(recorded):
    assert recorded_model(recorded.root) == TactileModel()
    stored, again = _tactile(recorded), _tactile(with_sensor(recorded, "thesis"))
    assert sum(int((v > 1.0).sum()) for v in stored.values()) > 1000  # the episodes do touch
    for pad in stored:  # noise included: each frame's generator state was stored
        np.testing.assert_array_equal(again[pad], stored[pad])


@pytest.mark.smoke  # the room's test in the second environment's run (tests/conftest.py)
def test_a_finer_or_coarser_pitch_keeps_the_total_force_within_one_percent():
    """An 8 mm block pressed on the middle of a pad (real contacts): each sensor reads the same force."""
    c = pybullet.connect(pybullet.DIRECT)
    try:
        hand = SimHand(pybullet, c, [0, 0, 0], [0, 0, 0, 1])
        hand.set_preshape(np.zeros(7))
        hand.hold_open()
        for _ in range(100):  # let the free-floating base settle on its constraint first
            pybullet.stepSimulation(physicsClientId=c)
        k = hand.description.pad_names.index("finger2_proximal")
        origin, rot = hand.pad_frames()[k]
        col = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.004] * 3, physicsClientId=c)
        # its face 0.2 mm into the skin; the held fingers push back
        block = pybullet.createMultiBody(0, col, basePosition=(origin + rot[:, 2] * 0.0038).tolist(), physicsClientId=c)
        pybullet.setCollisionFilterGroupMask(block, -1, OBJECT_GROUP, 0xFFFF, physicsClientId=c)
        for _ in range(20):
            pybullet.stepSimulation(physicsClientId=c)
        felt = []
        hand.sense(block, TactileModel(noise_kpa=0.0), None, object_mask=OBJECT_GROUP, felt=felt)
    finally:
        pybullet.disconnect(c)
    pads = hand.description.pads
    exact = replace(TactileModel(), noise_kpa=0.0, saturation_kpa=1e6, bits=24)  # no clipping, fine quantisation
    totals = {}
    for name in ("thesis", "fine", "coarse", "misaligned"):
        preset = replace(PRESETS[name], model=exact)
        image = render_episode(felt, pads, preset)[k][0]
        totals[name] = float(image.sum()) * preset_pads(preset, pads)[k].pitch_m ** 2 * 1000  # kPa x m^2 -> N
    force = felt[0].forces[k]
    assert force > 0.5
    for name, total in totals.items():
        assert total == pytest.approx(force, rel=0.01), (name, totals, force)
    assert render_episode(felt, pads, PRESETS["fine"])[k].shape == (1, 19, 8)


def test_presets_change_the_frames_as_they_say(recorded):
    thesis = _tactile(with_sensor(recorded, "thesis"))
    dead = _tactile(with_sensor(recorded, "dead"))
    flat_t = np.concatenate([v.reshape(len(v), -1) for v in thesis.values()], axis=1)
    flat_d = np.concatenate([v.reshape(len(v), -1) for v in dead.values()], axis=1)
    never = (flat_d == 0).all(axis=0)
    assert never.sum() == round(0.05 * flat_d.shape[1])  # 5% of the texels, dead in every frame
    np.testing.assert_array_equal(flat_d[:, ~never], flat_t[:, ~never])  # the others read as before
    coarse = with_sensor(recorded, "coarse")
    assert coarse.hand.pad("finger1_proximal").shape == (10, 4) and coarse.tactile()["finger1_proximal"].shape == (
        24,
        10,
        4,
    )
    soft = _tactile(with_sensor(recorded, "soft"))
    pressed = lambda images: sum(int((v > 1.0).sum()) for v in images.values())  # noqa: E731
    assert pressed(soft) > 1.2 * pressed(thesis)  # a thicker skin with a wider response presses more texels
    noisy = _tactile(with_sensor(recorded, "noisy"))
    pressed_t = (flat_t > 5) & (flat_t < 240)
    shift = np.concatenate([v.reshape(len(v), -1) for v in noisy.values()], axis=1)[pressed_t] - flat_t[pressed_t]
    # the same normal draws scaled from 0.3 to 2 kPa, then 8-bit steps of ~1 kPa: sd ~ sqrt(1.7^2 + 1/12)
    assert 1.4 < shift.std() < 2.2 and abs(shift.mean()) < 0.3


def test_randomised_sensors_differ_per_episode_and_render_the_same_twice(recorded):
    a = _tactile(with_sensor(recorded, "thesis", randomise=True, seed=3))
    b = _tactile(with_sensor(recorded, "thesis", randomise=True, seed=3))
    thesis = _tactile(with_sensor(recorded, "thesis"))
    for pad in a:
        np.testing.assert_array_equal(a[pad], b[pad])
    assert any(not np.array_equal(a[p], thesis[p]) for p in a)


def test_a_rendered_view_travels_to_workers_as_its_recipe(recorded):
    view = with_sensor(recorded, "fine")[[1, 3, 5]]
    blob = pickle.dumps(view)
    assert len(blob) < 20_000  # the dataset path and the preset, not the rendered columns
    back = pickle.loads(blob)
    np.testing.assert_array_equal(
        back.final_frame(schema.tactile_key("finger2_distal")), view.final_frame(schema.tactile_key("finger2_distal"))
    )


def test_every_sensor_shift_task_draws_the_same_splits(recorded):
    shift = [t for t in TASKS.values() if t.name.startswith("sim-sensor-shift-") and not t.deprecated]
    assert len(shift) == len(PRESETS) + 1
    digests = {t.draw(t.select(recorded)).digest() for t in shift}
    assert len(digests) == 1


def test_the_harness_fits_on_one_sensor_and_scores_every_other(recorded, tmp_path):
    from baselines.svm import SVMStability

    base = TASKS["graspbench/sim-sensor-shift-coarse-v2"]
    task = replace(base, name="shift-test", protocol={**base.protocol.to_dict(), "repeats": 1, "outer": 3, "inner": 2})
    record = evaluate(SVMStability(), task, recorded, repeats=1, split_store=tmp_path / "splits")
    assert all(u["status"] == "ok" for u in record["units"]), [u["message"] for u in record["units"]]
    want = {f"sensor_{p}" for p in PRESETS if p != "coarse"}
    assert set(record["variant_summary"]) == want
    for name in want:
        assert 0.0 <= record["variant_summary"][name][""]["accuracy"]["mean"] <= 1.0


def test_a_dataset_without_contacts_is_refused_naming_the_file(synthetic_root):
    with pytest.raises(DatasetError, match="contacts/sensor.json: missing"):
        with_sensor(graspbench.load(synthetic_root), "fine")
    task = Task("shift-nocontacts", 1, "x", protocol={"kind": "kfold", "folds": 2}, sensor_shift={"train": "fine"})
    from baselines.svm import SVMStability

    with pytest.raises(DatasetError, match="sensor.json"):
        evaluate(SVMStability(), task, graspbench.load(synthetic_root))


def test_validate_names_a_missing_or_truncated_contacts_file(recorded, tmp_path):
    import shutil

    from graspbench.data.validate import validate

    copy = tmp_path / "copy"
    shutil.copytree(recorded.root, copy)
    assert validate(copy) == []
    contacts.episode_path(copy, 3).unlink()
    assert [str(p) for p in validate(copy)] == [
        "contacts/episode_000003.npz: missing; episode 3 has no stored contacts"
    ]
    contacts.episode_path(copy, 3).write_bytes(b"not an npz")
    assert "contacts/episode_000003.npz: unreadable contacts of episode 3" in str(validate(copy)[0])
