"""App streaming benchmark: the same solve headless and through the app's worker
(streaming the best-so-far flight to two connected websocket clients at about
30 Hz), in one process and one run, plus the click-to-first-stream latency and a
drag's release-to-result time.

    python benchmarks/streaming.py [--repeat 5] [--method paper]
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from pathlib import Path

import numpy as np
import viser

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from viser_clients import connect_clients  # noqa: E402

from app.gui.main import build_app  # noqa: E402
from app.gui.worker import RESOLVE_QUIET_S  # noqa: E402
from physics.solvers import solve  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--method", default="paper")
    args = parser.parse_args()
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = build_app(server, "default")
    stop = threading.Event()
    sockets = connect_clients(server.get_port(), 2, stop)
    while len(server.get_clients()) < 2:
        time.sleep(0.01)
    app.controls.c.method.value = args.method
    s = app.state.scenario
    headless, streamed, rates, first = [], [], [], []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        solve(s, args.method, seed=0)
        headless.append(time.perf_counter() - t0)
        before = app.worker.publishes
        t0 = time.perf_counter()
        assert app.worker.request_solve()
        while app.worker.publishes == before:
            time.sleep(0.0005)
        first.append(time.perf_counter() - t0)
        while app.state.solving:
            time.sleep(0.001)
        elapsed = time.perf_counter() - t0
        streamed.append(app.worker.last_result.seconds)
        rates.append((app.worker.publishes - before) / elapsed)
    release = release_to_result(app, args.repeat)
    stop.set()
    for ws in sockets:
        ws.close()
    app.stop()
    server.stop()
    h, st = float(np.median(headless)), float(np.median(streamed))
    print(f"method {args.method}, default scenario, {args.repeat} solves each, 2 clients")
    print(f"headless solve        median {h:.3f} s")
    print(f"solve while streaming median {st:.3f} s  ({(st / h - 1) * 100:+.0f}%, limit +30%)")
    print(f"stream rate           median {np.median(rates):.1f} updates/s (at least 10)")
    print(f"click to first stream median {np.median(first) * 1000:.1f} ms, "
          f"worst {max(first) * 1000:.1f} ms (limit 500 ms)")
    print(f"release to result     median {np.median(release):.2f} s, worst {max(release):.2f} s "
          f"(a target drag of 15 updates, solved on release with the default method; "
          f"the wait for quiet is {RESOLVE_QUIET_S} s of it)")


def release_to_result(app, repeat: int) -> list[float]:
    """Seconds from a drag's last slider update to the solved kick on screen: the
    burst is one solve, started once the screens are quiet (app/gui/worker.py)."""
    c = app.controls.c
    c.method.value = "default"
    times = []
    for i in range(repeat):
        end = 2.0 if i % 2 == 0 else -2.0
        resolves = app.worker.resolves
        for y in np.linspace(-end, end, 15):
            c.target_y.value = round(float(y), 2)
            time.sleep(0.01)
        released = time.perf_counter()
        while app.worker.resolves == resolves or app.state.solving or app.view.pending:
            time.sleep(0.001)
        times.append(time.perf_counter() - released)
    return times


if __name__ == "__main__":
    main()
