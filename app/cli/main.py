"""The `freekick` command: simulate, solve, serve (the default)."""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from collections.abc import Sequence

from app.cli.common import (
    UsageError,
    add_air_arguments,
    apply_air_arguments,
    finite_float,
    int_in,
    parse_kick,
)
from physics import limits
from physics.kick import KickError
from physics.player import PlayerError
from physics.scenario import (
    DEFAULT_SCENARIO,
    MAX_DT_S,
    MIN_DT_S,
    ScenarioError,
    describe_air,
    load,
)
from physics.solvers import METHODS

MAX_SEED = limits.MAX_SEED
# A wall-clock ceiling on top of the generation and evaluation budgets: a solve takes
# well under a second to a minute; ten minutes is a mistake, an hour the most we allow.
DEFAULT_TIME_LIMIT_S = 600.0
MAX_TIME_LIMIT_S = 3600.0
# Options whose value may start with '-' (a kick's speed never does, but its
# direction's first component usually does): argparse takes "-25,..." for an option.
DASH_VALUE_OPTIONS = ("--kick",)


def seconds_in(hi: float):
    """An argparse type: a duration in (0, hi] seconds."""

    def parse(text: str) -> float:
        value = finite_float(text)
        if not 0 < value <= hi:
            raise argparse.ArgumentTypeError(f"must lie in (0, {hi:g}] s, got {value:g}")
        return value

    return parse


class DefaultsFormatter(argparse.HelpFormatter):
    """--help with every option's default, unless its help already says it."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if re.search(r"[(;,] ?default\b", text) or action.default is None \
                or action.default is argparse.SUPPRESS or not action.option_strings \
                or isinstance(action.default, bool):
            return text
        shown = (",".join(f"{v:g}" for v in action.default)
                 if isinstance(action.default, tuple) else f"{action.default}")
        return f"{text} (default: {shown})" if text else f"(default: {shown})"


class OneLineParser(argparse.ArgumentParser):
    """argparse with its errors on one line (what is wrong, and where the help is),
    not the whole usage block first; subcommands' parsers are of the same class, and
    show the options' defaults."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", DefaultsFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    from physics import __version__

    parser = OneLineParser(
        prog="freekick", description="A digital twin for free-kick coaching.",
    )
    parser.add_argument("--version", action="version", version=f"freekick {__version__}")
    sub = parser.add_subparsers(dest="command")

    sim = sub.add_parser("simulate", help="fly one kick and report where it goes")
    sim.add_argument("--scenario", default=DEFAULT_SCENARIO, help="shipped name or a JSON path")
    sim.add_argument("--kick", required=True, help='"s,n1,n2,n3,w,a1,a2,a3" (eq. 4.5)')
    sim.add_argument("--integrator", choices=tuple(MAX_DT_S),
                     help="the flight's integrator (default: the scenario's)")
    sim.add_argument("--dt", type=finite_float, metavar="S",
                     help="the integrator's step, s (default: the scenario's; euler takes at "
                          "most 0.002, rk4 0.05)")
    sim.add_argument("--json", action="store_true", help="print one JSON object")
    sim.add_argument("--trajectory", action="store_true",
                     help="add the sampled flight: t, x, y, z at every step (with --json as "
                          "arrays under 'trajectory', else as a table)")
    add_air_arguments(sim)

    sol = sub.add_parser("solve", help="find the kick that hits the target")
    sol.add_argument("--scenario", default=DEFAULT_SCENARIO, help="shipped name or a JSON path")
    sol.add_argument("--method", default="default", choices=METHODS,
                     help="default: the project's solver; paper: the paper's GA")
    sol.add_argument("--seed", type=int_in(0, MAX_SEED), default=0, help="the solver's seed")
    sol.add_argument("--generations", type=int_in(1, limits.MAX_GENERATIONS),
                     help=f"override the scenario's (at most {limits.MAX_GENERATIONS:,})")
    sol.add_argument("--time-limit", type=seconds_in(MAX_TIME_LIMIT_S), metavar="S",
                     default=DEFAULT_TIME_LIMIT_S,
                     help=f"stop the search after S seconds with the best kick so far "
                          f"(default {DEFAULT_TIME_LIMIT_S:g}, at most {MAX_TIME_LIMIT_S:g})")
    sol.add_argument("--json", action="store_true", help="print one JSON object")
    sol.add_argument("--player", help="a player profile (a squad player's name with "
                     "--data, a shipped name or a JSON path): its limits become the search "
                     "ranges")
    sol.add_argument("--objective", choices=("needle", "forgiving"), default="needle",
                     help="needle: hit the target (eq. 4.1); forgiving: the kick most likely "
                     "to score under the player's scatter (needs --player)")
    add_air_arguments(sol)

    rob = sub.add_parser("robustness", help="a kick's chance of scoring for a player")
    rob.add_argument("--scenario", default=DEFAULT_SCENARIO, help="shipped name or a JSON path")
    rob.add_argument("--player", required=True,
                     help="a squad player's name (--data), a shipped name or a JSON path")
    rob.add_argument("--kick", required=True, help='"s,n1,n2,n3,w,a1,a2,a3" (eq. 4.5)')
    # 200,000 copies pin P(goal) to +-0.2 % in about 2 s and 150 MB; a million took
    # 8 s and 600 MB for nothing more a coach can use.
    rob.add_argument("--n", type=int_in(10, 200_000), default=2000,
                     help="Monte Carlo copies (default 2000, at most 200,000)")
    rob.add_argument("--seed", type=int_in(0, MAX_SEED), default=0,
                     help="the Monte Carlo draws' seed")
    rob.add_argument("--json", action="store_true", help="print one JSON object")
    add_air_arguments(rob)

    ses = sub.add_parser("session", help="fly a CSV session of measured kicks against the optimum")
    ses.add_argument("csv", help="the session file (columns: docs/players.md)")
    ses.add_argument("--scenario", default=DEFAULT_SCENARIO, help="shipped name or a JSON path")
    ses.add_argument("--player", help="a player profile: its limits bound the optimum")
    ses.add_argument("--seed", type=int_in(0, MAX_SEED), default=0,
                     help="the optimum's solver seed")
    ses.add_argument("--objective", choices=("needle", "forgiving"), default="needle",
                     help="the optimum to correct towards (forgiving needs --player)")
    ses.add_argument("--calibrate", metavar="OUT.json",
                     help="write the player's profile with this session's spread as scatter")
    ses.add_argument("--calibrate-ball", metavar="OUT.json",
                     help="fit the ball's drag and lift to the kicks with an observed crossing "
                          "or landing and write it as a ball file (use it with --ball)")
    ses.add_argument("--export-csv", metavar="OUT.csv", help="write the flown kicks as CSV")
    ses.add_argument("--export-json", metavar="OUT.json",
                     help="write the flown kicks with trajectories as JSON")
    ses.add_argument("--json", action="store_true", help="print one JSON object")
    add_air_arguments(ses)

    from app.cli.atlas import add_atlas_parser

    add_atlas_parser(sub)

    from app.cli.measure import add_measure_parser

    add_measure_parser(sub)

    from app.cli.realism import add_realism_parsers

    add_realism_parsers(sub, int_in)

    from app.cli.common import add_data_argument
    from app.cli.squad import add_squad_parsers

    add_data_argument(ses)
    add_data_argument(sol)
    add_data_argument(rob)
    ses.add_argument("--save", action="store_true",
                     help="save the session in the squad database under --player")
    add_squad_parsers(sub)

    srv = sub.add_parser("serve", help="start the coaching app (the default command)")
    add_serve_arguments(srv)
    demo = sub.add_parser("demo", help="start the app with the live demo running: famous "
                                       "free kicks rebuilt in the model, then live solves")
    add_serve_arguments(demo)
    return parser


def add_serve_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default=DEFAULT_SCENARIO, help="shipped name or JSON path")
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to bind; 0.0.0.0 serves tablets on the same network")
    parser.add_argument("--port", type=int_in(1, 65535, "a port number"), default=8080,
                        help="the port to serve on")
    code = parser.add_mutually_exclusive_group()
    code.add_argument("--access-code", metavar="CODE",
                      help="the code every screen needs (default: $FREEKICK_ACCESS_CODE, else "
                           "a random one when bound to anything but this computer's loopback; "
                           "none on loopback). Other users see it in `ps`: prefer the file "
                           "or the variable")
    code.add_argument("--access-code-file", metavar="PATH",
                      help="read the access code from the first line of this file")
    from app.cli.common import add_data_argument

    add_data_argument(parser)


def cmd_simulate(args: argparse.Namespace) -> int:
    from physics.coaching.report import format_summary, kick_summary
    from physics.flight import simulate

    scenario = apply_air_arguments(load(args.scenario), args)
    if args.integrator is not None or args.dt is not None:
        method = args.integrator if args.integrator is not None else scenario.integrator
        dt = args.dt if args.dt is not None else scenario.dt_s
        if args.dt is not None and not MIN_DT_S <= dt:
            raise UsageError(f"--dt must be at least {MIN_DT_S:g} s, got {dt:g}")
        limit = MAX_DT_S.get(method) if isinstance(method, str) else None
        if limit is not None and dt > limit:
            given = "--dt" if args.dt is not None else "the scenario's step"
            raise UsageError(f"{given} {dt:g} s is too coarse for {method} (at most "
                             f"{limit:g} s); add --dt {min(limit, 0.001):g}")
        scenario = scenario.replace(integrator=method, dt_s=dt)
    kick = parse_kick(args.kick)
    flight = simulate(scenario, kick)
    summary = kick_summary(scenario, flight)
    if args.trajectory:
        summary["trajectory"] = trajectory_json(flight)
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"scenario     {scenario.name} ({scenario.integrator}, dt {scenario.dt_s} s)")
        print(f"air          {describe_air(scenario)}")
        print(format_summary(summary))
        if args.trajectory:
            print(f"{'t (s)':>8} {'x (m)':>9} {'y (m)':>9} {'z (m)':>9}")
            for t, (x, y, z) in zip(flight.times_s, flight.positions_m, strict=True):
                print(f"{t:8.4f} {x:9.4f} {y:9.4f} {z:9.4f}")
    return 0


def trajectory_json(flight) -> dict[str, list[float]]:
    """The sampled flight as plain arrays (the kernel's step samples, ending where
    the flight stopped), for users to plot or compare against their own data."""
    t = flight.times_s
    r = flight.positions_m
    return {"t_s": t.tolist(), "x_m": r[:, 0].tolist(), "y_m": r[:, 1].tolist(),
            "z_m": r[:, 2].tolist()}


def cmd_solve(args: argparse.Namespace) -> int:
    from app.cli.solve import run_solve

    return run_solve(args)


def cmd_atlas(args: argparse.Namespace) -> int:
    from app.cli.atlas import run_atlas

    return run_atlas(args)


def cmd_measure(args: argparse.Namespace) -> int:
    from app.cli.measure import run_measure

    return run_measure(args)


def cmd_session(args: argparse.Namespace) -> int:
    from app.cli.session import run_session

    return run_session(args)


def cmd_predict(args: argparse.Namespace) -> int:
    from app.cli.realism import run_predict

    return run_predict(args)


def cmd_calibrate(args: argparse.Namespace) -> int:
    from app.cli.realism import run_calibrate

    return run_calibrate(args)


def cmd_robustness(args: argparse.Namespace) -> int:
    from app.cli.robustness import run_robustness

    return run_robustness(args)


def cmd_serve(args: argparse.Namespace) -> int:
    from app.cli.serve import code_from, serve

    return serve(scenario_name=args.scenario, host=args.host, port=args.port,
                 access_code=code_from(args.access_code, args.access_code_file),
                 data=args.data)


def cmd_demo(args: argparse.Namespace) -> int:
    from app.cli.serve import code_from, serve

    return serve(scenario_name=args.scenario, host=args.host, port=args.port,
                 access_code=code_from(args.access_code, args.access_code_file),
                 data=args.data, demo=True)


def cmd_squad(args: argparse.Namespace) -> int:
    from app.cli import squad as squad_cli

    return {"players": squad_cli.run_players, "history": squad_cli.run_history,
            "backup": squad_cli.run_backup}[args.command](args)


def join_dash_values(argv: list[str]) -> list[str]:
    """`--kick -25,...` as `--kick=-25,...`, which is what argparse needs to read it."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        arg = argv[i]
        if arg in DASH_VALUE_OPTIONS and i + 1 < len(argv) and argv[i + 1].startswith("-") \
                and "," in argv[i + 1]:
            out.append(f"{arg}={argv[i + 1]}")
            i += 2
            continue
        out.append(arg)
        i += 1
    return out


def check_units(args: argparse.Namespace) -> None:
    """Flags whose unit is easy to mistake: the scenario file's humidity is a 0-1
    fraction, --humidity is a percentage; 0.5 could be either, so it is refused."""
    humidity = getattr(args, "humidity", None)
    if humidity is not None and 0 < humidity <= 1:
        raise UsageError(f"--humidity takes a percentage from 0 to 100; {humidity:g} reads as a "
                         f"fraction (write {humidity * 100:g} for {humidity * 100:g} %)")


def main(argv: Sequence[str] | None = None) -> int:
    argv = join_dash_values(list(sys.argv[1:] if argv is None else argv))
    parser = build_parser()
    if not argv or argv[0].startswith("-") and argv[0] not in ("-h", "--help", "--version"):
        argv = ["serve", *argv]
    args = parser.parse_args(argv)
    handlers = {"simulate": cmd_simulate, "solve": cmd_solve, "serve": cmd_serve,
                "demo": cmd_demo,
                "robustness": cmd_robustness, "session": cmd_session, "atlas": cmd_atlas,
                "measure": cmd_measure,
                "predict": cmd_predict, "calibrate": cmd_calibrate,
                "players": cmd_squad, "history": cmd_squad, "backup": cmd_squad}
    try:
        check_units(args)
        return handlers[args.command](args)
    except (UsageError, ScenarioError, KickError, PlayerError) as exc:
        print(f"freekick {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader (head, a closed pager) stopped reading: not an error
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 (the interpreter flushes it at exit)
        except OSError:
            pass
        return 0
    except Exception as exc:  # a bug, not bad input: one line, and the trace on request
        if os.environ.get("FREEKICK_DEBUG"):
            raise
        print(f"freekick {args.command}: internal error (please report it; FREEKICK_DEBUG=1 "
              f"shows the trace): {type(exc).__name__}: {str(exc)[:200]}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
