"""The aerodynamic models side by side: draws docs/figures/aero_coefficients.png
(C_D against Re, C_L against S) and docs/figures/aero_flights.png (one typical
free kick, 25 m/s and 10 rev/s of sidespin, flown with each model, from above and
from the side), and prints the table of where the flights end.

    python benchmarks/aerodynamics.py
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from physics import aero  # noqa: E402
from physics.atmosphere import Conditions  # noqa: E402
from physics.flight import simulate  # noqa: E402
from physics.kick import LaunchTerms, from_launch_terms  # noqa: E402
from physics.scenario import load  # noqa: E402

FIGURES = Path(__file__).resolve().parent.parent / "docs" / "figures"

# What the literature reports, drawn as bands and marks rather than points.
ASAI_CRITICAL_RE = (2.2e5, 3.0e5)  # Asai et al. (2007): critical Re of soccer balls
SPINNING_CD_BAND = (0.25, 0.30)  # spinning balls at 21-30 m/s (Goff & Carre 2010; Asai 2007)
LIFT_PLATEAU_BAND = (0.25, 0.30)  # C_L levels off above S ~ 0.3 (Goff & Carre 2010)
PRO_FREE_KICK = (24.0, 106.0)  # m/s, rad/s: average of 5 professionals (Barber & Carre 2010)


def typical_kick(s):
    """25 m/s, 10 rev/s of pure sidespin curling left, aimed right of the target."""
    terms = LaunchTerms(speed_mps=25.0, launch_deg=16.0, azimuth_deg=-7.0, spin_rpm=600.0,
                        axis_tilt_deg=90.0)
    return from_launch_terms(terms, s.ball_position_m, s.target_m)


def cases():
    base = load("default").replace(wall=None)
    sea = Conditions(0.0, 15.0, 0.5)
    return [
        ("paper (Zohdi 2023)", base.replace(aero="paper").with_conditions(sea)),
        ("measured, sea level", base.with_conditions(sea)),
        ("measured, spin decay tau 10 s", base.with_conditions(sea).replace(spin_decay_s=10.0)),
        ("measured, Mexico City 2240 m", base.with_conditions(Conditions(2240.0, 15.0, 0.5))),
        ("measured, La Paz 3637 m", base.with_conditions(Conditions(3637.0, 15.0, 0.5))),
    ]


def plot_coefficients() -> Path:
    s = load("default")
    re_per_mps = 2 * s.ball_radius_m * s.air_density_kg_m3 / s.air_viscosity_pa_s
    re = np.geomspace(5e4, 1e6, 800)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.6))
    ax1.axvspan(*ASAI_CRITICAL_RE, color="0.85", label="critical Re of soccer balls (Asai 2007)")
    ax1.fill_between([re_per_mps * 21, re_per_mps * 30], *SPINNING_CD_BAND, color="#ffe0b2",
                     label="spinning balls at 21-30 m/s (Goff & Carre 2010)")
    ax1.plot(re, aero.vectorised(aero.chow_drag_coefficient)(re), "k-", lw=2,
             label="paper: Chow's C_D(Re)")
    for spin_parameter, color in ((0.0, "#1565c0"), (0.15, "#2e7d32"), (0.3, "#c62828")):
        cd = aero.vectorised(aero.measured_drag_coefficient)(re, spin_parameter)
        ax1.plot(re, cd, color=color, lw=2, label=f"measured, S = {spin_parameter:g}")
    for v in (10, 15, 20, 30, 40):
        ax1.axvline(re_per_mps * v, color="0.6", lw=0.6, ls=":")
        ax1.text(re_per_mps * v, 0.585, f"{v} m/s", fontsize=7, ha="center", color="0.35")
    ax1.set_xscale("log")
    ax1.set_xlabel("Reynolds number Re = 2 R rho |u| / mu (dotted: speeds at sea level, 15 degC)")
    ax1.set_ylabel("drag coefficient C_D")
    ax1.set_ylim(0, 0.6)
    ax1.legend(fontsize=7.5, loc="lower left")
    ax1.set_title("Drag")

    sp = np.linspace(0.0, 1.0, 400)
    ax2.fill_between([0.3, 1.0], *LIFT_PLATEAU_BAND, color="#ffe0b2",
                     label="data level off near 0.25-0.3 (Goff & Carre 2010)")
    ax2.plot(sp, aero.vectorised(aero.paper_lift_coefficient)(sp), "k-", lw=2,
             label="paper, usual definition: 2 S^2")
    ax2.plot(sp, sp, "k:", lw=1.5, label="paper's eq. (2.4) as written: C_L = S")
    ax2.plot(sp, aero.vectorised(aero.measured_lift_coefficient)(sp), color="#c62828", lw=2,
             label="measured: 0.385 S^0.25 (Carre et al. 2002 via Palmer 2005)")
    pro = s.ball_radius_m * PRO_FREE_KICK[1] / PRO_FREE_KICK[0]
    ax2.axvline(pro, color="#6a1b9a", ls="--", lw=1,
                label=f"professional free kick, S = {pro:.2f} (Barber & Carre 2010)")
    ax2.set_xlabel("spin parameter S = R |omega| / |u|")
    ax2.set_ylabel("lift coefficient C_L (F = rho C_L A |u|^2 / 2)")
    ax2.set_ylim(0, 0.8)
    ax2.legend(fontsize=7.5, loc="upper left")
    ax2.set_title("Lift (Magnus)")
    fig.tight_layout()
    path = FIGURES / "aero_coefficients.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_flights(flights) -> Path:
    fig, (top, side) = plt.subplots(2, 1, figsize=(11, 7.5))
    s = load("default")
    half = s.goal_width_m / 2
    for ax in (top, side):
        ax.axvline(0.0, color="0.4", lw=1)
    top.plot([0, 0], [-half, half], color="k", lw=4, label="goal mouth")
    side.plot([0, 0], [0, s.goal_height_m], color="k", lw=4)
    side.plot([0, 0], [s.goal_height_m, s.goal_height_m], color="k")
    for (name, _), flight in zip(cases(), flights, strict=True):
        p = flight.positions_m
        top.plot(p[:, 0], p[:, 1], lw=2, label=f"{name}: {flight.outcome}")
        side.plot(p[:, 0], p[:, 2], lw=2)
    for ax in (top, side):
        ax.invert_xaxis()  # the kicker's view: the ball flies right to left
        ax.set_xlabel("distance from the goal line x (m)")
    top.set_ylabel("y (m), + is the kicker's right")
    side.set_ylabel("height z (m)")
    top.set_title("25 m/s, 16 deg up, 7 deg right of the target, 10 rev/s of sidespin "
                  "(curls left): from above")
    side.set_title("from the side")
    top.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    path = FIGURES / "aero_flights.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def goal_line_crossing(flight) -> tuple[float, float] | None:
    """(y, z) where the flight crosses the goal line (physics.flight.Flight.crossing)."""
    c = flight.crossing()
    return None if c is None else (c.y_m, c.z_m)


def main() -> None:
    FIGURES.mkdir(parents=True, exist_ok=True)
    results = []
    for _, scenario in cases():
        results.append(simulate(scenario, typical_kick(scenario)))
    print(plot_coefficients())
    print(plot_flights(results))
    ref = np.array(goal_line_crossing(results[0]))
    print("| model and conditions | air (kg/m^3) | outcome | crosses the goal line at (y, z) m "
          "| from the paper's crossing (m) | time to the line (s) |")
    print("|---|---|---|---|---|---|")
    for (name, scenario), flight in zip(cases(), results, strict=True):
        cross = goal_line_crossing(flight)
        where = "does not reach it" if cross is None else f"({cross[0]:+.2f}, {cross[1]:.2f})"
        d = "" if cross is None else f"{float(np.linalg.norm(np.array(cross) - ref)):.2f}"
        t_line = flight.crossing().t_s if cross is not None else math.nan
        print(f"| {name} | {scenario.air_density_kg_m3:.3f} | {flight.outcome} | {where} | "
              f"{d} | {t_line:.2f} |")
    s = load("default")
    sea, la_paz = cases()[1][1], cases()[4][1]
    for name, sc in (("sea level", sea), ("La Paz", la_paz)):
        v = aero.crisis_speed_mps(sc.air_density_kg_m3, sc.air_viscosity_pa_s, s.ball_radius_m)
        print(f"drag crisis midpoint, {name}: {v:.1f} m/s")
    kick = typical_kick(s)
    sp = s.ball_radius_m * kick.spin_rad_s / kick.speed_mps
    print(f"typical kick: S = {sp:.3f} at launch; C_L paper (usual definition) "
          f"{aero.paper_lift_coefficient(sp):.3f}, "
          f"measured {aero.measured_lift_coefficient(sp):.3f}")


if __name__ == "__main__":
    main()
