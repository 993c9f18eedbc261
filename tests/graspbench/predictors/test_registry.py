"""Predictors are found through entry points or path/to/file.py:Class; collisions are errors."""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import pytest

from graspbench.errors import RegistryError
from graspbench.predictors.registry import available_predictors, make_predictor, resolve_predictor

HERE = Path(__file__).parent
EXAMPLE = Path(__file__).parents[3] / "examples" / "total_pressure.py"


def install_dist(site: Path, dist: str, entries: dict[str, str], group: str = "graspbench.predictors") -> None:
    """A real installed distribution (dist-info with entry_points.txt) on a path we put on sys.path."""
    info = site / f"{dist}-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 1.0\n")
    lines = "\n".join(f"{k} = {v}" for k, v in entries.items())
    (info / "entry_points.txt").write_text(f"[{group}]\n{lines}\n")


@pytest.fixture
def site(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path


@pytest.mark.smoke  # the room's test in the second environment's run (tests/conftest.py)
def test_entry_point_resolves_lazily_and_checks_the_contract(site):
    install_dist(site, "goodpkg", {"test-good": "tests.graspbench.predictors.predictors_for_tests:Good"})
    registry = available_predictors()
    assert "test-good" in registry
    cls = resolve_predictor("test-good")
    assert cls.__name__ == "Good"
    assert make_predictor("test-good", C=0.5).C == 0.5


def test_name_collision_between_distributions_is_an_error(site):
    install_dist(site, "pkg_a", {"dup": "tests.graspbench.predictors.predictors_for_tests:Good"})
    install_dist(site, "pkg_b", {"dup": "tests.graspbench.predictors.predictors_for_tests:RowsDontSum"})
    with pytest.raises(RegistryError, match=r"collision: 'dup' is registered by .*pkg_a.* and by .*pkg_b"):
        available_predictors()


def test_file_class_spec(tmp_path):
    cls = resolve_predictor(f"{EXAMPLE}:TotalPressure")
    assert cls.card.name == "example-total-pressure"


def test_file_whose_card_name_is_installed_collides(site, tmp_path):
    install_dist(site, "goodpkg", {"example-total-pressure": "tests.graspbench.predictors.predictors_for_tests:Good"})
    with pytest.raises(RegistryError, match="collides with the installed"):
        resolve_predictor(f"{EXAMPLE}:TotalPressure")


def test_bad_specs_give_one_line_errors(site, tmp_path):
    install_dist(
        site,
        "nocard",
        {
            "no-card": "tests.graspbench.predictors.predictors_for_tests:NoCard",
            "broken-import": "no_such_module_xyz:Thing",
        },
    )
    with pytest.raises(RegistryError, match="unknown predictor 'nope'"):
        resolve_predictor("nope")
    with pytest.raises(RegistryError, match="does not follow the predictor contract: no `card`"):
        resolve_predictor("no-card")
    with pytest.raises(RegistryError, match="loading no_such_module_xyz:Thing failed"):
        resolve_predictor("broken-import")
    with pytest.raises(RegistryError, match="no such predictor file"):
        resolve_predictor(f"{tmp_path}/missing.py:X")
    bad = tmp_path / "bad.py"
    bad.write_text("raise RuntimeError('boom')\n")
    submissions = {m for m in sys.modules if m.startswith("graspbench_submission_")}
    with pytest.raises(RegistryError, match=r"importing failed \(RuntimeError: boom\)"):
        resolve_predictor(f"{bad}:X")
    # a failed import leaves no half-initialised module behind
    assert {m for m in sys.modules if m.startswith("graspbench_submission_")} == submissions
    ok = tmp_path / "ok.py"
    ok.write_text(textwrap.dedent("class Y: pass\n"))
    with pytest.raises(RegistryError, match="no class 'X'"):
        resolve_predictor(f"{ok}:X")
