"""The forgiving search's settings against its speed and its kicks' P(goal), in
this process (how docs/scale.md's *Speed against quality* was measured).

    python benchmarks/forgiving_sweep.py --seeds 0-4,10-19 \
        --config '{}' --config '{"forgiving_generations": 40}' \
        --config '{"POOL_FLIGHTS_PER_RUN": 3000, "forgiving_generations": 30}'

A config sets `solve`'s keywords (lower case: forgiving_generations,
forgiving_restarts, forgiving_sigma, forgiving_patience) and module constants
(upper case, of physics/solvers/pool.py or pipeline.py: MIN_ESS, WIDEN, BATCH,
POOL_FLIGHTS_PER_RUN, ...), each config from the shipped values. For each: the
median solve time over the seeds, and the mean P(goal) of the kicks on 20,000
plain copies (one seed), academy on the default scenario.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import physics.solvers.pipeline as pipeline
import physics.solvers.pool as pool
from physics.chance import evaluate
from physics.player import load_player
from physics.scenario import load
from physics.solvers import solve


def seeds_of(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-4,10-19")
    ap.add_argument("--config", action="append", default=[])
    ap.add_argument("--player", default="academy")
    args = ap.parse_args()
    player = load_player(args.player)
    s = player.for_scenario(load("default"))
    seeds = seeds_of(args.seeds)
    shipped = {m: {k: v for k, v in vars(m).items() if k.isupper()} for m in (pool, pipeline)}
    solve(s, "default", seed=0, objective="forgiving", player=player)  # numba warm
    for text in args.config or ["{}"]:
        cfg = json.loads(text)
        for module, values in shipped.items():
            for k, v in values.items():
                setattr(module, k, v)
        kw = {}
        for k, v in cfg.items():
            if k.isupper():
                setattr(pool if hasattr(pool, k) else pipeline, k, v)
            else:
                kw[k] = v
        times, chances = [], []
        for seed in seeds:
            t0 = time.perf_counter()
            r = solve(s, "default", seed=seed, objective="forgiving", player=player, **kw)
            times.append(time.perf_counter() - t0)
            chances.append(evaluate(s, r.kick, player.scatter, 20_000, seed=424242).p_goal)
        print(f"{text}: median {np.median(times):.3f} s, mean P(goal) "
              f"{100 * np.mean(chances):.2f} % (lowest {100 * min(chances):.1f} %) over "
              f"{len(seeds)} seeds: " + " ".join(f"{100 * c:.1f}" for c in chances), flush=True)


if __name__ == "__main__":
    main()
