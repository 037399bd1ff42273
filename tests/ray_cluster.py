"""Run by tests/test_batch_ray.py inside a private network namespace (``unshare -n``),
where loopback is the only address, so that every byte stays on it and Ray's joining
works: brings loopback up, starts a Ray head (``ray start --head --block``, token
authentication off) in a process group of its own, runs ``skinrender batch ARGS --ray
127.0.0.1:PORT``, then kills the head's process group (never ``ray stop``, which ends
every Ray process on the machine). Prints the batch's output; exits with its status.

    unshare -n python tests/ray_cluster.py TEMP_DIR FOLDER BATCH_ARGS...
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

PORT = 6379          # the namespace's own port space: nothing else listens there
START_SECONDS = 90


def main(temp_dir: str, folder: str, *batch_args: str) -> int:
    subprocess.run(["ip", "link", "set", "lo", "up"], check=True)
    env = dict(os.environ, RAY_AUTH_MODE="disabled", RAY_USAGE_STATS_ENABLED="0")
    log = Path(temp_dir) / "head.log"
    ray = Path(sys.executable).with_name("ray")
    with open(log, "w") as out:
        head = subprocess.Popen([str(ray), "start", "--head", "--block", f"--port={PORT}",
                                 "--num-cpus=2", "--num-gpus=1", f"--temp-dir={temp_dir}",
                                 "--include-dashboard=false", "--disable-usage-stats"],
                                env=env, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
    try:
        wait_started(head, log)
        batch = subprocess.run([sys.executable, "-m", "skinrender", "batch", *batch_args,
                                "--ray", f"127.0.0.1:{PORT}"], cwd=folder, env=env,
                               capture_output=True, text=True, timeout=240)
        sys.stdout.write(batch.stdout)
        sys.stderr.write(batch.stderr)
        return batch.returncode
    finally:
        stop(head)


def wait_started(head: subprocess.Popen, log: Path) -> None:
    deadline = time.monotonic() + START_SECONDS
    while "Ray runtime started" not in log.read_text():
        if head.poll() is not None or time.monotonic() > deadline:
            raise SystemExit(f"the Ray head did not start:\n{log.read_text()}")
        time.sleep(0.1)


def stop(head: subprocess.Popen) -> None:
    """Kill the head's process group (the ray start process, its GCS, raylet and
    agents) and wait until it is gone."""
    try:
        os.killpg(head.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    head.wait()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            os.killpg(head.pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
