"""Kernels of the pooled forgiving objective (physics/solvers/pool.py): a pool of
flown copies reweighted to any candidate kick (self-normalised importance
sampling), on plain arrays.

A candidate x's copies are x + sd(x) * xi, xi standard normal in the five launch
terms (speed, launch, azimuth, spin, tilt). A pool point z drawn from the
mixture q of the pool's batches carries the weight

    w(z) = N(z; x, sd(x)^2) / q(z),

and the candidate's chance is sum(w * score) / sum(w), with the effective
sample size ESS = (sum w)^2 / sum w^2 saying how many copies that is worth.
The tilt (column TILT) is an angle: differences wrap to [-180, 180) degrees.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

TILT = 4  # the column of the spin axis' tilt, degrees
JIT = dict(cache=True, nogil=True, fastmath=True, error_model="numpy")


@nb.njit(**JIT)
def _nearer_deg(d):
    """An angle's difference the nearer way round, in [-180, 180) degrees."""
    return d - 360.0 * math.floor((d + 180.0) / 360.0)


@nb.njit(**JIT)
def _log_normal(z, i, centre, sd, log_norm):
    """log N(z[i]; centre, diag(sd^2)) without the 2 pi term (it cancels)."""
    acc = 0.0
    for j in range(z.shape[1]):
        d = z[i, j] - centre[j]
        if j == TILT:  # an angle
            d = _nearer_deg(d)
        d /= sd[j]
        acc += d * d
    return log_norm - 0.5 * acc


@nb.njit(**JIT)
def mixture_log_density(z, centres, sds, counts):
    """log q(z) of every pool point under the deterministic mixture of the
    batches (batch b: counts[b] points from N(centres[b], sds[b]^2)), the
    balance heuristic of multiple importance sampling."""
    n = z.shape[0]
    nb_ = centres.shape[0]
    total = 0.0
    for b in range(nb_):
        total += counts[b]
    out = np.empty(n)
    logs = np.empty(nb_)
    # Each batch's share and normalisation, once (not once a point).
    base = np.empty(nb_)
    for b in range(nb_):
        base[b] = math.log(counts[b] / total)
        for j in range(z.shape[1]):
            base[b] -= math.log(sds[b, j])
    for i in range(n):
        top = -1e300
        for b in range(nb_):
            v = _log_normal(z, i, centres[b], sds[b], base[b])
            logs[b] = v
            if v > top:
                top = v
        acc = 0.0
        for b in range(nb_):
            acc += math.exp(logs[b] - top)
        out[i] = top + math.log(acc)
    return out


@nb.njit(**JIT)
def reweighted_scores(z, log_q, scores, candidates, sds):
    """(chance, ESS) of each candidate from the pool: z (n, 5) points, log_q (n,)
    their mixture density, scores (n,) what each flown copy scored (0-1).

    The five terms are written out (no inner loop, no branch), so that the loop
    over the pool is one straight pass a compiler can keep in registers: it runs
    about a hundred times a solve."""
    k = candidates.shape[0]
    n = z.shape[0]
    chance = np.zeros(k)
    ess = np.zeros(k)
    lw = np.empty(n)
    for c in range(k):
        x0, x1, x2, x3, x4 = (candidates[c, 0], candidates[c, 1], candidates[c, 2],
                              candidates[c, 3], candidates[c, TILT])
        i0, i1, i2, i3, i4 = (1.0 / sds[c, 0], 1.0 / sds[c, 1], 1.0 / sds[c, 2],
                              1.0 / sds[c, 3], 1.0 / sds[c, TILT])
        log_norm = math.log(i0 * i1 * i2 * i3 * i4)
        top = -1e300
        for i in range(n):
            d0 = (z[i, 0] - x0) * i0
            d1 = (z[i, 1] - x1) * i1
            d2 = (z[i, 2] - x2) * i2
            d3 = (z[i, 3] - x3) * i3
            d4 = _nearer_deg(z[i, TILT] - x4) * i4
            v = log_norm - 0.5 * (d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3 + d4 * d4) - log_q[i]
            lw[i] = v
            top = max(top, v)
        sw = 0.0
        sw2 = 0.0
        sws = 0.0
        for i in range(n):
            w = math.exp(lw[i] - top)
            sw += w
            sw2 += w * w
            sws += w * scores[i]
        chance[c] = sws / sw if sw > 0.0 else 0.0
        ess[c] = sw * sw / sw2 if sw2 > 0.0 else 0.0
    return chance, ess
