"""What every command shares: the one-line usage error, the `--kick` reader, and
the options for the air, the ball, the keeper and the player (`simulate`, `solve`,
`robustness`, `session`, `atlas`, `measure`). No command imports another; they
meet here."""

from __future__ import annotations

import argparse
import math
import re
import sys
from typing import TYPE_CHECKING

from physics import limits
from physics.club import ENV_VAR
from physics.core.layout import AEROS
from physics.files import BALLS_DIR, DEFAULT_SCENARIO, KEEPERS_DIR, shipped

if TYPE_CHECKING:  # the model is loaded when a command runs, not to read its flags
    from physics.kick import Kick
    from physics.player import PlayerProfile
    from physics.scenario import Scenario

# A wall-clock ceiling on top of the generation and evaluation budgets: a solve takes
# well under a second to a minute; ten minutes is a mistake, an hour the most we allow.
DEFAULT_TIME_LIMIT_S = 600.0
MAX_TIME_LIMIT_S = limits.MAX_SOLVE_SECONDS
MAX_SEED = limits.MAX_SEED


class UsageError(Exception):
    """Bad input from the command line."""


def short(value, limit: int = 60) -> str:
    """physics.schema.short, loaded when a message needs it."""
    from physics.schema import short as schema_short

    return schema_short(value, limit)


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


def seconds_in(hi: float):
    """An argparse type: a duration in (0, hi] seconds."""

    def parse(text: str) -> float:
        value = finite_float(text)
        if not 0 < value <= hi:
            raise argparse.ArgumentTypeError(f"must lie in (0, {hi:g}] s, got {value:g}")
        return value

    return parse


def add_scenario_argument(parser: argparse.ArgumentParser, help: str | None = None) -> None:
    parser.add_argument("--scenario", default=DEFAULT_SCENARIO,
                        help=help or "shipped name or a JSON path")


def add_time_limit_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--time-limit", type=seconds_in(MAX_TIME_LIMIT_S), metavar="S",
                        default=DEFAULT_TIME_LIMIT_S,
                        help=f"stop the search after S seconds with the best kick so far "
                             f"(default {DEFAULT_TIME_LIMIT_S:g}, at most {MAX_TIME_LIMIT_S:g})")


def kick_numbers(text: str) -> list[float]:
    """--kick's eight finite numbers, or one UsageError line (no model import: it is
    checked before the heavy imports too)."""
    parts = [x.strip() for x in text.split(",")]
    if len(parts) != 8:
        raise UsageError(f"--kick needs 8 comma-separated numbers s,n1,n2,n3,w,a1,a2,a3; "
                         f"got {len(parts)}")
    try:
        genes = [float(x) for x in parts]
    except ValueError:
        raise UsageError(f"--kick must be numbers, got {short(text)}") from None
    if not all(math.isfinite(g) for g in genes):
        raise UsageError("--kick must be finite numbers (no nan or inf)")
    return genes


def parse_kick(text: str) -> Kick:
    from physics.kick import Kick, KickError

    genes = kick_numbers(text)
    if not 0 < genes[0] <= limits.KICK_MAX_SPEED_MPS:
        raise UsageError(f"--kick: the speed s must lie in (0, {limits.KICK_MAX_SPEED_MPS:g}] "
                         f"m/s, got {genes[0]:g}")
    if not 0 <= genes[4] <= limits.KICK_MAX_SPIN_RAD_S:
        raise UsageError(f"--kick: the spin w must lie in [0, {limits.KICK_MAX_SPIN_RAD_S:g}] "
                         f"rad/s, got {genes[4]:g}")
    if any(abs(g) > limits.KICK_MAX_COMPONENT for g in (*genes[1:4], *genes[5:8])):
        raise UsageError(f"--kick: direction and axis components must lie in "
                         f"[-{limits.KICK_MAX_COMPONENT:g}, {limits.KICK_MAX_COMPONENT:g}] "
                         "(they are normalised)")
    try:
        return Kick.from_genes(genes)
    except KickError as exc:
        raise UsageError(f"--kick: {exc}") from None


def finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {short(text)}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {short(text)}")
    return value


def add_air_arguments(parser: argparse.ArgumentParser) -> None:
    """Options that override the scenario's aerodynamics and match conditions."""
    group = parser.add_argument_group("air and ball (override the scenario)")
    group.add_argument("--aero", choices=sorted(AEROS), help="aerodynamic model")
    group.add_argument("--altitude", type=finite_float, metavar="M",
                       help="altitude of the pitch above sea level, m")
    group.add_argument("--temperature", type=finite_float, metavar="DEGC",
                       help="air temperature, degC (default: the standard atmosphere's)")
    group.add_argument("--humidity", type=finite_float, metavar="PERCENT",
                       help="relative humidity, 0-100 %%")
    group.add_argument("--spin-decay", type=finite_float, metavar="S",
                       help="time constant of the spin's exponential decay, s (0: none)")
    group.add_argument("--keeper", metavar="NAME|FILE|none",
                       help="the goalkeeper: a shipped profile "
                       f"({', '.join(shipped(KEEPERS_DIR))}), a JSON profile, or none (an empty "
                       "goal); he takes the usual set-up (docs/keeper.md)")
    group.add_argument("--ball", metavar="NAME|FILE",
                       help="the make of ball the measured model flies: a shipped ball "
                       f"({', '.join(shipped(BALLS_DIR))}) or a JSON ball file, e.g. one "
                       "written by `freekick session --calibrate-ball` (docs/validation.md)")


def apply_air_arguments(scenario: Scenario, args: argparse.Namespace) -> Scenario:
    from physics.atmosphere import Conditions
    from physics.ball import BallError, load_ball
    from physics.keeper import KeeperError
    from physics.keeper import resolve as resolve_keeper

    if getattr(args, "aero", None) is not None:
        scenario = scenario.replace(aero=args.aero)
    if any(getattr(args, k, None) is not None for k in ("altitude", "temperature", "humidity")):
        base = scenario.conditions or Conditions()
        humidity = base.relative_humidity if args.humidity is None else args.humidity / 100.0
        conditions = Conditions(
            altitude_m=base.altitude_m if args.altitude is None else args.altitude,
            temperature_c=base.temperature_c if args.temperature is None else args.temperature,
            relative_humidity=humidity,
        )
        flags = {"altitude_m": "--altitude", "temperature_c": "--temperature",
                 "relative_humidity": "--humidity"}
        for name, message in conditions.problems():
            if name == "relative_humidity":
                message = f"must be a percentage from 0 to 100, got {args.humidity}"
            raise UsageError(f"{flags[name]} {message}")
        scenario = scenario.with_conditions(conditions)
    decay = getattr(args, "spin_decay", None)
    if decay is not None:
        if decay < 0:
            raise UsageError(f"--spin-decay must not be negative, got {decay}")
        scenario = scenario.replace(spin_decay_s=decay or None)
    ball = getattr(args, "ball", None)
    if ball is not None:
        try:
            scenario = scenario.replace(ball_type=load_ball(ball))
        except BallError as exc:
            raise UsageError(f"--ball: {exc}") from None
    name = getattr(args, "keeper", None)
    if name is not None:
        try:
            scenario = scenario.replace(keeper=resolve_keeper(name))
        except KeeperError as exc:
            raise UsageError(f"--keeper: {exc}") from None
    return scenario


def precheck(args: argparse.Namespace) -> None:
    """What can be said about the arguments before a command loads the model (numba and
    the kernels: 2-7 s), in the same words the library would use: a --kick that is not
    eight numbers, a --scenario or --player that is neither shipped nor a file, a
    session file that is not there. A missing file is answered in well under a
    second (issue 29)."""
    from pathlib import Path

    from physics.files import PLAYERS_DIR, SCENARIOS_DIR

    kick = getattr(args, "kick", None)
    if isinstance(kick, str):
        kick_numbers(kick)
    for flag, kind, folder in (("scenario", "scenario", SCENARIOS_DIR),
                               ("player", "player profile", PLAYERS_DIR)):
        name = getattr(args, flag, None)
        if not isinstance(name, str) or (flag == "player" and getattr(args, "data", None)):
            continue  # a squad player's name is the database's to check
        known = shipped(folder)
        if name in known:
            continue
        try:
            exists = Path(name).exists()
        except (OSError, ValueError):
            exists = False
        if not exists:
            raise UsageError(f"no {kind} named {short(name)} (shipped: {', '.join(known)}) "
                             "and no such file")
    if getattr(args, "command", None) == "session" and isinstance(getattr(args, "csv", None),
                                                                    str):
        try:
            there = Path(args.csv).exists()
        except (OSError, ValueError):
            there = False
        if not there:
            raise UsageError(f"cannot read session file {args.csv!r}: No such file or "
                             "directory")


def scenario_and_player(args: argparse.Namespace) -> tuple[Scenario, PlayerProfile | None]:
    """The scenario of --scenario with the air options applied and, with --player,
    that player's limits as its search ranges."""
    from physics.player import PlayerError, load_player
    from physics.scenario import load

    scenario = apply_air_arguments(load(args.scenario), args)
    name = getattr(args, "player", None)
    if name is None:
        return scenario, None
    player = squad_profile(args, name)
    if player is None:
        try:
            player = load_player(name)
        except PlayerError as exc:
            raise UsageError(str(exc)) from None
    return player.for_scenario(scenario), player


def squad_profile(args: argparse.Namespace, name: str) -> PlayerProfile | None:
    """The squad's own profile of that name, for a command given --data (read only:
    the database is not changed, nor made); None without --data or such a player."""
    if getattr(args, "data", None) is None:
        return None

    with open_db(args, "read") as db:
        return db.player(name)


def int_in(lo: int, hi: int | None = None, what: str = "a whole number"):
    """An argparse type: an integer in [lo, hi], with a one-line message otherwise."""

    def parse(text: str) -> int:
        try:
            value = int(text.strip())
        except ValueError:  # also a number of over 4300 digits
            raise argparse.ArgumentTypeError(f"must be {what}, got {short(text)}") from None
        if value < lo or (hi is not None and value > hi):
            bound = f"lie in {lo}-{hi}" if hi is not None else f"be at least {lo}"
            raise argparse.ArgumentTypeError(f"must {bound}, got {value}")
        return value

    return parse


def add_data_argument(parser: argparse.ArgumentParser, nested: bool = False) -> None:
    # nested: a sub-subcommand's --data must not reset its parent's to None.
    parser.add_argument("--data", metavar="PATH",
                        **({"default": argparse.SUPPRESS} if nested else {}),
                        help=f"the squad database (default: ${ENV_VAR}, else "
                             "~/.local/share/freekick/squad.db or $XDG_DATA_HOME/freekick/)")


def open_db(args: argparse.Namespace, mode: str = "write"):
    """The squad database for a command: "write" for one that saves (and may set
    up a new file), "read" for one that only reads (it changes nothing on disk,
    so a read-only backup can be read), "auto" for the app."""
    data = getattr(args, "data", None)
    if data is not None and (not data.strip() or "\x00" in data):
        raise UsageError(f"--data {short(data)} is not a file name")
    from physics.club.db import SquadDB  # the squad's code only for a command that opens it
    from physics.club.faults import ClubError

    try:
        db = SquadDB(data, mode=mode)
    except ClubError as exc:
        raise UsageError(str(exc)) from None
    if db.notice:
        print(f"freekick: {db.notice}", file=sys.stderr)
    return db
