"""Plain-data summaries of a kick and its flight, shared by the CLI and the app."""

from __future__ import annotations

from typing import Any

from physics.flight import Flight
from physics.kick import strike, to_launch_terms
from physics.scenario import Scenario


def kick_summary(scenario: Scenario, flight: Flight) -> dict[str, Any]:
    """The flight's outcome with the kick in coaching terms, JSON-ready."""
    kick = flight.kick
    terms = to_launch_terms(kick, scenario.ball_position_m, scenario.target_m)
    hit = strike(kick, scenario.ball_radius_m)
    return {
        "outcome": flight.outcome,
        # Unit-suffixed as --trajectory's and the CSVs' (docs/formats.md); the old
        # "t" and "end" beside them repeated each key (issue 29) and are gone.
        "t_s": flight.t_s,
        "end_m": [float(x) for x in flight.end_m],
        # Horizontal metres from the strike to the first bounce (None: it did not
        # bounce before it ended) and to where it ended (a miss ends at the line).
        "carry_m": flight.carry_m,
        "total_m": flight.total_m,
        "cost": flight.cost,
        "miss_cm": flight.miss_m * 100.0,
        "kick": [float(x) for x in kick.genes()],
        "force_evaluations": flight.force_evaluations,
        "launch": {
            "speed_mps": terms.speed_mps,
            "speed_kmh": terms.speed_kmh,
            "launch_deg": terms.launch_deg,
            "azimuth_deg": terms.azimuth_deg,
            "spin_rpm": terms.spin_rpm,
            "spin_rev_s": terms.spin_rev_s,
            "axis_tilt_deg": terms.axis_tilt_deg,
            "rifle_deg": terms.rifle_deg,
        },
        "strike": {
            "contact_offset_m": [float(x) for x in hit.contact_offset_m],
            "contact_velocity_mps": [float(x) for x in hit.contact_velocity_mps],
            "left_cm": hit.left_m * 100.0,
            "up_cm": hit.up_m * 100.0,
            "instruction": hit.instruction,
        },
    }


def format_summary(summary: dict[str, Any]) -> str:
    """Human-readable lines of `kick_summary`."""
    la = summary["launch"]
    end = summary["end_m"]
    lines = [
        f"outcome      {summary['outcome']}",
        f"flight time  {summary['t_s']:.3f} s",
        f"end point    ({end[0]:.3f}, {end[1]:.3f}, {end[2]:.3f}) m",
        (f"carry        {summary['carry_m']:.1f} m to the first bounce, "
         if summary.get("carry_m") is not None else "carry        no bounce, ")
        + f"{summary.get('total_m', 0.0):.1f} m in all",
        f"cost (4.1)   {summary['cost']:.6g}",
        f"miss         {summary['miss_cm']:.2f} cm from the target",
        f"ball speed   {la['speed_mps']:.2f} m/s ({la['speed_kmh']:.1f} km/h)",
        f"launch       {la['launch_deg']:.2f} deg up, "
        f"azimuth {la['azimuth_deg']:+.2f} deg (+ is left of the line to the target)",
        f"spin         {la['spin_rpm']:.0f} rpm ({la['spin_rev_s']:.2f} rev/s), "
        f"axis tilt {la['axis_tilt_deg']:+.1f} deg (0 backspin, +90 curls left), "
        f"rifle {la['rifle_deg']:+.1f} deg",
        f"strike       {summary['strike']['instruction']}",
    ]
    return "\n".join(lines)


def format_robustness(r) -> str:
    """physics.chance.Robustness in lines, as `freekick robustness` and `solve` print it."""
    from physics.chance import CATEGORIES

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
