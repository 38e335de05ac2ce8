"""`freekick robustness`: a kick's chance of scoring under a player's scatter,
against the scenario's keeper (the forgiving solve is `freekick solve`'s)."""

from __future__ import annotations

import argparse
import json

from app.cli.common import (
    MAX_SEED,
    UsageError,
    add_air_arguments,
    add_data_argument,
    add_scenario_argument,
    int_in,
    parse_kick,
    scenario_and_player,
)


def add_parser(sub) -> None:
    rob = sub.add_parser("robustness", help="a kick's chance of scoring for a player")
    add_scenario_argument(rob)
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
    add_data_argument(rob)
    rob.set_defaults(run=run_robustness)


def player_scenario(args: argparse.Namespace):
    """(player, scenario) for commands that require --player."""
    scenario, player = scenario_and_player(args)
    if player is None:
        raise UsageError("this command needs --player")
    return player, scenario


def run_robustness(args: argparse.Namespace) -> int:
    from physics.chance import evaluate
    from physics.coaching.report import format_robustness
    from physics.scenario import describe_air

    player, scenario = player_scenario(args)
    kick = parse_kick(args.kick)
    r = evaluate(scenario, kick, player.scatter, n=args.n, seed=args.seed)
    if args.json:
        print(json.dumps({"scenario": scenario.name, "player": player.name, **r.to_json()}))
        return 0
    print(f"scenario     {scenario.name}; player {player.name}")
    print(f"air          {describe_air(scenario)}")
    print(format_robustness(r))
    return 0
