"""Dataset cards: the README.md of a dataset folder, as the Hugging Face Hub shows it.

A YAML header in the Hub's conventions (licence, ``task_categories: [robotics]``, tags including
``LeRobot`` and ``tactile``, a ``configs`` entry so the Hub's viewer reads the parquet files), then
what a person needs before using the data: counts, the schema, the hand, the label balance per
object and strategy, how it was recorded, where this copy came from, how to load it and how to cite.
Every number is computed from the data when the card is written.

How a dataset came to be lives in ``meta/graspbench_source.json`` next to LeRobot's metadata:
``recorded`` (written by the recorder: rig, recipe, seed) and ``origin`` (written by
``graspbench download``: downloaded from where, or regenerated). Neither file is part of the
content fingerprint, so writing a card never changes a dataset's identity.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from graspbench.data.outcome import STABLE_FROM, rule_text
from graspbench.utils.files import write_text_atomic

SOURCE_FILE = Path("meta") / "graspbench_source.json"
THESIS = (
    "Y. Bekiroglu, Learning to Assess Grasp Stability from Vision, Touch and Proprioception, "
    "PhD thesis, KTH Royal Institute of Technology, 2012."
)

CITATION = """@phdthesis{bekiroglu2012grasp,
  author = {Yasemin Bekiroglu},
  title  = {Learning to Assess Grasp Stability from Vision, Touch and Proprioception},
  school = {KTH Royal Institute of Technology},
  year   = {2012}
}"""


def read_source(root: str | Path) -> dict:
    path = Path(root) / SOURCE_FILE
    return json.loads(path.read_text()) if path.is_file() else {}


def note_source(root: str | Path, **parts) -> None:
    """Merge ``recorded=...`` and/or ``origin=...`` into the dataset's source file."""
    path = Path(root) / SOURCE_FILE
    source = {**read_source(root), **parts}
    write_text_atomic(path, json.dumps(source, indent=2, default=str) + "\n")


def _table(frame: pd.DataFrame) -> str:
    head = "| " + " | ".join(map(str, frame.columns)) + " |"
    rule = "|" + "|".join("---" for _ in frame.columns) + "|"
    rows = ["| " + " | ".join(map(str, row)) + " |" for row in frame.itertuples(index=False)]
    return "\n".join([head, rule, *rows])


def balance(ds) -> pd.DataFrame:
    """Stable and unstable episodes per object and strategy (the card's balance table)."""
    eps = ds.episodes
    counts = eps.groupby(["object_id", "strategy", "label"]).size().unstack("label", fill_value=0)
    for label in ("stable", "unstable"):
        if label not in counts:
            counts[label] = 0
    counts = counts[["stable", "unstable"]].astype(int)
    counts["total"] = counts.sum(axis=1)
    return counts.reset_index().rename(columns={"object_id": "object"})


def _describe(section: dict) -> str:
    lines = [f"- {k}: `{v}`" for k, v in section.items() if k not in ("environment", "kernels")]
    kernels = section.get("kernels")
    if kernels:  # the numeric kernels the trials ran on (a rig pins them so that any CPU gives the same bytes)
        how = "; ".join(f"{k}={v}" for k, v in kernels.get("environment", {}).items())
        lines.append(
            f"- numeric kernels: pinned ({how})"
            if kernels.get("pinned")
            else f"- numeric kernels: not pinned ({kernels.get('why')})"
        )
    if section.get("outcome_test") in STABLE_FROM:  # the one rule labels follow (validate checks them)
        lines.append(f"- labels: {rule_text(section['outcome_test'])}")
    env = section.get("environment")
    if env:  # what the simulation's bytes may depend on (regeneration compares it)
        packages = ", ".join(f"{k} {v}" for k, v in env.get("packages", {}).items())
        cpu = env.get("cpu", {})
        lines += [
            "- recorded with: " + packages,
            f"- Python {env.get('python')}; CPU {cpu.get('model')} "
            f"({cpu.get('arch')}, {len(cpu.get('features', []))} SIMD features); BLAS {env.get('blas')}; "
            f"threads {env.get('threads') or 'unset'}",
        ]
    return "\n".join(lines)


def card_text(ds, *, name: str | None = None, description: str = "", license: str = "cc-by-4.0") -> str:
    """The card of the dataset ``ds`` (a :class:`~graspbench.GraspDataset`)."""
    from graspbench.data.fingerprint import fingerprint
    from graspbench.version import __version__

    source = read_source(ds.root)
    name = name or ds.root.name
    eps = ds.episodes
    labels = eps["label"].value_counts()
    features = pd.DataFrame(
        [(k, v["dtype"], tuple(v["shape"])) for k, v in ds.info["features"].items()],
        columns=["feature", "dtype", "shape"],
    )
    pads = pd.DataFrame(
        [(p.name, f"{p.rows} x {p.cols}", f"{p.pitch_m * 1000:g} mm", f"{p.range_kpa:g} kPa") for p in ds.hand.pads],
        columns=["pad", "texels", "pitch", "range"],
    )
    header = "\n".join(
        [
            "---",
            f"license: {license.lower()}",
            "task_categories:",
            "- robotics",
            "tags:",
            "- LeRobot",
            "- tactile",
            "- grasping",
            "- grasp-stability",
            "- graspbench",
            "configs:",
            "- config_name: default",
            "  data_files: data/*/*.parquet",
            "---",
        ]
    )
    recorded = source.get("recorded")
    origin = source.get("origin")
    parts = [
        header,
        f"# {name}",
        description or "A graspbench grasp-stability dataset (LeRobot v3.0 format).",
        "## Summary",
        f"- episodes: {len(ds)} ({int(labels.get('stable', 0))} stable, {int(labels.get('unstable', 0))} unstable)",
        f"- frames: {int(ds.lengths.sum())} at {ds.fps:g} fps; objects: {eps['object_id'].nunique()}; "
        f"strategies: {', '.join(sorted(eps['strategy'].unique()))}; rigs: {', '.join(sorted(eps['rig'].unique()))}",
        f"- content fingerprint: `{fingerprint(ds.root)}` (graspbench.data.fingerprint)",
        "## Label balance per object and strategy",
        _table(balance(ds)),
        "## Schema",
        "Format `graspbench/episode-v1` on LeRobot v3.0: one row per frame; per-episode fields repeat as "
        "constant `episode.<field>` columns; tactile pads are stored flat (`rows * cols`, kPa).",
        _table(features),
        f"## The hand\n`{ds.hand.name}`: {ds.hand.n_joints} joints ({', '.join(ds.hand.joint_names)}); "
        f"URDF `{ds.hand.urdf}`.",
        _table(pads),
        "## How it was recorded",
        _describe(recorded) if recorded else "Not recorded by a graspbench rig (no record).",
        "## This copy",
        _describe(origin) if origin else "Written locally; not downloaded or regenerated.",
        "## Loading",
        '```python\nimport graspbench\nds = graspbench.load("PATH_OR_NAME")   '
        "# or LeRobotDataset(repo_id, root=PATH)\n```",
        "`lerobot-dataset-viz --repo-id local/NAME --root PATH --episode-index 0` opens it in LeRobot's viewer.",
        f"## Citation\nCard written by graspbench {__version__}. The system it implements:\n\n{THESIS}\n\n"
        f"```bibtex\n{CITATION}\n```",
    ]
    return "\n\n".join(parts) + "\n"


def write_card(root: str | Path, **kw) -> Path:
    """Write (or rewrite) ``root/README.md`` from the data; ``kw`` go to :func:`card_text`."""
    from graspbench.data.dataset import open_dataset

    root = Path(root)
    text = card_text(open_dataset(root), **kw)
    return write_text_atomic(root / "README.md", text)
