"""Run one fold's work under a time and memory limit, in a forked child the parent can stop.

Without limits the work runs in the calling process (no fork cost). With limits, the child does
the work and sends back its result; the parent polls the child's resident memory
(``/proc/<pid>/status``) and the clock, and kills it when either limit is passed. The parent then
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


def _rss_mb(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return 0.0


def _child(conn, fn, args):
    try:
        conn.send((True, fn(*args)))
    except BaseException as exc:  # noqa: BLE001 - everything the work raises is the fold's failure
        conn.send((False, describe(exc)))
    finally:
        conn.close()


def describe(exc: BaseException) -> str:
    """``Type: first line`` of an exception, with the innermost frame's file and line."""
    tb = traceback.extract_tb(exc.__traceback__)
    where = f" ({os.path.basename(tb[-1].filename)}:{tb[-1].lineno})" if tb else ""
    first = (str(exc).strip().splitlines() or [""])[0]
    return f"{type(exc).__name__}: {first}{where}"


def run_limited(fn, args=(), *, time_limit: float | None = None, memory_limit_mb: float | None = None,
                poll: float = 0.02) -> tuple[bool, object]:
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
        while True:
            if parent.poll(poll):
                try:
                    return parent.recv()
                except EOFError:
                    break
            if not proc.is_alive() and not parent.poll(0):
                break
            peak = max(peak, _rss_mb(proc.pid))
            if memory_limit_mb is not None and peak > memory_limit_mb:
                proc.kill()
                return False, f"exceeded the memory limit of {memory_limit_mb:g} MB (resident {peak:.0f} MB)"
            if time_limit is not None and time.perf_counter() - start > time_limit:
                proc.kill()
                return False, f"exceeded the time limit of {time_limit:g} s"
        return False, f"the fold's process died (exit code {proc.exitcode})"
    finally:
        proc.join(5)
        parent.close()
