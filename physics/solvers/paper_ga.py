"""The paper's genetic algorithm, section 4.3, as an ask/tell optimizer.

STEP 1 draws S strings uniformly in the search interval; STEP 2 flies them;
STEP 3 ranks them; STEP 4 mates nearest pairs of the top K (1 with 2, 3 with 4,
...) into K children with per-component random phi, psi in [0, 1] (eqs.
4.3-4.4); STEP 5 keeps the top K parents (not flown again) and their K
children; STEP 6 adds M new random strings. Directions are normalised when a
kick is flown (section 4.4); strings stay in the box.

Refocus (our reading; the paper leaves the new interval's size open): every
`refocus_every` generations the search interval is re-centred on the best
string found so far, with each half-width halved (clipped to the original
ranges), and the search restarts from STEP 1 in that interval. The whole
population is new, so the population's best can rise after a refocus, which is
the non-monotone curve of the paper's Fig. 8; the best-so-far is kept apart.
"""

from __future__ import annotations

import numpy as np

from physics.flight import BatchResult
from physics.scenario import GASettings
from physics.solvers.engine import Best, SolverError

REFOCUS_SHRINK = 0.5


def check_settings(ga: GASettings, bounds: np.ndarray) -> None:
    """Raise SolverError naming an impossible setting."""
    if ga.population < 1:
        raise SolverError(f"population S must be at least 1, got {ga.population}")
    if ga.parents < 1 or ga.parents > ga.population:
        raise SolverError(f"parents K must lie in 1..S={ga.population}, got {ga.parents}")
    if ga.children != ga.parents:
        raise SolverError(f"children must equal parents K ({ga.parents}), got {ga.children}")
    if ga.new < 0:
        raise SolverError(f"new strings M must not be negative, got {ga.new}")
    if ga.parents + ga.children + ga.new != ga.population:
        raise SolverError(
            f"K parents + K children + M new must equal S: {ga.parents} + {ga.children} + "
            f"{ga.new} != {ga.population}"
        )
    if ga.generations < 1:
        raise SolverError(f"generations must be at least 1, got {ga.generations}")
    if ga.refocus_every < 0:
        raise SolverError(f"refocus_every must not be negative, got {ga.refocus_every}")
    check_bounds(bounds)


def check_bounds(bounds: np.ndarray) -> None:
    names = ["speed", "direction n1", "direction n2", "direction n3", "spin", "axis a1",
             "axis a2", "axis a3"]
    for name, (lo, hi) in zip(names, bounds, strict=True):
        if not (np.isfinite(lo) and np.isfinite(hi)):
            raise SolverError(f"search range for {name} must be finite, got [{lo}, {hi}]")
        if lo > hi:
            raise SolverError(f"search range for {name} is inverted: [{lo}, {hi}]")
    if np.all(bounds[1:4, 1] - bounds[1:4, 0] == 0) and np.all(bounds[1:4] == 0):
        raise SolverError("search range for the direction holds only the zero vector")
    if np.all(bounds[5:8] == 0) and bounds[4, 1] > 0:
        raise SolverError("search range for the spin axis holds only the zero vector")


class PaperGA:
    """Section 4.3 of the paper, with the refocus option."""

    @classmethod
    def for_scenario(cls, bounds: np.ndarray, scenario, rng: np.random.Generator) -> PaperGA:
        """The registry's constructor (physics/solvers/methods.py): the scenario's GA."""
        return cls(bounds, scenario.ga, rng)

    def __init__(self, bounds: np.ndarray, ga: GASettings, rng: np.random.Generator):
        check_settings(ga, bounds)
        self.original = np.array(bounds, dtype=np.float64)
        self.interval = self.original.copy()
        self.ga = ga
        self.rng = rng
        self.best = Best()
        self.generation = 0
        self.parents = np.empty((0, 8))
        self.parent_costs = np.empty(0)
        self._restart = True
        self.population_costs = np.empty(0)

    def random_strings(self, n: int) -> np.ndarray:
        lo, hi = self.interval[:, 0], self.interval[:, 1]
        return lo + (hi - lo) * self.rng.random((n, 8))

    def mate(self) -> np.ndarray:
        k = len(self.parents)
        children = np.empty((self.ga.children, 8))
        for c in range(0, self.ga.children, 2):
            i = c % k
            j = (c + 1) % k  # an odd K mates the last parent with the first
            a, b = self.parents[i], self.parents[j]
            phi = self.rng.random(8)
            psi = self.rng.random(8)
            children[c] = phi * a + (1 - phi) * b  # eq. (4.3)
            if c + 1 < self.ga.children:
                children[c + 1] = psi * a + (1 - psi) * b  # eq. (4.4)
        return children

    def ask(self) -> np.ndarray:
        if self._restart:
            return self.random_strings(self.ga.population)  # STEP 1
        return np.vstack([self.mate(), self.random_strings(self.ga.new)])  # STEPS 4, 6

    def tell(self, genes: np.ndarray, batch: BatchResult) -> None:
        self.best.offer(genes, batch)
        if self._restart:
            pool, costs = genes, batch.costs
            self._restart = False
        else:
            pool = np.vstack([self.parents, genes])
            costs = np.concatenate([self.parent_costs, batch.costs])
        order = np.argsort(costs, kind="stable")  # STEP 3
        keep = order[: self.ga.parents]  # STEP 5
        self.parents = pool[keep]
        self.parent_costs = costs[keep]
        self.population_costs = costs
        self.generation += 1
        every = self.ga.refocus_every
        if every and self.generation % every == 0 and self.best.genes is not None:
            self.refocus()

    def refocus(self) -> None:
        half = 0.5 * (self.interval[:, 1] - self.interval[:, 0]) * REFOCUS_SHRINK
        centre = self.best.genes
        lo = np.maximum(centre - half, self.original[:, 0])
        hi = np.minimum(centre + half, self.original[:, 1])
        self.interval = np.column_stack([lo, hi])
        self._restart = True

    def stop(self) -> dict[str, object]:
        return {}
