"""The hold-rate table of a recipe is reproducible from its seed, and the balanced v3 recipe
keeps both labels in equal numbers in every object x scale x strategy cell."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)

import graspbench  # noqa: E402
from graspbench.rigs import record  # noqa: E402
from recorders.pybullet_rig.hold_rates import hold_rates  # noqa: E402
from recorders.pybullet_rig.recipes import get_recipe  # noqa: E402

ROOT = Path(__file__).parents[2]
TABLE = ROOT / "docs" / "recipes" / "hold-rates-sim-hierarchy-v3.json"


def test_the_hold_rate_command_reproduces_its_committed_cells_from_the_seed():
    committed = json.loads(TABLE.read_text())
    recipe = get_recipe(committed["recipe"])
    cells = [18]  # measured alone, as the committed table measured all 39: a cell's trials are its own
    rows = hold_rates(recipe, committed["trials"], committed["seed"], workers=2, cells=cells)
    for c, row in zip(cells, rows):
        want = committed["cells"][c]
        assert (row.object, row.scale, row.strategy) == (want["object"], want["scale"], want["strategy"])
        assert (row.trials, row.contact, row.stable) == (want["trials"], want["contact"], want["stable"])


def test_the_committed_table_covers_every_cell_with_both_outcomes():
    committed = json.loads(TABLE.read_text())
    recipe = get_recipe(committed["recipe"])
    assert len(committed["cells"]) == len(recipe.combos) == 39
    assert all(0 < c["stable"] < c["contact"] for c in committed["cells"])


def test_every_cell_of_the_balanced_recipe_holds_both_labels_in_equal_numbers(tmp_path):
    out = tmp_path / "spheres"
    # The sphere's six cells (spherical and sphere strategies at three scales), one stable and one
    # unstable grasp each.
    record("pybullet", out, episodes=12, objects=("sphere",), progress=False, recipe="sim-hierarchy-v3", workers=2)
    ds = graspbench.load(out)
    cells = Counter(zip(ds.episode_field("object_id"), ds.episode_field("strategy"), ds.episode_field("label")))
    assert len(cells) == 12 and set(cells.values()) == {1}


def test_the_chaos_ceiling_counts_a_trial_whose_outcome_a_nanometre_flips_and_not_one_it_does_not():
    recipe = get_recipe("sim-hierarchy-v3")
    # cell 15 (box 0.75, box grasp): its first trial holds, and does not with the wrist 1e-9 m over
    # (docs/recipes/chaos-sim-hierarchy-v3.md); cell 0's first trial is the same either way
    flipped, steady = hold_rates(recipe, 1, 0, workers=1, cells=[15, 0], perturb_m=1e-9)
    assert (flipped.object, flipped.strategy, flipped.flips) == ("box", "box", 1)
    assert steady.flips == 0 and hold_rates(recipe, 1, 0, workers=1, cells=[15])[0].flips == -1  # not measured


def test_the_outcome_margin_is_in_units_of_the_thresholds():
    from recorders.pybullet_rig.hold_rates import margin

    recipe = get_recipe("sim-hierarchy-v3")  # 2 cm of drift, 20 degrees of rotation
    assert margin(0.0, 0.0, recipe) == 1.0
    assert margin(0.01, 0.0, recipe) == pytest.approx(0.5)
    assert margin(0.0, np.deg2rad(30), recipe) == pytest.approx(-0.5)  # past the rotation threshold
    assert margin(1e3, 1e3, recipe) == -1.0  # dropped: the episode stores 1e3


def test_the_committed_chaos_table_covers_every_cell():
    committed = json.loads((ROOT / "docs" / "recipes" / "chaos-sim-hierarchy-v3.json").read_text())
    assert committed["perturb_m"] == 1e-9 and len(committed["cells"]) == 39
    assert all(0 <= c["flips"] <= c["trials"] for c in committed["cells"])
