"""One taker's profile from his own history of shots: outcomes and end points,
no launch monitor. The league keeper, wall and intentions are held; his scatter
is fitted as one factor on the league taker's (physics/realism/league.py), by
maximum likelihood over a fine grid of factors: the grid is flown under a few
proposals (PROPOSAL_FACTORS) and every factor is an importance reweighting of
the narrowest proposal at least as wide (physics/realism/population.py), so the
profile likelihood is smooth between them and its 95 % interval is read where it
falls 1.92 below the top."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from physics.player import PlayerProfile, load_player
from physics.realism import fit as F
from physics.realism import league
from physics.realism import population as P
from physics.realism.data import CLASSES, GOAL, Shots

MIN_SHOTS = 10
FACTORS = tuple(float(v) for v in np.round(np.arange(0.5, 1.801, 0.05), 3))
# The proposals: the grid is flown at these multiples of the league taker's scatter,
# and each factor is reweighted from the narrowest proposal at least as wide, so no
# weight comes from a proposal more than 1.4 times as wide (few copies stay usable:
# a single proposal twice as wide left a 50-copy fit to a handful of copies).
PROPOSAL_FACTORS = (0.7, 1.0, 1.4, 1.9)


@dataclass(frozen=True)
class Calibration:
    profile: PlayerProfile
    factor: float  # his scatter / the league taker's
    interval: tuple[float, float]
    profile_ll: tuple[float, ...]  # over FACTORS
    log_likelihood: float
    shots: int
    goals: int

    def summary(self) -> dict:
        lo, hi = self.interval
        words = (f"{1 / self.factor:.1f} times as accurate as the league taker"
                 if self.factor < 1 else f"{self.factor:.1f} times the league taker's spread")
        edge = "; ".join(n for n, hit in (("lower end at the grid's edge", lo <= FACTORS[0]),
                                          ("upper end at the grid's edge", hi >= FACTORS[-1]))
                         if hit)
        return {"name": self.profile.name, "shots": self.shots, "goals": self.goals,
                "scale": self.factor, "scale_ci95": [lo, hi], "scale_ci95_note": edge,
                "league_scale": 1.0, "vs_league": words, "choice_spread": "league's",
                "log_likelihood": self.log_likelihood}


def _interval(values: tuple[float, ...], profile: np.ndarray) -> tuple[float, float]:
    top = float(profile.max())
    cut = top - F.HALF_CHI2_1DOF_95
    inside = np.flatnonzero(profile >= cut)
    lo_i, hi_i = int(inside.min()), int(inside.max())

    def cross(i: int, j: int) -> float:
        a, b = profile[i], profile[j]
        f = (cut - a) / (b - a) if b != a else 0.5
        return values[i] + f * (values[j] - values[i])

    lo = values[0] if lo_i == 0 else cross(lo_i - 1, lo_i)
    hi = values[-1] if hi_i == len(values) - 1 else cross(hi_i + 1, hi_i)
    return float(lo), float(hi)


def calibrate(shots: Shots, name: str, n: int = 1000, seed: int = 0,
              progress=None) -> Calibration:
    fit_json = league.load_fit()
    g = league.grid(fit_json)
    keeper = league.league_keeper(fit_json).profile
    base = league.scaled(1.0, fit_json)
    flights = {f: P.fly_grid(g, base.scaled(f), n, seed + i)
               for i, f in enumerate(PROPOSAL_FACTORS)}
    margins = {f: P.margins(g, fl, keeper) for f, fl in flights.items()}
    zones = P.spot_zones(g)
    pi = league.choice(fit_json)
    w, idx = P.interpolation(g, shots.distance_m, shots.lateral_m)
    mask = P.shot_mask(shots)
    profile_ll = []
    for i, factor in enumerate(FACTORS):
        wide = min(f for f in PROPOSAL_FACTORS if f >= factor - 1e-9)
        flown = flights[wide]
        weights = P.importance_weights(flown, base.scaled(factor))
        spot = P.mix(P.fine_probs(flown, margins[wide], keeper, weights), pi, zones)
        p = P.shot_probs(spot, w, idx)
        profile_ll.append(float(np.sum(P.masked_log_likelihood(p, mask))))
        if progress is not None:
            progress(i + 1, len(FACTORS))
    prof = np.array(profile_ll)
    best = int(np.argmax(prof))
    factor = FACTORS[best]
    lo, hi = _interval(FACTORS, prof)
    goals = int((shots.outcome == GOAL).sum())
    counts = {c: int((shots.outcome == i).sum()) for i, c in enumerate(CLASSES)}
    league_taker = load_player(league.LEAGUE)
    profile = dataclasses.replace(
        league_taker, name=name,
        description=(f"Fitted by freekick calibrate on {len(shots)} of his free kicks "
                     f"({goals} goals) and where they ended, against the league keeper and "
                     f"wall: scatter {factor:.2f} times the league taker's (95 % {lo:.2f}-"
                     f"{hi:.2f}). Limits and intentions are the league's."),
        scatter=base.scaled(factor), choice_spread=None,
        fit={"shots": len(shots), "outcomes": counts, "scale": factor,
             "scale_ci95": [lo, hi], "league_scale": 1.0,
             "log_likelihood": float(prof[best])})
    return Calibration(profile, factor, (lo, hi), tuple(profile_ll), float(prof[best]),
                       len(shots), goals)

