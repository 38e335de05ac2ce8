"""The league: the population model fitted to La Liga's free kicks
(assets/realism/league_fit.json, written by benchmarks/realism.py --write).

It holds the fitted terms with their intervals, the league wall and keeper set-up,
the grid's candidate kicks (so nothing is solved again to use it), the league
takers' intentions in each zone, and the league taker's outcome shares at every
grid spot. From them:

- `league_probs(distance, across)`: what a league taker scores from a spot,
  against a league keeper and wall (the card's and the atlas's reference);
- `player_table(profile)`: the same grid flown with another player's scatter
  (freekick predict --player, freekick calibrate).
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
from pathlib import Path

import numpy as np

from physics.keeper import Keeper, load_profile
from physics.player import PlayerProfile, Scatter
from physics.realism import population as P
from physics.realism.data import REALISM_DIR
from physics.scenario import Scenario, load

FIT_JSON = REALISM_DIR / "league_fit.json"
LEAGUE = "league"
PREDICT_COPIES = 300  # per candidate and spot: P(goal) to about +-2 points a spot


class LeagueError(ValueError):
    """The league's fit file is missing or unreadable."""


@functools.lru_cache(maxsize=4)
def load_fit(path: Path = FIT_JSON) -> dict:
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LeagueError(f"no league fit at {path} (python benchmarks/realism.py --write "
                          "makes it)") from None
    except (OSError, ValueError) as e:
        raise LeagueError(f"cannot read the league fit {path}: {e}") from None


def spread_value(v) -> float:
    return math.inf if v == "inf" else float(v)


def league_wall(fit: dict | None = None) -> P.LeagueWall:
    w = (fit or load_fit())["wall"]
    return P.LeagueWall(distance_m=w["distance_m"], jump_m=w["jump_m"],
                        players_central=w["players_central"],
                        players_angled=w["players_angled"], players_wide=w["players_wide"],
                        # Older fits stood the wall by the coaching rule (the defaults).
                        **{k: w[k] for k in ("spacing_m", "outside_post_m", "reach_m")
                           if k in w})


def league_keeper(fit: dict | None = None) -> Keeper:
    """The shipped league keeper (assets/keepers/league.json, written by the same
    run as the fit: tests/test_realism.py checks the two agree) at the league's depth."""
    f = fit or load_fit()
    return Keeper(load_profile(LEAGUE), depth_m=f["keeper_depth_m"])


def base_scenario() -> Scenario:
    """The scenario the grid's spots are moved from (its ball, air and model)."""
    return load("four-man")


def choice(fit: dict | None = None) -> np.ndarray:
    """(zones, kinds): how often league takers try each candidate kick, by zone."""
    f = fit or load_fit()
    if f.get("zones") != list(P.ZONES) or f["grid"].get("kinds") != [k.name for k in
                                                                      P.KICK_TYPES]:
        raise LeagueError("the league fit's zones or candidate kicks are not this model's "
                          "(python benchmarks/realism.py --write makes a new one)")
    return np.asarray(f["choice"], dtype=np.float64)


def grid(fit: dict | None = None) -> P.Grid:
    """The fit's grid: its spots set up with the league wall and keeper, and the
    candidate kicks it stored."""
    f = fit or load_fit()
    g = f["grid"]
    wall, keeper = league_wall(f), league_keeper(f)
    base = base_scenario()
    scenarios = [P.spot_scenario(base, d, a, wall, keeper)
                 for d in g["distances_m"] for a in g["across_m"]]
    return P.Grid(tuple(g["distances_m"]), tuple(g["across_m"]), scenarios,
                  np.asarray(g["candidates"], dtype=np.float64), reach_m=wall.reach_m)


def league_spot_probs(fit: dict | None = None) -> np.ndarray:
    return np.asarray((fit or load_fit())["spot_probs"], dtype=np.float64)


def league_probs(distance_m, lateral_m, fit: dict | None = None) -> np.ndarray:
    """(n, 5) a league taker's outcome shares from each spot (CLASSES order)."""
    f = fit or load_fit()
    g = f["grid"]
    shape = P.Grid(tuple(g["distances_m"]), tuple(g["across_m"]), [], np.zeros((0, 4, 8)))
    w, idx = P.interpolation(shape, np.atleast_1d(distance_m), np.atleast_1d(lateral_m))
    p = np.einsum("nk,nkc->nc", w, league_spot_probs(f)[idx])
    return p / p.sum(axis=1, keepdims=True)


def player_table(profile: PlayerProfile, n: int = PREDICT_COPIES, seed: int = 0,
                 fit: dict | None = None, the_grid: P.Grid | None = None) -> np.ndarray:
    """(spots, 5): this player's outcome shares at every grid spot against the
    league keeper and wall, with the league takers' intentions."""
    f = fit or load_fit()
    g = the_grid or grid(f)
    flown = P.fly_grid(g, profile.scatter, n, seed)
    keeper = league_keeper(f).profile
    fine = P.fine_probs(flown, P.margins(g, flown, keeper), keeper)
    return P.fold(P.mix(fine, choice(f), P.spot_zones(g)))


def scaled(scale: float, fit: dict | None = None) -> Scatter:
    """The league taker's fitted scatter times scale."""
    sc = (fit or load_fit())["scatter"]
    return Scatter(**sc).scaled(scale)


def set_piece(base: Scenario, ball_xy: tuple[float, float]) -> Scenario:
    """The base scenario moved to a spot as league teams set it: the league wall
    (distance, players and shape from the freeze frames, its jump from the
    literature, standing as high as it reaches: its fitted reach included, so
    that a kick searched here clears the wall as it really rises) and the base's
    keeper in his usual place. Without a league fit, the coaching rule of
    physics/setpiece.py."""
    from physics.setpiece import free_kick_from

    try:
        wall = league_wall()
    except LeagueError:
        return free_kick_from(base, ball_xy)
    wall = dataclasses.replace(wall, height_m=wall.height_m + wall.reach_m, reach_m=0.0)
    keeper = base.keeper
    s = P.spot_scenario(base, float(ball_xy[0]), float(ball_xy[1]), wall, keeper)
    return s if base.wall is not None else s.replace(wall=None)
