"""`freekick solve`: the one solve pipeline from the command line, for either
objective (the needle kick, or with --player --objective forgiving the kick most
likely to score for that player), against the scenario's keeper."""

from __future__ import annotations

import argparse
import json
import sys

from app.cli.common import (
    MAX_SEED,
    UsageError,
    add_air_arguments,
    add_data_argument,
    add_scenario_argument,
    add_time_limit_argument,
    int_in,
    scenario_and_player,
)
from physics import limits
from physics.solvers.methods import METHODS, OBJECTIVES


def add_parser(sub) -> None:
    sol = sub.add_parser("solve", help="find the kick that hits the target")
    add_scenario_argument(sol)
    sol.add_argument("--method", default="default", choices=tuple(METHODS),
                     help="default: the project's solver; paper: the paper's GA")
    sol.add_argument("--seed", type=int_in(0, MAX_SEED), default=0, help="the solver's seed")
    sol.add_argument("--generations", type=int_in(1, limits.MAX_GENERATIONS),
                     help=f"override the scenario's (at most {limits.MAX_GENERATIONS:,})")
    add_time_limit_argument(sol)
    sol.add_argument("--json", action="store_true", help="print one JSON object")
    sol.add_argument("--player", help="a player profile (a squad player's name with "
                     "--data, a shipped name or a JSON path): its limits become the search "
                     "ranges")
    sol.add_argument("--objective", choices=tuple(OBJECTIVES), default="needle",
                     help="needle: hit the target (eq. 4.1); forgiving: the kick most likely "
                     "to score under the player's scatter (needs --player)")
    add_air_arguments(sol)
    add_data_argument(sol)
    sol.set_defaults(run=run_solve)


def progress_bar():
    """A one-line progress bar on stderr, only when stderr is a terminal."""
    if not sys.stderr.isatty():
        return None

    def show(p) -> None:
        bar = "#" * int(30 * p.fraction)
        score = "" if p.best_score is None else f", {100 * p.best_score:.1f} % score"
        sys.stderr.write(f"\r[{bar:30s}] {p.stage:9s} gen {p.generation:4d}  "
                         f"evals {p.evaluations:6d}  best {p.best_cost:.4g} "
                         f"({p.best_outcome}{score})")
        sys.stderr.flush()

    return show


def run_solve(args: argparse.Namespace) -> int:
    from physics.chance import keeper_summary
    from physics.coaching.report import format_robustness, format_summary, kick_summary
    from physics.scenario import describe_air
    from physics.solvers import SolverError, solve

    if args.method not in METHODS:
        raise UsageError(f"--method must be one of {', '.join(METHODS)}, got {args.method!r}")
    scenario, player = scenario_and_player(args)
    if args.objective == "forgiving" and player is None:
        raise UsageError("--objective forgiving needs --player (whose scatter to forgive)")
    bar = None if args.json else progress_bar()
    try:
        result = solve(scenario, args.method, seed=args.seed, generations=args.generations,
                       objective=args.objective, player=player, callback=bar,
                       time_budget_s=getattr(args, "time_limit", None))
    except SolverError as exc:
        raise UsageError(str(exc)) from None
    if bar is not None:
        sys.stderr.write("\n")
    summary = kick_summary(scenario, result.flight)
    summary.update(
        objective=result.objective,
        method=args.method,
        seed=args.seed,
        evaluations=result.evaluations,
        generations=result.generations,
        solve_s=result.seconds,
        stop_reasons={k: v for k, v in result.stop_reasons.items()},
        scored=result.scored,
        keeper=keeper_summary(scenario),
    )
    if player is not None:
        summary["player"] = player.name
        summary["robustness"] = result.robustness.to_json()
    if result.needle is not None:
        summary["needle"] = {"kick": [float(g) for g in result.needle.genes()],
                             "robustness": result.needle_robustness.to_json()}
    if args.json:
        print(json.dumps(summary))
        return 0
    forgiving = result.objective == "forgiving"
    if not result.scored and not forgiving:
        print("no scoring kick found in the search ranges; the best kick that does not score:")
    what = "the most forgiving kick" if forgiving else f"method {args.method}"
    print(f"scenario     {scenario.name}, {what}, seed {args.seed}")
    print(f"air          {describe_air(scenario)}")
    k = summary["keeper"]
    print("keeper       " + ("none (an empty goal)" if k is None else
                             f"{k['profile']}, starts {k['start_m'][1]:+.2f} m across, "
                             f"{k['start_m'][0]:.1f} m off his line; moves at {k['onset_s']:.2f} s"
                             + (" (the wall hides the ball)" if k["wall_hides_ball"] else "")))
    print("kick         " + ",".join(repr(float(g)) for g in result.kick.genes()))
    print(format_summary(summary))
    if result.robustness is not None:
        print(format_robustness(result.robustness))
    if result.needle_robustness is not None:
        print(f"needle kick  P(goal) {100 * result.needle_robustness.p_goal:.1f} % on the same "
              "draws (the kick that hits the target exactly)")
    print(f"solver       {result.evaluations} kick evaluations, {result.generations} "
          f"generations, {result.seconds:.3f} s; stopped on "
          + ", ".join(result.stop_reasons))
    return 0
