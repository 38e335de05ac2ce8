"""The goalkeeper: draws docs/figures/keeper_reach.png (his reach envelope over
time, on the goal mouth), prints the table of docs/keeper.md section 5 (P(goal)
of the most forgiving kick for each player against the default keeper from the
standard spots), and times P(goal) and the forgiving solve with the keeper
against the same without him, in the same run.

    python benchmarks/keeper.py [--seeds 3] [--no-table]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from physics import keeper as K  # noqa: E402
from physics.chance import evaluate  # noqa: E402
from physics.player import load_player  # noqa: E402
from physics.scenario import load  # noqa: E402
from physics.setpiece import free_kick_from  # noqa: E402
from physics.solvers import solve  # noqa: E402

FIGURES = Path(__file__).resolve().parent.parent / "docs" / "figures"

SPOTS = {
    "central 18 m": (18.0, 0.0),
    "central 22 m": (22.0, 0.0),
    "central 25 m": (25.0, 0.0),
    "central 30 m": (30.0, 0.0),
    # 20 m from the goal's centre, 30 degrees off the centre line; the kicker's
    # left is -y (x points out of the goal).
    "20 m, 30 deg left": (20.0 * math.cos(math.radians(30)), -20.0 * math.sin(math.radians(30))),
    "20 m, 30 deg right": (20.0 * math.cos(math.radians(30)), 20.0 * math.sin(math.radians(30))),
}


def draw_reach(s) -> Path:
    """The elite, academy and youth keepers' reach at 0.4, 0.6, 0.8 and 1.0 s after
    the strike, from the default set-up, as seen from the pitch."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 2.9), sharey=True)
    half, height = s.goal_width_m / 2, s.goal_height_m
    for ax, name in zip(axes, ("elite", "academy", "youth"), strict=True):
        st = K.setup(s, K.Keeper(K.load_profile(name)))
        pr = st.profile
        y0, z0 = st.start_xyz_m[1:]
        ax.add_patch(plt.Rectangle((-half, 0), 2 * half, height, fill=False, lw=3, color="k"))
        theta = np.linspace(0, 2 * np.pi, 200)
        for t, c in zip((0.4, 0.6, 0.8, 1.0), ("#c6dbef", "#6baed6", "#2171b5", "#08306b"),
                        strict=True):
            r = float(pr.reach_m(t - st.onset_s))
            zc = np.minimum(z0 + r * np.sin(theta), pr.max_reach_height_m)
            ax.fill(y0 + r * np.cos(theta), np.maximum(zc, 0), color=c, alpha=0.35,
                    label=f"{t:.1f} s")
        ax.plot([y0], [z0], "o", color="orange")
        ax.set_title(f"{name}: moves at {st.onset_s:.2f} s"
                     + (" (wall hides the ball)" if st.hidden else ""))
        ax.set_xlim(-half - 1, half + 1)
        ax.set_ylim(0, 3.2)
        ax.set_aspect("equal")
        ax.set_xlabel("across the goal, m (kicker's left is negative)")
    axes[0].set_ylabel("height, m")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=9,
               title="time after the strike", frameon=False)
    fig.suptitle("Where the keeper can get a hand, reading the true path, default spot")
    fig.tight_layout(rect=(0, 0.2, 1, 1))
    FIGURES.mkdir(parents=True, exist_ok=True)
    path = FIGURES / "keeper_reach.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def table(base, seeds: int) -> None:
    print("| spot | player | P(goal), most forgiving kick | saved | wall | crossing y, z (m) "
          "| keeper starts at y (m) |")
    print("|---|---|---|---|---|---|---|")
    for spot, xy in SPOTS.items():
        for pname in ("elite", "academy", "youth"):
            player = load_player(pname)
            s = player.for_scenario(free_kick_from(base, xy))
            ps, saved, wall, ends = [], [], [], []
            for seed in range(seeds):
                r = solve(s, "default", seed=seed, objective="forgiving", player=player)
                ps.append(r.robustness.p_goal)
                saved.append(r.robustness.shares["saved"])
                wall.append(r.robustness.shares["wall"])
                ends.append(r.flight.end_m[1:])
            y_k = K.setup(s, s.keeper).start_xyz_m[1]
            e = np.mean(ends, axis=0)
            print(f"| {spot} | {pname} | {100 * np.mean(ps):.1f} % | {100 * np.mean(saved):.1f} % "
                  f"| {100 * np.mean(wall):.1f} % | {e[0]:+.2f}, {e[1]:.2f} | {y_k:+.2f} |")
    print(f"(means over seeds 0-{seeds - 1}; P(goal) from 2,000 held-out copies each)")


def timing(s) -> None:
    player = load_player("academy")
    s = player.for_scenario(s)
    empty = s.replace(keeper=None)
    kick = solve(s, "default", seed=0).kick
    evaluate(s, kick, player.scatter, 2000, 0)  # warm
    with_k, without = [], []
    for _ in range(7):
        t0 = time.perf_counter()
        evaluate(s, kick, player.scatter, 2000, 0)
        with_k.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        evaluate(empty, kick, player.scatter, 2000, 0)
        without.append(time.perf_counter() - t0)
    print(f"P(goal), 2,000 copies: {min(with_k):.4f} s with the keeper, {min(without):.4f} s "
          "without (best of 7; target with him at most 0.1 s)")
    f_with, f_without = [], []
    for seed in range(5):
        f_with.append(solve(s, "default", seed=seed, objective="forgiving",
                            player=player).seconds)
        f_without.append(solve(empty, "default", seed=seed, objective="forgiving",
                               player=player).seconds)
    print(f"forgiving solve (academy, default spot), median of 5 seeds: "
          f"{np.median(f_with):.2f} s with the keeper, {np.median(f_without):.2f} s without "
          "(target with him at most 3 s)")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--no-table", action="store_true")
    args = parser.parse_args()
    base = load("default")
    print(f"wrote {draw_reach(base)}")
    timing(base)
    if not args.no_table:
        table(base, args.seeds)


if __name__ == "__main__":
    main()
