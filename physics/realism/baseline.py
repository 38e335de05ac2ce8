"""The expected-goals baseline analysts use: a logistic model of P(goal) on the
shot's location alone (distance to the goal's centre and the angle the goal
mouth subtends), fitted by maximum likelihood (Newton's method, a small ridge
so that a fold with few goals still converges). The physics must beat this to
earn its keep (docs/realism.md)."""

from __future__ import annotations

import numpy as np

from physics.realism.data import GOAL, Shots

RIDGE = 1e-3


def features(shots: Shots) -> np.ndarray:
    d = np.hypot(shots.distance_m, shots.lateral_m)
    return np.stack([np.ones(len(shots)), d / 25.0, shots.angle_deg / 15.0], axis=1)


def fit(shots: Shots, iterations: int = 50) -> np.ndarray:
    """Coefficients (intercept, distance/25 m, angle/15 deg)."""
    x = features(shots)
    y = (shots.outcome == GOAL).astype(np.float64)
    beta = np.zeros(x.shape[1])
    beta[0] = np.log(max(y.mean(), 1e-3) / max(1 - y.mean(), 1e-3))
    for _ in range(iterations):
        p = 1.0 / (1.0 + np.exp(-x @ beta))
        grad = x.T @ (y - p) - RIDGE * beta
        hess = (x * (p * (1 - p))[:, None]).T @ x + RIDGE * np.eye(len(beta))
        step = np.linalg.solve(hess, grad)
        beta += step
        if np.max(np.abs(step)) < 1e-10:
            break
    return beta


def predict(beta: np.ndarray, shots: Shots) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-features(shots) @ beta))


def brier(p_goal: np.ndarray, shots: Shots) -> float:
    y = (shots.outcome == GOAL).astype(np.float64)
    return float(np.mean((p_goal - y) ** 2))


def log_loss(p_goal: np.ndarray, shots: Shots) -> float:
    y = (shots.outcome == GOAL).astype(np.float64)
    p = np.clip(p_goal, 1e-9, 1 - 1e-9)
    return float(-np.mean(y * np.log(p) + (1 - y) * np.log(1 - p)))


def fit_multinomial(shots: Shots, iterations: int = 100) -> np.ndarray:
    """The five-outcome location-only model: a multinomial logistic of the outcome
    (CLASSES order, goal the reference) on the same features, fitted by Newton's
    method with the same small ridge. Coefficients (4, 3)."""
    x = features(shots)
    k = int(shots.outcome.max(initial=0)) + 1
    k = max(k, 5)
    y = np.eye(k)[shots.outcome]
    d = x.shape[1]
    beta = np.zeros((k - 1, d))
    for _ in range(iterations):
        p = multinomial_probs(beta, x)
        grad = ((y - p)[:, 1:].T @ x) - RIDGE * beta  # (k-1, d)
        # The full Hessian over the (k-1) d coefficients.
        h = np.zeros(((k - 1) * d, (k - 1) * d))
        for a in range(k - 1):
            for b in range(k - 1):
                wab = p[:, a + 1] * ((a == b) - p[:, b + 1])
                h[a * d:(a + 1) * d, b * d:(b + 1) * d] = (x * wab[:, None]).T @ x
        h += RIDGE * np.eye(len(h))
        step = np.linalg.solve(h, grad.ravel()).reshape(beta.shape)
        beta += step
        if np.max(np.abs(step)) < 1e-10:
            break
    return beta


def multinomial_probs(beta: np.ndarray, x: np.ndarray) -> np.ndarray:
    eta = np.concatenate([np.zeros((len(x), 1)), x @ beta.T], axis=1)
    eta -= eta.max(axis=1, keepdims=True)
    e = np.exp(eta)
    return e / e.sum(axis=1, keepdims=True)


def predict_multinomial(beta: np.ndarray, shots: Shots) -> np.ndarray:
    """(n, 5) the location-only outcome probabilities."""
    return multinomial_probs(beta, features(shots))
