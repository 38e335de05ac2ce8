"""The atlas on an existing Dask cluster (`dask scheduler` and two `dask worker`
processes over TCP on loopback, as docs/scale.md sets one up): one worker killed
with SIGKILL mid-run, the atlas still completes, and its table equals the local
one row for row. This is what a club with a cluster relies on."""

import os
import random
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from physics.coaching import atlas
from physics.player import load_player
from physics.scenario import load

ROOT = Path(__file__).resolve().parents[1]
PORTS = range(8700, 8800)  # the Dask ports this project's tests may use
START_TIMEOUT_S = 90.0  # the workers up (each imports numpy, numba, the model)
RUN_TIMEOUT_S = 180.0  # the whole atlas: a hang is a failure, not a stuck CI
REGION = (20.0, 24.0, -1.0, 1.0)  # 3 rows of 2 spots: three blocks for two workers


def free_ports(n: int) -> list[int]:
    """n ports of PORTS that nothing listens on now (tried in a random order, so two
    runs side by side rarely pick the same)."""
    found = []
    for port in random.sample(list(PORTS), len(PORTS)):
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
        found.append(port)
        if len(found) == n:
            return found
    pytest.skip(f"fewer than {n} free ports in {PORTS.start}-{PORTS.stop - 1}")


def start(args: list[str]) -> subprocess.Popen:
    """A Dask process of its own group (so it and its children go with one kill), one
    numba thread, this checkout's code first on its path."""
    env = {**os.environ, "NUMBA_NUM_THREADS": "1",
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.Popen([sys.executable, "-m", *args], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def kill(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    proc.wait(timeout=10)


def strip(rows):
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


def test_a_worker_killed_mid_run_leaves_the_atlas_whole_and_equal_to_the_local_one(tmp_path):
    from dask.distributed import Client

    base, player = load("default"), load_player("academy")
    settings = atlas.Settings("academy", "league", "default", REGION, 2.0, 0)
    # First the local atlas: it also loads (or compiles and caches) the kernels the
    # workers then load from the cache.
    local = atlas.run(base, player, settings, None, workers=0)
    scheduler_port, port_a, port_b = free_ports(3)
    address = f"tcp://127.0.0.1:{scheduler_port}"
    procs = [start(["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port",
                    str(scheduler_port), "--no-dashboard"])]
    try:
        workers = [start(["distributed.cli.dask_worker", address, "--nthreads", "1",
                          "--nworkers", "1", "--no-nanny", "--no-dashboard", "--host",
                          "127.0.0.1", "--worker-port", str(port), "--death-timeout", "60"])
                   for port in (port_a, port_b)]
        procs += workers
        by_port = dict(zip((port_a, port_b), workers, strict=True))
        watcher = Client(address, timeout="30s")
        watcher.wait_for_workers(2, timeout=START_TIMEOUT_S)
        seen = []
        killed = []
        t0 = time.monotonic()

        def on_progress(p: atlas.Progress) -> None:
            seen.append(p.done)
            if p.done > 0 and not killed:
                # The first block has landed: kill a worker that holds a block now, so
                # its work is lost mid-run and must be done again by the other.
                busy = [w for w, tasks in watcher.processing().items() if tasks]
                assert busy, "no block was left running when the first one landed"
                port = int(busy[0].rsplit(":", 1)[1])
                kill(by_port[port])
                killed.append(by_port[port])
            assert time.monotonic() - t0 < RUN_TIMEOUT_S, "the atlas on the cluster hung"

        store = atlas.Store(tmp_path / "cluster", settings)
        try:
            remote = atlas.run(base, player, settings, store, scheduler=address,
                               progress=on_progress)
        finally:
            watcher.close()
        assert len(killed) == 1 and killed[0].returncode == -signal.SIGKILL
        # The kill landed mid-run: blocks were still to come after it.
        assert seen[1] < len(local) and seen[-1] == len(local)
        assert strip(remote) == strip(local)
        done = store.done()
        assert len(done) == len(local)
        assert [(r["p_goal"], r["kick"]) for r in atlas.sorted_rows(done.values())] == \
            [(r["p_goal"], r["kick"]) for r in atlas.sorted_rows(local)]
        assert (tmp_path / "cluster" / "atlas.csv").read_text() == \
            atlas.table_csv(local)
    finally:
        for proc in reversed(procs):
            kill(proc)
