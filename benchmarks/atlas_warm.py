"""Warm starts against cold searches on the same spots (issue 32).

    python benchmarks/atlas_warm.py [--region 20,28,-8,8] [--spacing 2] [--player academy]

The atlas solves a block's first spot cold (the needle, then the whole forgiving
search) and each next spot from its neighbour's kick (one short run that stops
when it stops improving: physics/coaching/atlas.py). Here every spot is also
solved cold, in this process, and both kicks are measured on the same 20,000
plain copies (one seed), so that the difference is the kicks', not the draws'.
Prints the mean and the largest loss of P(goal), in points, and the seconds of
each way.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from physics.chance import evaluate
from physics.coaching import atlas
from physics.kick import Kick
from physics.player import load_player
from physics.realism.league import set_piece
from physics.scenario import load


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--region", default="20,28,-8,8")
    ap.add_argument("--spacing", type=float, default=2.0)
    ap.add_argument("--player", default="academy")
    ap.add_argument("--copies", type=int, default=20_000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    region = tuple(float(v) for v in args.region.split(","))
    player = load_player(args.player)
    base = load("default")
    spots = atlas.grid(region, args.spacing)
    atlas.solve_spot(base, player, spots[0], args.seed)  # warm numba up
    t0 = time.perf_counter()
    warm = [row for b in atlas.blocks(spots) for row in
            atlas.solve_block(base, player, b, args.seed)]
    warm_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    cold = [atlas.solve_spot(base, player, spot, args.seed)[0] for spot in spots]
    cold_s = time.perf_counter() - t0
    losses = []
    print("| spot (x, y) m | warm? | warm P(goal) | cold P(goal) | loss, points |")
    print("|---|---|---|---|---|")
    for w, c in zip(warm, cold, strict=True):
        s = player.for_scenario(set_piece(base, (w["x_m"], w["y_m"])))
        pw = evaluate(s, Kick.from_genes(np.array(w["kick"])), player.scatter, args.copies,
                      seed=424242).p_goal
        pc = evaluate(s, Kick.from_genes(np.array(c["kick"])), player.scatter, args.copies,
                      seed=424242).p_goal
        losses.append(100 * (pc - pw))
        how = "cold" if not w["warm"] else "warm, raced" if w.get("repaired") else "warm"
        print(f"| {w['x_m']:g}, {w['y_m']:g} | {how} | "
              f"{100 * pw:.1f} % | {100 * pc:.1f} % | {losses[-1]:+.1f} |")
    warm_only = [loss for loss, w in zip(losses, warm, strict=True) if w["warm"]]
    repaired = sum(bool(w.get("repaired")) for w in warm)
    print(f"\n{len(spots)} spots ({len(warm_only)} warm-started, {repaired} of them also "
          f"searched cold), {args.player}, "
          f"P(goal) on {args.copies:,} plain copies:")
    print(f"mean loss {statistics.mean(losses):+.2f} points, largest {max(losses):+.1f} "
          f"(warm spots: mean {statistics.mean(warm_only):+.2f}, largest {max(warm_only):+.1f})")
    print(f"seconds: atlas blocks {warm_s:.1f} ({warm_s / len(spots):.3f} a spot), "
          f"all cold {cold_s:.1f} ({cold_s / len(spots):.3f} a spot)")


if __name__ == "__main__":
    main()
