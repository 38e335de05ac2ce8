"""The population model: who takes a free kick, what he tries, and what comes of it.

A shot from a spot (distance out, across) is, in this model:

1. **The set piece as teams set it**: the league wall (its distance, players
   and shape from the freeze frames, its jump from the literature) and the
   keeper in his usual place (physics/keeper.py).
2. **An intention**: the taker means one of the candidate kicks of KICK_TYPES
   (over the wall into its corner, over the wall to the keeper's side, curled
   round the wall, driven, low), each the kick that hits its target as the
   solver finds it (no keeper: he aims at a spot). How often each is chosen is
   fitted per zone (central or angled, by distance band: `ZONES`), not derived
   from its P(goal): the data say what takers try.
3. **Execution**: the taker's scatter (physics/player.py), one standard
   deviation per launch term, fitted axis by axis (elevation, direction, speed,
   and a spin spread in proportion to the spin).
4. **The flight** (physics/flight.py with the bounce), the wall, and the keeper
   who tracks the ball (physics/core/tracking.py); his save is a probability of
   his margin (physics.keeper.KeeperProfile.save_probability).

Each copy ends in one of the FINE classes: the five outcomes a coach reads,
with the side of the goal (the wall's, the middle, the keeper's) for goals and
saves, and over or wide (by side) for misses, which is what the shipped shots'
end points (`end_y_m`, `end_z_m`) say of each real kick.

Every spot of a grid (`Grid`) is flown once under a wide proposal scatter; the
fit reweights those copies for any scatter (importance sampling with the same
draws everywhere, so the likelihood is a smooth function of the terms) and
judges the would-be goals for any keeper, so it flies nothing again. A shot's
probabilities come from its spot's neighbours on the grid (bilinear in
distance and |across|: the model is left-right symmetric, it has no footedness).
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
from physics.pitch import GOAL_HALF_WIDTH_M, GOAL_HEIGHT_M, WALL_DISTANCE_M
from physics.player import Scatter
from physics.realism.data import CLASSES, GOAL, SAVED, Shots
from physics.scenario import PLAYER_WIDTH_M, Scenario
from physics.setpiece import OUTSIDE_POST_M, free_kick_from

N_CLASSES = len(CLASSES)
# The fine classes of a copy and of a real shot: the five outcomes, with where
# a goal or a save crossed the line (POSITIONS: the middle; on the wall's or the
# keeper's side, inside or near the post, and near the post low or high: real
# keepers save 93 % of what crosses the middle and about half of what goes into
# a top corner, docs/realism.md) and, for misses, over the bar between the posts
# or wide of the wall's or the keeper's post.
POSITIONS = ("middle", "wall_inner", "wall_post_low", "wall_post_high", "keeper_inner",
             "keeper_post_low", "keeper_post_high")
N_POS = len(POSITIONS)
# Each position seen from the other side (the wall's side and the keeper's swapped).
MIRROR = np.array([0, 4, 5, 6, 1, 2, 3])
FINE = (*(f"goal_{p}" for p in POSITIONS), *(f"saved_{p}" for p in POSITIONS),
        "blocked", "over", "wide_wall", "wide_keeper", "woodwork")
N_FINE = len(FINE)
F_BLOCKED, F_OVER, F_WIDE_WALL, F_WIDE_KEEPER, F_WOODWORK = range(2 * N_POS, N_FINE)
FINE_TO_CLASS = np.array([GOAL] * N_POS + [SAVED] * N_POS + [
    CLASSES.index("blocked"), CLASSES.index("off_target"), CLASSES.index("off_target"),
    CLASSES.index("off_target"), CLASSES.index("woodwork")])
# The middle of the goal (|y| under 1.5 m of its 3.66 m half), the part near a
# post (|y| from 2.6 m: the last metre), and the height that splits low from high.
MIDDLE_HALF_M = 1.5
POST_M = 2.6
HIGH_M = 1.2
# A shot within 2 m of the centre line has no wall's side worth the name: its
# sides are folded (the wall may stand either way of the middle).
CENTRAL_LATERAL_M = 2.0


def position(y_m: np.ndarray, z_m: np.ndarray, wall_side: np.ndarray) -> np.ndarray:
    """POSITIONS index of crossings at (y, z); wall_side says which are on the
    side of the goal whose post the wall covers."""
    ay = np.abs(y_m)
    high = np.nan_to_num(z_m, nan=0.0) >= HIGH_M
    side = np.where(wall_side, 0, 3)
    pos = np.where(ay < POST_M, side + 1, side + 2 + high.astype(int))
    return np.where(ay < MIDDLE_HALF_M, 0, pos)


# The proposal scatter the grid is flown under (wider than any fitted taker's,
# so that reweighting to a narrower one keeps enough copies): speed m/s, launch
# and azimuth degrees, spin as a fraction of the spin, tilt degrees.
PROPOSAL = Scatter(speed_mps=3.5, launch_deg=5.5, azimuth_deg=3.5, spin_rpm=50.0,
                   tilt_deg=10.0, spin_fraction=0.8)
# The spin's spread has a floor, so that a kick struck with little spin still
# varies in spin (a knuckle ball is not a perfect one): 50 rpm, an estimate, held
# in every fit; on top of it the spread grows in proportion to the spin.
SPIN_FLOOR_RPM = 50.0
# Grid nodes: metres out from the goal line, and |across| from its centre.
DISTANCES_M = (16.0, 18.5, 21.0, 23.5, 26.0, 29.0, 32.0, 36.0, 42.0)
ACROSS_M = (0.0, 3.0, 6.0, 9.0, 13.0, 17.0, 22.0, 28.0)
# Zones a taker's intentions are fitted in: distance bands (m, upper ends) and
# central (within 15 degrees of the centre line) or angled.
ZONE_BANDS_M = (21.5, 27.5, math.inf)
ZONE_CENTRAL_DEG = 15.0
ZONES = tuple(f"{b}-{a}" for b in ("close", "mid", "far") for a in ("central", "angled"))
# Monte Carlo smoothing of a shot's probabilities: a share EPS spread evenly, so
# that an outcome no copy met is unlikely, not impossible, for the likelihood.
EPS = 0.01


def zone_of(distance_m: float, across_m: float) -> int:
    """Index into ZONES of a spot."""
    band = next(i for i, hi in enumerate(ZONE_BANDS_M) if distance_m < hi)
    angled = abs(math.degrees(math.atan2(across_m, distance_m))) > ZONE_CENTRAL_DEG
    return 2 * band + int(angled)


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
    # Over the wall into its corner, aimed at three heights: takers do not all
    # aim at the goals' median 1.5 m, and the share aimed low (into the wall) or
    # high (over the bar) is what the data fit in each zone.
    KickType("over_low", "over the wall, low into its corner", -(GOAL_HALF_M - AIM_INSIDE_NEAR_M),
             AIM_Z_M - 0.5, (18.0, 32.0), (5.0, 90.0), (0.0, 0.35)),
    KickType("over", "over the wall into its corner", -(GOAL_HALF_M - AIM_INSIDE_NEAR_M),
             AIM_Z_M, (18.0, 32.0), (5.0, 90.0), (0.0, 0.35)),
    KickType("over_high", "over the wall, high into its corner",
             -(GOAL_HALF_M - AIM_INSIDE_NEAR_M + 0.2), AIM_Z_M + 0.55, (18.0, 32.0),
             (5.0, 90.0), (0.0, 0.35)),
    # Over the wall, to the keeper's side: launched high enough to clear it.
    KickType("over_far", "over the wall to the keeper's side", GOAL_HALF_M - AIM_INSIDE_FAR_M,
             AIM_Z_M + 0.1, (18.0, 32.0), (5.0, 90.0), (0.17, 0.35)),
    # Round the wall: flatter, bent round its end to the keeper's side.
    KickType("round", "curled round the wall", GOAL_HALF_M - AIM_INSIDE_FAR_M, AIM_Z_M - 0.3,
             (18.0, 32.0), (20.0, 90.0), (0.0, 0.17)),
    KickType("driven", "driven over the wall", 1.2, AIM_Z_M + 0.1,
             (25.0, 35.0), (0.0, 15.0), (0.0, 0.35)),
    KickType("low", "low, round the wall", GOAL_HALF_M - AIM_INSIDE_FAR_M - 0.2, 0.35,
             (20.0, 32.0), (0.0, 60.0), (-0.05, 0.15)),
)
N_KINDS = len(KICK_TYPES)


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


def wall_sign(s: Scenario) -> float:
    """+1 or -1: the side of the goal (sign of y) whose post the wall covers."""
    return -keeper_side(s)


def fine_classes(scenario: Scenario, outcomes: np.ndarray, ends_m: np.ndarray) -> np.ndarray:
    """The FINE class of each copy before the keeper (a would-be goal in its goal
    bin: the keeper's save is judged afterwards). A ball short of the line, or
    into the side netting from behind it, counts as wide of the post on its side."""
    cat = categorise(scenario, outcomes, ends_m)
    names = np.array(CATEGORIES)[cat]
    y = ends_m[:, 1]
    wall_side = y * wall_sign(scenario) > 0.0
    out = np.where(wall_side, F_WIDE_WALL, F_WIDE_KEEPER)
    out[names == "over"] = F_OVER
    out[names == "wall"] = F_BLOCKED
    # The frame: a post or the bar as it crosses the line.
    out[(names == "frame") & (ends_m[:, 0] > -0.05)] = F_WOODWORK
    goal = names == "goal"
    out[goal] = position(y, ends_m[:, 2], wall_side)[goal]
    return out


@dataclass
class Flown:
    """The grid flown under one scatter: per spot and candidate, each copy's fine
    class before the keeper, and the path rows of those that would score."""

    scatter: Scatter
    normals: np.ndarray  # (n, 5) the draws, the same for every spot and candidate
    fine: np.ndarray  # (spots, kinds, n)
    spins_rpm: np.ndarray  # (spots, kinds) each candidate's spin
    goal_rows: np.ndarray  # (g, P_COLS) path rows of the would-be goals
    goal_index: np.ndarray  # (g, 3) spot, kind, copy of each


def fly_grid(grid: Grid, scatter: Scatter, n: int, seed: int = 0,
             reach_m: float | None = None) -> Flown:
    """Every candidate of every spot flown n times under `scatter` (common draws
    across spots and candidates), against the wall reaching reach_m (default the
    grid's) above the one the kicks were chosen for."""
    reach = grid.reach_m if reach_m is None else reach_m
    normals = standard_normals(n, seed)
    k = grid.candidates.shape[1]
    fine = np.empty((grid.n_spots, k, n), dtype=np.int64)
    rows, index = [], []
    for i, spot in enumerate(grid.scenarios):
        s = reaching(spot, reach)
        copies = np.vstack([
            genes_from_terms(perturbed_terms(terms_array(Kick.from_genes(g), s), scatter,
                                             normals), s)
            for g in grid.candidates[i]])
        batch = fly_on(s, line_params(s), copies)
        cls = fine_classes(s, batch.outcomes, batch.ends_m)
        fine[i] = cls.reshape(k, n)
        goal = np.flatnonzero(cls < N_POS)
        if len(goal):
            sub = None if batch.bounce is None else {
                key: v[goal] for key, v in batch.bounce.items()}
            rows.append(K.paths(copies[goal], batch.ends_m[goal], batch.times_s[goal],
                                batch.end_velocities_mps[goal], sub))
            index.append(np.stack([np.full(len(goal), i), goal // n, goal % n], axis=1))
    goal_rows = np.vstack(rows) if rows else np.zeros((0, T.P_COLS))
    goal_index = np.vstack(index) if index else np.zeros((0, 3), dtype=np.int64)
    spins = grid.candidates[..., 4] * 60.0 / (2.0 * math.pi)
    return Flown(scatter=scatter, normals=normals, fine=fine, spins_rpm=spins,
                 goal_rows=goal_rows, goal_index=goal_index)


@dataclass(frozen=True)
class KeeperTerms:
    """The keeper's fitted terms (physics/core/tracking.py, physics/keeper.py)."""

    reaction_s: float
    gain_per_s: float
    lag_s: float
    max_dive_m: float
    shade_m: float = K.DEFAULT_SHADE_M  # where he sets up (physics/keeper.py)

    def apply(self, profile: KeeperProfile) -> KeeperProfile:
        return dataclasses.replace(profile, reaction_s=self.reaction_s,
                                   gain_per_s=self.gain_per_s, lag_s=self.lag_s,
                                   max_dive_m=self.max_dive_m, shade_m=self.shade_m)


def keeper_matrix(grid: Grid, profile: KeeperProfile) -> np.ndarray:
    """(spots, K_COLS) keeper vectors with this profile at every spot."""
    out = np.empty((grid.n_spots, T.K_COLS))
    for i, s in enumerate(grid.scenarios):
        keeper = dataclasses.replace(s.keeper, profile=profile)
        out[i] = K.keeper_vector(K.setup(s, keeper), s)
    return out


def margins(grid: Grid, flown: Flown, profile: KeeperProfile) -> np.ndarray:
    """(g,) the keeper's margin against every would-be goal of `flown`."""
    results = np.empty((len(flown.goal_rows), 4))
    if len(flown.goal_rows) and grid.scenarios[0].keeper is not None:
        T.track_many(keeper_matrix(grid, profile),
                     np.ascontiguousarray(flown.goal_index[:, 0]), flown.goal_rows, results)
        return results[:, 0].copy()
    return np.full(len(flown.goal_rows), -np.inf)


def importance_weights(flown: Flown, target: Scatter) -> np.ndarray:
    """(spots, kinds, n) self-normalised weights that turn the copies flown under
    flown.scatter into copies under `target`. Each term's deviation is its spread
    times the copy's normal (the spin's spread is spin_rpm + spin_fraction x the
    candidate's spin), so the weights are ratios of normal densities."""
    proposal, z = flown.scatter, flown.normals
    log_w = np.zeros(len(z))
    for j, term in ((0, "speed_mps"), (1, "launch_deg"), (2, "azimuth_deg"), (4, "tilt_deg")):
        s0, s1 = getattr(proposal, term), getattr(target, term)
        if s0 == s1:
            continue
        if s1 <= 0.0 or s0 <= 0.0:
            raise ValueError(f"a spread must be positive to reweight ({term})")
        r = s0 / s1
        log_w += math.log(r) - 0.5 * z[:, j] ** 2 * (r * r - 1.0)
    s0 = proposal.spin_rpm + proposal.spin_fraction * np.abs(flown.spins_rpm)
    s1 = target.spin_rpm + target.spin_fraction * np.abs(flown.spins_rpm)
    if np.any(s1 <= 0.0) or np.any(s0 <= 0.0):
        raise ValueError("a spin spread must be positive to reweight (spin_rpm or spin_fraction)")
    r = (s0 / s1)[..., None]
    log_w = log_w[None, None, :] + np.log(r) - 0.5 * z[None, None, :, 3] ** 2 * (r * r - 1.0)
    w = np.exp(log_w - log_w.max(axis=-1, keepdims=True))
    return w / w.sum(axis=-1, keepdims=True)


def fine_probs(flown: Flown, margin_m: np.ndarray, profile: KeeperProfile,
               weights: np.ndarray | None = None) -> np.ndarray:
    """(spots, kinds, N_FINE): each candidate's fine-class shares against a keeper
    whose margins against the would-be goals are margin_m, the copies weighted
    (weights (spots, kinds, n); default: alike)."""
    s, k, n = flown.fine.shape
    w = np.full((s, k, n), 1.0 / n) if weights is None else weights
    flat = (np.arange(s * k)[:, None] * N_FINE + flown.fine.reshape(s * k, n)).ravel()
    out = np.bincount(flat, weights=w.ravel(),
                      minlength=s * k * N_FINE).reshape(s, k, N_FINE)
    if len(margin_m):
        gi = flown.goal_index
        saved = w[gi[:, 0], gi[:, 1], gi[:, 2]] * profile.save_probability(margin_m)
        b = flown.fine[gi[:, 0], gi[:, 1], gi[:, 2]]
        cell = (gi[:, 0] * k + gi[:, 1]) * N_FINE
        moved = np.bincount(cell + b, weights=saved, minlength=s * k * N_FINE)
        moved_to = np.bincount(cell + b + N_POS, weights=saved, minlength=s * k * N_FINE)
        out = out + (moved_to - moved).reshape(s, k, N_FINE)
    return out


def fold(fine: np.ndarray) -> np.ndarray:
    """(..., N_FINE) to (..., 5): the five outcomes a coach reads."""
    out = np.zeros((*fine.shape[:-1], N_CLASSES))
    for f, c in enumerate(FINE_TO_CLASS):
        out[..., c] += fine[..., f]
    return out


def spot_zones(grid: Grid) -> np.ndarray:
    """(spots,) ZONES index of every grid spot."""
    return np.array([zone_of(d, a) for d in grid.distances_m for a in grid.across_m])


def even_choice() -> np.ndarray:
    """(zones, kinds): every candidate alike in every zone."""
    return np.full((len(ZONES), N_KINDS), 1.0 / N_KINDS)


def mix(probs: np.ndarray, choice: np.ndarray, zones: np.ndarray) -> np.ndarray:
    """(spots, F): the taker's shares at each spot, his intention in each zone
    (choice: (zones, kinds), rows summing to 1) mixed in."""
    return np.einsum("sk,skf->sf", choice[zones], probs)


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


def shot_mask(shots: Shots, fine: bool = True) -> np.ndarray:
    """(n, N_FINE) 0/1: the fine classes each real shot's outcome and end point
    allow (its sides folded within CENTRAL_LATERAL_M of the centre line, and for
    a shot without an end point); fine=False: its outcome alone."""
    n = len(shots)
    m = np.zeros((n, N_FINE))
    out = shots.outcome
    for c in range(N_CLASSES):
        m[np.ix_(out == c, FINE_TO_CLASS == c)] = 1.0
    if not fine:
        return m
    ey, ez = shots.end_y_m, shots.end_z_m
    central = np.abs(shots.lateral_m) <= CENTRAL_LATERAL_M
    # The wall covers the post on the ball's side; a central shot is read as if
    # from +y and folded with its mirror image.
    wall_side = ey * np.where(central, 1.0, np.sign(shots.lateral_m)) > 0.0
    rows = np.arange(n)
    known = np.isfinite(ey)
    pos = position(np.nan_to_num(ey), ez, wall_side)
    for base, c in ((0, GOAL), (N_POS, SAVED)):
        r = (out == c) & known
        m[r, base:base + N_POS] = 0.0
        m[rows[r], base + pos[r]] = 1.0
        fold_r = r & central
        m[rows[fold_r], base + MIRROR[pos[fold_r]]] = 1.0
    off = (out == CLASSES.index("off_target")) & known
    over = off & (np.nan_to_num(ez, nan=0.0) > GOAL_HEIGHT_M) & (np.abs(ey) < GOAL_HALF_M)
    wide = off & ~over
    m[off, F_OVER:F_WIDE_KEEPER + 1] = 0.0
    m[over, F_OVER] = 1.0
    m[wide & (wall_side | central), F_WIDE_WALL] = 1.0
    m[wide & (~wall_side | central), F_WIDE_KEEPER] = 1.0
    return m


def shot_probs(spot_probs: np.ndarray, weights: np.ndarray, index: np.ndarray) -> np.ndarray:
    """(n, F) each shot's probabilities from its spot's neighbours, smoothed by EPS."""
    p = np.einsum("nk,nkc->nc", weights, spot_probs[index])
    return (1.0 - EPS) * p + EPS / p.shape[-1]


def masked_log_likelihood(p_fine: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(n,) log P(each shot's fine classes), p_fine (n, N_FINE) already smoothed."""
    return np.log(np.sum(p_fine * mask, axis=1))
