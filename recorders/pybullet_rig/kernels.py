"""The numeric kernels a recording runs on, pinned so that one recipe gives the same bytes on any
x86-64-v3 CPU (AVX2 and FMA: Intel Haswell and later, AMD Zen and later).

Two libraries pick their kernels by the CPU at load time, and both sit in the trial path (small
``@`` products, ``np.linalg.norm``, ``np.sin``/``np.cos``/``np.exp``/``np.arccos`` at every wrist
step and in the tactile model):

- **OpenBLAS** (numpy's ``@``, ``dot`` and ``norm``) loads the kernels of the core it detects:
  ``Haswell`` on the project's AMD EPYC (AVX2), an AVX-512 family on its Intel Xeon, whose products
  round otherwise; ``OPENBLAS_CORETYPE=Haswell`` loads the AVX2 kernels on both. On the EPYC the
  ``Sandybridge`` kernels move every trial's numbers and flip 1 label in 400 (docs/datasets.md).
- **numpy** dispatches its float64 ``sin``, ``cos``, ``exp``, ``arccos``, ``power``… to AVX-512 (SVML)
  kernels where the CPU has AVX-512 and to AVX2 or baseline ones elsewhere
  (``numpy._core._multiarray_umath.__cpu_targets_info__``); ``NPY_DISABLE_CPU_FEATURES`` naming the
  AVX-512 targets of the installed numpy (``AVX512F`` … in 2.2, ``X86_V4`` … in 2.5) leaves the
  AVX2 and baseline kernels.

Both switches act only before numpy loads, so a process cannot pin itself: the recorder runs its
trials in worker processes started with :func:`environment` whenever :func:`pinned` is false for
its own (where OpenBLAS already loads Haswell and numpy has no AVX-512 to dispatch to, as on the
EPYC, the trials stay in the process). glibc's libm
picks its FMA variants on every x86-64-v3 CPU alike, and PyBullet's wheel has no runtime dispatch.
No maintained library pins these; hence this module.
"""

from __future__ import annotations

import contextlib
import functools
import os

from graspbench.errors import GraspbenchError

BLAS_CORE = "Haswell"  # OpenBLAS's AVX2 kernels, the ones it picks on the AMD EPYC unpinned


def _umath():
    import numpy._core._multiarray_umath as umath

    return umath


def avx512_targets() -> list[str]:
    """The AVX-512 dispatch targets of the installed numpy (the names differ between versions)."""
    return [t for t in _umath().__cpu_dispatch__ if "AVX512" in t or t == "X86_V4"]


def _cpu_flags() -> set[str]:
    """The CPU's own feature flags (Linux), which no environment variable changes; numpy's where
    /proc/cpuinfo is not there."""
    try:
        with open("/proc/cpuinfo") as f:
            line = next((line for line in f if line.startswith("flags")), "")
        if line:
            return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    features = _umath().__cpu_features__
    return {"avx2"} * bool(features.get("AVX2")) | {"fma"} * bool(features.get("FMA3"))


@functools.cache  # the CPU and the BLAS numpy loaded do not change in a process (require() asks per trial)
def supported() -> bool:
    """Whether this machine can run the pinned kernels: an x86-64 CPU with AVX2 and FMA, and a numpy
    on OpenBLAS (another BLAS, e.g. MKL, picks its kernels by the CPU as well, and is not pinned)."""
    return {"avx2", "fma"} <= _cpu_flags() and blas_core() is not None


def environment() -> dict[str, str]:
    """The variables a worker is started with (empty where the CPU cannot run the pinned kernels)."""
    if not supported():
        return {}
    return {"OPENBLAS_CORETYPE": BLAS_CORE, "NPY_DISABLE_CPU_FEATURES": " ".join(avx512_targets())}


def blas_core() -> str | None:
    """The kernel family OpenBLAS loaded in this process (threadpoolctl), None without OpenBLAS."""
    import numpy  # noqa: F401  (loads OpenBLAS: threadpoolctl lists only the libraries already loaded)
    from threadpoolctl import threadpool_info

    return next((i.get("architecture") for i in threadpool_info() if i.get("internal_api") == "openblas"), None)


def avx512_in_use() -> list[str]:
    """numpy's AVX-512 dispatch targets this process may take (a disabled target reads False; the
    features it implies do not, which is why the targets are what is checked)."""
    features = _umath().__cpu_features__
    return [t for t in avx512_targets() if features.get(t)]


@functools.cache  # the kernels are chosen once, when numpy and OpenBLAS load
def pinned() -> bool:
    """Whether this process computes on the pinned kernels: OpenBLAS's ``Haswell``, none of numpy's
    AVX-512 targets and all of its others (up to AVX2, which every supported CPU has). False where
    :func:`supported` is, as nothing can pin them there."""
    features = _umath().__cpu_features__
    others_on = all(features.get(t) for t in _umath().__cpu_dispatch__ if t not in avx512_targets())
    return supported() and others_on and not avx512_in_use() and blas_core() == BLAS_CORE


def describe() -> dict:
    """What a recording ran on, for its card and ``meta/graspbench_source.json``."""
    return {
        "pinned": pinned(),
        "blas_core": blas_core(),
        "numpy_avx512": avx512_in_use(),
        "environment": environment(),
        "set": {k: os.environ[k] for k in ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES") if k in os.environ},
    }


@contextlib.contextmanager
def pins():
    """Within the block, processes this one starts (a recorder's spawned workers) load the pinned
    kernels; this process's own are already loaded and stay as they are. The variables a user set
    are restored after it."""
    wanted = environment()
    before = {k: os.environ.get(k) for k in wanted}
    os.environ.update(wanted)
    try:
        yield wanted
    finally:
        for k, v in before.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def in_process(workers: int, *, gui: bool = False) -> bool:
    """Whether a run of ``workers`` may simulate in this process: one worker, and this process already
    on the pinned kernels (or nothing can pin them here, or a GUI needs this process); otherwise its
    trials go to spawned workers started within :func:`pins`."""
    return workers == 1 and (gui or pinned() or not supported())


def require() -> None:
    """Refuse to run a trial on other kernels than the pinned ones (a Dask worker started without
    :func:`environment`), where the CPU can run them at all."""
    if supported() and not pinned():
        env = " ".join(f"{k}={v!r}" for k, v in environment().items())
        raise GraspbenchError(
            f"this process computes on other numeric kernels than a recording's (OpenBLAS {blas_core()}, "
            f"numpy AVX-512 {describe()['numpy_avx512'] or 'off'}): start it with {env}"
        )


def trials_ran_on(*, gui: bool = False) -> dict:
    """What a recording's card says about its trials' kernels: pinned, or why not."""
    if not supported():
        return {"pinned": False, "why": "the CPU lacks AVX2 or FMA, or numpy's BLAS is not OpenBLAS: its own kernels"}
    if gui and not pinned():
        return {"pinned": False, "why": "--gui trials run in this process, on its own kernels", **describe()}
    return {"pinned": True, "environment": environment()}
