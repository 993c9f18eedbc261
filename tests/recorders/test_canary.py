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

PINNED = "bf074f028d393c9e"  # six unselected trials of sim-hierarchy-v3, seed 0 (2026-12-15)


def test_the_canary_recording_has_the_pinned_bytes(tmp_path):
    out = record(
        "pybullet", tmp_path / "canary", episodes=6, seed=0, progress=False, recipe="sim-hierarchy-v3", balanced=False
    )
    got = fingerprint(out)
    env = recording_environment()
    assert got == PINNED, (
        f"the simulation's output changed: fingerprint {got}, pinned {PINNED}; environment "
        f"{env['packages']}, Python {env['python']}, CPU {env['cpu']['model']}, BLAS {env['blas']}"
    )
