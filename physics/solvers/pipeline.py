"""The one solve pipeline: any objective (needle, forgiving), any method of the
registry (physics/solvers/methods.py: the paper's GA, the default method), one
engine, one budget.

    solve(scenario, method, seed, objective=..., player=..., budget=...,
          callback=..., cancel=...) -> Result

- `needle`: the kick that puts the ball on the target (eq. 4.1); against a keeper
  his save counts as a miss.
- `forgiving`: the kick most likely to score for the player under his scatter,
  against the keeper; it starts from the needle kick, solved first by the same
  engine. The result carries P(goal) on held-out draws, for the needle too.
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable

import numpy as np

from physics.chance import evaluate
from physics.kick import Kick
from physics.player import PlayerProfile
from physics.scenario import Scenario
from physics.solvers.engine import (
    MAX_EVALUATIONS,
    MAX_GENERATIONS,
    Budget,
    Optimizer,
    Progress,
    Result,
    SolverError,
    run,
)
from physics.solvers.forgiving import GENERATIONS as FORGIVING_GENERATIONS
from physics.solvers.forgiving import ForgivingObjective, ForgivingSearch
from physics.solvers.methods import METHODS, OBJECTIVES, method_class
from physics.solvers.objectives import Needle

REPORT_COPIES = 2000  # copies of the P(goal) report (plain Monte Carlo, as before issue 19)
REPORT_ESTIMATOR = "plain"  # the control variate (physics/control_variate.py) is opt-in
FORGIVING_SAMPLES = 200
REPORT_SEED_OFFSET = 1_000_003  # the report's draws are not the ones optimised on
NEEDLE_SHARE = 0.3  # of a forgiving solve's progress bar

def make_optimizer(method: str, scenario: Scenario, seed: int,
                   bounds: np.ndarray | None = None) -> Optimizer:
    """A fresh, seeded optimizer for the scenario (its `search` ranges unless given)."""
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise SolverError(f"seed must be a non-negative integer, got {seed!r}")
    rng = np.random.default_rng(seed)
    b = scenario.search.bounds() if bounds is None else np.asarray(bounds, dtype=np.float64)
    if b.shape != (8, 2):
        raise SolverError(f"search bounds must be (8, 2), got {b.shape}")
    if method not in METHODS:
        raise SolverError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    return method_class(method).for_scenario(b, scenario, rng)


def budget_for(scenario: Scenario, method: str, generations: int | None = None,
               seconds: float | None = None, target_cost: float | None = None) -> Budget:
    """The one budget rule: the paper's S x generations kick evaluations (24 x 500 =
    12,000 on the paper's scenario) for both methods; `generations` caps the GA's
    generations, and for the default method sets the evaluations it may spend."""
    if generations is not None and (isinstance(generations, bool)
                                    or not isinstance(generations, (int, np.integer))
                                    or not 1 <= generations <= MAX_GENERATIONS):
        raise SolverError(f"generations must be a whole number in [1, {MAX_GENERATIONS:,}], "
                          f"got {generations!r}")
    gens = generations or scenario.ga.generations
    evaluations = scenario.ga.population * gens
    if evaluations > MAX_EVALUATIONS:
        raise SolverError(f"population x generations ({evaluations:,}) exceeds the ceiling of "
                          f"{MAX_EVALUATIONS:,} kick evaluations")
    return Budget(evaluations=evaluations, generations=gens if method == "paper" else None,
                  seconds=seconds, target_cost=target_cost)


def solve(
    scenario: Scenario,
    method: str = "default",
    seed: int = 0,
    generations: int | None = None,
    *,
    objective: str = "needle",
    player: PlayerProfile | None = None,
    budget: Budget | None = None,
    bounds: np.ndarray | None = None,
    callback: Callable[[Progress], None] | None = None,
    want_trajectory: Callable[[], bool] | None = None,
    cancel: threading.Event | None = None,
    time_budget_s: float | None = None,
    target_cost: float | None = None,
    max_evaluations: int | None = None,
    report_copies: int = REPORT_COPIES,
    start: Kick | None = None,
    forgiving_generations: int = FORGIVING_GENERATIONS,
    forgiving_samples: int = FORGIVING_SAMPLES,
    compare_needle: bool = True,
) -> Result:
    """Solve the scenario for the objective (see the module docstring).

    `budget` is the needle stage's (default: `budget_for`); `generations`,
    `time_budget_s`, `target_cost` and `max_evaluations` are shorthands for it.
    With a `player`, the result carries P(goal) on held-out draws.

    A forgiving solve may be warm-started: with `start` it skips the needle stage
    and searches from that kick (the atlas starts each spot from its neighbour's);
    `compare_needle` False skips the needle's P(goal) report.
    """
    if objective not in OBJECTIVES:
        raise SolverError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if objective == "forgiving" and player is None:
        raise SolverError("the forgiving objective needs a player: whose scatter should the "
                          "kick forgive?")
    optimizer = make_optimizer(method, scenario, seed, bounds)
    if budget is None:
        budget = budget_for(scenario, method, generations, time_budget_s, target_cost)
        if max_evaluations is not None:
            budget = Budget(max_evaluations, budget.generations, budget.seconds,
                            budget.target_cost)
    forgiving = objective == "forgiving"
    span = (0.0, NEEDLE_SHARE) if forgiving else (0.0, 1.0)
    if forgiving and start is not None:
        result, needle, span = None, start, (0.0, 1.0)
    else:
        result = run(optimizer, Needle(scenario), scenario, budget, callback=callback,
                     want_trajectory=want_trajectory, cancel=cancel, stage="needle",
                     progress_span=span)
        needle = result.kick
    if forgiving and (result is None or not result.stop_reasons.get("cancelled")):
        stage = run(
            ForgivingSearch(scenario, needle, np.random.default_rng(seed)),
            ForgivingObjective(scenario, player, forgiving_samples, seed),
            scenario,
            Budget(generations=forgiving_generations, seconds=budget.seconds),
            callback=callback, want_trajectory=want_trajectory, cancel=cancel,
            stage="forgiving", progress_span=(0.0 if result is None else NEEDLE_SHARE, 1.0),
        )
        first = (0, 0, 0.0) if result is None else (result.evaluations, result.generations,
                                                     result.seconds)
        result = Result(
            kick=stage.kick, cost=stage.cost, outcome=stage.outcome, flight=stage.flight,
            evaluations=first[0] + stage.evaluations,
            generations=first[1] + stage.generations,
            seconds=first[2] + stage.seconds, stop_reasons=stage.stop_reasons,
            history_best=stage.history_best, history_mean=stage.history_mean,
            history_generation_best=stage.history_generation_best, objective="forgiving",
            needle=needle,
        )
    if player is None or result.stop_reasons.get("cancelled"):
        return result
    report_seed = seed + REPORT_SEED_OFFSET
    robustness = evaluate(scenario, result.kick, player.scatter, report_copies, report_seed,
                          REPORT_ESTIMATOR)
    needle_robustness = None
    if forgiving and compare_needle:
        needle_robustness = evaluate(scenario, needle, player.scatter, report_copies,
                                     report_seed, REPORT_ESTIMATOR)
    return dataclasses.replace(result, robustness=robustness,
                               needle_robustness=needle_robustness)
