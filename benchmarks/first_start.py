"""A fresh install's first start: import, the app's warm-up and the first solved
kick, timed in a subprocess whose numba cache is an empty folder (nothing compiled
yet), for one or more code paths in the same run (A/B against a worktree).

    python benchmarks/first_start.py [--code /work/wt19base --code .] [--repeats 1]

Each child process runs, with NUMBA_CACHE_DIR set to a new empty temporary folder
and PYTHONPATH set to the code path:

1. import the solver pipeline (physics.solvers, physics.flight);
2. the first solved kick as the app opens on it: `default` method on the default
   scenario (seed 0), then its flight with the keeper (physics.flight.simulate),
   which is what the first screen shows;
3. the rest of the app's warm-up (app/gui/worker.py Worker.warm_up: a few generations of
   both methods and a flight), which in the old code ran before the first solve.

The figure the coach waits for is "first kick": in the old code the warm-up runs
first (the app does not solve before it is done), so its wait is import + warm-up +
first solve; `--order` prints both orders' sums from the stage times.
Each stage's time includes compiling the kernels it meets for the first time.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CHILD = r"""
import json, time
t0 = time.perf_counter()
from physics.scenario import load
from physics.flight import simulate
from physics.solvers import solve
import physics
t_import = time.perf_counter() - t0
s = load("default")
t1 = time.perf_counter()
r = solve(s, "default", seed=0)
f = simulate(s, r.kick)
t_first = time.perf_counter() - t1
t2 = time.perf_counter()
for method in ("default", "paper"):
    solve(s, method, seed=0, generations=3)
simulate(s, solve(s, "default", seed=0, generations=2).kick)
t_rest = time.perf_counter() - t2
print(json.dumps({"code": physics.__file__, "import_s": t_import, "first_solve_s": t_first,
                  "rest_of_warm_up_s": t_rest, "outcome": f.outcome}))
"""


def run_once(code: Path) -> dict:
    with tempfile.TemporaryDirectory(prefix="numba-empty-") as cache:
        env = dict(os.environ, PYTHONPATH=str(code), NUMBA_CACHE_DIR=cache)
        out = subprocess.run([sys.executable, "-c", CHILD], cwd=str(code), env=env,
                             capture_output=True, text=True, check=True)
        return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--code", action="append", type=Path,
                    help="a code path to time (repeatable; default: this checkout)")
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    codes = args.code or [ROOT]
    results: dict[str, list[dict]] = {str(c): [] for c in codes}
    for _ in range(args.repeats):
        for c in codes:  # interleaved: A, B, A, B, ...
            r = run_once(c.resolve())
            results[str(c)].append(r)
            print(json.dumps({"path": str(c), **r}), flush=True)
    for c, rs in results.items():
        med = {k: statistics.median(r[k] for r in rs)
               for k in ("import_s", "first_solve_s", "rest_of_warm_up_s")}
        print(f"{c}: import {med['import_s']:.1f} s, first solve {med['first_solve_s']:.1f} s, "
              f"rest of the warm-up {med['rest_of_warm_up_s']:.1f} s; warm-up first then "
              f"solve (the old app's order): "
              f"{sum(med.values()):.1f} s; first solve first: "
              f"{med['import_s'] + med['first_solve_s']:.1f} s (median of {len(rs)})")


if __name__ == "__main__":
    main()
