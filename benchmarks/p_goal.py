"""What P(goal) over 2,000 copies costs, piece by piece, in one run: the flights
alone (the kernel, stopped at the first contact), the flights carried on after
the grass (physics/core/bounce.py), and those judged by the tracking keeper
(physics/core/tracking.py) as physics.chance.evaluate does; then freekick
predict on 400 shots and freekick calibrate on 200 (issue 18's budgets: P(goal)
<= 0.05 s, predict <= 2 min, calibrate <= 5 min).

    python benchmarks/p_goal.py [--repeats 20] [--no-commands]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from physics import keeper as K
from physics.chance import (
    evaluate,
    genes_from_terms,
    line_params,
    perturbed_terms,
    standard_normals,
    terms_array,
)
from physics.flight import fly_on, fly_population
from physics.player import load_player
from physics.realism.data import SHOTS_CSV
from physics.scenario import load
from physics.solvers import solve

ROOT = Path(__file__).resolve().parent.parent


def median_s(fn, repeats: int) -> float:
    fn()  # warm
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return statistics.median(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--no-commands", action="store_true")
    args = ap.parse_args()
    s = load("default")
    player = load_player("academy")
    kick = solve(player.for_scenario(s), seed=0).kick
    genes = genes_from_terms(perturbed_terms(terms_array(kick, s), player.scatter,
                                             standard_normals(2000, 1)), s)
    p = line_params(s)
    st = K.setup(s, s.keeper)

    def judged():
        batch = fly_on(s, p, genes)
        K.judge_batch(st, s, genes, batch, 0)

    rows = [
        ("flights to the first contact (kernel)", lambda: fly_population(p, genes)),
        ("+ after the grass", lambda: fly_on(s, p, genes)),
        ("+ the tracking keeper", judged),
        ("robustness.evaluate, 2,000 copies", lambda: evaluate(s, kick, player.scatter, 2000)),
    ]
    batch = fly_on(s, p, genes)
    print(f"default scenario, academy, 2,000 copies: {int(batch.bounce['mask'].sum())} met the "
          "grass before the line")
    for name, fn in rows:
        print(f"{name:40s} {1000 * median_s(fn, args.repeats):7.1f} ms (median of "
              f"{args.repeats})")
    if args.no_commands:
        return
    with tempfile.TemporaryDirectory() as tmp:
        lines = SHOTS_CSV.read_text(encoding="utf-8").splitlines()
        four = Path(tmp) / "400.csv"
        four.write_text("\n".join(lines[:401]) + "\n", encoding="utf-8")
        rng = np.random.default_rng(0)
        pick = sorted(rng.choice(np.arange(1, len(lines)), 200, replace=False))
        two = Path(tmp) / "200.csv"
        two.write_text("\n".join([lines[0], *[lines[i] for i in pick]]) + "\n",
                       encoding="utf-8")
        for what, cmd in (
                ("predict, 400 shots, league taker",
                 ["predict", "--shots", str(four), "--json"]),
                ("predict, 400 shots, --player academy",
                 ["predict", "--shots", str(four), "--player", "academy", "--json"]),
                ("calibrate, 200 shots",
                 ["calibrate", "--shots", str(two), "--out", str(Path(tmp) / "p.json")])):
            t0 = time.perf_counter()
            out = subprocess.run([sys.executable, "-m", "app.cli", *cmd], cwd=ROOT,
                                 capture_output=True, text=True)
            took = time.perf_counter() - t0
            status = "ok" if out.returncode == 0 else f"exit {out.returncode}: {out.stderr[-200:]}"
            print(f"{what:40s} {took:7.1f} s (whole process, {status})")


if __name__ == "__main__":
    main()
