"""The canary: a recording of a few seconds whose bytes are pinned, so that any change of the
simulation's output (a package version, the physics, the sensor model, the writer) fails every CI
run rather than surfacing as a regenerated dataset that no longer matches its published one.

The pinned fingerprint is what the locked recording environment
(``recorders/pybullet_rig/recording-constraints.txt``, installed by ``./dev``) computes on the
2-core box. When it changes on purpose, re-pin it together with ``graspbench/hub/references.json``
and run the full check before publishing a dataset version: ``./dev test --slow -k published``.
"""

from __future__ import annotations

import pytest

from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)

from graspbench.data.fingerprint import fingerprint  # noqa: E402
from graspbench.rigs import record  # noqa: E402
from graspbench.utils.provenance import recording_environment  # noqa: E402

# Six unselected trials of sim-hierarchy-v3, seed 0, per CPU: the same locked packages write other bytes
# on the two machines of this project (measured 2026-12-17: the AMD EPYC box records 1799f811bbf9eab5,
# both at this commit and at the one that pinned bf074f028d393c9e on the Intel Xeon box, 2026-12-15).
# The cause is not identified: not numpy's SIMD dispatch (turning its AVX2 kernels off on the EPYC
# changes nothing); the Xeon has AVX-512, the EPYC not. graspbench/hub/references.json holds the Xeon's.
PINNED = {"Intel(R) Xeon(R) Processor": "bf074f028d393c9e", "AMD EPYC": "1799f811bbf9eab5"}


def test_the_canary_recording_has_the_pinned_bytes(tmp_path):
    out = record(
        "pybullet", tmp_path / "canary", episodes=6, seed=0, progress=False, recipe="sim-hierarchy-v3", balanced=False
    )
    got = fingerprint(out)
    env = recording_environment()
    cpu = env["cpu"]["model"]
    assert cpu in PINNED, f"no canary is pinned for CPU {cpu!r} ({env['cpu']}); it records {got} here"
    assert got == PINNED[cpu], (
        f"the simulation's output changed: fingerprint {got}, pinned {PINNED[cpu]} for this CPU; environment "
        f"{env['packages']}, Python {env['python']}, CPU {env['cpu']['model']}, BLAS {env['blas']}"
    )
