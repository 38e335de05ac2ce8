"""A compact CMA-ES (Hansen's tutorial, arXiv:1604.00772, with its default
constants) in the unit cube, used by the default solver for the global phase.

Kept lean on purpose: the `cma` package spends most of its time in Python
bookkeeping; here one generation's update is a single compiled call.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np


@nb.njit(cache=True, nogil=True)
def _update(y, weights, mean, sigma, pc, ps, C, B, D, generation, consts):
    """One CMA-ES update from the mu best steps y = (x - mean) / sigma, sorted.

    consts = (cs, cc, c1, cmu, damps, chin, mueff). Updates pc, ps and C (made
    symmetric) in place and returns (new mean, new sigma); the caller takes C's
    eigen-decomposition (B, D) with numpy.

    Plain loops, no `@` and no np.linalg: the matrices are 5x5 or 8x8, and numba's
    BLAS and LAPACK bindings (with their error-message machinery) took 15 s of a
    fresh install's first solve to compile (issue 19), against about a second now.
    """
    cs, cc, c1, cmu, damps, chin, mueff = consts
    n = mean.shape[0]
    mu = y.shape[0]
    yw = np.zeros(n)
    for k in range(mu):
        for i in range(n):
            yw[i] += weights[k] * y[k, i]
    new_mean = mean + sigma * yw
    bt = np.zeros(n)  # B^T yw / D
    for j in range(n):
        acc = 0.0
        for i in range(n):
            acc += B[i, j] * yw[i]
        bt[j] = acc / D[j]
    a = math.sqrt(cs * (2.0 - cs) * mueff)
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += B[i, j] * bt[j]
        ps[i] = (1.0 - cs) * ps[i] + a * acc
    norm_ps = 0.0
    for i in range(n):
        norm_ps += ps[i] * ps[i]
    norm_ps = math.sqrt(norm_ps)
    hsig = 1.0 if norm_ps / math.sqrt(1.0 - (1.0 - cs) ** (2 * generation)) < (
        1.4 + 2.0 / (n + 1)) * chin else 0.0
    b = hsig * math.sqrt(cc * (2.0 - cc) * mueff)
    for i in range(n):
        pc[i] = (1.0 - cc) * pc[i] + b * yw[i]
    for i in range(n):
        for j in range(n):
            rank_mu = 0.0
            for k in range(mu):
                rank_mu += weights[k] * y[k, i] * y[k, j]
            C[i, j] = ((1.0 - c1 - cmu) * C[i, j]
                       + c1 * (pc[i] * pc[j] + (1.0 - hsig) * cc * (2.0 - cc) * C[i, j])
                       + cmu * rank_mu)
    for i in range(n):
        for j in range(i + 1, n):
            s = 0.5 * (C[i, j] + C[j, i])
            C[i, j] = s
            C[j, i] = s
    new_sigma = min(sigma * math.exp((cs / damps) * (norm_ps / chin - 1.0)), 1.0)
    return new_mean, new_sigma


class CMAES:
    def __init__(self, mean: np.ndarray, sigma: float, popsize: int, rng: np.random.Generator):
        n = len(mean)
        self.n = n
        self.rng = rng
        self.mean = np.array(mean, dtype=np.float64)
        self.sigma = float(sigma)
        self.lam = int(popsize)
        self.mu = self.lam // 2
        w = math.log(self.mu + 0.5) - np.log(np.arange(1, self.mu + 1))
        self.weights = w / w.sum()
        mueff = 1.0 / np.sum(self.weights**2)
        cc = (4 + mueff / n) / (n + 4 + 2 * mueff / n)
        cs = (mueff + 2) / (n + mueff + 5)
        c1 = 2 / ((n + 1.3) ** 2 + mueff)
        cmu = min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((n + 2) ** 2 + mueff))
        damps = 1 + 2 * max(0.0, math.sqrt((mueff - 1) / (n + 1)) - 1) + cs
        chin = math.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))
        self.consts = (cs, cc, c1, cmu, damps, chin, mueff)
        self.pc = np.zeros(n)
        self.ps = np.zeros(n)
        self.C = np.eye(n)
        self.B = np.eye(n)
        self.D = np.ones(n)
        self.generation = 0

    def ask(self) -> np.ndarray:
        z = self.rng.standard_normal((self.lam, self.n))
        return self.mean + self.sigma * (z * self.D) @ self.B.T

    def tell(self, x: np.ndarray, fitness: np.ndarray) -> None:
        order = np.argsort(fitness, kind="stable")[: self.mu]
        y = (x[order] - self.mean) / self.sigma
        self.generation += 1
        self.mean, self.sigma = _update(y, self.weights, self.mean, self.sigma, self.pc,
                                        self.ps, self.C, self.B, self.D, self.generation,
                                        self.consts)
        d2, vecs = np.linalg.eigh(self.C)
        self.B[:, :] = vecs
        self.D[:] = np.sqrt(np.maximum(d2, 1e-30))

    def condition(self) -> float:
        return float((self.D.max() / self.D.min()) ** 2)
