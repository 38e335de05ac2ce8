"""`freekick robustness`: a kick's chance of scoring under a player's scatter,
against the scenario's keeper (the forgiving solve is `freekick solve`'s)."""

from __future__ import annotations

import argparse
import json

from app.cli.common import UsageError, scenario_and_player
from physics.chance import CATEGORIES, Robustness, evaluate
from physics.scenario import describe_air


def format_robustness(r: Robustness) -> str:
    lo, hi = r.ci95
    lines = [f"P(goal)      {100 * r.p_goal:.1f} % (95 % interval {100 * lo:.1f}-{100 * hi:.1f} %)"
             f" over {r.n} copies, seed {r.seed}"]
    lines.append("copies       " + ", ".join(f"{name} {100 * r.shares[name]:.1f} %"
                                            for name in CATEGORIES))
    e = r.ellipse
    if e is not None:
        lines.append(f"crossings    95 % ellipse centred at y {e.center_m[0]:+.2f} m, z "
                     f"{e.center_m[1]:.2f} m; semi-axes {e.semi_axes_m[0]:.2f} x "
                     f"{e.semi_axes_m[1]:.2f} m, major axis at {e.angle_deg:+.0f} deg")
    return "\n".join(lines)


def player_scenario(args: argparse.Namespace):
    """(player, scenario) for commands that require --player."""
    scenario, player = scenario_and_player(args)
    if player is None:
        raise UsageError("this command needs --player")
    return player, scenario


def run_robustness(args: argparse.Namespace) -> int:
    from app.cli.common import parse_kick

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
