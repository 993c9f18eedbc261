"""The leaderboard page: a static site rendered from result records only (``graspbench leaderboard build``).

``index.html`` holds one table per track, as each task's file declares it (its ``[track]`` title,
in the tracks' order; tasks of no known track under "Other tasks"): a row per predictor, a column per task with the
main score's mean, its 95 % interval (a t-interval with Nadeau and Bengio's corrected variance for
records of metric version 2, named on the page) and the repeats it used of those the task stores,
the best entry of each task in bold, the floors (no touch) as reference rows with the lift of the
best entry over the best floor, ``*`` where an entry differs from the best significantly (the
harness's corrected resampled t-test on the same splits), the
modalities the predictor reads and a link to its card; where a task has test-time variants, each
cell also gives their mean. Every header sorts its table (a few lines
of inline script). Each (predictor, task) has a page with its card, every metric, the chosen
hyperparameters, the main score under each test-time variant (the sensor-shift track's sensors),
failed folds, provenance, what the sandbox isolated, and its ROC curve, P(stable)
distributions and reliability diagram (:mod:`graspbench.harness.plots`). Nothing is fetched from the
internet and nothing needs a server: the files open from disk. Scores are read from the records'
summaries (the variants' mean is the plain mean of theirs); the significance marks are the records'
own paired test.
"""

from __future__ import annotations

import html
import json
import re
import shutil
from collections import defaultdict
from pathlib import Path

import numpy as np

from graspbench.harness.metrics import METRICS
from graspbench.harness.results import data_generation, main_score, paired
from graspbench.harness.results import load as load_record
from graspbench.harness.tasks import all_tasks, tracks
from graspbench.hub.download import describe_generation

OTHER = "Other tasks"


STYLE = """body{font-family:system-ui,sans-serif;margin:2em;max-width:110em;color:#222}
table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #ccc;padding:.3em .6em;text-align:right}
th{background:#f2f2f2;cursor:pointer;user-select:none}td.name,th.name{text-align:left}
td.best{font-weight:bold}.sig{color:#b00}tr.floor td{background:#f7f7f2;color:#555}small.lift{font-weight:normal}
small{color:#666}figure.plot{display:inline-block;margin:.5em;border:1px solid #ddd}"""

SORT = """<script>
document.querySelectorAll("table.board").forEach(function (table) {
  table.querySelectorAll("th").forEach(function (th, col) {
    th.addEventListener("click", function () {
      var body = table.tBodies[0], rows = Array.from(body.rows);
      var desc = th.dataset.order !== "desc";
      rows.sort(function (a, b) {
        var x = a.cells[col].dataset.sort, y = b.cells[col].dataset.sort;
        var nx = parseFloat(x), ny = parseFloat(y);
        var c = (isNaN(nx) || isNaN(ny)) ? String(x).localeCompare(String(y)) : nx - ny;
        return desc ? -c : c;
      });
      rows.forEach(function (r) { body.appendChild(r); });
      table.querySelectorAll("th").forEach(function (h) { delete h.dataset.order; });
      th.dataset.order = desc ? "desc" : "asc";
    });
  });
});
</script>"""


def _page(title: str, body: str) -> str:
    return (
        f"<!doctype html><html lang=en><head><meta charset=utf-8><title>{html.escape(title)}</title>"
        f"<style>{STYLE}</style></head><body>{body}</body></html>\n"
    )


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.-]+", "-", text).strip("-")


def _track(record: dict, known: dict) -> str:
    """The title of the track the record's task declares (its task file's ``[track]``), else "Other tasks"."""
    track = record["task"].get("track") or ""
    if not track:  # a record of a task version from before tracks were declared: look its id up
        task = all_tasks().get(record["task"]["id"])
        track = task.track if task else ""
    return known[track].title if track in known else (track or OTHER)


def _entry_name(record: dict) -> str:
    card = record["predictor"]["card"]
    return f"{card['name']} {card['version']}"


def _entry_file(record: dict) -> str:
    return f"entries/{_slug(record['task']['id'].removeprefix('graspbench/'))}--{_slug(_entry_name(record))}.html"


def _is_floor(record: dict) -> bool:
    return record["predictor"]["card"].get("kind") == "floor"


def _marks(records: list[dict]) -> dict[int, str]:
    """Per record (by id): "best", "*" (differs from the best at p < 0.05), "" or "floor". The
    floors are reference rows: never ranked best, each marked against the best like any entry.
    Best is chosen among the entries scored on the most repeats any entry of the task has (one
    scored on 1 of 10 repeats has a wider interval, and its mean is not the same estimate)."""
    full = _full_repeats(records)
    ranked = sorted(
        records,
        key=lambda r: (
            _is_floor(r) or r["splits"]["repeats"] < full,
            _is_floor(r),
            -np.nan_to_num(main_score(r)["mean"], nan=-np.inf),
        ),
    )
    best = ranked[0]
    out = {id(best): "best" if not _is_floor(best) else "floor"}
    for r in ranked[1:]:
        if r["splits"]["digest"] != best["splits"]["digest"]:  # another dataset version: no paired test
            out[id(r)] = "other splits"
            continue
        p = paired(best, r)["p"]
        out[id(r)] = ("floor " if _is_floor(r) else "") + ("*" if np.isfinite(p) and p < 0.05 else "")
    return out


def _interval(s: dict, metric: str, digits: int = 3) -> str:
    """A score's 95 % interval as shown: within the metric's range (a t interval over few repeats
    reaches past 0 or 1), or that there is none (a single test fold: no spread to estimate)."""
    if not (np.isfinite(s.get("low", np.nan)) and np.isfinite(s.get("high", np.nan))):
        return "no interval (a single score)"
    lo, hi = METRICS[metric].bounds if metric in METRICS else (-np.inf, np.inf)
    return f"[{max(s['low'], lo):.{digits}f}, {min(s['high'], hi):.{digits}f}]"


def _standing(record: dict) -> str:
    return describe_generation(record["task"]["dataset"], data_generation(record))  # the signed task's dataset


def _ranked_copy(records: list[dict]) -> tuple[list[dict], list[dict]]:
    """A task's records split into those ranked together and the rest, shown but never ranked,
    marked best or compared. Ranked are the records on one reference copy of the dataset: the one
    most entries (floors aside) were scored on, the newer on a tie, so that a re-scoring under way
    (a floor already on the new copy) does not unrank the rest; when none is on reference data (a
    board of a user's own recording), those on the copy (the same bytes) most of them share."""

    def copy_of(r):
        g = data_generation(r)
        return ("reference", g) if g is not None else ("other", r["dataset"]["fingerprint"])

    copies = {id(r): copy_of(r) for r in records}
    counts: dict[tuple, list[int]] = defaultdict(lambda: [0, 0])
    for r in records:
        counts[copies[id(r)]][0] += not _is_floor(r)
        counts[copies[id(r)]][1] += 1
    references = [c for c in counts if c[0] == "reference"]
    pool = references or list(counts)
    chosen = max(pool, key=lambda c: (counts[c][0], counts[c][1], -c[1] if c[0] == "reference" else 0))
    return [r for r in records if copies[id(r)] == chosen], [r for r in records if copies[id(r)] != chosen]


def _full_repeats(records: list[dict]) -> int:
    """The most repeats any entry (floors aside, unless there are only floors) of a task was scored on."""
    entries = [r for r in records if not _is_floor(r)] or records
    return max(r["splits"]["repeats"] for r in entries)


def _lift(records: list[dict]) -> str:
    full = _full_repeats(records)
    floors = [r for r in records if _is_floor(r)]
    others = [r for r in records if not _is_floor(r) and r["splits"]["repeats"] >= full]  # as best is chosen
    if not floors or not others:
        return "no floor filed" if not floors else ""
    f = max(floors, key=lambda r: main_score(r)["mean"])
    o = max(others, key=lambda r: main_score(r)["mean"])
    fm, om = main_score(f)["mean"], main_score(o)["mean"]
    return (
        f"floor {fm:.3f} ({html.escape(f['predictor']['name'])}), best {om:.3f} "
        f"({html.escape(o['predictor']['name'])}), lift {om - fm:+.3f}"
    )


def _variant_mean(record: dict) -> float | None:
    """The main score's mean over the record's test-time variants (every other sensor on the
    sensor-shift track, each withheld modality on partial observation), or None without variants."""
    main = record["task"]["main_score"]
    values = [
        next(iter(tagged.values()))[main]["mean"]
        for tagged in record.get("variant_summary", {}).values()
        if main in next(iter(tagged.values()), {})
    ]
    return float(np.mean(values)) if values else None


def _board(track: str, records: list[dict]) -> str:
    tasks = sorted({r["task"]["id"] for r in records})
    by_entry: dict[str, dict[str, dict]] = defaultdict(dict)
    for r in records:
        by_entry[_entry_name(r)][r["task"]["id"]] = r
    marks, lifts = {}, {}
    for task in tasks:
        ranked, other = _ranked_copy([r for r in records if r["task"]["id"] == task])
        marks.update(_marks(ranked))
        marks.update({id(r): "other data" for r in other})
        on_other = "" if data_generation(ranked[0]) == 0 else f"ranked on {html.escape(_standing(ranked[0]))}"
        lifts[task] = "; ".join(part for part in (_lift(ranked), on_other) if part)
    head = "".join(
        f"<th title='{html.escape(t)}'>{html.escape(t.removeprefix('graspbench/'))}<br>"
        f"<small>{html.escape(next(r for r in records if r['task']['id'] == t)['task']['main_score'])}</small><br>"
        f"<small class=lift>{lifts[t]}</small></th>"
        for t in tasks
    )
    rows = []

    def order(item):  # by the mean main score over the entry's tasks, best first; floors last
        name, per_task = item
        means = [main_score(r)["mean"] for r in per_task.values() if np.isfinite(main_score(r)["mean"])]
        return (any(_is_floor(r) for r in per_task.values()), -(np.mean(means) if means else -np.inf), name)

    floors_last = sorted(by_entry.items(), key=order)
    for entry, per_task in floors_last:
        first = next(iter(per_task.values()))
        cells = []
        for t in tasks:
            r = per_task.get(t)
            if r is None:
                cells.append("<td data-sort='-1'>&ndash;</td>")
                continue
            s = main_score(r)
            mark = marks[id(r)]
            sig = (
                "<span class=sig>*</span>"
                if mark.endswith("*")
                else (" <small>(other splits: not compared)</small>" if mark == "other splits" else "")
            )
            if mark == "other data":
                sig = f" <small class=other-data>({html.escape(_standing(r))}: not ranked)</small>"
            used = f"{r['splits']['repeats']}/{r['splits'].get('repeats_stored', r['splits']['repeats'])}"
            shifted = _variant_mean(r)
            cells.append(
                f"<td class='{'best' if mark == 'best' else ''}' data-sort='{s['mean']:.6f}'>"
                f"<a href='{_entry_file(r)}'>{s['mean']:.3f}</a>{sig}<br>"
                f"<small>{_interval(s, r['task']['main_score'])}</small><br><small>{used} repeats</small>"
                + (f"<br><small class=variants>variants {shifted:.3f}</small>" if shifted is not None else "")
                + "</td>"
            )
        mods = ", ".join(first["predictor"]["card"]["modalities"]) or "nothing"
        floor = _is_floor(first)
        label = f"{html.escape(entry)}" + (" <small>(floor)</small>" if floor else "")
        rows.append(
            f"<tr class='{'floor' if floor else ''}'><td class=name data-sort='{html.escape(entry)}'>"
            f"<a href='{_entry_file(first)}'>{label}</a></td>{''.join(cells)}"
            f"<td class=name data-sort='{mods}'>{mods}</td></tr>"
        )
    intervals = sorted({main_score(r).get("interval", "percentile 95% over repeats") for r in records})
    return (
        f"<h2>{html.escape(track)}</h2><p><small>interval: {html.escape('; '.join(intervals))}; the repeats an "
        f"entry was scored on, of those the task stores; floors (no touch) are reference rows"
        + (
            "; <i>variants</i>: the mean main score of the same models on the held-out grasps changed at test "
            "time (through each other sensor, with a modality withheld; each one on the entry's page)"
            if any(_variant_mean(r) is not None for r in records)
            else ""
        )
        + "</small></p>"
        f"<table class=board><thead><tr><th class=name>predictor</th>{head}"
        f"<th class=name>modalities</th></tr></thead><tbody>{''.join(rows)}</tbody></table>"
    )


def _entry_page(record: dict, out: Path, *, figures: bool = True) -> str:
    from leaderboard.svg import entry_figures

    name = _entry_name(record)
    page = out / _entry_file(record)
    drawn = entry_figures(record) if figures else {}
    card = record["predictor"]["card"]
    card_rows = "".join(
        f"<tr><td class=name>{html.escape(k)}</td><td class=name>{html.escape(str(v))}</td></tr>"
        for k, v in card.items()
    )
    summary = next(iter(record["summary"].values()))
    metric_rows = "".join(
        f"<tr><td class=name>{m}</td><td>{s['mean']:.4f}</td><td>{s['std']:.4f}</td>"
        f"<td>{_interval(s, m, 4)}</td><td>{s['n']}</td></tr>"
        for m, s in summary.items()
    )
    main = record["task"]["main_score"]
    variant_rows = "".join(
        f"<tr><td class=name>{html.escape(v)}</td><td>{s[main]['mean']:.4f}</td>"
        f"<td>{_interval(s[main], main, 4)}</td></tr>"
        for v, tagged in sorted(record.get("variant_summary", {}).items())
        for s in [next(iter(tagged.values()))]
        if main in s
    )
    variants = (
        f"<h2>Under each test-time variant</h2><p><small>{html.escape(main)} of the same fitted models, the held-out "
        f"grasps changed at test time (another sensor, a modality withheld)</small></p><table><tr>"
        f"<th class=name>variant</th><th>mean</th><th>95% interval</th></tr>{variant_rows}</table>"
        if variant_rows
        else ""
    )
    params = defaultdict(int)
    for u in record["units"]:
        if u["status"] == "ok":
            params[json.dumps(u.get("params", {}), sort_keys=True)] += 1
    param_rows = "".join(
        f"<tr><td class=name>{html.escape(p)}</td><td>{n}</td></tr>"
        for p, n in sorted(params.items(), key=lambda kv: -kv[1])
    )
    prov = record.get("provenance", {})
    sub = record.get("submission", {})
    provenance_block = {
        "provenance": prov,
        "submission": sub,
        "verification": record.get("verification", {}).get("digest"),
    }
    imgs = "".join(f"<figure class=plot data-figure='{n}'>{svg}</figure>" for n, svg in drawn.items())
    body = (
        f"<p><a href='../index.html'>&larr; leaderboard</a></p><h1>{html.escape(name)}</h1>"
        f"<p>task <b>{html.escape(record['task']['id'])}</b> on {html.escape(_standing(record))}, fingerprint "
        f"<code>{record['dataset']['fingerprint']}</code>, {record['splits']['units']} units over "
        f"{record['splits']['repeats']} repeats; {len(record['failed'])} failed folds</p>"
        f"<h2>Figures</h2>{imgs}"
        f"<h2>Scores</h2><table><tr><th class=name>metric</th><th>mean</th><th>std</th><th>95% interval</th>"
        f"<th>n</th></tr>{metric_rows}</table>{variants}"
        f"<h2>Card</h2><table>{card_rows}</table>"
        f"<h2>Chosen hyperparameters</h2><table><tr><th class=name>params</th><th>folds</th></tr>{param_rows}</table>"
        f"<h2>Provenance</h2><pre>{html.escape(json.dumps(provenance_block, indent=1))}</pre>"
    )
    page.write_text(_page(f"{name} on {record['task']['id']}", body))
    return str(page)


def records_in(folder: str | Path) -> list[dict]:
    """Every record under ``folder`` (plain or gzipped JSON), outside its ``tasks/``."""
    folder = Path(folder)
    paths = sorted([*folder.rglob("*.json"), *folder.rglob("*.json.gz")])
    return [load_record(p) for p in paths if "tasks" not in p.relative_to(folder).parts]


def build_site(
    records: list[dict], out: str | Path, *, title: str = "graspbench leaderboard", figures: bool = True
) -> Path:
    """Write the site for ``records`` into ``out`` (replacing an older build there); returns index.html.
    ``figures=False`` leaves the entry pages without their figures (four inline SVGs per record,
    :mod:`leaderboard.svg`), for a check of the tables alone."""
    out = Path(out)
    staging = out.with_name(out.name + ".building")
    shutil.rmtree(staging, ignore_errors=True)
    (staging / "entries").mkdir(parents=True)
    known = tracks()
    grouped: dict[str, list[dict]] = defaultdict(list)
    for r in records:
        grouped[_track(r, known)].append(r)
        _entry_page(r, staging, figures=figures)
    order = (
        [t.title for t in known.values()] + sorted(set(grouped) - {t.title for t in known.values()} - {OTHER}) + [OTHER]
    )
    boards = "".join(_board(name, grouped[name]) for name in order if name in grouped)
    intro = (
        f"<h1>{html.escape(title)}</h1><p>{len(records)} records. Each cell: mean main score over repeats and its "
        f"95% interval (named above each table), the repeats it used of the task's; <b>bold</b>: the best entry of the "
        f"task; floors are reference rows, and each task's header gives the best floor and the lift over it; "
        f"<span class=sig>*</span>: differs from the best "
        f"at p &lt; 0.05 (corrected resampled t-test on the same splits). Click a header to sort.</p>"
    )
    (staging / "index.html").write_text(_page(title, intro + (boards or "<p>No records yet.</p>") + SORT))
    if out.exists():
        shutil.rmtree(out)
    staging.replace(out)
    return out / "index.html"
