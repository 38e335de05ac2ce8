"""`freekick simulate --kick ...`: fly one kick and say where it goes."""

from __future__ import annotations

import argparse
import json

from app.cli.common import (
    UsageError,
    add_air_arguments,
    add_scenario_argument,
    apply_air_arguments,
    finite_float,
    parse_kick,
)
from physics.limits import MAX_DT_S, MIN_DT_S


def add_parser(sub) -> None:
    sim = sub.add_parser("simulate", help="fly one kick and report where it goes")
    add_scenario_argument(sim)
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
    sim.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from physics.coaching.report import format_summary, kick_summary
    from physics.flight import simulate
    from physics.scenario import describe_air, load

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
