"""Run by tests/test_batch_ray.py inside a private network namespace (``unshare -n``),
where loopback is the only address, so that every byte stays on it and Ray's joining
works: brings loopback up, starts a Ray head (``ray start --head --block``, token
authentication off) in a process group of its own, runs the batches that SPEC lists,
each ``skinrender batch ARGS --ray 127.0.0.1:PORT`` in its folder, then kills the head's
process group (never ``ray stop``, which ends every Ray process on the machine).

SPEC is JSON: [{"folder": ..., "args": [...], "act": null | "interrupt" | "kill" | "nice",
"local": false}, ...]. "interrupt": a SIGINT to the batch once an output of out/ is
finished and another is being written; "kill": a SIGKILL to the actor writing the first
output (its pid is in the temporary file's name); "nice": that actor's niceness, read.
A "local" batch runs with ``--ray`` alone (a local Ray of its own), before the head
starts. RESULTS gets [{"code", "stdout", "stderr", "acted"}, ...] in SPEC's order.

    unshare -n python tests/ray_cluster.py TEMP_DIR SPEC RESULTS [PRIVATE]

With PRIVATE (a folder), a second node joins the head (``--node-name private``, one CPU)
in a mount namespace of its own, where an empty tmpfs lies over PRIVATE: that node shares
no folder of the batches with the driver, which runs on the head (``--node-name head``).

With S3_DUMP in the environment (a folder), moto's S3 server runs in the namespace
(S3_PORT), with a bucket ``cluster``, every node and batch gets its endpoint and
credentials, and after the batches every object is copied into S3_DUMP.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

PORT = 6379          # the namespace's own port space: nothing else listens there
S3_PORT = 5555
START_SECONDS = 90
TEMPORARY = re.compile(r"\.skinrender-[0-9a-f]{8}-[0-9a-f]{8}-([0-9]+)-")


def main(temp_dir: str, spec: str, results: str, private: str | None = None) -> int:
    subprocess.run(["ip", "link", "set", "lo", "up"], check=True)
    # RAY_TMPDIR: a local Ray's files go to the test's folder too.
    env = dict(os.environ, RAY_AUTH_MODE="disabled", RAY_USAGE_STATS_ENABLED="0",
               RAY_TMPDIR=temp_dir)
    log = Path(temp_dir) / "head.log"
    s3 = None
    if os.environ.get("S3_DUMP"):
        s3 = start_s3(env)
    ray = Path(sys.executable).with_name("ray")
    runs = json.loads(Path(spec).read_text())
    done = {k: run_batch(run, env) for k, run in enumerate(runs) if run.get("local")}
    with open(log, "w") as out:
        head = subprocess.Popen([str(ray), "start", "--head", "--block", f"--port={PORT}",
                                 "--num-cpus=2", "--num-gpus=1", f"--temp-dir={temp_dir}",
                                 "--include-dashboard=false", "--disable-usage-stats",
                                 "--node-name=head"],
                                env=env, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
    second = None
    try:
        wait_started(head, log)
        if private is not None:
            second = start_private_node(ray, private, env, Path(temp_dir) / "private.log")
        for k, run in enumerate(runs):
            if not run.get("local"):
                done[k] = run_batch(run, env)
        Path(results).write_text(json.dumps([done[k] for k in range(len(runs))]))
        if s3 is not None:
            dump_s3(Path(os.environ["S3_DUMP"]))
        return 0
    finally:
        if second is not None:
            stop(second)
        stop(head)


def start_s3(env: dict):
    """moto's S3 server on the namespace's loopback, with the bucket ``cluster``."""
    import logging

    import boto3
    from moto.server import ThreadedMotoServer

    logging.getLogger("werkzeug").setLevel(logging.ERROR)
    server = ThreadedMotoServer(ip_address="127.0.0.1", port=S3_PORT, verbose=False)
    server.start()
    env.update(AWS_ENDPOINT_URL=f"http://127.0.0.1:{S3_PORT}", AWS_ACCESS_KEY_ID="testing",
               AWS_SECRET_ACCESS_KEY="testing", AWS_DEFAULT_REGION="us-east-1")
    os.environ.update({k: env[k] for k in ("AWS_ENDPOINT_URL", "AWS_ACCESS_KEY_ID",
                                           "AWS_SECRET_ACCESS_KEY", "AWS_DEFAULT_REGION")})
    boto3.client("s3").create_bucket(Bucket="cluster")
    return server


def dump_s3(folder: Path) -> None:
    import boto3

    client = boto3.client("s3")
    for item in client.list_objects_v2(Bucket="cluster").get("Contents", []):
        path = folder / item["Key"]
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(client.get_object(Bucket="cluster", Key=item["Key"])["Body"].read())


def start_private_node(ray: Path, private: str, env: dict, log: Path) -> subprocess.Popen:
    """A second node whose view of ``private`` is an empty tmpfs of its own."""
    script = (f"mount --make-rprivate / && mount -t tmpfs tmpfs '{private}' && exec "
              f"'{ray}' start --address=127.0.0.1:{PORT} --block --num-cpus=1 "
              "--node-name=private --disable-usage-stats")
    with open(log, "w") as out:
        node = subprocess.Popen(["unshare", "-m", "sh", "-c", script], env=env, stdout=out,
                                stderr=subprocess.STDOUT, start_new_session=True)
    wait_started(node, log)
    deadline = time.monotonic() + START_SECONDS    # until the head counts its CPU
    while time.monotonic() < deadline:
        status = subprocess.run([str(ray), "status", f"--address=127.0.0.1:{PORT}"], env=env,
                                capture_output=True, text=True)
        if "3.0 CPU" in status.stdout or "/3.0 CPU" in status.stdout:
            return node
        time.sleep(0.5)
    raise SystemExit(f"the private node did not join:\n{log.read_text()}")


def run_batch(run: dict, env: dict) -> dict:
    where = [] if run.get("local") else [f"127.0.0.1:{PORT}"]
    batch = subprocess.Popen([sys.executable, "-m", "skinrender", "batch", *run["args"],
                              "--ray", *where], cwd=run["folder"], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    acted = False
    if run.get("act"):
        acted = act(run["act"], batch, Path(run["folder"]) / "out")
    stdout, stderr = batch.communicate(timeout=240)
    return {"code": batch.returncode, "stdout": stdout, "stderr": stderr, "acted": acted}


def act(what: str, batch: subprocess.Popen, out: Path):
    deadline = time.monotonic() + 120
    while batch.poll() is None and time.monotonic() < deadline:
        writing = [int(m[1]) for p in out.iterdir() if (m := TEMPORARY.match(p.name))]
        finished = [p for p in out.iterdir() if not p.name.startswith(".")]
        if writing and what == "kill":
            os.kill(writing[0], signal.SIGKILL)     # an actor of the head started here
            return True
        if writing and what == "nice":
            return {"nice": os.getpriority(os.PRIO_PROCESS, writing[0])}
        if writing and finished and what == "interrupt":
            batch.send_signal(signal.SIGINT)
            return True
        time.sleep(0.02)
    return False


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
