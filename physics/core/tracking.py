"""The keeper's steering kernel: a goalkeeper who tracks the ball.

After Dessing & Craig (2010), whose keepers moved towards where the ball was
heading at each moment (the crossing point of its current velocity), not where
it would really cross: at time t he steers towards the point

    P(t) = m * (true crossing at his plane) + (1 - m) * (heading crossing of the
           ball as he saw it at t - lag),

with m = reads_curve (0: the pure current-heading strategy), his centre of mass
c moving at u = gain * (P - c), no faster than his dive allows at that moment
(v_max * min(tau / rise, 1), tau after onset) and never further than max_dive
from where he set up (steps and dive; he can come back: a slow ball that kicks
the other way off the grass is not lost because he ran the first way). The
onset comes from physics/keeper.py (reaction, plus the wall's occlusion).
Every number's source: docs/keeper.md and docs/realism.md.

The ball's path is rebuilt from what the flight kernels return (the strike,
the first ground contact if any, the goal line) as cubic Hermite pieces in
time: the path of a spinning ball is smooth between contacts, and the pieces
match its position and velocity at both ends (tests/test_tracking.py checks the
rebuild against a traced flight).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

# Entries of the keeper vector `k` the kernel reads.
K_Y, K_Z, K_DEPTH, K_ONSET, K_GAIN, K_LAG, K_VMAX, K_RISE, K_MAXDIVE = range(9)
K_ARM, K_REACH_H, K_READS, K_RADIUS, K_G, K_BX, K_BY, K_BZ = range(9, 17)
K_COLS = 17
# Columns of a path row: the strike-to-contact piece, the contact-to-line piece.
# v0 (3), t1, r1 (3), v1 (3), bounced, u1 (3), t2, r2 (3), v2 (3)
P_V0, P_T1, P_R1, P_V1, P_B, P_U1, P_T2, P_R2, P_V2 = 0, 3, 4, 7, 10, 11, 14, 15, 18
P_COLS = 21
DT_S = 0.01  # the keeper's step
# Lowest his centre of mass goes (lying at full stretch): an estimate.
MIN_COM_M = 0.3

JIT = dict(cache=True, nogil=True, error_model="numpy")


@nb.njit(inline="always", **JIT)
def _hermite(s, h, x0, v0, x1, v1):
    s2 = s * s
    s3 = s2 * s
    return ((2 * s3 - 3 * s2 + 1) * x0 + (s3 - 2 * s2 + s) * h * v0
            + (-2 * s3 + 3 * s2) * x1 + (s3 - s2) * h * v1)


@nb.njit(inline="always", **JIT)
def _hermite_rate(s, h, x0, v0, x1, v1):
    s2 = s * s
    return ((6 * s2 - 6 * s) * x0 + (3 * s2 - 4 * s + 1) * h * v0
            + (-6 * s2 + 6 * s) * x1 + (3 * s2 - 2 * s) * h * v1) / h


@nb.njit(**JIT)
def ball_state(k, row, t, out):
    """The ball's position and velocity at time t on path `row`, into out (6)."""
    if t <= row[P_T1] or row[P_B] == 0.0:
        h = max(row[P_T1], 1e-9)
        s = min(max(t / h, 0.0), 1.0)
        for i in range(3):
            x0 = k[K_BX + i]
            out[i] = _hermite(s, h, x0, row[P_V0 + i], row[P_R1 + i], row[P_V1 + i])
            out[3 + i] = _hermite_rate(s, h, x0, row[P_V0 + i], row[P_R1 + i], row[P_V1 + i])
    else:
        h = max(row[P_T2] - row[P_T1], 1e-9)
        s = min(max((t - row[P_T1]) / h, 0.0), 1.0)
        for i in range(3):
            out[i] = _hermite(s, h, row[P_R1 + i], row[P_U1 + i], row[P_R2 + i], row[P_V2 + i])
            out[3 + i] = _hermite_rate(s, h, row[P_R1 + i], row[P_U1 + i], row[P_R2 + i],
                                       row[P_V2 + i])


@nb.njit(**JIT)
def track_lane(k, row, result, path):
    """One ball against the keeper. result: margin, read y, read z, time at his
    plane; path (m, 3): t, c_y, c_z of his centre of mass every step (if rows)."""
    depth = k[K_DEPTH]
    radius = k[K_RADIUS]
    g = k[K_G]
    bounced = row[P_B] != 0.0
    t_line = row[P_T2] if bounced else row[P_T1]
    vx_line = row[P_V2] if bounced else row[P_V1]
    # When it passes his plane, looking back from the line along its velocity.
    t_plane = max(t_line - depth / max(-vx_line, 1e-3), 0.0)
    st = np.empty(6)
    ball_state(k, row, t_plane, st)
    true_y, true_z = st[1], st[2]
    cy, cz = k[K_Y], k[K_Z]
    y0, z0 = cy, cz
    m = k[K_READS]
    best = -1e9
    read_y, read_z, read_t = true_y, true_z, t_plane
    cz_hi = max(k[K_REACH_H] - k[K_ARM], cz)
    n_steps = int(math.ceil(t_line / DT_S)) + 1
    looked_plane = False
    rows = 0
    for step in range(n_steps + 1):
        t = min(step * DT_S, t_line)
        # Judge at his plane and at the line (whichever he does better at).
        for look in range(2):
            t_look = t_plane if look == 0 else t_line
            if look == 0 and (looked_plane or t < t_plane):
                continue
            if look == 1 and t < t_line:
                continue
            ball_state(k, row, t_look, st)
            dy = st[1] - cy
            dz = st[2] - cz
            margin = k[K_ARM] + radius - math.sqrt(dy * dy + dz * dz)
            margin = min(margin, k[K_REACH_H] + radius - st[2])
            if margin > best:
                best = margin
                read_t = t_look
            if look == 0:
                looked_plane = True
        if rows < path.shape[0]:
            path[rows, 0] = t
            path[rows, 1] = cy
            path[rows, 2] = cz
            rows += 1
        if t >= t_line:
            break
        tau = t - k[K_ONSET]
        if tau <= 0.0:
            continue
        # Where the ball was heading as he saw it, lag ago.
        ball_state(k, row, max(t - k[K_LAG], 0.0), st)
        if st[0] > depth and st[3] < -1e-3:
            fly = (st[0] - depth) / -st[3]
            hy = st[1] + st[4] * fly
            hz = max(st[2] + st[5] * fly - 0.5 * g * fly * fly, radius)
        else:
            hy, hz = st[1], st[2]
        py = m * true_y + (1.0 - m) * hy
        pz = m * true_z + (1.0 - m) * hz
        read_y, read_z = py, pz
        uy = k[K_GAIN] * (py - cy)
        uz = k[K_GAIN] * (pz - cz)
        speed = math.sqrt(uy * uy + uz * uz)
        cap = k[K_VMAX] * min(tau / max(k[K_RISE], 1e-6), 1.0)
        if speed > cap:
            uy *= cap / speed
            uz *= cap / speed
            speed = cap
        if speed > 1e-12:
            cy += uy * DT_S
            cz = min(max(cz + uz * DT_S, MIN_COM_M), cz_hi)
            # No further from his set-up than his steps and dive take him.
            ey, ez = cy - y0, cz - z0
            off = math.sqrt(ey * ey + ez * ez)
            if off > k[K_MAXDIVE]:
                cy = y0 + ey * k[K_MAXDIVE] / off
                cz = z0 + ez * k[K_MAXDIVE] / off
    result[0] = best
    result[1] = read_y
    result[2] = read_z
    result[3] = read_t
    return rows


def path_rows(genes: np.ndarray, t1: np.ndarray, r1: np.ndarray, v1: np.ndarray,
              bounce: dict | None = None, t2: np.ndarray | None = None,
              r2: np.ndarray | None = None, v2: np.ndarray | None = None) -> np.ndarray:
    """(n, P_COLS) path rows from the kicks (launch velocity from the genes) and
    the first contact (t1, r1, v1); with `bounce`, rows it marks go on from the
    first contact (velocity after it, bounce["v_out"]) to (t2, r2, v2)."""
    n = len(genes)
    out = np.zeros((n, P_COLS))
    d = genes[:, 1:4]
    norm = np.linalg.norm(d, axis=1, keepdims=True)
    out[:, P_V0:P_V0 + 3] = genes[:, 0:1] * np.divide(d, norm, out=np.zeros_like(d),
                                                      where=norm > 0)
    out[:, P_T1] = t1
    out[:, P_R1:P_R1 + 3] = r1
    out[:, P_V1:P_V1 + 3] = v1
    if bounce is not None:
        b = bounce["mask"]
        out[b, P_B] = 1.0
        out[b, P_U1:P_U1 + 3] = bounce["v_out"][b]
        out[b, P_T2] = t2[b]
        out[b, P_R2:P_R2 + 3] = r2[b]
        out[b, P_V2:P_V2 + 3] = v2[b]
    return out


@nb.njit(parallel=True, cache=True, nogil=True, error_model="numpy")
def track_many(kmat, kidx, rows, results):
    """track_lane for every row, row i against keeper kmat[kidx[i]], in parallel.

    Called where physics.core.kernels.fly_batch is (the app's worker, a command, the
    realism fit): a parallel kernel must not be called from two Python threads
    at once. The animator's single flight goes through track_lane.
    """
    n = rows.shape[0]
    chunk = 64
    for c in nb.prange((n + chunk - 1) // chunk):
        empty = np.empty((0, 3))
        for i in range(c * chunk, min(n, (c + 1) * chunk)):
            track_lane(kmat[kidx[i]], rows[i], results[i], empty)
