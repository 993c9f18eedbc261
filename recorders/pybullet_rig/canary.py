"""The canary: one command that says whether this machine records what the project's machines do.

``python -m recorders.pybullet_rig.canary`` records the six unselected trials of sim-hierarchy-v3
(seed 0) through the recorder, prints their fingerprint, the CPU and the kernels the trials ran on
(:mod:`recorders.pybullet_rig.kernels`), and exits 1 when the fingerprint is not :data:`PINNED`.
``--bisect N`` instead runs the first N trials of the recipe in fresh processes under each kernel
setting of :data:`SETTINGS` (bypassing the recorder's own pinning) and prints, per setting, the
digest of the trials' numbers and how many labels agree with the first setting's: the table of
issue 36, on whatever CPU runs it.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

RECIPE = "sim-hierarchy-v3"
EPISODES = 6
# What the locked 3.11 environment (recording-constraints.txt) records for the canary on the pinned
# kernels. Measured on the AMD EPYC (2026-12-18); the Intel Xeon must give the same (issue 36).
PINNED = "1799f811bbf9eab5"

# name -> environment of a bisection worker ("pinned": kernels.environment()); the first is the reference.
SETTINGS = {
    "pinned (OpenBLAS Haswell, numpy without AVX-512)": "pinned",
    "unpinned (what each library picks)": {},
    # the pinned BLAS with numpy's own dispatch: on an AVX-512 CPU, numpy's AVX-512 kernels alone
    "OpenBLAS Haswell, numpy as it dispatches": {"OPENBLAS_CORETYPE": "Haswell"},
    "OpenBLAS Sandybridge (AVX)": {"OPENBLAS_CORETYPE": "Sandybridge"},
    "OpenBLAS Prescott (SSE3)": {"OPENBLAS_CORETYPE": "Prescott"},
    "numpy baseline (no AVX2/FMA3 dispatch)": {"NPY_DISABLE_CPU_FEATURES": "AVX2 FMA3 X86_V3"},
    "both: OpenBLAS Prescott, numpy baseline": {
        "OPENBLAS_CORETYPE": "Prescott",
        "NPY_DISABLE_CPU_FEATURES": "AVX2 FMA3 X86_V3",
    },
}


def record_canary(folder: Path) -> str:
    """Record the canary into ``folder`` (through the recorder, so with its pinning) and return its fingerprint."""
    from graspbench.data.fingerprint import fingerprint
    from graspbench.rigs import record

    out = record("pybullet", folder, episodes=EPISODES, seed=0, progress=False, recipe=RECIPE, balanced=False)
    return fingerprint(out)


def raw_trials(n: int) -> dict:
    """The first ``n`` trials of the recipe run in this process as it is, unselected: a digest of
    every number they produce (frames, lift poses, the outcome test's drift, rotation and stage) and
    their labels."""
    import numpy as np

    from recorders.pybullet_rig import kernels
    from recorders.pybullet_rig.recipes import get_recipe
    from recorders.pybullet_rig.recorder import simulate

    recipe = get_recipe(RECIPE)
    digest, labels = hashlib.sha256(), []
    for i in range(n):
        try:
            r = simulate(recipe, 0, i)
        except Exception as exc:  # noqa: BLE001 - a failed trial is an outcome too
            labels.append(f"failed:{type(exc).__name__}")
            continue
        for f in r.frames:
            for pad in sorted(f["tactile"]):
                digest.update(np.ascontiguousarray(f["tactile"][pad]).tobytes())
            for key in ("state", "wrist_pose", "object_pose", "action"):
                digest.update(np.asarray(f[key], np.float64).tobytes())
        for key in sorted(r.lift_poses):
            digest.update(np.asarray(r.lift_poses[key], np.float64).tobytes())
        # and what the test after the lift measured (transport, rotation, push: slerp's sin, cos and
        # arccos), which the frames and lift poses do not show
        digest.update(np.array([r.meta.drift_m, r.meta.rotation_rad], np.float64).tobytes() + r.meta.stage.encode())
        labels.append(r.meta.label if r.contact else "no contact")
    return {"digest": digest.hexdigest()[:16], "labels": labels, "kernels": kernels.describe()}


def _worker_env(setting) -> dict:
    from recorders.pybullet_rig import kernels

    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES")}
    env.update(kernels.environment() if setting == "pinned" else setting)
    return env


def bisect(n: int) -> list[dict]:
    rows = []
    for name, setting in SETTINGS.items():
        out = subprocess.run(
            [sys.executable, "-m", "recorders.pybullet_rig.canary", "--raw", str(n)],
            env=_worker_env(setting),
            capture_output=True,
            text=True,
            check=True,
        )
        got = json.loads(out.stdout.strip().splitlines()[-1])
        rows.append({"setting": name, **got})
    ref = rows[0]["labels"]
    for row in rows:
        row["agree"] = sum(a == b for a, b in zip(row["labels"], ref))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m recorders.pybullet_rig.canary", description=__doc__.split("\n")[0])
    parser.add_argument("--bisect", type=int, metavar="N", help="run N raw trials under every kernel setting")
    parser.add_argument("--raw", type=int, metavar="N", help=argparse.SUPPRESS)  # one bisection worker
    args = parser.parse_args(argv)
    from graspbench.utils.provenance import cpu_info

    if args.raw:
        print(json.dumps(raw_trials(args.raw)))
        return 0
    cpu = cpu_info()["model"]
    if args.bisect:
        rows = bisect(args.bisect)
        print(f"CPU {cpu}; {args.bisect} trials of {RECIPE}, seed 0")
        print("| setting | BLAS core | digest of the trials' numbers | labels as pinned |")
        print("|---|---|---|---|")
        for row in rows:
            core = row["kernels"]["blas_core"]
            print(f"| {row['setting']} | {core} | `{row['digest']}` | {row['agree']} of {len(row['labels'])} |")
        return 0
    from recorders.pybullet_rig import kernels

    with tempfile.TemporaryDirectory() as tmp:
        got = record_canary(Path(tmp) / "canary")
    print(f"canary {got} (pinned {PINNED}) on {cpu}; kernels {json.dumps(kernels.environment())}")
    if got != PINNED:
        print("this machine records other bytes than the project's: report the line above in issue 36")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
