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

import json
from pathlib import Path

from graspbench.errors import DatasetError, TaskError

REPRODUCTIONS = ("thesis",)


def reproduce(
    name: str = "thesis",
    *,
    scale: str | None = None,
    out: str | Path = "reproduce-thesis",
    jobs: int = 2,
    backend: str | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    draw: bool = True,
) -> Path:
    """Run the reproduction ``name`` at ``scale`` into ``out``; returns the report's path. ``scale``
    defaults to the one ``out`` already holds (:func:`scale_for`), else small; another is refused.

    ``backend`` defaults to ``loky`` at the small scale and ``dask`` (``scheduler``, or a local
    cluster of ``jobs`` workers) at the full one. ``draw=False`` leaves the PNG figures as they are
    (:func:`check` compares the page, not the figures).
    """
    from experiments.reproduce import figures, report
    from experiments.reproduce.findings import all_findings
    from experiments.reproduce.plan import thesis_runs
    from experiments.reproduce.runner import Timings, episode_facts, run_all, variable_selection
    from graspbench.utils.provenance import cpu_info, provenance

    if name not in REPRODUCTIONS:
        raise TaskError(f"unknown reproduction {name!r}; expected one of {', '.join(REPRODUCTIONS)}")
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise DatasetError(f"{out}: exists and is not a folder; pass another --out")
    scale = scale_for(out, scale)
    (out / "records").mkdir(parents=True, exist_ok=True)
    (out / "records" / SCALE_FILE).write_text(scale + "\n")  # before any record: an interrupted run keeps it
    backend = backend or ("dask" if scale == "full" else "loky")
    prov = provenance()  # before anything is written: the report names the code as it was when it started
    runs = thesis_runs(scale)
    timings = Timings(out / "timings.json")
    before = dict(timings.seconds)
    records = run_all(runs, scale, out, timings, jobs=jobs, backend=backend, scheduler=scheduler, progress=progress)
    episodes = episode_facts(scale, out, jobs=jobs, progress=progress, timings=timings)
    selection = variable_selection(scale, out, jobs=jobs, progress=progress, timings=timings)
    m = prov["machine"]
    datasets = sorted({f"{r['task']['dataset']} ({r['dataset']['fingerprint']})" for r in records.values()})
    meta = {
        "scale": scale,
        "command": f"graspbench reproduce {name} --scale {scale} --out {out} --jobs {jobs}",
        "date": prov["date"][:10],
        "version": prov["packages"]["graspbench"],
        "git": _short_hash(prov["git"]),
        "machine": f"{m['cpus']} CPUs ({cpu_info()['model']}), {m['platform']}, Python {m['python']}",
        "datasets": datasets,
        "wall_min": timings.total() / 60,
        "rig": f"{episodes['planner']['dataset']}: {len(episodes['planner']['held'])} grasps",
    }
    meta_path = out / "records" / "meta.json"
    if timings.seconds == before and meta_path.exists():  # nothing re-run: the page is rebuilt as it was made
        meta = json.loads(meta_path.read_text())
    else:
        meta_path.write_text(json.dumps(meta, indent=1) + "\n")
    findings = all_findings(records, episodes, selection)
    if draw:
        figures.all_figures(records, out)
    return report.write(findings, runs, records, meta, out)


SCALE_FILE = "scale"  # <out>/records/scale: the scale a reproduction folder was started at


def scale_for(out: str | Path, given: str | None) -> str:
    """The scale to run in ``out``: ``given``, else that of the reproduction already there (the scale file
    written before its first record, or a finished page's meta.json), else small. A scale other than the
    one ``out`` holds is refused: its records would be replaced by another plan's."""
    records = Path(out) / "records"
    held = None
    if (records / SCALE_FILE).exists():
        held = (records / SCALE_FILE).read_text().strip()
    elif (records / "meta.json").exists():
        held = json.loads((records / "meta.json").read_text()).get("scale")
    if given and held and given != held:
        raise DatasetError(
            f"{out}: holds a {held}-scale reproduction; pass --scale {held}, or another --out for {given}"
        )
    return given or held or "small"


PAGE = ("README.md", "findings.json")  # what a rebuild from the committed records must reproduce byte for byte


def check(out: str | Path, *, rebuilt: dict[str, bytes] | None = None) -> list[str]:
    """Rebuild the report in ``out`` from its committed records alone (nothing is run: a missing record
    is an error; the figures are not drawn) in a scratch folder; returns the files of :data:`PAGE` whose
    bytes differ. ``rebuilt`` (what :func:`rebuild` gave for the same records) skips the rebuild."""
    out = Path(out)
    built = rebuild(out) if rebuilt is None else rebuilt
    return [f for f in PAGE if built[f] != (out / f).read_bytes()]


def rebuild(out: str | Path) -> dict[str, bytes]:
    """The bytes of every file of :data:`PAGE` rebuilt from the records committed in ``out`` (see :func:`check`)."""
    import shutil
    import tempfile

    from experiments.reproduce.plan import SELECTION_HOLDOUTS, thesis_runs
    from experiments.reproduce.runner import EPISODES, SELECTION, matches
    from graspbench.harness.results import load as load_record

    out = Path(out)
    meta_path = out / "records" / "meta.json"
    for needed in (meta_path, out / "timings.json", out / "records" / EPISODES, out / "records" / SELECTION):
        if not needed.exists():
            raise DatasetError(f"{needed}: no such file; {out} holds no committed reproduction")
    scale = json.loads(meta_path.read_text())["scale"]

    missing = [r.key for r in thesis_runs(scale) if not (out / "records" / f"{r.key}.json.gz").exists()]
    if missing:
        raise DatasetError(f"{out / 'records'}: no record {missing[0]}.json.gz ({len(missing)} missing)")
    for r in thesis_runs(scale):
        if not matches(load_record(out / "records" / f"{r.key}.json.gz"), r):
            raise DatasetError(f"{out / 'records' / r.key}.json.gz: not the record of `{r.command()}`")
    if json.loads((out / "records" / SELECTION).read_text()).get("holdouts") != SELECTION_HOLDOUTS[scale]:
        raise DatasetError(f"{out / 'records' / SELECTION}: not the {scale} scale's variable selection")
    with tempfile.TemporaryDirectory() as tmp:
        scratch = Path(tmp) / out.name
        shutil.copytree(out / "records", scratch / "records")
        shutil.copy2(out / "timings.json", scratch / "timings.json")
        reproduce(scale=scale, out=scratch, progress=False, draw=False)
        return {f: (scratch / f).read_bytes() for f in PAGE}


def _short_hash(git: str | None) -> str:
    if not git:
        return "unknown (not a git checkout)"
    return git[:12] + ("+dirty" if git.endswith("+dirty") else "")
