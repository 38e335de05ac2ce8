"""The bend, with better evidence (issue 18, item 10; docs/validation.md): what could
be read of Goff & Carre 2009, Goff et al. 2017 and Hong, Goff & Asai 2018, and of
the few related papers (assets/validation/lift_evidence.csv), set against the
shipped balls' lift and drag. Prints the `evidence`, `lift`, `drag`, `flown` and
`no-spin` lines of docs/validation.md and draws docs/figures/lift_evidence.png.
No flight is integrated: no launch with a measured end point could be read.

    python benchmarks/goff.py
    python benchmarks/goff.py --no-figures
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from physics import aero  # noqa: E402
from physics.ball import BallType, load_ball, shipped_balls  # noqa: E402
from physics.coaching import validation as V  # noqa: E402

FIGURES = Path(__file__).resolve().parent.parent / "docs" / "figures"
PAPERS = ("goff-carre-2009", "goff-2017", "hong-goff-asai-2018")  # the three of the issue
GOFF_CARRE_2009_CD = ("goff-carre-2009", "C_D of the no-spin 2D trajectory")


def mizota() -> tuple[float, float, float]:
    """Mizota et al. 2013 (Fig. 1 caption): S of their machine launches, and the low
    and high ends of the amplitude of the side-force coefficient they measured."""
    return (V.evidence_value("mizota-2013", "spin parameter"),
            V.evidence_value("mizota-2013", "amplitude of the side-force coefficient C_S (low"),
            V.evidence_value("mizota-2013", "amplitude of the side-force coefficient C_S (high"))


def balls() -> list[BallType]:
    return [load_ball(name) for name in shipped_balls()]


def no_spin_speed_at(ball: BallType, drag: float) -> float:
    """The speed at which the ball's no-spin C_D is `drag`, in Goff & Carre's air
    (rho 1.2 kg/m^3, D 0.2185 m, mu at 20 degC): the crisis is monotone, so bisect."""
    lo, hi = 1.0, 60.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if ball.drag_coefficient(aero.RE_PER_MPS_AT_FIT * mid, 0.0) > drag:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def print_evidence() -> None:
    rows = V.lift_evidence()
    for source in dict.fromkeys(e.source for e in rows):
        n = Counter(e.status for e in rows if e.source == source)
        tag = " (named in the issue)" if source in PAPERS else ""
        print(f"evidence {source:20s} read {n[V.READ]:2d}, not readable "
              f"{n[V.NOT_READABLE]:2d}{tag}")
    lift_points = [e for e in rows if e.source in PAPERS and "C_L" in e.quantity
                   and e.status == V.READ]
    print(f"evidence C_L points readable from the three papers: {len(lift_points)}")


def print_lift() -> None:
    s, lo, hi = mizota()
    for b in balls():
        cl = b.lift_coefficient(s)
        print(f"lift {b.name:13s} C_L({s:.2f}) = {cl:.3f}, {cl / hi:.2f} x the top of Mizota's "
              f"side-force amplitude ({lo:.2f}-{hi:.2f}); C_L RMS against Goff 2009/2017, "
              "Hong 2018: not computed (no C_L point readable)")


def print_drag() -> None:
    source, quantity = GOFF_CARRE_2009_CD
    cd = V.evidence_value(source, quantity)
    for b in balls():
        print(f"drag {b.name:13s} no-spin C_D = {cd:.2f} at {no_spin_speed_at(b, cd):5.2f} m/s "
              f"in Goff & Carre's air (their trajectory's speed: not readable)")


def print_flown() -> None:
    for source in PAPERS:
        print(f"flown {source}: nothing (no launch with a measured end point readable)")


def print_no_spin() -> None:
    lo = V.evidence_value("goff-hong-asai-2020", "lateral deflection of hard-kicked "
                          "non-spinning balls from small changes in texture (low")
    hi = V.evidence_value("goff-hong-asai-2020", "lateral deflection of hard-kicked "
                          "non-spinning balls from small changes in texture (high")
    lift_at_rest = max(b.lift_coefficient(0.0) for b in balls())
    print(f"no-spin lateral deflection: Goff, Hong & Asai {lo:.0%}-{hi:.0%} of the range "
          f"(simulated, texture); every shipped ball {lift_at_rest:.0%} (C_L(0) = 0: no "
          "knuckling in the model)")


def draw() -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    FIGURES.mkdir(parents=True, exist_ok=True)
    fig, (ax_l, ax_d) = plt.subplots(1, 2, figsize=(10.0, 4.0))

    spin = np.linspace(0.0, 0.6, 301)
    default, calibrated = load_ball("match-modern"), load_ball("mencke-2020")
    ax_l.plot(spin, aero.vectorised(default.lift_coefficient)(spin), color="#c62828", lw=1.8,
              label="match-modern (default) and the 6 named balls: 0.385 S^0.25")
    ax_l.plot(spin, aero.vectorised(calibrated.lift_coefficient)(spin), color="#1565c0",
              lw=1.8, label="mencke-2020 (calibrated): 0.677 S^0.25")
    ax_l.plot(spin, 2 * spin**2, "--", color="#777", lw=1.0, label="paper (Zohdi 2023): 2 S^2")
    s, lo, hi = mizota()
    ax_l.errorbar([s], [0.5 * (lo + hi)], yerr=[[0.5 * (hi - lo)]], fmt="s", color="k",
                  ms=5, capsize=4, label="Mizota 2013: side-force amplitude, S = 0.03")
    b_s = 0.11 * V.evidence_value("barber-carre-2010", "average spin") / V.evidence_value(
        "barber-carre-2010", "average launch speed")
    ax_l.axvline(b_s, color="#2e7d32", lw=1.0, ls=":",
                 label=f"Barber & Carre 2010: average free kick, S = {b_s:.2f} (no C_L)")
    ax_l.set_xlabel("spin parameter S = R omega / v")
    ax_l.set_ylabel("C_L")
    ax_l.set_ylim(0.0, 0.8)
    ax_l.set_title("Lift. Goff 2009, Goff 2017, Hong 2018: no C_L point readable", fontsize=8)
    ax_l.legend(fontsize=6.5, loc="upper left")

    speed = np.linspace(5.0, 35.0, 301)
    others = iter(["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#17becf"])
    for b in balls():
        if b.name == "mencke-2020":  # match-modern's crisis: drawn as match-modern
            continue
        cd = [b.drag_coefficient(aero.RE_PER_MPS_AT_FIT * v, 0.0) for v in speed]
        color, lw = ("#c62828", 1.8) if b.name == "match-modern" else (next(others), 0.9)
        ax_d.plot(speed, cd, label=b.name, color=color, lw=lw)
    cd_goff = V.evidence_value(*GOFF_CARRE_2009_CD)
    ax_d.axhline(cd_goff, color="k", lw=1.0, ls="--",
                 label="Goff & Carre 2009, no-spin trajectory of their Fig. 12 (speed unknown)")
    ax_d.set_xlabel("speed (m/s), in Goff & Carre's air (rho 1.2 kg/m^3)")
    ax_d.set_ylabel("C_D without spin")
    ax_d.set_title("Drag. The one readable value has no speed", fontsize=8)
    ax_d.legend(fontsize=6.5)

    fig.tight_layout()
    out = FIGURES / "lift_evidence.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-figures", action="store_true")
    args = parser.parse_args()
    print_evidence()
    print_lift()
    print_drag()
    print_flown()
    print_no_spin()
    if not args.no_figures:
        print(f"wrote {draw()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
