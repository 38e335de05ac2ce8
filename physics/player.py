"""Player profiles: what a player can do (limits) and how consistently (scatter).

A profile is a JSON file under assets/players/ (format in docs/players.md):

    {"name": "academy", "description": "...",
     "limits": {"min_speed_mps": 12, "max_speed_mps": 28, "spin_rpm": [0, 850]},
     "scatter": {"speed_mps": 1.5, "launch_deg": 2.0, "azimuth_deg": 2.0,
                 "spin_rpm": 90, "tilt_deg": 10}}

The limits become the solver's speed and spin search ranges; the scatter is one
standard deviation per launch-monitor term, for the Monte Carlo of
physics/chance.py.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from physics import schema
from physics.files import PLAYERS_DIR
from physics.scenario import Scenario, SearchRanges

RPM_TO_RAD_S = 2.0 * math.pi / 60.0
TERMS = ("speed_mps", "launch_deg", "azimuth_deg", "spin_rpm", "tilt_deg")


class PlayerError(ValueError):
    """A profile (file, field or value) that cannot be used, with the field named."""


@dataclass(frozen=True)
class Scatter:
    """One standard deviation per launch-monitor term, kick to kick."""

    speed_mps: float = 0.0
    launch_deg: float = 0.0
    azimuth_deg: float = 0.0
    spin_rpm: float = 0.0
    tilt_deg: float = 0.0
    # A spread of the spin in proportion to the spin itself (0.2: 20 % of the
    # spin struck), on top of spin_rpm: a player who means 600 rpm varies by
    # more rpm than one who means 100 (docs/realism.md fits it).
    spin_fraction: float = 0.0

    def as_tuple(self) -> tuple[float, float, float, float, float]:
        """The five absolute spreads (spin_fraction is applied by the Monte Carlo,
        physics.chance.perturbed_terms)."""
        return tuple(getattr(self, t) for t in TERMS)

    def scaled(self, factor: float) -> Scatter:
        """Every spread times factor."""
        return Scatter(*[factor * v for v in self.as_tuple()],
                       spin_fraction=factor * self.spin_fraction)


@dataclass(frozen=True)
class PlayerProfile:
    name: str
    description: str
    min_speed_mps: float
    max_speed_mps: float
    spin_rpm: tuple[float, float]
    scatter: Scatter
    # How he chooses among the candidate kicks of physics/realism/population.py
    # (None: the league's); and what his profile was fitted on, if it was.
    choice_spread: float | None = None
    fit: dict | None = None

    def search(self, scenario: Scenario) -> SearchRanges:
        """The scenario's search ranges with this player's speed and spin limits."""
        lo, hi = self.spin_rpm
        return dataclasses.replace(
            scenario.search,
            speed_mps=(self.min_speed_mps, self.max_speed_mps),
            spin_rad_s=(lo * RPM_TO_RAD_S, hi * RPM_TO_RAD_S),
        )

    def for_scenario(self, scenario: Scenario) -> Scenario:
        return scenario.replace(search=self.search(scenario))

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "description": self.description,
            "limits": {
                "min_speed_mps": self.min_speed_mps,
                "max_speed_mps": self.max_speed_mps,
                "spin_rpm": list(self.spin_rpm),
            },
            "scatter": dataclasses.asdict(self.scatter),
            **({} if self.choice_spread is None else {
                "choice_spread": self.choice_spread if math.isfinite(self.choice_spread)
                else "inf"}),
            **({} if self.fit is None else {"fit": self.fit}),
        }


# Ranges of a profile's numbers (docs/players.md): the limits of a human kick
# (physics.coaching.session.check_terms) and spreads no wider than what a session of such
# kicks can measure, so a calibrated profile always reads back.
MAX_SPEED_MPS = 60.0
MAX_SPIN_RPM = 3000.0
SCATTER_MAX = {"speed_mps": 60.0, "launch_deg": 180.0, "azimuth_deg": 180.0,
               "spin_rpm": 3000.0, "tilt_deg": 180.0, "spin_fraction": 1.0}
SCATTER_KEYS = (*TERMS, "spin_fraction")
KEYS = ("name", "description", "limits", "scatter", "choice_spread", "fit")
MAX_CHOICE_SPREAD = 1e6  # beyond: any candidate alike
LIMIT_KEYS = ("min_speed_mps", "max_speed_mps", "spin_rpm")


def from_dict(data: Any, fallback_name: str = "player") -> PlayerProfile:
    if not isinstance(data, dict):
        raise PlayerError("a player profile must be a JSON object")
    schema.check_keys(data, KEYS, "", PlayerError)
    if "limits" not in data:
        raise PlayerError("missing field 'limits' (an object)")
    if "scatter" not in data:
        raise PlayerError("missing field 'scatter' (an object)")
    limits = schema.obj(data["limits"], "limits", PlayerError)
    scatter = schema.obj(data["scatter"], "scatter", PlayerError)
    schema.check_keys(limits, LIMIT_KEYS, "limits", PlayerError)
    schema.check_keys(scatter, SCATTER_KEYS, "scatter", PlayerError)
    if "max_speed_mps" not in limits:
        raise PlayerError("missing field 'limits.max_speed_mps'")
    spin = limits.get("spin_rpm")
    if not isinstance(spin, (list, tuple)) or len(spin) != 2:
        raise PlayerError(f"field 'limits.spin_rpm' must be [lo, hi] in rpm, "
                          f"got {schema.short(spin)}")

    def speed(key: str, default: float | None = None) -> float:
        return schema.number(limits.get(key, default), f"limits.{key}", PlayerError,
                             0.0, MAX_SPEED_MPS, "m/s", lo_open=True)

    profile = PlayerProfile(
        name=schema.text(data.get("name", fallback_name), "name", PlayerError, 200),
        description=schema.text(data.get("description", ""), "description", PlayerError),
        min_speed_mps=speed("min_speed_mps", 10.0),
        max_speed_mps=speed("max_speed_mps"),
        spin_rpm=tuple(schema.number(v, f"limits.spin_rpm[{i}]", PlayerError, 0.0,
                                     MAX_SPIN_RPM, "rpm") for i, v in enumerate(spin)),
        scatter=Scatter(**{t: schema.number(scatter.get(t, 0.0), f"scatter.{t}", PlayerError,
                                            0.0, SCATTER_MAX[t]) for t in SCATTER_KEYS}),
        choice_spread=_spread(data.get("choice_spread")),
        fit=schema.obj(data["fit"], "fit", PlayerError) if data.get("fit") is not None else None,
    )
    validate(profile)
    return profile


def _spread(value: Any) -> float | None:
    """`choice_spread`: a number, "inf" (any candidate alike) or null."""
    if value is None:
        return None
    if value == "inf" or (isinstance(value, float) and value == math.inf):
        return math.inf
    return schema.number(value, "choice_spread", PlayerError, 0.0, MAX_CHOICE_SPREAD,
                         lo_open=True)


def validate(p: PlayerProfile) -> None:
    """Raise PlayerError naming the first field that makes the profile unusable."""
    for term in SCATTER_KEYS:
        value = getattr(p.scatter, term)
        if not 0 <= value <= SCATTER_MAX[term]:  # also refuses NaN
            raise PlayerError(f"field 'scatter.{term}' must lie in [0, {SCATTER_MAX[term]:g}], "
                              f"got {value}")
    if not 0 < p.max_speed_mps <= MAX_SPEED_MPS:
        raise PlayerError(f"field 'limits.max_speed_mps' must lie in (0, {MAX_SPEED_MPS:g}] "
                          f"m/s, got {p.max_speed_mps}")
    if not 0 < p.min_speed_mps <= p.max_speed_mps:
        raise PlayerError(
            f"field 'limits.min_speed_mps' ({p.min_speed_mps}) must be positive and at most "
            f"'limits.max_speed_mps' ({p.max_speed_mps}): no kick would be left")
    lo, hi = p.spin_rpm
    if not 0 <= lo <= MAX_SPIN_RPM or not 0 <= hi <= MAX_SPIN_RPM:
        raise PlayerError(f"field 'limits.spin_rpm' must lie in [0, {MAX_SPIN_RPM:g}] rpm, "
                          f"got {list(p.spin_rpm)}")
    if hi < lo:
        raise PlayerError(f"field 'limits.spin_rpm' is an inverted range {list(p.spin_rpm)}: "
                          "no kick would be left")


def load_player(name_or_path: str) -> PlayerProfile:
    """A shipped profile by name (assets/players/NAME.json), else a path to a JSON file."""
    data, path = schema.read_named(PLAYERS_DIR, name_or_path, "player profile", PlayerError,
                                   shipped_players())
    return from_dict(data, fallback_name=path.stem)


def shipped_players() -> list[str]:
    return sorted(p.stem for p in PLAYERS_DIR.glob("*.json"))
