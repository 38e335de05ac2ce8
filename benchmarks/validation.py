"""Validation against measured flights (docs/validation.md): flies the published
trajectories of assets/validation/ through the paper's model, the measured model
with the default ball, and the ball calibrated from Mencke et al.'s kicks; draws
docs/figures/validation_*.png and prints the error table, the rifle-spin case,
the press-figure bands and the error bar on a curling free kick.

    python benchmarks/validation.py            # table and figures
    python benchmarks/validation.py --no-figures
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from physics.ball import default_ball, load_ball  # noqa: E402
from physics.coaching import validation as V  # noqa: E402
from physics.core import kernels  # noqa: E402
from physics.core import layout as L  # noqa: E402
from physics.flight import simulate  # noqa: E402
from physics.kick import Kick, LaunchTerms, from_launch_terms  # noqa: E402
from physics.scenario import load  # noqa: E402

FIGURES = Path(__file__).resolve().parent.parent / "docs" / "figures"


def models():
    return [("paper (Zohdi 2023)", V.field_scenario(aero="paper")),
            ("measured, match-modern", V.field_scenario()),
            ("measured, mencke-2020 (calibrated)", V.field_scenario(load_ball("mencke-2020")))]


def table() -> list[tuple[str, str, V.Comparison]]:
    rows = []
    for m in V.measured_flights():
        for label, s in models():
            rows.append((m.name, label, V.compare(m, s)))
    return rows


def print_table(rows) -> None:
    print("| kick | model | range (m) | apex (m) | flight time (s) | drift at the last point (m) "
          "| height RMS (m) | drift RMS (m) |")
    print("|---|---|---|---|---|---|---|---|")
    seen = set()
    for name, label, c in rows:
        if name not in seen:
            seen.add(name)
            drift = "" if c.data_drift_m is None else f"{c.data_drift_m:+.2f}"
            print(f"| {name} | **measured** | {c.data_range_m:.2f} | {c.data_apex_m:.2f} | "
                  f"not given | {drift} | | |")
        drift = "" if c.drift_m is None else f"{c.drift_m:+.2f}"
        rms_d = "" if c.rms_drift_m is None else f"{c.rms_drift_m:.3f}"
        print(f"| {name} | {label} | {c.range_m:.2f} | {c.apex_m:.2f} | {c.flight_time_s:.2f} | "
              f"{drift} | {c.rms_height_m:.3f} | {rms_d} |")


def draw(rows) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    FIGURES.mkdir(parents=True, exist_ok=True)
    colors = {"paper (Zohdi 2023)": "k", "measured, match-modern": "#c62828",
              "measured, mencke-2020 (calibrated)": "#1565c0"}
    for m in V.measured_flights():
        mine = [(label, c) for name, label, c in rows if name == m.name]
        panels = 2 if m.drift is not None else 1
        fig, axes = plt.subplots(panels, 1, figsize=(6.4, 3.0 * panels), squeeze=False)
        ax = axes[0, 0]
        ax.plot(m.height[:, 0], m.height[:, 1], "o", color="#555", ms=4, label="measured")
        for label, c in mine:
            ax.plot(c.forward_m, c.height_m, "-", color=colors[label], lw=1.6, label=label)
        ax.set_ylabel("height (m)")
        ax.set_title(m.name)
        ax.legend(fontsize=7)
        if m.drift is not None:
            ax = axes[1, 0]
            ax.plot(m.drift[:, 0], m.drift[:, 1], "o", color="#555", ms=4, label="measured")
            for label, c in mine:
                ax.plot(c.forward_m, c.left_m, "-", color=colors[label], lw=1.6, label=label)
            ax.set_ylabel("to the left (m)")
            ax.axhline(0, color="#bbb", lw=0.8)
        axes[-1, 0].set_xlabel("forward (m)")
        fig.tight_layout()
        out = FIGURES / f"validation_{m.name.lower().replace(' ', '_').replace('-', '_')}.png"
        fig.savefig(out, dpi=110)
        plt.close(fig)
        print(f"wrote {out}")


def rifle_case() -> None:
    """The side force of a kick whose spin axis leans 45 degrees out of the plane
    normal to its flight, under the transverse law against the old total-spin S."""
    s = load("default")
    p = s.params()
    ac = kernels.aero_constants(p)
    speed, spin = 25.0, 60.0
    v = np.array([-speed, 0.0, 0.0])
    for rifle_deg in (0.0, 45.0):
        a = math.radians(rifle_deg)
        w = spin * np.array([-math.sin(a), 0.0, math.cos(a)])  # about +z, leaning along -x
        ax_, ay_, az_, _, _ = kernels.acceleration_anchored(ac, *v, *w, spin, 0.0, 0.0, -1)
        side = abs(ay_)
        b = s.ball_type
        r = s.ball_radius_m
        total = b.lift_coefficient(r * spin / speed)
        old = p[L.AIR_DENSITY] * math.pi * r * r / (2 * p[L.MASS]) * total * speed**2 * math.cos(a)
        print(f"rifle {rifle_deg:4.1f} deg: side acceleration {side:.3f} m/s^2 (transverse S); "
              f"{old:.3f} with S of the whole spin; ratio {side / old:.3f}")


def beckham_band() -> None:
    """Carre's figures for a Beckham free kick (press): 72 mph (32.2 m/s) off the foot,
    400 rpm of sidespin, into the goal about a second later at 51 mph (22.8 m/s)."""
    s = load("default").replace(wall=None, keeper=None, ball_position_m=(60.0, 0.0, 0.11),
                                t_max_s=1.2)
    for launch in (10.0, 15.0, 20.0):
        terms = LaunchTerms(32.2, launch, 0.0, 400.0, 90.0, 0.0)
        f = simulate(s, from_launch_terms(terms, s.ball_position_m, s.target_m))
        i = int(np.searchsorted(f.times_s, 1.0))
        v = float(np.linalg.norm(f.velocities_mps[min(i, len(f.times_s) - 1)]))
        print(f"Beckham band, launched {launch:.0f} deg: {v:.1f} m/s after 1 s (press: 22.8)")


def error_bar() -> None:
    """How far the bend's uncertainty moves a typical curling free kick: the kick of
    docs/aerodynamics.md (25 m/s, 16 deg up, 7 deg right, 10 rev/s curling left,
    from 22 m) with the default ball and with the ball fitted to Mencke's curve ball."""
    s = load("default").replace(wall=None, keeper=None)
    s = s.replace(goal_width_m=40.0, goal_height_m=10.0)  # see every crossing
    yaw, pitch = math.radians(7.0), math.radians(16.0)
    kick = Kick.from_genes(np.array([25.0, -math.cos(pitch) * math.cos(yaw),
                                     math.cos(pitch) * math.sin(yaw), math.sin(pitch),
                                     2 * math.pi * 10, 0.0, 0.0, 1.0]))
    out = {}
    for ball in (default_ball(), load_ball("mencke-2020")):
        f = simulate(s.replace(ball_type=ball), kick)
        out[ball.name] = f.end_m
        straight = 22.0 * math.tan(yaw)
        print(f"{ball.name:14s} crosses at y {f.end_m[1]:+.2f} m, z {f.end_m[2]:.2f} m; bend "
              f"{straight - f.end_m[1]:.2f} m from the straight line (y {straight:+.2f})")
    a, b = out.values()
    print(f"error bar on the bend: {float(np.linalg.norm(a - b)):.2f} m at the goal line")


def launch_or_lift() -> None:
    """Which explains the curve ball's bend gap better: a misread sideways launch, or the
    lift? Least squares over all its points, with the sideways speed alone free, then
    with the sideways speed and the lift scale both free (docs/validation.md, step 4)."""
    import dataclasses

    from scipy.optimize import least_squares

    m = V.mencke_curve()
    base = default_ball()

    def residuals(p, lift_free: bool):
        left = p[0]
        ball = dataclasses.replace(base, cl_scale=p[1]) if lift_free else base
        c = V.compare(dataclasses.replace(m, launch_mps=(20.0, left, 4.9)),
                      V.field_scenario(ball))
        return np.concatenate([np.interp(m.drift[:, 0], c.forward_m, c.left_m) - m.drift[:, 1],
                               np.interp(m.height[:, 0], c.forward_m, c.height_m)
                               - m.height[:, 1]])

    for lift_free, start in ((False, [2.5]), (True, [2.5, base.cl_scale])):
        lo, hi = ([0.0, 0.0], [5.0, 2.0]) if lift_free else ([0.0], [5.0])
        r = least_squares(residuals, start, bounds=(lo, hi), diff_step=1e-3,
                          args=(lift_free,))
        scale = r.x[1] if lift_free else base.cl_scale
        c = V.compare(dataclasses.replace(m, launch_mps=(20.0, r.x[0], 4.9)),
                      V.field_scenario(dataclasses.replace(base, cl_scale=scale)))
        s = 0.11 * 46.0 / math.hypot(20.0, r.x[0], 4.9)
        print(f"fit {'sideways launch and lift' if lift_free else 'sideways launch alone'}: "
              f"{r.x[0]:.2f} m/s sideways (stated 2.5), C_L {scale * s**0.25:.2f} at S = "
              f"{s:.2f}; drift RMS {c.rms_drift_m:.2f} m, height RMS {c.rms_height_m:.2f} m")


def ball_table() -> None:
    """The shipped balls: the crisis' end (the published critical Re), its middle,
    the end's speed at sea level (15 degC, 50 % humidity, R = 0.11 m)."""
    from physics.atmosphere import Conditions
    from physics.ball import shipped_balls

    air = Conditions(0.0, 15.0, 0.5)
    rho, mu = air.density_kg_m3(), air.viscosity_pa_s()
    for name in shipped_balls():
        b = load_ball(name)
        end = b.crisis_speed_mps(rho, mu, 0.11) * END_OF_CRISIS
        print(f"ball {name:13s} crisis end Re {b.crisis_mid_reynolds * END_OF_CRISIS:8.3g} "
              f"middle {b.crisis_mid_reynolds:8.3g}  end {end:4.1f} m/s ({end * 3.6:3.0f} km/h)  "
              f"C_D super {b.cd_supercritical:.3f}  C_L scale {b.cl_scale:.3f}")


# Past the middle of the crisis by 3.51 widths of 10.7 % of it: C_D within 0.01 of its
# floor for the Teamgeist fit (docs/validation.md).
END_OF_CRISIS = 1.3774


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-figures", action="store_true")
    args = parser.parse_args()
    rows = table()
    print_table(rows)
    if not args.no_figures:
        draw(rows)
    rifle_case()
    beckham_band()
    error_bar()
    launch_or_lift()
    ball_table()
    return 0


if __name__ == "__main__":
    sys.exit(main())
