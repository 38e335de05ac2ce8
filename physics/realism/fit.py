"""Fitting the population model to real shots by maximum likelihood.

The terms: the taker's scatter `scale` (times population.BASE_SCATTER), the
wall's `wall_reach_m` (how much higher it reaches as the ball passes than the
wall the kick was chosen against), his `choice_spread` among the candidate
kicks, and the keeper's `reaction_s`
(movement onset), `gain_per_s`, `lag_s` and `max_dive_m` (how far he travels,
steps and dive together: physics/core/tracking.py). Each shot's
likelihood is the model's probability of its outcome (goal, saved, blocked,
off target, woodwork) from its spot.

The search is a grid: every scale and reach is flown once over the spots (the costly
part), every keeper on the grid is judged against those flights (no flight
again), and the choice spread mixes the candidates at no cost. The maximum is
the best grid point; a term's 95 % interval is where its profile likelihood
(the best over the other terms) stays within 1.92 of the maximum
(chi-square, one degree of freedom), read between grid points linearly. An
interval that reaches the grid's edge says so ("at the edge").
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from physics.keeper import KeeperProfile
from physics.realism import population as P
from physics.realism.data import Shots

HALF_CHI2_1DOF_95 = 1.920729410347062


@dataclass(frozen=True)
class Axes:
    """The grid's values of each term."""

    scale: tuple[float, ...] = (0.8, 1.0, 1.25, 1.5, 1.8, 2.2, 2.7)
    wall_reach_m: tuple[float, ...] = (0.0,)
    reaction_s: tuple[float, ...] = (0.1, 0.2, 0.3, 0.4)
    gain_per_s: tuple[float, ...] = (2.0, 4.0, 8.0, 16.0)
    lag_s: tuple[float, ...] = (0.0, 0.1, 0.2)
    max_dive_m: tuple[float, ...] = (2.0, 2.75, 3.5)
    choice_spread: tuple[float, ...] = (0.005, 0.02, 0.05, 0.1, 0.2, 0.5, math.inf)

    def names(self) -> tuple[str, ...]:
        return ("scale", "wall_reach_m", "reaction_s", "gain_per_s", "lag_s", "max_dive_m",
                "choice_spread")

    def flown_names(self) -> tuple[str, ...]:
        """The terms that need flights of their own."""
        return ("scale", "wall_reach_m")

    def keeper_names(self) -> tuple[str, ...]:
        return ("reaction_s", "gain_per_s", "lag_s", "max_dive_m")

    def values(self) -> list[tuple[float, ...]]:
        return [getattr(self, n) for n in self.names()]


@dataclass
class Table:
    """Outcome shares of every candidate at every spot, for every grid point of
    the flown and the keeper's terms: (scale, reach, reaction, gain, lag, dive,
    spots, kinds, 5)."""

    axes: Axes
    probs: np.ndarray
    flights: int = 0

    def mixed(self) -> np.ndarray:
        """(scale, reach, reaction, gain, lag, dive, spread, spots, 5): the choice
        mixed in."""
        terms = self.probs.shape[:6]
        out = np.empty((*terms, len(self.axes.choice_spread), self.probs.shape[6],
                        P.N_CLASSES))
        for idx in itertools.product(*[range(n) for n in terms]):
            for k, spread in enumerate(self.axes.choice_spread):
                out[(*idx, k)] = P.mix(self.probs[idx], spread)
        return out


def build_table(grid: P.Grid, profile: KeeperProfile, axes: Axes, n: int, seed: int = 0,
                progress=None, keeper_axes: bool = True) -> Table:
    """Fly every scale and wall reach of `axes` over the grid and judge every
    keeper of it.

    With keeper_axes False the keeper is `profile` as it is (one point on its
    four axes): a taker's own fit against the league keeper."""
    shape_k = (tuple(len(getattr(axes, n)) for n in axes.keeper_names())
               if keeper_axes else (1, 1, 1, 1))
    flown_points = list(itertools.product(range(len(axes.scale)),
                                          range(len(axes.wall_reach_m))))
    probs = np.empty((len(axes.scale), len(axes.wall_reach_m), *shape_k, grid.n_spots,
                      grid.candidates.shape[1], P.N_CLASSES))
    flights = 0
    for done, (a, r) in enumerate(flown_points, start=1):
        flown = P.fly_grid(grid, axes.scale[a], n, seed, reach_m=axes.wall_reach_m[r])
        flights += flown.classes.size
        for ks in itertools.product(*[range(m) for m in shape_k]):
            pr = profile
            if keeper_axes:
                pr = P.KeeperTerms(*[getattr(axes, n)[i] for n, i in
                                     zip(axes.keeper_names(), ks, strict=True)]).apply(profile)
            probs[(a, r, *ks)] = P.class_probs(grid, flown, pr)
        if progress is not None:
            progress(done, len(flown_points))
    return Table(axes, probs, flights)


@dataclass
class Fit:
    """The best grid point, its log-likelihood, and each term's profile interval."""

    best: dict[str, float]
    index: tuple[int, ...]
    log_likelihood: float
    intervals: dict[str, tuple[float, float, str]] = field(default_factory=dict)
    profiles: dict[str, list[float]] = field(default_factory=dict)
    n_shots: int = 0

    def to_json(self) -> dict:
        def num(v: float) -> float | str:
            return v if math.isfinite(v) else "inf"

        return {
            "best": {k: num(v) for k, v in self.best.items()},
            "log_likelihood": self.log_likelihood, "n_shots": self.n_shots,
            "ci95": {k: {"lo": num(lo), "hi": num(hi), "note": note}
                     for k, (lo, hi, note) in self.intervals.items()},
        }


def surface(mixed: np.ndarray, weights: np.ndarray, index: np.ndarray,
            shots: Shots) -> np.ndarray:
    """Log-likelihood at every grid point, (scale, reach, reaction, gain, lag, dive,
    spread)."""
    flat = mixed.reshape(-1, *mixed.shape[-2:])
    out = np.empty(len(flat))
    for i, spot_probs in enumerate(flat):
        out[i] = P.log_likelihood(P.shot_probs(spot_probs, weights, index), shots)
    return out.reshape(mixed.shape[:-2])


def _interval(values: tuple[float, ...], profile: np.ndarray, top: float
              ) -> tuple[float, float, str]:
    """Where the profile stays within HALF_CHI2 of the top, read linearly."""
    cut = top - HALF_CHI2_1DOF_95
    xs = [v if math.isfinite(v) else values[-2] * 4.0 for v in values]
    inside = np.flatnonzero(profile >= cut)
    lo_i, hi_i = int(inside.min()), int(inside.max())
    notes = []

    def cross(i: int, j: int) -> float:
        a, b = profile[i], profile[j]
        f = (cut - a) / (b - a) if b != a else 0.5
        return xs[i] + f * (xs[j] - xs[i])

    if lo_i == 0:
        lo = values[0]
        notes.append("lower end at the grid's edge")
    else:
        lo = cross(lo_i - 1, lo_i)
    if hi_i == len(values) - 1:
        hi = values[-1]
        notes.append("upper end at the grid's edge")
    else:
        hi = cross(hi_i + 1, hi_i)
    return float(lo), float(hi), "; ".join(notes)


def fit(mixed: np.ndarray, axes: Axes, weights: np.ndarray, index: np.ndarray,
        shots: Shots, fixed: dict[str, int] | None = None) -> Fit:
    """The maximum-likelihood grid point for `shots` and each term's interval;
    `fixed` holds terms at one grid index (a taker's fit holds the keeper)."""
    ll = surface(mixed, weights, index, shots)
    names = axes.names()
    masked = ll.copy()
    if fixed:
        for name, i in fixed.items():
            ax = names.index(name)
            sl = [slice(None)] * ll.ndim
            keep = np.zeros(ll.shape[ax], dtype=bool)
            keep[i] = True
            sl[ax] = ~keep
            masked[tuple(sl)] = -np.inf
    idx = np.unravel_index(int(np.argmax(masked)), ll.shape)
    top = float(masked[idx])
    best = {n: float(axes.values()[k][idx[k]]) for k, n in enumerate(names)}
    out = Fit(best=best, index=tuple(int(i) for i in idx), log_likelihood=top,
              n_shots=len(shots))
    for k, name in enumerate(names):
        if ll.shape[k] == 1 or (fixed and name in fixed):
            continue
        others = tuple(a for a in range(ll.ndim) if a != k)
        prof = masked.max(axis=others)
        out.profiles[name] = [float(v) for v in prof]
        out.intervals[name] = _interval(axes.values()[k], prof, top)
    return out


def predicted(mixed: np.ndarray, index: tuple[int, ...], weights: np.ndarray,
              spot_index: np.ndarray) -> np.ndarray:
    """(n, 5) the shots' outcome probabilities at one grid point."""
    return P.shot_probs(mixed[index], weights, spot_index)
