"""`make demo` renders what the README promises: the coloured ogre walking on a floor with
its shadow, edges smoothed by supersampling (its own command line, with fewer and smaller
frames; what --ssaa does is tested in test_supersample.py)."""

from __future__ import annotations

import re
import shlex

import numpy as np
from click.testing import CliRunner
from PIL import Image, ImageSequence

from skinrender.cli import main

from .conftest import ROOT


def demo_arguments() -> list[str]:
    """The arguments of the Makefile's demo recipe after `-m skinrender`."""
    recipe = re.search(r"^demo:.*?\n((?:\t.*\n)+)", (ROOT / "Makefile").read_text(), re.M)
    line = next(line for line in recipe.group(1).splitlines() if "-m skinrender" in line)
    return shlex.split(line.split("-m skinrender", 1)[1])


def test_make_demo_renders_the_coloured_ogre_on_a_floor_with_smooth_edges(tmp_path):
    args = demo_arguments()
    assert args[0] == "walk" and {"--floor", "--ssaa"} <= set(args)
    assert args[args.index("--ssaa") + 1] in ("2", "3")
    frames = args.index("--frames")
    args[frames + 1] = "2"
    args[-1] = str(tmp_path / "walk.gif")
    result = CliRunner().invoke(main, [*args, "--size", "160x120", "--backend", "osmesa"])
    assert result.exit_code == 0, result.output
    with Image.open(tmp_path / "walk.gif") as gif:
        image = np.asarray(next(ImageSequence.Iterator(gif)).convert("RGB")).astype(int)
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    green = (g > r + 8) & (g > b + 30)
    grey = (np.abs(r - g) < 4) & (np.abs(g - b) < 4)
    assert green.mean() > 0.05                                  # the ogre, in its colours
    assert (grey & (image.max(axis=2) < 235)).mean() > 0.1      # a floor fading to white
    assert (grey & (image.max(axis=2) < 170)).sum() > 30        # and a shadow on it


def test_the_readmes_walking_ogre_is_committed_as_its_command_says():
    readme = (ROOT / "README.md").read_text()
    assert "`skinrender walk --frames 60 --size 400x300 --floor --ssaa 3`" \
           "](docs/images/ogre_walk.gif)" in readme
    with Image.open(ROOT / "docs" / "images" / "ogre_walk.gif") as gif:
        assert gif.size == (400, 300) and gif.n_frames == 60
        image = np.asarray(gif.convert("RGB")).astype(int)
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    assert ((g > r + 8) & (g > b + 30)).mean() > 0.05          # in colour
    grey = (np.abs(r - g) < 4) & (np.abs(g - b) < 4)
    assert (grey & (image.max(axis=2) < 170)).sum() > 30       # its shadow on the floor
    compare = (ROOT / "docs" / "commands" / "compare.md").read_text()
    for sheet in ("compare_capsule", "compare_ogre"):
        assert f"](../images/{sheet}.png)" in compare
        assert f"skinrender compare --model {sheet[8:]}" in compare
