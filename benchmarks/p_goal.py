"""What P(goal) over 2,000 copies costs, piece by piece, in one run: the flights
alone (the kernel, stopped at the first contact), the flights carried on after
the grass (physics/core/bounce.py), and those judged by the tracking keeper
(physics/core/tracking.py) as physics.chance.evaluate does; then freekick
predict on 400 shots and freekick calibrate on 200 (issue 18's budgets: P(goal)
<= 0.05 s, predict <= 2 min, calibrate <= 5 min).

    python benchmarks/p_goal.py [--repeats 20] [--no-commands] [--code PATH --code PATH]

With `--code` (benchmarks/ab.py) it runs once per code path in a subprocess with
that PYTHONPATH; the commands run from that path. The evaluate row is the solve's
report as that code makes it (REPORT_COPIES flights: 2,000 plain copies before
issue 19, 300 with the control variate after).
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

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ab  # noqa: E402

if __name__ == "__main__":  # with --code nothing of physics is imported here
    _ap = argparse.ArgumentParser(add_help=False)
    ab.add_arguments(_ap)
    _known, _ = _ap.parse_known_args()
    if ab.reexec(_known, __file__):
        sys.exit(0)

import numpy as np  # noqa: E402

import physics  # noqa: E402
from physics import keeper as K  # noqa: E402
from physics.chance import (  # noqa: E402
    evaluate,
    genes_from_terms,
    line_params,
    perturbed_terms,
    standard_normals,
    terms_array,
)
from physics.flight import fly_on, fly_population  # noqa: E402
from physics.player import load_player  # noqa: E402
from physics.realism.data import SHOTS_CSV  # noqa: E402
from physics.scenario import load  # noqa: E402
from physics.solvers import REPORT_COPIES, solve  # noqa: E402

ROOT = Path(physics.__file__).resolve().parent.parent  # the code under test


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
    ab.add_arguments(ap)
    args = ap.parse_args()
    print(f"code: {physics.__file__} (load {os.getloadavg()[0]:.2f})", flush=True)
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
        (f"robustness.evaluate, {REPORT_COPIES} (report)",
         lambda: evaluate(s, kick, player.scatter, REPORT_COPIES)),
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
                                 capture_output=True, text=True,
                                 env=dict(os.environ, PYTHONPATH=str(ROOT)))
            took = time.perf_counter() - t0
            status = "ok" if out.returncode == 0 else f"exit {out.returncode}: {out.stderr[-200:]}"
            print(f"{what:40s} {took:7.1f} s (whole process, {status})")


if __name__ == "__main__":
    main()
