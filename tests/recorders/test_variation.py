"""v4's per-trial physics: every parameter drawn as the recipe declares, applied to the object, the
torques and the placement, and independent of the plan and the sensor noise of the same trial."""

import dataclasses
import importlib.util

import numpy as np
import pytest
from scipy import stats

from recorders.pybullet_rig.objects import thesis_object
from recorders.pybullet_rig.recipes import get_recipe, parse_recipe
from recorders.pybullet_rig.variation import TrialPhysics, Variation
from tests import NO_PYBULLET

# The draws need numpy only and run in both environments; a trial needs pybullet (Python 3.11 only).
needs_pybullet = pytest.mark.skipif(importlib.util.find_spec("pybullet") is None, reason=NO_PYBULLET)

V4 = get_recipe("sim-hierarchy-v4")
DRAWS = [V4.variation.sample(seed) for seed in range(3000)]


def column(name):
    return np.array([getattr(d, name) for d in DRAWS])


@pytest.mark.parametrize("name", ["grip", "friction", "mass"])
def test_each_factor_is_uniform_on_the_declared_range(name):
    lo, hi = getattr(V4.variation, name)
    x = column(name)
    assert lo <= x.min() and x.max() <= hi
    assert stats.kstest(x, stats.uniform(lo, hi - lo).cdf).pvalue > 1e-3
    # the check can fail: the same draws are not uniform on a range a tenth narrower
    assert stats.kstest(x, stats.uniform(lo, (hi - lo) * 0.9).cdf).pvalue < 1e-6


def test_the_placement_is_normal_with_the_declared_spread_and_the_yaw_uniform():
    v = V4.variation
    offsets = np.array([d.offset_m for d in DRAWS])
    for axis in (0, 1):
        assert stats.kstest(offsets[:, axis], stats.norm(0, v.place_m).cdf).pvalue > 1e-3
        assert stats.kstest(offsets[:, axis], stats.norm(0, 1.3 * v.place_m).cdf).pvalue < 1e-6
    assert stats.kstest(column("yaw_deg"), stats.uniform(-v.yaw_deg, 2 * v.yaw_deg).cdf).pvalue > 1e-3
    assert stats.kstest(column("tilt_deg"), stats.norm(0, v.tilt_deg).cdf).pvalue > 1e-3


def test_the_centre_of_mass_drops_as_the_fill_falls():
    v = V4.variation
    fill = (column("mass") - v.mass[0]) / (v.mass[1] - v.mass[0])
    np.testing.assert_allclose(column("com_drop"), v.com_drop * (1 - fill))
    bottle = thesis_object("bottle")
    light = TrialPhysics(mass=0.5, com_drop=0.2).object(bottle)
    height = np.ptp(bottle.mesh().vertices[:, 2])
    assert light.mass == pytest.approx(bottle.mass * 0.5)
    assert light.com_offset[2] == pytest.approx(-0.2 * height)


def test_a_draw_applies_to_torques_friction_and_placement():
    d = TrialPhysics(grip=0.5, friction=0.8, yaw_deg=90.0, offset_m=(0.01, -0.02))
    assert d.torques((2.1, 1.4)) == (1.05, 0.7)
    assert d.object(thesis_object("box")).friction == pytest.approx(thesis_object("box").friction * 0.8)
    position, orientation = d.placement((0.0, 0.0, 0.0, 1.0))
    np.testing.assert_allclose(position, [0.01, -0.02, 0.0])
    np.testing.assert_allclose(orientation, [0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)], atol=1e-12)


def test_the_drive_delivers_its_fraction_of_the_commanded_torque_and_leaves_the_other_draws_alone():
    wide = dataclasses.replace(V4.variation, transmission=(0.6, 1.0))
    drawn = [wide.sample(seed) for seed in range(3000)]
    x = np.array([d.transmission for d in drawn])
    assert stats.kstest(x, stats.uniform(0.6, 0.4).cdf).pvalue > 1e-3
    assert stats.kstest(x, stats.uniform(0.6, 0.36).cdf).pvalue < 1e-6  # the check can fail
    # drawn after every other quantity: a recipe that adds it keeps each trial's other physics, the
    # values v4 drew before the field existed (recorded at b860ada)
    assert [dataclasses.replace(d, transmission=1.0) for d in drawn] == DRAWS
    before = TrialPhysics(
        grip=0.5903466902145469,
        friction=0.7933109821505935,
        mass=0.42655116630446377,
        com_drop=0.19557480561592272,
        offset_m=(0.006061602957676352, -0.0010548878921134977),
        yaw_deg=13.238783707019003,
        tilt_deg=-4.594291584822726,
        tilt_axis_rad=3.4023743025208395,
    )
    assert dataclasses.replace(wide.sample(0, "bottle"), transmission=1.0) == before == V4.variation.sample(0, "bottle")
    assert {d.transmission for d in DRAWS} == {1.0}  # the shipped v4 recipe does not vary it
    d = TrialPhysics(grip=0.5, transmission=0.8)
    commanded = d.torques((2.0, 1.0))
    assert commanded == (1.0, 0.5) and d.delivered(commanded) == pytest.approx((0.8, 0.4))


def test_a_recipe_without_variation_draws_nothing_and_bad_tables_are_refused():
    assert get_recipe("sim-hierarchy-v3").variation is None
    spec = {"name": "x", "version": 1, "objects": ["box"], "strategies": ["spherical"], "episodes": 2}
    with pytest.raises(ValueError, match=r"\[variation\] has no key 'weight'"):
        parse_recipe({**spec, "variation": {"weight": [1, 2]}})
    with pytest.raises(ValueError, match=r"grip = \[1.0, 0.5\]"):
        parse_recipe({**spec, "variation": {"grip": [1.0, 0.5]}})
    with pytest.raises(ValueError, match=r"\[tactile\] tactile pressure 'elastic'"):
        parse_recipe({**spec, "tactile": {"pressure": "elastic"}})
    assert Variation().sample(0) == TrialPhysics(
        tilt_axis_rad=Variation().sample(0).tilt_axis_rad
    )  # the neutral table varies nothing


@needs_pybullet
def test_a_v4_trial_is_sensed_under_load_on_its_own_physics_with_the_plan_of_its_index():
    from recorders.pybullet_rig.recorder import simulate

    index = 5
    result = simulate(V4, 0, index)
    drawn = V4.variation.sample(1_000_003 * 0 + index)
    assert result.physics == drawn.to_dict()
    phases = [f["phase"] for f in result.load_frames]
    assert phases and set(phases) == {"hang", "lift"} and phases.index("lift") > phases.index("hang")
    assert len(result.load_felt) == len(result.load_frames)
    assert len(result.felt) == len(result.frames)
    assert 0 < result.spinning_friction < 0.02
    # the plan comes from the trial's own generator, untouched by the variation
    plain = dataclasses.replace(V4, variation=None)
    assert np.allclose(simulate(plain, 0, index).meta.approach, result.meta.approach)


@pytest.fixture(scope="module")
def v4_tiny(tmp_path_factory):
    """Four unselected trials of sim-hierarchy-v4 recorded through the recorder (a few seconds)."""
    from graspbench.rigs import record

    out = tmp_path_factory.mktemp("v4") / "v4-tiny"
    return record("pybullet", out, episodes=4, seed=0, progress=False, recipe="sim-hierarchy-v4", balanced=False)


@needs_pybullet
def test_a_v4_recording_stores_the_set_point_the_load_frames_and_the_physics(v4_tiny):
    import graspbench
    from graspbench.cli.info import saturation
    from graspbench.data import under_load
    from graspbench.data.contacts import recorded_sensor
    from graspbench.data.validate import validate
    from graspbench.sensing.tactile_model import TactileModel

    ds = graspbench.load(v4_tiny)
    assert list(validate(v4_tiny)) == []
    assert ds.optional_fields == ("grip_torque",)
    physics = under_load.read_physics(v4_tiny)
    rated = np.array(V4.settings.torques)
    np.testing.assert_allclose(ds.episode_field("grip_torque"), rated * physics["grip"].to_numpy()[:, None], rtol=1e-6)
    frames = under_load.read(v4_tiny)
    assert set(frames["phase"]) == {"hang", "lift"} and set(frames["episode_index"]) == set(ds.episode_index.tolist())
    hang = under_load.last_frames(v4_tiny, ds.hand, "hang")
    assert hang[0]["tactile"][ds.hand.pads[0].name].shape == ds.hand.pads[0].shape
    assert TactileModel.from_params(recorded_sensor(v4_tiny)).pressure == "foundation"
    sat = saturation(ds)
    assert 0 <= sat["saturated"] <= sat["touched"] and sat["touched"] > 0
    # lerobot's own reader takes the new field
    assert "episode.grip_torque" in ds.lerobot.features


@needs_pybullet
def test_the_joints_floor_reads_the_set_point_where_a_recording_has_it(v4_tiny, mixed):
    import graspbench
    from baselines.floors import JointsFloor
    from graspbench.errors import DatasetError

    v4 = graspbench.load(v4_tiny).restrict({"joints"})
    assert JointsFloor()._features(v4).shape == (4, 7 + 6)
    old = mixed.restrict({"joints"})
    assert JointsFloor()._features(old).shape == (len(old), 7)
    with pytest.raises(DatasetError, match="recorded without episode field 'grip_torque'"):
        old.episode_field("grip_torque")
    with pytest.raises(Exception, match="joints"):  # the set point is joints, not a way round the modalities
        graspbench.load(v4_tiny).restrict({"grasp"}).episode_field("grip_torque")


def test_the_mechanisms_tool_switches_one_mechanism_at_a_time():
    from recorders.pybullet_rig.mechanisms import variant_recipe

    assert variant_recipe(V4, "full") is V4
    assert variant_recipe(V4, "fixed-grip").variation.grip == (0.5, 0.5)
    assert variant_recipe(V4, "fixed-object").variation.friction == (1.0, 1.0)
    assert variant_recipe(V4, "none").variation is None
    candidate = variant_recipe(V4, "transmission").variation
    assert (
        candidate.transmission == (0.6, 1.0) and dataclasses.replace(candidate, transmission=(1.0, 1.0)) == V4.variation
    )
    with pytest.raises(ValueError, match="known: full, fixed-grip, fixed-object, none, transmission"):
        variant_recipe(V4, "geometric")


@needs_pybullet
def test_a_trial_runs_on_the_delivered_torques_and_its_episode_stores_the_commanded_ones(monkeypatch):
    from recorders.pybullet_rig import recorder, trial

    weak = dataclasses.replace(V4, variation=dataclasses.replace(V4.variation, transmission=(0.6, 0.6)))
    applied = []
    real = trial.run_trial  # simulate imports it from the trial module when it runs

    def spy(*args, **kwargs):
        applied.append(args[4].torques)  # run_trial(p, client, obj, plan, settings, ...)
        return real(*args, **kwargs)

    monkeypatch.setattr(trial, "run_trial", spy)
    result = recorder.simulate(weak, 0, 5)
    commanded = weak.variation.sample(5, weak.combos[5 % len(weak.combos)][0]).torques(V4.settings.torques)
    np.testing.assert_allclose(result.meta.grip_torque, commanded, rtol=1e-6)
    np.testing.assert_allclose(applied[0], np.multiply(commanded, 0.6), rtol=1e-12)
