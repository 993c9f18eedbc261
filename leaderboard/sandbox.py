"""Running someone else's code: bubblewrap (``bwrap``, Debian's ``bubblewrap``, as Flatpak uses it).

Every sandboxed command runs in new user, PID, network, IPC, UTS and cgroup namespaces as the
unprivileged user ``nobody`` (uid 65534), with a root filesystem that holds only:

- ``/usr`` (and the ``/bin``, ``/lib`` links into it) read-only: the system's libraries;
- the Python interpreter, the virtual environment and graspbench's own code folders, read-only
  (not the repository: no tests, docs, git history or filed records; ``leaderboard/records`` is an
  empty tmpfs even where the leaderboard's code lives beside it);
- the paths a caller names read-only (the label-blind data, the predictor's own folder);
- one private writable scratch folder (also ``$HOME``), which the caller discards;
- an empty ``/tmp``, a ``/proc`` of its own PID namespace, a minimal ``/dev``.

There is no network at all (an empty network namespace: no interface but a loopback that is
down), no home directory of the machine's user, no other repository. The parent also enforces a
wall-clock limit, a limit on the resident memory of the whole process tree, and a limit on its
number of processes (a fork bomb), polling ``/proc`` and killing the tree when one is passed;
``--die-with-parent`` ends the tree if the parent dies.

Where ``bwrap`` is missing or cannot create namespaces, :func:`isolation_problem` says why, and
submitting refuses (``./dev`` installs bubblewrap the way it installs Chromium); only a local trial
run may go on unisolated, and its records say so.
"""

from __future__ import annotations

import functools
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

NOBODY = 65534
ROOT = Path(__file__).resolve().parents[1]
CODE = ("graspbench", "baselines", "leaderboard")  # the code a submission may import from this checkout


@functools.lru_cache(maxsize=1)
def isolation_problem() -> str | None:
    """None when bubblewrap can isolate here, else one line saying why not."""
    exe = shutil.which("bwrap")
    if exe is None:
        return "bubblewrap (bwrap) is not installed: `./dev test` installs it (Debian: apt-get install bubblewrap)"
    try:
        done = subprocess.run(
            [exe, "--ro-bind", "/", "/", "--unshare-all", "--uid", str(NOBODY), "true"],
            capture_output=True,
            text=True,
            timeout=30,
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"bwrap failed to start ({exc})"
    if done.returncode:
        return f"bwrap cannot create namespaces here ({done.stderr.strip() or done.returncode})"
    return None


def isolation() -> dict:
    """What the sandbox isolates on this machine (stored with every submission's record)."""
    why = isolation_problem()
    if why is None:
        return {
            "tool": "bubblewrap",
            "user": "nobody (uid 65534) in its own user namespace",
            "network": "none (empty network namespace)",
            "filesystem": "read-only /usr, interpreter, environment and graspbench code; label-blind data; "
            "a private scratch; nothing else",
            "processes": "own PID namespace",
            "limits": "wall clock, tree memory, process count",
        }
    return {
        "tool": f"NOT isolated: {why}",
        "network": "NOT isolated",
        "filesystem": "NOT isolated",
        "processes": "own process group",
        "limits": "wall clock, tree memory, process count",
    }


@dataclass
class Outcome:
    returncode: int | None
    stdout: str
    stderr: str
    reason: str | None  # why the parent ended it (a limit), None when it exited by itself
    wall_s: float
    peak_mb: float

    @property
    def ok(self) -> bool:
        return self.reason is None and self.returncode == 0


@functools.lru_cache(maxsize=4)
def _identity_file(name: str, text: str) -> Path:
    import tempfile

    path = Path(tempfile.gettempdir()) / f"graspbench-sandbox-{os.getuid()}-{name}"
    if not path.is_file() or path.read_text() != text:
        tmp = path.with_name(path.name + f".{os.getpid()}")
        tmp.write_text(text)
        tmp.replace(path)
    return path


def _python_roots() -> list[Path]:
    roots = {Path(sys.base_prefix).resolve(), Path(sys.prefix).resolve()}
    return sorted(roots)


def bwrap_argv(argv: list[str], *, scratch: Path, read_only: list[Path] = (), env: dict | None = None) -> list[str]:
    """The bubblewrap command line that runs ``argv`` as described in the module docstring."""
    args = [
        "bwrap",
        "--die-with-parent",
        "--new-session",
        "--unshare-all",
        "--uid",
        str(NOBODY),
        "--gid",
        str(NOBODY),
        "--ro-bind",
        "/usr",
        "/usr",
        "--symlink",
        "usr/bin",
        "/bin",
        "--symlink",
        "usr/lib",
        "/lib",
        "--symlink",
        "usr/lib64",
        "/lib64",
        "--symlink",
        "usr/sbin",
        "/sbin",
        "--proc",
        "/proc",
        "--dev",
        "/dev",
        "--tmpfs",
        "/tmp",
    ]
    for path in Path("/etc/ld.so.cache"), Path("/etc/localtime"):
        if path.exists():
            args += ["--ro-bind", str(path), str(path)]
    # Only the sandbox's own user exists (libraries ask getpwuid(), torch among them).
    args += [
        "--ro-bind",
        str(_identity_file("passwd", f"nobody:x:{NOBODY}:{NOBODY}:nobody:/nonexistent:/bin/false\n")),
        "/etc/passwd",
        "--ro-bind",
        str(_identity_file("group", f"nogroup:x:{NOBODY}:\n")),
        "/etc/group",
    ]
    binds = [*_python_roots(), *(ROOT / c for c in CODE if (ROOT / c).is_dir()), *map(Path, read_only)]
    for path in dict.fromkeys(p.resolve() for p in binds):
        if path.exists() and not str(path).startswith("/usr"):
            args += ["--ro-bind", str(path), str(path)]
    records = ROOT / "leaderboard" / "records"
    if records.is_dir():
        args += ["--tmpfs", str(records)]  # filed records hold test labels: never visible to a submission
    args += ["--bind", str(scratch), str(scratch), "--chdir", str(scratch), "--clearenv"]
    base = {
        "PATH": f"{Path(sys.prefix) / 'bin'}:/usr/bin:/bin",
        "HOME": str(scratch),
        "LANG": "C.UTF-8",
        "PYTHONDONTWRITEBYTECODE": "1",
        "MPLCONFIGDIR": str(scratch / ".matplotlib"),
        "HF_HUB_OFFLINE": "1",
        "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "1"),
        "TMPDIR": "/tmp",
    }
    # The scorer's numeric kernels (a pinned OpenBLAS core, numpy's AVX-512 off; ./dev test and the
    # recorder set them): a submission computes as the scorer does, so an honest predictor scores the
    # same inside and outside, to the last bit, on an AVX-512 CPU too. Nothing secret: kernel names.
    base.update({k: os.environ[k] for k in ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES") if k in os.environ})
    for key, value in {**base, **(env or {})}.items():
        args += ["--setenv", key, str(value)]
    return [*args, "--", *argv]


def _tree(root: int) -> list[int]:
    children: dict[int, list[int]] = {}
    for entry in os.scandir("/proc"):
        if entry.name.isdigit():
            try:
                with open(f"/proc/{entry.name}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry.name))
    out, todo = [], [root]
    while todo:
        pid = todo.pop()
        out.append(pid)
        todo += children.get(pid, [])
    return out


def _rss_mb(pids: list[int]) -> float:
    total = 0.0
    for pid in pids:
        try:
            with open(f"/proc/{pid}/status") as f:
                for line in f:
                    if line.startswith("VmRSS:"):
                        total += float(line.split()[1]) / 1024
                        break
        except OSError:
            continue
    return total


def _drain(stream, into: list[str], echo) -> None:
    for chunk in iter(lambda: stream.read1(1 << 14), b""):  # chunks, not lines: progress bars redraw with \r
        text = chunk.decode(errors="replace")
        into.append(text)
        if echo is not None:
            echo.write(text)
            echo.flush()


def run(
    argv: list[str],
    *,
    scratch: Path,
    read_only: list[Path] = (),
    time_limit: float,
    memory_limit_mb: float,
    max_processes: int = 64,
    env: dict | None = None,
    poll: float = 0.1,
    echo_stderr=None,
    isolate: bool = True,
) -> Outcome:
    """Run ``argv`` in the sandbox and wait for it, or end it at the first limit it passes.

    ``isolate=False`` (a local trial run only, said in its records) runs it as a plain process with
    the same limits. ``echo_stderr`` (a text stream) also receives its stderr as it comes.
    """
    if isolate:
        why = isolation_problem()
        if why is not None:
            raise RuntimeError(why)
        argv = bwrap_argv(argv, scratch=scratch, read_only=list(read_only), env=env)
        popen_env = None
    else:
        popen_env = {**os.environ, **(env or {}), "HOME": str(scratch)}
    start = time.perf_counter()
    proc = subprocess.Popen(
        argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=popen_env, cwd=scratch, start_new_session=True
    )
    reason, peak = None, 0.0
    output: dict[str, list[str]] = {"stdout": [], "stderr": []}
    readers = [
        threading.Thread(target=_drain, args=(proc.stdout, output["stdout"], None), daemon=True),
        threading.Thread(target=_drain, args=(proc.stderr, output["stderr"], echo_stderr), daemon=True),
    ]
    for r in readers:
        r.start()
    while proc.poll() is None:
        pids = _tree(proc.pid)
        peak = max(peak, _rss_mb(pids))
        if time.perf_counter() - start > time_limit:
            reason = f"exceeded the wall-clock limit of {time_limit:g} s"
        elif peak > memory_limit_mb:
            reason = f"exceeded the memory limit of {memory_limit_mb:g} MB (resident {peak:.0f} MB)"
        elif len(pids) > max_processes:
            reason = f"started more than {max_processes} processes"
        if reason:
            _kill(proc)
            break
        time.sleep(poll)
    proc.wait()
    for r in readers:
        r.join(10)
    proc.stdout.close()
    proc.stderr.close()
    return Outcome(
        proc.returncode, "".join(output["stdout"]), "".join(output["stderr"]), reason, time.perf_counter() - start, peak
    )


def _kill(proc: subprocess.Popen) -> None:
    for pid in reversed(_tree(proc.pid)):  # bwrap's own session and everything under it
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
