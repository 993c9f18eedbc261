"""The network rig: a bridge serving the live PyBullet rig on loopback, its safety checks and stream faults."""

from __future__ import annotations

import socket

import numpy as np
import pytest

from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)

from recorders.net import wire  # noqa: E402
from recorders.net.bridge import Bridge, _rig  # noqa: E402
from recorders.net.client import NetRig  # noqa: E402
from recorders.rig import CommandError, RigError, RigFrame  # noqa: E402

TOKEN = "test-token-7f3a"


@pytest.fixture
def bridge():
    with Bridge(_rig("pybullet", 100), token=TOKEN) as b:
        yield b


def _address(b) -> str:
    return f"{b.address[0]}:{b.address[1]}"


def _raw_session(b) -> socket.socket:
    sock = socket.create_connection(b.address, timeout=5)
    wire.send(sock, {"op": "hello", "version": wire.VERSION, "token": TOKEN})
    assert wire.receive(sock)["op"] == "welcome"
    return sock


def test_a_bridge_streams_frames_of_the_hand_it_describes(bridge):
    assert bridge.address[0] == "127.0.0.1"  # loopback unless told otherwise
    with NetRig(_address(bridge), token=TOKEN) as rig:
        frames = [rig.read() for _ in range(20)]
        hand = rig.describe()
        assert [f.seq for f in frames] == list(range(frames[0].seq, frames[0].seq + 20))
        for f in frames:
            assert {p.name: p.shape for p in hand.pads} == {k: v.shape for k, v in f.tactile.items()}
            assert f.joints.shape == (hand.n_joints,) and f.wrist_pose.shape == (7,)
            assert f.alignment_error() <= 1 / 30 + 1e-9  # the tracker runs at 30 Hz, touch and joints at 100 Hz
        assert rig.stats["bad"] == 0


def test_the_rig_grasps_and_lifts_through_the_bridge(bridge):
    with NetRig(_address(bridge), token=TOKEN) as rig:
        wrist = np.array(rig.read().wrist_pose, float)
        assert wrist[0] < -0.2  # the pre-grasp start, clear of the object
        while wrist[0] < -0.08:  # in along +x, 2 mm a frame, to a grasp at the palm
            wrist[0] += 0.002
            rig.send({"wrist": wrist.tolist()})
            rig.read()
        rig.send({"close": None})
        for _ in range(60):
            frame = rig.read()
        assert max(float(v.max()) for v in frame.tactile.values()) > 20.0  # pressing the cylinder
        assert rig.send({"outcome": "lift"})["label"] == "stable"
        with pytest.raises(CommandError, match="already been tested; reset first"):
            rig.send({"outcome": "lift"})
        assert rig.send({"reset": {"object": "box@1.00"}}) == {}


def test_a_client_without_the_token_is_refused_before_it_can_command(bridge):
    with pytest.raises(RigError, match="refused: wrong or missing token"):
        NetRig(_address(bridge), token="guess").connect()
    with socket.create_connection(bridge.address, timeout=5) as sock:
        wire.send(sock, {"op": "command", "id": 1, "command": {"close": None}})  # no hello at all
        assert wire.receive(sock) == {"op": "error", "message": "the first message must be hello"}
        with pytest.raises(wire.WireError):
            wire.receive(sock)  # and the bridge hung up
    with pytest.raises(ValueError, match="needs a shared token"):
        Bridge(_rig("pybullet", 100), token="")


@pytest.mark.parametrize(
    "command, message",
    [
        ({"wrist": [2.0, 0, 0, 0, 0, 0, 1]}, "outside the workspace"),
        ({"wrist": [0, 0, 0, 0, 0, 0, 0]}, "is not a rotation"),
        ({"preshape": 2.5}, "outside the joint's limits"),
        ({"close": [9.0] * 6}, "torques"),
        ({"close": [0.1] * 5}, "expected 6 finite numbers"),
        ({"wrist": [float("nan")] * 7}, "finite"),
        ({"fly": 1}, "unknown command 'fly'"),
        ("close", "one-key dict"),
    ],
)
def test_the_bridge_refuses_malformed_and_out_of_range_commands(bridge, command, message):
    with _raw_session(bridge) as sock:  # straight to the wire: the client's own check is bypassed
        commanded = lambda: (
            bridge.rig.wrist.tolist(),
            bridge.rig.sim.hand.preshape_angle,  # noqa: E731
            bridge.rig.sim.hand.torques.tolist(),
        )
        before = commanded()
        wire.send(sock, {"op": "command", "id": 7, "command": command})
        answer = wire.receive(sock)
        assert answer["op"] == "error" and answer["id"] == 7 and message in answer["message"], answer
        assert commanded() == before  # nothing was commanded


def test_one_client_at_a_time(bridge):
    with NetRig(_address(bridge), token=TOKEN) as rig:
        rig.read()
        with pytest.raises(RigError, match="in use by another client"):
            NetRig(_address(bridge), token=TOKEN).connect()


class _Faulty:
    """The live rig, with one frame of the stream broken as a driver might break it."""

    def __init__(self, fault: str, at: int = 5):
        self.rig, self.fault, self.at = _rig("pybullet", 100), fault, at

    def __getattr__(self, name):
        return getattr(self.rig, name)

    def read(self) -> RigFrame:
        frame = self.rig.read()
        if frame.seq == self.at:
            pad = next(iter(frame.tactile))
            if self.fault == "shape":
                frame.tactile[pad] = frame.tactile[pad][:, :5]
            elif self.fault == "nan":
                frame.tactile[pad] = np.full_like(frame.tactile[pad], np.nan)
            elif self.fault == "stall":
                import time

                time.sleep(3.0)
        return frame


@pytest.mark.parametrize("fault", ["shape", "nan"])
def test_a_malformed_frame_is_counted_and_never_handed_out(fault):
    with Bridge(_Faulty(fault), token=TOKEN) as b, NetRig(_address(b), token=TOKEN) as rig:
        seqs = [rig.read().seq for _ in range(10)]
        assert 5 not in seqs and rig.stats["bad"] == 1
        assert "observation.tactile.finger1_proximal" in rig.last_bad


def test_a_stalled_stream_and_a_lost_bridge_raise_clear_errors():
    b = Bridge(_Faulty("stall"), token=TOKEN).start()
    rig = NetRig(_address(b), token=TOKEN, timeout=1.0)
    rig.connect()
    try:
        with pytest.raises(RigError, match="stream stalled"):
            for _ in range(10):
                rig.read()
        b.stop()  # the bridge goes away mid-session
        with pytest.raises(RigError, match="connection lost|stream stalled"):
            for _ in range(500):
                rig.read(timeout=1.0)
    finally:
        rig.disconnect()
