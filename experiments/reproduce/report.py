"""The reproduction report: Markdown (readable on GitHub) with the figures, and the same as JSON."""

from __future__ import annotations

import json
from pathlib import Path

from experiments.reproduce.findings import Finding
from experiments.reproduce.plan import Run

MARK = {
    "held": "✅ held",
    "not held": "❌ not held",
    "inconclusive": "❔ inconclusive",
    "underpowered": "🔍 underpowered",
}


def _table(columns: list[str], rows: list[list[str]]) -> list[str]:
    return [
        "| " + " | ".join(columns) + " |",
        "|" + "---|" * len(columns),
        *("| " + " | ".join(str(c) for c in row) + " |" for row in rows),
    ]


def markdown(findings: list[Finding], runs: list[Run], records: dict, meta: dict) -> str:
    lines = [
        f"# The thesis on graspbench data ({meta['scale']} scale)",
        "",
        f"Produced by `{meta['command']}` — {meta['date']}, graspbench {meta['version']} "
        f"(git {meta['git']}), {meta['machine']}; {len(runs)} harness runs, "
        f"{meta['wall_min']:.1f} min of work in all (per step in `timings.json`; the datasets were already "
        "recorded, except the planner trials of table 3.11).",
        "",
        "Every number below comes from a result record in the output folder's `records/`, written by the "
        "evaluation harness (`graspbench evaluate`; each run's command is listed at the end, and rerunning "
        "the command above reuses the records and only rewrites this page); intervals are 95 % over the "
        "folds / hold-outs with Nadeau & Bengio's corrected variance. A claim *A > B* is **held** when the "
        "one-sided 95 % lower bound of A − B is above 0, **not held** when the upper bound is below 0, else "
        "**inconclusive**; *A ≥ B* is a non-inferiority test with a 0.02 margin (not held only when the upper "
        "bound is below −0.02). A finding of several sub-claims holds when every one holds and fails when "
        "Holm's correction across them still rejects one (family-wise 5 %). Each sub-claim states its minimal "
        "detectable difference at 80 % power (a true difference that large beyond the claim's threshold "
        "would come out held four times in five) beside the thesis' own effect, where the thesis gives a "
        "number. An undecided finding is **underpowered** when every sub-claim that does not hold is undecided "
        "on its own with a detectable difference above twice the thesis' effect (beyond the claim's threshold): "
        "the data could not have seen what the thesis reports, and the sub-claim says about how many grasps "
        "would. Every table shows the task's floors: `floor-majority` (chance, "
        "measured; 0.5 under balanced accuracy) and `floor-joints` (the best learner on the joint angles alone, "
        "no touch). The records under `records/` are committed; `graspbench reproduce thesis --out docs/thesis` "
        "rebuilds this page from them byte for byte without running anything. The thesis measured real "
        "robots and its own simulation; graspbench's data is the PyBullet rig's recipes "
        f"({', '.join(meta['datasets'])}): the comparison is of findings, not of numbers.",
        "",
        "## Findings",
        "",
        *_table(
            ["finding", "thesis", "verdict", "claim tested"],
            [[f"[{f.title}](#{f.id})", f.thesis, MARK[f.verdict], f.claim] for f in findings],
        ),
        "",
    ]
    for f in findings:
        lines += [
            f'<a id="{f.id}"></a>',
            f"## {f.title} — {MARK[f.verdict]}",
            "",
            f"*Thesis ({f.thesis}):* “{f.quote}”",
            "",
            f"*Claim tested:* {f.claim}.",
            "",
            *_table(f.columns, f.rows),
            "",
        ]
        for name in [f.figure] if isinstance(f.figure, str) else f.figure or []:
            lines += [f"![{f.title}]({name})", ""]
        lines += [f"**Statistic.** {f.statistic}.", ""]
        if f.note:
            lines += [f"*Note.* {f.note}", ""]
        if f.runs:
            lines += ["Runs: " + ", ".join(f"`{k}`" for k in f.runs) + ".", ""]
    lines += [
        "## Runs",
        "",
        *_table(
            ["run", "command", "units", "failed", "wall s"],
            [
                [
                    r.key,
                    f"`{r.command()}`",
                    str(len(records[r.key]["units"])),
                    str(len(records[r.key]["failed"])),
                    f"{records[r.key]['run']['wall_s']:.0f}",
                ]
                for r in runs
            ],
        ),
        "",
    ]
    if meta.get("rig"):
        lines += [f"Table 3.11's grasps: `{meta['rig']}`.", ""]
    return "\n".join(lines)


def write(findings: list[Finding], runs: list[Run], records: dict, meta: dict, out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    (out / "findings.json").write_text(
        json.dumps({"meta": meta, "findings": [f.to_dict() for f in findings]}, indent=1, allow_nan=True) + "\n"
    )
    path = out / "README.md"
    path.write_text(markdown(findings, runs, records, meta))
    return path
