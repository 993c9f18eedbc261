"""Where a result came from: package versions, git commit, date, machine (lm-evaluation-harness style)."""

from __future__ import annotations

import datetime as _dt
import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path

PACKAGES = (
    "graspbench",
    "numpy",
    "scipy",
    "scikit-learn",
    "pyarrow",
    "lerobot",
    "torch",
    "hmmlearn",
    "joblib",
    "dask",
    "distributed",
    "pybullet",
)


def git_hash(path: str | Path | None = None) -> str | None:
    """The commit of the checkout ``path`` (default: this package's), ``+dirty`` with local changes."""
    where = Path(path or Path(__file__).resolve().parent)
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True, timeout=10)
        if head.returncode:
            return None
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=where,
            capture_output=True,
            text=True,
            timeout=10,
        ).stdout.strip()
        return head.stdout.strip() + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return None


def versions(names=None) -> dict[str, str]:
    """Installed versions of ``names`` (default :data:`PACKAGES`); packages not installed are left out."""
    out = {}
    for name in PACKAGES if names is None else names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return out


def machine() -> dict:
    return {
        "hostname": platform.node(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "processor": platform.machine(),
        "cpus": os.cpu_count(),
    }


def provenance() -> dict:
    return {
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "git": git_hash(),
        "packages": versions(),
        "machine": machine(),
    }


# What a simulation's output may depend on: the packages that compute it, the interpreter, the CPU
# (its SIMD features pick numpy's and OpenBLAS's kernels) and the thread settings.
RECORDING_PACKAGES = (
    "graspbench",
    "pybullet",
    "numpy",
    "scipy",
    "trimesh",
    "yourdfpy",
    "lerobot",
    "pyarrow",
    "datasets",
)
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NPY_DISABLE_CPU_FEATURES")


def cpu_info() -> dict:
    """The CPU model, architecture, numpy's SIMD features in use and the CPU count."""
    model = ""
    try:
        with open("/proc/cpuinfo") as f:
            model = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), "")
    except OSError:
        pass
    try:
        import numpy._core._multiarray_umath as umath

        features = sorted(k for k, v in getattr(umath, "__cpu_features__", {}).items() if v)
    except ImportError:
        features = []
    return {
        "model": model or platform.processor(),
        "arch": platform.machine(),
        "features": features,
        "cpus": os.cpu_count(),
    }


def _blas() -> str:
    try:
        import numpy as np

        blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
        return f"{blas.get('name', '?')} {blas.get('version', '?')} ({blas.get('openblas configuration', '')})".strip()
    except Exception:  # noqa: BLE001 - numpy's build information is best effort
        return "unknown"


def recording_environment() -> dict:
    """The environment a recording was made in (stored with every dataset a rig writes, compared on
    regeneration): package versions, Python, CPU model and SIMD features, BLAS, thread settings."""
    return {
        "packages": versions(RECORDING_PACKAGES),
        "python": platform.python_version(),
        "cpu": cpu_info(),
        "blas": _blas(),
        "threads": {k: os.environ[k] for k in THREAD_VARIABLES if k in os.environ},
    }


def environment_differences(a: dict, b: dict) -> list[str]:
    """What differs between two :func:`recording_environment` readings, one phrase each."""
    out = []
    for name in sorted(set(a.get("packages", {})) | set(b.get("packages", {}))):
        x, y = a.get("packages", {}).get(name), b.get("packages", {}).get(name)
        if x != y:
            out.append(f"{name} {x or 'absent'} vs {y or 'absent'}")
    if a.get("python") != b.get("python"):
        out.append(f"Python {a.get('python')} vs {b.get('python')}")
    ca, cb = a.get("cpu", {}), b.get("cpu", {})
    if ca.get("model") != cb.get("model"):
        out.append(f"CPU {ca.get('model')!r} vs {cb.get('model')!r}")
    fa, fb = set(ca.get("features", [])), set(cb.get("features", []))
    if fa != fb:
        out.append(f"CPU features differ ({', '.join(sorted(fa ^ fb)[:6])})")
    if a.get("blas") != b.get("blas"):
        out.append(f"BLAS {a.get('blas')} vs {b.get('blas')}")
    if a.get("threads") != b.get("threads"):
        out.append(f"thread settings {a.get('threads')} vs {b.get('threads')}")
    return out
