"""The atlas's whole-process times (issue 32), code A against code B in one run.

    python benchmarks/atlas_scale.py --code /work/wt32base --code . [--rounds 2]
    python benchmarks/atlas_scale.py --code . --workers 1,2      # the Amdahl fit
    python benchmarks/atlas_scale.py --code . --grid             # the 1 m default grid

Each figure is `python -m app.cli atlas --player academy ...` run as a newcomer runs
it (a fresh process, a fresh --out folder, the LocalCluster started and stopped,
numba's cache warm), timed from start to exit; rounds interleave the codes
(A, B, A, B). With two worker counts, Amdahl's law T(n) = T1 ((1 - p) + p / n) is
fitted to the medians and its speed-up on 64 workers printed.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SMALL = ("20,28,-8,8", "2")  # the 45 spots


def atlas_once(code: Path, region: str | None, spacing: str, workers: int) -> float:
    env = dict(os.environ, PYTHONPATH=str(code))
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "app.cli", "atlas", "--player", "academy",
               "--spacing", spacing, "--workers", str(workers), "--out", out, "--json"]
        if region is not None:
            cmd += ["--region", region]
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=str(code), env=env, check=True, capture_output=True)
        return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--code", action="append", type=Path, required=True)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--workers", default="2", help="worker counts, e.g. 1,2")
    ap.add_argument("--grid", action="store_true", help="the whole default grid at 1 m instead")
    args = ap.parse_args()
    counts = [int(w) for w in args.workers.split(",")]
    region, spacing = (None, "1") if args.grid else SMALL
    what = "the default grid at 1 m (1,311 spots)" if args.grid else "45 spots (20-28 m, 2 m)"
    times: dict[tuple[str, int], list[float]] = {}
    for code in args.code:  # numba's cache warm for each code path, as on a second start
        atlas_once(code.resolve(), "20,22,-2,2", "2", 0)
    for r in range(args.rounds):
        for code in args.code:
            for w in counts:
                t = atlas_once(code.resolve(), region, spacing, w)
                times.setdefault((str(code), w), []).append(t)
                print(f"round {r + 1}: {code}, {w} worker(s): {t:.1f} s "
                      f"(load {os.getloadavg()[0]:.2f})", flush=True)
    print(f"\n{what}, whole process, median of {args.rounds}:")
    for (code, w), ts in times.items():
        print(f"  {code}, {w} worker(s): {statistics.median(ts):.1f} s")
    if len(args.code) == 2 and len(counts) == 1:
        (a, ta), (b, tb) = ((c, statistics.median(ts)) for (c, _), ts in times.items())
        print(f"  {a} / {b}: {ta / tb:.2f} x")
    if 1 in counts and 2 in counts:
        for code in args.code:
            t1 = statistics.median(times[(str(code), 1)])
            t2 = statistics.median(times[(str(code), 2)])
            p = min(max(2.0 * (1.0 - t2 / t1), 0.0), 1.0)
            s64 = 1.0 / ((1.0 - p) + p / 64)
            print(f"  {code}: 2 workers give {t1 / t2:.2f} x one; Amdahl's parallel share "
                  f"p = {p:.3f}, so 64 workers would give {s64:.1f} x one "
                  f"({t1 / s64:.1f} s for these spots)")


if __name__ == "__main__":
    main()
