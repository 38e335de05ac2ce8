"""Chance of scoring: N Monte Carlo copies of a kick, each perturbed by the
player's execution scatter (one standard deviation per launch-monitor term),
flown through the batch kernel with every flight stopped at the goal line.

Draws are standard normals from numpy's Generator with a given seed, so a report
is repeatable, and the same draws can be reused across candidate kicks (common
random numbers), which makes the forgiving solver's objective smooth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from physics import keeper, launch
from physics.core import layout as L
from physics.flight import fly_on, wide_of_posts
from physics.intervals import Z_95, wilson_interval  # noqa: F401  (re-exported)
from physics.kick import Kick
from physics.player import Scatter
from physics.scenario import Scenario

CHI2_2DOF_95 = 5.991464547107979  # the 95 % ellipse of a 2-D normal
# "saved": would have scored, but the keeper got a hand to it (physics/keeper.py).
CATEGORIES = ("goal", "wall", "over", "wide", "frame", "short", "saved")


def standard_normals(n: int, seed: int) -> np.ndarray:
    """(n, 5) draws for speed, launch, azimuth, spin, tilt."""
    if n < 1:
        raise ValueError(f"the number of copies must be at least 1, got {n}")
    return np.random.default_rng(seed).standard_normal((n, 5))


def terms_array(kick: Kick, scenario: Scenario) -> np.ndarray:
    """(speed m/s, launch deg, azimuth deg, spin rpm, tilt deg, rifle deg) of a kick."""
    return launch.terms_from_genes(kick.genes(), scenario.ball_position_m, scenario.target_m)[0]


def genes_from_terms(terms: np.ndarray, scenario: Scenario) -> np.ndarray:
    """(n, 6) launch terms to (n, 8) genes in the scenario's frame (physics.launch)."""
    return launch.genes_from_terms(terms, scenario.ball_position_m, scenario.target_m)


def perturbed_terms(terms: np.ndarray, scatter: Scatter, normals: np.ndarray) -> np.ndarray:
    """Copies of one kick's terms with the scatter applied to the first five."""
    out = np.repeat(np.asarray(terms, dtype=np.float64)[None, :], len(normals), axis=0)
    out[:, :5] += normals * np.asarray(scatter.as_tuple())
    if scatter.spin_fraction:
        out[:, 3] += normals[:, 3] * scatter.spin_fraction * abs(float(terms[3]))
    return out


def line_params(scenario: Scenario) -> np.ndarray:
    """The scenario's kernel parameters with every flight stopped at the goal line."""
    p = scenario.params()
    p[L.STOP_AT_LINE] = 1.0
    return p


def categorise(scenario: Scenario, outcomes: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Index into CATEGORIES of each copy, from flights stopped at the goal line
    (outcomes already judged by the keeper: see `keeper_outcomes`)."""
    cat = np.full(len(outcomes), CATEGORIES.index("short"))
    cat[outcomes == L.GOAL] = CATEGORIES.index("goal")
    cat[outcomes == L.SAVED] = CATEGORIES.index("saved")
    cat[outcomes == L.WALL] = CATEGORIES.index("wall")
    cat[outcomes == L.NET] = CATEGORIES.index("frame")
    past = outcomes == L.LINE
    wide = past & wide_of_posts(scenario, ends[:, 1])
    cat[past & ~wide] = CATEGORIES.index("over")
    cat[wide] = CATEGORIES.index("wide")
    return cat


@dataclass(frozen=True)
class Ellipse:
    """The 95 % ellipse of the crossing points on the goal line, in (y, z)."""

    center_m: tuple[float, float]
    semi_axes_m: tuple[float, float]  # major, minor
    angle_deg: float  # of the major axis from +y, towards +z

    def outline(self, n: int = 64) -> np.ndarray:
        """(n, 2) points of the ellipse, closed (first = last)."""
        t = np.linspace(0.0, 2.0 * math.pi, n)
        a, b = self.semi_axes_m
        c, s = math.cos(math.radians(self.angle_deg)), math.sin(math.radians(self.angle_deg))
        y = a * np.cos(t) * c - b * np.sin(t) * s
        z = a * np.cos(t) * s + b * np.sin(t) * c
        return np.stack([self.center_m[0] + y, self.center_m[1] + z], axis=1)


def crossing_ellipse(points: np.ndarray) -> Ellipse | None:
    if len(points) < 3:
        return None
    center = points.mean(axis=0)
    cov = np.cov(points.T)
    vals, vecs = np.linalg.eigh(cov)
    vals = np.maximum(vals, 0.0)
    major = vecs[:, 1]
    angle = math.degrees(math.atan2(major[1], major[0]))
    if angle > 90:
        angle -= 180
    elif angle <= -90:
        angle += 180
    k = math.sqrt(CHI2_2DOF_95)
    return Ellipse((float(center[0]), float(center[1])),
                   (k * math.sqrt(vals[1]), k * math.sqrt(vals[0])), angle)


@dataclass(frozen=True)
class Robustness:
    """How a kick fares under a player's scatter."""

    kick: Kick
    n: int
    seed: int
    p_goal: float
    ci95: tuple[float, float]
    shares: dict[str, float]  # CATEGORIES -> fraction of the copies
    crossings_m: np.ndarray  # (k, 2) y, z of the copies that reached the goal line
    crossing_categories: np.ndarray  # (k,) index into CATEGORIES
    ellipse: Ellipse | None
    keeper: dict | None = None  # who it was played against (None: an empty goal)
    # How p_goal and the shares were estimated from the n flights: "control-variate"
    # (physics/control_variate.py, the default) or "plain" (the share that scored).
    estimator: str = "plain"

    def to_json(self) -> dict:
        e = self.ellipse
        return {
            "n": self.n, "seed": self.seed, "p_goal": self.p_goal, "ci95": list(self.ci95),
            "estimator": self.estimator,
            "shares": self.shares,
            "ellipse": None if e is None else {
                "center_m": list(e.center_m), "semi_axes_m": list(e.semi_axes_m),
                "angle_deg": e.angle_deg},
            "kick": [float(g) for g in self.kick.genes()],
            "keeper": self.keeper,
        }


ESTIMATORS = ("plain", "control-variate")


def evaluate(scenario: Scenario, kick: Kick, scatter: Scatter, n: int = 2000,
             seed: int = 0, estimator: str = "plain") -> Robustness:
    """Fly n copies of `kick` under `scatter` (seeded) and summarise them.

    estimator "plain" (the default): the share of the copies that scored, with the
    Wilson interval. "control-variate" (physics/control_variate.py, opt-in): P(goal)
    and the shares from the flights plus a fitted surrogate of the flight; from 300
    flights its 95 % interval is 1.6-3.0 points wide on the situations of
    docs/benchmarks.md, against 1.0-2.2 for 2,000 plain copies, so it does not
    replace them (issue 19's target was the same width from 300). Both are
    unbiased; `n` is the number of flights either way.
    """
    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator must be one of {', '.join(ESTIMATORS)}, got {estimator!r}")
    normals = standard_normals(n, seed)
    genes = genes_from_terms(perturbed_terms(terms_array(kick, scenario), scatter, normals),
                             scenario)
    params = line_params(scenario)
    if estimator == "plain":
        batch = fly_on(scenario, params, genes)
        faces = None
    else:
        from physics import control_variate as cv

        batch, faces = cv.fly_traced(scenario, params, genes)
    margin = np.zeros(n)
    outcomes = batch.outcomes
    p_save = np.zeros(n)
    if scenario.keeper is not None:
        st = keeper.setup(scenario, scenario.keeper)
        # Each copy's save is drawn from his P(save) (seeded, so a report repeats);
        # P(goal) and the shares use the probabilities themselves, which is the
        # same expectation with less noise.
        draws = np.random.default_rng([seed, 1]).random(n)
        judged = keeper.judge_batch(st, scenario, genes, batch, L.GOAL, draws)
        outcomes = np.where(judged.saved, L.SAVED, batch.outcomes)
        margin = judged.margin_m
        p_save = judged.p_save
    cat = categorise(scenario, outcomes, batch.ends_m)
    reached = np.isin(outcomes, (L.GOAL, L.NET, L.LINE, L.SAVED))
    points = batch.ends_m[reached][:, 1:3]
    if estimator == "plain":
        shares = {name: float(np.mean(cat == i)) for i, name in enumerate(CATEGORIES)}
        would = batch.outcomes == L.GOAL
        goals = float(np.sum(would * (1.0 - p_save)))
        shares["goal"] = goals / n
        shares["saved"] = float(np.sum(would * p_save)) / n
        p_goal, ci95 = goals / n, wilson_interval(goals, n)
        used = "plain"
    else:
        line, bounced = cv.line_quantities(params, batch, margin)
        est = cv.estimate(scenario, params, normals, cat, faces, line, reached, bounced,
                          CATEGORIES, seed)
        shares = {name: float(est.shares[i]) for i, name in enumerate(CATEGORIES)}
        p_goal, ci95, used = est.p_goal, est.ci95, est.method
    return Robustness(
        kick=kick, n=n, seed=seed, p_goal=p_goal, ci95=ci95,
        shares=shares, crossings_m=points, crossing_categories=cat[reached],
        ellipse=crossing_ellipse(points), keeper=keeper_summary(scenario),
        estimator=used,
    )


def keeper_outcomes(scenario: Scenario, genes: np.ndarray, batch) -> np.ndarray:
    """The kernel's outcomes with SAVED where the scenario's keeper stops a goal."""
    if scenario.keeper is None:
        return batch.outcomes
    st = keeper.setup(scenario, scenario.keeper)
    judged = keeper.judge_batch(st, scenario, genes, batch, L.GOAL)
    return np.where(judged.saved, L.SAVED, batch.outcomes)


def keeper_summary(scenario: Scenario) -> dict | None:
    """The keeper a report was played against, for its JSON."""
    if scenario.keeper is None:
        return None
    st = keeper.setup(scenario, scenario.keeper)
    return {"profile": st.profile.name, "start_m": [round(v, 3) for v in st.start_xyz_m],
            "onset_s": round(st.onset_s, 3), "wall_hides_ball": bool(st.hidden),
            "reads_curve": st.keeper.reads}
