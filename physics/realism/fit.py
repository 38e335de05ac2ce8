"""Fitting the population model to real shots by maximum likelihood.

Each shot's likelihood is the model's probability of what is known of it: its
outcome (goal, saved, blocked, off target, woodwork) and where it ended (the
side of the goal for goals and saves, over the bar or wide of which post for
misses: population.FINE and population.shot_mask).

The terms:

- the taker's scatter, axis by axis (`Terms`): speed (m/s), elevation and
  direction (degrees), spin (a fraction of the spin struck); the axis' tilt is
  held at population.PROPOSAL's 10 degrees, an estimate;
- the keeper's save as a probability of his margin: its softness
  `save_sigma_m` and the share he lets in from well inside his reach, `fumble`;
- the keeper's movement onset, steering gain and reach from his set-up, on a
  small grid (`KEEPER_GRID`; his lag is held at 0.1 s, an estimate);
- the taker's intention in each zone (population.ZONES): how often he tries
  each candidate kick, by EM inside every evaluation.

The grid of spots is flown once under population.PROPOSAL; any scatter is an
importance reweighting of the same copies (population.importance_weights), so
the likelihood is a smooth, deterministic function of the continuous terms and
Nelder-Mead maximises it at each keeper grid point. Parameter uncertainty comes
from bootstrap refits (`bootstrap`), not from a profile cut.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from physics.keeper import KeeperProfile
from physics.player import Scatter
from physics.realism import population as P
from physics.realism.data import Shots

HALF_CHI2_1DOF_95 = 1.920729410347062
# How far a fitted spread may come below the proposal's before the reweighted
# copies run thin (at 0.4 x, a term's weights keep a third of the copies).
MIN_RATIO = 0.4
LAG_S = 0.1  # the keeper's visuomotor lag, held (an estimate: docs/realism.md)
# Choice EM: a small pseudo-count so that a candidate the data reject goes to
# nearly nothing, not to an exact zero that a fold could never revive.
PSEUDO = 0.02
EM_ITERATIONS = 25


@dataclass(frozen=True)
class KeeperGrid:
    """The keeper's grid values."""

    reaction_s: tuple[float, ...] = (0.2, 0.3)
    gain_per_s: tuple[float, ...] = (2.0, 4.0, 8.0)
    max_dive_m: tuple[float, ...] = (3.5,)
    # His shade to the open side (negative: towards the wall's side).
    shade_m: tuple[float, ...] = (0.75, 0.25)
    # How much higher the wall reaches as the ball passes than the wall the kicks
    # were chosen against (heads, a jump timed to the ball): each value is a
    # flight of the grid of its own.
    wall_reach_m: tuple[float, ...] = (0.0, 0.15)

    def points(self) -> list[Point]:
        return [Point(P.KeeperTerms(r, g, LAG_S, d, sh), reach) for reach, r, g, d, sh in
                itertools.product(self.wall_reach_m, self.reaction_s, self.gain_per_s,
                                  self.max_dive_m, self.shade_m)]


@dataclass(frozen=True)
class Point:
    """A grid point of the discrete terms: the keeper's and the wall's reach."""

    keeper: P.KeeperTerms
    wall_reach_m: float


KEEPER_GRID = KeeperGrid()


@dataclass(frozen=True)
class Terms:
    """The continuous terms: the taker's scatter by axis and the keeper's save."""

    speed_mps: float
    launch_deg: float
    azimuth_deg: float
    spin_fraction: float
    save_sigma_m: float
    fumble: float

    NAMES = ("speed_mps", "launch_deg", "azimuth_deg", "spin_fraction", "save_sigma_m",
             "fumble")

    def scatter(self, tilt_deg: float = P.PROPOSAL.tilt_deg) -> Scatter:
        return Scatter(speed_mps=self.speed_mps, launch_deg=self.launch_deg,
                       azimuth_deg=self.azimuth_deg, spin_rpm=P.SPIN_FLOOR_RPM,
                       tilt_deg=tilt_deg, spin_fraction=self.spin_fraction)

    def vector(self) -> np.ndarray:
        """Unbounded coordinates for the optimiser."""
        s0 = _proposal_spreads()
        ratios = np.array([self.speed_mps, self.launch_deg, self.azimuth_deg,
                           self.spin_fraction]) / s0
        return np.array([*np.log(ratios), math.log(self.save_sigma_m),
                         math.log(self.fumble / (1.0 - self.fumble))])

    @staticmethod
    def from_vector(x: np.ndarray) -> Terms:
        s0 = _proposal_spreads()
        sc = s0 * np.exp(x[:4])
        return Terms(*[float(v) for v in sc], save_sigma_m=float(math.exp(x[4])),
                     fumble=float(1.0 / (1.0 + math.exp(-x[5]))))

    def to_json(self) -> dict:
        return {n: round(getattr(self, n), 5) for n in self.NAMES}


def _proposal_spreads() -> np.ndarray:
    p = P.PROPOSAL
    return np.array([p.speed_mps, p.launch_deg, p.azimuth_deg, p.spin_fraction])


START = Terms(speed_mps=1.9, launch_deg=2.5, azimuth_deg=2.5, spin_fraction=0.2,
              save_sigma_m=0.5, fumble=0.05)


class Model:
    """The grid flown under the proposal once per wall reach, ready to be judged
    for any terms: the keeper's margins at every grid point are computed once."""

    def __init__(self, grid: P.Grid, flown: dict[float, P.Flown], body: KeeperProfile,
                 points: list[Point] | None = None):
        self.grid, self.flown, self.body = grid, flown, body
        self.points = points or [p for p in KEEPER_GRID.points() if p.wall_reach_m in flown]
        self.zones = P.spot_zones(grid)
        self._margins: dict[Point, np.ndarray] = {}

    @staticmethod
    def fly(grid: P.Grid, body: KeeperProfile, n: int, seed: int = 0,
            keeper_grid: KeeperGrid = KEEPER_GRID) -> Model:
        flown = {r: P.fly_grid(grid, P.PROPOSAL, n, seed, reach_m=r)
                 for r in keeper_grid.wall_reach_m}
        return Model(grid, flown, body, keeper_grid.points())

    def margins(self, pt: Point) -> np.ndarray:
        if pt not in self._margins:
            self._margins[pt] = P.margins(self.grid, self.flown[pt.wall_reach_m],
                                          pt.keeper.apply(self.body))
        return self._margins[pt]

    def keeper(self, pt: Point, terms: Terms) -> KeeperProfile:
        return dataclasses.replace(pt.keeper.apply(self.body), save_sigma_m=terms.save_sigma_m,
                                   fumble=terms.fumble)

    def spot_fine(self, terms: Terms, pt: Point) -> np.ndarray:
        """(spots, kinds, N_FINE) at these terms."""
        flown = self.flown[pt.wall_reach_m]
        w = P.importance_weights(flown, terms.scatter())
        return P.fine_probs(flown, self.margins(pt), self.keeper(pt, terms), w)


@dataclass
class Data:
    """Shots on the grid: interpolation weights, spot indices and class masks."""

    shots: Shots
    w: np.ndarray
    idx: np.ndarray
    mask: np.ndarray  # fine: outcome and end point
    mask5: np.ndarray  # the outcome alone

    @staticmethod
    def of(grid: P.Grid, shots: Shots) -> Data:
        w, idx = P.interpolation(grid, shots.distance_m, shots.lateral_m)
        return Data(shots, w, idx, P.shot_mask(shots), P.shot_mask(shots, fine=False))

    def subset(self, rows: np.ndarray) -> Data:
        return Data(self.shots.subset(rows), self.w[rows], self.idx[rows], self.mask[rows],
                    self.mask5[rows])

    def take(self, rows: np.ndarray) -> Data:
        """Rows by index, repeats allowed (a bootstrap resample)."""
        s = self.shots
        shots = Shots(tuple(s.ids[i] for i in rows), tuple(s.season[i] for i in rows),
                      s.lateral_m[rows], s.distance_m[rows], s.outcome[rows],
                      tuple(s.taker[i] for i in rows), s.end_y_m[rows], s.end_z_m[rows])
        return Data(shots, self.w[rows], self.idx[rows], self.mask[rows], self.mask5[rows])


def fit_choice(spot: np.ndarray, zones: np.ndarray, data: Data, choice: np.ndarray | None = None,
               iterations: int = EM_ITERATIONS, mask: np.ndarray | None = None
               ) -> tuple[np.ndarray, float]:
    """The taker's intentions (zones, kinds) that maximise the likelihood of the
    shots given each candidate's fine shares `spot` (spots, kinds, F), by EM; and
    that log-likelihood."""
    m = data.mask if mask is None else mask
    q = np.einsum("njkf,nf->njk", spot[data.idx], m)  # P(what is known | spot j, kind k)
    q = (1.0 - P.EPS) * q + P.EPS * m.sum(axis=1)[:, None, None] / m.shape[1]
    z = zones[data.idx]  # (n, 4)
    pi = P.even_choice() if choice is None else choice.copy()
    for _ in range(iterations):
        num = data.w[:, :, None] * pi[z] * q  # (n, 4, k)
        like = num.sum(axis=(1, 2))
        r = num / like[:, None, None]
        counts = np.zeros_like(pi)
        np.add.at(counts, z.ravel(), r.reshape(-1, r.shape[-1]))
        counts += PSEUDO
        pi = counts / counts.sum(axis=1, keepdims=True)
    like = (data.w[:, :, None] * pi[z] * q).sum(axis=(1, 2))
    return pi, float(np.sum(np.log(like)))


def log_likelihood(model: Model, data: Data, terms: Terms, kp: Point,
                   choice: np.ndarray | None = None) -> tuple[float, np.ndarray]:
    spot = model.spot_fine(terms, kp)
    return fit_choice(spot, model.zones, data, choice)[::-1]


@dataclass
class Fit:
    """The maximum-likelihood terms, keeper point and intentions."""

    terms: Terms
    point: Point
    choice: np.ndarray  # (zones, kinds)
    log_likelihood: float
    n_shots: int
    by_point: dict[Point, float] = field(default_factory=dict)

    def spot_fine(self, model: Model) -> np.ndarray:
        return model.spot_fine(self.terms, self.point)

    def spot_probs(self, model: Model) -> np.ndarray:
        """(spots, N_FINE) the taker's shares at every spot, his intentions mixed in."""
        return P.mix(self.spot_fine(model), self.choice, model.zones)

    def predict(self, model: Model, data: Data) -> np.ndarray:
        """(n, N_FINE) each shot's probabilities (smoothed)."""
        return P.shot_probs(self.spot_probs(model), data.w, data.idx)

    def to_json(self) -> dict:
        return {"terms": self.terms.to_json(),
                "keeper": dataclasses.asdict(self.point.keeper),
                "wall_reach_m": self.point.wall_reach_m,
                "choice": {z: dict(zip([k.name for k in P.KICK_TYPES],
                                       [round(float(v), 4) for v in row], strict=True))
                           for z, row in zip(P.ZONES, self.choice, strict=True)},
                "log_likelihood": self.log_likelihood, "n_shots": self.n_shots,
                "by_point": [{**dataclasses.asdict(k.keeper), "wall_reach_m": k.wall_reach_m,
                              "log_likelihood": round(v, 2)}
                             for k, v in sorted(self.by_point.items(), key=lambda kv: -kv[1])]}


def _optimise(model: Model, data: Data, kp: Point, start: Terms,
              choice: np.ndarray | None, max_evaluations: int) -> tuple[Terms, np.ndarray, float]:
    state = {"choice": choice}
    lo = math.log(MIN_RATIO)

    def cost(x: np.ndarray) -> float:
        # Spreads no wider than the proposal's, nor so narrow the copies run thin;
        # sigma 5 cm to 2 m; fumble 0.1-30 %.
        if np.any(x[:4] > 0.0) or np.any(x[:4] < lo) or not (-3.0 < x[4] < 0.7) \
                or not (-7.0 < x[5] < -0.85):
            return 1e9
        t = Terms.from_vector(x)
        ll, pi = log_likelihood(model, data, t, kp, state["choice"])
        state["choice"] = pi
        return -ll

    x0 = np.clip(start.vector(), [lo + 1e-3] * 4 + [-2.99, -6.99], [-1e-3] * 4 + [0.69, -0.86])
    res = minimize(cost, x0, method="Nelder-Mead",
                   options={"maxfev": max_evaluations, "xatol": 1e-3, "fatol": 0.01,
                            "initial_simplex": x0 + np.vstack([np.zeros(6),
                                                               0.15 * np.eye(6)])})
    t = Terms.from_vector(res.x)
    ll, pi = log_likelihood(model, data, t, kp, state["choice"])
    return t, pi, ll


def fit(model: Model, data: Data, start: Fit | None = None, max_evaluations: int = 250,
        points: list[Point] | None = None, progress=None) -> Fit:
    """The best terms at every grid point of the discrete terms, and the best of them."""
    best: Fit | None = None
    by: dict[Point, float] = {}
    pts = points or model.points
    for i, kp in enumerate(pts):
        t0 = start.terms if start is not None else START
        c0 = start.choice if start is not None else None
        t, pi, ll = _optimise(model, data, kp, t0, c0, max_evaluations)
        by[kp] = ll
        if best is None or ll > best.log_likelihood:
            best = Fit(t, kp, pi, ll, len(data.shots))
        if progress is not None:
            progress(i + 1, len(pts))
    assert best is not None
    best.by_point = by
    return best


def bootstrap(model: Model, data: Data, at: Fit, replicates: int, seed: int = 0,
              max_evaluations: int = 120) -> list[Fit]:
    """Refits on resamples of the shots (with replacement), each at the better of
    the two best grid points of `at`, warm-started from it."""
    rng = np.random.default_rng(seed)
    ranked = sorted(at.by_point, key=lambda k: -at.by_point[k])[:2] or [at.point]
    out = []
    for _ in range(replicates):
        rows = rng.integers(0, len(data.shots), len(data.shots))
        out.append(fit(model, data.take(rows), start=at, max_evaluations=max_evaluations,
                       points=ranked))
    return out
