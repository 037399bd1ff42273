"""A Ray job on a node that shares no folder with the driver (skinrender/batch/remote.py),
without Ray: its local outputs moved under a private root, run there as the command runs,
collected, and written back where the manifest says, replacing an earlier, longer run."""

from __future__ import annotations

import json
from pathlib import Path

from skinrender.batch.jobs import DONE, run_job
from skinrender.batch.manifest import check_job, parse_line
from skinrender.batch.remote import collect, local_outputs, new_root, private_job, write_back


def job_of(folder: Path, line: dict):
    return check_job(parse_line(json.dumps(line), 1, folder))


def test_a_job_run_under_a_private_root_writes_back_what_it_would_write(tmp_path):
    line = {"command": "walk", "model": "capsule", "frames": 2, "size": "32x24",
            "views": 2, "depth": True, "annotations": "meta/a.json", "out": "out/set/"}
    (tmp_path / "out").mkdir()
    reference = tmp_path / "reference"
    reference.mkdir()
    (reference / "out").mkdir()
    assert run_job(job_of(reference, line)).status == DONE

    job = job_of(tmp_path, line)
    assert local_outputs(job) == [str(tmp_path / "out" / "set") + "/",
                                  str(tmp_path / "meta" / "a.json")]
    root = new_root()
    moved = private_job(job, root, folders=())
    assert moved.out.startswith(str(root)) and all(
        str(tmp_path) not in arg or arg.startswith(("--model",)) or str(root) in arg
        for arg in moved.args)
    assert run_job(moved).status == DONE
    files = collect(root)
    assert not root.exists()
    assert not (tmp_path / "out" / "set").exists()       # nothing written in place

    earlier = tmp_path / "out" / "set" / "view1" / "frame_0007.png"
    earlier.parent.mkdir(parents=True)
    earlier.write_bytes(b"an earlier, longer run")
    write_back(job, files)
    made = {p.relative_to(tmp_path).as_posix(): p.read_bytes()
            for p in sorted(tmp_path.rglob("*")) if p.is_file() and "reference" not in p.parts}
    expected = {p.relative_to(reference).as_posix(): p.read_bytes()
                for p in sorted(reference.rglob("*")) if p.is_file()}
    assert made.keys() == expected.keys() and len(made) == 2 * 2 * 2 + 1
    assert made == expected
