"""The population model: who takes a free kick, what he tries, and what comes of it.

A shot from a spot (distance out, across) is, in this model:

1. **The set piece as teams set it**: the league wall (its distance from the
   freeze frames, its size by the coaching rule of physics/setpiece.py, its jump
   from the literature) and the keeper in his usual place (physics/keeper.py).
2. **A choice**: the taker intends one of the candidate kicks of KICK_TYPES (over
   the wall into its corner, curled to the keeper's side, driven, low), each the
   kick that hits its target as the solver finds it (no keeper: he aims at a
   spot). He picks candidate c with probability proportional to
   exp(P(goal | c) / choice_spread): a small spread always takes the best kick,
   a large one any of them.
3. **Execution**: the player's scatter (physics/player.py), here `scale` times
   the base spread BASE_SCATTER, one standard deviation per launch term.
4. **The flight** (physics/flight.py with the bounce, physics/core/bounce.py), the
   wall, and the keeper who tracks the ball (physics/core/tracking.py).

Every spot of a grid (`Grid`) is simulated once per scatter scale; the keeper's
save is judged afterwards for any keeper, so a fit over the keeper's terms flies
nothing again. A shot's outcome probabilities come from its spot's neighbours
on the grid (bilinear in distance and |across|: the model is left-right
symmetric, it has no footedness).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from physics import keeper as K
from physics.chance import (
    CATEGORIES,
    categorise,
    genes_from_terms,
    line_params,
    perturbed_terms,
    standard_normals,
    terms_array,
)
from physics.core import layout as L
from physics.core import tracking as T
from physics.flight import fly_on
from physics.keeper import Keeper, KeeperProfile
from physics.kick import Kick
from physics.pitch import GOAL_HALF_WIDTH_M, WALL_DISTANCE_M
from physics.player import Scatter
from physics.realism.data import CLASSES, GOAL, SAVED, Shots
from physics.scenario import PLAYER_WIDTH_M, Scenario
from physics.setpiece import OUTSIDE_POST_M, free_kick_from

N_CLASSES = len(CLASSES)
# The base spread that `scale` multiplies: the shape of the academy profile's
# estimate (assets/players/academy.json); the fit sets its size.
BASE_SCATTER = Scatter(speed_mps=1.5, launch_deg=2.0, azimuth_deg=2.0, spin_rpm=90.0,
                       tilt_deg=10.0)
# Grid nodes: metres out from the goal line, and |across| from its centre.
DISTANCES_M = (16.0, 18.5, 21.0, 23.5, 26.0, 29.0, 32.0, 36.0, 42.0)
ACROSS_M = (0.0, 3.0, 6.0, 9.0, 13.0, 17.0, 22.0, 28.0)
# Monte Carlo smoothing of a shot's probabilities: a share EPS spread evenly, so
# that an outcome no copy met is unlikely, not impossible, for the likelihood.
EPS = 0.01


@dataclass(frozen=True)
class KickType:
    """A candidate kick: where it is aimed (y on the keeper's side positive,
    z), its speed and spin ranges, and its launch's upward range."""

    name: str
    words: str
    target_side_m: float  # >0: the keeper's side (away from the wall), <0: the wall's
    target_z_m: float
    speed_mps: tuple[float, float]
    spin_rad_s: tuple[float, float]
    up: tuple[float, float]
    # The spin axis' box (None: any axis). Topspin on a ball flying to -x turns
    # its top towards -x: an axis along -y.
    axis: tuple[tuple[float, float], tuple[float, float], tuple[float, float]] | None = None
    # Struck free kicks leave the foot at 25-32 m/s (Asai et al. 2007), and a taker
    # beats the wall with the flattest kick that still dips in: the fastest pace
    # of the ladder that scores (an estimate of how takers choose, docs/realism.md).
    ladder_mps: tuple[float, ...] = (25.0,)


GOAL_HALF_M = GOAL_HALF_WIDTH_M
# Where takers aim, read from where real free kicks cross the line (the shared
# StatsBomb shots, docs/realism.md): the 73 goals cross at a median height of
# 1.46 m (saved shots 1.19 m), and land a median 2.65 m from the goal's centre
# on the wall's side (1.0 m inside the post) and 2.83 m on the keeper's side.
# The keeper's side is aimed further in (1.2 m), since a curler there bends away
# from the goal: an estimate.
AIM_Z_M = 1.5
AIM_INSIDE_NEAR_M = 1.0
AIM_INSIDE_FAR_M = 1.2
KICK_TYPES = (
    KickType("over", "over the wall into its corner", -(GOAL_HALF_M - AIM_INSIDE_NEAR_M),
             AIM_Z_M, (18.0, 32.0), (5.0, 90.0), (0.0, 0.35)),
    KickType("far", "curled to the keeper's side", GOAL_HALF_M - AIM_INSIDE_FAR_M, AIM_Z_M,
             (18.0, 32.0), (5.0, 90.0), (0.0, 0.35)),
    KickType("driven", "driven over the wall", 1.2, AIM_Z_M + 0.1,
             (25.0, 35.0), (0.0, 15.0), (0.0, 0.35)),
    KickType("low", "low, round the wall", GOAL_HALF_M - AIM_INSIDE_FAR_M - 0.2, 0.35,
             (20.0, 32.0), (0.0, 60.0), (-0.05, 0.15)),
)


@dataclass(frozen=True)
class LeagueWall:
    """The wall as league walls stand (docs/realism.md for the numbers)."""

    distance_m: float
    jump_m: float
    players_central: int  # within 15 degrees of the goal's centre line
    players_angled: int  # 15-45 degrees
    players_wide: int  # beyond 45 degrees
    height_m: float = 1.85
    thickness_m: float = 0.4
    # Centre-to-centre spacing of its players and its outer edge beyond the
    # ball-to-near-post line (freeze frames; the defaults are the coaching rule's
    # shoulder-to-shoulder wall of physics/setpiece.py).
    spacing_m: float = PLAYER_WIDTH_M
    outside_post_m: float = OUTSIDE_POST_M
    # How much higher the wall reaches as the ball passes than the wall the taker
    # chooses his kick against (heads, a jump timed to the ball): fitted
    # (physics/realism/fit.py), 0 for the coaching rule's wall.
    reach_m: float = 0.0

    def players(self, distance_m: float, across_m: float) -> int:
        angle = abs(math.degrees(math.atan2(across_m, distance_m)))
        if angle > 45.0:
            return self.players_wide
        return self.players_angled if angle > 15.0 else self.players_central


def spot_scenario(base: Scenario, distance_m: float, across_m: float,
                  wall: LeagueWall | None, keeper: Keeper | None) -> Scenario:
    """The base scenario moved to a spot with the league wall and the keeper."""
    s = base
    if wall is not None and base.wall is not None:
        # Its make (height, thickness, jump); free_kick_from places it.
        s = s.replace(wall=dataclasses.replace(base.wall, thickness_m=wall.thickness_m,
                                               height_m=wall.height_m, jump_m=wall.jump_m,
                                               jump_s=None))
    s = s.replace(keeper=keeper)
    s = free_kick_from(s, (distance_m, across_m),
                       wall_distance_m=wall.distance_m if wall else WALL_DISTANCE_M,
                       wall_players=wall.players(distance_m, across_m) if wall else None,
                       **({"wall_spacing_m": wall.spacing_m,
                           "wall_outside_post_m": wall.outside_post_m} if wall else {}))
    if wall is None:
        s = s.replace(wall=None)
    return s


def keeper_side(s: Scenario) -> float:
    """+1 or -1: the side of the goal (sign of y) away from the wall, which covers
    the near post (the -y post from the middle: physics/setpiece.py)."""
    return -1.0 if s.ball_position_m[1] > 1e-9 else 1.0


def candidate_scenario(s: Scenario, kind: KickType, at_least_mps: float = 0.0) -> Scenario:
    """The spot's scenario aimed at the kick type's target, searched in its ranges
    (no slower than at_least_mps)."""
    side = keeper_side(s)
    target = (0.0, side * kind.target_side_m, kind.target_z_m)
    bx, by, _ = s.ball_position_m
    ratio = (target[1] - by) / bx
    speed = (min(max(kind.speed_mps[0], at_least_mps), kind.speed_mps[1]), kind.speed_mps[1])
    search = dataclasses.replace(
        s.search, speed_mps=speed, spin_rad_s=kind.spin_rad_s,
        direction=((-1.0, -0.8), (ratio - 0.35, ratio + 0.35), kind.up),
        axis=kind.axis or s.search.axis)
    return s.replace(target_m=target, search=search, keeper=None)


def solve_candidates(s: Scenario, seed: int = 0) -> np.ndarray:
    """(len(KICK_TYPES), 8) genes of each candidate kick from this spot."""
    from physics.solvers import solve

    out = np.empty((len(KICK_TYPES), L.N_GENES))
    for i, kind in enumerate(KICK_TYPES):
        for pace in (*kind.ladder_mps, 0.0):
            r = solve(candidate_scenario(s, kind, pace), "default", seed=seed + i,
                      max_evaluations=2000)
            if r.outcome == "goal":
                break
        out[i] = r.kick.genes()
    return out


@dataclass
class Grid:
    """Spots on the grid, their scenarios and candidate kicks."""

    distances_m: tuple[float, ...]
    across_m: tuple[float, ...]
    scenarios: list[Scenario]  # row-major: distance, then across
    candidates: np.ndarray  # (spots, kinds, 8) genes
    # The wall's reach over the scenarios' wall when the copies fly (LeagueWall).
    reach_m: float = 0.0

    @property
    def n_spots(self) -> int:
        return len(self.scenarios)


def build_grid(base: Scenario, wall: LeagueWall | None, keeper: Keeper | None,
               distances_m=DISTANCES_M, across_m=ACROSS_M, seed: int = 0,
               progress=None) -> Grid:
    scenarios, cands = [], []
    total = len(distances_m) * len(across_m)
    for d in distances_m:
        for a in across_m:
            s = spot_scenario(base, d, a, wall, keeper)
            scenarios.append(s)
            cands.append(solve_candidates(s, seed))
            if progress is not None:
                progress(len(scenarios), total)
    return Grid(tuple(distances_m), tuple(across_m), scenarios, np.array(cands),
                reach_m=wall.reach_m if wall is not None else 0.0)


def reaching(s: Scenario, reach_m: float) -> Scenario:
    """The spot's scenario with its wall reaching reach_m higher (the copies fly
    against it; the candidate kicks were chosen against the wall as it stands)."""
    if s.wall is None or reach_m == 0.0:
        return s
    return s.replace(wall=dataclasses.replace(s.wall, height_m=s.wall.height_m + reach_m))


def to_class(scenario: Scenario, outcomes: np.ndarray, ends_m: np.ndarray) -> np.ndarray:
    """The five classes of each copy (before the keeper: a goal is a goal)."""
    cat = categorise(scenario, outcomes, ends_m)
    names = np.array(CATEGORIES)[cat]
    cls = np.full(len(cat), CLASSES.index("off_target"))
    cls[names == "goal"] = GOAL
    cls[names == "saved"] = SAVED
    cls[names == "wall"] = CLASSES.index("blocked")
    # The frame: a post or the bar as it crosses the line; the side netting from
    # behind the line is a miss.
    frame = (names == "frame") & (ends_m[:, 0] > -0.05)
    cls[frame] = CLASSES.index("woodwork")
    return cls


@dataclass
class Flown:
    """One scatter scale flown over the grid: per spot and candidate, the copies'
    classes before the keeper, and the path rows of those that would score."""

    scale: float
    n: int
    classes: np.ndarray  # (spots, kinds, n) before the keeper
    goal_rows: np.ndarray  # (g, P_COLS) path rows of the would-be goals
    goal_index: np.ndarray  # (g, 3) spot, kind, copy of each


def fly_grid(grid: Grid, scale: float, n: int, seed: int = 0,
             base: Scatter | None = None, reach_m: float | None = None) -> Flown:
    """Every candidate of every spot flown n times under scale * base (default
    BASE_SCATTER; common draws across spots and candidates), against the wall
    reaching reach_m (default the grid's) above the one the kicks were chosen for."""
    base = BASE_SCATTER if base is None else base
    reach = grid.reach_m if reach_m is None else reach_m
    scatter = Scatter(*[scale * v for v in base.as_tuple()])
    normals = standard_normals(n, seed)
    k = grid.candidates.shape[1]
    classes = np.empty((grid.n_spots, k, n), dtype=np.int64)
    rows, index = [], []
    for i, spot in enumerate(grid.scenarios):
        s = reaching(spot, reach)
        copies = np.vstack([
            genes_from_terms(perturbed_terms(terms_array(Kick.from_genes(g), s), scatter,
                                             normals), s)
            for g in grid.candidates[i]])
        batch = fly_on(s, line_params(s), copies)
        cls = to_class(s, batch.outcomes, batch.ends_m)
        classes[i] = cls.reshape(k, n)
        goal = np.flatnonzero(cls == GOAL)
        if len(goal):
            sub = None if batch.bounce is None else {
                key: v[goal] for key, v in batch.bounce.items()}
            rows.append(K.paths(copies[goal], batch.ends_m[goal], batch.times_s[goal],
                                batch.end_velocities_mps[goal], sub))
            index.append(np.stack([np.full(len(goal), i), goal // n, goal % n], axis=1))
    goal_rows = np.vstack(rows) if rows else np.zeros((0, T.P_COLS))
    goal_index = np.vstack(index) if index else np.zeros((0, 3), dtype=np.int64)
    return Flown(scale, n, classes, goal_rows, goal_index)


@dataclass(frozen=True)
class KeeperTerms:
    """The keeper's fitted terms (physics/core/tracking.py)."""

    reaction_s: float
    gain_per_s: float
    lag_s: float
    max_dive_m: float

    def apply(self, profile: KeeperProfile) -> KeeperProfile:
        return dataclasses.replace(profile, reaction_s=self.reaction_s,
                                   gain_per_s=self.gain_per_s, lag_s=self.lag_s,
                                   max_dive_m=self.max_dive_m)


def keeper_matrix(grid: Grid, profile: KeeperProfile) -> np.ndarray:
    """(spots, K_COLS) keeper vectors with this profile at every spot."""
    out = np.empty((grid.n_spots, T.K_COLS))
    for i, s in enumerate(grid.scenarios):
        keeper = dataclasses.replace(s.keeper, profile=profile)
        out[i] = K.keeper_vector(K.setup(s, keeper), s)
    return out


def class_probs(grid: Grid, flown: Flown, profile: KeeperProfile) -> np.ndarray:
    """(spots, kinds, 5) outcome shares of every candidate against this keeper."""
    classes = flown.classes.copy()
    if len(flown.goal_rows) and grid.scenarios[0].keeper is not None:
        kmat = keeper_matrix(grid, profile)
        results = np.empty((len(flown.goal_rows), 4))
        spot = np.ascontiguousarray(flown.goal_index[:, 0])
        T.track_many(kmat, spot, flown.goal_rows, results)
        saved = results[:, 0] > 0.0
        gi = flown.goal_index[saved]
        classes[gi[:, 0], gi[:, 1], gi[:, 2]] = SAVED
    counts = np.stack([(classes == c).sum(axis=2) for c in range(N_CLASSES)], axis=2)
    return counts / flown.n


def choice_weights(probs: np.ndarray, spread: float) -> np.ndarray:
    """(spots, kinds) chance of intending each candidate: softmax of its P(goal)
    over `spread` (inf: any candidate alike)."""
    u = probs[..., GOAL]
    if not math.isfinite(spread):
        return np.full(u.shape, 1.0 / u.shape[-1])
    z = (u - u.max(axis=-1, keepdims=True)) / max(spread, 1e-6)
    w = np.exp(z)
    return w / w.sum(axis=-1, keepdims=True)


def mix(probs: np.ndarray, spread: float) -> np.ndarray:
    """(spots, 5): the taker's outcome shares at each spot, his choice included."""
    w = choice_weights(probs, spread)
    return np.einsum("sk,skc->sc", w, probs)


def interpolation(grid: Grid, distance_m: np.ndarray, lateral_m: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear weights (n, 4) and spot indices (n, 4) of each shot on the grid
    (|across|; clamped at the grid's edges)."""
    d = np.asarray(grid.distances_m)
    a = np.asarray(grid.across_m)
    x = np.clip(np.asarray(distance_m, dtype=np.float64), d[0], d[-1])
    y = np.clip(np.abs(np.asarray(lateral_m, dtype=np.float64)), a[0], a[-1])
    i = np.clip(np.searchsorted(d, x) - 1, 0, len(d) - 2)
    j = np.clip(np.searchsorted(a, y) - 1, 0, len(a) - 2)
    fx = (x - d[i]) / (d[i + 1] - d[i])
    fy = (y - a[j]) / (a[j + 1] - a[j])
    na = len(a)
    idx = np.stack([i * na + j, i * na + j + 1, (i + 1) * na + j, (i + 1) * na + j + 1], axis=1)
    w = np.stack([(1 - fx) * (1 - fy), (1 - fx) * fy, fx * (1 - fy), fx * fy], axis=1)
    return w, idx


def shot_probs(spot_probs: np.ndarray, weights: np.ndarray, index: np.ndarray) -> np.ndarray:
    """(n, 5) each shot's outcome probabilities, smoothed by EPS."""
    p = np.einsum("nk,nkc->nc", weights, spot_probs[index])
    return (1.0 - EPS) * p + EPS / N_CLASSES


def log_likelihood(p: np.ndarray, shots: Shots) -> float:
    """Sum over shots of log P(its outcome)."""
    return float(np.sum(np.log(p[np.arange(len(shots)), shots.outcome])))
