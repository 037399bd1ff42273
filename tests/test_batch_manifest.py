"""Batch manifests read and checked before anything runs (skinrender/batch/manifest.py),
and the workers' model cache (skinrender/batch/cache.py)."""

from __future__ import annotations

import json
import os
import shutil

import pytest
from click.testing import CliRunner

from skinrender.batch.cache import ModelCache
from skinrender.batch.manifest import read_manifest
from skinrender.cli import main
from skinrender.loading import bundled_models


def manifest(folder, *lines) -> str:
    path = folder / "jobs.jsonl"
    path.write_text("\n".join(line if isinstance(line, str) else json.dumps(line)
                              for line in lines) + "\n", encoding="utf-8")
    return path


def test_lines_become_the_commands_own_command_lines(tmp_path):
    (tmp_path / "out").mkdir()
    shutil.copytree(bundled_models()["capsule"], tmp_path / "rigs" / "cap")
    path = manifest(tmp_path,
                    {"command": "walk", "model": "rigs/cap", "frames": 4, "fps": 12.5,
                     "skeleton": True, "quiet": False, "out": "out/a.gif"},
                    "",
                    {"command": "pose", "t": -0.5, "weights": True, "out": "out/p.png"},
                    {"command": "pose", "model": "capsule", "weights": "joint1", "pose": 2,
                     "out": "out/q.png"})
    jobs, errors = read_manifest(path)
    assert errors == []
    assert [j.line for j in jobs] == [1, 3, 4]          # blank lines are skipped, counted
    walk, pose, heat = jobs
    assert walk.args == (f"--model={tmp_path / 'rigs' / 'cap'}", "--frames=4", "--fps=12.5",
                         "--skeleton", "--", str(tmp_path / "out" / "a.gif"))
    assert walk.model == str(tmp_path / "rigs" / "cap")
    assert pose.args == ("--t=-0.5", "--weights", "--", str(tmp_path / "out" / "p.png"))
    assert pose.model == "ogre"                          # the CLI's default
    assert heat.args[:2] == ("--model=capsule", "--weights=joint1")   # bundled: by name


def test_every_bad_line_is_named_with_the_clis_words_and_nothing_runs(tmp_path):
    (tmp_path / "out").mkdir()
    good = {"command": "walk", "model": "capsule", "frames": 2, "size": "32x24",
            "out": "out/good.gif"}
    path = manifest(tmp_path, good,
                    {"command": "walk", "fps": "abc", "out": "out/b.gif"},
                    {"command": "walk", "fpss": 3, "out": "out/c.gif"},
                    {"command": "dance", "out": "out/d.gif"},
                    {"command": "pose", "pose": 2, "t": 0.5, "out": "out/e.png"},
                    {"command": "walk", "skeleton": "yes", "out": "out/f.gif"},
                    {"command": "walk", "jobs": 2, "out": "out/g.gif"},
                    {"command": "walk", "out": "../missing/h.gif"},
                    {"command": "walk", "fps": 60, "out": "out/i.gif"},
                    {"command": "export", "method": "dqs", "out": "out/j.glb"},
                    {"command": "walk", "frames": 2, "out": "out/good.gif"},
                    {"command": "walk", "fps": float("nan"), "out": "out/k.gif"},
                    '{"command": "walk",',
                    {"command": "walk", "size": [3, 4], "out": "out/l.gif"},
                    {"command": "compare"},
                    {"command": "walk", "help": True, "out": "out/m.gif"},
                    {"command": "walk", "frames": 2, "out": "new/deep/n.gif"},
                    '{"command": "walk", "out": "o.gif", "x": ' + "[" * 100_000)
    result = CliRunner().invoke(main, ["batch", str(path), "--workers", "1"])
    assert result.exit_code == 1
    lines = result.output.splitlines()
    expected = [
        (2, "Invalid value for '--fps': 'abc' is not a frame rate"),
        (3, "No such option '--fpss'"),
        (4, "unknown command 'dance' (one of walk, play, pose, export, compare, scene)"),
        (5, "give at most one of --pose K, --t T and --clip C"),
        (6, "'skeleton' is a flag: true or false, not \"yes\""),
        (7, "'jobs' is not for a batch job"),
        (8, "Invalid value for OUT: folder"),       # out of the manifest's folder: not made
        (9, "Invalid value for '--fps': 60 is too fast for a GIF"),
        (10, "Invalid value for '--method': glTF has no dual quaternion skinning"),
        (11, "is also an output of line 1"),
        (12, "not JSON: NaN is not a JSON number"),
        (13, "not JSON"),
        (14, "'size' takes a WxH value"),
        (15, "'out' must be the output's path"),
        (16, "'help' is not for a batch job"),
        (18, "not JSON: nested too deeply"),
    ]
    assert len(lines) == len(expected) + 1, result.output
    for (number, text), line in zip(expected, lines):
        assert line.startswith(f"skinrender: error: {path}:{number}: "), line
        assert text in line, line
    assert lines[-1] == f"skinrender: error: {path}: {len(expected)} invalid lines; nothing was run"
    assert os.listdir(tmp_path / "out") == []            # not even the good lines ran,
    assert not (tmp_path / "new").exists()               # nor made their folders


def test_two_lines_writing_one_annotations_file_are_refused(tmp_path):
    for name in ("a", "b", "c"):
        (tmp_path / name).mkdir()
    dataset = {"command": "walk", "frames": 2, "annotations": "a/ann.json"}
    path = manifest(tmp_path, dict(dataset, out="a/"), dict(dataset, out="b/"),
                    dict(dataset, out="c/", annotations="c/ann.json"))
    jobs, errors = read_manifest(path)
    assert [str(e) for e in errors] == [f"{path}:2: annotations {str(tmp_path / 'a/ann.json')!r} "
                                        "is also an output of line 1"]
    assert [job.line for job in jobs] == [1, 3]


def test_jobs_of_two_backends_are_refused(tmp_path):
    path = manifest(tmp_path, {"command": "walk", "backend": "osmesa", "out": "a.gif"},
                    {"command": "walk", "out": "b.gif"},
                    {"command": "walk", "backend": "egl", "out": "c.gif"})
    _, errors = read_manifest(path)
    assert [str(e) for e in errors] == [f"{path}:3: --backend egl: a batch renders through "
                                        "one OpenGL backend, and line 1 asks for osmesa"]


def test_ray_without_ray_installed_says_what_to_install(tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "ray", None)          # import ray fails
    path = manifest(tmp_path, {"command": "walk", "out": "a.gif"})
    result = CliRunner().invoke(main, ["batch", str(path), "--ray"])
    assert result.exit_code == 1
    assert result.output == ("skinrender: error: --ray needs Ray, an optional extra: "
                             "pip install 'skinrender[ray]'\n")
    result = CliRunner().invoke(main, ["batch", "--ray", str(path)])   # --ray first, too
    assert "pip install 'skinrender[ray]'" in result.output


def test_the_model_cache_parses_a_model_once_and_again_when_it_changes(tmp_path):
    folder = tmp_path / "cap"
    shutil.copytree(bundled_models()["capsule"], folder)
    cache = ModelCache()
    first = cache.load(str(folder))
    assert cache.load(str(folder)) is first and cache.load(folder / ".." / "cap") is first
    assert cache.loads == 1
    names = folder / "joints.txt"
    names.write_text("renamed" + names.read_text())
    changed = cache.load(str(folder))
    assert changed is not first and cache.loads == 2
    assert changed.joint_names[0] == "renamed" + first.joint_names[0]
    assert len(cache._models) == 1                      # the old version is dropped


def test_the_model_cache_sees_a_gltf_files_buffer_change_and_keeps_a_few(tmp_path):
    from skinrender.loading import load_model
    from skinrender.exporting import export_gltf

    export_gltf(load_model("capsule"), tmp_path / "cap.gltf", frames=4)
    cache = ModelCache(size=2)
    first = cache.load(str(tmp_path / "cap.gltf"))
    buffer = tmp_path / "cap.bin"
    stat = buffer.stat()
    os.utime(buffer, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))
    assert cache.load(str(tmp_path / "cap.gltf")) is not first and cache.loads == 2
    cache.load("capsule")
    cache.load("fish")
    assert cache.loads == 4 and len(cache._models) == 2     # the oldest went
    cache.load("capsule")
    assert cache.loads == 4


def test_a_model_that_fails_to_load_is_not_kept(tmp_path):
    from skinrender.errors import SkinrenderError

    folder = tmp_path / "cap"
    shutil.copytree(bundled_models()["capsule"], folder)
    (folder / "weights.dmat").write_text("2 2\n1 0\n")
    cache = ModelCache()
    with pytest.raises(SkinrenderError, match="weights.dmat"):
        cache.load(str(folder))
    with pytest.raises(SkinrenderError, match="weights.dmat"):
        cache.load(str(folder))
    assert cache._models == {}


def test_jobs_go_first_to_a_worker_that_has_their_model():
    from skinrender.batch.jobs import Job, Queue

    jobs = [Job(k, "pose", (), f"/o/{k}.png", model) for k, model in
            enumerate(["ogre", "fish", "ogre", "capsule", "fish"], start=1)]
    queue = Queue(jobs)
    assert queue.take("fish").line == 2
    assert queue.take("fish").line == 5
    assert queue.take("fish").line == 1              # no fish left: the first in line
    assert queue.take(None).line == 3
    queue.put_back(jobs[0])                          # a job to run again goes first
    assert queue.take("capsule").line == 4 and queue.take("capsule").line == 1
    assert not queue


def test_the_tally_counts_each_job_by_its_latest_result():
    from skinrender.batch.jobs import Job, Result
    from skinrender.batch.report import Tally
    from skinrender.cli.batch import progress_label

    jobs = [Job(line=k, command="walk", args=(), out=f"{k}.gif", model="ogre")
            for k in range(1, 6)]
    tally = Tally(jobs)
    assert progress_label(tally) == "batch: 0 done, 0 failed, 5 left"
    tally.add(Result(1, "1.gif", "skipped"))
    tally.add(Result(2, "2.gif", "done"))
    tally.add(Result(3, "3.gif", "failed"))
    tally.add(Result(3, "3.gif", "done"))               # a later result replaces it
    assert tally.counts() == {"done": 2, "failed": 0, "skipped": 1, "interrupted": 0,
                              "not run": 2}
    assert progress_label(tally) == "batch: 2 done, 0 failed, 2 left"
    assert tally.summary() == "2 done, 0 failed, 1 skipped, 2 not run"


def test_a_number_option_given_a_list_says_what_kind_of_value_it_takes(tmp_path):
    path = tmp_path / "jobs.jsonl"
    path.write_text(json.dumps({"command": "walk", "frames": [2], "out": "a.gif"}) + "\n")
    result = CliRunner().invoke(main, ["batch", str(path)])
    assert result.exit_code == 1
    assert f"{path}:1: 'frames' takes an integer value (a string or a number), not [2]" \
        in result.output
