"""The reproduction's plan: every run is a valid `graspbench evaluate` command on a shipped task or one of
the reproduction's own (experiments/reproduce/tasks.toml)."""

import shlex

import pytest

from experiments.reproduce.plan import HMM_NODES, SCALES, hierarchy_tasks, own_tasks, short, task_of, thesis_runs
from graspbench.cli.main import build_parser, main
from graspbench.errors import TaskError
from graspbench.harness.tasks import TASKS, TASKS_ENV
from graspbench.predictors.registry import available_predictors


@pytest.mark.parametrize("scale", SCALES)
def test_every_run_is_an_evaluate_command_the_cli_accepts(scale):
    runs = thesis_runs(scale)
    assert len({r.key for r in runs}) == len(runs)
    parser, known = build_parser(), set(available_predictors())  # once: each is an entry-point scan
    for r in runs:
        words = shlex.split(r.command())
        env = [w for w in words[: words.index("graspbench")] if "=" in w]
        args = parser.parse_args(words[words.index("graspbench") + 1 :] + ["--out", "record.json"])
        assert args.command == "evaluate" and args.task == r.task and args.predictor == r.predictor
        assert r.predictor in known
        if r.task in TASKS:
            assert env == []
        else:  # the reproduction's own task: the command names the file the CLI reads it from
            assert r.task in own_tasks() and env == [f"{TASKS_ENV}=experiments/reproduce/tasks.toml"]
        assert args.repeats == r.repeats
        if r.repeats is not None:
            assert r.repeats <= task_of(r.task).protocol.repeats_total


@pytest.mark.parametrize(("smaller", "larger"), [("small", "medium"), ("medium", "full")])
def test_a_smaller_scale_runs_a_prefix_of_a_larger_ones_repeats(smaller, larger):
    small = {r.key: r for r in thesis_runs(smaller)}
    full = {r.key: r for r in thesis_runs(larger)}
    assert set(small) == set(full)
    for key, r in small.items():
        assert (r.repeats is None) == (full[key].repeats is None)
        assert r.repeats is None or r.repeats <= full[key].repeats
        assert (r.task, r.predictor, r.params, r.pose_noise) == (
            full[key].task,
            full[key].predictor,
            full[key].params,
            full[key].pose_noise,
        )


def test_the_plan_runs_on_the_balanced_data_with_the_floors_beside_every_model():
    runs = thesis_runs("medium")
    every_node = [t for tids in hierarchy_tasks().values() for t in tids]
    assert len(every_node) == 14 and all(t.endswith("-v2") for t in every_node)
    datasets = {task_of(r.task).dataset for r in runs}
    assert datasets == {"sim-hierarchy-v3", "sim-pose-v1", "sim-tasks-v1", "sim-real-set-v1"}  # none on v1
    keys = {r.key for r in runs}
    for r in runs:
        if not r.predictor.startswith("floor-") and r.predictor != "hmm":
            assert {f"{short(r.task)}-floor-majority", f"{short(r.task)}-floor-joints"} <= keys, r.key
    assert {short(r.task) for r in runs if r.predictor == "hmm" and "topology" in r.params} >= set(HMM_NODES)
    medium = {r.key: r.repeats for r in runs}
    assert medium["sim-pose-touch-box-klr-pose"] == 100 and medium["sim-tasks-pouring-bn"] == 50  # the thesis' counts


def test_an_unknown_scale_or_reproduction_is_a_one_line_error(capsys):
    with pytest.raises(TaskError, match="--scale 'huge'"):
        thesis_runs("huge")
    with pytest.raises(SystemExit) as stop:
        main(["reproduce", "chapter9"])
    assert stop.value.code == 2 and "invalid choice: 'chapter9'" in capsys.readouterr().err


@pytest.mark.parametrize("scale", SCALES)
def test_runs_compared_fold_by_fold_have_the_same_repeats(scale):
    runs = {r.key: r for r in thesis_runs(scale)}
    for name in ("sim-tasks-hand-over", "sim-tasks-pouring", "sim-tasks-dishwashing"):
        assert runs[f"{name}-bn"].repeats == runs[f"{name}-klr-full"].repeats == runs[f"{name}-klr-partial"].repeats
    for o in ("box", "spray_bottle"):
        assert len({runs[f"sim-pose-touch-{o}-klr-{v}"].repeats for v in ("tactile", "pose", "tactile+pose")}) == 1
    assert (
        runs["sim-hierarchy-L3-cylinder-side-hmm-lr"].repeats == runs["sim-hierarchy-L3-cylinder-side-hmm-erg"].repeats
    )


def test_an_out_that_is_a_file_is_refused_before_anything_runs(tmp_path, capsys):
    taken = tmp_path / "report"
    taken.write_text("mine")
    assert main(["reproduce", "thesis", "--out", str(taken), "--quiet"]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err and taken.read_text() == "mine"


def test_the_scale_of_a_reproduction_folder_is_kept_and_another_refused(tmp_path):
    """`graspbench reproduce thesis --out docs/thesis` reruns the medium page it finds there; a --scale
    other than the folder's is refused before anything runs (its records would be another plan's)."""
    import json

    from experiments.reproduce import SCALE_FILE, reproduce, scale_for
    from graspbench.errors import DatasetError

    assert scale_for(tmp_path, None) == "small" and scale_for(tmp_path, "full") == "full"
    (tmp_path / "records").mkdir()
    (tmp_path / "records" / "meta.json").write_text(json.dumps({"scale": "medium"}))
    assert scale_for(tmp_path, None) == scale_for(tmp_path, "medium") == "medium"
    with pytest.raises(DatasetError, match="holds a medium-scale reproduction; pass --scale medium"):
        scale_for(tmp_path, "small")
    with pytest.raises(DatasetError, match="pass --scale medium"):  # refused before anything is written
        reproduce(scale="small", out=tmp_path, progress=False, draw=False)
    assert sorted(p.name for p in (tmp_path / "records").iterdir()) == ["meta.json"]
    interrupted = tmp_path / "interrupted"  # a run stopped before its page: the scale file it wrote first
    (interrupted / "records").mkdir(parents=True)
    (interrupted / "records" / SCALE_FILE).write_text("medium\n")
    assert scale_for(interrupted, None) == "medium"
    from pathlib import Path

    assert scale_for(Path(__file__).parents[2] / "docs" / "thesis", None) == "medium"  # the committed page
