"""The forgiving solve's cost and its kick's P(goal), old code against new in one run.

    python benchmarks/forgiving_speed.py --code /work/wt19base --code . [--rounds 3]

For each code path (a subprocess with that PYTHONPATH; rounds interleaved A, B, A,
B, ...): `solve(default scenario, "default", seed, objective="forgiving",
player=academy)` for seeds 0-4 after one warm-up solve, the wall time of each call
in the process (needle stage, forgiving search and the P(goal) reports included),
and its kick. Then every kick's P(goal) is measured in this process by the same
estimator, plain Monte Carlo over 20,000 copies with one seed, so the two codes'
kicks are compared on equal terms (each code's own report is printed too).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

CHILD = r"""
import json, time
import physics
from physics.player import load_player
from physics.scenario import load
from physics.solvers import solve
p = load_player("academy"); s = p.for_scenario(load("default"))
solve(s, "default", seed=0, objective="forgiving", player=p)  # warm
rows = []
for seed in SEEDS:
    t0 = time.perf_counter()
    r = solve(s, "default", seed=seed, objective="forgiving", player=p)
    rows.append({"seed": seed, "seconds": time.perf_counter() - t0,
                 "kick": [float(g) for g in r.kick.genes()], "evaluations": r.evaluations,
                 "report": r.robustness.p_goal, "report_n": r.robustness.n})
print("RESULT " + json.dumps({"code": physics.__file__, "rows": rows}))
"""


def run(code: Path, seeds: list[int]) -> dict:
    env = dict(os.environ, PYTHONPATH=str(code))
    out = subprocess.run([sys.executable, "-c", CHILD.replace("SEEDS", repr(seeds))],
                         cwd=str(code), env=env, capture_output=True, text=True, check=True)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("RESULT ")][-1]
    return json.loads(line[len("RESULT "):])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--code", action="append", type=Path, required=True)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--copies", type=int, default=20_000)
    args = ap.parse_args()
    seeds = list(range(args.seeds))
    times: dict[str, dict[int, list[float]]] = {str(c): {s: [] for s in seeds}
                                                for c in args.code}
    kicks: dict[str, dict] = {}
    for r in range(args.rounds):
        for code in args.code:
            res = run(code.resolve(), seeds)
            print(f"round {r + 1} {code} (load {os.getloadavg()[0]:.2f}): "
                  + ", ".join(f"{row['seconds']:.3f}" for row in res["rows"]), flush=True)
            for row in res["rows"]:
                times[str(code)][row["seed"]].append(row["seconds"])
            kicks[str(code)] = res["rows"]
    # The common measure runs on the last code path given (the new code's estimator
    # option; plain Monte Carlo is the same in both).
    sys.path.insert(0, str(args.code[-1].resolve()))
    from physics.chance import evaluate
    from physics.kick import Kick
    from physics.player import load_player
    from physics.scenario import load

    p = load_player("academy")
    s = p.for_scenario(load("default"))
    print(f"\n| code | seed | solve s (median of {args.rounds}) | evaluations | own report | "
          f"P(goal), {args.copies:,} plain copies |")
    print("|---|---|---|---|---|---|")
    summary = {}
    for code in args.code:
        med, ps = [], []
        for row in kicks[str(code)]:
            t = statistics.median(times[str(code)][row["seed"]])
            pg = evaluate(s, Kick.from_genes(row["kick"]), p.scatter, args.copies, seed=424242,
                          estimator="plain").p_goal
            med.append(t)
            ps.append(pg)
            print(f"| {code} | {row['seed']} | {t:.3f} | {row['evaluations']} | "
                  f"{100 * row['report']:.1f} % ({row['report_n']}) | {100 * pg:.1f} % |")
        summary[str(code)] = (statistics.median(med), sum(ps) / len(ps), ps)
    print()
    for code, (m, mean, _ps) in summary.items():
        print(f"{code}: median solve {m:.3f} s over seeds {seeds[0]}-{seeds[-1]}, "
              f"mean P(goal) {100 * mean:.1f} %")
    if len(args.code) == 2:
        (a, (ma, pa, la)), (b, (mb, pb, lb)) = summary.items()
        print(f"{a} / {b}: {ma / mb:.2f} x; P(goal) {100 * (pb - pa):+.1f} points on the mean; "
              f"per seed {', '.join(f'{100 * (y - x):+.1f}' for x, y in zip(la, lb, strict=True))}")


if __name__ == "__main__":
    main()
