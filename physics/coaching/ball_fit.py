"""Calibrating the ball from a session: the measured model's drag and lift scaled
so that a session's measured kicks fly where they were seen to go.

Each measured kick (its launch-monitor terms) with an observation (where it
crossed the goal line or where it landed, optionally when: physics.coaching.session's
`Observed`) is flown with the scenario's ball scaled by two multipliers, drag
k_D (every C_D of physics/ball.py) and lift k_L (C_L). scipy's least_squares fits
ln k_D and ln k_L to the observations, each residual divided by its measurement
uncertainty; the fit reports the multipliers with their standard errors, the
residual of every kick, and a ball type to save (docs/validation.md).

The flights are the model's own, with the wall and the keeper taken away: the
observation is of the ball, not of what it hit. A crossing is taken where the
ball's centre passes the goal line's plane wherever it is (the ball is flown
high above the ground, which nothing in the model feels: the air is the same at
every height), so that a kick the model drops short still gives a smooth miss;
a landing is where the ball first touches the ground, with the goal line moved
far behind it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from physics.ball import BallType
from physics.coaching.session import MeasuredKick
from physics.core import layout as L
from physics.flight import fly_population
from physics.kick import from_launch_terms
from physics.scenario import Scenario

# Measurement uncertainty of an observation (estimates, docs/validation.md): a
# crossing or landing point read off video or marked on the grass to about 10 cm,
# a flight time to a frame of 50 fps video.
POSITION_SD_M = 0.10
TIME_SD_S = 0.02
# The multipliers' search range: a ball with a fifth or five times the drag or
# lift of the scenario's ball is not a ball; a fit that runs to the edge says so.
MULTIPLIER_RANGE = (0.2, 5.0)
UNKNOWNS = ("drag", "lift")
MIN_OBSERVED_KICKS = len(UNKNOWNS)
# Where the flights are flown for a fit: a crossing 100 m above the grass, a
# landing with the goal line 300 m away (t_max long enough for either).
CROSSING_LIFT_M = 100.0
LANDING_SHIFT_M = 300.0
FIT_T_MAX_S = 12.0


class BallFitError(ValueError):
    """A fit that cannot be made or did not converge: said instead of saving."""


@dataclass(frozen=True)
class KickResidual:
    label: str
    observed: dict[str, float]  # what was seen: cross_y_m ... flight_time_s
    model: dict[str, float]  # the calibrated ball's flight, the same keys
    residual: dict[str, float]  # model - observed


@dataclass(frozen=True)
class BallFit:
    ball: BallType  # the calibrated ball, ready to save
    drag: float  # k_D
    lift: float  # k_L
    drag_sd: float  # standard errors of the multipliers
    lift_sd: float
    rms_position_m: float  # over every observed position, after the fit
    rms_time_s: float | None
    kicks: list[KickResidual]
    evaluations: int

    def summary_lines(self) -> list[str]:
        lines = [
            f"drag  x {self.drag:.3f} +/- {self.drag_sd:.3f}   "
            f"lift  x {self.lift:.3f} +/- {self.lift_sd:.3f}   "
            f"({len(self.kicks)} kicks, {self.evaluations} flights of each)",
            f"after the fit: positions within {self.rms_position_m:.2f} m RMS"
            + ("" if self.rms_time_s is None else f", times within {self.rms_time_s:.3f} s RMS"),
        ]
        for k in self.kicks:
            parts = [f"{name} {k.observed[name]:+.2f} seen, {k.model[name]:+.2f} flown"
                     for name in k.observed]
            lines.append(f"  {k.label}: " + "; ".join(parts))
        return lines


def observed_kicks(kicks: list[MeasuredKick]) -> list[MeasuredKick]:
    return [k for k in kicks if k.observed is not None]


def _fit_params(scenario: Scenario, ball: BallType) -> tuple[np.ndarray, np.ndarray]:
    """(crossing, landing) parameter vectors: no wall, no keeper, this ball."""
    s = scenario.replace(ball_type=ball, wall=None, keeper=None)
    p = s.params()
    p[L.T_MAX] = FIT_T_MAX_S
    p[L.STOP_AT_LINE] = 0.0
    cross = p.copy()
    cross[L.BALL_Z] += CROSSING_LIFT_M
    cross[L.GOAL_WIDTH] = 2.0 * (2.0 * CROSSING_LIFT_M + 100.0)  # any crossing is "in"
    cross[L.GOAL_HEIGHT] = 4.0 * CROSSING_LIFT_M
    land = p.copy()
    land[L.BALL_X] += LANDING_SHIFT_M
    land[L.TARGET_X] += LANDING_SHIFT_M
    return cross, land


def predict(scenario: Scenario, ball: BallType, kicks: list[MeasuredKick]
            ) -> list[dict[str, float]]:
    """The model's values of each kick's observed quantities, with this ball."""
    cross_p, land_p = _fit_params(scenario, ball)
    genes = np.array([from_launch_terms(k.terms, scenario.ball_position_m,
                                        scenario.target_m).genes() for k in kicks])
    out: list[dict[str, float]] = [{} for _ in kicks]
    crossing = [i for i, k in enumerate(kicks) if k.observed.cross_yz_m is not None]
    landing = [i for i, k in enumerate(kicks) if k.observed.land_xy_m is not None]
    if crossing:
        b = fly_population(cross_p, genes[crossing])
        for j, i in enumerate(crossing):
            x, y, z = b.ends_m[j]
            # Short of the line (it flew away or ran out of time): the miss grows
            # smoothly with the distance still to go, so the fit can climb out.
            out[i] = {"cross_y_m": float(y) + max(0.0, float(x)),
                      "cross_z_m": float(z) - CROSSING_LIFT_M, "flight_time_s": float(
                          b.times_s[j])}
    if landing:
        b = fly_population(land_p, genes[landing])
        for j, i in enumerate(landing):
            x, y, _ = b.ends_m[j]
            out[i] = {"land_x_m": float(x) - LANDING_SHIFT_M, "land_y_m": float(y),
                      "flight_time_s": float(b.times_s[j])}
    return out


def _observed_values(k: MeasuredKick) -> dict[str, float]:
    o = k.observed
    values = {}
    if o.cross_yz_m is not None:
        values["cross_y_m"], values["cross_z_m"] = o.cross_yz_m
    if o.land_xy_m is not None:
        values["land_x_m"], values["land_y_m"] = o.land_xy_m
    if o.flight_time_s is not None:
        values["flight_time_s"] = o.flight_time_s
    return values


def fit_ball(scenario: Scenario, kicks: list[MeasuredKick], name: str | None = None
             ) -> BallFit:
    """Least-squares drag and lift multipliers of the scenario's ball for the kicks
    that carry an observation. Raises BallFitError when the fit cannot be made
    (fewer observed kicks than unknowns, kicks that cannot tell drag from lift)
    or does not converge."""
    from scipy.optimize import least_squares

    if scenario.aero != "measured":
        raise BallFitError("calibrating the ball needs the measured model (aero 'measured'); "
                           "the paper's model has no ball to fit")
    seen = observed_kicks(kicks)
    if len(seen) < MIN_OBSERVED_KICKS:
        raise BallFitError(
            f"{len(seen)} kick(s) carry an observation (cross_y_m/cross_z_m or "
            f"land_x_m/land_y_m); a fit of {len(UNKNOWNS)} unknowns (drag and lift) needs "
            f"at least {MIN_OBSERVED_KICKS}")
    observed = [_observed_values(k) for k in seen]
    base = scenario.ball_type
    sd = {key: (TIME_SD_S if key == "flight_time_s" else POSITION_SD_M)
          for obs in observed for key in obs}
    calls = 0

    def residuals(log_k: np.ndarray) -> np.ndarray:
        nonlocal calls
        calls += 1
        ball = base.scaled(math.exp(log_k[0]), math.exp(log_k[1]))
        model = predict(scenario, ball, seen)
        return np.array([(m[key] - value) / sd[key] for obs, m in zip(observed, model,
                                                                      strict=True)
                         for key, value in obs.items()])

    lo, hi = (math.log(v) for v in MULTIPLIER_RANGE)
    result = least_squares(residuals, np.zeros(2), bounds=([lo, lo], [hi, hi]),
                           diff_step=1e-4, x_scale=1.0, max_nfev=200)
    if result.status <= 0 or not np.all(np.isfinite(result.x)):
        raise BallFitError(f"the fit did not converge ({result.message}); nothing was saved")
    k_drag, k_lift = (float(math.exp(v)) for v in result.x)
    at_edge = [u for u, v in zip(UNKNOWNS, result.x, strict=True)
               if min(v - lo, hi - v) < 1e-3]
    if at_edge:
        raise BallFitError(
            f"the fit ran to the edge of its range for {', '.join(at_edge)} "
            f"({MULTIPLIER_RANGE[0]:g}-{MULTIPLIER_RANGE[1]:g} times the scenario's ball): "
            "the observations do not fit this ball; check the kicks' terms and observations")
    jac = result.jac
    jtj = jac.T @ jac
    if np.linalg.cond(jtj) > 1e12:
        raise BallFitError("the kicks cannot tell drag from lift (e.g. none has spin); "
                           "add curling kicks with an observation")
    m = len(result.fun)
    # Residuals are in units of their measurement uncertainty; scaled by the
    # reduced chi-square when the kicks scatter more than that (m > 2).
    chi2 = float(result.fun @ result.fun) / (m - 2) if m > 2 else 1.0
    cov = np.linalg.inv(jtj) * max(1.0, chi2)
    sd_log = np.sqrt(np.diag(cov))
    fitted = base.scaled(k_drag, k_lift)
    model = predict(scenario, fitted, seen)
    per_kick = []
    positions, times = [], []
    for k, obs, mod in zip(seen, observed, model, strict=True):
        res = {key: mod[key] - value for key, value in obs.items()}
        per_kick.append(KickResidual(k.label, obs, {key: mod[key] for key in obs}, res))
        positions += [v for key, v in res.items() if key != "flight_time_s"]
        times += [v for key, v in res.items() if key == "flight_time_s"]
    rms_pos = float(np.sqrt(np.mean(np.square(positions))))
    rms_t = float(np.sqrt(np.mean(np.square(times)))) if times else None
    calibration = {
        "from_ball": base.name,
        "kicks": len(seen),
        "drag_multiplier": k_drag,
        "lift_multiplier": k_lift,
        "drag_multiplier_sd": k_drag * float(sd_log[0]),
        "lift_multiplier_sd": k_lift * float(sd_log[1]),
        "rms_position_m": rms_pos,
        **({"rms_time_s": rms_t} if rms_t is not None else {}),
    }
    ball = base.scaled(
        k_drag, k_lift, name=name or f"{base.name} (calibrated, {len(seen)} kicks)",
        description=f"'{base.name}' with its drag x {k_drag:.3f} and lift x {k_lift:.3f}, "
                    f"fitted to {len(seen)} observed kicks (freekick session "
                    "--calibrate-ball).",
        source=f"calibrated from a session; base ball: {base.source or base.name}",
        calibration=calibration,
    )
    return BallFit(ball, k_drag, k_lift, k_drag * float(sd_log[0]), k_lift * float(sd_log[1]),
                   rms_pos, rms_t, per_kick, calls)
