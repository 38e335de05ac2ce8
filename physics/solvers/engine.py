"""One engine for every inverse solver and every objective: an ask/tell loop with a
per-generation callback, cancellation and one budget (evaluations, generations,
seconds, a target cost).

An optimizer follows a small pycma-like protocol: `ask()` returns an (n, 8)
array of kicks, `tell(genes, batch)` takes what the objective made of them,
`stop()` returns the optimizer's own stop reasons (empty while it goes on), and
`best` holds the best kick seen. An objective turns a batch of kicks into a
BatchResult whose `costs` the optimizer minimises (physics/solvers/objectives.py).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from physics import limits
from physics.chance import Robustness
from physics.core import layout
from physics.flight import BatchResult, Flight, simulate
from physics.kick import Kick
from physics.scenario import Scenario

# Ceilings on any budget, whoever asks (CLI, scenario, app): a solve that could
# run for days, or allocate without bound, is refused with the limit named. One
# table holds them (physics/limits.py).
MAX_EVALUATIONS = limits.MAX_EVALUATIONS
MAX_GENERATIONS = limits.MAX_GENERATIONS
MAX_SECONDS = limits.MAX_SOLVE_SECONDS


class SolverError(ValueError):
    """Settings that no solver can run with, with the setting named."""


@dataclass(frozen=True)
class Budget:
    """When a solve stops: the first limit reached (None: no such limit)."""

    evaluations: int | None = None  # kicks evaluated by the objective
    generations: int | None = None  # ask/tell rounds
    seconds: float | None = None
    target_cost: float | None = None  # stop once a goal costs at most this

    def __post_init__(self) -> None:
        for name, ceiling in (("evaluations", MAX_EVALUATIONS),
                              ("generations", MAX_GENERATIONS)):
            v = getattr(self, name)
            if v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 1 <= v <= ceiling:
                raise SolverError(f"{name} must be a whole number in [1, {ceiling:,}], got {v!r}")
        if self.seconds is not None and not (0 < self.seconds <= MAX_SECONDS):
            raise SolverError(f"seconds must lie in (0, {MAX_SECONDS:g}], got {self.seconds!r}")
        if self.target_cost is not None and not self.target_cost >= 0:
            raise SolverError(f"target cost must not be negative, got {self.target_cost!r}")

    def fraction(self, evaluations: int, generations: int, seconds: float) -> float:
        """How much of the budget is spent, 0-1 (for progress bars)."""
        parts = [0.0]
        if self.evaluations:
            parts.append(evaluations / self.evaluations)
        if self.generations:
            parts.append(generations / self.generations)
        if self.seconds:
            parts.append(seconds / self.seconds)
        return float(min(max(parts), 1.0))


@dataclass
class Best:
    """The best kick seen so far (raw genes; directions are normalised on use)."""

    genes: np.ndarray | None = None
    cost: float = float("inf")
    outcome: int = -1
    score: float | None = None  # the objective's chance of scoring, where it has one

    def offer(self, genes: np.ndarray, batch: BatchResult, costs: np.ndarray | None = None
              ) -> bool:
        costs = batch.costs if costs is None else costs
        i = int(np.argmin(costs))
        if costs[i] < self.cost:
            self.genes = genes[i].copy()
            self.cost = float(costs[i])
            self.outcome = int(batch.outcomes[i])
            self.score = None if batch.scores is None else float(batch.scores[i])
            return True
        return False


class Optimizer(Protocol):
    best: Best

    def ask(self) -> np.ndarray: ...

    def tell(self, genes: np.ndarray, batch: BatchResult) -> None: ...

    def stop(self) -> dict[str, object]: ...


class Objective(Protocol):
    name: str

    def __call__(self, genes: np.ndarray) -> BatchResult: ...


@dataclass(frozen=True)
class Progress:
    """What a callback receives after every generation."""

    generation: int
    evaluations: int
    best_kick: Kick
    best_cost: float
    best_outcome: str
    population_mean_cost: float  # mean over the generation's finite costs
    seconds: float
    trajectory: Flight | None  # the best kick's flight, when asked for
    objective: str = "needle"
    stage: str = "needle"  # which part of the solve: "needle", then "forgiving"
    best_score: float | None = None  # smoothed P(goal) of the best kick (forgiving)
    fraction: float = 0.0  # of the whole solve's budget, 0-1


@dataclass(frozen=True)
class Result:
    kick: Kick
    cost: float
    outcome: str
    flight: Flight
    evaluations: int
    generations: int
    seconds: float
    stop_reasons: dict[str, object]
    history_best: np.ndarray  # best-so-far cost per generation
    history_mean: np.ndarray  # population mean cost per generation
    history_generation_best: np.ndarray = field(default_factory=lambda: np.zeros(0))
    objective: str = "needle"
    needle: Kick | None = None  # the point-target kick a forgiving solve started from
    robustness: Robustness | None = None  # under the player's scatter, held-out draws
    needle_robustness: Robustness | None = None  # the needle kick on the same draws

    @property
    def scored(self) -> bool:
        return self.outcome == "goal"

    @property
    def p_goal(self) -> float | None:
        return None if self.robustness is None else self.robustness.p_goal


def run(
    optimizer: Optimizer,
    objective: Objective,
    scenario: Scenario,
    budget: Budget,
    *,
    callback: Callable[[Progress], None] | None = None,
    want_trajectory: Callable[[], bool] | None = None,
    cancel: threading.Event | None = None,
    stage: str | None = None,
    progress_span: tuple[float, float] = (0.0, 1.0),
) -> Result:
    """Drive an optimizer on an objective to a Result.

    The kicks are flown by the parallel batch kernel, which releases the GIL.
    Call this from one thread at a time (numba's default threading layer must not
    enter a parallel kernel from two threads at once).
    """
    t0 = time.perf_counter()
    evaluations = 0
    generation = 0
    hist_best: list[float] = []
    hist_mean: list[float] = []
    hist_gen_best: list[float] = []
    reasons: dict[str, object] = {}
    lo, hi = progress_span
    while True:
        if cancel is not None and cancel.is_set():
            reasons["cancelled"] = True
            break
        genes = optimizer.ask()
        if budget.evaluations is not None and evaluations + len(genes) > budget.evaluations:
            # A partial generation would confuse the optimizer: stop short instead.
            reasons["max_evaluations"] = budget.evaluations
            break
        batch = objective(genes)
        evaluations += len(genes)
        optimizer.tell(genes, batch)
        generation += 1
        finite = batch.costs[np.isfinite(batch.costs)]
        mean = float(finite.mean()) if finite.size else float("inf")
        best = optimizer.best
        hist_best.append(best.cost)
        hist_mean.append(mean)
        hist_gen_best.append(float(batch.costs.min()) if batch.costs.size else float("inf"))
        elapsed = time.perf_counter() - t0
        if callback is not None and best.genes is not None:
            best_kick = Kick.from_genes(best.genes)
            flight = None
            if want_trajectory is not None and want_trajectory():
                flight = simulate(scenario, best_kick)
            spent = budget.fraction(evaluations, generation, elapsed)
            callback(Progress(
                generation=generation,
                evaluations=evaluations,
                best_kick=best_kick,
                best_cost=best.cost,
                best_outcome=layout.OUTCOMES[best.outcome],
                population_mean_cost=mean,
                seconds=elapsed,
                trajectory=flight,
                objective=objective.name,
                stage=stage or objective.name,
                best_score=best.score,
                fraction=lo + (hi - lo) * spent,
            ))
        own = optimizer.stop()
        if own:
            reasons.update(own)
        if (budget.target_cost is not None and best.cost <= budget.target_cost
                and best.outcome == layout.GOAL):
            reasons["target_cost"] = budget.target_cost
        if budget.generations is not None and generation >= budget.generations:
            reasons["max_generations"] = budget.generations
        if budget.evaluations is not None and evaluations >= budget.evaluations:
            reasons["max_evaluations"] = budget.evaluations
        if cancel is not None and cancel.is_set():
            reasons["cancelled"] = True
        if budget.seconds is not None and elapsed >= budget.seconds:
            reasons["time_budget_s"] = budget.seconds
        if reasons:
            break
    seconds = time.perf_counter() - t0
    best = optimizer.best
    if best.genes is None:
        raise SolverError("the solve was stopped before any kick was flown"
                          + (" (cancelled)" if reasons.get("cancelled") else ""))
    kick = Kick.from_genes(best.genes)
    flight = simulate(scenario, kick)
    return Result(
        kick=kick,
        cost=flight.cost if objective.name == "needle" else best.cost,
        outcome=flight.outcome,
        flight=flight,
        evaluations=evaluations,
        generations=generation,
        seconds=seconds,
        stop_reasons=reasons,
        history_best=np.array(hist_best),
        history_mean=np.array(hist_mean),
        history_generation_best=np.array(hist_gen_best),
        objective=objective.name,
    )
