"""`freekick session FILE.csv`: fly a measured session, say what to change on each
kick, summarise it, and optionally write a calibrated player profile and exports."""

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
    int_in,
    scenario_and_player,
    short,
)
from physics import limits
from physics.solvers.methods import OBJECTIVES

MAX_CSV_BYTES = limits.MAX_SESSION_CSV_BYTES


def add_parser(sub) -> None:
    ses = sub.add_parser("session", help="fly a CSV session of measured kicks against the optimum")
    ses.add_argument("csv", help="the session file (columns: docs/players.md)")
    add_scenario_argument(ses)
    ses.add_argument("--player", help="a player profile: its limits bound the optimum")
    ses.add_argument("--seed", type=int_in(0, MAX_SEED), default=0,
                     help="the optimum's solver seed")
    ses.add_argument("--objective", choices=tuple(OBJECTIVES), default="needle",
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
    add_data_argument(ses)
    ses.add_argument("--save", action="store_true",
                     help="save the session in the squad database under --player")
    ses.set_defaults(run=run_session)


def output_path(text: str | None, flag: str) -> Path | None:
    """Where an output goes, checked before any work: its folder must exist and it
    must not be a folder itself."""
    if text is None:
        return None
    path = Path(text)
    shown = short(text)
    try:
        if path.is_dir():
            raise UsageError(f"{flag} {shown} is a folder; give a file name")
        parent = path.parent
        if not parent.is_dir():
            raise UsageError(f"{flag} {shown}: the folder {short(str(parent))} does not "
                             "exist")
        from physics.files import output_problem

        problem = output_problem(path)  # a device, a pipe, a socket: never replaced
        if problem is not None:
            raise UsageError(f"{flag} {shown} {problem}")
    except (OSError, ValueError) as exc:  # a name too long for the system, a NUL byte
        raise UsageError(f"{flag} {shown} is not a usable file name ({exc})") from None
    return path


def write(path: Path, flag: str, content: str) -> None:
    from physics.files import FileRefused, write_atomic

    try:
        write_atomic(path, content)  # whole or not at all; a regular file only
    except FileRefused as exc:
        raise UsageError(f"{flag}: {exc}") from None
    except OSError as exc:
        raise UsageError(f"{flag}: cannot write {str(path)!r}: {exc.strerror or exc}") from None


def read_session_text(path: Path) -> str:
    try:
        if path.is_dir():
            raise UsageError(f"session file {str(path)!r} is a folder")
        from physics.schema import read_bounded

        raw = read_bounded(path, 4 * MAX_CSV_BYTES)  # not by its size: /dev/zero
        if raw is None:
            raise UsageError(f"session file {str(path)!r} is over {4 * MAX_CSV_BYTES:,} bytes; "
                             f"the limit is {MAX_CSV_BYTES:,} characters")
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise UsageError(f"session file {str(path)!r} is not a text CSV (byte "
                         f"{raw[exc.start]:#04x} at position {exc.start} is not UTF-8 text); "
                         "give the launch monitor's CSV export (docs/formats.md)") from None
    except OSError as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise UsageError(f"cannot read session file {str(path)!r}: {reason}") from None


def run_session(args: argparse.Namespace) -> int:
    outputs = {flag: output_path(getattr(args, attr), flag) for flag, attr in (
        ("--export-csv", "export_csv"), ("--export-json", "export_json"),
        ("--calibrate", "calibrate"), ("--calibrate-ball", "calibrate_ball"))}
    text = read_session_text(Path(args.csv))
    db = None
    if getattr(args, "save", False):
        if args.player is None:
            raise UsageError("--save needs --player (whose session it is)")
        from app.cli.common import open_db

        db = open_db(args)  # a bad database is said before any work
    try:
        return _run(args, text, db, outputs)
    finally:
        if db is not None:
            db.close()


def warn_skipped(errors) -> None:
    """The bad rows, one line each, on stderr: warnings, not the result."""
    for line, message in errors:
        print(f"line {line}: skipped: {message}", file=sys.stderr)


def squad_player(args: argparse.Namespace, db):
    """--player as the squad's own profile of that name, else shipped or a file."""
    scenario, player = (scenario_and_player(argparse.Namespace(**{**vars(args), "player": None}))
                        if db is not None and db.player(args.player) is not None
                        else scenario_and_player(args))
    if db is not None and player is None:
        player = db.player(args.player)
        scenario = player.for_scenario(scenario)
    return scenario, player


def _run(args: argparse.Namespace, text: str, db, outputs: dict) -> int:
    from physics.chance import evaluate
    from physics.coaching.export import session_csv, session_json
    from physics.coaching.session import (
        BETTER_BY,
        SessionError,
        calibrate,
        fly_session,
        his_kind_bounds,
        mean_kick,
        read_csv,
        summary,
    )
    from physics.player import load_player
    from physics.solvers import SolverError, solve

    scenario, player = squad_player(args, db)
    if args.calibrate and player is None:
        raise UsageError("--calibrate needs --player (the profile whose limits to keep)")
    if args.objective == "forgiving" and player is None:
        raise UsageError("--objective forgiving needs --player (whose scatter to forgive)")
    try:
        session = read_csv(text, scenario.ball_radius_m)
    except SessionError as exc:
        raise UsageError(f"{args.csv}: {exc}") from None
    if not session.kicks:
        if not args.json:
            warn_skipped(session.errors)
        raise UsageError(f"{args.csv}: no usable kicks: all {len(session.errors)} rows are bad "
                         f"(first, line {session.errors[0][0]}: {session.errors[0][1]})")
    if args.calibrate and len(session.kicks) < 2:
        raise UsageError("--calibrate: a session needs at least 2 kicks to measure a spread")
    ball_fit = None
    if outputs["--calibrate-ball"]:
        # Before the solve and every other output: a fit that cannot be made says so
        # and nothing is written.
        from physics.coaching.ball_fit import BallFitError, fit_ball

        try:
            ball_fit = fit_ball(scenario, session.kicks,
                                name=Path(outputs["--calibrate-ball"]).stem)
        except BallFitError as exc:
            raise UsageError(f"--calibrate-ball: {exc}") from None
        write(outputs["--calibrate-ball"], "--calibrate-ball",
              json.dumps(ball_fit.ball.to_json(), indent=2))
    # His optimum: the best kick of his own kind, a solve in a box around his mean kick,
    # against the same wall and keeper; the global optimum beside it, said only when it
    # scores more often by a margin (issue 29: every kick of a session that mostly
    # scored was told to turn the spin axis 99-128 deg, towards another kind of kick).
    mean = mean_kick(scenario, session.kicks)
    try:
        his = solve(scenario, "default", seed=args.seed, objective=args.objective,
                    player=player, report_copies=10,
                    bounds=his_kind_bounds(mean, scenario.search.bounds()))
        best = solve(scenario, "default", seed=args.seed, objective=args.objective,
                     player=player, report_copies=10)
    except SolverError as exc:
        raise UsageError(str(exc)) from None
    taker = player if player is not None else load_player("league")
    p_his = evaluate(scenario, his.kick, taker.scatter, n=2000, seed=args.seed).p_goal
    p_best = evaluate(scenario, best.kick, taker.scatter, n=2000, seed=args.seed).p_goal
    flown = fly_session(scenario, session, his.kick)
    if outputs["--export-csv"]:
        write(outputs["--export-csv"], "--export-csv", session_csv(flown))
    data = session_json(scenario, flown, session.errors)
    data["optimum"] = optimum_json(scenario, his, p_his, "his kind of kick: a solve around "
                                   "his mean kick", taker)
    data["global_optimum"] = optimum_json(scenario, best, p_best, "the best kick of any kind",
                                          taker)
    data["global_better"] = p_best - p_his >= BETTER_BY
    if ball_fit is not None:
        data["ball_fit"] = ball_fit_json(ball_fit)
    if outputs["--export-json"]:
        write(outputs["--export-json"], "--export-json", json.dumps(data, indent=1))
    if outputs["--calibrate"]:
        try:
            profile = calibrate(player, session.kicks)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
        write(outputs["--calibrate"], "--calibrate", json.dumps(profile.to_json(), indent=2))
    saved = None
    if db is not None:
        from physics.club.db import ClubError
        from physics.club.history import usual_kick_p_goal

        try:
            saved = db.save_session(player.name, Path(args.csv).name[:200], scenario.name,
                                    scenario.to_json(), session.kicks, session.errors,
                                    usual_kick_p_goal(scenario, session.kicks))
        except ClubError as exc:
            raise UsageError(f"session not saved: {exc}") from None
    if args.json:
        print(json.dumps(data))
        return 0
    warn_skipped(session.errors)
    for f in flown:
        said = "GOAL" if f.flight.scored else f.flight.outcome
        print(f"{f.kick.label:12s} {said:6s} {f.flight.miss_m * 100:6.1f} cm from the target;"
              f" to his optimum: {f.correction}")
    print(f"his optimum  {kick_line(scenario, his.kick)}: P(goal) {100 * p_his:.0f} % for "
          f"{taker.name} (his kind of kick, solved from his mean kick)")
    if p_best - p_his >= BETTER_BY:
        kind, rest = kick_line(scenario, best.kick).split(", ", 1)
        print(f"also         a {kind} scores more from here: {rest}: P(goal) {100 * p_best:.0f} % "
              f"against {100 * p_his:.0f} %")
    stats = summary(session.kicks)
    print(f"session      {len(session.kicks)} kicks, "
          f"{sum(f.flight.scored for f in flown)} goals"
          + (f", {len(session.errors)} bad lines skipped" if session.errors else "")
          + "; mean (spread): " + ", ".join(
              f"{name} {s['mean']:.1f} ({s['sd']:.1f})" for name, s in stats.items()))
    if args.calibrate:
        print(f"profile      written to {args.calibrate}")
    if ball_fit is not None:
        print(f"ball         written to {args.calibrate_ball}")
        for line in ball_fit.summary_lines():
            print(f"             {line}")
    if saved is not None:
        print(f"saved        session {saved} of {player.name!r} in {db.path}")
    sys.stdout.flush()
    return 0


def kick_line(scenario, kick) -> str:
    """'dipping curler curls left, 101 km/h, 611 rpm, launched 21 deg, 3.9 deg left'."""
    from app.gui.card import kind_of_kick
    from physics.kick import to_launch_terms

    t = to_launch_terms(kick, scenario.ball_position_m, scenario.target_m)
    kind, curl = kind_of_kick(t.spin_rpm, t.axis_tilt_deg)
    side = "left" if t.azimuth_deg > 0 else "right"
    return (f"{kind}{f' ({curl})' if curl else ''}, {t.speed_kmh:.0f} km/h, {t.spin_rpm:.0f} rpm, "
            f"launched {t.launch_deg:.0f} deg, aimed {abs(t.azimuth_deg):.1f} deg {side} of "
            "the target")


def optimum_json(scenario, result, p_goal: float, what: str, taker) -> dict:
    from physics.kick import to_launch_terms

    t = to_launch_terms(result.kick, scenario.ball_position_m, scenario.target_m)
    return {"what": what, "kick": [float(g) for g in result.kick.genes()],
            "outcome": result.outcome, "speed_kmh": t.speed_kmh, "launch_deg": t.launch_deg,
            "azimuth_deg": t.azimuth_deg, "spin_rpm": t.spin_rpm,
            "axis_tilt_deg": t.axis_tilt_deg, "p_goal": p_goal, "p_goal_for": taker.name}


def ball_fit_json(fit) -> dict:
    return {
        "drag_multiplier": fit.drag, "drag_multiplier_sd": fit.drag_sd,
        "lift_multiplier": fit.lift, "lift_multiplier_sd": fit.lift_sd,
        "rms_position_m": fit.rms_position_m, "rms_time_s": fit.rms_time_s,
        "kicks": [{"label": k.label, "observed": k.observed, "model": k.model,
                   "residual": k.residual} for k in fit.kicks],
    }
