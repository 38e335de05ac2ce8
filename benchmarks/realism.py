"""The twin against 1,003 real direct free kicks (La Liga 2004/05-2015/16,
StatsBomb open data): fits the population model (physics/realism/) by maximum
likelihood, cross-validates it by season, and prints every figure of
docs/realism.md; with --write, stores the league fit and the league profiles.

    python benchmarks/realism.py [--copies 1000] [--write] [--figure]

Steps (each printed):
1. the freeze frames: wall distance, players, keeper depth;
2. the candidate kicks of every grid spot (solved once);
3. the grid flown under the proposal scatter, once per wall reach; the fit on
   all shots (outcomes and end points), with bootstrap intervals;
4. leave-one-season-out: every shot predicted by a fit that never saw its
   season (every term, the keeper's grid point, the wall's reach and the
   intentions chosen inside the fold); the five-outcome log-likelihood against
   constant shares and a location-only multinomial logistic; the per-band counts
   against 95 % predictive intervals that include parameter uncertainty
   (bootstrap refits inside each fold); Brier score and AUC of P(goal) against
   the location-only logistic; the end points' shares by side and height;
5. the one specialist (Messi, 211 shots) calibrated from his outcomes alone; the
   shipped profiles;
6. the most forgiving kick of three profiles, on the default scenario (the
   league set piece from 22 m central) and on the old four-man wall;
7. a league taker's P(goal) from five spots, read from the shipped fit.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from physics.keeper import Keeper, load_profile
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
# Bootstrap refits inside each fold (parameter uncertainty of the predictions),
# and on all shots (the terms' intervals).
FOLD_REPLICATES = 4
ALL_REPLICATES = 20
# Relative to the league taker's scatter (estimates: no data on academy or youth
# free kicks; docs/realism.md).
ACADEMY_VS_LEAGUE = 1.3
YOUTH_VS_LEAGUE = 1.8
# The league wall's players from wide (one wide freeze frame): the coaching rule's 3.
WIDE_PLAYERS = 3
# The body the keeper's fitted terms go on: the league profile's (reads_curve 0,
# the pure current-heading strategy); the same body ships in assets/keepers/league.json.
BODY = "league"


def wilson(k: int, n: int) -> tuple[float, float]:
    from physics.chance import wilson_interval

    return wilson_interval(k, n) if n else (math.nan, math.nan)


def predictive(reps: np.ndarray, rng: np.random.Generator, draws: int = DRAWS) -> np.ndarray:
    """(draws, 5) class counts of the shots drawn from their probabilities, each
    draw from one of the replicate fits (reps: (R, n, 5)), chosen at random: the
    predictive distribution with the parameters' uncertainty in it."""
    cum = np.cumsum(reps, axis=2)
    out = np.zeros((draws, P.N_CLASSES), dtype=np.int64)
    for start in range(0, draws, 1000):
        m = min(1000, draws - start)
        r = rng.integers(0, len(reps), m)
        u = rng.random((m, reps.shape[1], 1))
        cls = np.minimum((u > cum[r]).sum(axis=2), P.N_CLASSES - 1)
        for c in range(P.N_CLASSES):
            out[start:start + m, c] = (cls == c).sum(axis=1)
    return out


def auc(p: np.ndarray, y: np.ndarray) -> float:
    """The area under the ROC curve (rank statistic, ties halved)."""
    from scipy.stats import rankdata

    r = rankdata(p)
    pos = y.astype(bool)
    n1, n0 = pos.sum(), (~pos).sum()
    return float((r[pos].sum() - n1 * (n1 + 1) / 2) / (n1 * n0))


def league_profile(fit: F.Fit) -> dict:
    body = load_profile(BODY)
    k, t = fit.point.keeper, fit.terms
    data = body.to_json()
    data.update(
        name="league",
        description=(
            "A La Liga goalkeeper, fitted to 1,003 real free kicks and where they crossed the "
            "line (StatsBomb open data; docs/realism.md): he steers by the ball's current "
            f"heading (Dessing & Craig, PLoS ONE 2010), moving {k.reaction_s:.2f} s after the "
            f"strike with the ball in view, with a steering gain of {k.gain_per_s:g} /s, a "
            f"{k.lag_s:.2f} s lag (held) and at most {k.max_dive_m:g} m of travel, steps and "
            f"dive; his save is a probability of his margin, P = (1 - {t.fumble:.3f}) "
            f"Phi(margin / {t.save_sigma_m:.2f} m). His body: 1.88 m, 3.9 m/s dive, 0.95 m of "
            "arm (sources in docs/keeper.md); 0.08 s later when the wall hides the ball "
            "(Valkanidis et al. 2020)."),
        reaction_s=k.reaction_s, gain_per_s=k.gain_per_s, lag_s=k.lag_s,
        max_dive_m=k.max_dive_m, reads_curve=0.0,
        save_sigma_m=round(t.save_sigma_m, 4), fumble=round(t.fumble, 4))
    return data


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--copies", type=int, default=1000, help="per candidate and spot")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--write", action="store_true", help="store the fit and the profiles")
    ap.add_argument("--figure", action="store_true", help="draw " + str(FIGURE))
    ap.add_argument("--quick", action="store_true",
                    help="a smoke run: four spots, a small grid (writes nothing)")
    ap.add_argument("--profiles-only", action="store_true",
                    help="steps 5-7 alone, on the shipped fit (with --write: the elite profile)")
    args = ap.parse_args()
    if args.profiles_only:
        profiles_only(args)
        return
    t_all = time.perf_counter()
    shots = league_shots()
    rng = np.random.default_rng(args.seed)

    # 1. Freeze frames.
    fz = freeze.summary(freeze.read_setups())
    print("1. freeze frames:", json.dumps(fz))
    wall = P.LeagueWall(distance_m=round(fz["wall_nearest_m"]["median"], 2), jump_m=WALL_JUMP_M,
                        players_central=int(fz["wall_players"]["central_median"]),
                        players_angled=int(fz["wall_players"]["angled_median"]),
                        players_wide=WIDE_PLAYERS,
                        spacing_m=round(fz["wall_spacing_m"]["median"], 2),
                        outside_post_m=round(fz["wall_outside_post_m"]["median"], 2))
    depth = round(fz["keeper_depth_m"]["median"], 2)
    print(f"   league wall {wall}, keeper {depth} m off his line")

    # 2. Candidates.
    t0 = time.perf_counter()
    body = load_profile(BODY)
    spots = ({"distances_m": (20.0, 28.0), "across_m": (0.0, 10.0)} if args.quick else {})
    grid = P.build_grid(load("four-man"), wall, Keeper(body, depth_m=depth), seed=args.seed,
                        **spots)
    print(f"2. {grid.n_spots} spots x {len(P.KICK_TYPES)} candidates solved in "
          f"{time.perf_counter() - t0:.0f} s")

    # 3. Fly, and fit on all shots.
    t0 = time.perf_counter()
    kgrid = F.KEEPER_GRID
    if args.quick:
        args.write = False
        kgrid = F.KeeperGrid(reaction_s=(0.3,), gain_per_s=(2.0, 4.0), wall_reach_m=(0.0,))
    model = F.Model.fly(grid, body, args.copies, args.seed, kgrid)
    flights = sum(f.fine.size for f in model.flown.values())
    print(f"3. {flights:,} flights in {time.perf_counter() - t0:.0f} s")
    t0 = time.perf_counter()
    data = F.Data.of(grid, shots)
    full = F.fit(model, data)
    print(f"   fit on all shots in {time.perf_counter() - t0:.0f} s:", json.dumps(full.to_json()))
    boots = F.bootstrap(model, data, full, 3 if args.quick else ALL_REPLICATES, args.seed)
    intervals = {}
    for name in F.Terms.NAMES:
        v = [getattr(b.terms, name) for b in boots]
        intervals[name] = (float(np.percentile(v, 2.5)), float(np.percentile(v, 97.5)))
    for name in ("reaction_s", "gain_per_s"):
        v = [getattr(b.point.keeper, name) for b in boots]
        intervals[name] = (float(min(v)), float(max(v)))
    v = [b.point.wall_reach_m for b in boots]
    intervals["wall_reach_m"] = (float(min(v)), float(max(v)))
    print("   bootstrap (95 % of", len(boots), "refits):", json.dumps(intervals))
    # Monte Carlo noise: the grid flown again with other draws, the same point refitted.
    noise = []
    for extra in (1, 2) if not args.quick else ():
        other = F.Model(grid, {full.point.wall_reach_m: P.fly_grid(
            grid, P.PROPOSAL, args.copies, args.seed + 100 * extra,
            reach_m=full.point.wall_reach_m)}, body, [full.point])
        again = F.fit(other, data, start=full, max_evaluations=150)
        noise.append({"seed": args.seed + 100 * extra, "log_likelihood": again.log_likelihood,
                      "terms": again.terms.to_json()})
    print("   other draws at the fitted point:", json.dumps(noise))

    # 4. Leave one season out.
    seasons = sorted(set(shots.season))
    season = np.array(shots.season)
    reps = np.zeros((FOLD_REPLICATES + 1, len(shots), P.N_CLASSES))
    p_fine = np.zeros((len(shots), P.N_FINE))
    p_base = np.zeros(len(shots))
    p_mnl = np.zeros((len(shots), P.N_CLASSES))
    p_const = np.zeros((len(shots), P.N_CLASSES))
    folds = []
    t0 = time.perf_counter()
    for s in seasons:
        test = season == s
        train = data.subset(~test)
        held = data.subset(test)
        f = F.fit(model, train, start=full, max_evaluations=60)
        p_fine[test] = f.predict(model, held)
        reps[0, test] = P.fold(p_fine[test])
        fold_boots = F.bootstrap(model, train, f, FOLD_REPLICATES if not args.quick else 1,
                                 args.seed + 1, max_evaluations=50)
        for r, b in enumerate(fold_boots, start=1):
            reps[r, test] = P.fold(b.predict(model, held))
        if args.quick:
            reps[2:, test] = reps[1, test]
        p_base[test] = B.predict(B.fit(train.shots), held.shots)
        p_mnl[test] = B.predict_multinomial(B.fit_multinomial(train.shots), held.shots)
        p_const[test] = np.bincount(train.shots.outcome, minlength=P.N_CLASSES) / len(train.shots)
        folds.append({"season": s, "shots": int(test.sum()), "terms": f.terms.to_json(),
                      "keeper": [f.point.keeper.reaction_s, f.point.keeper.gain_per_s],
                      "wall_reach_m": f.point.wall_reach_m})
    print(f"4. folds ({time.perf_counter() - t0:.0f} s):", json.dumps(folds))
    p_cv = reps[0]
    rows_n = np.arange(len(shots))
    ll5 = {"physics": float(np.sum(np.log(p_cv[rows_n, shots.outcome]))),
           "multinomial logistic": float(np.sum(np.log(p_mnl[rows_n, shots.outcome]))),
           "constant shares": float(np.sum(np.log(p_const[rows_n, shots.outcome])))}
    print("   five-outcome log-likelihood, out of fold:", json.dumps(ll5))
    rows = []
    all_inside = True
    for lo, hi in (*BANDS, (0.0, 100.0)):
        m = (shots.distance_m >= lo) & (shots.distance_m < hi)
        obs = np.bincount(shots.outcome[m], minlength=P.N_CLASSES)
        sims = predictive(reps[:, m], rng)
        lo_c = np.percentile(sims, 2.5, axis=0)
        hi_c = np.percentile(sims, 97.5, axis=0)
        inside = (obs >= lo_c) & (obs <= hi_c)
        if hi < 100:
            all_inside &= bool(inside.all())
        rows.append((lo, hi, int(m.sum()), obs, p_cv[m].sum(axis=0), lo_c, hi_c, inside))
    print("| band | shots | " + " | ".join(CLASSES) + " |")
    for lo, hi, n, obs, mean, lo_c, hi_c, inside in rows:
        name = "all" if hi >= 100 else f"{lo:g}-{hi:g} m"
        cells = [f"{obs[c]} vs {mean[c]:.0f} [{lo_c[c]:.0f}-{hi_c[c]:.0f}]"
                 f"{'' if inside[c] else ' **out**'}" for c in range(P.N_CLASSES)]
        print(f"| {name} | {n} | " + " | ".join(cells) + " |")
    print(f"   every band's five counts inside: {all_inside}")
    on_obs = int(np.sum(np.isin(shots.outcome, (GOAL, SAVED))))
    save_obs = int(np.sum(shots.outcome == SAVED))
    share_model = p_cv[:, SAVED].sum() / (p_cv[:, SAVED].sum() + p_cv[:, GOAL].sum())
    print(f"   on-target save share: real {save_obs}/{on_obs} = {100 * save_obs / on_obs:.1f} %, "
          f"model {100 * share_model:.1f} %")
    y = (shots.outcome == GOAL).astype(np.float64)
    brier_m, brier_b = B.brier(p_cv[:, GOAL], shots), B.brier(p_base, shots)
    brier_0 = B.brier(np.full(len(shots), y.mean()), shots)
    print(f"   Brier: physics {brier_m:.5f}, location-only logistic {brier_b:.5f}, constant "
          f"{brier_0:.5f}; AUC: physics {auc(p_cv[:, GOAL], y):.3f}, logistic "
          f"{auc(p_base, y):.3f}")
    end_point_shares(data, p_fine)
    order = np.argsort(p_cv[:, GOAL])
    deciles = []
    for part in np.array_split(order, 10):
        k = int(np.sum(shots.outcome[part] == GOAL))
        lo_w, hi_w = wilson(k, len(part))
        deciles.append((float(p_cv[part, GOAL].mean()), k / len(part), lo_w, hi_w, len(part)))
    print("   P(goal) by decile (predicted, observed [95 %]):",
          "; ".join(f"{100 * a:.1f} vs {100 * b:.1f} [{100 * c:.0f}-{100 * d:.0f}]"
                    for a, b, c, d, _ in deciles))

    # 5. The tables the product reads, the specialist, and the profiles.
    league_scatter = full.terms.scatter()
    table = P.fly_grid(grid, league_scatter, args.copies, args.seed + 7,
                       reach_m=full.point.wall_reach_m)
    keeper = model.keeper(full.point, full.terms)
    spot_fine = P.fine_probs(table, P.margins(grid, table, keeper), keeper)
    league_spot = P.fold(P.mix(spot_fine, full.choice, model.zones))
    fit_json = {
        "source": "StatsBomb open data, La Liga 2004/05-2015/16 (assets/realism/README.md)",
        "made_by": "python benchmarks/realism.py --write",
        "copies": args.copies, "seed": args.seed,
        "scatter": {k: round(v, 5) for k, v in (
            ("speed_mps", league_scatter.speed_mps), ("launch_deg", league_scatter.launch_deg),
            ("azimuth_deg", league_scatter.azimuth_deg), ("spin_rpm", league_scatter.spin_rpm),
            ("tilt_deg", league_scatter.tilt_deg),
            ("spin_fraction", league_scatter.spin_fraction))},
        "wall": {"distance_m": wall.distance_m, "jump_m": wall.jump_m,
                 "players_central": wall.players_central,
                 "players_angled": wall.players_angled, "players_wide": wall.players_wide,
                 "spacing_m": wall.spacing_m, "outside_post_m": wall.outside_post_m,
                 "reach_m": full.point.wall_reach_m},
        "keeper_depth_m": depth,
        "fit": full.to_json(),
        "bootstrap_ci95": intervals,
        "zones": list(P.ZONES),
        "choice": np.round(full.choice, 5).tolist(),
        "cross_validation": {"log_likelihood_5": ll5, "brier": brier_m,
                             "brier_logistic": brier_b, "bands_inside": all_inside},
        "grid": {"distances_m": list(grid.distances_m), "across_m": list(grid.across_m),
                 "kinds": [k.name for k in P.KICK_TYPES],
                 "candidates": np.round(grid.candidates, 9).tolist()},
        "spot_probs": np.round(league_spot, 5).tolist(),
    }
    messi = shots.subset(np.array([t.startswith("Lionel") for t in shots.taker]))
    if args.write:
        FIT_JSON.write_text(json.dumps(fit_json) + "\n", encoding="utf-8")
        KEEPER_JSON.write_text(json.dumps(league_profile(full), indent=2) + "\n",
                               encoding="utf-8")
        from physics.realism import league

        league.load_fit.cache_clear()
        write_players(league_scatter)
        write_default_scenario()
    from physics.realism import calibrate, league

    if len(messi) and FIT_JSON.exists() and not args.quick:
        league.load_fit.cache_clear()
        cal = calibrate.calibrate(messi, "elite", n=args.copies, seed=args.seed)
        print("5. the specialist:", json.dumps(cal.summary()))
        if args.write:
            write_players(league_scatter, cal)
    print(f"   real shots score {100 * y.mean():.1f} %; the model from the same spots "
          f"{100 * p_cv[:, GOAL].mean():.1f} %")

    if FIT_JSON.exists() and not args.quick:
        forgiving_kicks()
        league_table()
    if args.figure:
        draw(deciles)
    print(f"done in {time.perf_counter() - t_all:.0f} s")


def write_default_scenario() -> None:
    """assets/scenarios/default.json: the league set piece from 22 m central, the wall
    and the keeper as the fit and the freeze frames stand (the older four-man wall
    stays as the scenario four-man)."""
    from physics.realism.league import league_wall, load_fit, set_piece

    load_fit.cache_clear()
    path = ROOT / "assets" / "scenarios" / "default.json"
    old = json.loads((ROOT / "assets" / "scenarios" / "four-man.json").read_text())
    s = set_piece(load("four-man"), (22.0, 0.0))
    w = league_wall()
    rest = old["description"][old["description"].index("The ball rests on the grass"):]
    d = s.to_json()
    d["name"] = "default"
    d["description"] = (
        "The league set piece: a central free kick 22 m out, the wall and the keeper as La "
        "Liga's stand (the StatsBomb freeze frames, docs/realism.md). The wall: "
        f"{s.wall.players} players (the frames' median for a central kick), its nearest man "
        f"{w.distance_m} m from the ball (the frames' median; the law's 9.15 m is the least), "
        f"{w.spacing_m} m apart centre to centre, its outer edge {w.outside_post_m} m beyond "
        f"the ball-to-near-post line (both the frames' medians), {s.wall.height_m:.2f} m tall "
        f"as it reaches (1.85 m plus the fitted reach of {w.reach_m:g} m), jumping "
        f"{s.wall.jump_m} m at the strike (top-league players' countermovement jump is 40-42 "
        "cm; a wall jumps arms in, so a little less: an estimate). A league goalkeeper "
        "(fitted to La Liga's free kicks and where they crossed the line, docs/realism.md) "
        "stands 0.82 m off his line (the frames' median), shaded to the side the wall leaves "
        "open by his fitted shade. The target is the top corner over the wall. The older "
        "four-man wall is the scenario four-man. " + rest)
    d["frame"] = old["frame"]
    if "type" not in old["ball"]:
        d["ball"].pop("type", None)
    d["target"] = [round(v, 4) for v in d["target"]]
    d["wall"]["center"] = [round(v, 4) for v in d["wall"]["center"]]
    d["wall"]["height"] = round(d["wall"]["height"], 4)
    out = {k: d[k] for k in old if k in d}
    out.update({k: v for k, v in d.items() if k not in out})
    path.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")


def end_point_shares(data: F.Data, p_fine: np.ndarray) -> None:
    """Where unblocked shots from more than 2 m across end, real against the model
    (out of fold): the wall's side, the middle, the keeper's side, over."""
    sided = np.abs(data.shots.lateral_m) > P.CENTRAL_LATERAL_M
    obs = data.mask[sided]
    single = obs.sum(axis=1) == 1  # the shots whose fine class is known exactly
    real = obs[single].sum(axis=0)
    model = p_fine[sided].sum(axis=0)
    names = P.FINE

    def cols(*parts: str) -> list[int]:
        return [i for i, n in enumerate(names) if any(n.startswith(p) for p in parts)]

    print("   end points from more than 2 m across (real, of shots with an end point; model):")
    on = cols("goal_", "saved_")
    wall_on = cols("goal_wall", "saved_wall")
    for group, idx in (("on target, wall's side", wall_on),
                       ("on target, middle", cols("goal_middle", "saved_middle")),
                       ("on target, keeper's side", cols("goal_keeper", "saved_keeper")),
                       ("over the bar", cols("over")), ("wide, wall's side", cols("wide_wall")),
                       ("wide, keeper's side", cols("wide_keeper"))):
        print(f"     {group}: real {int(real[idx].sum())}, model {model[idx].sum():.0f}")
    print(f"     on-target share on the wall's side: real "
          f"{100 * real[wall_on].sum() / real[on].sum():.0f} %, model "
          f"{100 * model[wall_on].sum() / model[on].sum():.0f} %")
    print("   save rate by where on-target shots crossed (all shots; real, model):")
    every = data.mask
    for k, pos in enumerate(P.POSITIONS):
        g, sv = k, k + P.N_POS
        # Shots known to have crossed there (a folded central shot counts half each side).
        wt = every[:, [g, sv]].sum(axis=1) / np.maximum(every[:, :2 * P.N_POS].sum(axis=1), 1)
        known = np.isin(data.shots.outcome, (GOAL, SAVED)) & (wt > 0)
        real_saves = float(np.sum(wt[known] * (data.shots.outcome[known] == SAVED)))
        real_all = float(np.sum(wt[known]))
        ms, mg = p_fine[:, sv].sum(), p_fine[:, g].sum()
        share = 100 * ms / max(ms + mg, 1e-9)
        print(f"     {pos}: real {real_saves:.0f}/{real_all:.0f} = "
              f"{100 * real_saves / max(real_all, 1e-9):.0f} %, model {share:.0f} %")


def write_players(league_scatter, specialist=None) -> None:
    """assets/players/league.json from the fit; the shipped players stated
    relative to it (elite from the specialist's own fit once it is known)."""

    def scatter(factor: float) -> dict:
        sc = league_scatter.scaled(factor)
        return {"speed_mps": round(sc.speed_mps, 3), "launch_deg": round(sc.launch_deg, 3),
                "azimuth_deg": round(sc.azimuth_deg, 3), "spin_rpm": round(sc.spin_rpm, 3),
                "tilt_deg": round(sc.tilt_deg, 3), "spin_fraction": round(sc.spin_fraction, 4)}

    words = (f"{league_scatter.speed_mps:.2f} m/s of speed, {league_scatter.launch_deg:.2f} "
             f"degrees of elevation, {league_scatter.azimuth_deg:.2f} of direction and "
             f"{league_scatter.spin_rpm:g} rpm plus {100 * league_scatter.spin_fraction:.0f} % "
             "of the spin")
    league = {
        "name": "league",
        "description": (
            "The La Liga free-kick taker, fitted to 1,003 real free kicks and where they "
            f"ended (StatsBomb open data, docs/realism.md): scatter {words} (one standard "
            "deviation each); he tries the candidate kicks as often as the league's takers do "
            "in each zone. Limits: struck free kicks leave the foot at about 25-32 m/s (Asai et "
            "al., Sports Eng. 10, 2007), curling ones at up to about 1,010 rpm (Barber & Carre "
            "2010): 15-32 m/s, 0-1,100 rpm."),
        "limits": {"min_speed_mps": 15.0, "max_speed_mps": 32.0, "spin_rpm": [0.0, 1100.0]},
        "scatter": scatter(1.0),
    }
    (PLAYERS / "league.json").write_text(json.dumps(league, indent=2) + "\n", encoding="utf-8")
    for name, factor, note in (
            ("academy", ACADEMY_VS_LEAGUE, "an estimate: no data on academy free kicks"),
            ("youth", YOUTH_VS_LEAGUE, "an estimate: no data on youth free kicks")):
        path = PLAYERS / f"{name}.json"
        data = json.loads(path.read_text(encoding="utf-8"))
        data["scatter"] = scatter(factor)
        data.pop("choice_spread", None)
        head = data["description"].split(" Scatter:")[0]
        data["description"] = (f"{head} Scatter: {factor:g} times the league taker's "
                               f"(docs/realism.md; {note}).")
        path.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    if specialist is not None:
        path = PLAYERS / "elite.json"
        data = json.loads(path.read_text(encoding="utf-8"))
        f = specialist.factor
        data["scatter"] = scatter(f)
        data.pop("choice_spread", None)
        head = data["description"].split(" Scatter:")[0]
        data["description"] = (
            f"{head} Scatter: the one specialist in the data (Messi, 211 La Liga free kicks, "
            f"StatsBomb open data) fitted from his outcomes and end points: {f:.2f} times the "
            f"league taker's (95 % {specialist.interval[0]:.2f}-{specialist.interval[1]:.2f}; "
            "docs/realism.md).")
        path.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")


def profiles_only(args: argparse.Namespace) -> None:
    """Steps 5-7 on the shipped fit: the specialist (and, with --write, the elite
    profile), the forgiving kicks and the league table."""
    from physics.player import Scatter
    from physics.realism import calibrate, league

    shots = league_shots()
    messi = shots.subset(np.array([t.startswith("Lionel") for t in shots.taker]))
    league_scatter = Scatter(**league.load_fit()["scatter"])
    cal = calibrate.calibrate(messi, "elite", n=args.copies, seed=args.seed)
    print("5. the specialist:", json.dumps(cal.summary()))
    if args.write:
        write_players(league_scatter, cal)
    forgiving_kicks()
    league_table()


def forgiving_kicks() -> None:
    """6. The most forgiving kick of three profiles, seed 0, on the default scenario
    (the league set piece from 22 m central) and on the old four-man wall."""
    from physics.solvers import solve

    base = load("default")
    for where, s in (("default scenario (league set piece, 22 m central)", base),
                     ("the old four-man wall (scenario four-man)", load("four-man"))):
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
