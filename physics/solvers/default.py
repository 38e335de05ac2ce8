"""The default inverse solver: a global CMA-ES with restarts finds a kick that
scores, then the gradient step of the paper's Remark 5 (Gauss-Newton on the end
point) puts it on the target.

Why this shape. Near a valid goal the cost (4.1) is |r - T| / R, and r, where
the flight stops on the goal line, is a smooth function of the kick (piecewise
smooth for Euler, whose stop is the first step end past the line). Three
equations r = T in eight unknowns leave a five-dimensional family of exact
solutions, so a minimum-norm Gauss-Newton step with a finite-difference
Jacobian (eight kicks, flown as one batch) converges in a few iterations where
a population method would spend thousands of kicks closing the last
centimetres. The global phase only has to land in the basin of a valid goal:
CMA-ES (Hansen's defaults) with IPOP restarts, in the unit cube of the search
ranges, does that on every scenario we tried.

A converged kick is then finished on one with no rifle spin, which a foot can
strike (`DefaultSolver._finish_strikeable`, docs/solver.md); if none converges,
the scoring kick is kept and the stop reasons say so.
"""

from __future__ import annotations

from collections.abc import Generator

import numpy as np

from physics.core import layout
from physics.flight import BatchResult
from physics.solvers.cmaes import CMAES
from physics.solvers.engine import Best
from physics.solvers.paper_ga import check_bounds

# Stop once the ball's centre is this close to the target, in units of R
# (1e-6 R is a tenth of a micrometre: far below anything a foot can do).
CONVERGED_COST = 1e-6
# A polish that ends (stalls) this close is accepted too: 1e-4 R is 11 micrometres.
ACCEPT_COST = 1e-4
FD_STEP = 1e-7  # in the unit cube of the search ranges
BOUNDARY_PENALTY = 1e3
# CMA-ES population: larger than Hansen's default of 10 for n = 8, since the
# global phase must find the right basin, not converge in it (the polish does
# that). Each restart doubles it (IPOP), up to 4x: more doublings spend the
# budget on few huge generations. Measured on the paper's scenario, seeds
# 0-499: 24 and up to 4x scored in all 500; 10 and up to 16x in 96 of 100.
POPSIZE0 = 24
MAX_DOUBLINGS = 2
# Stages of the strikeable finish (DefaultSolver._finish_strikeable): enough to
# halve a failing stage four times.
FINISH_STAGES = 6


class DefaultSolver:
    @classmethod
    def for_scenario(cls, bounds: np.ndarray, scenario, rng: np.random.Generator
                     ) -> DefaultSolver:
        """The registry's constructor (physics/solvers/methods.py): aimed at the target."""
        return cls(bounds, scenario.target_m, scenario.ball_radius_m, rng)

    def __init__(self, bounds: np.ndarray, target_m, radius_m: float, rng: np.random.Generator,
                 sigma0: float = 0.3, strikeable: bool = True):
        check_bounds(bounds)
        self.lo = np.asarray(bounds, dtype=np.float64)[:, 0]
        self.width = np.asarray(bounds, dtype=np.float64)[:, 1] - self.lo
        self.free = self.width > 0
        self.target = np.asarray(target_m, dtype=np.float64)
        self.radius = float(radius_m)
        self.rng = rng
        self.sigma0 = sigma0
        self.strikeable = strikeable  # finish on a kick with no rifle spin, if one converges
        self._rifle_left: float | None = None  # finishing: the share of rifle spin kept
        self.best = Best()
        self._offer_to = self.best  # the Best that flown batches are offered to
        self.restarts = 0
        self._reasons: dict[str, object] = {}
        self._program = self._run()
        self._pending = next(self._program)

    # -- the ask/tell protocol over a generator that yields batches of unit-cube points
    def ask(self) -> np.ndarray:
        return self.to_genes(self._pending)

    def tell(self, genes: np.ndarray, batch: BatchResult) -> None:
        self._offer_to.offer(genes, batch)
        try:
            self._pending = self._program.send(batch)
        except StopIteration:
            self._pending = np.clip(self._pending[:1], 0, 1)

    def stop(self) -> dict[str, object]:
        return dict(self._reasons)

    def to_genes(self, u: np.ndarray) -> np.ndarray:
        genes = self.lo + np.clip(u, 0.0, 1.0) * self.width
        return genes if self._rifle_left is None else strikeable(genes, self._rifle_left)

    # -- the method
    def _run(self) -> Generator[np.ndarray, BatchResult, None]:
        n = 8
        base_lam = POPSIZE0
        while True:
            lam = base_lam * 2 ** min(self.restarts, MAX_DOUBLINGS)
            es = CMAES(self.rng.random(n), self.sigma0, lam, self.rng)
            run_best = np.inf
            stall = 0
            polished = False
            while True:
                x = es.ask()
                u = np.clip(x, 0.0, 1.0)
                x[:, ~self.free] = u[:, ~self.free]
                batch = yield u
                penalty = BOUNDARY_PENALTY * np.sum((x - u) ** 2, axis=1)
                es.tell(x, batch.costs + penalty)
                i = int(np.argmin(batch.costs))
                if batch.costs[i] < run_best - 1e-12:
                    run_best = float(batch.costs[i])
                    stall = 0
                else:
                    stall += 1
                if batch.outcomes[i] == layout.GOAL and not polished:
                    u_end = yield from self._polish(u[i], batch.ends_m[i], float(batch.costs[i]))
                    if self.best.cost <= ACCEPT_COST and self.best.outcome == layout.GOAL:
                        if self.strikeable:
                            yield from self._finish_strikeable(u_end)
                        self._reasons["converged"] = self.best.cost
                        yield u[:1]  # the engine stops before flying this
                        return
                    # The basin's best scoring kick cannot reach the target (the
                    # wall or the frame is in the way): look elsewhere.
                    polished = True
                    break
                if (es.sigma < 1e-10 or es.condition() > 1e14
                        or stall > 10 + 30 * n // lam):
                    break
            self.restarts += 1

    def _polish(self, u0: np.ndarray, end0: np.ndarray, cost0: float
                ) -> Generator[np.ndarray, BatchResult, None]:
        """Remark 5: minimum-norm Gauss-Newton on r(u) = T, from a scoring kick; it
        returns the point it ended on."""
        u, end, cost = u0.copy(), end0.copy(), cost0
        free = np.flatnonzero(self.free)
        failures = 0
        for _ in range(40):
            if cost <= CONVERGED_COST:
                return u
            # Forward differences, stepping inward at the box's faces.
            h = np.where(u[free] + FD_STEP <= 1.0, FD_STEP, -FD_STEP)
            probes = np.repeat(u[None, :], len(free), axis=0)
            probes[np.arange(len(free)), free] += h
            batch = yield probes
            jac = ((batch.ends_m - end) / h[:, None]).T  # (3, n_free)
            residual = end - self.target
            candidates = []
            for damping in (0.0, 1e-6, 1e-3):
                step = projected_step(jac, residual, u[free], damping)
                if step is None:
                    continue
                for alpha in (1.0, 0.5, 0.2, 0.05) if damping == 0.0 else (1.0,):
                    cand = u.copy()
                    cand[free] = np.clip(u[free] + alpha * step, 0.0, 1.0)
                    candidates.append(cand)
            if not candidates:
                return u
            trial = np.array(candidates)
            batch = yield trial
            ok = batch.outcomes == layout.GOAL
            costs = np.where(ok, batch.costs, np.inf)
            j = int(np.argmin(costs))
            if costs[j] < cost:
                u, end, cost = trial[j], batch.ends_m[j].copy(), float(costs[j])
                failures = 0
            else:
                failures += 1
                if failures >= 2:
                    return u
        return u

    def _finish_strikeable(self, u0: np.ndarray) -> Generator[np.ndarray, BatchResult, None]:
        """The converged kick's rifle spin taken out (`strikeable`) and the polish run
        again on kicks flown that way. A large rifle part moves the flight too far for
        one step (it can leave the goal), so the rifle part is taken out in stages,
        halving a stage that fails (a continuation). The result replaces the best only
        if it converges with no rifle spin left, so a solve that scored still scores."""
        kept = self.best
        u, left = u0, 1.0  # the share of the rifle part still on the ball
        step = 1.0
        try:
            for _ in range(FINISH_STAGES):
                trial = Best()
                self._offer_to, self._rifle_left = trial, max(left - step, 0.0)
                batch = yield u[None, :]
                u_end = u
                if batch.outcomes[0] == layout.GOAL:
                    u_end = yield from self._polish(u, batch.ends_m[0], float(batch.costs[0]))
                if trial.cost <= ACCEPT_COST and trial.outcome == layout.GOAL:
                    u, left = u_end, self._rifle_left
                    if left == 0.0:
                        self.best = trial
                        self._reasons["strikeable"] = True
                        return
                    step = left  # then try the rest in one go
                else:
                    step /= 2.0
        finally:
            self._offer_to, self._rifle_left = self.best, None
        self.best = self._offer_to = kept
        self._reasons["rifle_spin_kept"] = True  # no strikeable kick reached the target


def strikeable(genes: np.ndarray, rifle_left: float = 0.0) -> np.ndarray:
    """The kicks with their spin axis turned into the plane normal to the launch
    direction: no rifle spin, which no strike gives (with `rifle_left`, that share
    of the axis's component along the launch direction is kept).

    A foot's force on the ball acts roughly along the launch direction, so the spin
    it gives (the contact offset crossed with that force) is at right angles to it.
    Left free, the search found kicks whose axis lay up to 52 degrees out of that
    plane: a flight no player can reproduce, and one whose strike instruction (which
    leaves the rifle part out, physics/kick.py) flies differently. The projection is
    smooth in the search variables, so the Gauss-Newton polish runs on it as it is;
    an axis along the flight itself (measure zero) takes the horizontal normal.
    """
    g = np.array(genes, dtype=np.float64, copy=True)
    n = g[:, 1:4] / np.linalg.norm(g[:, 1:4], axis=1, keepdims=True)
    a = g[:, 5:8]
    p = a - (1.0 - rifle_left) * np.sum(a * n, axis=1, keepdims=True) * n
    size = np.linalg.norm(p, axis=1)
    flat = size < 1e-9 * np.maximum(np.linalg.norm(a, axis=1), 1e-300)
    if flat.any():  # n x z, or x if the flight is vertical
        side = np.cross(n[flat], np.array([0.0, 0.0, 1.0]))
        vertical = np.linalg.norm(side, axis=1) < 1e-9
        side[vertical] = (1.0, 0.0, 0.0)
        p[flat] = side
        size[flat] = np.linalg.norm(side, axis=1)
    # Unit axes: the kernels and Kick normalise anyway, and a unit axis keeps the
    # genes within the usual [-1, 1] of the axis ranges.
    g[:, 5:8] = p / size[:, None]
    return g


def projected_step(jac: np.ndarray, residual: np.ndarray, u: np.ndarray, damping: float
                   ) -> np.ndarray | None:
    """The minimum-norm Gauss-Newton step for J du = -residual, with the variables that
    sit on a face of the unit cube and would step out of it held fixed.

    Clipping a full step instead would throw away part of it at every iteration and
    slow the polish to a crawl whenever the answer lies on a bound (a player's top
    speed, say).
    """
    active = np.ones(len(u), dtype=bool)
    step = np.zeros(len(u))
    for _ in range(len(u)):
        ja = jac[:, active]
        try:
            sa = -ja.T @ np.linalg.solve(ja @ ja.T + damping * np.eye(jac.shape[0]), residual)
        except np.linalg.LinAlgError:
            return None
        ua = u[active]
        blocked = ((ua <= 0.0) & (sa < 0.0)) | ((ua >= 1.0) & (sa > 0.0))
        if not blocked.any():
            step[:] = 0.0
            step[active] = sa
            return step
        idx = np.flatnonzero(active)
        active[idx[blocked]] = False
        if active.sum() < jac.shape[0]:
            return None  # fewer free variables than equations: no exact step
    return None
