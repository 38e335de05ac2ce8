"""The atlas's speed: spots per second on one and on two Dask workers (same spots,
same run), the cost of one spot (cold and warm-started, with the keeper) against
a cold forgiving solve without a keeper, and optionally the whole default grid.

    python benchmarks/atlas.py [--full] [--code /work/wt19base --code .]

With `--code` (benchmarks/ab.py) the whole benchmark runs once per code path, in a
subprocess with that PYTHONPATH, one after the other in the same session.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ab  # noqa: E402


def spot_costs(base, player) -> None:
    from physics.coaching import atlas
    from physics.solvers import solve

    spots = atlas.grid((20.0, 20.5, -6.0, 5.0), 1.0)  # one row of 12
    atlas.solve_block(base, player, spots[:2], 0)  # warm numba up
    rows = []
    for block in atlas.blocks(spots):
        rows += atlas.solve_block(base, player, block, 0)
    cold = [r["seconds"] for r in rows if not r["warm"]]
    warm = [r["seconds"] for r in rows if r["warm"]]
    s = player.for_scenario(base.replace(keeper=None))
    plain = []
    for seed in range(3):
        t0 = time.perf_counter()
        solve(s, "default", seed=seed, objective="forgiving", player=player)
        plain.append(time.perf_counter() - t0)
    every = statistics.median([r["seconds"] for r in rows])
    print(f"one spot, with the keeper: median {every:.2f} s "
          f"over {len(rows)} spots ({len(cold)} cold, median {statistics.median(cold):.2f} s; "
          f"{len(warm)} warm, median {statistics.median(warm):.2f} s)")
    print(f"baseline, a cold forgiving solve without a keeper (3 seeds): median "
          f"{statistics.median(plain):.2f} s")


def scaling(base, player) -> None:
    from physics.coaching import atlas

    region = (20.0, 27.0, -6.0, 5.0)  # 8 rows of 12 = 96 spots, 24 blocks
    n = len(atlas.grid(region, 1.0))
    s = atlas.Settings(player.name, "elite", base.name, region, 1.0, 0)
    times = {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        atlas.run(base, player, s, None, workers=workers)
        times[workers] = time.perf_counter() - t0
        print(f"{workers} worker(s): {n} spots in {times[workers]:.1f} s, "
              f"{n / times[workers]:.2f} spots/s (cluster start-up included)")
    print(f"two workers / one: {times[1] / times[2]:.2f} x (target at least 1.7)")


def full(base, player) -> None:
    from physics.coaching import atlas

    s = atlas.Settings(player.name, "elite", base.name, atlas.DEFAULT_REGION, 1.0, 0)
    n = len(atlas.grid(s.region, s.spacing_m))
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        atlas.run(base, player, s, atlas.Store(d, s), workers=2)
        dt = time.perf_counter() - t0
    print(f"the default grid at 1 m: {n} spots in {dt / 60:.1f} min on two workers, "
          f"{2 * dt / n:.2f} core-seconds a spot (target at most 3 min)")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--full", action="store_true", help="also the whole default grid")
    parser.add_argument("--no-scaling", action="store_true",
                        help="skip the 96 spots on one and two workers")
    parser.add_argument("--full-only", action="store_true", help="only the whole default grid")
    ab.add_arguments(parser)
    args = parser.parse_args()
    if ab.reexec(args, __file__):
        return
    import physics
    from physics.player import load_player
    from physics.scenario import load

    print(f"code: {physics.__file__}", flush=True)
    base = load("default")
    player = load_player("academy")
    if not args.full_only:
        spot_costs(base, player)
        if not args.no_scaling:
            scaling(base, player)
    if args.full or args.full_only:
        full(base, player)


if __name__ == "__main__":
    main()
