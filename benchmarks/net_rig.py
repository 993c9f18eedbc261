"""Does the network rig sustain the recording rate? A bridge process serves the PyBullet rig on loopback.

    python benchmarks/net_rig.py [--hz 100] [--seconds 10]

A real separate process runs ``python -m recorders.net.bridge`` (the PyBullet rig, frames at
``--hz``: six pads, seven joints, wrist and object pose); this process connects as ``--rig net``
does, approaches a cylinder, closes the hand (so every frame senses real contacts) and reads
frames for ``--seconds``. Printed side by side: the rate the same rig reaches in-process with no
network (what the simulation itself can give), the sustained rate over the wire, the frames lost
(sequence gaps, ticks the bridge skipped, queue overruns, malformed frames) and the latency from
the bridge's send to this process' receipt (one machine, one clock).

Last line: ``hz=<sustained frames/s> dropped=<count> p99_latency_ms=<ms>``.
"""

from __future__ import annotations

import argparse
import os
import secrets
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def approach_and_close(rig) -> None:
    wrist = np.array(rig.read().wrist_pose, float)
    for _ in range(40):  # 8 cm towards the object, then close
        wrist[0] += 0.002
        rig.send({"wrist": wrist.tolist()})
        rig.read()
    rig.send({"close": None})


def in_process_rate(hz: float, seconds: float) -> float:
    from recorders.net.bridge import _rig

    with _rig("pybullet", hz) as rig:
        approach_and_close(rig)
        start, n = time.perf_counter(), 0
        while time.perf_counter() - start < seconds:
            rig.read()
            n += 1
        return n / (time.perf_counter() - start)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hz", type=float, default=100.0)
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args(argv)
    from recorders.net.client import NetRig

    token = secrets.token_hex(16)
    bridge = subprocess.Popen(
        [sys.executable, "-m", "recorders.net.bridge", "--port", "0", "--hz", str(args.hz)],
        cwd=ROOT,
        env={**os.environ, "GRASPBENCH_BRIDGE_TOKEN": token},
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    try:
        line = bridge.stdout.readline()
        while line and not line.startswith("bridge: serving"):
            line = bridge.stdout.readline()
        address = line.rsplit(" ", 1)[-1].strip()
        with NetRig(address, token=token, hz=args.hz) as rig:
            approach_and_close(rig)
            for key in ("gaps", "skipped_by_bridge", "overrun", "bad"):
                rig.stats[key] = 0
            rig.stats["latency_s"].clear()
            start, n, touching = time.perf_counter(), 0, 0
            while time.perf_counter() - start < args.seconds:
                frame = rig.read()
                n += 1
                touching += max(float(v.max()) for v in frame.tactile.values()) > 5.0
            hz = n / (time.perf_counter() - start)
            stats = dict(rig.stats)
    finally:
        bridge.terminate()
        bridge.wait(10)
        bridge.stdout.close()
    local = in_process_rate(args.hz, min(args.seconds, 5.0))
    latency = np.array(stats["latency_s"]) * 1000
    dropped = stats["gaps"] + stats["skipped_by_bridge"] + stats["overrun"] + stats["bad"]
    print(f"asked {args.hz:g} Hz for {args.seconds:g} s; {n} frames, {touching} with the hand pressing the object")
    print(f"in-process rig (no network), as fast as it goes: {local:8.1f} frames/s")
    print(
        f"over loopback through the bridge process:        {hz:8.1f} frames/s  ({hz / args.hz:.3f} of the asked rate)"
    )
    print(
        f"lost: {stats['gaps']} sequence gaps, {stats['skipped_by_bridge']} ticks the bridge skipped, "
        f"{stats['overrun']} queue overruns, {stats['bad']} malformed"
    )
    print(f"latency ms: median {np.median(latency):.2f}, p99 {np.percentile(latency, 99):.2f}, max {latency.max():.2f}")
    print(f"hz={hz:.1f} dropped={dropped} p99_latency_ms={np.percentile(latency, 99):.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
