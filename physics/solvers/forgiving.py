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
(1 - P(save | k_i)), k_i its margin inside his reach and P(save | k) his
profile's save probability (physics/keeper.py: (1 - fumble) Phi(k / sigma), or
sigmoid(k / delta) for a hard-edged keeper): the kick is pushed away from where
he can get to.

`ForgivingSearch`, CMA-ES (physics/solvers/cmaes.py) on the unit cube of the
player's ranges, starts from the needle solution; the pipeline
(physics/solvers/pipeline.py `search_forgiving`) runs it three times on J read
from a pool of flown copies (physics/solvers/pool.py) and races the bests
(physics/solvers/race.py, whose judge is `ForgivingObjective`: fresh common
draws per candidate). The reported P(goal) comes from fresh draws (another
seed), not the ones optimised on.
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
GENERATIONS = 40  # a run's, in the pipeline's search (three runs)
STALL_COST = 1e-3  # a tenth of a point of P(goal): less is no progress
TILT = 4  # the column of the spin-axis tilt among the searched terms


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


def copy_scores(scenario: Scenario, keeper_setup: keeper.Setup | None, copies: np.ndarray,
                batch: BatchResult) -> tuple[np.ndarray, np.ndarray]:
    """What each flown copy scores, 0-1 (the mouth's sigmoid times his chance of
    not saving it), and its outcome with SAVED where he gets to it."""
    soft = soft_scores(scenario, batch.outcomes, batch.ends_m)
    outcomes = batch.outcomes
    if keeper_setup is not None:
        # Only a copy that can count is tracked (a ball on the wall or short scores
        # 0 whatever he does); a ball that would score is always among them.
        judged = keeper.judge_batch(keeper_setup, scenario, copies, batch, L.GOAL,
                                    only=(soft > 0.0) | (batch.outcomes == L.GOAL))
        pr = keeper_setup.profile
        # His save is already a smooth probability of the margin when his
        # profile has a sigma (the fitted keepers); a hard-edged keeper is
        # softened as the mouth is.
        saves = (pr.save_probability(judged.margin_m) if pr.save_sigma_m > 0.0
                 else (1.0 - pr.fumble) * sigmoid(judged.margin_m / SOFT_WIDTH_M))
        soft = soft * (1.0 - saves)
        outcomes = np.where(judged.saved, L.SAVED, outcomes)
    return soft, outcomes


def miss_cost(scenario: Scenario, target_yz_m: np.ndarray, outcomes: np.ndarray,
              ends_m: np.ndarray) -> np.ndarray:
    """The preference term of J: where each kick flown as it is crosses the line,
    from the target, in half goal widths, times the weight (a full goal width for
    a kick that never reaches the line)."""
    reached = np.isin(outcomes, (L.GOAL, L.NET, L.LINE, L.SAVED))
    miss = np.where(reached, np.linalg.norm(ends_m[:, 1:] - target_yz_m, axis=1),
                    scenario.goal_width_m)
    return PREFERENCE_WEIGHT * miss / (scenario.goal_width_m / 2)


def sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-np.clip(x, -50.0, 50.0)))


class ForgivingObjective:
    """J for a batch of candidate kicks, with fixed draws (common random numbers)."""

    name = "forgiving"

    def __init__(self, scenario: Scenario, profile: PlayerProfile, n_samples: int, seed: int):
        self.scenario = scenario
        self.params = line_params(scenario)
        self.normals = np.vstack([np.zeros((1, 5)), standard_normals(n_samples, seed)])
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
        soft, outcomes = copy_scores(self.scenario, self.keeper, copies, batch)
        soft = soft.reshape(k, m)
        score = soft[:, 1:].mean(axis=1)
        first = outcomes.reshape(k, m)[:, 0]
        cost = -score + miss_cost(self.scenario, self.target, first,
                                  batch.ends_m.reshape(k, m, 3)[:, 0])
        return BatchResult(costs=cost, outcomes=first, ends_m=batch.ends_m.reshape(k, m, 3)[:, 0],
                           times_s=batch.times_s.reshape(k, m)[:, 0],
                           force_evaluations=batch.force_evaluations, scores=score)


class ForgivingSearch:
    """CMA-ES over the unit cube of the player's launch terms (speed, launch,
    azimuth, spin, tilt; no rifle spin), as an ask/tell optimizer on genes."""

    def __init__(self, scenario: Scenario, start: Kick, rng: np.random.Generator,
                 popsize: int = 12, sigma0: float = 0.08, patience: int | None = None):
        """patience: stop once that many generations in a row have not lowered the
        best cost by STALL_COST (None: run to the budget)."""
        self.scenario = scenario
        bounds = term_bounds(scenario)
        self.lo = bounds[:, 0]
        span = bounds[:, 1] - bounds[:, 0]
        self.span = np.where(span > 0, span, 1.0)
        first = terms_array(start, scenario)[:5]
        first[4] = (first[4] + 180.0) % 360.0 - 180.0
        self.u0 = np.clip((first - self.lo) / self.span, 0.0, 1.0)
        self.es = CMAES(self.u0, sigma0, popsize, rng)
        self.best = Best()
        self._u: np.ndarray | None = None
        self._started = False
        self.patience = patience
        self._stalled = 0

    def to_genes(self, u: np.ndarray) -> np.ndarray:
        terms = np.zeros((len(u), 6))
        # The tilt is an angle: it wraps round (topspin is both +180 and -180 degrees)
        # rather than stopping at a face of the cube, where a topspin kick would stick.
        cube = np.clip(u, 0.0, 1.0)
        cube[:, TILT] = u[:, TILT] % 1.0
        terms[:, :5] = self.lo + cube * self.span
        return genes_from_terms(terms, self.scenario)

    def ask(self) -> np.ndarray:
        # The first round scores the starting kick alone, so the best is never worse.
        self._u = self.u0[None, :] if not self._started else self.es.ask()
        return self.to_genes(self._u)

    def tell(self, genes: np.ndarray, batch: BatchResult) -> None:
        u = self._u
        # Out-of-cube candidates were clipped; a small penalty keeps the mean inside.
        outside = np.clip(u - 1.0, 0, None) + np.clip(-u, 0, None)
        outside[:, TILT] = 0.0
        cost = batch.costs + 0.1 * np.sum(outside, axis=1)
        before = self.best.cost
        self.best.offer(genes, batch, cost)
        self._stalled = 0 if self.best.cost < before - STALL_COST else self._stalled + 1
        if self._started:
            self.es.tell(u, cost)
        self._started = True

    def stop(self) -> dict[str, object]:
        if self.es.sigma < 1e-4:
            return {"converged": self.es.sigma}
        if self.patience is not None and self._started and self._stalled >= self.patience:
            return {"stalled": self.patience}
        return {}


def terms_of(genes: np.ndarray, scenario: Scenario) -> np.ndarray:
    return launch.terms_from_genes(genes, scenario.ball_position_m, scenario.target_m)
