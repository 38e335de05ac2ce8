"""Objectives: what a batch of kicks costs. The engine (physics/solvers/engine.py)
minimises any of them with any optimizer.

- `Needle`: eq. (4.1), the paper's cost: miss distance to the target in ball radii
  plus a penalty unless the ball scores. Against a keeper, a goal he stops is no
  goal (outcome SAVED, the penalty applies): the save as a penalty.
- `Forgiving` (physics/solvers/forgiving.py): minus the smoothed share of a
  player's Monte Carlo copies that score, against the keeper.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from physics import keeper
from physics.core import layout as L
from physics.flight import BatchResult, fly_population
from physics.scenario import Scenario


class Needle:
    name = "needle"

    def __init__(self, scenario: Scenario, params: np.ndarray | None = None):
        self.scenario = scenario
        self.params = scenario.params() if params is None else params
        self.keeper = None if scenario.keeper is None else keeper.setup(scenario,
                                                                        scenario.keeper)

    def __call__(self, genes: np.ndarray) -> BatchResult:
        batch = fly_population(self.params, genes)
        if self.keeper is None:
            return batch  # the paper's cost, bit for bit
        judged = keeper.judge_batch(self.keeper, self.scenario, genes, batch, L.GOAL)
        if not judged.saved.any():
            return batch
        return dataclasses.replace(
            batch,
            outcomes=np.where(judged.saved, L.SAVED, batch.outcomes),
            costs=batch.costs + np.where(judged.saved, self.params[L.W2], 0.0),
        )
