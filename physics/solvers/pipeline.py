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
import time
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
from physics.solvers.forgiving import ForgivingSearch
from physics.solvers.methods import METHODS, OBJECTIVES, method_class
from physics.solvers.objectives import Needle
from physics.solvers.pool import PooledObjective
from physics.solvers.race import race

REPORT_COPIES = 2000  # copies of the P(goal) report (plain Monte Carlo, as before issue 19)
REPORT_ESTIMATOR = "plain"  # the control variate (physics/control_variate.py) is opt-in
FORGIVING_SAMPLES: int | None = None  # copies a pool batch (None: pool.BATCH)
FORGIVING_RESTARTS = 3  # CMA-ES runs, each from the best so far, raced at the end
FORGIVING_SIGMA = 0.15  # their first step, in the unit cube of the player's ranges
REPORT_SEED_OFFSET = 1_000_003  # the report's draws are not the ones optimised on
NEEDLE_SHARE = 0.3  # of a forgiving solve's progress bar
MAX_RESTARTS = 8
POOL_FLIGHTS_PER_RUN = 4000  # copies each run may fly into the pool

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


def search_forgiving(scenario: Scenario, player: PlayerProfile, start: Kick, seed: int,
                     seconds: float | None, generations: int, samples: int | None,
                     restarts: int,
                     sigma0: float, patience: int | None = None, *, callback=None,
                     want_trajectory=None, cancel=None,
                     progress_span: tuple[float, float] = (0.0, 1.0)) -> Result:
    """The forgiving stage: `restarts` CMA-ES runs on one pool of flown copies
    (physics/solvers/pool.py), the first from `start`, each next one from the best
    kick so far; their bests raced on fresh draws (physics/solvers/race.py). The
    winner's Result, with every run's evaluations, generations, seconds and
    history, and the pool's and the race's flights in `stop_reasons`."""
    if isinstance(restarts, bool) or not isinstance(restarts, (int, np.integer)) \
            or not 1 <= restarts <= MAX_RESTARTS:
        raise SolverError(f"restarts must be a whole number in [1, {MAX_RESTARTS}], "
                          f"got {restarts!r}")
    objective = PooledObjective(scenario, player, seed, batch=samples)
    lo, hi = progress_span
    runs: list[Result] = []
    t0 = time.perf_counter()
    for r in range(restarts):
        # A time budget is the stage's, not each run's.
        left = None if seconds is None else seconds - (time.perf_counter() - t0)
        if left is not None and left <= 0.0:
            break
        rng = np.random.default_rng(seed if r == 0 else [seed, r])
        span = (lo + (hi - lo) * r / restarts, lo + (hi - lo) * (r + 1) / restarts)
        # A run after the first starts again from the best kick so far with a fresh
        # step: a run that stopped short (its step shrunk before it got there) goes
        # on from where it stopped. Each run has its own share of the pool's flights.
        begin = start if not runs else min(runs, key=lambda x: x.cost).kick
        objective.allow(POOL_FLIGHTS_PER_RUN)
        search = ForgivingSearch(scenario, begin, rng, sigma0=sigma0,
                                 patience=patience)
        runs.append(run(search, objective,
                        scenario, Budget(generations=generations, seconds=left),
                        callback=callback, want_trajectory=want_trajectory, cancel=cancel,
                        stage="forgiving", progress_span=span))
        if runs[-1].stop_reasons.get("cancelled"):
            break
    cancelled = bool(runs[-1].stop_reasons.get("cancelled"))
    # A cancelled solve flies no race: the best of the runs so far by their cost.
    if cancelled:
        winner, race_flights = min(range(len(runs)), key=lambda i: runs[i].cost), 0
    else:
        standing = race(scenario, player, [r.kick for r in runs], seed)
        winner, race_flights = standing.winner, standing.flights
    best = runs[winner]
    reasons = {**best.stop_reasons, "restarts": len(runs), "pool_flights": objective.flights,
               "weighings": objective.weighings, "race_flights": race_flights}
    if cancelled:
        reasons["cancelled"] = True
    return dataclasses.replace(
        best, evaluations=sum(r.evaluations for r in runs),
        generations=sum(r.generations for r in runs), seconds=sum(r.seconds for r in runs),
        stop_reasons=reasons,
        history_best=np.concatenate([r.history_best for r in runs]),
        history_mean=np.concatenate([r.history_mean for r in runs]),
        history_generation_best=np.concatenate([r.history_generation_best for r in runs]))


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
    forgiving_samples: int | None = FORGIVING_SAMPLES,
    forgiving_restarts: int = FORGIVING_RESTARTS,
    forgiving_sigma: float = FORGIVING_SIGMA,
    forgiving_patience: int | None = None,
    compare_needle: bool = True,
) -> Result:
    """Solve the scenario for the objective (see the module docstring).

    `budget` is the needle stage's (default: `budget_for`); `generations`,
    `time_budget_s`, `target_cost` and `max_evaluations` are shorthands for it.
    With a `player`, the result carries P(goal) on held-out draws.

    A forgiving solve may be warm-started: with `start` it skips the needle stage
    and searches from that kick (the atlas starts each spot from its neighbour's);
    `compare_needle` False skips the needle's P(goal) report. The forgiving stage's
    runs (`forgiving_restarts`), first step (`forgiving_sigma`, unit cube) and
    `forgiving_patience` (generations without a tenth of a point's progress that
    end a run; None: its `forgiving_generations`) are search_forgiving's.
    """
    if objective not in OBJECTIVES:
        raise SolverError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if objective == "forgiving" and player is None:
        raise SolverError("the forgiving objective needs a player: whose scatter should the "
                          "kick forgive?")
    optimizer = make_optimizer(method, scenario, seed, bounds)
    forgiving = objective == "forgiving"
    if budget is None:
        budget = budget_for(scenario, method, generations, time_budget_s, target_cost)
        if max_evaluations is not None:
            budget = Budget(max_evaluations, budget.generations, budget.seconds,
                            budget.target_cost)
    span = (0.0, NEEDLE_SHARE) if forgiving else (0.0, 1.0)
    if forgiving and start is not None:
        result, needle, span = None, start, (0.0, 1.0)
    else:
        result = run(optimizer, Needle(scenario), scenario, budget, callback=callback,
                     want_trajectory=want_trajectory, cancel=cancel, stage="needle",
                     progress_span=span)
        needle = result.kick
    if forgiving and (result is None or not result.stop_reasons.get("cancelled")):
        first = (0, 0, 0.0) if result is None else (result.evaluations, result.generations,
                                                     result.seconds)
        stage = search_forgiving(
            scenario, player, needle, seed, budget.seconds, forgiving_generations,
            forgiving_samples, forgiving_restarts, forgiving_sigma, forgiving_patience,
            callback=callback,
            want_trajectory=want_trajectory, cancel=cancel,
            progress_span=(0.0 if result is None else NEEDLE_SHARE, 1.0))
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
