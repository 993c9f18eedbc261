"""A rig declares its options in its config: the CLI's flags are built from it, and nothing else."""

from __future__ import annotations

import pytest

from graspbench.cli.main import main
from graspbench.errors import GraspbenchError
from graspbench.rigs import RecordRequest, record, rig_config
from tests.graspbench.predictors.test_registry import install_dist


@pytest.fixture
def echo(tmp_path, monkeypatch):
    site = tmp_path / "site"
    monkeypatch.syspath_prepend(str(site))
    install_dist(
        site, "echorig", {"echo": "tests.graspbench.rigs.rigs_for_tests:EchoRigConfig"}, group="graspbench.rigs"
    )
    return tmp_path


def test_a_new_rig_option_is_its_config_field_alone(echo, capsys):
    with pytest.raises(SystemExit):
        main(["record", "--help"])
    help_text = capsys.readouterr().out
    assert (
        "options of --rig echo" in help_text
        and "--greeting GREETING" in help_text
        and "what the rig writes" in help_text
    )
    assert (
        main(
            [
                "record",
                "--rig",
                "echo",
                "--greeting",
                "hi there",
                "--loud",
                "--episodes",
                "3",
                "--seed",
                "7",
                "--out",
                str(echo / "out"),
            ]
        )
        == 0
    )
    assert (echo / "out" / "greeting.txt").read_text() == "HI THERE x3 seed 7"
    assert record("echo", echo / "again", episodes=1, greeting="bonjour") == echo / "again"
    assert (echo / "again" / "greeting.txt").read_text() == "bonjour x1 seed 0"


def test_another_rigs_option_is_a_one_line_error_naming_the_rig(echo, capsys):
    assert main(["record", "--rig", "echo", "--recipe", "sim-pose-v1", "--out", str(echo / "x")]) == 2
    err = capsys.readouterr().err
    assert "--recipe is an option of --rig pybullet, not of --rig echo" in err and not (echo / "x").exists()
    with pytest.raises(GraspbenchError, match=r"rig 'echo' has no option 'workers' \(its options: greeting, loud\)"):
        rig_config("echo", workers=2)


@pytest.mark.smoke  # the room's test in the second environment's run (tests/conftest.py)
def test_every_installed_rigs_config_builds_without_its_heavy_dependencies():
    # The CLI reads every rig's options to build its flags; none may import PyBullet or a driver for it.
    import subprocess
    import sys

    code = (
        "import sys; from graspbench.rigs import rig_configs; rig_configs(); "
        "print(','.join(m for m in ('pybullet', 'msgpack', 'lerobot') if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == ""
    assert RecordRequest(out=None).seed == 0


@pytest.mark.both  # what 3.12 users meet: --rig pybullet there
def test_the_pybullet_rig_without_pybullet_is_a_one_line_error_naming_the_311_environment(
    tmp_path, capsys, monkeypatch
):
    """What ``--rig pybullet`` does in the Python 3.12 environment, where graspbench installs no pybullet
    (here pybullet is hidden, so the test runs in both environments)."""
    import sys

    from recorders.net.bridge import main as bridge_main

    monkeypatch.setitem(sys.modules, "pybullet", None)  # `import pybullet` raises ImportError
    assert main(["record", "--rig", "pybullet", "--episodes", "2", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Python 3.11 only" in err and "./dev builds it as .venv" in err
    assert not (tmp_path / "out").exists()
    monkeypatch.setenv("GRASPBENCH_BRIDGE_TOKEN", "t")
    with pytest.raises(SystemExit, match=r"--rig pybullet: the PyBullet rig needs pybullet"):
        bridge_main(["--rig", "pybullet", "--port", "0"])
