"""Tasks are declared in TOML files: a new task is a file, typed protocols refuse what they do not
take, and a slow predictor's budget is its card's, never the core's."""

from __future__ import annotations

import pytest

import graspbench
from graspbench import PredictorCard
from graspbench.errors import TaskError
from graspbench.harness.evaluate import evaluate
from graspbench.harness.protocols import PROTOCOLS, Protocol, RepeatedDoubleCV, protocol_from_dict, register_protocol
from graspbench.harness.tasks import TASKS_ENV, all_tasks, get_task, read_task_file, tracks
from tests.graspbench.predictors.predictors_for_tests import Good

NEW_TRACK = """
[track]
id = "my-lab"
title = "My lab's grasps"
about = "A task added by a file alone."

[defaults]
version = 3
dataset = "my-grasps-v1"
modalities = ["tactile", "joints"]
main_score = "balanced_accuracy"
protocol = { kind = "rdcv", repeats = 4, outer = 3, inner = 2 }

[[tasks]]
name = "my-lab-cylinders"
selection = { object_class = "cylinder" }
description = "Cylinder grasps of my lab."
thesis = "none: our own"
"""


def test_every_shipped_task_comes_from_a_file_and_names_a_declared_track():
    tasks, known = all_tasks(), tracks()
    assert len(tasks) >= 37 and list(known)[0] == "hierarchy"
    for task in tasks.values():
        assert task.track in known, task.id
        assert isinstance(task.protocol, Protocol)


def test_a_new_task_is_a_toml_file_and_nothing_else(tmp_path, monkeypatch, synthetic_root, capsys):
    (tmp_path / "my_lab.toml").write_text(NEW_TRACK)
    monkeypatch.setenv(TASKS_ENV, str(tmp_path))
    task = get_task("my-lab-cylinders")
    assert task.id == "graspbench/my-lab-cylinders-v3" and task.track == "my-lab"
    assert task.protocol == RepeatedDoubleCV(inner=2, repeats=4, outer=3)
    assert tracks()["my-lab"].title == "My lab's grasps"
    from graspbench.cli.main import main

    assert main(["tasks"]) == 0
    assert "graspbench/my-lab-cylinders-v3" in capsys.readouterr().out
    record = evaluate(Good(), task, graspbench.load(synthetic_root), split_store=tmp_path / "splits")
    assert record["failed"] == [] and record["splits"]["repeats"] == 4
    assert record["task"]["track"] == "my-lab" and record["task"]["main_score"] == "balanced_accuracy"
    assert {u["tag"] for u in record["units"]} == {""} and len(record["units"]) == 12


@pytest.mark.parametrize(
    "change, message",
    [
        (
            ('main_score = "balanced_accuracy"', 'main_score = "balanced_accuracy"\ncolour = "blue"'),
            "unknown task key 'colour'",
        ),
        (('kind = "rdcv"', 'kind = "bootstrap"'), "unknown protocol kind 'bootstrap'"),
        (("outer = 3", "folds = 3"), "protocol rdcv: unknown key 'folds'"),
        (('[track]\nid = "my-lab"', '[track]\nid = "my-lab"\nshape = "round"'), "[track] has an unknown key 'shape'"),
        (("[[tasks]]", "[[task]]"), "unknown table 'task'"),
        (('dataset = "my-grasps-v1"', 'dataset = "my-grasps-v1'), "not valid TOML"),
    ],
)
def test_a_bad_task_file_is_one_line_naming_the_file(tmp_path, change, message):
    path = tmp_path / "bad.toml"
    path.write_text(NEW_TRACK.replace(*change))
    with pytest.raises(TaskError) as info:
        read_task_file(path)
    text = str(info.value)
    assert message in text and str(path) in text and "\n" not in text


def test_a_task_id_declared_twice_is_an_error_naming_both_files(tmp_path, monkeypatch):
    (tmp_path / "a.toml").write_text(NEW_TRACK)
    (tmp_path / "b.toml").write_text(NEW_TRACK)
    monkeypatch.setenv(TASKS_ENV, str(tmp_path))
    with pytest.raises(
        TaskError, match=r"b\.toml: task graspbench/my-lab-cylinders-v3 is already declared by .*a\.toml"
    ):
        get_task("my-lab-cylinders")


def test_a_protocol_kind_registered_twice_is_refused():
    with pytest.raises(TaskError, match="registered twice"):
        register_protocol("rdcv")(type("Again", (Protocol,), {}))
    assert PROTOCOLS["rdcv"] is RepeatedDoubleCV
    assert protocol_from_dict({"kind": "holdout"}).to_dict() == {
        "kind": "holdout",
        "inner": 0,
        "repeats": 50,
        "test_size": 0.2,
    }


class BudgetedGood(Good):
    """A slow predictor's budget, declared on its card: two repeats of a repeated double CV."""

    card = PredictorCard(name="test-budgeted", version="1", modalities=("tactile", "joints"), budget={"rdcv": 2})


def test_a_slow_predictors_budget_is_its_card_alone(tmp_path, monkeypatch, synthetic_root):
    (tmp_path / "my_lab.toml").write_text(NEW_TRACK)
    monkeypatch.setenv(TASKS_ENV, str(tmp_path))
    task, ds = get_task("my-lab-cylinders"), graspbench.load(synthetic_root)
    store = tmp_path / "splits"
    budgeted = evaluate(BudgetedGood(), task, ds, split_store=store)
    assert budgeted["splits"]["repeats"] == 2 and len(budgeted["units"]) == 6
    assert evaluate(Good(), task, ds, split_store=store)["splits"]["repeats"] == 4  # no budget: every repeat
    assert evaluate(BudgetedGood(), task, ds, repeats=3, split_store=store)["splits"]["repeats"] == 3  # a run's option
    with pytest.raises(Exception, match="budget"):
        graspbench.check_predictor(
            type(
                "Bad",
                (Good,),
                {
                    "card": PredictorCard(
                        name="test-bad-budget", version="1", modalities=("tactile",), budget={"rdcv": 0}
                    )
                },
            )()
        )


def test_a_refusal_names_the_option_that_would_fit():
    from baselines.klr import KLRStability

    with pytest.raises(graspbench.ModalityError, match=r"--set variant=tactile reads only what it allows"):
        evaluate(KLRStability(), get_task("sim-hierarchy-L1"), data=None)
