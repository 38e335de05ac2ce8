"""`freekick`: the dispatcher. Each command is a module of app/cli/ (Dask's
`distributed/cli/` is the model) with `add_parser(sub)`, which names its flags and
sets `run`; what they share is in common.py, and no command imports another.

A command imports the model when it runs, not to read its flags: `freekick --help`
loads no numpy, and `freekick solve` loads the solver and nothing of the atlas,
Dask, scipy, matplotlib or viser (tests/test_cli_imports.py).
"""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Sequence

from app.cli.common import OneLineParser, UsageError, precheck

# In the order `freekick --help` lists them; a module may add several commands
# (realism: predict and calibrate; squad: players, history, backup; serve: serve
# and demo, the two that start the app).
COMMANDS = ("simulate", "solve", "robustness", "session", "atlas", "defend", "measure",
            "realism", "squad", "serve")
# Options whose value may start with '-' (a kick's speed never does, but its
# direction's first component usually does): argparse takes "-25,..." for an option.
DASH_VALUE_OPTIONS = ("--kick",)


def build_parser() -> OneLineParser:
    from physics import __version__

    parser = OneLineParser(prog="freekick",
                           description="A digital twin for free-kick coaching.")
    parser.add_argument("--version", action="version", version=f"freekick {__version__}")
    sub = parser.add_subparsers(dest="command")
    for name in COMMANDS:
        importlib.import_module(f"app.cli.{name}").add_parser(sub)
    return parser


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


def check_units(args) -> None:
    """Flags whose unit is easy to mistake: the scenario file's humidity is a 0-1
    fraction, --humidity is a percentage; 0.5 could be either, so it is refused."""
    humidity = getattr(args, "humidity", None)
    if humidity is not None and 0 < humidity <= 1:
        raise UsageError(f"--humidity takes a percentage from 0 to 100; {humidity:g} reads as a "
                         f"fraction (write {humidity * 100:g} for {humidity * 100:g} %)")


def input_errors() -> tuple[type[Exception], ...]:
    """The library's errors that mean bad input (one line, exit 2), from the modules
    already loaded: an error can only be of a class whose module was imported, and
    importing one here would load the model (a second traceback with numba missing,
    and a second or two for a missing file)."""
    errors: list[type[Exception]] = [UsageError]
    for module, name in (("physics.scenario", "ScenarioError"), ("physics.kick", "KickError"),
                         ("physics.player", "PlayerError")):
        loaded = sys.modules.get(module)
        if loaded is not None and isinstance(getattr(loaded, name, None), type):
            errors.append(getattr(loaded, name))
    return tuple(errors)


def main(argv: Sequence[str] | None = None) -> int:
    argv = join_dash_values(list(sys.argv[1:] if argv is None else argv))
    parser = build_parser()
    if not argv or argv[0].startswith("-") and argv[0] not in ("-h", "--help", "--version"):
        argv = ["serve", *argv]
    args = parser.parse_args(argv)
    try:
        check_units(args)
        precheck(args)  # the arguments a command reads first, before it loads the model
        return args.run(args)
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader (head, a closed pager) stopped reading: not an error
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 (the interpreter flushes it at exit)
        except OSError:
            pass
        return 0
    except ModuleNotFoundError as exc:  # an install without one of freekick's packages
        print(f"freekick {args.command}: error: the package {exc.name!r} is not installed; "
              f"reinstall freekick (pip install -e . from the checkout, or pip install "
              f"{exc.name})", file=sys.stderr)
        return 1
    except Exception as exc:
        if isinstance(exc, input_errors()):
            print(f"freekick {args.command}: error: {exc}", file=sys.stderr)
            return 2
        # A bug, not bad input: one line, and the trace on request.
        if os.environ.get("FREEKICK_DEBUG"):
            raise
        print(f"freekick {args.command}: internal error (please report it; FREEKICK_DEBUG=1 "
              f"shows the trace): {type(exc).__name__}: {str(exc)[:200]}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
