"""How long the command line takes as a whole process (issue 19, item 4): `freekick
--help` and `freekick solve --json` against `python -c "import numba, numpy"`,
medians of interleaved runs, for each code path in the same session (A/B).

    python benchmarks/cli_start.py [--code /path/to/old/checkout] [--repeats 5]

Each run is a fresh interpreter with PYTHONPATH set to the code path, started in a
temporary folder; the numba cache is warm (one untimed solve per path first), as
on any machine after the first start. Targets: the solve at most 2 times the
import, the help at most 0.3 s.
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

ROOT = Path(__file__).resolve().parent.parent
COMMANDS = {
    "import numba, numpy": ["-c", "import numba, numpy"],
    "freekick --help": ["-m", "app.cli", "--help"],
    "freekick solve --json": ["-m", "app.cli", "solve", "--json"],
}


def timed(code: Path, argv: list[str], cwd: str) -> float:
    env = dict(os.environ, PYTHONPATH=str(code))
    t0 = time.perf_counter()
    subprocess.run([sys.executable, *argv], cwd=cwd, env=env, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--code", action="append", type=Path, default=[],
                    help="another code path to time beside this checkout (repeatable)")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    paths = [ROOT, *(p.resolve() for p in args.code)]
    with tempfile.TemporaryDirectory() as cwd:
        for code in paths:  # warm each path's numba cache (a first solve compiles)
            timed(code, COMMANDS["freekick solve --json"], cwd)
        times: dict[tuple[Path, str], list[float]] = {}
        for _ in range(args.repeats):
            for code in paths:
                for name, argv in COMMANDS.items():
                    times.setdefault((code, name), []).append(timed(code, argv, cwd))
    print(f"medians of {args.repeats}, load {os.getloadavg()[0]:.2f} at the end")
    print("| code | " + " | ".join(COMMANDS) + " | solve / import |")
    print("|---|" + "---|" * (len(COMMANDS) + 1))
    for code in paths:
        med = {name: statistics.median(times[(code, name)]) for name in COMMANDS}
        ratio = med["freekick solve --json"] / med["import numba, numpy"]
        print(f"| {code} | " + " | ".join(f"{v:.2f} s" for v in med.values())
              + f" | {ratio:.2f} |")


if __name__ == "__main__":
    main()
