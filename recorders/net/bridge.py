"""A bridge: serves one :class:`~recorders.rig.Rig` over the wire protocol (:mod:`recorders.net.wire`).

    python -m recorders.net.bridge --rig pybullet [--host 127.0.0.1] [--port 8765] [--hz 100] --token-file F

This is the process that sits next to the hardware drivers. The shipped one serves the PyBullet
rig (:class:`~recorders.pybullet_rig.live.LivePyBulletRig`), so the whole real-rig path runs on
one machine; a bridge for real hardware implements :class:`~recorders.rig.Rig` over its vendor
drivers or ROS 2 topics and hands it to :class:`Bridge` (``docs/bridge.md`` has a ROS 2 skeleton).

A bridge moves an arm, so: it binds to loopback unless ``--host`` says otherwise; a client that
does not present the shared token in its ``hello`` is refused before it can send anything; every
command is checked against the rig's limits (:func:`~recorders.rig.check_command`) and a malformed
or out-of-range one is answered with an error and not executed; one client at a time.

Frames are sent on a fixed schedule; a tick the rig or the link could not meet is skipped (not
sent late) and counted in the next frame's ``skipped``.
"""

from __future__ import annotations

import argparse
import hmac
import logging
import os
import socket
import threading
import time

from recorders.net import wire
from recorders.rig import CommandError, Rig, check_command

log = logging.getLogger(__name__)
TOKEN_ENV = "GRASPBENCH_BRIDGE_TOKEN"


class Bridge:
    """Serve ``rig`` on ``host:port`` to clients that know ``token`` (see the module docstring)."""

    def __init__(self, rig: Rig, *, token: str, host: str = "127.0.0.1", port: int = 0, name: str | None = None):
        if not token:
            raise ValueError("a bridge needs a shared token: it moves hardware")
        self.rig, self.token, self.name = rig, token, name or getattr(rig, "rig_name", None) or "rig"
        self.server = socket.create_server((host, port))
        self.server.settimeout(0.2)
        self.address = self.server.getsockname()[:2]
        self._stop = threading.Event()
        self._busy = threading.Lock()  # one client at a time
        self._rig_lock = threading.Lock()
        self._clients: set[socket.socket] = set()
        self.thread: threading.Thread | None = None

    def start(self) -> Bridge:
        self.rig.connect()
        self.thread = threading.Thread(target=self.serve, name="bridge", daemon=True)
        self.thread.start()
        return self

    def stop(self) -> None:
        """Stop serving and hang up on the client (a stopping bridge must not leave it waiting)."""
        self._stop.set()
        if self.thread is not None:
            self.thread.join(timeout=5)
        self.server.close()
        for conn in list(self._clients):
            try:
                conn.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
        with self._rig_lock:
            self.rig.disconnect()

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()

    def serve(self) -> None:
        while not self._stop.is_set():
            try:
                conn, peer = self.server.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            threading.Thread(target=self._session, args=(conn, peer), daemon=True).start()

    # --- one client ------------------------------------------------------------------------------
    def _session(self, conn: socket.socket, peer) -> None:
        conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._clients.add(conn)
        send_lock = threading.Lock()

        def reply(message: dict) -> None:
            with send_lock:
                wire.send(conn, message)

        streaming = threading.Event()
        try:
            conn.settimeout(5.0)
            hello = wire.receive(conn)
            problem = self._check_hello(hello)
            if problem:
                log.warning("bridge: refused %s: %s", peer, problem)
                reply({"op": "error", "message": problem})
                return
            if not self._busy.acquire(blocking=False):
                reply({"op": "error", "message": "the rig is in use by another client"})
                return
            try:
                reply(
                    {
                        "op": "welcome",
                        "rig": self.name,
                        "version": wire.VERSION,
                        "hand": self.rig.describe().to_dict(),
                        "limits": self.rig.limits().to_dict(),
                    }
                )
                conn.settimeout(None)
                while not self._stop.is_set():
                    message = wire.receive(conn)
                    op = message.get("op")
                    if op == "bye":
                        return
                    if op == "stream" and not streaming.is_set():
                        streaming.set()
                        threading.Thread(
                            target=self._stream, args=(reply, float(message.get("hz", 100)), streaming), daemon=True
                        ).start()
                    elif op == "command":
                        reply(self._command(message))
                    else:
                        reply({"op": "error", "message": f"unexpected message {op!r}"})
            finally:
                streaming.clear()
                self._busy.release()
        except (wire.WireError, OSError) as exc:
            log.info("bridge: client %s gone (%s)", peer, exc)
        finally:
            streaming.clear()
            self._clients.discard(conn)
            conn.close()

    def _check_hello(self, hello: dict) -> str | None:
        if hello.get("op") != "hello":
            return "the first message must be hello"
        if hello.get("version") != wire.VERSION:
            return f"protocol version {hello.get('version')!r}; this bridge speaks {wire.VERSION}"
        token = hello.get("token")
        if not isinstance(token, str) or not hmac.compare_digest(token.encode(), self.token.encode()):
            return "wrong or missing token"
        return None

    def _command(self, message: dict) -> dict:
        ident = message.get("id")
        try:
            cmd = check_command(message.get("command"), self.rig.limits())
            with self._rig_lock:
                result = self.rig.send(cmd)
            return {"op": "ack", "id": ident, "result": result}
        except CommandError as exc:
            return {"op": "error", "id": ident, "message": str(exc)}

    def _stream(self, reply, hz: float, streaming: threading.Event) -> None:
        period = 1.0 / max(hz, 1e-3)
        next_tick, skipped = time.perf_counter(), 0
        while streaming.is_set() and not self._stop.is_set():
            with self._rig_lock:
                if self._stop.is_set():  # stop() may have disconnected the rig while this waited
                    return
                frame = self.rig.read()
            try:
                reply(
                    {
                        "op": "frame",
                        "seq": frame.seq,
                        "t": frame.t,
                        "sent": time.time(),
                        "tactile": frame.tactile,
                        "joints": frame.joints,
                        "wrist_pose": frame.wrist_pose,
                        "object_pose": frame.object_pose,
                        "stamps": frame.stamps,
                        "skipped": skipped,
                    }
                )
            except OSError:
                return
            skipped = 0
            next_tick += period
            now = time.perf_counter()
            if now > next_tick + period:  # behind by more than a tick: drop the ticks missed, do not burst
                missed = int((now - next_tick) / period)
                skipped, next_tick = missed, next_tick + missed * period
            time.sleep(max(0.0, next_tick - time.perf_counter()))


class OperatorLabelled(Rig):
    """``rig`` without an outcome test of its own, as most hardware is: the operator labels each
    trial by the highest stage reached (``--operator-labels``; a way to rehearse a hardware session)."""

    def __init__(self, rig: Rig):
        self.rig = rig
        self.rig_name = getattr(rig, "rig_name", None)

    def connect(self) -> None:
        self.rig.connect()

    def disconnect(self) -> None:
        self.rig.disconnect()

    def describe(self):
        return self.rig.describe()

    def limits(self):
        return self.rig.limits()

    def read(self):
        return self.rig.read()

    def send(self, cmd: dict) -> dict:
        if "outcome" in cmd:
            raise CommandError("command outcome: this rig has no outcome test of its own; the operator labels")
        return self.rig.send(cmd)


def _rig(name: str, hz: float, recipe: str | None = None) -> Rig:
    if name != "pybullet":
        raise SystemExit(f"--rig {name}: this bridge ships only the PyBullet rig; write yours (see docs/bridge.md)")
    from dataclasses import replace

    from graspbench.errors import GraspbenchError
    from recorders.pybullet_rig import require_pybullet

    try:
        require_pybullet()
    except GraspbenchError as exc:
        raise SystemExit(f"--rig pybullet: {exc}") from None
    from recorders.pybullet_rig.live import LivePyBulletRig
    from recorders.pybullet_rig.trial import TrialSettings

    settings = TrialSettings()
    if recipe:  # the recipe's hand, sensor and outcome test, so teleoperated trials compare with its recording
        from recorders.pybullet_rig.recipes import get_recipe

        try:
            settings = get_recipe(recipe).settings
        except (KeyError, ValueError) as exc:
            raise SystemExit(f"--recipe {recipe}: {exc}") from None
    # the simulated world advances one frame per frame sent: real time at the stream's rate
    return LivePyBulletRig(settings=replace(settings, physics=replace(settings.physics, fps=int(hz))))


DESCRIPTION = """Serve a rig to graspbench over the network: the process next to the hardware drivers.

The shipped bridge serves the PyBullet rig, so the whole real-rig path runs on one machine; for
hardware, implement recorders.rig.Rig over your drivers and hand it to recorders.net.bridge.Bridge
(docs/bridge.md). It binds to loopback unless --host says otherwise, refuses clients without the
shared token, checks every command against the rig's limits, and serves one client at a time."""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m recorders.net.bridge",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="example: GRASPBENCH_BRIDGE_TOKEN=... .venv/bin/python -m recorders.net.bridge --rig pybullet",
    )
    parser.add_argument("--rig", default="pybullet", help="the rig to serve (this bridge ships: pybullet)")
    parser.add_argument("--host", default="127.0.0.1", help="address to bind (default loopback only)")
    parser.add_argument("--port", type=int, default=8765, help="port to listen on; 0 picks a free one (printed)")
    parser.add_argument("--hz", type=float, default=100.0, help="frames streamed per second (default 100)")
    parser.add_argument(
        "--recipe", help="the simulated rig takes this recipe's hand, sensor and outcome settings (default the rig's)"
    )
    parser.add_argument(
        "--operator-labels",
        action="store_true",
        help="run no outcome test: the operator labels every trial, as on hardware without one",
    )
    parser.add_argument("--token-file", help=f"file holding the shared token (else ${TOKEN_ENV})")
    args = parser.parse_args(argv)
    token = open(args.token_file).read().strip() if args.token_file else os.environ.get(TOKEN_ENV, "")
    if not token:
        raise SystemExit(f"no token: pass --token-file or set {TOKEN_ENV} (a bridge moves hardware)")
    rig = _rig(args.rig, args.hz, args.recipe)
    if args.operator_labels:
        rig = OperatorLabelled(rig)
    bridge = Bridge(rig, token=token, host=args.host, port=args.port, name=args.rig).start()
    print(f"bridge: serving {args.rig} on {bridge.address[0]}:{bridge.address[1]}", flush=True)
    try:
        while bridge.thread.is_alive():
            bridge.thread.join(0.5)
    except KeyboardInterrupt:
        pass
    finally:
        bridge.stop()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
