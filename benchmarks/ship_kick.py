"""Write the default scenario's shipped solved kick, assets/opening/default.json
(app/gui/opening.py): the app draws it, with its card and the league taker's chance
of scoring, the moment it starts, before any kernel is compiled.

    python benchmarks/ship_kick.py [--scenario default] [--check]

Run it after changing assets/scenarios/default.json (or the physics that flies it):
tests/test_opening.py fails until the shipped kick is this situation's again.
--check only says whether the shipped record is current (exit 1 when not).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # run from a checkout


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="default", help="a shipped scenario's name")
    parser.add_argument("--check", action="store_true",
                        help="only say whether the shipped kick is current")
    args = parser.parse_args(argv)

    from app.gui import opening
    from physics.player import load_player
    from physics.scenario import load

    s = load(args.scenario)
    taker = load_player(opening.DEFAULT_TAKER)
    key = opening.situation_key(s, taker)
    path = opening.shipped_path(args.scenario)
    if args.check:
        try:
            current = opening.read(path, "shipped").key == key
        except opening.OpeningError as exc:
            print(f"ship_kick: {exc}", file=sys.stderr)
            return 1
        print(f"ship_kick: {path} is {'current' if current else 'STALE'} (key {key[:12]})")
        return 0 if current else 1
    from app.gui.warmup import warm_kernels

    warm_kernels(s)  # so that the record's solve time is the solve's, not the compile's
    record = opening.solve_opening(s, taker, key)
    opening.write(path, record)
    f, r = record.flight, record.robustness
    print(f"ship_kick: wrote {path}: {f.outcome}, {f.kick.speed_mps * 3.6:.1f} km/h, "
          f"P(goal) {100 * r.p_goal:.1f} % for {taker.name} (key {key[:12]})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
