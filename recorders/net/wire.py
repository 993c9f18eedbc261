"""The network rig's wire protocol: length-prefixed msgpack messages over TCP.

Every message is a 4-byte big-endian length followed by that many bytes of msgpack encoding one
map with an ``"op"`` key. numpy arrays travel as msgpack extension type 1: a header
``dtype\\0ndim shape...`` (the dtype as numpy writes it, e.g. ``<f4``; the shape as uint32) and the
raw C-order bytes, so a pad's pressure image costs its bytes and no text conversion.

A session (client = graspbench, bridge = the process next to the hardware drivers)::

    client  {"op": "hello", "version": 1, "token": T}
    bridge  {"op": "welcome", "hand": {...}, "limits": {...}, "rig": "name"}    or {"op": "error", ...}, closed
    client  {"op": "stream", "hz": 100}                     start streaming frames at 100 Hz
    bridge  {"op": "frame", "seq": n, "t": s, "sent": unix_s, "tactile": {pad: array}, "joints": array,
             "wrist_pose": array, "object_pose": array, "stamps": {stream: s}, "skipped": k}
    client  {"op": "command", "id": k, "command": {"close": null}}
    bridge  {"op": "ack", "id": k, "result": {...}}         or {"op": "error", "id": k, "message": "..."}
    client  {"op": "bye"}

``skipped`` counts the frames the bridge could not send on schedule since the last one (the rig or
the link was too slow); ``sent`` is the bridge's wall clock, for latency on one machine.

Examples
--------
>>> import numpy as np
>>> blob = pack({"op": "frame", "joints": np.arange(3, dtype=np.float32)})
>>> unpack(blob[4:])["joints"].tolist()
[0.0, 1.0, 2.0]
"""

from __future__ import annotations

import socket
import struct

import msgpack
import numpy as np

VERSION = 1
MAX_MESSAGE = 16 << 20  # a frame of six pads is ~2 KB; anything near this is not a graspbench message
_ARRAY = 1


class WireError(ConnectionError):
    """The peer closed the connection, or sent something that is not a message of this protocol."""


def _default(obj):
    if isinstance(obj, np.ndarray):
        arr = np.ascontiguousarray(obj)
        header = arr.dtype.str.encode() + b"\0" + struct.pack(f">B{arr.ndim}I", arr.ndim, *arr.shape)
        return msgpack.ExtType(_ARRAY, header + arr.tobytes())
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"cannot send {type(obj).__name__} over the wire")


def _ext(code: int, data: bytes):
    if code != _ARRAY:
        raise WireError(f"unknown msgpack extension type {code}")
    dtype, _, rest = data.partition(b"\0")
    ndim = rest[0]
    shape = struct.unpack(f">{ndim}I", rest[1 : 1 + 4 * ndim])
    try:
        return np.frombuffer(rest[1 + 4 * ndim :], dtype=np.dtype(dtype.decode())).reshape(shape)
    except (TypeError, ValueError) as exc:
        raise WireError(f"malformed array ({exc})") from None


def pack(message: dict) -> bytes:
    body = msgpack.packb(message, default=_default, use_bin_type=True)
    return struct.pack(">I", len(body)) + body


def unpack(body: bytes) -> dict:
    try:
        message = msgpack.unpackb(body, ext_hook=_ext, raw=False, strict_map_key=False)
    except WireError:
        raise
    except Exception as exc:  # msgpack raises several types for garbage
        raise WireError(f"not a msgpack message ({type(exc).__name__}: {exc})") from None
    if not isinstance(message, dict) or "op" not in message:
        raise WireError("a message is a map with an 'op' key")
    return message


def send(sock: socket.socket, message: dict) -> None:
    sock.sendall(pack(message))


def _exactly(sock: socket.socket, n: int) -> bytes:
    chunks, got = [], 0
    while got < n:
        chunk = sock.recv(min(n - got, 1 << 20))
        if not chunk:
            raise WireError("connection closed by the peer")
        chunks.append(chunk)
        got += len(chunk)
    return b"".join(chunks)


def receive(sock: socket.socket) -> dict:
    (n,) = struct.unpack(">I", _exactly(sock, 4))
    if n > MAX_MESSAGE:
        raise WireError(f"message of {n} bytes announced: not this protocol")
    return unpack(_exactly(sock, n))
