"""Outputs at URLs (issue 26): a walk written to a bucket of a real S3 API (moto's server
on loopback) has the bytes of the same walk written locally; the bucket, the package and
the credentials are checked before anything renders; a stop leaves only whole objects;
a batch writes to the bucket and skips what is there."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from io import BytesIO
from pathlib import Path

import numpy as np
import pytest

from .conftest import ROOT
from .s3_helpers import s3, s3_server  # noqa: F401  (fixtures)

WALK = ["walk", "--model", "capsule", "--frames", "3", "--size", "32x24", "--backend",
        "osmesa", "-q"]


def skinrender(*args, env=None, cwd=ROOT, timeout=120):
    # PYTHONPATH: this checkout's package also where the command runs in another folder
    return subprocess.run([sys.executable, "-m", "skinrender", *args], cwd=cwd,
                          env={**os.environ, "PYTHONPATH": str(ROOT), **(env or {})},
                          capture_output=True, text=True, timeout=timeout)


def files(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_a_dataset_written_to_s3_has_the_bytes_of_one_written_locally(s3, tmp_path):
    bucket = s3.bucket()
    dataset = ["--views", "2", "--depth", "--mask", "--flow"]
    local = skinrender(*WALK, *dataset, "--annotations", str(tmp_path / "ann.json"),
                       str(tmp_path / "set") + "/")
    assert local.returncode == 0, local.stderr
    staging = tmp_path / "staging"
    staging.mkdir()
    remote = skinrender(*WALK, *dataset, "--annotations", f"s3://{bucket}/meta/ann.json",
                        f"s3://{bucket}/set/", env={"TMPDIR": str(staging)})
    assert remote.returncode == 0, remote.stderr
    expected = files(tmp_path / "set")
    assert len(expected) == 2 * 3 * 5
    assert s3.objects(bucket, "set/") == expected
    assert s3.objects(bucket, "meta/") == {"ann.json": (tmp_path / "ann.json").read_bytes()}
    assert list(staging.iterdir()) == []             # the staging folder is gone
    assert s3.uploads(bucket) == []

    # A GIF and a pattern too; a shorter run replaces the earlier one's frames.
    gif = skinrender(*WALK, f"s3://{bucket}/w.gif")
    assert gif.returncode == 0, gif.stderr
    local_gif = skinrender(*WALK, str(tmp_path / "w.gif"))
    assert local_gif.returncode == 0
    assert s3.objects(bucket, "w.gif") == {"": (tmp_path / "w.gif").read_bytes()}
    for out in (f"s3://{bucket}/set/", str(tmp_path / "set")):
        shorter = skinrender(*WALK[:4], "2", *WALK[5:], *dataset, out)
        assert shorter.returncode == 0, shorter.stderr
    assert s3.objects(bucket, "set/") == files(tmp_path / "set")
    assert len(files(tmp_path / "set")) == 2 * 2 * 5


@pytest.mark.parametrize("case", ["bucket", "credentials", "protocol", "package", "kind"])
def test_a_url_that_cannot_be_written_is_one_line_and_exit_2_before_rendering(
        s3, tmp_path, case):
    import importlib.util

    bucket = s3.bucket()
    url = {"bucket": "s3://no-such-bucket-here/set/", "credentials": f"s3://{bucket}/set/",
           "protocol": "nosuch://place/set/", "package": "gs://some-bucket/set/",
           "kind": f"s3://{bucket}/set/x.bmp"}[case]
    if case == "package" and importlib.util.find_spec("gcsfs") is not None:
        pytest.skip("gcsfs is installed")
    env = {"TMPDIR": str(tmp_path)}
    if case == "credentials":
        env.update(AWS_ACCESS_KEY_ID="", AWS_SECRET_ACCESS_KEY="",
                   AWS_SHARED_CREDENTIALS_FILE=str(tmp_path / "none"),
                   AWS_CONFIG_FILE=str(tmp_path / "none"))
    proc = skinrender(*WALK, "--depth", url, env=env)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and url in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr
    words = {"bucket": "no such bucket", "credentials": "no credentials",
             "protocol": "no filesystem for nosuch://", "package": "needs gcsfs",
             "kind": "a URL OUT is"}[case]
    assert words in lines[0]
    assert s3.objects(bucket) == {} and list(tmp_path.iterdir()) == []


def start(args, env) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "skinrender", *args], cwd=ROOT,
                            env={**os.environ, **env}, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def whole(key: str, data: bytes) -> bool:
    from PIL import Image

    if key.endswith(".png"):
        with Image.open(BytesIO(data)) as image:
            image.load()
        return True
    if key.endswith(".npy"):
        return np.load(BytesIO(data)).shape == (24, 32)
    return json.loads(data) is not None


@pytest.mark.slow
def test_a_stop_leaves_only_whole_objects_and_no_temporary(s3, tmp_path):
    staging = tmp_path / "staging"
    staging.mkdir()
    env = {"TMPDIR": str(staging)}
    # Stopped while rendering: nothing is uploaded, the staging folder goes.
    bucket = s3.bucket()
    proc = start([*WALK[:4], "100000", *WALK[5:], "--depth", f"s3://{bucket}/set/"], env)
    deadline = time.monotonic() + 60
    while not any(p.is_file() for p in staging.rglob("*.png")):
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert s3.objects(bucket) == {} and s3.uploads(bucket) == []
    assert list(staging.iterdir()) == []

    # Killed outright while uploading: what is there is whole, no upload is left open.
    bucket = s3.bucket()
    proc = start([*WALK[:4], "400", *WALK[5:], "--depth", f"s3://{bucket}/set/"], env)
    deadline = time.monotonic() + 120
    def uploaded():     # objects of the output (not the marker of the check before it)
        listed = s3.client.list_objects_v2(Bucket=bucket).get("Contents", [])
        return [o for o in listed if ".skinrender-check-" not in o["Key"]]

    while not uploaded():
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=60)
    objects = s3.objects(bucket, "set/")
    assert 0 < len(objects) < 800
    assert all(whole(key, data) for key, data in objects.items())
    assert "frame_0000.png" not in objects        # the first frame goes last
    assert s3.uploads(bucket) == []


def test_shards_read_by_webdataset_hold_every_frame_and_view_once(s3, tmp_path):
    wds = pytest.importorskip("webdataset")
    bucket = s3.bucket()
    dataset = ["--views", "2", "--depth", "--mask", "--normals", "--shard-size", "4"]
    local = skinrender(*WALK, *dataset, str(tmp_path / "shard-%06d.tar"))
    assert local.returncode == 0, local.stderr
    remote = skinrender(*WALK, *dataset, f"s3://{bucket}/set/shard-%06d.tar")
    assert remote.returncode == 0, remote.stderr
    made = files(tmp_path)
    assert sorted(made) == ["shard-000000.tar", "shard-000001.tar", "shard-index.json"]
    assert s3.objects(bucket, "set/") == made       # the same bytes, whole shards
    plain = skinrender(*WALK, *dataset[:-2], str(tmp_path / "plain") + "/")
    assert plain.returncode == 0, plain.stderr
    frames = files(tmp_path / "plain")

    index = json.loads(made["shard-index.json"])
    assert index["samples"] == 6 and index["shard_size"] == 4
    assert [s["samples"] for s in index["shards"]] == [4, 2]
    assert index["members"] == ["png", "depth.npy", "mask.png", "normals.npy", "json"]
    urls = [str(tmp_path / s["name"]) for s in index["shards"]]
    samples = list(wds.WebDataset(urls, shardshuffle=False))
    keys = [s["__key__"] for s in samples]
    assert keys == [f"view{v}/frame_000{k}" for k in range(3) for v in range(2)]
    for sample in samples:
        view, name = sample["__key__"].split("/")
        for member in ("png", "depth.npy", "mask.png", "normals.npy"):
            suffix = "." + member if member == "png" else "_" + member
            assert sample[member] == frames[f"{view}/{name}{suffix}"], sample["__key__"]
        record = json.loads(sample["json"])
        assert (record["view"], record["index"]) == (int(view[4:]), int(name[-4:]))
        assert len(record["joints_pixel"]) == len(record["joints_world"]) > 0


def test_shards_over_an_input_are_refused(tmp_path):
    (tmp_path / "shard-index.json").write_text('{"a": ["segment0"]}')
    proc = skinrender(*WALK, "--parts", str(tmp_path / "shard-index.json"),
                      str(tmp_path / "shard-%06d.tar"))
    assert proc.returncode == 2, proc.stderr
    assert "is an input of" in proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["shard-index.json"]


def test_a_batch_writes_to_s3_names_each_node_and_skips_what_is_there(s3, tmp_path):
    bucket = s3.bucket()
    lines = [{"command": "walk", "model": "capsule", "frames": 2, "size": "32x24",
              "out": f"s3://{bucket}/b/w{k}.gif"} for k in range(2)]
    lines.append({"command": "walk", "model": "capsule", "frames": 2, "size": "32x24",
                  "depth": True, "out": f"s3://{bucket}/b/frames/"})
    (tmp_path / "m.jsonl").write_text("".join(json.dumps(line) + "\n" for line in lines))
    report = f"s3://{bucket}/reports/r.json"
    args = ["batch", "m.jsonl", "--workers", "1", "--report", report, "--report", "r.html",
            "-q"]
    first = skinrender(*args, cwd=tmp_path, timeout=240)
    assert first.returncode == 0, first.stderr
    objects = s3.objects(bucket, "b/")
    assert sorted(objects) == ["frames/frame_0000.png", "frames/frame_0000_depth.npy",
                               "frames/frame_0001.png", "frames/frame_0001_depth.npy",
                               "w0.gif", "w1.gif"]
    rows = json.loads(s3.objects(bucket, "reports/")["r.json"])["jobs"]
    assert [r["status"] for r in rows] == ["done"] * 3
    assert {r["node"] for r in rows} == {os.uname().nodename}
    page = (tmp_path / "r.html").read_text()        # each output's picture, from the bucket
    assert page.count('<img src="data:image/png;base64,') == 3, page
    assert f'href="s3://{bucket}/b/w0.gif"' in page
    assert page.count(f"· on {os.uname().nodename}</span>") == 3      # each job's node
    again = skinrender(*args, cwd=tmp_path, timeout=240)
    assert again.returncode == 0, again.stderr
    rows = json.loads(s3.objects(bucket, "reports/")["r.json"])["jobs"]
    assert [r["status"] for r in rows] == ["skipped"] * 3
    # Two lines may not write one object.
    (tmp_path / "two.jsonl").write_text(json.dumps(lines[0]) + "\n" + json.dumps(lines[0]))
    clash = skinrender("batch", "two.jsonl", "-q", cwd=tmp_path)
    assert clash.returncode == 1 and "is also an output of line 1" in clash.stderr


@pytest.mark.slow
def test_the_readmes_shards_command_works_against_moto(s3, tmp_path):
    """The README's command as written (the Fox's Run clip to shards in s3://bucket/), at
    a small size so that the test is quick: every frame once, read back by webdataset."""
    import shlex

    from .conftest import CORPUS

    wds = pytest.importorskip("webdataset")
    if not (CORPUS / "gltf" / "Fox.glb").exists():
        pytest.skip("Fox.glb is not in ../shared/corpus")
    line = next(line for line in (ROOT / "README.md").read_text().splitlines()
                if "s3://bucket/" in line and line.startswith("    skinrender play"))
    argv = shlex.split(line)[1:]
    argv[argv.index("--model") + 1] = str(CORPUS / "gltf" / "Fox.glb")
    with contextlib.suppress(s3.client.exceptions.BucketAlreadyOwnedByYou):
        s3.client.create_bucket(Bucket="bucket")
    proc = skinrender(*argv[:-1], "--size", "48x32", "--fps", "8", "-q", argv[-1],
                      timeout=300)
    assert proc.returncode == 0, proc.stderr
    # The Fox is modelled in centimetres: its millimetre depth is clipped, and the note
    # names the output as given, not the folder it was staged in.
    assert "skinrender: note: s3://bucket/fox/shard-%06d.tar: " in proc.stderr, proc.stderr
    assert "staging" not in proc.stderr
    objects = s3.objects("bucket", "fox/")
    index = json.loads(objects["shard-index.json"])
    assert index["members"][:2] == ["png", "depth.png"] and "flow_forward.png" in \
        index["members"] and "flow_backward.png" in index["members"] \
        and "mask.png" in index["members"]
    for shard in index["shards"]:
        (tmp_path / shard["name"]).write_bytes(objects[shard["name"]])
    samples = list(wds.WebDataset([str(tmp_path / s["name"]) for s in index["shards"]],
                                  shardshuffle=False))
    assert [s["__key__"] for s in samples] == \
        [f"view0/frame_{k:04d}" for k in range(index["frames"])]
    assert index["frames"] > 1 and all(set(index["members"]) <= set(s) for s in samples)


def test_the_api_writes_to_a_url_as_the_command_does(s3, tmp_path, monkeypatch):
    import skinrender

    bucket = s3.bucket()
    model = skinrender.load("capsule")
    frames = dict(frames=2, size=(32, 24), depth=True, backend="osmesa")
    made = skinrender.write(skinrender.render(model, **frames), f"s3://{bucket}/api/")
    assert made == f"s3://{bucket}/api/"
    skinrender.write(skinrender.render(model, **frames), tmp_path / "api")
    assert s3.objects(bucket, "api/") == files(tmp_path / "api")
    # The endpoint as a storage option, shards of two samples.
    monkeypatch.delenv("AWS_ENDPOINT_URL")
    options = {"endpoint_url": s3.endpoint}
    skinrender.write(skinrender.render(model, **frames), f"s3://{bucket}/sh/s-%03d.tar",
                     storage_options=options, shard_size=1)
    assert sorted(s3.objects(bucket, "sh/")) == ["s-000.tar", "s-001.tar", "s-index.json"]


def test_a_url_only_where_walk_and_play_write(s3):
    bucket = s3.bucket()
    proc = skinrender("export", "--model", "capsule", f"s3://{bucket}/x.glb")
    assert proc.returncode == 2 and "a URL is for the outputs of walk and play" in proc.stderr
    assert s3.objects(bucket) == {}


@pytest.mark.slow
def test_stopped_shards_leave_nothing(tmp_path):
    staging = tmp_path / "staging"
    staging.mkdir()
    proc = start([*WALK[:4], "100000", *WALK[5:], "--depth",
                  str(tmp_path / "shard-%06d.tar")], {"TMPDIR": str(staging)})
    deadline = time.monotonic() + 60
    while not any(p.is_file() for p in staging.rglob("*.png")):
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["staging"]
    assert list(staging.iterdir()) == []


def test_a_store_without_write_permission_is_one_line_before_rendering(tmp_path,
                                                                      monkeypatch):
    """No permission to write (what s3fs raises, PermissionError, for S3's AccessDenied:
    moto's server grants every request, so a store of fsspec's memory filesystem that
    refuses writes stands in): one line naming the URL, exit 2, nothing rendered."""
    import fsspec
    from click.testing import CliRunner
    from fsspec.implementations.memory import MemoryFileSystem

    from skinrender.cli import main

    class Refusing(MemoryFileSystem):
        protocol = ("refusing",)
        store = {}
        pseudo_dirs = [""]

        def pipe_file(self, path, value, **kwargs):
            raise PermissionError(13, "Access Denied")

        def _open(self, path, mode="rb", **kwargs):
            if "w" in mode or "a" in mode:
                raise PermissionError(13, "Access Denied")
            return super()._open(path, mode, **kwargs)

    fsspec.register_implementation("refusing", Refusing, clobber=True)
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    result = CliRunner().invoke(main, [*WALK, "--depth", "refusing://bucket/set/"])
    assert result.exit_code == 2, result.output
    line, = result.output.strip().splitlines()
    assert "refusing://bucket/set/" in line and "permission denied" in line, line
    assert Refusing.store == {} and list(tmp_path.iterdir()) == []
