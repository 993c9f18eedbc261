"""Result records: every fold's predictions with their provenance, scored and re-scorable.

A record is one JSON file (``graspbench/result-v1``). It stores, per unit of the task's splits, the
test episodes, their labels, the predicted classes and P(stable) (and the same under every
test-time variant, such as pose noise), the hyperparameters the inner loop chose and the fit and
predict times, or the failure message. Scores are *derived*: :func:`rescore` recomputes them from
the stored predictions, so a new metric applies to old records without re-running anything.

Summaries follow the protocol: with several repeats, a repeat's score is the mean of its folds and
the spread is over repeats; with one repeat, over folds. Learning-curve units are summarised per
training size (``tag``).
"""

from __future__ import annotations

import base64
import gzip
import json
from collections import defaultdict
from pathlib import Path

import numpy as np
from scipy import special, stats

from graspbench.errors import DatasetError
from graspbench.harness.metrics import METRICS, corrected_ttest, fold_scores, many_fold_scores, summarise
from graspbench.utils.files import write_text_atomic

FORMAT = "graspbench/result-v2"
FORMATS = ("graspbench/result-v1", FORMAT)  # v1 records read as metric version 1
# How a record's summary is computed from its predictions. A record stores the version and the
# metric names it was scored with, and is always re-checked with them, so adding a metric or
# changing an interval breaks no filed record; moving a record to the current version is the
# explicit `graspbench leaderboard rescore`.
#   1: every metric, 95 % percentile interval of the per-repeat scores
#   2: the record's metric names, 95 % t-interval with Nadeau and Bengio's corrected variance over
#      the units (J - 1 degrees of freedom), the standard deviation over repeats beside it
METRIC_VERSION = 2
# A shipped record's P(stable) is stored as the float32 of its logit (:func:`compacted`): the ranks
# of probabilities crowded near 0, 0.5 or 1 survive (a grid on P tied them), four bytes a value
# packed. Records packed as v1 (P on a 1/32768 grid, two bytes) still read.
PACKED = "graspbench/packed-arrays-v2"
PACKED_V1 = "graspbench/packed-arrays-v1"
PACKED_READ = (PACKED_V1, PACKED)
_V1_GRID = 2**15


def unit_scores(unit: dict, variant: str | None = None) -> dict[str, float] | None:
    """Every metric of one unit (``None`` for a failed unit), by scikit-learn's metrics fold by fold:
    the reference that the vectorised scores of :func:`summary` and :func:`unit_values` are tested
    against (tests/leaderboard/test_shipped_records.py)."""
    if unit["status"] != "ok":
        return None
    pred = unit["variants"][variant] if variant else unit
    return fold_scores(np.asarray(unit["y"]), np.asarray(pred["pred"]), np.asarray(pred["p"]))


def unit_values(record: dict, metric: str, variant: str | None = None) -> np.ndarray:
    """``metric`` of every unit of ``record`` (or of its ``variant``), in unit order; NaN where a
    unit failed or the metric is undefined (an AUC on a one-class fold)."""
    return _units_scores(record["units"], variant, [metric])[metric]


def _units_scores(units: list[dict], variant: str | None, names: list[str]) -> dict[str, np.ndarray]:
    """``{metric: one value per unit}`` of ``units`` in one vectorised pass
    (:func:`~graspbench.harness.metrics.many_fold_scores`); NaN for a failed unit."""
    ok = [i for i, u in enumerate(units) if u["status"] == "ok"]
    chosen = [units[i]["variants"][variant] if variant else units[i] for i in ok]
    # a label metric reads no P(stable) and a probability metric no class: either may be absent
    many = many_fold_scores(
        [units[i]["y"] for i in ok], [c.get("pred") for c in chosen], [c.get("p") for c in chosen], names
    )
    out = {}
    for m in names:
        full = np.full(len(units), np.nan)
        full[ok] = many[m]
        out[m] = full
    return out


def _by_repeat(units: list[dict], scores: list[dict | None], metric: str) -> list[float]:
    per_repeat = defaultdict(list)
    for u, s in zip(units, scores):
        if s is not None:
            per_repeat[u["repeat"]].append(s[metric])
    if len(per_repeat) > 1:
        return [float(np.nanmean(v)) for _, v in sorted(per_repeat.items())]
    return [x for v in per_repeat.values() for x in v]  # one repeat: the spread is over folds


def metric_set(record: dict) -> dict:
    """The metric version and names a record was scored with (v1 records: version 1, every metric of then)."""
    return record.get("metrics") or {"version": 1, "names": list(METRICS)}


def _corrected(values: list[float], test_fraction: float) -> dict:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], float)
    if len(v) < 2:
        return {"low": float("nan"), "high": float("nan")}
    se = np.sqrt((1 / len(v) + test_fraction / (1 - test_fraction)) * v.var(ddof=1))
    half = float(stats.t.ppf(0.975, df=len(v) - 1)) * se
    return {"low": float(v.mean() - half), "high": float(v.mean() + half)}


def summary(record: dict, variant: str | None = None) -> dict:
    """``{tag: {metric: {mean, std, low, high, n, interval}}}`` from the stored predictions.

    Learning curves are summarised per training size (their tags); every other protocol over all
    its units under ``""``, and, where units carry a tag (the object a LOGO fold leaves out), per tag
    too. ``std`` is over repeats (over folds with one repeat); ``low``/``high`` as the record's
    metric version says (:data:`METRIC_VERSION`), named in ``interval``.
    """
    units = record["units"]
    chosen_set = metric_set(record)
    names = [m for m in chosen_set["names"] if m in METRICS]
    per_metric = _units_scores(units, variant, names)
    scores = [{m: float(per_metric[m][i]) for m in names} if u["status"] == "ok" else None for i, u in enumerate(units)]
    tags = sorted({u["tag"] for u in units if u["tag"]}, key=lambda t: (len(t), t))
    groups = {} if record["task"]["protocol"].get("kind") == "learning_curve" else {"": list(range(len(units)))}
    groups.update({tag: [i for i, u in enumerate(units) if u["tag"] == tag] for tag in tags})
    test_fraction = record["splits"]["test_fraction"]
    out = {}
    for tag, members in groups.items():
        chosen = [units[i] for i in members]
        out[tag] = {}
        for m in names:
            s = summarise(_by_repeat(chosen, [scores[i] for i in members], m))
            if chosen_set["version"] >= 2:
                per_unit = [scores[i][m] for i in members if scores[i] is not None]
                s.update(_corrected(per_unit, test_fraction), interval="corrected t 95% over units")
            else:
                s["interval"] = "percentile 95% over repeats"
            out[tag][m] = s
    return out


def rescore(record: dict, *, upgrade: bool = False) -> dict:
    """The record with ``summary`` (and each variant's) recomputed from its predictions, with the
    metric set it was scored with; ``upgrade`` scores it with today's (:data:`METRIC_VERSION`,
    every metric of :data:`~graspbench.harness.metrics.METRICS`)."""
    record = dict(record)
    if upgrade or "metrics" not in record and record.get("format", FORMAT) == FORMAT:
        record["metrics"] = {"version": METRIC_VERSION, "names": list(METRICS)}
        record["format"] = FORMAT
    record["summary"] = summary(record)
    variants = sorted({v for u in record["units"] if u["status"] == "ok" for v in u.get("variants", {})})
    record["variant_summary"] = {v: summary(record, v) for v in variants}
    record["failed"] = [
        {"unit": u["unit"], "repeat": u["repeat"], "fold": u["fold"], "message": u["message"]}
        for u in record["units"]
        if u["status"] != "ok"
    ]
    return record


def main_score(record: dict, tag: str | None = None) -> dict:
    s = record["summary"]
    return s[tag if tag is not None else next(iter(s))][record["task"]["main_score"]]


def compacted(record: dict) -> dict:
    """``record`` with every P(stable) in its stored form (:func:`stored_p`) and its summaries
    recomputed from those values (what the shipped leaderboard files: a score the record states is
    always the score of the predictions it stores)."""
    units = []
    for u in record["units"]:
        if u["status"] == "ok":
            u = {**u, "p": stored_p(u["p"]).tolist()}
            if "variants" in u:
                u["variants"] = {k: {**v, "p": stored_p(v["p"]).tolist()} for k, v in u["variants"].items()}
        units.append(u)
    return rescore({**record, "units": units})


def is_compact(record: dict) -> bool:
    """Whether every P(stable) of ``record`` is already in its stored form (packs without loss)."""
    for u in record["units"]:
        if u["status"] == "ok":
            for p in [u["p"], *(v["p"] for v in u.get("variants", {}).values())]:
                if not np.array_equal(stored_p(p), np.asarray(p, float)):
                    return False
    return True


def stored_p(p) -> np.ndarray:
    """P(stable) through its stored form, ``expit(float32(logit(p)))`` (scipy's). The logit's 24 bits
    keep probabilities apart wherever they crowd: near 0.5 a step of 1.5e-8 x |p - 0.5| (a Platt
    output of 0.49981 and 0.49982 stay apart, the 1/32768 grid tied them), near 0 or 1 a relative
    step in p or 1 - p of 6e-8 x |logit| (at most 2.2e-6 above 1e-16); 0 and 1 stay exact.
    Idempotent on every value tried (tests/graspbench/harness/test_harness.py), so a record in this
    form packs without loss."""
    return _from_logit(_to_logit(np.asarray(p, float)))


def _to_logit(p: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return special.logit(p).astype("<f4")


def _from_logit(v: np.ndarray) -> np.ndarray:
    v = v.astype(float)
    return np.where(v > 0, 1.0 - special.expit(-v), special.expit(v))  # 1/(1 + e^-v) rounds 1 - 1e-16 to 1


def _pack(values: list, how: str):
    """One array in the packed form when it packs without loss, else as it was. Written by hand:
    a few lines over numpy and base64, where a columnar format would split a record in files."""
    a = np.asarray(values)
    if how == "p":
        if a.dtype.kind != "f" or not np.all((a >= 0) & (a <= 1)):
            return values
        logit = _to_logit(a)
        if not np.array_equal(_from_logit(logit), a):
            return values  # not in its stored form (:func:`compacted`): kept exact
        kind, data = "logit32", logit
    elif how == "index" and a.size and a.dtype.kind in "iu" and a[0] >= 0 and np.all(np.diff(a) > 0):
        mask = np.zeros(int(a[-1]) + 1, bool)
        mask[a] = True
        kind, data = "mask", np.packbits(mask)  # a test fold's sorted episodes: a bit per dataset episode
    elif a.size and a.dtype.kind in "iu" and np.isin(a, (0, 1)).all():
        kind, data = "bits", np.packbits(a.astype(bool))
    elif a.dtype.kind in "iu" and (not a.size or (a.min() >= -(2**31) and a.max() < 2**31)):
        kind, data = "i32", a.astype("<i4")
    else:
        return values
    return {"packed": kind, "n": int(a.size), "data": base64.b64encode(data.tobytes()).decode()}


def _unpack(value):
    if not (isinstance(value, dict) and "packed" in value):
        return value
    raw, n = base64.b64decode(value["data"]), value["n"]
    if value["packed"] == "logit32":
        return _from_logit(np.frombuffer(raw, "<f4")).tolist()
    if value["packed"] == "u16":  # packed-arrays-v1
        return (np.frombuffer(raw, "<u2").astype(float) / _V1_GRID).tolist()
    if value["packed"] == "mask":
        return np.flatnonzero(np.unpackbits(np.frombuffer(raw, np.uint8))).astype(int).tolist()
    if value["packed"] == "bits":
        return np.unpackbits(np.frombuffer(raw, np.uint8))[:n].astype(int).tolist()
    return np.frombuffer(raw, "<i4").astype(int).tolist()


def _map_arrays(record: dict, fn) -> dict:
    """``record`` with ``fn(values, how)`` applied to every unit's per-episode arrays."""

    def one(d: dict) -> dict:
        d = dict(d)
        for key, how in (("episode_index", "index"), ("y", "class"), ("pred", "class"), ("p", "p")):
            if key in d:
                d[key] = fn(d[key], how)
        if "variants" in d:
            d["variants"] = {k: one(v) for k, v in d["variants"].items()}
        return d

    return {**record, "units": [one(u) for u in record["units"]]}


def save(record: dict, path: str | Path) -> Path:
    """Write a record as JSON; a ``.json.gz`` path is compact (what the shipped leaderboard stores):
    no indentation, gzip, and every unit's arrays packed where that loses nothing — labels and
    classes as bits, a fold's sorted episode indices as a bit mask (else int32), P(stable) as the
    float32 of its logit (:func:`compacted` puts it there, :func:`stored_p`). :func:`load` reads
    either back identically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.name.endswith(".gz"):
        packed = {**_map_arrays(record, _pack), "arrays": PACKED}
        blob = gzip.compress(json.dumps(packed, separators=(",", ":"), allow_nan=True).encode(), mtime=0)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_bytes(blob)
        tmp.replace(path)
        return path
    return write_text_atomic(path, json.dumps(record, indent=1, allow_nan=True))


def load(path: str | Path) -> dict:
    return load_with_packing(path)[0]


def load_with_packing(path: str | Path) -> tuple[dict, str | None]:
    """A stored record and how its arrays were packed (:data:`PACKED`, an older one, or None: unpacked)."""
    path = Path(path)
    try:
        text = gzip.decompress(path.read_bytes()).decode() if path.name.endswith(".gz") else path.read_text()
        record = json.loads(text)
    except FileNotFoundError:
        raise DatasetError(f"{path}: no such result record") from None
    except (OSError, ValueError, EOFError) as exc:
        raise DatasetError(f"{path}: unreadable result record ({exc})") from None
    if not isinstance(record, dict) or record.get("format") not in FORMATS:
        raise DatasetError(f"{path}: not a graspbench result record (format {FORMAT!r} expected)")
    arrays = record.pop("arrays", None)
    if arrays is not None:
        if arrays not in PACKED_READ:
            raise DatasetError(f"{path}: arrays packed as {arrays!r}, which this graspbench does not read")
        record = _map_arrays(record, lambda v, how: _unpack(v))
    return record, arrays


def same_copy(a: dict, b: dict) -> bool:
    """Whether two records were scored on the same copy of their data: the same bytes, or the same
    content digest where both records have one."""
    da, db = a["dataset"], b["dataset"]
    return da["fingerprint"] == db["fingerprint"] or bool(da.get("content") and da.get("content") == db.get("content"))


def data_generation(record: dict) -> int | None:
    """Which reference copy of its dataset a record was scored on (0: the current reference, 1: the
    one before, ...; None: not reference data), from today's ``references.json`` and the record's
    signed task, fingerprint and content digest, not from what the record says of itself. Records
    filed before they named their copy carry the fingerprint only."""
    from graspbench.hub.download import reference_generation

    data = record["dataset"]  # the dataset by the task's signed name (``dataset.name`` is unsigned on old records)
    return reference_generation(record["task"]["dataset"], data["fingerprint"], data.get("content"))


def paired(a: dict, b: dict, metric: str | None = None) -> dict:
    """Corrected resampled t-test of record ``a`` against ``b`` (same task, same splits) on ``metric``."""
    if a["splits"]["digest"] != b["splits"]["digest"]:
        raise DatasetError(f"{a['predictor']['name']} and {b['predictor']['name']}: different splits, not comparable")
    metric = metric or a["task"]["main_score"]
    sa, sb = _ok_units(a, metric), _ok_units(b, metric)
    common = sorted(k for k in sa if k in sb)
    return corrected_ttest([sa[k] for k in common], [sb[k] for k in common], test_fraction=a["splits"]["test_fraction"])


def _ok_units(record: dict, metric: str) -> dict:
    """``metric`` per unit id of the units that did not fail (the one metric: a page pairs many records)."""
    values = unit_values(record, metric)
    return {u["unit"]: v for u, v in zip(record["units"], values) if u["status"] == "ok"}


def compare_table(records: list[dict], metric: str | None = None, alpha: float = 0.05) -> str:
    """Records of one task, best first; ``*`` marks a significant difference from the best (corrected t-test)."""
    tasks = {r["task"]["id"] for r in records}
    if len(tasks) != 1:
        raise DatasetError(f"records of different tasks cannot be compared: {', '.join(sorted(tasks))}")
    other = [r for r in records[1:] if not same_copy(records[0], r)]
    if other:  # fold-by-fold pairing needs the same grasps: another copy may hold other trials
        raise DatasetError(
            f"records scored on different copies of {records[0]['task']['dataset']} cannot be paired: "
            f"{records[0]['predictor']['name']} on {records[0]['dataset']['fingerprint']}, "
            f"{other[0]['predictor']['name']} on {other[0]['dataset']['fingerprint']}"
        )
    metric = metric or records[0]["task"]["main_score"]
    tag = next(iter(records[0]["summary"]))
    rows = sorted(
        records,
        key=lambda r: (
            -np.nan_to_num(r["summary"][tag][metric]["mean"], nan=-np.inf)
            * (1 if METRICS[metric].greater_is_better else -1)
        ),
    )
    best = rows[0]
    task_id = tasks.pop()
    interval = best["summary"][tag][metric].get("interval", "percentile 95% over repeats")
    lines = [
        f"task {task_id}  metric {metric}  (* differs from the best at p<{alpha}, corrected resampled t-test; "
        f"interval: {interval})",
        f"{'predictor':<28}{'mean':>8}{'std':>8}{'95% interval':>18}{'p vs best':>11}{'failed':>8}  repeats",
    ]
    for r in rows:
        s = r["summary"][tag][metric]
        p = "" if r is best else paired(best, r, metric)["p"]
        mark = "*" if p != "" and p < alpha else " "
        kind = r["predictor"]["card"].get("kind", "predictor")
        name = r["predictor"]["name"] + (" (floor)" if kind == "floor" else "")
        used = f"{r['splits']['repeats']}/{r['splits'].get('repeats_stored', r['splits']['repeats'])}"
        lines.append(
            f"{name:<28}{s['mean']:>8.3f}{s['std']:>8.3f}"
            f"{'[' + format(s['low'], '.3f') + ', ' + format(s['high'], '.3f') + ']':>18}"
            f"{'' if p == '' else format(p, '.3g'):>10}{mark}{len(r['failed']):>8}  {used}"
        )
    floors = [r for r in rows if r["predictor"]["card"].get("kind") == "floor"]
    others = [r for r in rows if r["predictor"]["card"].get("kind") != "floor"]
    if floors and others:
        f, o = floors[0], others[0]
        fm, om = f["summary"][tag][metric]["mean"], o["summary"][tag][metric]["mean"]
        lines.append(
            f"floor {fm:.3f} ({f['predictor']['name']}), best {om:.3f} ({o['predictor']['name']}), lift {om - fm:+.3f}"
        )
    elif not floors:
        lines.append(
            f"no floor among these records: score one, e.g. `graspbench evaluate floor-majority --task "
            f"{task_id}` and `floor-joints`, to read the others against it"
        )
    return "\n".join(lines)
