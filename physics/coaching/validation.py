"""Measured flights flown through the model: the data of assets/validation/, the
kick each was launched with, and the errors of a model against them
(docs/validation.md, tests/test_validation.py, benchmarks/validation.py).

The data's frame is the source's: `forward` along its x axis (the kick's
direction, before any curl), `left` across it to the kicker's left, `up`
vertical, from the ball's centre at the strike. The model flies
the kick from (FIELD_X_M, 0, R) towards the goal (-x) in the open field of the
validation scenario, so forward = FIELD_X_M - x, left = -y, height = z - R.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass

import numpy as np

from physics.ball import BallType
from physics.files import VALIDATION_DIR
from physics.flight import Flight, simulate
from physics.kick import Kick
from physics.scenario import Scenario, load

SCENARIO_FILE = VALIDATION_DIR / "mencke2020_scenario.json"
FIELD_X_M = 60.0  # far enough from the goal line that every flight lands first
MENCKE = ("Mencke, Salewski, Trinhammer & Adler, 'Flight and bounce of spinning sports balls', "
          "Am. J. Phys. 88 (2020) 934-947; points digitised from their figures in the shotshaper "
          "repository (kegiljarhus/shotshaper, data/, MIT licence)")


@dataclass(frozen=True)
class MeasuredFlight:
    """A published trajectory with the launch it was flown from (the data's frame)."""

    name: str
    source: str
    launch_mps: tuple[float, float, float]  # forward, left, up
    spin_rad_s: tuple[float, float, float]  # about forward, left, up
    height: np.ndarray  # (n, 2): forward, height (m)
    drift: np.ndarray | None = None  # (n, 2): forward, drift to the left (m)


def _csv(name: str) -> np.ndarray:
    with open(VALIDATION_DIR / name, newline="") as f:
        rows = list(csv.reader(f))[1:]
    return np.array([[float(a), float(b)] for a, b in rows])


def mencke_curve() -> MeasuredFlight:
    """Their curve ball: launched at (20, 2.5, 4.9) m/s with 46 rad/s of spin about
    the vertical that curls it right (the launch as shotshaper's validation script
    reads the paper: examples/validation_spinning_ball.py)."""
    return MeasuredFlight("Mencke 2020 curve ball", MENCKE, (20.0, 2.5, 4.9), (0.0, 0.0, -46.0),
                          _csv("mencke2020_curve_height.csv"),
                          _csv("mencke2020_curve_drift.csv"))


def mencke_no_spin() -> MeasuredFlight:
    """Their kick without spin: 15 m/s at 42.8 degrees, (11.0, 10.2) m/s
    (shotshaper's examples/validation_balls.py)."""
    return MeasuredFlight("Mencke 2020 no-spin kick", MENCKE, (11.0, 0.0, 10.2), (0.0, 0.0, 0.0),
                          _csv("mencke2020_no_spin_height.csv"))


def measured_flights() -> list[MeasuredFlight]:
    return [mencke_curve(), mencke_no_spin()]


@dataclass(frozen=True)
class Comparison:
    """One model's flight of a measured kick, and its errors against the data."""

    flight: Flight
    forward_m: np.ndarray
    left_m: np.ndarray
    height_m: np.ndarray
    range_m: float  # forward distance where it landed
    apex_m: float
    flight_time_s: float
    drift_m: float | None  # to the left, at the last measured drift point
    rms_height_m: float
    rms_drift_m: float | None
    data_range_m: float
    data_apex_m: float
    data_drift_m: float | None


def field_scenario(ball: BallType | None = None, aero: str = "measured") -> Scenario:
    """The open field of the validation kicks, with this ball and model."""
    s = load(str(SCENARIO_FILE))
    changes = {"ball_position_m": (FIELD_X_M, 0.0, s.ball_radius_m), "aero": aero,
               "t_max_s": 6.0, "dt_s": 0.002}
    if ball is not None:
        changes["ball_type"] = ball
    return s.replace(**changes)


def kick_of(m: MeasuredFlight) -> Kick:
    """The data's launch in the scenario's frame: a half turn about the vertical."""
    fwd, left, up = m.launch_mps
    v = np.array([-fwd, -left, up])
    wf, wl, wu = m.spin_rad_s
    w = np.array([-wf, -wl, wu])
    speed = float(np.linalg.norm(v))
    spin = float(np.linalg.norm(w))
    axis = w / spin if spin > 0 else np.array([0.0, 0.0, 1.0])
    return Kick.from_genes(np.array([speed, *(v / speed), spin, *axis]))


def _rms(x_model: np.ndarray, y_model: np.ndarray, data: np.ndarray) -> float:
    """RMS of model - data at the data's points the flight reaches."""
    inside = data[:, 0] <= x_model[-1]
    y = np.interp(data[inside, 0], x_model, y_model)
    return float(np.sqrt(np.mean((y - data[inside, 1]) ** 2)))


def compare(m: MeasuredFlight, scenario: Scenario) -> Comparison:
    f = simulate(scenario, kick_of(m), after_grass=False)  # the range is to the landing
    forward = FIELD_X_M - f.positions_m[:, 0]
    left = -f.positions_m[:, 1]
    height = f.positions_m[:, 2] - scenario.ball_radius_m
    drift = rms_drift = data_drift = None
    if m.drift is not None:
        last = m.drift[-1, 0]
        drift = float(np.interp(last, forward, left))
        rms_drift = _rms(forward, left, m.drift)
        data_drift = float(m.drift[-1, 1])
    return Comparison(
        flight=f, forward_m=forward, left_m=left, height_m=height,
        range_m=float(forward[-1]), apex_m=float(height.max()), flight_time_s=f.t_s,
        drift_m=drift, rms_height_m=_rms(forward, height, m.height), rms_drift_m=rms_drift,
        data_range_m=float(m.height[-1, 0]), data_apex_m=float(m.height[:, 1].max()),
        data_drift_m=data_drift,
    )


# --------------------------------------------------------------- lift evidence

EVIDENCE_FILE = VALIDATION_DIR / "lift_evidence.csv"
READ, NOT_READABLE = "read", "not_readable"


@dataclass(frozen=True)
class Evidence:
    """One number sought in a paper (assets/validation/lift_evidence.csv): its value
    where it could be read, with the place it was read; None where it could not."""

    source: str
    location: str
    quantity: str
    value: float | None
    unit: str
    status: str  # READ or NOT_READABLE
    url: str
    note: str


def lift_evidence() -> list[Evidence]:
    """The rows of assets/validation/lift_evidence.csv (its '#' lines are comments)."""
    with open(EVIDENCE_FILE, newline="") as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    return [Evidence(r["source"], r["location"], r["quantity"],
                     float(r["value"]) if r["value"].strip() else None, r["unit"],
                     r["status"], r["url"], r["note"]) for r in rows]


def evidence_value(source: str, quantity_starts: str) -> float:
    """The read value of the one row of `source` whose quantity starts so."""
    hits = [e for e in lift_evidence()
            if e.source == source and e.quantity.startswith(quantity_starts)]
    if len(hits) != 1 or hits[0].value is None:
        raise KeyError(f"{source}: {quantity_starts!r} matches {len(hits)} rows with a value")
    return hits[0].value
