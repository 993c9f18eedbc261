"""The canary: a recording of a few seconds whose bytes are pinned, so that any change of the
simulation's output (a package version, the physics, the sensor model, the writer, the numeric
kernels) fails every CI run rather than surfacing as a regenerated dataset that no longer matches
its published one.

The pinned fingerprint (:data:`recorders.pybullet_rig.canary.PINNED`) is what the locked recording
environment (``recorders/pybullet_rig/recording-constraints.txt``, installed by ``./dev``) computes on
the pinned kernels (``recorders/pybullet_rig/kernels.py``), one value for every x86-64-v3 CPU. When it
changes on purpose, re-pin it together with ``graspbench/hub/references.json`` and run the full check
before publishing a dataset version: ``./dev test --slow -k published``.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)

from recorders.pybullet_rig import kernels  # noqa: E402
from recorders.pybullet_rig.canary import PINNED  # noqa: E402

# OpenBLAS's AVX kernels: the trial's numbers differ on them (the next test), as on the Intel Xeon's
# AVX-512 ones; every x86-64 CPU of this project can load them, unlike SkylakeX on the AMD EPYC.
OTHER_KERNELS = {"OPENBLAS_CORETYPE": "Sandybridge"}


def _canary(tmp_path, *args, **env):
    return subprocess.run(
        [sys.executable, "-m", "recorders.pybullet_rig.canary", *args],
        env={**os.environ, **env},
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_the_canary_records_the_pinned_bytes_from_a_process_on_other_kernels(tmp_path):
    """The command the other CPU runs (docs/datasets.md), started on kernels whose numbers differ: the
    recorder runs its trials in a worker on the pinned ones, and the bytes are the pinned bytes."""
    assert kernels.supported(), "the canary is pinned for CPUs with AVX2 and FMA (x86-64-v3)"
    done = _canary(tmp_path, **OTHER_KERNELS)
    assert done.returncode == 0, done.stdout + done.stderr[-3000:]
    assert f"canary {PINNED} (pinned {PINNED})" in done.stdout


@pytest.mark.slow
def test_the_trials_numbers_depend_on_the_blas_kernels_so_the_pin_is_not_idle(tmp_path):
    pinned = _canary(tmp_path, "--raw", "2", **kernels.environment())
    other = _canary(tmp_path, "--raw", "2", **OTHER_KERNELS)
    assert pinned.returncode == 0 and other.returncode == 0, pinned.stderr[-2000:] + other.stderr[-2000:]
    assert pinned.stdout.splitlines()[-1] != other.stdout.splitlines()[-1]


def test_a_process_on_other_kernels_is_not_pinned_and_a_trial_there_is_refused(tmp_path):
    code = (
        "from recorders.pybullet_rig import kernels\n"
        "print(kernels.pinned())\n"
        "with kernels.pins() as env: import os; print(os.environ['OPENBLAS_CORETYPE'])\n"
        "import os; print(os.environ['OPENBLAS_CORETYPE'])\n"
        "kernels.require()\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], env={**os.environ, **OTHER_KERNELS}, capture_output=True, text=True, timeout=120
    )
    assert done.stdout.split() == ["False", "Haswell", "Sandybridge"]  # the user's own setting comes back
    assert done.returncode == 1 and "start it with OPENBLAS_CORETYPE='Haswell'" in done.stderr


def test_a_fresh_process_names_the_pins_before_it_imports_numpy_itself():
    """./dev asks a bare process for the pins (it imports nothing else first): the answer must not
    depend on whether numpy, and so OpenBLAS, happened to be loaded by an earlier import."""
    if not kernels.supported():
        pytest.skip("this CPU cannot run the pinned kernels")
    code = "from recorders.pybullet_rig import kernels; print(sorted(kernels.environment()))"
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
    assert out.strip() == "['NPY_DISABLE_CPU_FEATURES', 'OPENBLAS_CORETYPE']"
