"""A player's progress over sessions: per session the spread (standard deviation)
of speed, direction and spin, and P(goal) of the player's usual kick from the
usual spot, i.e. the session's mean kick under the session's own spread, flown
from the spot and in the conditions the session was kicked in (its scenario).

P(goal) is a Monte Carlo of N_COPIES copies flown one by one with the serial
kernel (`physics.flight.simulate`), not the parallel batch of
physics/chance.py: it runs in a GUI callback thread, and only the app's
worker may enter a parallel numba kernel."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from physics.chance import genes_from_terms, perturbed_terms, standard_normals
from physics.club.db import SessionRecord
from physics.coaching.session import MeasuredKick, summary
from physics.flight import simulate
from physics.kick import Kick, KickError
from physics.player import Scatter
from physics.scenario import Scenario, ScenarioError, from_dict

N_COPIES = 200  # +-3.5 % on P(goal) at 50 %: enough to see a trend across sessions
SEED = 13


@dataclass(frozen=True)
class Progress:
    session_id: int
    started: str
    source: str
    scenario: str
    n_kicks: int
    speed_sd_kmh: float
    direction_sd_deg: float
    spin_sd_rpm: float
    speed_mean_kmh: float
    p_goal: float | None

    def to_json(self) -> dict:
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in self.__dict__.items()}


def usual_kick_p_goal(scenario: Scenario, kicks: list[MeasuredKick],
                      n: int = N_COPIES) -> float | None:
    """P(goal) of the session's mean kick with the session's spread; None without kicks."""
    if not kicks:
        return None
    stats = summary(kicks)
    mean = np.array([[stats[k]["mean"] for k in stats] + [0.0]])
    scatter = Scatter(*(stats[k]["sd"] for k in stats))
    copies = perturbed_terms(mean[0], scatter, standard_normals(n, SEED))
    copies[:, 0] = np.maximum(copies[:, 0], 0.5)  # a copy slower than a tap is still a kick
    copies[:, 3] = np.maximum(copies[:, 3], 0.0)
    genes = genes_from_terms(copies, scenario)
    goals = 0
    for g in genes:
        try:
            goals += simulate(scenario, Kick.from_genes(g)).outcome == "goal"
        except KickError:
            pass  # a degenerate copy (zero spin axis) counts as a miss
    return goals / n


def session_scenario(record: SessionRecord) -> Scenario | None:
    try:
        return from_dict(record.scenario_json)
    except (ScenarioError, TypeError, ValueError):
        return None


def progress(records: list[SessionRecord]) -> list[Progress]:
    out = []
    for r in records:
        stats = summary(r.kicks)
        if not stats:
            continue
        out.append(Progress(
            r.id, r.started, r.source, r.scenario, len(r.kicks),
            stats["speed_mps"]["sd"] * 3.6, stats["azimuth_deg"]["sd"],
            stats["spin_rpm"]["sd"], stats["speed_mps"]["mean"] * 3.6, r.p_goal))
    return out
