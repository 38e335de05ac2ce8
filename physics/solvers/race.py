"""Racing the finalists of a forgiving search on fresh common draws (successive
halving): every finalist is judged on the first ROUNDS[0] copies, the better
half (two at least) goes on to ROUNDS[1] more, and so on; the best on the last
round's copies wins.

The pool's estimate of a search's best kick is optimistic (the kick was chosen
on those copies: the winner's curse), and two restarts' bests are compared on
the same fresh draws (common random numbers) so that the comparison is of the
kicks, not of their luck. The draws are the plain objective's
(physics/solvers/forgiving.py `ForgivingObjective`), on seeds apart from both
the search's and the report's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from physics.kick import Kick
from physics.player import PlayerProfile
from physics.scenario import Scenario
from physics.solvers.forgiving import ForgivingObjective

ROUNDS = (150, 450)  # copies per finalist in each round
RACE_SEED_OFFSET = 2_000_029  # apart from the search's seeds and the report's


@dataclass(frozen=True)
class Standing:
    """The race's result: the winner, and what every finalist scored on the copies
    it was flown on (NaN: not raced, only one finalist)."""

    winner: int
    chance: np.ndarray  # (finalists,) mean score on the copies each was judged on
    copies: np.ndarray  # (finalists,) how many copies each was judged on
    flights: int


def race(scenario: Scenario, player: PlayerProfile, kicks: list[Kick], seed: int,
         rounds: tuple[int, ...] = ROUNDS) -> Standing:
    """Successive halving of `kicks` on fresh common draws."""
    if not kicks:
        raise ValueError("a race needs at least one kick")
    k = len(kicks)
    totals = np.zeros(k)
    copies = np.zeros(k, dtype=np.int64)
    if k == 1:
        return Standing(0, np.full(1, np.nan), copies, 0)
    genes = np.array([kick.genes() for kick in kicks])
    alive = list(range(k))
    flights = 0
    for r, n in enumerate(rounds):
        judge = ForgivingObjective(scenario, player, n, seed + RACE_SEED_OFFSET + r)
        batch = judge(genes[alive])
        flights += judge.flights
        totals[alive] += batch.scores * n
        copies[alive] += n
        mean = totals[alive] / copies[alive]
        order = np.argsort(-mean, kind="stable")
        # The better half goes on (two at least, so the last round is a comparison
        # on the most copies); the last round's best wins.
        last = r == len(rounds) - 1
        keep = 1 if last else max(2, -(-len(alive) // 2))
        alive = [alive[i] for i in order[:keep]]
    chance = np.where(copies > 0, totals / np.maximum(copies, 1), np.nan)
    return Standing(alive[0], chance, copies, flights)
