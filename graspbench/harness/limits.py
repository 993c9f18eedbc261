"""Run one fold's work under a time and memory limit, in a forked child the parent can stop.

Without limits the work runs in the calling process (no fork cost). With limits, the child does
the work and sends back its result; the parent polls the child's resident memory
(``/proc/<pid>/status``) and the clock, and kills it when either limit is passed. The memory limit
is what the fold may *add* to the resident memory its process had when the fold started (the
loaded dataset and libraries are shared with the parent and not the fold's doing). The parent then
reports a one-line reason instead of a result, so a runaway fold fails alone.

Examples
--------
>>> run_limited(sum, ([1, 2, 3],))
(True, 6)
>>> ok, why = run_limited(__import__("time").sleep, (5,), time_limit=0.2)
>>> ok, why.startswith("exceeded the time limit")
(False, True)
"""

from __future__ import annotations

import multiprocessing
import os
import time
import traceback


def _rss_mb(pid: int, field: str = "VmRSS") -> float:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return 0.0


def _child(conn, fn, args):
    # The child's own starting point: after fork, file-backed pages are not yet mapped in the child,
    # so the parent's resident size would overstate where the fold starts.
    conn.send(_rss_mb(os.getpid()))
    try:
        result = fn(*args)
        # The high-water mark catches a spike shorter than the parent's polling interval.
        conn.send((True, result, _rss_mb(os.getpid(), "VmHWM")))
    except BaseException as exc:  # noqa: BLE001 - everything the work raises is the fold's failure
        conn.send((False, describe(exc), _rss_mb(os.getpid(), "VmHWM")))
    finally:
        conn.close()


def describe(exc: BaseException) -> str:
    """``Type: first line`` of an exception, with the innermost frame's file and line."""
    tb = traceback.extract_tb(exc.__traceback__)
    where = f" ({os.path.basename(tb[-1].filename)}:{tb[-1].lineno})" if tb else ""
    first = (str(exc).strip().splitlines() or [""])[0]
    return f"{type(exc).__name__}: {first}{where}"


def _over_memory(limit: float, grew: float) -> str:
    return f"exceeded the memory limit of {limit:g} MB (grew by {grew:.0f} MB)"


def run_limited(
    fn, args=(), *, time_limit: float | None = None, memory_limit_mb: float | None = None, poll: float = 0.02
) -> tuple[bool, object]:
    """``(True, fn(*args))``, or ``(False, reason)`` when it raised or passed a limit."""
    if time_limit is None and memory_limit_mb is None:
        try:
            return True, fn(*args)
        except Exception as exc:  # noqa: BLE001
            return False, describe(exc)
    ctx = multiprocessing.get_context("fork")  # the child inherits the loaded data and imports
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, fn, args), daemon=True)
    start = time.perf_counter()
    proc.start()
    child.close()
    peak = 0.0
    try:
        base = parent.recv() if parent.poll(60) else _rss_mb(proc.pid)
        while True:
            if parent.poll(poll):
                try:
                    ok, result, hwm = parent.recv()
                except EOFError:
                    break
                peak = max(peak, hwm)
                if memory_limit_mb is not None and peak - base > memory_limit_mb:
                    return False, _over_memory(memory_limit_mb, peak - base)
                return ok, result
            if not proc.is_alive() and not parent.poll(0):
                break
            peak = max(peak, _rss_mb(proc.pid))
            if memory_limit_mb is not None and peak - base > memory_limit_mb:
                proc.kill()
                return False, _over_memory(memory_limit_mb, peak - base)
            if time_limit is not None and time.perf_counter() - start > time_limit:
                proc.kill()
                return False, f"exceeded the time limit of {time_limit:g} s"
        return False, f"the fold's process died (exit code {proc.exitcode})"
    finally:
        proc.join(5)
        parent.close()
