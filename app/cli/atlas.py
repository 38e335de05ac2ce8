"""`freekick atlas`: the player's chance of scoring from every spot, on Dask,
resumable, as a table and a heat map (physics/coaching/atlas.py)."""

from __future__ import annotations

import argparse
import json
import os
import sys

from app.cli.common import (
    UsageError,
    add_air_arguments,
    add_data_argument,
    finite_float,
    int_in,
    scenario_and_player,
)
from physics import limits
from physics.pitch import COORDS


def region(text: str) -> tuple[float, float, float, float]:
    parts = text.split(",")
    if len(parts) != 4:
        raise argparse.ArgumentTypeError(f"must be four numbers x0,x1,y0,y1 in metres, got "
                                         f"{text[:60]!r}")
    try:
        return tuple(finite_float(p) for p in parts)  # type: ignore[return-value]
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"must be four finite numbers x0,x1,y0,y1 in metres, "
                                         f"got {text[:60]!r}") from None


# The library names its settings as a coach reads them; here they are the flags.
FLAGS = {"region": "--region", "spacing_m": "--spacing", "out": "--out",
         "scheduler": "--scheduler"}


def flag_words(exc) -> str:
    """An AtlasError's message with each setting's name turned into its flag."""
    from physics.coaching import atlas

    text = str(exc)
    if exc.field is not None:
        for field, words in atlas.FIELDS.items():
            text = text.replace(words, FLAGS[field])
    return text


def add_parser(sub) -> None:
    p = sub.add_parser("atlas", help="a player's chance of scoring from every spot (on Dask)")
    p.add_argument("--player", required=True,
                   help="a squad player's name (--data), a shipped name or a JSON path")
    p.add_argument("--scenario", default="default", help="shipped name or a JSON path (its "
                   "air, ball, goal, wall and keeper; the ball and the wall move to each spot)")
    p.add_argument("--spacing", type=finite_float, default=1.0, metavar="M",
                   help=f"grid spacing, m (at least {limits.ATLAS_MIN_SPACING_M:g}; default 1)")
    p.add_argument("--region", type=region, default=limits.ATLAS_DEFAULT_REGION,
                   metavar="X0,X1,Y0,Y1", help="metres from the goal line and across "
                   "(default 17,35,-34,34: the attacking third outside the penalty area)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None,
                       help="processes of a local Dask cluster (default: one per core; "
                       "0: this process alone)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="an existing Dask scheduler, e.g. tcp://10.0.0.5:8786")
    p.add_argument("--seed", type=int_in(0, limits.MAX_SEED), default=0,
                   help="the solver's seed")
    p.add_argument("--out", default="atlas", metavar="DIR",
                   help="where the spots, atlas.csv and atlas.png go (default ./atlas); "
                   "a stopped atlas started again computes only the missing spots")
    p.add_argument("--coords", choices=COORDS, default="metres",
                   help="atlas.csv's spot columns: metres (x_m out from the goal line, y_m "
                   "across, + the kicker's right), uefa (metres of a 105 x 68 pitch), "
                   "statsbomb (120 x 80) or opta (100 x 100); docs/formats.md")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    add_air_arguments(p)
    add_data_argument(p)
    p.set_defaults(run=run_atlas)


def progress_line():
    if not sys.stderr.isatty():
        return None

    def show(p) -> None:  # physics.coaching.atlas.Progress
        eta = "" if p.eta_s is None else f", about {p.eta_s / 60:.1f} min left"
        bar = "#" * int(30 * p.done / max(p.total, 1))
        sys.stderr.write(f"\r[{bar:30s}] {p.done}/{p.total} spots{eta}   ")
        sys.stderr.flush()

    return show


def run_atlas(args: argparse.Namespace) -> int:
    from physics.coaching import atlas
    from physics.keeper import NO_KEEPER

    scenario, player = scenario_and_player(args)
    workers = os.cpu_count() or 1 if args.workers is None else args.workers
    if not 0 <= workers <= 64:
        raise UsageError(f"--workers must lie in 0-64, got {workers}")
    keeper = NO_KEEPER if scenario.keeper is None else scenario.keeper.profile.name
    try:
        settings = atlas.Settings(player.name, keeper, scenario.name,
                                  tuple(args.region), float(args.spacing), args.seed)
        spots = atlas.grid(settings.region, settings.spacing_m)
        store = atlas.Store(args.out, settings, args.coords)
        rows = atlas.run(scenario, player, settings, store, workers=workers,
                         scheduler=args.scheduler, progress=progress_line())
    except atlas.AtlasError as exc:
        raise UsageError(flag_words(exc)) from None
    if sys.stderr.isatty():
        sys.stderr.write("\n")
    best = max(rows, key=lambda r: r["p_goal"])
    summary = {
        "spots": len(spots), "player": player.name, "keeper": keeper,
        "csv": str(store.dir / "atlas.csv"), "png": str(store.dir / "atlas.png"),
        "best": {k: best[k] for k in ("x_m", "y_m", "p_goal", "speed_kmh", "spin_rpm")},
        "mean_p_goal": sum(r["p_goal"] for r in rows) / len(rows),
    }
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"atlas        {len(spots)} spots for {player.name} against "
          f"{'no keeper' if keeper == NO_KEEPER else keeper + ' keeper'}")
    print(f"best spot    {best['x_m']:.1f} m out, {abs(best['y_m']):.1f} m "
          f"{'left' if best['y_m'] < 0 else 'right'}: P(goal) {100 * best['p_goal']:.1f} % "
          f"({best['speed_kmh']:.0f} km/h, {best['spin_rpm']:.0f} rpm)")
    print(f"wrote        {summary['csv']} and {summary['png']}")
    return 0
