"""The ball after it meets the grass: bounces, skids, rolls, until it crosses the
goal line, hits the wall, or stops.

The flight kernels (physics/core/kernels.py) stop a flight at its first ground
contact, as the paper does. With the measured model (the default) a shot that
lands short goes on here instead, so a low or dipping shot can still score, be
saved or go wide. This layer runs after the kernels on the rows that ended on
the ground, like the keeper's save (physics/keeper.py); the paper's scenario
(aero "paper") never comes here, so the reproduction is untouched.

The model (sources and estimates in docs/realism.md, "The ball after the bounce"):

- Normal impact: the vertical speed comes back as e |v_z|, e = RESTITUTION.
- Tangential impact, a thin spherical shell (I = 2/3 m R^2) on a Coulomb surface
  (Cross 2002, "Grip-slip behavior of a bouncing ball"): the friction impulse
  J = min(mu (1 + e) |v_z|, 0.4 |v_c|) opposes the contact point's velocity v_c;
  0.4 = 1 / (1 + m R^2 / I) is the impulse that makes the ball roll.
- Between bounces: gravity and drag with the ball's supercritical C_D; the
  Magnus force is left out (after a bounce the spin is mostly rolling spin,
  which lifts little: an estimate).
- Below ROLL_VZ_MPS of rebound the ball rolls: rolling resistance ROLL_DECEL
  (the FIFA ball-roll test, docs/realism.md) plus drag, until it stops.
- The wall's jump is over by the time a bounced ball reaches it (it lasts
  0.5 s): the wall stands at its standing height here.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from physics.core import layout as L
from physics.core.kernels import JIT

RESTITUTION = 0.6  # vertical, ball on natural grass (docs/realism.md)
FRICTION = 0.5  # ball-grass Coulomb coefficient (docs/realism.md; estimate)
ROLL_DECEL_MPS2 = 0.9  # rolling resistance on grass (docs/realism.md; estimate)
ROLL_VZ_MPS = 0.4  # below this rebound the ball rolls
STOP_SPEED_MPS = 0.3  # slower than this, the ball has stopped
DT_S = 0.004  # step after the bounce, in the air
DT_ROLL_S = 0.02  # step while rolling: the motion is smooth and slow
MAX_BOUNCES = 12
T_AFTER_MAX_S = 6.0  # a rolling ball is followed this long at most
# Columns of the `after` rows: outcome, t, r (3), v (3), v just after the first bounce (3).
A_OUT, A_T, A_RX, A_VX, A_UX = 0, 1, 2, 5, 8
A_COLS = 11


def applies(scenario) -> bool:
    """Whether flights go on after the grass: the measured model (the paper's
    model ends at the first contact, Remark 6)."""
    return scenario.aero == "measured"


@nb.njit(**JIT)
def _wall_inside(p, x, y, z, r):
    if p[L.HAS_WALL] == 0.0 or z > p[L.WALL_HEIGHT] + r:
        return False
    dx = x - p[L.WALL_CX]
    dy = y - p[L.WALL_CY]
    u = dx * p[L.WALL_NX] + dy * p[L.WALL_NY]
    w = -dx * p[L.WALL_NY] + dy * p[L.WALL_NX]
    return abs(u) <= 0.5 * p[L.WALL_THICKNESS] + r and abs(w) <= 0.5 * p[L.WALL_WIDTH] + r


@nb.njit(**JIT)
def _classify(p, y, z, r):
    half_w = 0.5 * p[L.GOAL_WIDTH]
    h = p[L.GOAL_HEIGHT]
    if abs(y) <= half_w - r and z <= h - r:
        return L.GOAL
    if abs(y) < half_w + r and z < h + r:
        return L.NET
    return L.LINE


@nb.njit(**JIT)
def roll_on(p, r0, v0, w0, t0, after, trace, early=True):
    """Carry one ball on from its ground contact at (r0, v0, spin w0, time t0).

    Fills `after` (A_COLS) and, if it has rows, `trace` (t, x, y, z, vx, vy, vz)
    every step; returns the trace rows written. With `early`, a rolling ball that
    cannot reach the line ends where it starts to roll (its outcome is known: the
    Monte Carlo needs no more); without, it is followed until it stops (display).
    """
    radius = p[L.RADIUS]
    g = p[L.GRAVITY]
    area = math.pi * radius * radius
    k_drag = p[L.AIR_DENSITY] * area * p[L.CD_SUPERCRITICAL] / (2.0 * p[L.MASS])
    wind_x, wind_y, wind_z = p[L.WIND_X], p[L.WIND_Y], p[L.WIND_Z]
    x, y, z = r0[0], r0[1], radius
    vx, vy, vz = v0[0], v0[1], v0[2]
    wx, wy = w0[0], w0[1]
    t = t0
    rolling = False
    bounces = 0
    rows = 0
    outcome = L.GROUND
    first = True
    ux = vx
    uy = vy
    uz = vz
    t_end = min(p[L.T_MAX] + T_AFTER_MAX_S, t0 + T_AFTER_MAX_S)
    while True:
        if not rolling and z <= radius and vz < 0.0:
            # A bounce: the normal and the friction impulses (per unit mass).
            vz_in = vz
            vz = -RESTITUTION * vz_in
            cx = vx - radius * wy
            cy = vy + radius * wx
            c = math.sqrt(cx * cx + cy * cy)
            if c > 1e-9:
                j = min(FRICTION * (1.0 + RESTITUTION) * abs(vz_in), 0.4 * c)
                jx = -j * cx / c
                jy = -j * cy / c
                vx += jx
                vy += jy
                wx += 1.5 / radius * jy
                wy += -1.5 / radius * jx
            z = radius
            bounces += 1
            if vz < ROLL_VZ_MPS or bounces >= MAX_BOUNCES:
                vz = 0.0
                rolling = True
            if first:
                ux, uy, uz = vx, vy, vz
                first = False
        # One step: gravity (unless rolling), drag, rolling resistance.
        rx = vx - wind_x
        ry = vy - wind_y
        rz = vz - wind_z
        rel = math.sqrt(rx * rx + ry * ry + rz * rz)
        ax = -k_drag * rel * rx
        ay = -k_drag * rel * ry
        az = -k_drag * rel * rz - g
        if rolling:
            az = 0.0
            vz = 0.0
            sp = math.sqrt(vx * vx + vy * vy)
            if sp > 1e-9:
                ax -= ROLL_DECEL_MPS2 * vx / sp
                ay -= ROLL_DECEL_MPS2 * vy / sp
        if early and rolling and vx >= 0.0 and x > 0.0:
            outcome = L.GROUND  # rolling away from the goal: it stops out here
            break
        if early and rolling and vx < 0.0:
            # Rolling resistance alone stops it within v^2 / 2a (drag only shortens
            # that): one that cannot reach the line is done with.
            sp2 = vx * vx + vy * vy
            if sp2 / (2.0 * ROLL_DECEL_MPS2) * (-vx / math.sqrt(sp2)) < x:
                outcome = L.GROUND
                break
        dt = DT_ROLL_S if rolling else DT_S
        x_prev, y_prev, z_prev = x, y, z
        vx += dt * ax
        vy += dt * ay
        vz += dt * az
        x += dt * vx
        y += dt * vy
        z += dt * vz
        if z < radius and not rolling:
            # Land on the grass within the step (linear in the step).
            frac = (z_prev - radius) / (z_prev - z) if z_prev > z else 1.0
            x = x_prev + frac * (x - x_prev)
            y = y_prev + frac * (y - y_prev)
            z = radius
        t += dt
        if x <= 0.0 < x_prev:
            frac = x_prev / (x_prev - x)
            y = y_prev + frac * (y - y_prev)
            z = z_prev + frac * (z - z_prev)
            x = 0.0
            t -= (1.0 - frac) * dt
            outcome = _classify(p, y, z, radius)
            if outcome == L.LINE and p[L.STOP_AT_LINE] == 0.0:
                outcome = L.GROUND  # past the post: it will not come back
            break
        if _wall_inside(p, x, y, z, radius):
            outcome = L.WALL
            break
        if rows < trace.shape[0]:
            trace[rows, 0] = t
            trace[rows, 1] = x
            trace[rows, 2] = y
            trace[rows, 3] = z
            trace[rows, 4] = vx
            trace[rows, 5] = vy
            trace[rows, 6] = vz
            rows += 1
        if rolling and math.sqrt(vx * vx + vy * vy) < STOP_SPEED_MPS:
            outcome = L.GROUND
            break
        if t >= t_end or x > 200.0:
            outcome = L.GROUND
            break
    after[A_OUT] = outcome
    after[A_T] = t
    after[A_RX] = x
    after[A_RX + 1] = y
    after[A_RX + 2] = z
    after[A_VX] = vx
    after[A_VX + 1] = vy
    after[A_VX + 2] = vz
    after[A_UX] = ux
    after[A_UX + 1] = uy
    after[A_UX + 2] = uz
    return rows


@nb.njit(nogil=True, cache=True, error_model="numpy")
def roll_on_batch(p, starts, after):
    """roll_on for every row of `starts` (n, 10: r, v, w, t); fills after (n, A_COLS)."""
    empty = np.empty((0, 7))
    for i in range(starts.shape[0]):
        roll_on(p, starts[i, 0:3], starts[i, 3:6], starts[i, 6:9], starts[i, 9], after[i],
                empty)


def spin_at(genes: np.ndarray, t_s: np.ndarray, spin_decay_s: float | None) -> np.ndarray:
    """(n, 3) spin vectors of kicks `genes` at times t_s (eq. 4.5's axis and rate,
    decayed as the kernels decay it)."""
    axis = genes[:, 5:8]
    norm = np.linalg.norm(axis, axis=1, keepdims=True)
    w = genes[:, 4:5] * np.divide(axis, norm, out=np.zeros_like(axis), where=norm > 0)
    if spin_decay_s:
        w = w * np.exp(-t_s / spin_decay_s)[:, None]
    return w


def continue_batch(p: np.ndarray, genes: np.ndarray, outcomes: np.ndarray, ends_m: np.ndarray,
                   times_s: np.ndarray, velocities_mps: np.ndarray,
                   spin_decay_s: float | None = None):
    """The rows that ended on the grass, carried on. Returns (outcomes, ends_m,
    times_s, velocities_mps, bounce) where bounce is a dict of the first contact
    (mask, t_s, r_m, v_in, v_out) for the keeper's view of the path."""
    outcomes = outcomes.copy()
    ends_m = ends_m.copy()
    times_s = times_s.copy()
    velocities_mps = velocities_mps.copy()
    mask = outcomes == L.GROUND
    idx = np.flatnonzero(mask)
    bounce = {"mask": mask, "t_s": times_s.copy(), "r_m": ends_m.copy(),
              "v_in": velocities_mps.copy(), "v_out": velocities_mps.copy()}
    if len(idx) == 0:
        return outcomes, ends_m, times_s, velocities_mps, bounce
    starts = np.empty((len(idx), 10))
    starts[:, 0:3] = ends_m[idx]
    starts[:, 3:6] = velocities_mps[idx]
    starts[:, 6:9] = spin_at(genes[idx], times_s[idx], spin_decay_s)
    starts[:, 9] = times_s[idx]
    after = np.empty((len(idx), A_COLS))
    roll_on_batch(p, starts, after)
    outcomes[idx] = after[:, A_OUT].astype(np.int64)
    ends_m[idx] = after[:, A_RX:A_RX + 3]
    times_s[idx] = after[:, A_T]
    velocities_mps[idx] = after[:, A_VX:A_VX + 3]
    bounce["v_out"][idx] = after[:, A_UX:A_UX + 3]
    return outcomes, ends_m, times_s, velocities_mps, bounce


def continue_trace(p: np.ndarray, genes: np.ndarray, end_m: np.ndarray, end_v: np.ndarray,
                   t_s: float, spin_decay_s: float | None = None):
    """One flight's path after the grass, for display: (outcome code, end_m, t_s,
    v_end, trace rows (k, 7): t, x, y, z, vx, vy, vz)."""
    starts = np.concatenate([end_m, end_v,
                             spin_at(genes[None, :], np.array([t_s]), spin_decay_s)[0], [t_s]])
    after = np.empty(A_COLS)
    cap = int(T_AFTER_MAX_S / DT_S) + 2
    trace = np.zeros((cap, 7))
    rows = roll_on(p, starts[0:3], starts[3:6], starts[6:9], starts[9], after, trace, False)
    return (int(after[A_OUT]), after[A_RX:A_RX + 3].copy(), float(after[A_T]),
            after[A_VX:A_VX + 3].copy(), after[A_UX:A_UX + 3].copy(), trace[:rows])
