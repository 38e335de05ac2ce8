"""P(goal) from a few hundred flights: Monte Carlo with a cross-fitted control variate
(opt-in: `physics.chance.evaluate(..., estimator="control-variate")`).

Measured (docs/benchmarks.md, issue 19): unbiased against 100,000 plain copies, its
intervals cover, but from 300 flights its interval is wider than 2,000 plain copies'
on five of six situations and it takes about as long, so the reports stay plain.

Plain Monte Carlo (physics/chance.py) scores each copy 1 or 0 and needs about
2,000 copies for a 95 % interval of +-2 points. Most of that variance is spent on
copies far from any edge (deep in the net, or well over the bar), whose outcome a
smooth model of the flight predicts for certain. So:

1. Fly n copies (300 in benchmarks/p_goal_estimator.py), each with its trajectory (fly_one),
   and read off the continuous quantities the outcome is decided by: where the ball
   passes the wall's front and back faces (across, height, time), where it crosses
   the goal line (y, z) and the keeper's margin (physics/keeper.py).
2. Fit each quantity as a quadratic function of the copy's five standard-normal
   draws (least squares, 21 terms), and classify any draw with the same rules the
   kernels use (the wall's box and its jump, the posts and bar, the keeper's reach):
   that is the surrogate g(z), a category for every draw, costing microseconds.
3. Estimate each category's share as E[g] (from 32,768 fresh draws, no flights)
   plus the mean of (true - surrogate) over the flown copies:

       P = E[1{g(z) = goal}] + mean_i (1{c_i = goal} - 1{g(z_i) = goal})

   which is unbiased whatever g is: a poor surrogate only makes the residual larger.
   Cross-fitting keeps it so: the copies are split into three folds, and each fold's
   residual uses a surrogate fitted on the other two (never on itself).

The interval is the normal one from the residuals' sample variance, plus the
surrogate mean's own sampling variance. Only a few per cent of the copies disagree
with their surrogate, so the residual variance is floored by (k + 2) / (n + 4), k
the copies that disagree (the variance of a -1/0/1 residual is at most the share
that disagrees; adding two is Agresti and Coull's guard for small counts), so a
lucky run cannot claim a near-zero interval. With too few flights to fit the
surrogate (fewer than MIN_FLIGHTS), `estimate` is plain Monte Carlo with the
Wilson interval, as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from physics.core import bounce, kernels
from physics.core import layout as L
from physics.flight import BatchResult
from physics.intervals import Z_95, wilson_interval

FOLDS = 3
MIN_FLIGHTS = 64  # below this, three folds cannot fit 21 terms: plain Monte Carlo
SURROGATE_DRAWS = 1 << 15  # fresh draws for E[g]: its sd is at most 0.28 points
CHUNK = 512  # copies whose trajectories are held at once


@dataclass(frozen=True)
class Estimate:
    """Shares of each category (index of physics.chance.CATEGORIES) and the 95 %
    interval of the goal share."""

    shares: np.ndarray  # (n_categories,)
    p_goal: float
    ci95: tuple[float, float]
    half_width: float
    disagreeing: int  # copies whose surrogate category differs from their flight's
    method: str  # "control-variate" or "plain"


# --------------------------------------------------------------------------- flights


def fly_traced(scenario, p: np.ndarray, genes: np.ndarray) -> tuple[BatchResult, np.ndarray]:
    """Fly each kick through the kernel with its trajectory (the same flights as
    physics.flight.fly_on, grass included), and return the batch and, per kick,
    where it passes the wall's front and back faces: (n, 6) across (m), height (m)
    and time (s) at each face, NaN without a wall or where the ball never gets there.
    """
    genes = np.ascontiguousarray(genes, dtype=np.float64)
    n = len(genes)
    cap = kernels.trace_capacity(p)
    outcomes = np.empty(n, dtype=np.int64)
    ends = np.empty((n, L.END_COLS))
    faces = np.full((n, 6), np.nan)
    for a in range(0, n, CHUNK):
        b = min(n, a + CHUNK)
        traces = np.zeros((b - a, cap, kernels.TRACE_COLS))
        for i in range(a, b):
            outcomes[i] = kernels.fly_one(p, genes[i], traces[i - a], ends[i])
        if p[L.HAS_WALL] != 0.0:
            faces[a:b] = wall_faces(p, traces, ends[a:b, L.END_ROWS].astype(np.int64))
    batch = BatchResult(ends[:, L.END_COST].copy(), outcomes, ends[:, L.END_X:L.END_Z + 1].copy(),
                        ends[:, L.END_T].copy(), int(ends[:, L.END_EVALS].sum()),
                        end_velocities_mps=ends[:, L.END_VX:L.END_VZ + 1].copy())
    if not bounce.applies(scenario):
        return batch, faces
    out, e, t, v, first = bounce.continue_batch(p, genes, batch.outcomes, batch.ends_m,
                                                batch.times_s, batch.end_velocities_mps,
                                                scenario.spin_decay_s)
    return BatchResult(batch.costs, out, e, t, batch.force_evaluations,
                       end_velocities_mps=v, bounce=first), faces


def wall_frame(p: np.ndarray) -> tuple[float, float, float, float, float]:
    """(cx, cy, nx, ny, sign): the wall's centre and normal, the sign making the
    distance along the normal negative on the ball's side."""
    cx, cy, nx, ny = p[L.WALL_CX], p[L.WALL_CY], p[L.WALL_NX], p[L.WALL_NY]
    u0 = (p[L.BALL_X] - cx) * nx + (p[L.BALL_Y] - cy) * ny
    return cx, cy, nx, ny, (-1.0 if u0 > 0 else 1.0)


def wall_faces(p: np.ndarray, traces: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Across, height, time where each trajectory passes the wall's front and back
    faces, interpolated between the steps; a flight stopped before a face (by the
    wall itself) is carried on along its last velocity, which keeps the quantity
    smooth across the wall's edge (the fit needs it on both sides)."""
    cx, cy, nx, ny, sgn = wall_frame(p)
    x, y, z, t = traces[:, :, 1], traces[:, :, 2], traces[:, :, 3], traces[:, :, 0]
    u = sgn * ((x - cx) * nx + (y - cy) * ny)
    w = -(x - cx) * ny + (y - cy) * nx
    k = np.arange(traces.shape[1])[None, :]
    valid = k < rows[:, None]
    out = np.full((len(traces), 6), np.nan)
    idx = np.arange(len(traces))
    last = np.maximum(rows - 1, 0)
    for f, plane in enumerate((-0.5 * p[L.WALL_THICKNESS], 0.5 * p[L.WALL_THICKNESS])):
        past = valid & (u >= plane)
        found = past.any(axis=1)
        j = np.where(found, np.argmax(past, axis=1), last)
        j0 = np.maximum(j - 1, 0)
        du = u[idx, j] - u[idx, j0]
        frac = np.where(found & (du > 0), (plane - u[idx, j0]) / np.where(du > 0, du, 1.0), 0.0)
        cols = []
        for q in (w, z, t):
            cols.append(q[idx, j0] + frac * (q[idx, j] - q[idx, j0]))
        # Not there: straight on from the last row along its velocity.
        vx, vy, vz = traces[idx, last, 4], traces[idx, last, 5], traces[idx, last, 6]
        vu = sgn * (vx * nx + vy * ny)
        dt = np.where(vu > 1e-9, (plane - u[idx, last]) / np.where(vu > 1e-9, vu, 1.0), np.nan)
        ext = (w[idx, last] + dt * (-vx * ny + vy * nx), z[idx, last] + dt * vz, t[idx, last] + dt)
        for c in range(3):
            out[:, 3 * f + c] = np.where(found, cols[c], ext[c])
    return out


# --------------------------------------------------------------------------- surrogate


def quadratic_design(z: np.ndarray) -> np.ndarray:
    """(m, 21): 1, the five draws, and their 15 products (squares included)."""
    m, d = z.shape
    i, j = np.triu_indices(d)
    return np.hstack([np.ones((m, 1)), z, z[:, i] * z[:, j]])


def fit(design: np.ndarray, y: np.ndarray) -> np.ndarray | None:
    """Least squares with a whisper of ridge (the design is near-orthogonal in the
    draws); None with fewer than twice as many rows as terms."""
    if len(design) < 2 * design.shape[1]:
        return None
    a = design.T @ design
    a[np.diag_indices_from(a)] += 1e-8 * len(design)
    return np.linalg.solve(a, design.T @ y)


def rect_distance(w: np.ndarray, h: np.ndarray, half_w: float, half_h: np.ndarray) -> np.ndarray:
    """Signed distance from (w, h) to a centred rectangle (the wall seen edge-on)."""
    dw = np.abs(w) - half_w
    dh = np.abs(h) - half_h
    out = np.hypot(np.maximum(dw, 0.0), np.maximum(dh, 0.0))
    return out + np.minimum(np.maximum(dw, dh), 0.0)


def wall_top(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    """physics.core.kernels.wall_top, vectorised."""
    jump, duration = p[L.WALL_JUMP_M], p[L.WALL_JUMP_S]
    if jump == 0.0:
        return np.full_like(t, p[L.WALL_HEIGHT])
    u = np.clip(t / duration, 0.0, 1.0)
    return p[L.WALL_HEIGHT] + 4.0 * jump * u * (1.0 - u)


class Surrogate:
    """The fitted quantities and the kernels' rules, as a category for any draw."""

    def __init__(self, scenario, p: np.ndarray, categories: tuple[str, ...]):
        self.p = p
        self.c = {name: i for i, name in enumerate(categories)}
        self.contact = scenario.ball_radius_m if scenario.contact == "sphere" else 0.0
        self.half_w = scenario.goal_width_m / 2
        self.height = scenario.goal_height_m
        self.has_wall = p[L.HAS_WALL] != 0.0
        self.has_keeper = scenario.keeper is not None
        self.beta_wall: np.ndarray | None = None
        self.beta_line: np.ndarray | None = None
        self.fallback = 0  # the category when nothing could be fitted

    def train(self, design: np.ndarray, cat: np.ndarray, faces: np.ndarray,
              line: np.ndarray, reached: np.ndarray, bounced: np.ndarray) -> Surrogate:
        """Fit on flown copies: faces (n, 6) at the wall; line (n, 5): the crossing
        ignoring the grass (y, z; physics.core.bounce's contact carried on), the actual
        crossing after a bounce (y, z) and the keeper's margin."""
        self.fallback = int(np.bincount(cat, minlength=len(self.c)).argmax())
        if self.has_wall:
            ok = np.all(np.isfinite(faces), axis=1)
            self.beta_wall = fit(design[ok], faces[ok])
        # Where the ball would cross ignoring the grass is smooth in the draws; a
        # bounce is a second smooth branch, fitted on its own.
        ok = np.all(np.isfinite(line[:, :2]), axis=1) & (reached | bounced)
        self.beta_line = fit(design[ok], line[ok, :2])
        self.beta_air = fit(design[reached & ~bounced], line[reached & ~bounced, 4:5])
        after = reached & bounced
        self.beta_bounce = fit(design[after], line[after][:, [2, 3, 4]])
        return self

    def classify(self, design: np.ndarray) -> np.ndarray:
        m = len(design)
        if self.beta_line is None or (self.has_wall and self.beta_wall is None):
            return np.full(m, self.fallback)
        c, r = self.c, self.contact
        q = design @ self.beta_line
        y, z = q[:, 0], q[:, 1]
        margin = design @ self.beta_air[:, 0] if self.beta_air is not None else np.zeros(m)
        if self.beta_bounce is not None:
            bounced = z < r  # the path would meet the grass before the line
            b = design[bounced] @ self.beta_bounce
            y, z, margin = y.copy(), z.copy(), margin.copy()
            y[bounced], z[bounced], margin[bounced] = b[:, 0], b[:, 1], b[:, 2]
        cat = np.full(m, c["over"])
        wide = np.abs(y) >= self.half_w + r
        cat[wide] = c["wide"]
        frame = (np.abs(y) < self.half_w + r) & (z < self.height + r) if r > 0 else \
            np.zeros(m, dtype=bool)
        cat[frame] = c["frame"]
        goal = (np.abs(y) <= self.half_w - r) & (z <= self.height - r)
        if r == 0:
            goal &= z >= 0.0
        cat[goal] = c["goal"]
        if self.has_keeper:
            cat[goal & (margin > 0.0)] = c["saved"]
        if self.has_wall:
            f = design @ self.beta_wall
            p = self.p
            blocked = np.zeros(m, dtype=bool)
            half_h = 0.5 * p[L.WALL_HEIGHT]
            for k in (0, 3):
                top = wall_top(p, f[:, k + 2])
                d = rect_distance(f[:, k], f[:, k + 1] - (top - half_h),
                                  0.5 * p[L.WALL_WIDTH], half_h)
                blocked |= d < max(r, 1e-9)
            cat[blocked] = c["wall"]
        return cat


def line_quantities(p: np.ndarray, batch: BatchResult, margin: np.ndarray) -> tuple[
        np.ndarray, np.ndarray]:
    """(n, 5) y, z where each copy would cross the goal line without the grass (its
    first contact carried on as a free flight), y, z where it actually crossed, the
    keeper's margin; and (n,) whether it met the grass first."""
    n = len(batch.outcomes)
    out = np.column_stack([batch.ends_m[:, 1], batch.ends_m[:, 2], batch.ends_m[:, 1],
                           batch.ends_m[:, 2], margin])
    bounced = np.zeros(n, dtype=bool)
    if batch.bounce is not None:
        bounced = np.asarray(batch.bounce["mask"], dtype=bool)
        r, v = batch.bounce["r_m"][bounced], batch.bounce["v_in"][bounced]
        with np.errstate(divide="ignore", invalid="ignore"):
            dt = np.where(v[:, 0] < 0, -r[:, 0] / v[:, 0], np.nan)
        out[bounced, 0] = r[:, 1] + v[:, 1] * dt
        out[bounced, 1] = r[:, 2] + v[:, 2] * dt - 0.5 * p[L.GRAVITY] * dt * dt
    return out, bounced


# --------------------------------------------------------------------------- estimate


def estimate(scenario, p: np.ndarray, normals: np.ndarray, cat: np.ndarray, faces: np.ndarray,
             line: np.ndarray, reached: np.ndarray, bounced: np.ndarray,
             categories: tuple[str, ...], seed: int) -> Estimate:
    """The control-variate estimate from n flown copies.

    normals (n, 5): the copies' draws; cat (n,): their categories (from the flights);
    faces (n, 6): wall-face quantities (fly_traced); line, bounced: from
    `line_quantities`; reached: the copies that got to the goal line; seed: for the
    surrogate's draws.
    """
    n = len(normals)
    n_cat = len(categories)
    goal = categories.index("goal")
    if n < MIN_FLIGHTS:
        shares = np.bincount(cat, minlength=n_cat) / n
        k = int(np.sum(cat == goal))
        lo, hi = wilson_interval(k, n)
        return Estimate(shares, k / n, (lo, hi), (hi - lo) / 2, 0, "plain")
    design = quadratic_design(normals)
    big = quadratic_design(np.random.default_rng([seed, 0x5eed]).standard_normal(
        (SURROGATE_DRAWS, normals.shape[1])))
    fold = np.arange(n) % FOLDS
    mu = np.zeros(n_cat)
    g_goal_big = np.zeros(SURROGATE_DRAWS)
    resid = np.zeros((n, n_cat))
    onehot = np.eye(n_cat)
    for k in range(FOLDS):
        test = fold == k
        train = ~test
        s = Surrogate(scenario, p, categories).train(design[train], cat[train], faces[train],
                                                    line[train], reached[train],
                                                    bounced[train])
        g_big = s.classify(big)
        mu += np.bincount(g_big, minlength=n_cat) / SURROGATE_DRAWS / FOLDS
        g_goal_big += (g_big == goal) / FOLDS
        resid[test] = onehot[cat[test]] - onehot[s.classify(design[test])]
    shares = np.clip(mu + resid.mean(axis=0), 0.0, 1.0)
    r = resid[:, goal]
    disagreeing = int(np.count_nonzero(r))
    var_r = float(np.var(r, ddof=1))
    # Few copies disagree (a few per cent): their sample variance is itself noisy, so
    # it is floored by the disagreeing share with two added (as Agresti-Coull add two
    # successes): an interval that is too short on a lucky run would not be honest.
    var_r = max(var_r, (disagreeing + 2) / (n + 4))
    var = var_r / n + float(np.var(g_goal_big, ddof=1)) / SURROGATE_DRAWS
    half = Z_95 * math.sqrt(var)
    pg = float(shares[goal])
    return Estimate(shares, pg, (max(0.0, pg - half), min(1.0, pg + half)), half, disagreeing,
                    "control-variate")
