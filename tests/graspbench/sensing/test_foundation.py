"""The foundation pressure model (v4): each pad's force conserved, its centre of pressure the engine's,
a patch that grows with the force, and the old model still what old recordings load."""

import numpy as np
import pytest

from graspbench.data.hand import sdh_hand
from graspbench.sensing.tactile_model import (
    TactileModel,
    foundation_load,
    pad_load,
    proximity,
    texel_grid,
)

PAD = sdh_hand().pads[0]
MODEL = TactileModel(pressure="foundation", noise_kpa=0.0)
GRID = texel_grid(PAD)[..., :2]


def centre_of(load: np.ndarray) -> np.ndarray:
    return (load[..., None] * GRID).sum((0, 1)) / load.sum()


def sphere_proximity(centre, radius: float, depth: float = 0.5) -> np.ndarray:
    """A sphere ``depth`` skin thicknesses inside the undeformed skin at ``centre`` (a rigid engine
    lets the object sink into the skin's outline; how far is what the force then decides)."""
    r2 = ((GRID - np.asarray(centre)) ** 2).sum(-1)
    gap = np.where(r2 < radius**2, radius - np.sqrt(np.maximum(radius**2 - r2, 0.0)), np.nan)
    return proximity(gap + (1 - depth) * MODEL.skin_m, MODEL.skin_m)


@pytest.mark.parametrize("force", [0.5, 3.0, 15.0, 40.0])
def test_a_point_load_on_a_curved_object_keeps_its_force_and_centre(force):
    at = (0.0012, 0.0041)  # between texel centres
    load = foundation_load(PAD, force, sphere_proximity(at, 0.02), [(*at, force)], MODEL)
    assert load.sum() == pytest.approx(force, rel=1e-12)
    assert (load >= 0).all()
    # within a tenth of the 3.4 mm pitch once a few texels carry it; a light touch on one or two
    # texels cannot put its centre between them more finely than the penalty on tilts allows
    tolerance = 0.5e-3 if force < 1 else 0.1e-3
    assert np.abs(centre_of(load) - at).max() < tolerance


def test_the_patch_grows_with_the_force_and_the_peak_less_than_in_proportion():
    prox = sphere_proximity((0.0, 0.0), 0.02)
    loads = [foundation_load(PAD, f, prox, [(0.0, 0.0, f)], MODEL) for f in (1.0, 4.0, 16.0, 64.0)]
    patches = [int((L > 1e-9).sum()) for L in loads]
    peaks = [L.max() for L in loads]
    assert patches == sorted(patches) and patches[-1] > patches[0]
    # four texels round the centre carry it alone up to about 17 N (the next ring is 0.6 mm further
    # from a 2 cm sphere); past that the patch spreads, and 64 times the force is not 64 times the peak
    assert peaks[-1] / peaks[0] < 64 * 0.75


def test_the_geometric_share_does_not_grow_the_patch():
    # the v1-v3 model: the same texels at every force, the force only scales them (why v4 replaces it)
    indent = np.clip(sphere_proximity((0.0, 0.0), 0.02), 0, None)
    patches = {int((pad_load(PAD, f, indent, []) > 0).sum()) for f in (1.0, 64.0)}
    assert len(patches) == 1


def test_a_flat_face_matches_an_off_centre_centre_of_pressure():
    at = (0.003, -0.009)
    load = foundation_load(PAD, 12.0, np.zeros(PAD.shape), [(*at, 12.0)], MODEL)
    assert load.sum() == pytest.approx(12.0)
    assert np.abs(centre_of(load) - at).max() < 1e-5
    assert (load > 0).sum() > PAD.size // 2  # a flat face presses on most of the pad, tilted


def test_several_contact_points_give_their_force_weighted_centre():
    points = [(0.004, 0.01, 3.0), (-0.004, -0.01, 1.0)]
    load = foundation_load(PAD, 4.0, np.zeros(PAD.shape), points, MODEL)
    assert np.abs(centre_of(load) - [0.002, 0.005]).max() < 1e-5


def test_a_centre_out_of_reach_stays_finite_and_keeps_the_force():
    prox = np.full(PAD.shape, proximity(np.array([np.nan]), MODEL.skin_m)[0])
    prox[:3, :] = 0.0  # the object reaches the first three rows only
    load = foundation_load(PAD, 5.0, prox, [(0.0, 0.02, 5.0)], MODEL)  # its contact far down the pad
    assert np.isfinite(load).all() and load.sum() == pytest.approx(5.0)
    assert load[3:].sum() == 0.0
    assert centre_of(load)[1] == pytest.approx(GRID[2, 0, 1], abs=1e-3)  # as far towards it as the patch allows


def test_an_object_seen_only_beyond_the_skin_puts_each_contact_on_its_nearest_texel():
    # the rays see the object 2.5 mm beyond the skin at row 0 only while the engine's contact is at
    # row 11: compressing row 0 would take more than the skin's thickness, so the contact stays put
    prox = np.full(PAD.shape, proximity(np.array([np.nan]), MODEL.skin_m)[0])
    prox[0, :] = -0.0025
    load = foundation_load(PAD, 3.0, prox, [(GRID[11, 3, 0], GRID[11, 3, 1], 3.0)], MODEL)
    assert load[11, 3] == pytest.approx(3.0) and load.sum() == pytest.approx(3.0)


def test_nothing_within_reach_puts_each_contact_on_its_nearest_texel():
    prox = np.full(PAD.shape, proximity(np.array([np.nan]), MODEL.skin_m)[0])
    load = foundation_load(PAD, 2.0, prox, [(GRID[5, 2, 0], GRID[5, 2, 1], 2.0)], MODEL)
    assert load[5, 2] == pytest.approx(2.0) and load.sum() == pytest.approx(2.0)


def test_the_rendered_image_integrates_to_the_force():
    model = TactileModel(pressure="foundation", noise_kpa=0.0, bits=16)
    load = foundation_load(PAD, 2.0, sphere_proximity((0.0, 0.0), 0.03), [(0.0, 0.0, 2.0)], model)
    image = model.render_all([PAD], [load], None)[0]
    assert float(image.sum()) * PAD.pitch_m**2 * 1000 == pytest.approx(2.0, rel=1e-3)


def test_old_recordings_load_the_geometric_share_and_a_bad_name_is_refused():
    assert TactileModel.from_params({"alpha": 1.0, "skin_m": 0.0015}).pressure == "indentation"
    assert TactileModel.from_params(MODEL.to_params()) == MODEL
    with pytest.raises(ValueError, match="tactile pressure 'elastic'"):
        TactileModel(pressure="elastic")
