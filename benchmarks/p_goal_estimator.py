"""The control-variate P(goal) (physics/control_variate.py) against a 100,000-copy
plain Monte Carlo reference on six situations, and the cost of one report, old
code against new in one run.

    python benchmarks/p_goal_estimator.py [--runs 20] [--flights 300]
        [--code /work/wt19base --code .]

Accuracy (this process, the new code): for each situation, the reference P(goal)
from 100,000 plain copies (seed 777); then `--runs` control-variate estimates from
`--flights` flights each (seeds 1, 2, ...): their mean against the reference, their
spread, their reported 95 % half-width against the Wilson half-width of 2,000 plain
copies at the reference's P(goal), and how many of the intervals cover the
reference. With `--code`, the cost of `evaluate` in each code path: 2,000 plain
copies (the solve's report in both), and where the code has it the control
variate from 300 flights; median of 15 after a warm-up, rounds interleaved.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

TIMING = r"""
import json, statistics, sys, time
sys.path.insert(0, BENCHMARKS)
import ab  # noqa: F401  (the old layout's modules under the new names)
import physics
from physics.player import load_player
from physics.chance import evaluate
from physics.scenario import load
from physics.solvers import REPORT_COPIES, solve
p = load_player("academy"); s = p.for_scenario(load("default"))
kick = solve(s, "default", seed=0).kick
out = {"code": physics.__file__}
kinds = [("plain", 2000, {})]
try:
    import physics.control_variate  # noqa: F401  (the new code only)
    kinds.append(("control-variate", 300, {"estimator": "control-variate"}))
except ImportError:
    pass
for name, n, kw in kinds:
    evaluate(s, kick, p.scatter, n, seed=1, **kw)
    ts = []
    for i in range(15):
        t0 = time.perf_counter(); r = evaluate(s, kick, p.scatter, n, seed=2 + i, **kw)
        ts.append(time.perf_counter() - t0)
    out[name] = {"n": n, "median_s": statistics.median(ts),
                 "half_width": (r.ci95[1] - r.ci95[0]) / 2}
print("RESULT " + json.dumps(out))
""".replace("BENCHMARKS", repr(str(Path(__file__).resolve().parent)))


def situations():
    from physics.player import load_player
    from physics.realism.league import set_piece
    from physics.scenario import load
    from physics.solvers import solve

    base = load("default")
    academy, elite, youth = (load_player(n) for n in ("academy", "elite", "youth"))
    out = []

    def add(name, s, player, objective="needle"):
        s = player.for_scenario(s)
        r = solve(s, "default", seed=0, objective=objective,
                  player=player if objective == "forgiving" else None)
        out.append((name, s, r.kick, player))

    add("default (league keeper, jumping wall), academy, needle kick", base, academy)
    add("default, academy, forgiving kick", base, academy, "forgiving")
    add("default with a 3 m/s cross-wind, academy", base.replace(wind_mps=(0.0, 3.0, 0.0)),
        academy)
    add("default with a 4 m/s head-wind, youth", base.replace(wind_mps=(4.0, 0.0, 0.0)), youth)
    add("25 m out, 8 m left (league wall and keeper), elite", set_piece(base, (25.0, -8.0)),
        elite)
    add("30 m out, central (league wall and keeper), academy", set_piece(base, (30.0, 0.0)),
        academy)
    return out


def accuracy(runs: int, flights: int, reference: int) -> None:
    from physics.chance import evaluate

    print(f"| situation | reference ({reference:,} plain) | mean of {runs} estimates "
          f"({flights} flights) | mean - reference | spread (sd) | reported half-width | "
          f"plain 2,000 half-width | intervals covering |")
    print("|---|---|---|---|---|---|---|---|")
    for name, s, kick, player in situations():
        ref = evaluate(s, kick, player.scatter, reference, seed=777, estimator="plain").p_goal
        est, half, cover = [], [], 0
        for k in range(runs):
            r = evaluate(s, kick, player.scatter, flights, seed=1 + k,
                         estimator="control-variate")
            est.append(r.p_goal)
            half.append((r.ci95[1] - r.ci95[0]) / 2)
            cover += r.ci95[0] <= ref <= r.ci95[1]
        plain = 1.959963984540054 * math.sqrt(ref * (1 - ref) / 2000)
        mean = statistics.mean(est)
        print(f"| {name} | {100 * ref:.2f} % | {100 * mean:.2f} % | {100 * (mean - ref):+.2f} | "
              f"{100 * statistics.stdev(est):.2f} | {100 * statistics.mean(half):.2f} | "
              f"{100 * plain:.2f} | {cover}/{runs} |", flush=True)


def timing(codes: list[Path], rounds: int) -> None:
    got: dict[str, list[dict]] = {str(c): [] for c in codes}
    for _ in range(rounds):
        for code in codes:
            env = dict(os.environ, PYTHONPATH=str(code.resolve()))
            out = subprocess.run([sys.executable, "-c", TIMING], cwd=str(code.resolve()),
                                 env=env, capture_output=True, text=True, check=True)
            line = [ln for ln in out.stdout.splitlines() if ln.startswith("RESULT ")][-1]
            got[str(code)].append(json.loads(line[7:]))
    for code, rs in got.items():
        for name in ("plain", "control-variate"):
            if name not in rs[0]:
                continue
            print(f"{code}: evaluate, {name}, {rs[0][name]['n']} flights: median "
                  f"{1000 * statistics.median(r[name]['median_s'] for r in rs):.1f} ms "
                  f"(median of {rounds} rounds x 15), reported half-width "
                  f"{100 * rs[-1][name]['half_width']:.2f} points "
                  f"(load {os.getloadavg()[0]:.2f})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--flights", type=int, default=300)
    ap.add_argument("--reference", type=int, default=100_000)
    ap.add_argument("--code", action="append", type=Path)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--no-accuracy", action="store_true")
    args = ap.parse_args()
    t0 = time.perf_counter()
    if args.code:
        timing(args.code, args.rounds)
    if not args.no_accuracy:
        accuracy(args.runs, args.flights, args.reference)
    print(f"({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
