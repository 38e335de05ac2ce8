"""`freekick defend`: where the wall and the keeper should stand against this taker,
a minimax over the defence (physics/coaching/defend.py; docs/defend.md)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from app.cli.common import (
    MAX_SEED,
    UsageError,
    add_air_arguments,
    add_data_argument,
    add_scenario_argument,
    finite_float,
    int_in,
    scenario_and_player,
)

# The library names its settings as a coach reads them; here they are the flags.
FLAGS = {"max_wall": "--max-wall", "wall_distance_m": "--wall-distance", "scenario": "--scenario"}


def add_parser(sub) -> None:
    p = sub.add_parser("defend", help="where the wall and the keeper should stand against "
                       "a taker (a minimax over the defence)")
    add_scenario_argument(p, help="shipped name or a JSON path: the ball, the goal, the air, "
                          "the wall's men and the keeper; its own defence is answered too")
    p.add_argument("--player", required=True,
                   help="the taker: a squad player's name (--data), a shipped name or a "
                   "JSON path")
    p.add_argument("--max-wall", type=int_in(0, 7), default=7, metavar="N",
                   help="the most players the wall may take, 0-7 (default 7)")
    p.add_argument("--wall-distance", type=finite_float, default=None, metavar="M",
                   help="how far the wall stands from the ball, m (at least 9.15, Law 13; "
                   "default 9.15)")
    p.add_argument("--seed", type=int_in(0, MAX_SEED), default=0, help="the solver's seed")
    p.add_argument("--quick", action="store_true",
                   help="a smaller search: every size, one refined and two finalised "
                   "(about half the default's solves; docs/defend.md)")
    p.add_argument("--fine", action="store_true",
                   help="a finer search (the reference of docs/defend.md; about three "
                   "times the default's solves)")
    p.add_argument("--out", metavar="FILE",
                   help="write a scenario file with the recommended defence")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_air_arguments(p)
    add_data_argument(p)
    p.set_defaults(run=run_defend)


def settings_for(args: argparse.Namespace):
    from physics.coaching import defend
    from physics.pitch import WALL_DISTANCE_M

    distance = WALL_DISTANCE_M if args.wall_distance is None else args.wall_distance
    if args.quick and args.fine:
        raise UsageError("--quick and --fine are two budgets: give one")
    kw: dict = {}
    if args.quick:
        kw = dict(refine=1, finalists=2, wall_steps_m=(), depth_steps_m=())  # as the panel's
    if args.fine:
        kw = dict(refine=4, finalists=4, passes=2, wall_steps_m=(-0.5, 0.5, 1.0),
                  shade_steps_m=(-0.6, -0.3, 0.3, 0.6), depth_steps_m=(-0.4, 0.3, 0.6))
    try:
        return defend.Settings(max_wall=args.max_wall, wall_distance_m=distance,
                               seed=args.seed, **kw)
    except defend.DefendError as exc:
        raise UsageError(flag_words(exc)) from None


def flag_words(exc) -> str:
    text = str(exc)
    if exc.field in FLAGS:
        text = f"{FLAGS[exc.field]}: {text}"
    return text


def progress_line():
    if not sys.stderr.isatty():
        return None

    def show(p) -> None:  # physics.coaching.defend.Progress
        bar = "#" * int(30 * p.done / max(p.total, 1))
        sys.stderr.write(f"\r[{bar:30s}] {p.done}/{p.total} defences   ")
        sys.stderr.flush()

    return show


def pct(a) -> str:
    lo, hi = a.ci95
    return f"{100 * a.p_goal:.1f} % ({100 * lo:.0f}-{100 * hi:.0f} %)"


def run_defend(args: argparse.Namespace) -> int:
    from physics.coaching import defend
    from physics.files import FileRefused, check_output, write_atomic

    settings = settings_for(args)
    out = None
    if args.out is not None:
        if not args.out.strip() or "\x00" in args.out:
            raise UsageError(f"--out {args.out!r} is not a file name")
        try:
            out = check_output(Path(args.out))  # before a minute of work, not after
        except FileRefused as exc:
            raise UsageError(f"--out: {exc}") from None
        if not out.parent.is_dir():
            raise UsageError(f"--out: the folder {out.parent} does not exist")
    scenario, player = scenario_and_player(args)
    if scenario.keeper is None and args.max_wall == 0:
        raise UsageError("with no keeper and no wall there is no defence to place "
                         "(--keeper, or --max-wall above 0)")
    try:
        report = defend.search(scenario, player, settings, progress=progress_line())
    except defend.DefendError as exc:
        raise UsageError(flag_words(exc)) from None
    if sys.stderr.isatty():
        sys.stderr.write("\n")
    if out is not None:
        s = report.scenario
        s = s.replace(name=out.stem, description=(
            f"freekick defend's recommended defence against {player.name}, from "
            f"{scenario.name}: {report.recommended.words}; the best kick scored "
            f"{100 * report.recommended.p_goal:.0f} % against it (the scenario's own "
            f"set-up: {100 * report.own.p_goal:.0f} %)."))
        write_atomic(out, json.dumps(s.to_json(), indent=2) + "\n")
    if args.json:
        print(json.dumps({"scenario": scenario.name, "player": player.name,
                          "keeper": None if scenario.keeper is None
                          else scenario.keeper.profile.name,
                          "max_wall": args.max_wall, "out": None if out is None else str(out),
                          **report.to_json()}))
        return 0
    print(f"taker        {player.name}; scenario {scenario.name}, ball "
          f"{scenario.ball_position_m[0]:.1f} m out, {scenario.ball_position_m[1]:+.1f} m across")
    print(f"recommended  {report.sentence()}")
    print(f"             P(goal) {pct(report.recommended)}")
    print(f"own set-up   {report.own.words}: P(goal) {pct(report.own)}")
    for a in report.runner_ups:
        print(f"runner-up    {a.words}: {pct(a)}")
    print("by wall size " + "; ".join(
        f"{a.defence.wall_players or 'none'}: {100 * a.p_goal:.0f} %{'*' if a.hidden else ''}"
        for a in report.by_wall_size))
    if any(a.hidden for a in report.by_wall_size):
        print("             (*: the wall hides the ball from the keeper, who starts later)")
    print(f"search       {report.evaluations} forgiving solves in {report.seconds:.0f} s")
    if out is not None:
        print(f"wrote        {out}")
    return 0
