"""Round 6 of the promises under attack (issue 23, item 4): `--model human`'s cache,
the dataset file formats and URL outputs as a hostile user would feed them, each defect
found reproduced as the report gives it (docs/errors.md is the standard)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from skinrender.cli import main


def run(*args, env=None):
    return CliRunner(env=env).invoke(main, [str(a) for a in args], prog_name="skinrender")


def one_line_error(result, *words, code=1):
    """The result is one line of error naming ``words``, exit ``code``, no traceback."""
    assert result.exit_code == code, result.output
    assert "Traceback" not in result.output, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("skinrender: error: "), result.output
    for word in words:
        assert word in lines[0], (word, lines[0])
    return lines[0]


# -- URL outputs ----------------------------------------------------------------------

@pytest.mark.parametrize("url", ["s3://", "s3:///", "memory://"])
def test_a_url_that_names_no_bucket_is_refused_not_written_as_a_local_folder(
        url, tmp_path, monkeypatch):
    # `walk s3://` wrote its frames into a local folder named 's3:' (the check of the
    # store stripped the slashes, leaving a local path) and exited 0
    monkeypatch.chdir(tmp_path)
    result = run("walk", "--frames", "2", "--size", "16x16", url)
    one_line_error(result, repr(url)[1:-1], "names no bucket", code=2)
    assert list(tmp_path.iterdir()) == []


# -- `--model human`'s cache ----------------------------------------------------------

HUMAN = None


def human_cache():
    from skinrender.people.paths import data_file
    return data_file()


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A copy of the human body's cache (each file a link to the real one, so that a
    test may replace one), with $SKINRENDER_CACHE pointing at it."""
    from skinrender.people import data

    real = human_cache()
    if not (real / "format.npy").is_file():
        pytest.skip("the human body's data is not set up (make setup)")
    copy = tmp_path / "cache" / real.parent.name / real.name
    copy.mkdir(parents=True)
    for f in real.glob("*.npy"):
        (copy / f.name).symlink_to(f)
    monkeypatch.setenv("SKINRENDER_CACHE", str(tmp_path / "cache"))
    data.load_data.cache_clear()
    data.load_rig.cache_clear()
    yield copy
    data.load_data.cache_clear()
    data.load_rig.cache_clear()


def replace_array(folder: Path, name: str, value) -> None:
    (folder / f"{name}.npy").unlink()
    np.save(folder / f"{name}.npy", value)


@pytest.mark.parametrize("name,value", [
    ("faces", np.zeros(3, np.int64)),                     # a valid .npy of another shape
    ("faces", np.full((4, 4), 10**9, np.int64)),          # vertices that are not there
    ("cube_offsets", np.array([0.5])),
    ("rig_cmu_mb_head_kind", np.zeros(1, np.int64)),
    ("rig_cmu_mb_weight_bone", np.full(5, 999, np.int64)),
    ("rig_cmu_mb_parents", np.full(31, 40, np.int64)),
])
def test_a_cache_array_that_does_not_fit_is_one_line_not_a_traceback(cache, name, value):
    # each of these was an IndexError or a broadcasting ValueError's traceback
    replace_array(cache, name, value)
    one_line_error(run("info", "--model", "human"), str(cache), "unreadable",
                   name.removeprefix("rig_cmu_mb_"), "`make setup`", "skinrender.people.fetch")


def test_nan_in_the_cached_base_mesh_is_an_error_not_a_spoiled_picture(cache, tmp_path):
    # a NaN vertex in the cache rendered (exit 0) a picture with a hole in it
    template = np.load(cache / "template.npy").copy()
    template[0] = np.nan
    replace_array(cache, "template", template)
    out = tmp_path / "p.png"
    one_line_error(run("pose", "--model", "human", "--size", "16x16", out), "template")
    assert not out.exists()


@pytest.mark.parametrize("damage", ["truncate", "delete", "garbage"])
def test_the_fetch_the_error_names_remakes_a_damaged_cache(cache, damage, monkeypatch):
    # the error says "run `python -m skinrender.people.fetch` to remake it", but fetch
    # looked only at format.npy, said the data was there and remade nothing
    from skinrender.people import fetch

    target = cache / "rig_mixamo_weight.npy"
    data = target.read_bytes()
    target.unlink()
    if damage == "truncate":
        target.write_bytes(data[:len(data) // 2])
    elif damage == "garbage":
        target.write_bytes(b"not an array")
    made = []
    monkeypatch.setattr(fetch, "download_wheel", lambda: "the wheel")
    monkeypatch.setattr(fetch, "convert", lambda wheel, out: made.append((wheel, out)))
    fetch.ensure()
    assert made == [("the wheel", cache)]


def test_fetch_leaves_a_whole_cache_alone(cache, monkeypatch):
    from skinrender.people import fetch

    monkeypatch.setattr(fetch, "convert", lambda wheel, out: pytest.fail("remade"))
    assert fetch.ensure() == cache


def test_fetch_replaces_a_data_path_that_is_a_file_or_a_link(tmp_path):
    # write_folder's rmtree raised (a traceback) on a file or a symbolic link
    from skinrender.people.fetch import write_folder

    for kind in ("file", "link"):
        out = tmp_path / kind / "human"
        out.parent.mkdir()
        if kind == "file":
            out.write_text("x")
        else:
            (tmp_path / kind / "elsewhere").mkdir()
            out.symlink_to(tmp_path / kind / "elsewhere")
        write_folder({"a": np.arange(3)}, out)
        assert out.is_dir() and not out.is_symlink()
        assert np.load(out / "a.npy").tolist() == [0, 1, 2]
        assert sorted(p.name for p in out.parent.iterdir()) == \
            sorted(["human"] + (["elsewhere"] if kind == "link" else []))


def test_a_background_url_is_named_as_given_not_as_a_mangled_local_path(tmp_path):
    # `--background s3://bkt/x.png` said "s3:/bkt/x.png: no such file or folder"
    result = run("walk", "--frames", "1", "--size", "16x16", "--background",
                 "s3://bkt/x.png", tmp_path / "o.gif")
    one_line_error(result, "'--background'", "s3://bkt/x.png: a URL is not read", code=2)
    assert list(tmp_path.iterdir()) == []


def test_a_file_url_background_is_the_file_it_names(tmp_path):
    from PIL import Image

    Image.new("RGB", (4, 4), (255, 0, 0)).save(tmp_path / "red.png")
    plain, url = tmp_path / "plain.gif", tmp_path / "url.gif"
    for out, background in ((plain, tmp_path / "red.png"), (url, f"file://{tmp_path}/red.png")):
        result = run("walk", "--frames", "1", "--size", "16x16", "--background", background,
                     out)
        assert result.exit_code == 0, result.output
    assert plain.read_bytes() == url.read_bytes()


# -- patterns whose names the system refuses ------------------------------------------

@pytest.mark.parametrize("pattern", ["f_%0300d.png", "shard-%0300d.tar", "f_%0245d.png",
                                     "s3://bkt/f_%0300d.png"])
def test_a_pattern_giving_names_too_long_is_a_usage_error_not_a_traceback(
        pattern, tmp_path):
    # an OSError (File name too long) traceback, from the first frame's write or the
    # staging folder's shard; f_%0245d.png's frames fit, its _flow_backward files not
    out = pattern if "://" in pattern else tmp_path / pattern
    one_line_error(run("walk", "--frames", "1", "--size", "16x16", "--flow", out),
                   "OUT", "over the 255 a file name may have", code=2)
    assert list(tmp_path.iterdir()) == []


def test_a_long_pattern_without_files_beside_is_written(tmp_path):
    out = tmp_path / ("f_%0" + "245d.png")      # 251 bytes: too long only for --flow's
    result = run("walk", "--frames", "1", "--size", "16x16", out)
    assert result.exit_code == 0, result.output
    assert [len(p.name) for p in tmp_path.iterdir()] == [251]


def test_a_long_pattern_that_fits_is_written(tmp_path):
    out = tmp_path / ("f_%0" + "234d.png")      # 240 bytes, and 254 with _flow_backward
    result = run("walk", "--frames", "2", "--size", "16x16", "--flow", out)
    assert result.exit_code == 0, result.output
    names = sorted(p.name for p in tmp_path.iterdir())
    assert len(names) == 6 and max(len(n) for n in names) == 254, names


def test_fetch_into_a_cache_it_cannot_make_is_one_line(tmp_path, monkeypatch, capsys):
    # SKINRENDER_CACHE naming a file: fetch's mkdir raised NotADirectoryError (a traceback)
    from skinrender.people import fetch

    (tmp_path / "afile").write_text("x")
    monkeypatch.setenv("SKINRENDER_CACHE", str(tmp_path / "afile"))
    monkeypatch.setattr(fetch, "convert", lambda wheel, out: pytest.fail("converted"))
    assert fetch.main() == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("skinrender: error: "), err
    assert str(tmp_path / "afile") in err[0] and "cannot write: Not a directory" in err[0]
    assert (tmp_path / "afile").read_text() == "x"


@pytest.mark.parametrize("damage", ["truncate", "delete"])
def test_a_damaged_cache_file_names_make_setup(cache, damage):
    target = cache / "faces.npy"
    data = target.read_bytes()
    target.unlink()
    if damage == "truncate":
        target.write_bytes(data[:200])
    one_line_error(run("info", "--model", "human"), str(cache), "unreadable", "faces",
                   "`make setup`")


# -- shards ---------------------------------------------------------------------------

@pytest.mark.parametrize("option", ["--annotations", "--coco"])
def test_annotations_where_the_shards_index_goes_are_refused(option, tmp_path):
    # `--annotations out/shard-index.json out/shard-%06d.tar` exited 0 and the
    # annotations replaced the index: the shards had none
    index = tmp_path / "shard-index.json"
    for given in (index, tmp_path / "." / "shard-index.json"):
        result = run("walk", "--frames", "2", "--size", "16x16", option, given,
                     tmp_path / "shard-%06d.tar")
        one_line_error(result, f"'{option}'", "shards' index", code=2)
        assert list(tmp_path.iterdir()) == []


def test_annotations_beside_shards_under_another_name_are_written(tmp_path):
    result = run("walk", "--frames", "2", "--size", "16x16", "--annotations",
                 tmp_path / "ann.json", tmp_path / "shard-%06d.tar")
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == \
        ["ann.json", "shard-000000.tar", "shard-index.json"]
    import json
    assert json.loads((tmp_path / "shard-index.json").read_text())["format"] == "webdataset"
