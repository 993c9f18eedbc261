"""Running someone else's predictor: a separate process with limits, no network and read-only data.

On Linux, where ``unshare`` may create namespaces (root, or unprivileged user namespaces), the
command runs in new network, mount and PID namespaces: the network namespace has only a loopback
interface that is down, so every connection fails; the given paths (the dataset, the split store,
the leaderboard) are bind-mounted read-only inside the mount namespace; and the PID namespace ends
every process the submission started when it ends. Elsewhere the command runs unisolated, and
:func:`isolation` says so in plain words (it is stored in each record).

In both cases the parent enforces a wall-clock limit, a memory limit on the resident memory of the
whole process tree, and a limit on its number of processes (a fork bomb), polling ``/proc`` and
killing the process group when one is passed.
"""

from __future__ import annotations

import functools
import os
import shlex
import shutil
import signal
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path

_UNSHARE = ["unshare", "--net", "--mount", "--propagation", "private", "--pid", "--fork", "--kill-child"]


@functools.lru_cache(maxsize=1)
def _namespaces_work() -> str | None:
    """None when ``unshare`` can isolate here, else why not."""
    if shutil.which("unshare") is None:
        return "no unshare command"
    try:
        done = subprocess.run([*_UNSHARE, "true"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"unshare failed ({exc})"
    return None if done.returncode == 0 else f"unshare refused ({done.stderr.strip() or done.returncode})"


def isolation() -> dict:
    """What the sandbox isolates on this machine (stored with every submission's record)."""
    why = _namespaces_work()
    if why is None:
        return {
            "network": "none (empty network namespace)",
            "data": "read-only bind mounts",
            "processes": "own PID namespace",
            "limits": "wall clock, tree memory, process count",
        }
    return {
        "network": f"NOT isolated: {why}",
        "data": "NOT read-only",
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
    read_only: list[Path] = (),
    time_limit: float,
    memory_limit_mb: float,
    max_processes: int = 64,
    env: dict | None = None,
    poll: float = 0.2,
    echo_stderr=None,
) -> Outcome:
    """Run ``argv`` in the sandbox and wait for it, or end it at the first limit it passes.

    ``echo_stderr`` (a text stream) also receives the process's stderr as it comes (progress bars).
    """
    if _namespaces_work() is None:
        mounts = [
            f"mount --bind {shlex.quote(str(p))} {shlex.quote(str(p))} && "
            f"mount -o remount,bind,ro {shlex.quote(str(p))}"
            for p in read_only
            if Path(p).exists()
        ]
        script = " && ".join([*mounts, "exec " + shlex.join(argv)])
        argv = [*_UNSHARE, "sh", "-c", script]
    start = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, start_new_session=True)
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
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # the whole session; the PID namespace takes the rest
    except ProcessLookupError:
        pass
