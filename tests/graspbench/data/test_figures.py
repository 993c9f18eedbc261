"""graspbench show: an episode's picture and the dataset summary are real, non-trivial images."""

from __future__ import annotations

import numpy as np
import pytest

from graspbench.cli.main import main


def _image(path):
    import matplotlib.image

    pixels = matplotlib.image.imread(path)
    assert path.stat().st_size > 20_000 and pixels.shape[0] > 300 and pixels.shape[1] > 300
    return pixels


@pytest.mark.parametrize("what", [["--episode", "5"], ["--summary"]])
def test_show_writes_a_picture_a_person_can_read(what, synthetic_root, tmp_path):
    out = tmp_path / "picture.png"
    assert main(["show", str(synthetic_root), *what, "--out", str(out)]) == 0
    pixels = _image(out)
    assert pixels[..., :3].std() > 0.1  # not a blank canvas
    assert len(np.unique(pixels.reshape(-1, pixels.shape[-1]), axis=0)) > 50  # colour maps, not just text


def test_show_names_a_missing_episode(synthetic_root, tmp_path, capsys):
    assert main(["show", str(synthetic_root), "--episode", "999", "--out", str(tmp_path / "x.png")]) == 2
    assert "no episode 999" in capsys.readouterr().err and not (tmp_path / "x.png").exists()
