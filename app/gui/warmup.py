"""Compile (or load from numba's cache) every kernel the app calls, so that no
screen waits on a compile.

On a first start the compile takes 30-100 s of pure Python in numba, which holds the
GIL: run in the server's process, it starved viser's event loop, and the page that
answered in 2-4 s stayed an empty scene with a few words until it ended (issue 29).
So the app compiles in a child process (`python -m app.gui.warmup`), which fills
numba's on-disk cache (every kernel is `cache=True`) while the server stays free to
draw the opening kick; the server then loads the compiled kernels in a second or two.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

# The code root whose `physics` the child must import: the one this process runs.
CODE_ROOT = Path(__file__).resolve().parent.parent.parent
CHILD_TIMEOUT_S = 900.0  # far past the slowest first start measured (85 s)
FIRST_START_WORDS = "about 30 s on first start"


def warm_kernels(s=None) -> None:
    """Every kernel the worker and the animator call, once: both methods' solves, a
    flight, a chance of scoring, the keeper's judgement and the wall's jump."""
    from physics import keeper
    from physics.chance import evaluate
    from physics.core.kernels import wall_top
    from physics.flight import simulate
    from physics.player import load_player
    from physics.scenario import load
    from physics.solvers import solve

    s = load("default") if s is None else s
    for method in ("default", "paper"):
        solve(s, method, seed=0, generations=3)
    flight = simulate(s, solve(s, "default", seed=0, generations=2).kick)
    evaluate(s, flight.kick, load_player("league").scatter, n=16, seed=0)
    if s.keeper is not None:
        keeper.judge_flight(s, flight)
    wall_top(s.params(), 0.1)


def warm_in_child(tick: Callable[[float], None] | None = None, period_s: float = 1.0,
                  stopped: Callable[[], bool] | None = None) -> bool:
    """Run `warm_kernels` in a child process, calling tick(seconds so far) about once
    a period while it runs; whether it succeeded (if not, the caller compiles here).
    stopped: the app is stopping (the child is killed, not left compiling)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(CODE_ROOT), *filter(None, [env.get("PYTHONPATH")])])
    start = time.monotonic()
    errors = tempfile.TemporaryFile()  # a file, not a pipe: a full pipe would block it
    try:
        child = subprocess.Popen([sys.executable, "-m", "app.gui.warmup"], cwd=CODE_ROOT,
                                 env=env, stdin=subprocess.DEVNULL,
                                 stdout=subprocess.DEVNULL, stderr=errors)
    except OSError as exc:
        errors.close()
        print(f"freekick: cannot start the warm-up process ({exc}); compiling here",
              file=sys.stderr, flush=True)
        return False
    try:
        while True:
            try:
                child.wait(timeout=period_s)
                break
            except subprocess.TimeoutExpired:
                elapsed = time.monotonic() - start
                if elapsed > CHILD_TIMEOUT_S or (stopped is not None and stopped()):
                    child.kill()
                    child.wait()
                    return False
                if tick is not None:
                    tick(elapsed)
    finally:
        if child.poll() is None:  # the app stopped meanwhile
            child.kill()
            child.wait()
    errors.seek(0)
    err = errors.read().decode("utf-8", "replace").strip().splitlines()
    errors.close()
    if child.returncode != 0:
        print(f"freekick: the warm-up process failed ({err[-1] if err else child.returncode});"
              " compiling here", file=sys.stderr, flush=True)
        return False
    return True


if __name__ == "__main__":
    warm_kernels()
