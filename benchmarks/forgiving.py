"""The needle kick against the most forgiving kick: P(goal) of each under the
three shipped player profiles, on the default scenario and the paper's, with the
player's limits as the search ranges. Also the cost of one P(goal) report
(2,000 Monte Carlo copies) beside the plain flight of the same 2,000 kicks.

The paper's scenario is flown with a 3 s horizon instead of its 0.5 s, which no
human kick speed reaches the goal within.

    python benchmarks/forgiving.py [--seeds 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from physics.chance import (
    evaluate,
    genes_from_terms,
    perturbed_terms,
    standard_normals,
    terms_array,
)
from physics.flight import fly_population
from physics.player import load_player, shipped_players
from physics.scenario import load
from physics.solvers import solve


def timing() -> None:
    s = load("default")
    player = load_player("academy")
    kick = solve(player.for_scenario(s), "default", seed=0).kick
    evaluate(s, kick, player.scatter, n=2000, seed=0)  # warm
    genes = genes_from_terms(perturbed_terms(terms_array(kick, s), player.scatter,
                                             standard_normals(2000, 0)), s)
    report, plain = [], []
    for _ in range(7):
        t0 = time.perf_counter()
        evaluate(s, kick, player.scatter, n=2000, seed=0)
        report.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        fly_population(s.params(), genes)
        plain.append(time.perf_counter() - t0)
    print(f"P(goal) report, 2,000 copies: {min(report):.4f} s (best of 7); the same 2,000 "
          f"kicks flown plainly: {min(plain):.4f} s")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=3)
    args = parser.parse_args()
    timing()
    scenarios = {"default": load("default"), "paper (t_max 3 s)": load("paper").replace(
        t_max_s=3.0)}
    print("| scenario | player | needle P(goal) | forgiving P(goal) | gain | forgiving solve (s) |")
    print("|---|---|---|---|---|---|")
    for sname, base in scenarios.items():
        for pname in ("elite", "academy", "youth"):
            assert pname in shipped_players()
            player = load_player(pname)
            s = player.for_scenario(base)
            needle, forgiving, seconds = [], [], []
            for seed in range(args.seeds):
                r = solve(s, "default", seed=seed, objective="forgiving", player=player)
                needle.append(r.needle_robustness.p_goal)
                forgiving.append(r.robustness.p_goal)
                seconds.append(r.seconds)
            n, f = float(np.mean(needle)), float(np.mean(forgiving))
            print(f"| {sname} | {pname} | {100 * n:.1f} % | {100 * f:.1f} % | "
                  f"{100 * (f - n):+.1f} points | {np.median(seconds):.2f} |")
    print(f"(means over seeds 0-{args.seeds - 1}; each P(goal) from 2,000 held-out copies)")


if __name__ == "__main__":
    main()
