"""``--rig net --address HOST:PORT``: a :class:`~recorders.rig.Rig` on the far side of a bridge.

:class:`NetRig` says hello with the shared token, takes the hand description and limits from the
bridge's welcome, asks for a frame stream and keeps a short queue of the frames received (a
receiver thread, so a slow consumer loses the oldest frames, counted, rather than stalling the
link). Every frame is checked against the hand description (shapes, finite values) before it is
handed out; a frame that fails is counted and skipped, never recorded. Commands are checked
locally first, then sent and their acknowledgement awaited.

Examples
--------
>>> with NetRig("127.0.0.1:8765", token="secret") as rig:  # doctest: +SKIP
...     rig.send({"close": None})
...     frame = rig.read()
"""

from __future__ import annotations

import collections
import itertools
import socket
import threading
import time

import numpy as np

from graspbench.data.hand import HandDescription
from recorders.net import wire
from recorders.rig import CommandError, Limits, Rig, RigError, RigFrame, check_command


def parse_address(address: str) -> tuple[str, int]:
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit():
        raise RigError(f"--address {address!r}: expected HOST:PORT")
    return host, int(port)


class NetRig(Rig):
    """A rig reached through a bridge (see the module docstring)."""

    def __init__(
        self,
        address: str,
        *,
        token: str,
        hz: float = 100.0,
        timeout: float = 2.0,
        queue: int = 64,
        connect_wait_s: float = 15.0,
    ):
        self.address, self.token, self.hz, self.timeout = parse_address(address), token, hz, timeout
        self.connect_wait_s = connect_wait_s  # how long a refused connection is retried
        self.sock: socket.socket | None = None
        self._receiver: threading.Thread | None = None
        self._frames: collections.deque = collections.deque(maxlen=queue)
        self._arrived = threading.Condition()
        self._acks: dict[int, dict] = {}
        self._ids = itertools.count(1)
        self._error: str | None = None
        # latencies of the last 100,000 frames (17 min at 100 Hz): a long session must not grow without bound
        self.stats = {
            "frames": 0,
            "overrun": 0,
            "skipped_by_bridge": 0,
            "gaps": 0,
            "bad": 0,
            "latency_s": collections.deque(maxlen=100_000),
        }
        self._last_seq: int | None = None

    # --- Rig -------------------------------------------------------------------------------------
    def connect(self) -> None:
        deadline = time.monotonic() + self.connect_wait_s
        while True:  # a bridge started a moment ago (in the background, by the same script) may not listen yet
            try:
                self.sock = socket.create_connection(self.address, timeout=self.timeout)
                break
            except ConnectionRefusedError as exc:
                if time.monotonic() >= deadline:
                    raise RigError(
                        f"bridge {self.address[0]}:{self.address[1]}: cannot connect ({exc}; "
                        f"waited {self.connect_wait_s:g} s)"
                    ) from None
                time.sleep(0.2)
            except OSError as exc:
                raise RigError(f"bridge {self.address[0]}:{self.address[1]}: cannot connect ({exc})") from None
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        try:
            wire.send(self.sock, {"op": "hello", "version": wire.VERSION, "token": self.token})
            welcome = wire.receive(self.sock)
        except (wire.WireError, OSError) as exc:
            self.sock.close()
            raise RigError(f"bridge {self.address[0]}:{self.address[1]}: no welcome ({exc})") from None
        if welcome.get("op") != "welcome":
            self.sock.close()
            raise RigError(f"bridge {self.address[0]}:{self.address[1]} refused: {welcome.get('message', welcome)}")
        self.hand = HandDescription.from_dict(welcome["hand"], source="bridge welcome")
        self._limits = Limits.from_dict(welcome["limits"])
        self.rig_name = welcome.get("rig", "?")
        self.sock.settimeout(None)
        # The receiver holds its own reference: disconnect() clears self.sock while it may be mid-read.
        self._receiver = threading.Thread(target=self._receive, args=(self.sock,), name="netrig", daemon=True)
        self._receiver.start()
        wire.send(self.sock, {"op": "stream", "hz": self.hz})

    def disconnect(self) -> None:
        if self.sock is not None:
            try:
                wire.send(self.sock, {"op": "bye"})
            except OSError:
                pass
            try:
                self.sock.shutdown(socket.SHUT_RDWR)  # wakes the receiver's blocking recv
            except OSError:
                pass
            self.sock.close()
            self.sock = None
        if self._receiver is not None and self._receiver is not threading.current_thread():
            self._receiver.join(timeout=5.0)
            self._receiver = None

    def describe(self) -> HandDescription:
        return self.hand

    def limits(self) -> Limits:
        return self._limits

    def read(self, timeout: float | None = None) -> RigFrame:
        """The oldest frame not yet read; :class:`RigError` if none arrives within ``timeout`` (a stalled stream)."""
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        with self._arrived:
            while not self._frames:
                if self._error:
                    raise RigError(self._error)
                left = deadline - time.monotonic()
                if left <= 0:
                    raise RigError(
                        f"bridge {self.address[0]}:{self.address[1]}: no frame for "
                        f"{self.timeout if timeout is None else timeout:g} s (stream stalled)"
                    )
                self._arrived.wait(left)
            return self._frames.popleft()

    def drain(self) -> None:
        with self._arrived:
            self._frames.clear()

    def send(self, cmd: dict) -> dict:
        cmd = check_command(cmd, self._limits)
        if self.sock is None:
            raise RigError("the network rig is not connected")
        ident = next(self._ids)
        try:
            wire.send(self.sock, {"op": "command", "id": ident, "command": cmd})
        except OSError as exc:
            raise RigError(f"bridge {self.address[0]}:{self.address[1]}: lost ({exc})") from None
        deadline = time.monotonic() + max(self.timeout, 30.0 if "outcome" in cmd else 0.0)
        with self._arrived:
            while ident not in self._acks:
                if self._error:
                    raise RigError(self._error)
                left = deadline - time.monotonic()
                if left <= 0:
                    raise RigError(f"bridge {self.address[0]}:{self.address[1]}: no answer to command {cmd}")
                self._arrived.wait(left)
            answer = self._acks.pop(ident)
        if answer["op"] == "error":
            raise CommandError(f"bridge refused {cmd}: {answer['message']}")
        return answer.get("result", {})

    # --- the receiver ----------------------------------------------------------------------------
    def _receive(self, sock: socket.socket) -> None:
        try:
            while True:
                message = wire.receive(sock)
                op = message.get("op")
                with self._arrived:
                    if op == "frame":
                        frame = self._frame(message)
                        if frame is not None:
                            if len(self._frames) == self._frames.maxlen:
                                self.stats["overrun"] += 1
                            self._frames.append(frame)
                    elif op in ("ack", "error") and message.get("id") is not None:
                        self._acks[message["id"]] = message
                    elif op == "error":
                        self._error = f"bridge {self.address[0]}:{self.address[1]}: {message.get('message')}"
                    self._arrived.notify_all()
        except (wire.WireError, OSError) as exc:
            with self._arrived:
                self._error = f"bridge {self.address[0]}:{self.address[1]}: connection lost ({exc})"
                self._arrived.notify_all()

    def _frame(self, m: dict) -> RigFrame | None:
        received = time.time()
        self.stats["latency_s"].append(received - float(m.get("sent", received)))
        self.stats["skipped_by_bridge"] += int(m.get("skipped", 0))
        seq = int(m["seq"])
        if self._last_seq is not None and seq > self._last_seq + 1:
            self.stats["gaps"] += seq - self._last_seq - 1
        self._last_seq = seq
        problem = self._check(m)
        if problem:
            self.stats["bad"] += 1
            self.last_bad = f"frame {seq}: {problem}"
            return None
        self.stats["frames"] += 1
        return RigFrame(
            seq=seq,
            t=float(m["t"]),
            tactile=dict(m["tactile"]),
            joints=m["joints"],
            wrist_pose=m["wrist_pose"],
            object_pose=m["object_pose"],
            stamps=dict(m.get("stamps", {})),
        )

    def _check(self, m: dict) -> str | None:
        tactile = m.get("tactile")
        if not isinstance(tactile, dict):
            return "no tactile readings"
        for pad in self.hand.pads:
            image = tactile.get(pad.name)
            if not isinstance(image, np.ndarray) or image.shape != pad.shape:
                got = getattr(image, "shape", None)
                return f"field observation.tactile.{pad.name}: shape {got}, the hand says {pad.shape}"
            if not np.isfinite(image).all():
                return f"field observation.tactile.{pad.name}: NaN or inf reading"
        for key, n in (("joints", self.hand.n_joints), ("wrist_pose", 7), ("object_pose", 7)):
            value = m.get(key)
            if not isinstance(value, np.ndarray) or value.shape != (n,):
                return f"field {key}: shape {getattr(value, 'shape', None)}, expected ({n},)"
            if not np.isfinite(value).all():
                return f"field {key}: NaN or inf reading"
        return None
