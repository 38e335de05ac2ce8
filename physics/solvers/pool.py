"""The forgiving objective on a pool of flown copies, reweighted to each candidate.

The plain forgiving objective (physics/solvers/forgiving.py, `ForgivingObjective`)
flies fresh copies of every candidate: 12 candidates x 200 copies x 40
generations, about 96,000 flights a solve. But a player's scatter is wide
(the academy's: 2.8 m/s, 5.3 degrees up, 1.8 across) and CMA-ES's candidates
lie well inside it, so the copies of one candidate are good copies of its
neighbours too, once reweighted. Here every flown copy joins a pool, and a
candidate's chance of scoring is the pool's self-normalised importance-sampling
estimate (physics/core/pool.py):

    S(x) = sum_i w_i(x) s_i / sum_i w_i(x),   w_i = N(z_i; x, sd(x)^2) / q(z_i),

s_i what copy z_i scored (the same 0-1 score as the plain objective: the
mouth's sigmoid times his chance of not saving it), q the mixture of the
batches the pool was drawn from. J(x) = -S(x) min(1, ESS(x) / MIN_ESS) + the
target preference, as in forgiving.py.

- **Only the leaders get copies of their own.** A batch of BATCH copies is flown
  around the start, and then around a generation's leader whenever the pool
  holds fewer than MIN_ESS effective copies of it (at most REFRESHES a
  generation, at most max_flights in all). Candidates far from the pool are
  judged on few effective copies, and discounted for it (the ESS factor), so
  the search moves as far as the pool can vouch for, then the pool follows.
- **Proposals wider than the scatter** (WIDEN x), so that the weights of the
  candidates near a batch's centre stay bounded.
- The pool's estimate of the final kick is optimistic (it was chosen on those
  copies); the finalists are raced on fresh draws (physics/solvers/race.py)
  and the reported P(goal) comes from 2,000 fresh plain copies, as before.

Measured (benchmarks/forgiving_speed.py, docs/benchmarks.md): the same or a
higher P(goal) than the plain objective's search, from about a tenth of the
flights.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from physics import keeper
from physics.chance import genes_from_terms, line_params
from physics.core import pool as kernel
from physics.flight import BatchResult, fly_on
from physics.player import PlayerProfile, Scatter
from physics.scenario import Scenario
from physics.solvers.forgiving import copy_scores, miss_cost, terms_of

BATCH = 400  # copies flown around one centre
WIDEN = 1.2  # the proposal's spread, in the player's scatter
MIN_ESS = 200.0  # effective copies a leader needs before it is believed
REFRESHES = 1  # new batches at most a generation
MAX_FLIGHTS = 4000  # copies flown into the pool at most (a run's share: allow())
WINDOW = 6  # the pool: the last WINDOW batches


def spreads(terms5: np.ndarray, scatter: Scatter) -> np.ndarray:
    """(k, 5) standard deviations of the copies of each of k kicks (the spin's
    grows with the spin itself: physics.chance.perturbed_terms)."""
    sd = np.tile(np.asarray(scatter.as_tuple(), dtype=np.float64), (len(terms5), 1))
    sd[:, 3] += scatter.spin_fraction * np.abs(terms5[:, 3])
    # A player without scatter in a term has none to reweight: a floor keeps the
    # density finite (a thousandth of a unit is far below any term's effect).
    return np.maximum(sd, 1e-3)


class PooledObjective:
    """J of physics/solvers/forgiving.py for a batch of candidates, from the pool."""

    name = "forgiving"

    def __init__(self, scenario: Scenario, profile: PlayerProfile, seed: int,
                 batch: int | None = None, max_flights: int | None = None):
        self.scenario = scenario
        self.scatter = profile.scatter
        self.params = line_params(scenario)
        self.rng = np.random.default_rng([seed, 7])
        self.keeper = None if scenario.keeper is None else keeper.setup(scenario,
                                                                        scenario.keeper)
        self.target = np.array(scenario.target_m[1:])
        self.batch = int(BATCH if batch is None else batch)
        self.max_flights = int(MAX_FLIGHTS if max_flights is None else max_flights)
        # The pool: the last WINDOW batches, each (copies' terms, their scores,
        # centre, spread); the search has moved on from older ones, whose copies
        # would weigh next to nothing and cost as much to weigh.
        self.window: deque[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = \
            deque(maxlen=WINDOW)
        self.points = np.zeros((0, 5))
        self.scores = np.zeros(0)
        self.log_q = np.zeros(0)
        self.flights = 0  # copies flown into the pool
        self.weighings = 0  # candidate x pool-copy weights computed (the other cost)

    def allow(self, flights: int) -> None:
        """Let the pool grow by `flights` more copies from here (a new run's share)."""
        self.max_flights = self.flights + int(flights)

    def add_batch(self, centre: np.ndarray) -> None:
        """Fly BATCH copies around a centre (launch terms) into the pool."""
        centre = np.asarray(centre[:5], dtype=np.float64)
        sd = spreads(centre[None], self.scatter)[0] * WIDEN
        z = centre + self.rng.standard_normal((self.batch, 5)) * sd
        full = np.zeros((self.batch, 6))
        full[:, :5] = z
        genes = genes_from_terms(full, self.scenario)
        flown = fly_on(self.scenario, self.params, genes)
        soft, _ = copy_scores(self.scenario, self.keeper, genes, flown)
        self.flights += self.batch
        self.window.append((z, soft, centre, sd))
        self.points = np.vstack([w[0] for w in self.window])
        self.scores = np.concatenate([w[1] for w in self.window])
        self.log_q = kernel.mixture_log_density(
            self.points, np.array([w[2] for w in self.window]),
            np.array([w[3] for w in self.window]),
            np.array([float(len(w[0])) for w in self.window]))

    def estimate(self, terms5: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(chance, ESS) of each kick (k, 5 launch terms) from the pool."""
        self.weighings += len(terms5) * len(self.points)
        return kernel.reweighted_scores(self.points, self.log_q, self.scores,
                                        np.ascontiguousarray(terms5),
                                        spreads(terms5, self.scatter))

    def __call__(self, genes: np.ndarray) -> BatchResult:
        terms5 = np.ascontiguousarray(np.atleast_2d(terms_of(genes, self.scenario))[:, :5])
        if not self.window:
            self.add_batch(terms5[0])
        chance, ess = self.estimate(terms5)
        for _ in range(REFRESHES):
            # The raw leader: if few heavy copies make it lead, it is the one to check.
            lead = int(np.argmax(chance))
            if ess[lead] >= MIN_ESS or self.flights + self.batch > self.max_flights:
                break
            self.add_batch(terms5[lead])
            chance, ess = self.estimate(terms5)
        score = chance * np.minimum(1.0, ess / MIN_ESS)
        flown = fly_on(self.scenario, self.params, genes)
        _, outcomes = copy_scores(self.scenario, self.keeper, genes, flown)
        cost = -score + miss_cost(self.scenario, self.target, outcomes, flown.ends_m)
        return BatchResult(costs=cost, outcomes=outcomes, ends_m=flown.ends_m,
                           times_s=flown.times_s, force_evaluations=flown.force_evaluations,
                           scores=score)
