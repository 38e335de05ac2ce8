"""The twin against 1,003 real direct free kicks (La Liga 2004/05-2015/16,
StatsBomb open data): fits the population model (physics/realism/) by maximum
likelihood, cross-validates it by season, and prints every figure of
docs/realism.md; with --write, stores the league fit and the league profiles.

    python benchmarks/realism.py [--copies 200] [--write] [--figure]

Steps (each printed):
1. the freeze frames: wall distance, players, keeper depth;
2. the candidate kicks of every grid spot (solved once);
3. the grid of fitted terms flown and judged; the fit on all shots, with
   profile-likelihood intervals;
4. leave-one-season-out: every shot predicted by a fit that never saw its season,
   the per-band counts against 95 % predictive intervals, the on-target save
   share, P(goal) by decile, Brier score and log loss against a location-only
   logistic model fitted on the same folds;
5. the one specialist (Messi, 211 shots) calibrated from his outcomes alone; the
   shipped profiles re-anchored on the league taker;
6. the most forgiving kick of three profiles, on the default scenario and on the
   league set piece from 22 m central;
7. a league taker's P(goal) from five spots, read from the shipped fit.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from physics import keeper as K
from physics.keeper import Keeper
from physics.player import load_player
from physics.realism import baseline as B
from physics.realism import fit as F
from physics.realism import freeze
from physics.realism import population as P
from physics.realism.data import CLASSES, GOAL, SAVED, league_shots
from physics.scenario import load

ROOT = Path(__file__).resolve().parent.parent
FIT_JSON = ROOT / "assets" / "realism" / "league_fit.json"
KEEPER_JSON = ROOT / "assets" / "keepers" / "league.json"
PLAYERS = ROOT / "assets" / "players"
FIGURE = ROOT / "docs" / "figures" / "realism_calibration.png"
BANDS = ((17.0, 22.0), (22.0, 27.0), (27.0, 32.0))
# The wall's jump: top-league players' countermovement jump is 40-42 cm (Czech
# first league, n = 135); a wall jumps at the strike, arms often down, so a little
# less: an estimate.
WALL_JUMP_M = 0.35
DRAWS = 20_000
# Relative to the league taker's scatter (estimates: no data on academy or youth
# free kicks; docs/realism.md).
ACADEMY_VS_LEAGUE = 1.3
YOUTH_VS_LEAGUE = 1.8
# The fitted grid. The keeper's onset, gain and travel reach lower and further
# than the first fit's grid because that fit stopped at its edges (slow, low gain,
# short travel); gains of 8-16 per second were never near the maximum.
AXES = F.Axes(scale=(0.8, 1.0, 1.25, 1.5, 1.8), wall_reach_m=(0.0, 0.15, 0.3),
              reaction_s=(0.2, 0.3, 0.4, 0.5), gain_per_s=(1.0, 2.0, 4.0),
              lag_s=(0.0, 0.1, 0.2), max_dive_m=(1.5, 2.0, 2.75, 3.5))


def wilson(k: int, n: int) -> tuple[float, float]:
    from physics.chance import wilson_interval

    return wilson_interval(k, n) if n else (math.nan, math.nan)


def predictive(p: np.ndarray, rng: np.random.Generator, draws: int = DRAWS) -> np.ndarray:
    """(draws, 5) class counts of the shots drawn from their probabilities."""
    cum = np.cumsum(p, axis=1)
    out = np.zeros((draws, P.N_CLASSES), dtype=np.int64)
    for start in range(0, draws, 2000):
        u = rng.random((min(2000, draws - start), len(p), 1))
        cls = (u > cum[None, :, :]).sum(axis=2)
        cls = np.minimum(cls, P.N_CLASSES - 1)
        for c in range(P.N_CLASSES):
            out[start:start + len(u), c] = (cls == c).sum(axis=1)
    return out


def league_profile(best: dict) -> dict:
    elite = K.load_profile("elite")
    data = elite.to_json()
    data.update(
        name="league",
        description=(
            "A La Liga goalkeeper, fitted to 1,003 real free kicks (StatsBomb open data; "
            "docs/realism.md): he steers by the ball's current heading (Dessing & Craig, PLoS "
            f"ONE 2010), moving {best['reaction_s']:.2f} s after the strike with the ball in "
            f"view, with a steering gain of {best['gain_per_s']:g} /s, a {best['lag_s']:.2f} s "
            f"lag and at most {best['max_dive_m']:g} m of travel, steps and dive (the four "
            "fitted, intervals in docs/realism.md). His body is the elite profile's: 1.88 m, "
            "3.9 m/s dive, 0.95 m of arm (sources in docs/keeper.md); 0.08 s later when the "
            "wall hides the ball (Valkanidis et al. 2020)."),
        reaction_s=best["reaction_s"], gain_per_s=best["gain_per_s"], lag_s=best["lag_s"],
        max_dive_m=best["max_dive_m"], reads_curve=0.0)
    return data


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--copies", type=int, default=200, help="per candidate, spot and scale")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--write", action="store_true", help="store the fit and the profiles")
    ap.add_argument("--figure", action="store_true", help="draw " + str(FIGURE))
    ap.add_argument("--quick", action="store_true",
                    help="a smoke run: four spots, a few grid points (writes nothing)")
    args = ap.parse_args()
    t_all = time.perf_counter()
    shots = league_shots()
    rng = np.random.default_rng(args.seed)

    # 1. Freeze frames.
    fz = freeze.summary(freeze.read_setups())
    print("1. freeze frames:", json.dumps(fz))
    wall = P.LeagueWall(distance_m=round(fz["wall_nearest_m"]["median"], 2), jump_m=WALL_JUMP_M,
                        players_central=int(fz["wall_players"]["central_median"]),
                        players_angled=int(fz["wall_players"]["angled_median"]),
                        players_wide=3,
                        spacing_m=round(fz["wall_spacing_m"]["median"], 2),
                        outside_post_m=round(fz["wall_outside_post_m"]["median"], 2))
    depth = round(fz["keeper_depth_m"]["median"], 2)
    print(f"   league wall {wall}, keeper {depth} m off his line")

    # 2. Candidates.
    t0 = time.perf_counter()
    body = K.load_profile("elite")
    spots = ({"distances_m": (20.0, 28.0), "across_m": (0.0, 10.0)} if args.quick else {})
    grid = P.build_grid(load("default"), wall, Keeper(body, depth_m=depth), seed=args.seed,
                        **spots)
    print(f"2. {grid.n_spots} spots x {len(P.KICK_TYPES)} candidates solved in "
          f"{time.perf_counter() - t0:.0f} s")

    # 3. The table and the fit on all shots.
    t0 = time.perf_counter()
    axes = AXES
    if args.quick:
        args.write = False
        axes = F.Axes(scale=(1.0, 1.5), wall_reach_m=(0.0, 0.3), reaction_s=(0.2, 0.3),
                      gain_per_s=(4.0,), lag_s=(0.1,),
                      max_dive_m=(2.75,), choice_spread=(0.02, math.inf))
    table = F.build_table(grid, body, axes, args.copies, args.seed)
    mixed = table.mixed()
    judged = len(axes.scale) * len(axes.wall_reach_m) * int(
        np.prod([len(getattr(axes, n)) for n in axes.keeper_names()]))
    print(f"3. {table.flights:,} flights and {judged} keeper judgements in "
          f"{time.perf_counter() - t0:.0f} s")
    w, idx = P.interpolation(grid, shots.distance_m, shots.lateral_m)
    full = F.fit(mixed, axes, w, idx, shots)
    print("   fit on all shots:", json.dumps(full.to_json()))

    # 4. Leave one season out.
    seasons = sorted(set(shots.season))
    p_cv = np.zeros((len(shots), P.N_CLASSES))
    p_base = np.zeros(len(shots))
    season = np.array(shots.season)
    folds = []
    for s in seasons:
        test = season == s
        train = shots.subset(~test)
        wt, it = P.interpolation(grid, train.distance_m, train.lateral_m)
        f = F.fit(mixed, axes, wt, it, train)
        p_cv[test] = F.predicted(mixed, f.index, w[test], idx[test])
        p_base[test] = B.predict(B.fit(train), shots.subset(test))
        folds.append({"season": s, "shots": int(test.sum()), "best": f.to_json()["best"]})
    print("4. folds:", json.dumps(folds))
    rows = []
    all_inside = True
    for lo, hi in (*BANDS, (0.0, 100.0)):
        m = (shots.distance_m >= lo) & (shots.distance_m < hi)
        obs = np.bincount(shots.outcome[m], minlength=P.N_CLASSES)
        sims = predictive(p_cv[m], rng)
        lo_c = np.percentile(sims, 2.5, axis=0)
        hi_c = np.percentile(sims, 97.5, axis=0)
        inside = (obs >= lo_c) & (obs <= hi_c)
        if hi < 100:
            all_inside &= bool(inside[:4].all())
        rows.append((lo, hi, int(m.sum()), obs, p_cv[m].sum(axis=0), lo_c, hi_c, inside))
    label = "| band | shots | " + " | ".join(CLASSES) + " |"
    print(label)
    for lo, hi, n, obs, mean, lo_c, hi_c, inside in rows:
        name = "all" if hi >= 100 else f"{lo:g}-{hi:g} m"
        cells = [f"{obs[c]} ({100 * obs[c] / n:.1f} %) vs {mean[c]:.0f} [{lo_c[c]:.0f}-"
                 f"{hi_c[c]:.0f}]{'' if inside[c] else ' OUT'}" for c in range(P.N_CLASSES)]
        print(f"| {name} | {n} | " + " | ".join(cells) + " |")
    print(f"   every band's goal, saved, blocked and off-target counts inside: {all_inside}")
    on_obs = int(np.sum(np.isin(shots.outcome, (GOAL, SAVED))))
    save_obs = int(np.sum(shots.outcome == SAVED))
    share_model = p_cv[:, SAVED].sum() / (p_cv[:, SAVED].sum() + p_cv[:, GOAL].sum())
    sims = predictive(p_cv, rng, 5000)
    shares = sims[:, SAVED] / np.maximum(sims[:, SAVED] + sims[:, GOAL], 1)
    print(f"   on-target save share: real {save_obs}/{on_obs} = {100 * save_obs / on_obs:.1f} %, "
          f"model {100 * share_model:.1f} % (95 % {100 * np.percentile(shares, 2.5):.1f}-"
          f"{100 * np.percentile(shares, 97.5):.1f})")
    brier_m, brier_b = B.brier(p_cv[:, GOAL], shots), B.brier(p_base, shots)
    ll_m, ll_b = B.log_loss(p_cv[:, GOAL], shots), B.log_loss(p_base, shots)
    base_rate = float(np.mean(shots.outcome == GOAL))
    brier_0 = B.brier(np.full(len(shots), base_rate), shots)
    print(f"   Brier: physics {brier_m:.5f}, location-only logistic {brier_b:.5f}, constant "
          f"{brier_0:.5f}; log loss: physics {ll_m:.4f}, logistic {ll_b:.4f}")
    order = np.argsort(p_cv[:, GOAL])
    deciles = []
    for part in np.array_split(order, 10):
        k = int(np.sum(shots.outcome[part] == GOAL))
        lo_w, hi_w = wilson(k, len(part))
        deciles.append((float(p_cv[part, GOAL].mean()), k / len(part), lo_w, hi_w, len(part)))
    print("   P(goal) by decile (predicted, observed [95 %]):",
          "; ".join(f"{100 * a:.1f} vs {100 * b:.1f} [{100 * c:.0f}-{100 * d:.0f}]"
                    for a, b, c, d, _ in deciles))
    for lo, hi, *_ in rows[:3]:
        m = (shots.distance_m >= lo) & (shots.distance_m < hi)
        print(f"   {lo:g}-{hi:g} m Brier physics {B.brier(p_cv[m, GOAL], shots.subset(m)):.5f} "
              f"logistic {B.brier(p_base[m], shots.subset(m)):.5f}")

    # 5. The specialist, and the profiles.
    messi = shots.subset(np.array([t == "Lionel Andrés Messi Cuccittini" or t.startswith("Lionel")
                                   for t in shots.taker]))
    best = full.best
    league_spot = mixed[full.index]
    fit_json = {
        "source": "StatsBomb open data, La Liga 2004/05-2015/16 (assets/realism/README.md)",
        "made_by": "python benchmarks/realism.py --write",
        "copies": args.copies, "seed": args.seed,
        "base_scatter": dict(zip(("speed_mps", "launch_deg", "azimuth_deg", "spin_rpm",
                                  "tilt_deg"), P.BASE_SCATTER.as_tuple(), strict=True)),
        "wall": {"distance_m": wall.distance_m, "jump_m": wall.jump_m,
                 "players_central": wall.players_central,
                 "players_angled": wall.players_angled, "players_wide": wall.players_wide,
                 "spacing_m": wall.spacing_m, "outside_post_m": wall.outside_post_m,
                 "reach_m": best["wall_reach_m"]},
        "keeper_depth_m": depth,
        "fit": full.to_json(),
        "cross_validation": {"brier": brier_m, "brier_logistic": brier_b,
                             "log_loss": ll_m, "log_loss_logistic": ll_b,
                             "bands_inside": all_inside},
        "grid": {"distances_m": list(grid.distances_m), "across_m": list(grid.across_m),
                 "kinds": [k.name for k in P.KICK_TYPES],
                 "candidates": np.round(grid.candidates, 9).tolist()},
        "spot_probs": np.round(league_spot, 5).tolist(),
    }
    if args.write:
        FIT_JSON.write_text(json.dumps(fit_json) + "\n", encoding="utf-8")
        KEEPER_JSON.write_text(json.dumps(league_profile(best), indent=2) + "\n",
                               encoding="utf-8")
        from physics.realism import league

        league.load_fit.cache_clear()
        write_players(best)
    from physics.realism import calibrate, league

    if len(messi) and FIT_JSON.exists() and not args.quick:
        league.load_fit.cache_clear()
        cal = calibrate.calibrate(messi, "elite", n=args.copies, seed=args.seed)
        print("5. the specialist:", json.dumps(cal.summary()))
        if args.write:
            write_players(best, cal.fit.best)
    print(f"   league taker scores {100 * np.sum(shots.outcome == GOAL) / len(shots):.1f} % "
          f"in the data; the model from the same spots {100 * p_cv[:, GOAL].mean():.1f} %")

    if FIT_JSON.exists() and not args.quick:
        forgiving_kicks()
        league_table()
    if args.figure:
        draw(deciles)
    print(f"done in {time.perf_counter() - t_all:.0f} s")


def forgiving_kicks() -> None:
    """6. The most forgiving kick of three profiles, seed 0, on the default scenario
    and on the league set piece from 22 m central (the wall the atlas uses)."""
    from physics.realism.league import set_piece
    from physics.solvers import solve

    base = load("default")
    for where, s in (("default scenario", base),
                     ("league set piece 22 m central", set_piece(base, (22.0, 0.0)))):
        for name in ("elite", "league", "academy"):
            pl = load_player(name)
            r = solve(pl.for_scenario(s), "default", seed=0, objective="forgiving", player=pl)
            print(f"6. {name} forgiving kick, {where} ({s.keeper.profile.name} keeper): "
                  f"P(goal) {100 * r.robustness.p_goal:.1f} % "
                  f"[{100 * r.robustness.ci95[0]:.1f}-{100 * r.robustness.ci95[1]:.1f}], "
                  f"shares {json.dumps({k: round(v, 3) for k, v in r.robustness.shares.items()})}")


def league_table() -> None:
    """7. A league taker's P(goal) from a few spots (physics.realism.league's table,
    read from the shipped fit: what the app's card and the atlas's league column say)."""
    from physics.realism.league import league_probs, load_fit

    load_fit.cache_clear()
    spots = ((17.0, 0.0), (22.0, 0.0), (22.0, 8.0), (27.0, 0.0), (32.0, 0.0))
    p = league_probs(np.array([x for x, _ in spots]), np.array([y for _, y in spots]))
    for (x, y), row in zip(spots, p, strict=True):
        shares = ", ".join(f"{c} {100 * v:.1f} %" for c, v in zip(CLASSES, row, strict=True))
        print(f"7. league taker from {x:g} m out, {y:g} m across: {shares}")


def write_players(best: dict, specialist: dict | None = None) -> None:
    """assets/players/league.json from the fit; the shipped players stated
    relative to it (elite from the specialist's own fit once it is known)."""
    from physics.realism.league import scaled

    def scatter(scale: float) -> dict:
        return dict(zip(("speed_mps", "launch_deg", "azimuth_deg", "spin_rpm", "tilt_deg"),
                        (round(v, 3) for v in scaled(scale).as_tuple()), strict=True))

    league_scale = best["scale"]
    spread = best["choice_spread"] if math.isfinite(best["choice_spread"]) else "inf"
    league = {
        "name": "league",
        "description": (
            "The La Liga free-kick taker, fitted to 1,003 real free kicks (StatsBomb open data, "
            f"docs/realism.md): scatter {league_scale:g} x the base spread, chooses among the "
            "candidate kicks with a spread of " + str(spread) + ". Limits: struck free kicks "
            "leave the foot at about 25-32 m/s (Asai et al., Sports Eng. 10, 2007), curling "
            "ones at up to about 1,010 rpm (Barber & Carre 2010): 15-32 m/s, 0-1,100 rpm."),
        "limits": {"min_speed_mps": 15.0, "max_speed_mps": 32.0, "spin_rpm": [0.0, 1100.0]},
        "scatter": scatter(league_scale),
        "choice_spread": spread,
    }
    (PLAYERS / "league.json").write_text(json.dumps(league, indent=2) + "\n", encoding="utf-8")
    for name, factor, words in (
            ("academy", ACADEMY_VS_LEAGUE, "an estimate: no data on academy free kicks"),
            ("youth", YOUTH_VS_LEAGUE, "an estimate: no data on youth free kicks")):
        path = PLAYERS / f"{name}.json"
        data = json.loads(path.read_text(encoding="utf-8"))
        data["scatter"] = scatter(league_scale * factor)
        head = data["description"].split(" Scatter:")[0]
        data["description"] = (f"{head} Scatter: {factor:g} times the league taker's "
                               f"(docs/realism.md; {words}).")
        path.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    if specialist is not None:
        path = PLAYERS / "elite.json"
        data = json.loads(path.read_text(encoding="utf-8"))
        data["scatter"] = scatter(specialist["scale"])
        head = data["description"].split(" Scatter:")[0]
        ratio = specialist["scale"] / league_scale
        data["description"] = (
            f"{head} Scatter: the one specialist in the data (Messi, 211 La Liga free kicks, "
            f"StatsBomb open data) fitted from his outcomes alone: {specialist['scale']:g} x "
            f"the base spread, {ratio:.2f} times the league taker's (docs/realism.md).")
        sp = specialist["choice_spread"]
        data["choice_spread"] = sp if math.isfinite(sp) else "inf"
        path.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")


def draw(deciles) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.5, 4.5), dpi=120)
    pred = [100 * d[0] for d in deciles]
    obs = [100 * d[1] for d in deciles]
    err = [[100 * (d[1] - d[2]) for d in deciles], [100 * (d[3] - d[1]) for d in deciles]]
    ax.errorbar(pred, obs, yerr=err, fmt="o", color="#c0392b", capsize=3,
                label="shots by decile (95 % Wilson)")
    top = max(max(pred), max(obs)) * 1.3 + 1
    ax.plot([0, top], [0, top], color="#555", lw=1, ls="--", label="perfect calibration")
    ax.set_xlabel("predicted P(goal), % (by season, out of fold)")
    ax.set_ylabel("observed goals, %")
    ax.set_title("Calibration: 1,003 La Liga free kicks\n(data: StatsBomb open data)",
                 fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE)


if __name__ == "__main__":
    main()
