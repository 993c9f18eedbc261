"""``graspbench reproduce thesis``: chapters 3-5 of the thesis re-run through the harness, with verdicts.

:func:`reproduce` runs every experiment of :func:`~experiments.reproduce.plan.thesis_runs` with
:func:`graspbench.harness.evaluate` (records under ``<out>/records``, resumable), records the unselected
planner grasps table 3.11 needs, tests each finding (:mod:`~experiments.reproduce.findings`) and
writes ``<out>/README.md`` (tables side by side with the thesis, figures, verdicts and the
command of every run) and ``<out>/findings.json``.

Modules: :mod:`.plan` (the runs of each scale), :mod:`.runner` (running them, the datasets),
:mod:`.findings` (the verdicts), :mod:`.thesis` (the thesis' numbers), :mod:`.figures`, :mod:`.report`.
"""

from __future__ import annotations

from pathlib import Path

from graspbench.errors import DatasetError, TaskError

REPRODUCTIONS = ("thesis",)


def reproduce(
    name: str = "thesis",
    *,
    scale: str = "small",
    out: str | Path = "reproduce-thesis",
    jobs: int = 2,
    backend: str | None = None,
    scheduler: str | None = None,
    progress: bool = True,
) -> Path:
    """Run the reproduction ``name`` at ``scale`` into ``out``; returns the report's path.

    ``backend`` defaults to ``loky`` at the small scale and ``dask`` (``scheduler``, or a local
    cluster of ``jobs`` workers) at the full one.
    """
    from experiments.reproduce import figures, report
    from experiments.reproduce.findings import all_findings
    from experiments.reproduce.plan import thesis_runs
    from experiments.reproduce.runner import Timings, planner_trials, run_all
    from graspbench.utils.provenance import provenance

    if name not in REPRODUCTIONS:
        raise TaskError(f"unknown reproduction {name!r}; expected one of {', '.join(REPRODUCTIONS)}")
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise DatasetError(f"{out}: exists and is not a folder; pass another --out")
    backend = backend or ("dask" if scale == "full" else "loky")
    prov = provenance()  # before anything is written: the report names the code as it was when it started
    runs = thesis_runs(scale)
    timings = Timings(out / "timings.json")
    records = run_all(runs, scale, out, timings, jobs=jobs, backend=backend, scheduler=scheduler, progress=progress)
    with timings.step("data:sim-planner-unselected"):
        planner = planner_trials(scale, out, jobs=jobs, progress=progress)
    with timings.step("findings and figures"):
        findings = all_findings(records, planner)
        figures.all_figures(records, out)
    m = prov["machine"]
    datasets = sorted({f"{r['task']['dataset']} ({r['dataset']['fingerprint']})" for r in records.values()})
    meta = {
        "scale": scale,
        "command": f"graspbench reproduce {name} --scale {scale} --out {out} --jobs {jobs}",
        "date": prov["date"],
        "version": prov["packages"]["graspbench"],
        "git": _short_hash(prov["git"]),
        "machine": f"{m['cpus']} CPUs, {m['platform']}, Python {m['python']}",
        "datasets": datasets,
        "wall_min": timings.total() / 60,
        "rig": f"{planner.root.name}: {len(planner)} grasps",
    }
    return report.write(findings, runs, records, meta, out)


def _short_hash(git: str | None) -> str:
    if not git:
        return "unknown (not a git checkout)"
    return git[:12] + ("+dirty" if git.endswith("+dirty") else "")
