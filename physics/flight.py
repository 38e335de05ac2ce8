"""Flying kicks: one kick with its trajectory (for display), or a population
(for the solvers). Both go through `physics.core.kernels.fly`."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numba
import numpy as np

from physics.core import bounce, kernels, layout
from physics.kick import Kick
from physics.scenario import Scenario


@dataclass(frozen=True)
class Crossing:
    """Where and when the ball's centre crosses the goal line (x = 0)."""

    y_m: float  # + is the kicker's right
    z_m: float
    speed_mps: float
    t_s: float


@dataclass(frozen=True)
class Flight:
    """One flown kick: samples at each step, and where and why it stopped."""

    kick: Kick
    # goal, saved, wall, net (the frame or the side netting), over, wide, short
    # (stopped before the line), timeout; "ground" only where the model ends a
    # flight at its first contact (the paper's, Remark 6).
    outcome: str
    t_s: float
    end_m: np.ndarray  # (3,)
    cost: float  # eq. (4.1)
    miss_m: float  # |r - T|
    force_evaluations: int
    times_s: np.ndarray  # (n,)
    positions_m: np.ndarray  # (n, 3)
    velocities_mps: np.ndarray  # (n, 3)
    spins_rad_s: np.ndarray  # (n, 3)
    # Where it first met the grass, if it went on (physics/core/bounce.py): mask, t_s,
    # r_m, v_in, v_out as one-row arrays, for the keeper's view of the path.
    bounce: dict | None = None

    @property
    def scored(self) -> bool:
        return self.outcome == "goal"

    @property
    def carry_m(self) -> float | None:
        """Horizontal distance from the strike to the first bounce, if it bounced."""
        if self.bounce is None or not bool(self.bounce["mask"][0]):
            return None
        d = self.bounce["r_m"][0][:2] - self.positions_m[0][:2]
        return float(np.hypot(*d))

    @property
    def total_m(self) -> float:
        """Horizontal distance from the strike to where the flight ended."""
        return float(np.hypot(*(self.end_m[:2] - self.positions_m[0][:2])))

    def crossing(self) -> Crossing | None:
        """Where the ball's centre crosses the goal line: linear interpolation between
        the two samples either side of x = 0 (a few centimetres apart). A flight that
        stops on the line (the stop event) crosses where it stops; one that starts on
        or behind it, where it starts; None if it ends before the line. The one rule
        the scene's speed label, the result card and the benchmarks share."""
        x = self.positions_m[:, 0]
        below = np.nonzero(x <= 0.0)[0]
        if len(below) == 0:
            if abs(self.end_m[0]) >= 1e-6:
                return None
            i = len(x) - 1  # the stop event sits on the line
            return Crossing(float(self.end_m[1]), float(self.end_m[2]),
                            float(np.linalg.norm(self.velocities_mps[i])), float(self.t_s))
        i = int(below[0])
        if i == 0:
            p = self.positions_m[0]
            return Crossing(float(p[1]), float(p[2]),
                            float(np.linalg.norm(self.velocities_mps[0])),
                            float(self.times_s[0]))
        a, b = self.positions_m[i - 1], self.positions_m[i]
        w = a[0] / (a[0] - b[0]) if a[0] != b[0] else 0.0
        p = a + w * (b - a)
        v = self.velocities_mps[i - 1] + w * (self.velocities_mps[i] - self.velocities_mps[i - 1])
        t = self.times_s[i - 1] + w * (self.times_s[i] - self.times_s[i - 1])
        return Crossing(float(p[1]), float(p[2]), float(np.linalg.norm(v)), float(t))


def simulate(scenario: Scenario, kick: Kick, integrator: str | None = None,
             after_grass: bool | None = None) -> Flight:
    """Fly one kick with its full trajectory; against the scenario's keeper, a goal
    he stops becomes "saved" (and costs as a miss in eq. 4.1).

    after_grass: go on after the first ground contact (physics/core/bounce.py); None:
    where the scenario's model does (the measured one). False gives the flight to
    its first contact, the landing a range is measured to (physics/coaching/validation.py).
    """
    if integrator is not None and integrator != scenario.integrator:
        scenario = scenario.replace(integrator=integrator)
    p = scenario.params()
    if after_grass is None:
        after_grass = bounce.applies(scenario)
    if after_grass:
        # A miss ends where it crosses the goal line (over or wide), as a coach
        # names it, not 70 m behind the goal after the bounce.
        p[layout.STOP_AT_LINE] = 1.0
    flight = simulate_params(p, kick)
    if flight.outcome == "ground" and after_grass:
        flight = _after_grass(p, scenario, flight)
    if after_grass:
        flight = _named_miss(scenario, flight)
    if scenario.keeper is None or flight.outcome != "goal":
        return flight
    from physics.keeper import judge_flight

    _, judged = judge_flight(scenario, flight)
    if not judged.saved[0]:
        return flight
    return dataclasses.replace(flight, outcome=layout.Outcome.SAVED.label,
                               cost=flight.cost + scenario.cost_weights[1])


def wide_of_posts(scenario: Scenario, y_m: np.ndarray | float) -> np.ndarray:
    """Whether a ball crossing the goal line at y_m, outside the mouth, is wide of
    the posts (else it went over the bar): the one rule for both names."""
    contact = scenario.ball_radius_m if scenario.contact == "sphere" else 0.0
    return np.abs(np.asarray(y_m)) >= scenario.goal_width_m / 2 + contact


def _named_miss(scenario: Scenario, flight: Flight) -> Flight:
    """A flight stopped at the line outside the mouth is "over" or "wide"; one that
    stopped on the grass before it is "short"."""
    if flight.outcome == layout.Outcome.LINE.label:
        name = "wide" if bool(wide_of_posts(scenario, flight.end_m[1])) else "over"
        return dataclasses.replace(flight, outcome=name)
    if flight.outcome == layout.Outcome.GROUND.label:
        return dataclasses.replace(flight, outcome="short")
    return flight


def _after_grass(p: np.ndarray, scenario: Scenario, flight: Flight) -> Flight:
    """The flight carried on from its first ground contact to the line, the wall
    or a stop (physics/core/bounce.py); the trail gets the rows after the contact."""
    genes = np.asarray(flight.kick.genes(), dtype=np.float64)
    v_in = flight.velocities_mps[-1].copy()
    code, end_m, t_s, v_end, v_out, rows = bounce.continue_trace(
        p, genes, flight.end_m, v_in, flight.t_s, scenario.spin_decay_s)
    k = len(rows)
    first = {"mask": np.array([True]), "t_s": np.array([flight.t_s]),
             "r_m": flight.end_m[None, :].copy(), "v_in": v_in[None, :],
             "v_out": v_out[None, :]}
    last = np.concatenate([[t_s], end_m, v_end])[None, :]
    rows = np.vstack([rows, last]) if code != layout.GROUND or k == 0 else rows
    target = p[layout.TARGET_X : layout.TARGET_Z + 1]
    outcome = layout.OUTCOMES[code]
    gamma = 0.0 if code == layout.GOAL else 1.0
    cost = p[layout.W1] * float(np.linalg.norm(end_m - target)) / p[layout.RADIUS] \
        + p[layout.W2] * gamma
    return dataclasses.replace(
        flight, outcome=outcome, t_s=t_s, end_m=end_m, cost=cost,
        miss_m=float(np.linalg.norm(end_m - target)),
        times_s=np.concatenate([flight.times_s, rows[:, 0]]),
        positions_m=np.vstack([flight.positions_m, rows[:, 1:4]]),
        velocities_mps=np.vstack([flight.velocities_mps, rows[:, 4:7]]),
        spins_rad_s=np.vstack([flight.spins_rad_s, np.repeat(flight.spins_rad_s[-1:],
                                                             len(rows), axis=0)]),
        bounce=first)


def simulate_params(p: np.ndarray, kick: Kick) -> Flight:
    trace = np.zeros((kernels.trace_capacity(p), kernels.TRACE_COLS))
    end = np.zeros(layout.END_COLS)
    code = kernels.fly_one(p, kick.genes(), trace, end)
    rows = int(end[layout.END_ROWS])
    trace = trace[:rows]
    target = p[layout.TARGET_X : layout.TARGET_Z + 1]
    end_m = end[:3].copy()
    return Flight(
        kick=kick,
        outcome=layout.OUTCOMES[code],
        t_s=float(end[layout.END_T]),
        end_m=end_m,
        cost=float(end[layout.END_COST]),
        miss_m=float(np.linalg.norm(end_m - target)),
        force_evaluations=int(end[layout.END_EVALS]),
        times_s=trace[:, 0].copy(),
        positions_m=trace[:, 1:4].copy(),
        velocities_mps=trace[:, 4:7].copy(),
        spins_rad_s=trace[:, 7:10].copy(),
    )


@dataclass(frozen=True)
class BatchResult:
    costs: np.ndarray  # (n,)
    outcomes: np.ndarray  # (n,) int codes of physics.core.layout.OUTCOMES
    ends_m: np.ndarray  # (n, 3)
    times_s: np.ndarray  # (n,)
    force_evaluations: int
    end_velocities_mps: np.ndarray | None = None  # (n, 3) where each flight stopped
    scores: np.ndarray | None = None  # (n,) an objective's smoothed P(goal), where it has one
    bounce: dict | None = None  # first ground contacts (physics/core/bounce.py)


def fly_on(scenario: Scenario, p: np.ndarray, genes: np.ndarray) -> BatchResult:
    """fly_population, then rows that met the grass carried on (physics/core/bounce.py)
    where the scenario's model does so."""
    batch = fly_population(p, genes)
    if not bounce.applies(scenario):
        return batch
    outcomes, ends, times, vel, first = bounce.continue_batch(
        p, np.ascontiguousarray(genes, dtype=np.float64), batch.outcomes, batch.ends_m,
        batch.times_s, batch.end_velocities_mps, scenario.spin_decay_s)
    return dataclasses.replace(batch, outcomes=outcomes, ends_m=ends, times_s=times,
                               end_velocities_mps=vel, bounce=first)


def fly_population(p: np.ndarray, genes: np.ndarray) -> BatchResult:
    """Fly an (n, 8) population of kicks in parallel."""
    genes = np.ascontiguousarray(genes, dtype=np.float64)
    n = genes.shape[0]
    costs = np.empty(n)
    outcomes = np.empty(n, dtype=np.int64)
    ends = np.empty((n, layout.END_COLS))
    kernels.fly_batch(p, genes, costs, outcomes, ends, numba.get_num_threads())
    return BatchResult(
        costs, outcomes, ends[:, layout.END_X : layout.END_Z + 1], ends[:, layout.END_T],
        int(ends[:, layout.END_EVALS].sum()),
        end_velocities_mps=ends[:, layout.END_VX : layout.END_VZ + 1],
    )
