"""The goalkeeper: where he stands, when he moves, how far he gets, what he reads,
and whether he gets a hand to the ball before it crosses the line.

Sources and the estimates behind every number are in docs/keeper.md.

The model, in the goal's frame (x out of the goal, y along the line, z up):

- He starts at (depth, y_k) with his centre of mass at `com_fraction` of his
  height. Before he moves, his hands reach `arm_reach_m` around it.
- Movement onset t_on = reaction_s after the strike, plus occlusion_delay_s when
  the wall hides the ball from his eyes at the strike (Valkanidis et al. 2020).
- After onset his centre of mass travels towards where he reads the ball will
  cross, accelerating uniformly to dive_speed_mps over dive_rise_s, then at that
  speed, at most max_dive_m (far enough to reach it; he does not overrun):

      s(tau) = v tau^2 / (2 T)          tau <= T
             = v T / 2 + v (tau - T)    tau >  T,   capped at max_dive_m.

  Any point of that path could be where he is at tau (he can always go slower),
  so his reachable region at tau is the segment swept so far, widened by his
  arms. The region only grows with tau, so a later onset or a faster ball never
  saves more.
- He reads the crossing point as a mix: `reads_curve` 1 reads the true path,
  0 the path the ball would take without curve (its launch heading held; with no
  wind, drag and gravity do not turn the ball sideways), after Dessing & Craig
  (2010), whose keepers were biased towards the ball's initial heading.
- His margin is the signed distance of the ball (plus its radius) inside his
  reach at his plane x = depth or at the goal line, below the highest point his
  hands reach (max_reach_height_m). A ball that would score is saved with
  probability (1 - fumble) Phi(margin / save_sigma_m) (`save_probability`; a
  sigma of 0 is the hard edge: saved when the margin is positive). The league
  keeper's sigma and fumble are fitted to where real saves and goals crossed
  the line (docs/realism.md).

This layer works after the flight kernels (it reads where and when each flight
crossed the line, and its velocity there), so a scenario without a keeper flies
exactly as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.special import ndtr

from physics.core import tracking as T
from physics.files import KEEPERS_DIR, read_named_json, shipped
from physics.pitch import GOAL_AREA_DEPTH_M
from physics.schema import finite

NO_KEEPER = "none"
DEFAULT_DEPTH_M = 1.0  # off his line; estimate, docs/keeper.md
DEFAULT_SHADE_M = 0.75  # towards the side the wall leaves open; estimate
GOAL_AREA_M = GOAL_AREA_DEPTH_M
EYE_FRACTION = 0.94  # eye height / standing height (anthropometric estimate)

PROFILE_FIELDS = {
    "height_m": (1.4, 2.2),
    "com_fraction": (0.45, 0.65),
    "reaction_s": (0.0, 1.0),
    "occlusion_delay_s": (0.0, 0.5),
    "arm_reach_m": (0.3, 1.5),
    "dive_speed_mps": (0.5, 8.0),
    "dive_rise_s": (0.01, 1.0),
    "max_dive_m": (0.0, 4.0),
    "max_reach_height_m": (1.5, 3.5),
    "reads_curve": (0.0, 1.0),
}
# The tracking terms (physics/core/tracking.py); a profile without them gets the
# league keeper's fitted values (docs/realism.md).
TRACKING_FIELDS = {
    "gain_per_s": (0.5, 60.0),
    "lag_s": (0.0, 0.5),
}
TRACKING_DEFAULTS = {"gain_per_s": 8.0, "lag_s": 0.1}
# The save as a probability of his margin (docs/realism.md): P(save) =
# (1 - fumble) * Phi(margin / save_sigma_m). A sigma of 0 is the hard threshold
# (saved when the margin is positive); the league keeper's sigma and fumble are
# fitted to where real saves and goals crossed the line.
SAVE_FIELDS = {
    "save_sigma_m": (0.0, 2.0),
    "fumble": (0.0, 0.5),
}
SAVE_DEFAULTS = {"save_sigma_m": 0.0, "fumble": 0.0}
# Where he sets up: how far he shades from the ball-to-centre line to the side the
# wall leaves open (negative: towards the wall's side). The league keeper's is
# fitted (docs/realism.md); the freeze frames' median is 0.64 m.
SETUP_FIELDS = {"shade_m": (-2.0, 2.0)}
SETUP_DEFAULTS = {"shade_m": DEFAULT_SHADE_M}


class KeeperError(ValueError):
    """A keeper (profile, file, field or value) that cannot be used, with the field named."""


@dataclass(frozen=True)
class KeeperProfile:
    """What a goalkeeper can do (docs/keeper.md for every number's source)."""

    name: str
    description: str
    height_m: float
    com_fraction: float  # centre of mass height / standing height
    reaction_s: float  # movement onset after the strike, ball in view
    occlusion_delay_s: float  # added to the onset when the wall hides the ball
    arm_reach_m: float  # centre of mass to fingertips, arms out
    dive_speed_mps: float  # peak speed of the centre of mass in a dive
    dive_rise_s: float  # time from onset to that speed
    max_dive_m: float  # farthest the centre of mass travels
    max_reach_height_m: float  # highest the fingertips reach, with a jump
    reads_curve: float  # 1: reads the true path; 0: steers by the ball's current heading
    gain_per_s: float = TRACKING_DEFAULTS["gain_per_s"]  # steering gain towards the read point
    lag_s: float = TRACKING_DEFAULTS["lag_s"]  # visuomotor delay of what he steers by
    save_sigma_m: float = SAVE_DEFAULTS["save_sigma_m"]  # how soft the edge of his reach is
    fumble: float = SAVE_DEFAULTS["fumble"]  # share of balls well inside his reach he lets in
    shade_m: float = SETUP_DEFAULTS["shade_m"]  # to the open side of the ball-to-centre line

    def save_probability(self, margin_m: np.ndarray | float) -> np.ndarray:
        """P(save) of a ball that would score, from his signed margin (positive:
        inside his reach): (1 - fumble) Phi(margin / save_sigma_m); the hard
        threshold when save_sigma_m is 0. The one home of the save rule."""
        m = np.asarray(margin_m, dtype=np.float64)
        if self.save_sigma_m <= 0.0:
            p = (m > 0.0).astype(np.float64)
        else:
            p = ndtr(m / self.save_sigma_m)
        return (1.0 - self.fumble) * p

    def dive_m(self, tau_s: np.ndarray | float) -> np.ndarray:
        """s(tau): how far the centre of mass can have travelled tau after onset."""
        tau = np.maximum(np.asarray(tau_s, dtype=np.float64), 0.0)
        v, rise = self.dive_speed_mps, self.dive_rise_s
        s = np.where(tau <= rise, v * tau * tau / (2.0 * rise), v * rise / 2.0 + v * (tau - rise))
        return np.minimum(s, self.max_dive_m)

    def reach_m(self, tau_s: np.ndarray | float) -> np.ndarray:
        """Farthest the fingertips can be from where his centre of mass started."""
        return self.dive_m(tau_s) + self.arm_reach_m

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "description": self.description}
        out.update({k: getattr(self, k) for k in (*PROFILE_FIELDS, *TRACKING_FIELDS,
                                                  *SAVE_FIELDS, *SETUP_FIELDS)})
        return out


@dataclass(frozen=True)
class Keeper:
    """A keeper in a scenario: his profile, where he starts and what he reads."""

    profile: KeeperProfile
    depth_m: float = DEFAULT_DEPTH_M  # off the line
    offset_m: float | None = None  # y of his start; None: the usual set-up
    reads_curve: float | None = None  # None: the profile's

    @property
    def reads(self) -> float:
        return self.profile.reads_curve if self.reads_curve is None else self.reads_curve

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"profile": self.profile.name, "depth_m": self.depth_m,
                               "offset_m": self.offset_m}
        if self.reads_curve is not None:
            out["reads_curve"] = self.reads_curve
        if self.profile.name not in shipped_keepers():
            out["profile"] = self.profile.to_json()
        return out


# --------------------------------------------------------------------------- reading


def _number(value: Any, path: str, lo: float, hi: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise KeeperError(f"field '{path}' must be a number, got {value!r}")
    if not finite(value):
        raise KeeperError(f"field '{path}' must lie in [{lo:g}, {hi:g}]")
    x = float(value)
    if not lo <= x <= hi:
        raise KeeperError(f"field '{path}' must lie in [{lo:g}, {hi:g}], got {value!r}")
    return x


def _unknown(keys, known, where: str) -> None:
    import difflib

    for key in keys:
        if key not in known:
            near = difflib.get_close_matches(str(key), list(known), n=1)
            hint = f"; did you mean '{near[0]}'?" if near else f" (known: {', '.join(known)})"
            raise KeeperError(f"unknown key '{where}{key}'{hint}")


def profile_from_dict(data: Any, fallback_name: str = "keeper",
                      where: str = "") -> KeeperProfile:
    if not isinstance(data, dict):
        raise KeeperError(f"a keeper profile{' ' + where if where else ''} must be a JSON object")
    prefix = f"{where}." if where else ""
    _unknown(data, ("name", "description", *PROFILE_FIELDS, *TRACKING_FIELDS, *SAVE_FIELDS,
                    *SETUP_FIELDS), prefix)
    values = {}
    for key, (lo, hi) in PROFILE_FIELDS.items():
        if key not in data:
            raise KeeperError(f"missing field '{prefix}{key}'")
        values[key] = _number(data[key], prefix + key, lo, hi)
    for key, (lo, hi) in TRACKING_FIELDS.items():
        values[key] = _number(data.get(key, TRACKING_DEFAULTS[key]), prefix + key, lo, hi)
    for key, (lo, hi) in SAVE_FIELDS.items():
        values[key] = _number(data.get(key, SAVE_DEFAULTS[key]), prefix + key, lo, hi)
    for key, (lo, hi) in SETUP_FIELDS.items():
        values[key] = _number(data.get(key, SETUP_DEFAULTS[key]), prefix + key, lo, hi)
    name = data.get("name", fallback_name)
    if not isinstance(name, str) or not name:
        raise KeeperError(f"field '{prefix}name' must be a non-empty string")
    profile = KeeperProfile(name=name, description=str(data.get("description", "")), **values)
    if profile.max_reach_height_m < profile.height_m:
        raise KeeperError(f"field '{prefix}max_reach_height_m' ({profile.max_reach_height_m}) "
                          f"is below the keeper's height ({profile.height_m})")
    return profile


def load_profile(name_or_path: str) -> KeeperProfile:
    """A shipped profile by name (assets/keepers/NAME.json), else a path to a JSON file."""
    data, path = read_named_json(KEEPERS_DIR, name_or_path, "keeper profile", KeeperError,
                                 [*shipped_keepers(), NO_KEEPER])
    return profile_from_dict(data, fallback_name=path.stem)


def shipped_keepers() -> list[str]:
    return shipped(KEEPERS_DIR)


def keeper_from_dict(data: Any, goal_width_m: float, goal_depth_m: float) -> Keeper | None:
    """The scenario's `keeper` block: null, "none", a profile name, or an object
    {"profile": NAME or {...}, "depth_m", "offset_m", "reads_curve"}."""
    if data is None or data == NO_KEEPER:
        return None
    if isinstance(data, str):
        return Keeper(load_profile(data))
    if not isinstance(data, dict):
        raise KeeperError("field 'keeper' must be null, a profile name or an object")
    _unknown(data, ("profile", "depth_m", "offset_m", "reads_curve"), "keeper.")
    if "profile" not in data:
        raise KeeperError("missing field 'keeper.profile'")
    raw = data["profile"]
    if isinstance(raw, str):
        if raw == NO_KEEPER:
            return None
        profile = load_profile(raw)
    else:
        profile = profile_from_dict(raw, where="keeper.profile")
    # Between his line and the edge of the goal area (5.5 m, Law 1); not behind the line.
    depth = _number(data.get("depth_m", DEFAULT_DEPTH_M), "keeper.depth_m", 0.0, GOAL_AREA_M)
    offset = data.get("offset_m")
    half_w = goal_width_m / 2
    if offset is not None:
        offset = _number(offset, "keeper.offset_m", -half_w, half_w)
    reads = data.get("reads_curve")
    if reads is not None:
        reads = _number(reads, "keeper.reads_curve", 0.0, 1.0)
    return Keeper(profile, depth_m=depth, offset_m=offset, reads_curve=reads)


def resolve(name_or_path: str | None) -> Keeper | None:
    """`--keeper NAME|FILE|none` to a keeper in the usual set-up (None: no keeper)."""
    if name_or_path is None or name_or_path == NO_KEEPER:
        return None
    return Keeper(load_profile(name_or_path))


# --------------------------------------------------------------------------- geometry


@dataclass(frozen=True)
class Setup:
    """A keeper placed in one scenario: his start and his movement onset."""

    keeper: Keeper
    start_xyz_m: tuple[float, float, float]  # his centre of mass at the strike
    onset_s: float
    hidden: bool  # the wall hid the ball from his eyes at the strike

    @property
    def profile(self) -> KeeperProfile:
        return self.keeper.profile


def wall_shadow_m(scenario) -> tuple[float, float] | None:
    """The stretch of the goal line (y from, y to) the wall hides from the ball, seen
    from the ball through the wall's two ends (None: no wall, or one not in front)."""
    w = scenario.wall
    if w is None:
        return None
    bx, by, _ = scenario.ball_position_m
    normal = w.normal_rad((bx, by))
    tx, ty = -math.sin(normal), math.cos(normal)
    ys = []
    for sign in (-1.0, 1.0):
        ex = w.center_xy[0] + sign * w.width_m / 2 * tx
        ey = w.center_xy[1] + sign * w.width_m / 2 * ty
        if bx - ex <= 1e-9:
            return None
        ys.append(by + (ey - by) * bx / (bx - ex))
    return min(ys), max(ys)


def open_side(scenario) -> float:
    """+1 or -1: the side of the goal the wall leaves more of uncovered (0: no wall).
    Judged on the gaps it leaves at each post, not its centre: a wide wall covering
    the near post can have its centre past the middle."""
    shadow = wall_shadow_m(scenario)
    if shadow is None:
        return 0.0
    half_w = scenario.goal_width_m / 2
    left_gap = max(0.0, min(shadow[0], half_w) + half_w)  # uncovered at the -y post
    right_gap = max(0.0, half_w - max(shadow[1], -half_w))  # at the +y post
    if abs(right_gap - left_gap) < 1e-9:
        return 0.0
    return 1.0 if right_gap > left_gap else -1.0


def start_y(scenario, keeper: Keeper) -> float:
    """His sideways start: as set, or the usual set-up: on the line from the ball to
    the goal's centre, shaded his profile's shade_m to the side the wall leaves open."""
    half_w = scenario.goal_width_m / 2
    if keeper.offset_m is not None:
        return float(np.clip(keeper.offset_m, -half_w, half_w))
    bx, by, _ = scenario.ball_position_m
    y = by * keeper.depth_m / bx  # on the ball-to-centre line at his depth
    y += keeper.profile.shade_m * open_side(scenario)
    return float(np.clip(y, -half_w + 0.5, half_w - 0.5))


def ball_hidden(scenario, eye_m: tuple[float, float, float]) -> bool:
    """Whether the standing wall cuts the line of sight from his eyes to the ball
    at the strike (the segment crosses the wall's mid-plane inside its face)."""
    w = scenario.wall
    if w is None:
        return False
    b = np.asarray(scenario.ball_position_m, dtype=np.float64)
    e = np.asarray(eye_m, dtype=np.float64)
    normal = w.normal_rad(tuple(b[:2]))
    n = np.array([math.cos(normal), math.sin(normal)])
    c = np.asarray(w.center_xy, dtype=np.float64)
    de = float((e[:2] - c) @ n)
    db = float((b[:2] - c) @ n)
    if de * db > 0.0 or de == db:
        return False  # both on one side: the wall is not between them
    lam = de / (de - db)
    q = e + lam * (b - e)
    along = float((q[:2] - c) @ np.array([-n[1], n[0]]))
    return abs(along) <= w.width_m / 2 and q[2] <= w.height_m


def setup(scenario, keeper: Keeper) -> Setup:
    """Place the keeper in the scenario and find his movement onset."""
    pr = keeper.profile
    y = start_y(scenario, keeper)
    eye = (keeper.depth_m, y, EYE_FRACTION * pr.height_m)
    hidden = bool(ball_hidden(scenario, eye))
    onset = pr.reaction_s + (pr.occlusion_delay_s if hidden else 0.0)
    return Setup(keeper, (keeper.depth_m, y, pr.com_fraction * pr.height_m), onset, hidden)


# --------------------------------------------------------------------------- the save


@dataclass(frozen=True)
class Judgement:
    """The keeper against a batch of flights."""

    saved: np.ndarray  # (n,) bool: would have scored, and he got a hand to it
    margin_m: np.ndarray  # (n,) signed distance inside his reach (positive: inside)
    read_yz_m: np.ndarray  # (n, 2) where he read each ball would cross his plane
    time_s: np.ndarray  # (n,) when he was judged against each ball
    path: np.ndarray | None = None  # one flight: (m, 3) t, c_y, c_z of his centre of mass
    # (n,) P(save) of each row (0 where the ball would not have scored).
    p_save: np.ndarray | None = None


MISSED_M = -1e3  # the margin of a row not tracked: far outside any reach (no save)


def keeper_vector(st: Setup, scenario) -> np.ndarray:
    """The plain array physics/core/tracking.py reads for this keeper in this scenario."""
    pr = st.profile
    k = np.zeros(T.K_COLS)
    k[T.K_Y], k[T.K_Z] = st.start_xyz_m[1], st.start_xyz_m[2]
    k[T.K_DEPTH] = st.start_xyz_m[0]
    k[T.K_ONSET] = st.onset_s
    k[T.K_GAIN] = pr.gain_per_s
    k[T.K_LAG] = pr.lag_s
    k[T.K_VMAX] = pr.dive_speed_mps
    k[T.K_RISE] = pr.dive_rise_s
    k[T.K_MAXDIVE] = pr.max_dive_m
    k[T.K_ARM] = pr.arm_reach_m
    k[T.K_REACH_H] = pr.max_reach_height_m
    k[T.K_READS] = st.keeper.reads
    k[T.K_RADIUS] = scenario.ball_radius_m
    k[T.K_G] = scenario.gravity_mps2
    k[T.K_BX:T.K_BZ + 1] = scenario.ball_position_m
    return k


def paths(genes: np.ndarray, ends_m: np.ndarray, times_s: np.ndarray,
          velocities_mps: np.ndarray, bounce: dict | None = None) -> np.ndarray:
    """Path rows (physics/core/tracking.py) of flights that ended at ends_m; rows that
    bounced (bounce["mask"]) run strike, first contact, end."""
    genes = np.asarray(genes, dtype=np.float64)
    if bounce is None:
        return T.path_rows(genes, times_s, ends_m, velocities_mps)
    b = bounce["mask"]
    t1 = np.where(b, bounce["t_s"], times_s)
    r1 = np.where(b[:, None], bounce["r_m"], ends_m)
    v1 = np.where(b[:, None], bounce["v_in"], velocities_mps)
    return T.path_rows(genes, t1, r1, v1, bounce, times_s, ends_m, velocities_mps)


def judge(st: Setup, scenario, genes: np.ndarray, scoring: np.ndarray, ends_m: np.ndarray,
          times_s: np.ndarray, velocities_mps: np.ndarray,
          bounce: dict | None = None, draws: np.ndarray | float = 0.5,
          only: np.ndarray | None = None) -> Judgement:
    """Whether the keeper, tracking each ball (physics/core/tracking.py), stops the
    flights that reached the goal line at ends_m (at times_s, with
    velocities_mps); only rows with `scoring` can be saved. Each row's P(save)
    is his profile's `save_probability` of its margin; a row is `saved` where
    that exceeds its draw (uniforms in [0, 1), or 0.5: saved when he more
    likely than not gets to it).

    `only` (a mask): track those rows alone; the others get a margin far outside
    his reach (MISSED_M: no save) and no read. The forgiving search asks for the
    rows that can count, since tracking costs about what the flight did."""
    rows = paths(genes, ends_m, times_s, velocities_mps, bounce)
    results = np.zeros((len(rows), 4))
    results[:, 0] = MISSED_M
    index = np.arange(len(rows)) if only is None else np.flatnonzero(only)
    picked = np.ascontiguousarray(rows[index])
    found = np.empty((len(picked), 4))
    # In parallel, from the thread that flies the batch (the worker or a command):
    # the same discipline as physics.core.kernels.fly_batch, never two threads at once.
    T.track_many(keeper_vector(st, scenario)[None, :], np.zeros(len(picked), dtype=np.int64),
                 picked, found)
    results[index] = found
    margin = results[:, 0]
    p_save = np.where(np.asarray(scoring), st.profile.save_probability(margin), 0.0)
    return Judgement(saved=p_save > draws, margin_m=margin,
                     read_yz_m=results[:, 1:3].copy(), time_s=results[:, 3].copy(),
                     p_save=p_save)


def judge_batch(st: Setup, scenario, genes: np.ndarray, batch, goal_code: int,
                draws: np.ndarray | float = 0.5, only: np.ndarray | None = None) -> Judgement:
    """`judge` on a physics.flight.BatchResult (its bounce, if it has one)."""
    return judge(st, scenario, genes, batch.outcomes == goal_code, batch.ends_m, batch.times_s,
                 batch.end_velocities_mps, getattr(batch, "bounce", None), draws, only)


# --------------------------------------------------------------------------- the pose


def pose(st: Setup, read_yz_m: tuple[float, float], t_s: float,
         path: np.ndarray | None = None) -> dict[str, tuple]:
    """Where he is at t_s: his centre of mass (from his tracked `path`, rows t,
    c_y, c_z, when given) and the hand nearer the point he read, for the app's
    figure (metres, goal frame)."""
    pr = st.profile
    a = np.array(st.start_xyz_m[1:])
    if path is not None and len(path):
        com = np.array([np.interp(t_s, path[:, 0], path[:, 1]),
                        np.interp(t_s, path[:, 0], path[:, 2])])
    else:
        com = a.copy()
    to_read = np.asarray(read_yz_m, dtype=np.float64) - com
    dist = float(np.linalg.norm(to_read))
    d = to_read / dist if dist > 1e-9 else np.array([0.0, 1.0])
    travel = float(np.linalg.norm(com - a))
    # Arms extend towards the ball as he dives; fully out once he is under way.
    extend = float(np.clip((t_s - st.onset_s) / max(pr.dive_rise_s, 1e-3), 0.0, 1.0))
    hand = com + d * min(pr.arm_reach_m * (0.35 + 0.65 * extend), max(dist, 0.0) + 0.05)
    x = st.start_xyz_m[0]
    moved = com - a
    lean_rad = math.atan2(moved[0], moved[1]) if travel > 0.05 else 0.0  # from upright
    return {"com_m": (x, float(com[0]), float(com[1])),
            "hand_m": (x, float(hand[0]), float(hand[1])),
            "lean_rad": (lean_rad,), "travel_m": (travel,)}


def judge_flight(scenario, flight) -> tuple[Setup, Judgement] | None:
    """The scenario's keeper against one flown kick (physics.flight.Flight), or None
    without a keeper. The flight's outcome is the kernel's; `saved` says whether
    he stops a ball that would have scored."""
    if scenario.keeper is None:
        return None
    st = setup(scenario, scenario.keeper)
    genes = np.asarray(flight.kick.genes(), dtype=np.float64)[None, :]
    bounce = getattr(flight, "bounce", None)
    rows = paths(genes, flight.end_m[None, :], np.array([flight.t_s]),
                 flight.velocities_mps[-1:], bounce)
    result = np.empty(4)
    path = np.empty((int(flight.t_s / T.DT_S) + 4, 3))
    n = T.track_lane(keeper_vector(st, scenario), rows[0], result, path)
    scoring = flight.outcome in ("goal", "saved")
    p_save = float(st.profile.save_probability(result[0])) if scoring else 0.0
    j = Judgement(saved=np.array([p_save > 0.5]), margin_m=result[0:1].copy(),
                  read_yz_m=result[None, 1:3].copy(), time_s=result[3:4].copy(),
                  path=path[:n].copy(), p_save=np.array([p_save]))
    return st, j
