"""Thesis chapter 5's evaluation in one command: KLR and BN, full and partial observation, table and figures.

    python -m experiments.chapter5 [--task sim-partial-observation] [--data PATH] [--out DIR] [--jobs 2]

For every task (its protocol must name ``partial_modalities``): the BN is scored once, on full
observation and, from the same fitted network, on partial observation; KLR on full observation
(touch and pose) and, as the thesis notes a discriminative model needs, as a separate model on
the partial modalities alone (its ``pose`` variant). Then AUC mean and spread per model (table
5.2), the one-sided two-sample (Welch) t-test of "full - 0.07 > partial" per family at 0.05,
the average ROC curves with one-standard-deviation bands (figure 5.7), the DAG of a BN fitted on
all the task's episodes (figure 5.6; discrete nodes square, discretised continuous ones round) and
the likelihood maps P(npos | S, obcl) on the unit sphere and P(iC | S, obcl) in iC's projection,
per object class (figure 5.8).

The default tasks are the thesis' three, on the ``sim-tasks`` recipe (hand-over, pouring,
dishwashing, labelled by simulated transport and tilts: see ``recorders.pybullet_rig.trial``);
each graspbench row is printed above table 5.2's row for the same task. They are not the same
measurement: the thesis labelled real executions of planned grasps on real bottles and mugs.
``--task sim-partial-observation`` runs the same comparison on the stability label of
``sim-hierarchy``.
"""

from __future__ import annotations

import argparse
import copy
import json
from pathlib import Path

import numpy as np

from experiments.reproduce.thesis import TABLE_5_2  # mean (sd) AUC: KLR full, KLR partial, BN full, BN partial
from graspbench.harness.results import unit_values
from graspbench.harness.statistics import margin_test

DEFAULT_TASKS = ("sim-tasks-hand-over", "sim-tasks-pouring", "sim-tasks-dishwashing")
COLUMNS = ("KLR full", "KLR partial", "BN full", "BN partial")


def unit_aucs(record: dict, variant: str | None = None) -> np.ndarray:
    """AUC of every scored unit (hold-out) with both classes, of a record or of one of its variants."""
    v = unit_values(record, "roc_auc", variant)
    return v[np.isfinite(v)]


def as_variant_record(record: dict, variant: str) -> dict:
    """A copy of ``record`` whose units carry the variant's predictions (for the ROC figure)."""
    out = copy.deepcopy(record)
    for u in out["units"]:
        if u["status"] == "ok":
            u.update(u["variants"][variant])
    return out


def run(task_ids, data=None, out="chapter5", jobs=2, progress=True) -> Path:
    from baselines.bayesnet import BayesNetStability
    from baselines.klr import KLRStability
    from graspbench.harness.evaluate import PARTIAL, evaluate
    from graspbench.harness.tasks import Task, get_task, resolve_data

    out = Path(out)
    (out / "records").mkdir(parents=True, exist_ok=True)
    rows = []
    for task_id in task_ids:
        task = task_id if isinstance(task_id, Task) else get_task(task_id)
        if not task.partial_modalities:
            raise SystemExit(f"{task.id}: the task names no partial_modalities; chapter 5 compares full and partial")
        dataset = data if hasattr(data, "restrict") else resolve_data(task, data)
        runs = {"bn": BayesNetStability(), "klr": KLRStability(), "klr-partial": KLRStability(variant="pose")}
        records = {}
        for name, predictor in runs.items():  # a record already in --out is reused: rerunning only redraws
            path = out / "records" / f"{task.name}-{name}.json"
            records[name] = (
                json.loads(path.read_text())
                if path.exists()
                else evaluate(predictor, task, dataset, out=path, jobs=jobs, progress=progress)
            )
        aucs = {
            "KLR full": unit_aucs(records["klr"]),
            "KLR partial": unit_aucs(records["klr-partial"]),
            "BN full": unit_aucs(records["bn"]),
            "BN partial": unit_aucs(records["bn"], PARTIAL),
        }
        rows.append(
            {
                "task": task.id,
                "target": task.target,
                "aucs": {k: (float(v.mean()), float(v.std(ddof=1)), len(v)) for k, v in aucs.items()},
                "klr_test": margin_test(aucs["KLR full"], aucs["KLR partial"]),
                "bn_test": margin_test(aucs["BN full"], aucs["BN partial"]),
            }
        )
        _figures(task, dataset, records, out)
    (out / "table.json").write_text(json.dumps(rows, indent=1))
    (out / "table.md").write_text(table_markdown(rows))
    return out / "table.md"


def table_markdown(rows) -> str:
    lines = [
        "| task | " + " | ".join(COLUMNS) + " | KLR: full −0.07 > partial | BN: full −0.07 > partial |",
        "|---|" + "---|" * (len(COLUMNS) + 2),
    ]
    for r in rows:
        cells = [f"{r['aucs'][c][0]:.3f} ({r['aucs'][c][1]:.3f})" for c in COLUMNS]
        tests = [
            f"{'accepted' if t['accepted'] else 'rejected'} (p = {t['p']:.3g})" for t in (r["klr_test"], r["bn_test"])
        ]
        lines.append(f"| graspbench `{r['task']}` | " + " | ".join(cells + tests) + " |")
        if r.get("target") in TABLE_5_2:  # the thesis' row for the same task, right under it
            cells = [f"{m:.2f} ({s:.2f})" for m, s in TABLE_5_2[r["target"]]]
            lines.append(
                f"| thesis table 5.2, {r['target'].replace('_', '-')} | "
                + " | ".join(cells)
                + " | accepted | rejected |"
            )
    n = rows[0]["aucs"]["BN full"][2] if rows else 0
    return "\n".join(lines) + f"\n\nAUC mean (sd) over {n} hold-outs of 20%; t-tests one-sided Welch at 0.05.\n"


def _figures(task, dataset, records, out: Path) -> None:
    from graspbench.harness.evaluate import PARTIAL
    from graspbench.harness.plots import mean_roc
    from graspbench.utils.plotting import pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5, 5))
    curves = [
        ("KLR full", records["klr"], "red"),
        ("KLR partial", records["klr-partial"], "violet"),
        ("BN full", records["bn"], "blue"),
        ("BN partial", as_variant_record(records["bn"], PARTIAL), "green"),
    ]
    for label, record, color in curves:
        fpr, tpr, sd = mean_roc(record)
        ax.plot(fpr, tpr, color=color, label=label)
        ax.fill_between(fpr, np.clip(tpr - sd, 0, 1), np.clip(tpr + sd, 0, 1), color=color, alpha=0.15)
    ax.plot([0, 1], [0, 1], ":", color="grey")
    ax.set(xlabel="false positive rate", ylabel="true positive rate", title=f"{task.name}: mean ROC ± 1 sd")
    ax.legend(loc="lower right")
    fig.savefig(out / f"{task.name}-roc.png", dpi=120, bbox_inches="tight")
    plt.close(fig)

    from baselines.bayesnet import BayesNetStability

    chosen = [u["params"].get("n_states") for u in records["bn"]["units"] if u["status"] == "ok"]
    n_states = max(set(chosen), key=chosen.count) if chosen else 5
    episodes = task.select(dataset)
    model = BayesNetStability(n_states=n_states).fit(episodes.restrict(task.modalities), task.targets(episodes))
    plot_dag(model, out / f"{task.name}-dag.png", title=f"{task.name}: BN structure ({n_states} states)")
    plot_npos_likelihood(model, out / f"{task.name}-npos.png", title=task.name)
    plot_haptic_likelihood(model, episodes, out / f"{task.name}-iC.png", title=task.name)


def plot_dag(model, path: Path, title: str = "") -> Path:
    """The fitted network's DAG: discrete variables (S, obcl) square, discretised continuous ones round."""
    import networkx as nx

    from baselines.bayesnet import TARGET
    from graspbench.features.grasp_variables import VARIABLES
    from graspbench.utils.plotting import pyplot

    plt = pyplot()
    graph = nx.DiGraph(model.network_.edges)
    graph.add_nodes_from(model.network_.model.nodes)
    pos = nx.spring_layout(graph, seed=0)
    fig, ax = plt.subplots(figsize=(5, 4))
    discrete = [n for n in graph if n == TARGET or VARIABLES[n].categorical]
    continuous = [n for n in graph if n not in discrete]
    nx.draw_networkx_nodes(graph, pos, nodelist=discrete, node_shape="s", node_color="#f4c27a", ax=ax, node_size=900)
    nx.draw_networkx_nodes(graph, pos, nodelist=continuous, node_shape="o", node_color="#9cc3e6", ax=ax, node_size=900)
    nx.draw_networkx_edges(graph, pos, ax=ax, arrows=True, arrowsize=15, node_size=900)
    nx.draw_networkx_labels(graph, pos, ax=ax, font_size=9)
    ax.set_title(title, fontsize=9)
    ax.axis("off")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_npos_likelihood(model, path: Path, title: str = "", resolution: int = 60) -> Path:
    """P(npos | S = 1, obcl) over the unit sphere (longitude x latitude), one panel per object class."""
    from baselines.bayesnet import TARGET
    from graspbench.utils.plotting import pyplot

    plt = pyplot()
    lon, lat = np.meshgrid(np.linspace(-np.pi, np.pi, 2 * resolution), np.linspace(-np.pi / 2, np.pi / 2, resolution))
    directions = np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], axis=-1).reshape(-1, 3)
    states = model.discretisers_["npos"].transform(directions)
    classes = model.discretisers_["obcl"].categories_
    stable = int(model.classes_[-1])
    fig, axes = plt.subplots(1, len(classes), figsize=(3.2 * len(classes), 2.2), squeeze=False)
    for ax, (k, name) in zip(axes[0], enumerate(classes)):
        factor = model.query(["npos"], {TARGET: stable, "obcl": k})
        p = factor.values[np.searchsorted(factor.state_names["npos"], states)]
        ax.imshow(p.reshape(lat.shape), origin="lower", extent=(-180, 180, -90, 90), cmap="gray", vmin=0)
        ax.set(title=name, xlabel="longitude (deg)", ylabel="latitude (deg)" if k == 0 else "")
    fig.suptitle(f"{title}: P(npos | S = 1, obcl)  (S = 1: stable, or good for the task)", fontsize=9, y=1.04)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_haptic_likelihood(model, episodes, path: Path, variable: str = "iC", title: str = "") -> Path | None:
    """P(haptic state | S = 1, obcl) for every episode, drawn at its variable's first two KernelPCA axes.

    Figure 5.8's right half: each episode's tactile variable is projected as the discretiser does,
    and coloured by the likelihood its state has under the task's success, one panel per object class.
    """
    from baselines.bayesnet import TARGET
    from graspbench.features.grasp_variables import grasp_variables
    from graspbench.utils.plotting import pyplot

    if variable not in model.variables_:
        return None
    plt = pyplot()
    values = grasp_variables(episodes, [variable, "obcl"])
    discretiser = model.discretisers_[variable]
    projected = discretiser.projection_.transform(np.asarray(values[variable], float))
    states = discretiser.mixture_.predict(projected)
    z = np.column_stack([projected, np.zeros(len(projected))]) if projected.shape[1] == 1 else projected
    classes = model.discretisers_["obcl"].categories_
    stable = int(model.classes_[-1])
    fig, axes = plt.subplots(1, len(classes), figsize=(3.2 * len(classes), 2.6), squeeze=False)
    for ax, (k, name) in zip(axes[0], enumerate(classes)):
        factor = model.query([variable], {TARGET: stable, "obcl": k})
        p = factor.values[np.searchsorted(factor.state_names[variable], states)]
        mine = values["obcl"] == name
        ax.set_facecolor("#202020")
        ax.scatter(z[mine, 0], z[mine, 1], c=p[mine], cmap="gray", vmin=0, vmax=max(float(p.max()), 1e-9), s=10)
        ax.set(title=name, xlabel=f"{variable} KPCA 1", ylabel=f"{variable} KPCA 2" if k == 0 else "")
    fig.suptitle(f"{title}: P({variable} | S = 1, obcl), brighter = likelier", fontsize=9, y=1.04)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--task", action="append", help="task id with partial_modalities (default: the three sim-tasks-* tasks)"
    )
    parser.add_argument("--data", help="dataset folder (default: the task's cached dataset)")
    parser.add_argument("--out", default="chapter5", help="folder for records, table and figures")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    table = run(args.task or list(DEFAULT_TASKS), data=args.data, out=args.out, jobs=args.jobs)
    print(table.read_text())
    print(f"figures and records in {Path(args.out).resolve()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
