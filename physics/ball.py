"""Ball types: the aerodynamic coefficients of one make of ball for the measured
model (docs/aerodynamics.md, docs/validation.md).

A ball type is a drag crisis, a spinning-ball drag law and a lift law:

    C_D(Re, S) = (1 - f) cd_subcritical + f max(cd_supercritical, cd_spin_scale S**cd_spin_exponent)
    f          = 1 / (1 + exp(-(Re - crisis_mid_reynolds) / crisis_width_reynolds))
    C_L(S)     = cl_scale S**cl_exponent,       F_L = (1/2) rho C_L A |u|^2

with S = R |omega_perp| / |u| the spin parameter of the transverse spin (the part
of the spin at right angles to the air's velocity). Shipped types live in
assets/balls/NAME.json; a scenario's `ball.type` or `--ball NAME|FILE` picks one.
The paper's model (aero "paper") ignores the ball type: it is eqs. (2.2)-(2.4).
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass, field, replace
from typing import Any

from physics import schema
from physics.files import BALLS_DIR, read_named_json, shipped

DEFAULT_BALL = "match-modern"


class BallError(ValueError):
    """A ball type (name, file, field or value) that cannot be used."""


# Each coefficient's physical range: wide enough for any ball ever measured (and a
# calibration's multipliers), narrow enough that no flight overflows.
COEFFICIENTS: dict[str, tuple[float, float, str]] = {
    "cd_subcritical": (0.05, 1.5, ""),
    "cd_supercritical": (0.02, 1.0, ""),
    "crisis_mid_reynolds": (5.0e4, 1.0e6, ""),
    "crisis_width_reynolds": (1.0e3, 2.0e5, ""),
    "cd_spin_scale": (0.0, 2.0, ""),
    "cd_spin_exponent": (0.0, 2.0, ""),
    "cl_scale": (0.0, 3.0, ""),
    "cl_exponent": (0.0, 2.0, ""),
}
TEXT_KEYS = ("name", "description", "source")
CALIBRATION_KEY = "calibration"  # what a fitted ball records of its fit (free-form numbers)


@dataclass(frozen=True)
class BallType:
    name: str
    cd_subcritical: float
    cd_supercritical: float
    crisis_mid_reynolds: float
    crisis_width_reynolds: float
    cd_spin_scale: float
    cd_spin_exponent: float
    cl_scale: float
    cl_exponent: float
    description: str = ""
    source: str = ""
    # A fitted ball's multipliers, uncertainty and residuals; a dict, so left out of the
    # hash (a Scenario holding a calibrated ball stays hashable).
    calibration: dict | None = field(default=None, hash=False)

    def lift_coefficient(self, spin_parameter: float) -> float:
        """C_L(S), the usual definition F = (1/2) rho C_L A |u|^2."""
        s = float(spin_parameter)
        return self.cl_scale * s**self.cl_exponent if s > 0 else 0.0

    def supercritical_share(self, reynolds: float) -> float:
        z = (reynolds - self.crisis_mid_reynolds) / self.crisis_width_reynolds
        return 0.5 * (1.0 + math.tanh(0.5 * z))

    def drag_coefficient(self, reynolds: float, spin_parameter: float) -> float:
        f = self.supercritical_share(reynolds)
        s = float(spin_parameter)
        spinning = self.cd_spin_scale * s**self.cd_spin_exponent if s > 0 else 0.0
        return (1.0 - f) * self.cd_subcritical + f * max(self.cd_supercritical, spinning)

    def crisis_speed_mps(self, density_kg_m3: float, viscosity_pa_s: float,
                         radius_m: float) -> float:
        """The speed at the middle of the drag crisis in the given air."""
        return self.crisis_mid_reynolds * viscosity_pa_s / (density_kg_m3 * 2.0 * radius_m)

    def scaled(self, drag: float, lift: float, name: str | None = None, **extra: Any
               ) -> BallType:
        """This ball with every drag coefficient times `drag` and the lift times
        `lift` (a calibration's multipliers); the crisis stays where it is."""
        return replace(
            self,
            name=name or self.name,
            cd_subcritical=self.cd_subcritical * drag,
            cd_supercritical=self.cd_supercritical * drag,
            cd_spin_scale=self.cd_spin_scale * drag,
            cl_scale=self.cl_scale * lift,
            **extra,
        )

    def to_json(self) -> dict[str, Any]:
        data = {k: v for k, v in asdict(self).items() if v is not None and v != ""}
        return data


def ball_from_dict(data: Any, fallback_name: str = "ball", where: str = "") -> BallType:
    """A ball type from parsed JSON: every coefficient present, finite and in range."""
    label = f"ball type{' ' + where if where else ''}"
    if not isinstance(data, dict):
        raise BallError(f"a {label} must be a JSON object, got {schema.short(data)}")
    prefix = f"{where}." if where else ""
    schema.check_keys(data, (*TEXT_KEYS, *COEFFICIENTS, CALIBRATION_KEY), where, BallError)
    values: dict[str, Any] = {}
    for key, (lo, hi, unit) in COEFFICIENTS.items():
        if key not in data:
            raise BallError(f"missing field '{prefix}{key}' (a {label} needs "
                            f"{', '.join(COEFFICIENTS)})")
        values[key] = schema.number(data[key], prefix + key, BallError, lo, hi, unit)
    if values["cd_supercritical"] > values["cd_subcritical"]:
        raise BallError(f"field '{prefix}cd_supercritical' ({values['cd_supercritical']:g}) is "
                        f"above '{prefix}cd_subcritical' ({values['cd_subcritical']:g}): "
                        "a drag crisis lowers the drag")
    texts = {k: schema.text(data.get(k, ""), prefix + k, BallError, 2000) for k in TEXT_KEYS}
    calibration = data.get(CALIBRATION_KEY)
    if calibration is not None:
        schema.obj(calibration, prefix + CALIBRATION_KEY, BallError)
    return BallType(name=texts["name"] or fallback_name, description=texts["description"],
                    source=texts["source"], calibration=calibration, **values)


def shipped_balls() -> list[str]:
    return shipped(BALLS_DIR)


def load_ball(name_or_path: str) -> BallType:
    """A shipped ball by name (assets/balls/NAME.json), else a path to a JSON file."""
    data, path = read_named_json(BALLS_DIR, name_or_path, "ball type", BallError,
                                 shipped_balls())
    return ball_from_dict(data, fallback_name=path.stem)


def ball_type_from(value: Any) -> BallType:
    """The scenario's `ball.type`: a shipped name or file, or an object of coefficients."""
    if isinstance(value, str):
        return load_ball(value)
    return ball_from_dict(value, where="ball.type")


@functools.cache
def shipped_ball(name: str) -> BallType:
    """A shipped ball by name, read once (scenarios compare against it on every save)."""
    if name not in shipped_balls():
        raise BallError(f"no shipped ball named {schema.short(name)} (shipped: "
                        f"{', '.join(shipped_balls())})")
    return load_ball(name)


def default_ball() -> BallType:
    """The modern match ball every scenario flies unless it names another."""
    return shipped_ball(DEFAULT_BALL)
