"""The most forgiving kick: the kick whose Monte Carlo copies under a player's
scatter score most often, with the target as a preference rather than a needle.

Objective, for a candidate kick in launch-monitor terms x = (speed, launch,
azimuth, spin, tilt):

    J(x) = -mean_i sigmoid(m_i / delta) + w |c(x) - T| / (goal width / 2)

- m_i is copy i's signed margin inside the scoring part of the mouth, at its
  goal-line crossing (negative outside: over, wide, the frame); copies stopped by
  the wall or short of the line count 0. The sigmoid of width delta = 5 cm is a
  smooth stand-in for "scored", so nearby candidates rank smoothly.
- The copies use the same standard-normal draws for every candidate (common
  random numbers), so J is a deterministic, smooth-ish function of x.
- c(x) is where the unperturbed kick crosses the line, T the target: the
  preference, weighted w = 0.05 (a metre from the target costs what 1.4 % more
  copies scoring gains).

Against a keeper, a copy that would score counts sigmoid(m_i / delta) times
(1 - sigmoid(k_i / delta)), k_i its margin inside his reach (physics/keeper.py):
the kick is pushed away from where he can get to.

`ForgivingSearch`, CMA-ES (physics/solvers/cmaes.py) on the unit cube of the
player's ranges, starts from the best of a spread of aims: its first round flies
the needle solution and the needle kick re-aimed at a grid of points over the mouth
(`AIM_POINTS_M`, by the crossing point's Jacobian in launch and azimuth, three
flights), and CMA-ES runs from the one that scores best for 13 generations, then
from the next best for the other 14: the landscape has several basins (round the
wall or over it, one corner or the other), and one short run from one start was
stuck in a poor one on some seeds (P(goal) 11-25 % where the others found 33-40 %). The pipeline
(physics/solvers/__init__.py) runs both on the one engine. The reported P(goal)
comes from fresh draws (another seed), not the ones optimised on.

The common draws are a Latin hypercube in the five terms (`lhs_normals`): each
term's draws fill its normal's strata evenly; 100 of them replace the 200
independent ones used before issue 19 (64 were too few: the search was misled).
"""

from __future__ import annotations

import numpy as np

from physics import keeper, launch
from physics.chance import (
    genes_from_terms,
    line_params,
    perturbed_terms,
    standard_normals,
    terms_array,
)
from physics.core import layout as L
from physics.flight import BatchResult, fly_on
from physics.kick import Kick
from physics.player import PlayerProfile
from physics.scenario import Scenario
from physics.solvers.cmaes import CMAES
from physics.solvers.engine import Best

SOFT_WIDTH_M = 0.05
PREFERENCE_WEIGHT = 0.05
LAUNCH_RANGE_DEG = (-2.0, 35.0)
AZIMUTH_RANGE_DEG = (-25.0, 25.0)
TILT_RANGE_DEG = (-180.0, 180.0)
GENERATIONS = 28  # the first round (the aims) included; 40 before (issue 19)
POPSIZE = 12  # CMA-ES candidates a generation
SIGMA0 = 0.08  # CMA-ES starting step, in the unit cube of the ranges
RESTARTS = 2  # CMA-ES runs: from the best aim, then from the next best
SWITCH_AT = 13  # generations of the first run
SAMPLES = 100  # common draws a candidate, a Latin hypercube (200 independent before issue 19)
TILT = 4  # the column of the spin-axis tilt among the searched terms
# Where the first round re-aims the needle kick (y across, z up, metres in the goal
# mouth of 7.32 x 2.44 m): inside the posts and the bar by a ball or two.
AIM_POINTS_M = tuple((y, z) for y in (-2.6, -1.3, 0.0, 1.3, 2.6) for z in (0.5, 1.2, 1.8))


def lhs_normals(n: int, seed: int, d: int = 5) -> np.ndarray:
    """(n, d) standard normals from a Latin hypercube: in each column, one draw in
    each of n equal-probability strata, at a uniform place inside it, the strata's
    order shuffled per column (seeded). The normal quantile is statistics'
    (Wichura's AS241, exact to double precision), so scipy is not imported."""
    from statistics import NormalDist

    if n < 1:
        raise ValueError(f"the number of draws must be at least 1, got {n}")
    rng = np.random.default_rng([seed, 0x1A5])
    u = (rng.permuted(np.tile(np.arange(n), (d, 1)), axis=1).T + rng.random((n, d))) / n
    inv = NormalDist().inv_cdf
    return np.array([[inv(min(max(v, 1e-300), 1 - 1e-16)) for v in row] for row in u])


def term_bounds(scenario: Scenario) -> np.ndarray:
    """(5, 2) bounds of speed (m/s), launch, azimuth (deg), spin (rpm), tilt (deg)."""
    b = scenario.search.bounds()
    rpm = b[4] * 60.0 / (2.0 * np.pi)
    return np.array([b[0], LAUNCH_RANGE_DEG, AZIMUTH_RANGE_DEG, rpm, TILT_RANGE_DEG])


def soft_scores(scenario: Scenario, outcomes: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """sigmoid(margin / delta) per copy; 0 for the wall and for copies short of the line."""
    contact = scenario.ball_radius_m if scenario.contact == "sphere" else 0.0
    half_w = scenario.goal_width_m / 2 - contact
    top = scenario.goal_height_m - contact
    margin = np.minimum(half_w - np.abs(ends[:, 1]), top - ends[:, 2])
    if contact == 0.0:
        margin = np.minimum(margin, ends[:, 2])
    reached = np.isin(outcomes, (L.GOAL, L.NET, L.LINE))
    return np.where(reached, sigmoid(margin / SOFT_WIDTH_M), 0.0)


def sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-np.clip(x, -50.0, 50.0)))


class ForgivingObjective:
    """J for a batch of candidate kicks, with fixed draws (common random numbers)."""

    name = "forgiving"

    def __init__(self, scenario: Scenario, profile: PlayerProfile, n_samples: int, seed: int,
                 draws: str = "lhs"):
        self.scenario = scenario
        self.params = line_params(scenario)
        if draws not in ("lhs", "independent"):
            raise ValueError(f"draws must be 'lhs' or 'independent', got {draws!r}")
        normals = lhs_normals(n_samples, seed) if draws == "lhs" else \
            standard_normals(n_samples, seed)
        self.normals = np.vstack([np.zeros((1, 5)), normals])
        self.scatter = profile.scatter
        self.target = np.array(scenario.target_m[1:])
        self.keeper = None if scenario.keeper is None else keeper.setup(scenario,
                                                                        scenario.keeper)
        self.flights = 0

    def __call__(self, genes: np.ndarray) -> BatchResult:
        """Costs of (k, 8) candidate kicks; `scores` holds their smoothed P(goal),
        `outcomes` and the ends those of each candidate flown as it is."""
        terms = np.atleast_2d(terms_of(genes, self.scenario))
        k = len(terms)
        m = len(self.normals)
        full = np.zeros((k, 6))
        full[:, :5] = terms[:, :5]
        copies = genes_from_terms(
            np.vstack([perturbed_terms(t, self.scatter, self.normals) for t in full]),
            self.scenario)
        batch = fly_on(self.scenario, self.params, copies)
        self.flights += len(copies)
        soft = soft_scores(self.scenario, batch.outcomes, batch.ends_m)
        outcomes = batch.outcomes
        if self.keeper is not None:
            judged = keeper.judge_batch(self.keeper, self.scenario, copies, batch, L.GOAL)
            soft = soft * (1.0 - sigmoid(judged.margin_m / SOFT_WIDTH_M))
            outcomes = np.where(judged.saved, L.SAVED, outcomes)
        soft = soft.reshape(k, m)
        score = soft[:, 1:].mean(axis=1)
        nominal = batch.ends_m.reshape(k, m, 3)[:, 0, 1:]
        first = outcomes.reshape(k, m)[:, 0]
        reached = np.isin(first, (L.GOAL, L.NET, L.LINE, L.SAVED))
        miss = np.where(reached, np.linalg.norm(nominal - self.target, axis=1),
                        self.scenario.goal_width_m)
        cost = -score + PREFERENCE_WEIGHT * miss / (self.scenario.goal_width_m / 2)
        return BatchResult(costs=cost, outcomes=first, ends_m=batch.ends_m.reshape(k, m, 3)[:, 0],
                           times_s=batch.times_s.reshape(k, m)[:, 0],
                           force_evaluations=batch.force_evaluations, scores=score)


class ForgivingSearch:
    """CMA-ES over the unit cube of the player's launch terms (speed, launch,
    azimuth, spin, tilt; no rifle spin), as an ask/tell optimizer on genes."""

    def __init__(self, scenario: Scenario, start: Kick, rng: np.random.Generator,
                 popsize: int | None = None, sigma0: float | None = None, aims: bool = True):
        self.scenario = scenario
        bounds = term_bounds(scenario)
        self.lo = bounds[:, 0]
        span = bounds[:, 1] - bounds[:, 0]
        self.span = np.where(span > 0, span, 1.0)
        first = terms_array(start, scenario)[:5]
        first[4] = (first[4] + 180.0) % 360.0 - 180.0
        self.u0 = np.clip((first - self.lo) / self.span, 0.0, 1.0)
        self.starts = self.u0[None, :]
        if aims:
            self.starts = np.vstack([self.starts, self.aimed(first)])
        self.rng = rng
        self.sigma0 = SIGMA0 if sigma0 is None else sigma0
        self.popsize = POPSIZE if popsize is None else popsize
        self.es: CMAES | None = None
        self.best = Best()
        self._u: np.ndarray | None = None
        self._started = False
        self._generation = 0
        self._second: np.ndarray | None = None
        self.switch_at = SWITCH_AT

    def aimed(self, first: np.ndarray) -> np.ndarray:
        """The start re-aimed at AIM_POINTS_M, in the unit cube: launch and azimuth
        moved by the inverse of the crossing point's Jacobian in them (forward
        differences of 0.5 degrees, flown without the keeper)."""
        step = np.zeros((3, 6))
        step[:, :5] = first
        step[1, 1] += 0.5
        step[2, 2] += 0.5
        batch = fly_on(self.scenario, line_params(self.scenario),
                       genes_from_terms(step, self.scenario))
        if not np.all(np.isin(batch.outcomes, (L.GOAL, L.NET, L.LINE))):
            return np.empty((0, 5))  # the start or a step does not reach the line: no map
        yz = batch.ends_m[:, 1:3]
        jac = np.column_stack([yz[1] - yz[0], yz[2] - yz[0]]) / 0.5  # d(y, z)/d(launch, az)
        if abs(np.linalg.det(jac)) < 1e-9:
            return np.empty((0, 5))
        moves = np.linalg.solve(jac, (np.array(AIM_POINTS_M) - yz[0]).T).T
        out = np.repeat(first[None, :], len(moves), axis=0)
        out[:, 1] += moves[:, 0]
        out[:, 2] += moves[:, 1]
        return np.clip((out - self.lo) / self.span, 0.0, 1.0)

    def to_genes(self, u: np.ndarray) -> np.ndarray:
        terms = np.zeros((len(u), 6))
        # The tilt is an angle: it wraps round (topspin is both +180 and -180 degrees)
        # rather than stopping at a face of the cube, where a topspin kick would stick.
        cube = np.clip(u, 0.0, 1.0)
        cube[:, TILT] = u[:, TILT] % 1.0
        terms[:, :5] = self.lo + cube * self.span
        return genes_from_terms(terms, self.scenario)

    def ask(self) -> np.ndarray:
        # The first round scores the starting kick and its re-aimed copies, so the
        # best is never worse than the start; CMA-ES starts from the best of them.
        self._u = self.starts if not self._started else self.es.ask()
        return self.to_genes(self._u)

    def tell(self, genes: np.ndarray, batch: BatchResult) -> None:
        u = self._u
        # Out-of-cube candidates were clipped; a small penalty keeps the mean inside.
        outside = np.clip(u - 1.0, 0, None) + np.clip(-u, 0, None)
        outside[:, TILT] = 0.0
        cost = batch.costs + 0.1 * np.sum(outside, axis=1)
        self.best.offer(genes, batch, cost)
        if self._started:
            self.es.tell(u, cost)
            self._generation += 1
            if self._generation == self.switch_at and self._second is not None:
                # The landscape has several basins (curl round the wall, or over it; one
                # corner or the other): the second run starts from the next-best aim.
                self.es = CMAES(self._second, self.sigma0, self.popsize, self.rng)
        else:
            order = np.argsort(cost, kind="stable")
            self.es = CMAES(u[order[0]], self.sigma0, self.popsize, self.rng)
            self._second = u[order[1]] if RESTARTS > 1 and len(order) > 1 else None
        self._started = True

    def stop(self) -> dict[str, object]:
        if self.es is None:
            return {}
        return {"converged": self.es.sigma} if self.es.sigma < 1e-4 else {}


def terms_of(genes: np.ndarray, scenario: Scenario) -> np.ndarray:
    return launch.terms_from_genes(genes, scenario.ball_position_m, scenario.target_m)
