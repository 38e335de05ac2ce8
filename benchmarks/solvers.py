"""Solver benchmark: success rate, median Pi and wall time per method, at the
paper's budget (12,000 kick evaluations), over many seeds, in one run.

Methods: the paper's GA, the default method, CMA-ES with IPOP restarts from the
`cma` package and scipy's differential_evolution, all over the same parallel
numba batch cost. Success means a valid goal with Pi <= 0.1158 (the paper's
1.27 cm). Times are wall time inside this process after a warm-up.

    python benchmarks/solvers.py [--seeds 20] [--scenario paper] [--methods ...] [--json]
"""

from __future__ import annotations

import argparse
import json
import time
import warnings

import numpy as np

from physics.core import layout
from physics.flight import fly_population
from physics.scenario import load
from physics.solvers import solve

PAPER_PI = 0.1158
BUDGET = 12000


def batch_cost(p, lo, width):
    def f(u):
        u = np.clip(np.asarray(u, dtype=np.float64), 0.0, 1.0)
        return fly_population(p, lo + u * width)
    return f


def run_cma(scenario, seed):
    import cma

    b = scenario.search.bounds()
    lo, width = b[:, 0], b[:, 1] - b[:, 0]
    fly = batch_cost(scenario.params(), lo, width)
    best = {"cost": np.inf, "outcome": -1}

    def objective(xs):
        res = fly(np.array(xs))
        i = int(np.argmin(res.costs))
        if res.costs[i] < best["cost"]:
            best.update(cost=float(res.costs[i]), outcome=int(res.outcomes[i]))
        return list(res.costs)

    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cma.fmin2(None, rng.random(8), 0.3, parallel_objective=objective, restarts=9,
                  options={"bounds": [0, 1], "maxfevals": BUDGET, "seed": seed + 1,
                           "verbose": -9, "tolfun": 1e-13})
    return best["cost"], best["outcome"], time.perf_counter() - t0


def run_de(scenario, seed):
    from scipy.optimize import differential_evolution

    b = scenario.search.bounds()
    lo, width = b[:, 0], b[:, 1] - b[:, 0]
    fly = batch_cost(scenario.params(), lo, width)
    best = {"cost": np.inf, "outcome": -1}

    def objective(u):  # vectorized: u is (8, S)
        res = fly(u.T)
        i = int(np.argmin(res.costs))
        if res.costs[i] < best["cost"]:
            best.update(cost=float(res.costs[i]), outcome=int(res.outcomes[i]))
        return res.costs

    t0 = time.perf_counter()
    # popsize 3 x 8 genes = 24 per generation; 500 generations = 12,000 kicks.
    differential_evolution(objective, [(0.0, 1.0)] * 8, popsize=3,
                           maxiter=BUDGET // 24 - 1, tol=0, polish=False, seed=seed,
                           vectorized=True, updating="deferred")
    return best["cost"], best["outcome"], time.perf_counter() - t0


def run_engine(method):
    def go(scenario, seed):
        r = solve(scenario, method, seed=seed, max_evaluations=BUDGET)
        return r.cost, layout.OUTCOMES.index(r.outcome), r.seconds
    return go


RUNNERS = {
    "paper": run_engine("paper"),
    "default": run_engine("default"),
    "cma": run_cma,
    "de": run_de,
}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--scenario", default="paper")
    parser.add_argument("--methods", nargs="+", default=list(RUNNERS), choices=list(RUNNERS))
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    scenario = load(args.scenario)
    rows = {}
    for name in args.methods:
        runner = RUNNERS[name]
        runner(scenario, 10_000)  # warm-up: compile or load from numba's cache
        costs, goals, secs = [], [], []
        for seed in range(args.seeds):
            cost, outcome, seconds = runner(scenario, seed)
            costs.append(cost)
            goals.append(outcome == layout.GOAL)
            secs.append(seconds)
        costs_a = np.array(costs)
        ok = np.array(goals) & (costs_a <= PAPER_PI)
        rows[name] = {
            "success": int(ok.sum()), "seeds": args.seeds,
            "best_pi": float(costs_a.min()), "median_pi": float(np.median(costs_a)),
            "worst_pi": float(costs_a.max()), "median_seconds": float(np.median(secs)),
        }
    print(f"scenario {scenario.name}, budget {BUDGET} kick evaluations, {args.seeds} seeds")
    print(f"{'method':10s} {'success':>9s} {'best Pi':>10s} {'median Pi':>10s} "
          f"{'worst Pi':>10s} {'median s':>9s}")
    for name, r in rows.items():
        print(f"{name:10s} {r['success']:4d}/{r['seeds']:<4d} {r['best_pi']:10.3g} "
              f"{r['median_pi']:10.3g} {r['worst_pi']:10.3g} {r['median_seconds']:9.3f}")
    if args.json:
        print(json.dumps({"scenario": scenario.name, "budget": BUDGET, "methods": rows}))


if __name__ == "__main__":
    main()
