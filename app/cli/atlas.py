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


ALL_PLAYERS = ""  # --squad alone: every player of the squad database
OUT = "atlas"
SQUAD_OUT = "squad-atlas"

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
    who = p.add_mutually_exclusive_group(required=True)
    who.add_argument("--player",
                     help="a squad player's name (--data), a shipped name or a JSON path")
    who.add_argument("--squad", nargs="?", const=ALL_PLAYERS, metavar="NAMES",
                     help="one atlas per player and keeper, and a summary (squad.csv, "
                     "squad.png): alone, every player of the squad database (--data); or "
                     "comma-separated players, e.g. academy,league,elite (squad names, "
                     "shipped names or JSON paths)")
    p.add_argument("--keepers", metavar="NAMES",
                   help="with --squad: comma-separated keepers, e.g. league,elite (shipped "
                   "names, JSON paths or none), each where the scenario's keeper stands; "
                   "default: the scenario's keeper")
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
    p.add_argument("--out", metavar="DIR",
                   help="where the spots, atlas.csv and atlas.png go (default ./atlas; with "
                   "--squad ./squad-atlas, one sub-folder per player and keeper); a stopped "
                   "atlas started again computes only the missing spots")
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


def worker_count(args: argparse.Namespace) -> int:
    workers = os.cpu_count() or 1 if args.workers is None else args.workers
    if not 0 <= workers <= 64:
        raise UsageError(f"--workers must lie in 0-64, got {workers}")
    return workers


def run_atlas(args: argparse.Namespace) -> int:
    from physics.coaching import atlas
    from physics.keeper import NO_KEEPER

    if args.squad is not None:
        return run_squad(args)
    if args.keepers is not None:
        raise UsageError("--keepers goes with --squad (an atlas per player and keeper); "
                         "for one player's atlas use --keeper")
    workers = worker_count(args)
    scenario, player = scenario_and_player(args)
    keeper = NO_KEEPER if scenario.keeper is None else scenario.keeper.profile.name
    try:
        settings = atlas.Settings(player.name, keeper, scenario.name,
                                  tuple(args.region), float(args.spacing), args.seed)
        spots = atlas.grid(settings.region, settings.spacing_m)
        store = atlas.Store(args.out or OUT, settings, args.coords)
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


# --------------------------------------------------------------------------- --squad


def names(text: str, flag: str) -> list[str]:
    """A comma-separated list of names, blanks dropped; none at all is one line."""
    out = [n.strip() for n in text.split(",") if n.strip()]
    if not out:
        raise UsageError(f"{flag} names nothing (give comma-separated names, e.g. "
                         f"{'academy,league' if flag == '--squad' else 'league,elite'})")
    return out


def squad_players(args: argparse.Namespace) -> list:
    """--squad's players: the squad database's, or the named ones (a squad player's
    name with --data first, then a shipped name or a JSON file)."""
    from app.cli.common import open_db, squad_profile
    from physics.player import PlayerError, load_player

    if args.squad == ALL_PLAYERS:
        with open_db(args, "read") as db:
            players = db.players()
            where = str(db.path)
        if not players:
            raise UsageError(f"--squad: the squad database {where} has no players; add "
                             "them with `freekick players add FILE`, or name profiles: "
                             "--squad academy,league")
        return players
    players = []
    for name in names(args.squad, "--squad"):
        player = squad_profile(args, name)
        if player is None:
            try:
                player = load_player(name)
            except PlayerError as exc:
                raise UsageError(f"--squad: {exc}") from None
        players.append(player)
    return players


def squad_keepers(args: argparse.Namespace, scenario) -> list:
    """--keepers' keepers (None: an empty goal) where the scenario's keeper stands
    (physics/coaching/squad_atlas.py `placed_like`); without it, the scenario's own."""
    from physics.coaching.squad_atlas import placed_like
    from physics.keeper import KeeperError, resolve

    if args.keepers is None:
        return [scenario.keeper]
    if args.keeper is not None:
        raise UsageError("give --keeper or --keepers, not both")
    keepers = []
    for name in names(args.keepers, "--keepers"):
        try:
            keepers.append(placed_like(resolve(name), scenario.keeper))
        except KeeperError as exc:
            raise UsageError(f"--keepers: {exc}") from None
    return keepers


def squad_progress():
    if not sys.stderr.isatty():
        return None

    def show(p) -> None:  # physics.coaching.squad_atlas.SquadProgress
        s = p.spots
        bar = "#" * int(20 * s.done / max(s.total, 1))
        sys.stderr.write(f"\r{p.index + 1}/{p.pairs} {p.pair.player.name[:20]} against "
                         f"{p.pair.keeper_name[:20]}: [{bar:20s}] {s.done}/{s.total} spots   ")
        sys.stderr.flush()

    return show


def run_squad(args: argparse.Namespace) -> int:
    from app.cli.common import apply_air_arguments
    from physics.coaching import atlas, squad_atlas
    from physics.scenario import load

    workers = worker_count(args)
    scenario = apply_air_arguments(load(args.scenario), args)
    players = squad_players(args)
    keepers = squad_keepers(args, scenario)
    out = args.out or SQUAD_OUT
    try:
        squad = squad_atlas.pairs(players, keepers)
        results = squad_atlas.run(scenario, squad, tuple(args.region), float(args.spacing),
                                  args.seed, out, workers=workers, scheduler=args.scheduler,
                                  coords=args.coords, progress=squad_progress())
    except squad_atlas.SquadError as exc:
        raise UsageError(f"--{'squad' if exc.field == 'players' else 'keepers'}: "
                         f"{exc}") from None
    except atlas.AtlasError as exc:
        raise UsageError(flag_words(exc)) from None
    if sys.stderr.isatty():
        sys.stderr.write("\n")
    rows = squad_atlas.summary(results)
    csv_path, png_path = (f"{out}/{squad_atlas.SUMMARY_CSV}", f"{out}/{squad_atlas.SUMMARY_PNG}")
    if args.json:
        print(json.dumps({"pairs": rows, "csv": csv_path, "png": png_path,
                          "spots": len(results[0].rows)}))
        return 0
    print(f"squad atlas  {len(players)} player(s) against {len(keepers)} keeper(s), "
          f"{len(results[0].rows)} spots each, in {out}")
    for r in rows:
        print(f"  {r['player'][:24]:24s} against {r['keeper'][:16]:16s} mean "
              f"{100 * r['mean_p_goal']:4.1f} %, best {r['best1_x_m']:.0f} m out, "
              f"{squad_atlas.side_words(r['best1_y_m'])}: {100 * r['best1_p_goal']:.1f} %")
    print(f"wrote        {csv_path} and {png_path}")
    return 0
