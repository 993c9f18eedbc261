"""Hand descriptions and the LeRobot feature specs derived from them."""

from __future__ import annotations

import pytest

from graspbench.data import schema
from graspbench.data.hand import HandDescription, sdh_hand
from graspbench.errors import SchemaError


def test_sdh_hand_matches_the_thesis():
    hand = sdh_hand()
    assert [p.shape for p in hand.pads] == [(14, 6), (13, 6)] * 3
    assert sum(p.size for p in hand.pads) == 486  # thesis 5.2.1: sum over 486 texels
    assert {p.pitch_m for p in hand.pads} == {0.0034} and {p.range_kpa for p in hand.pads} == {250.0}
    assert hand.n_joints == 7 and hand.joint_names[-1] == "preshape"


def test_hand_description_round_trips_through_a_dict():
    hand = sdh_hand(urdf="package://recorders/sdh.urdf")
    assert HandDescription.from_dict(hand.to_dict()) == hand


def test_malformed_hand_description_is_named():
    d = sdh_hand().to_dict()
    del d["pads"][0]["rows"]
    with pytest.raises(SchemaError, match="info.json: malformed hand description"):
        HandDescription.from_dict(d, source="info.json")


def test_features_follow_the_hand():
    hand = sdh_hand()
    feats = schema.lerobot_features(hand)
    assert feats["observation.tactile.finger2_distal"]["shape"] == (78,)
    assert feats[schema.STATE]["names"] == list(hand.joint_names)
    assert schema.hand_from_info({"features": feats}, source="x") == hand
    assert {f.key for f in schema.episode_fields(hand)} <= set(feats)


def test_unknown_schema_version_is_refused():
    feats = schema.lerobot_features(sdh_hand())
    feats[schema.STATE]["graspbench"]["schema"] = "graspbench/episode-v0"
    with pytest.raises(SchemaError, match="episode-v0"):
        schema.hand_from_info({"features": feats}, source="meta/info.json")
