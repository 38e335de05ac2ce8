"""Scenario files: the JSON format of shared/scenarios/README.md, read into a frozen,
validated dataclass, and packed into the flat vector the kernels read."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from physics import limits, schema
from physics.atmosphere import Conditions
from physics.ball import BallError, BallType, ball_type_from, default_ball, shipped_ball
from physics.core import layout as L
from physics.files import SCENARIOS_DIR
from physics.keeper import Keeper, KeeperError, keeper_from_dict
from physics.limits import (  # the scenario file's ranges, in the one table
    MAX_BALL_Z_M,
    MAX_COST_WEIGHT,
    MAX_DT_S,
    MAX_PITCH_X_M,
    MAX_PITCH_Y_M,
    MAX_SEARCH_COMPONENT,
    MAX_WIND_MPS,
    MIN_DT_S,
    SCENARIO_RANGES,
)
from physics.pitch import GOAL_WIDTH_M


class ScenarioError(ValueError):
    """A scenario (file, field or value) that cannot be used, with the field named."""


PLAYER_WIDTH_M = 0.5  # shoulder width of a player in the wall (estimate, docs/keeper.md)


def ballistic_jump_s(jump_m: float, gravity_mps2: float = 9.81) -> float:
    """Time in the air of a jump that lifts the body by jump_m: 2 sqrt(2 h / g)."""
    return 2.0 * math.sqrt(2.0 * jump_m / gravity_mps2) if jump_m > 0 else 0.0


@dataclass(frozen=True)
class Wall:
    """The wall: a row of `players` standing shoulder to shoulder, drawn as players
    and flown as the box they fill. A jumping wall leaves the ground at the strike,
    its top rising by jump_m and back over jump_s (physics.core.kernels.wall_top)."""

    center_xy: tuple[float, float]
    width_m: float
    thickness_m: float
    height_m: float
    yaw_deg: float | None = None  # None: faces the ball
    players: int | None = None  # None: one per PLAYER_WIDTH_M of width
    jump_m: float = 0.0
    jump_s: float | None = None  # None: the ballistic time of jump_m

    @property
    def n_players(self) -> int:
        if self.players is not None:
            return self.players
        return max(1, round(self.width_m / PLAYER_WIDTH_M))

    @property
    def jump_duration_s(self) -> float:
        return self.jump_s if self.jump_s is not None else ballistic_jump_s(self.jump_m)

    def normal_rad(self, ball_xy: tuple[float, float]) -> float:
        """Angle from +x of the wall's horizontal normal (towards the ball when yaw is None)."""
        if self.yaw_deg is not None:
            return math.radians(self.yaw_deg)
        return math.atan2(ball_xy[1] - self.center_xy[1], ball_xy[0] - self.center_xy[0])


@dataclass(frozen=True)
class GASettings:
    population: int = 24
    parents: int = 6
    children: int = 6
    new: int = 12
    generations: int = 500
    refocus_every: int = 10


@dataclass(frozen=True)
class SearchRanges:
    speed_mps: tuple[float, float]
    direction: tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
    spin_rad_s: tuple[float, float]
    axis: tuple[tuple[float, float], tuple[float, float], tuple[float, float]]

    def bounds(self) -> np.ndarray:
        """(8, 2) lower/upper bounds of the genes of eq. (4.5)."""
        rows = [self.speed_mps, *self.direction, self.spin_rad_s, *self.axis]
        return np.array(rows, dtype=np.float64)


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    ball_position_m: tuple[float, float, float]
    ball_radius_m: float
    ball_mass_kg: float
    target_m: tuple[float, float, float]
    goal_width_m: float
    goal_height_m: float
    goal_depth_m: float
    wall: Wall | None
    air_density_kg_m3: float
    air_viscosity_pa_s: float
    wind_mps: tuple[float, float, float]
    gravity_mps2: float
    contact: str
    integrator: str
    dt_s: float
    t_max_s: float
    cost_weights: tuple[float, float]
    search: SearchRanges
    ga: GASettings = field(default_factory=GASettings)
    aero: str = "paper"
    spin_decay_s: float | None = None
    # Where the air's density and viscosity came from; None: given directly.
    conditions: Conditions | None = None
    keeper: Keeper | None = None  # None: an empty goal, as in the paper
    # The make of ball the measured model flies (physics/ball.py); the paper's ignores it.
    ball_type: BallType = field(default_factory=default_ball)

    def params(self) -> np.ndarray:
        """The flat float64 vector of `physics.core.layout` for the kernels."""
        p = np.zeros(L.N_PARAMS)
        p[L.BALL_X : L.BALL_Z + 1] = self.ball_position_m
        p[L.RADIUS] = self.ball_radius_m
        p[L.MASS] = self.ball_mass_kg
        p[L.TARGET_X : L.TARGET_Z + 1] = self.target_m
        p[L.GOAL_WIDTH] = self.goal_width_m
        p[L.GOAL_HEIGHT] = self.goal_height_m
        p[L.GOAL_DEPTH] = self.goal_depth_m
        if self.wall is not None:
            p[L.HAS_WALL] = 1.0
            p[L.WALL_CX], p[L.WALL_CY] = self.wall.center_xy
            p[L.WALL_WIDTH] = self.wall.width_m
            p[L.WALL_THICKNESS] = self.wall.thickness_m
            p[L.WALL_HEIGHT] = self.wall.height_m
            normal = self.wall.normal_rad(self.ball_position_m[:2])
            p[L.WALL_NORMAL_RAD] = normal
            p[L.WALL_NX], p[L.WALL_NY] = math.cos(normal), math.sin(normal)
            p[L.WALL_JUMP_M] = self.wall.jump_m
            p[L.WALL_JUMP_S] = self.wall.jump_duration_s
        p[L.AIR_DENSITY] = self.air_density_kg_m3
        p[L.AIR_VISCOSITY] = self.air_viscosity_pa_s
        p[L.WIND_X : L.WIND_Z + 1] = self.wind_mps
        p[L.GRAVITY] = self.gravity_mps2
        p[L.SPHERE_CONTACT] = 1.0 if self.contact == "sphere" else 0.0
        p[L.METHOD] = L.METHODS[self.integrator]
        p[L.DT] = self.dt_s
        p[L.T_MAX] = self.t_max_s
        p[L.W1], p[L.W2] = self.cost_weights
        p[L.AERO] = L.AEROS[self.aero]
        b = self.ball_type
        p[L.RE_CRISIS] = b.crisis_mid_reynolds
        p[L.RE_CRISIS_WIDTH] = b.crisis_width_reynolds
        p[L.CD_SUBCRITICAL] = b.cd_subcritical
        p[L.CD_SUPERCRITICAL] = b.cd_supercritical
        p[L.CD_SPIN_SCALE] = b.cd_spin_scale
        p[L.CD_SPIN_EXPONENT] = b.cd_spin_exponent
        p[L.CL_SCALE] = b.cl_scale
        p[L.CL_EXPONENT] = b.cl_exponent
        p[L.SPIN_DECAY_TAU] = self.spin_decay_s or 0.0
        return p

    def replace(self, **changes: Any) -> Scenario:
        """A validated copy with some fields changed."""
        new = dataclasses.replace(self, **changes)
        validate(new)
        return new

    def with_conditions(self, conditions: Conditions) -> Scenario:
        """A copy in other match conditions: the air's density and viscosity follow."""
        for name, message in conditions.problems():
            raise ScenarioError(f"field 'conditions.{name}' {message}")
        return self.replace(
            conditions=conditions,
            air_density_kg_m3=conditions.density_kg_m3(),
            air_viscosity_pa_s=conditions.viscosity_pa_s(),
        )

    def to_json(self) -> dict[str, Any]:
        wall = None
        if self.wall is not None:
            wall = {
                "center": list(self.wall.center_xy),
                "width": self.wall.width_m,
                "height": self.wall.height_m,
                "thickness": self.wall.thickness_m,
                "yaw_deg": self.wall.yaw_deg,
            }
            if self.wall.players is not None:
                wall["players"] = self.wall.players
            if self.wall.jump_m > 0:
                wall["jump_m"] = self.wall.jump_m
                if self.wall.jump_s is not None:
                    wall["jump_s"] = self.wall.jump_s
        s = self.search
        data: dict[str, Any] = {
            "name": self.name,
            "description": self.description,
            "ball": {
                "position": list(self.ball_position_m),
                "radius": self.ball_radius_m,
                "mass": self.ball_mass_kg,
                "type": ball_type_json(self.ball_type),
            },
            "target": list(self.target_m),
            "goal": {
                "width": self.goal_width_m,
                "height": self.goal_height_m,
                "depth": self.goal_depth_m,
            },
            "wall": wall,
            "air": {
                "density": self.air_density_kg_m3,
                "viscosity": self.air_viscosity_pa_s,
                "wind": list(self.wind_mps),
            },
            "conditions": None,
            "gravity": self.gravity_mps2,
            "contact": self.contact,
            "integrator": {"method": self.integrator, "dt": self.dt_s},
            "t_max": self.t_max_s,
            "cost_weights": list(self.cost_weights),
            "search": {
                "speed": list(s.speed_mps),
                "direction": [list(r) for r in s.direction],
                "spin": list(s.spin_rad_s),
                "axis": [list(r) for r in s.axis],
            },
            "ga": dataclasses.asdict(self.ga),
            "aero": self.aero,
        }
        if self.spin_decay_s is not None:
            data["spin_decay_s"] = self.spin_decay_s
        if self.keeper is not None:
            data["keeper"] = self.keeper.to_json()
        if self.conditions is None:
            del data["conditions"]
        else:
            c = self.conditions
            data["conditions"] = {
                "altitude_m": c.altitude_m,
                "temperature_c": c.temperature_c,
                "relative_humidity": c.relative_humidity,
            }
            # The air follows from the conditions; writing both would contradict.
            del data["air"]["density"], data["air"]["viscosity"]
        return data


# --------------------------------------------------------------------------- reading

# Every key a scenario file may have (docs/scenarios.md); any other is refused with
# the nearest of these, so a misspelt optional field is not silently dropped.
KEYS = ("name", "description", "frame", "ball", "target", "goal", "wall", "air", "conditions",
        "gravity", "contact", "integrator", "t_max", "cost_weights", "search", "ga", "aero",
        "spin_decay_s", "keeper")
BLOCK_KEYS = {
    "ball": ("position", "radius", "mass", "type"),
    "goal": ("width", "height", "depth"),
    "wall": ("center", "width", "height", "thickness", "yaw_deg", "players", "jump_m",
             "jump_s"),
    "air": ("density", "viscosity", "wind"),
    "conditions": ("altitude_m", "temperature_c", "relative_humidity"),
    "integrator": ("method", "dt"),
    "search": ("speed", "direction", "spin", "axis"),
    "ga": tuple(f.name for f in dataclasses.fields(GASettings)),
}
CONTACTS = ("point", "sphere")


def _get(data: dict, path: str, default: Any = ...) -> Any:
    node: Any = data
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            if default is not ...:
                return default
            raise ScenarioError(f"missing field '{path}'")
        node = node[key]
    return node


def _number(value: Any, path: str) -> float:
    return schema.number(value, path, ScenarioError)


def _vector(value: Any, path: str, n: int) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise ScenarioError(f"field '{path}' must be a list of {n} numbers, "
                            f"got {schema.short(value)}")
    return tuple(_number(v, f"{path}[{i}]") for i, v in enumerate(value))


def _integer(value: Any, path: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ScenarioError(f"field '{path}' must be an integer, got {schema.short(value)}")
    return value


def _range(value: Any, path: str) -> tuple[float, float]:
    lo, hi = _vector(value, path, 2)
    if not lo <= hi:
        raise ScenarioError(f"field '{path}' is an inverted range [{lo}, {hi}]")
    return lo, hi


def _ranges3(value: Any, path: str) -> tuple[tuple[float, float], ...]:
    """One [lo, hi] for all three components, or a list of three ranges."""
    if isinstance(value, (list, tuple)) and len(value) == 3 and isinstance(value[0], list):
        return tuple(_range(v, f"{path}[{i}]") for i, v in enumerate(value))
    r = _range(value, path)
    return (r, r, r)


def _block(data: dict, key: str, known: tuple[str, ...], nullable: bool = False,
           default: Any = ...) -> dict | None:
    """A nested object, its type and its keys checked before anything is read from it."""
    value = _get(data, key, default)
    block = schema.obj(value, key, ScenarioError, nullable=nullable)
    if block is not None:
        schema.check_keys(block, known, key, ScenarioError)
    return block


def from_dict(data: Any, fallback_name: str = "scenario") -> Scenario:
    """Build and validate a Scenario from parsed JSON: every key known, every value of
    the right type and inside the ranges of docs/scenarios.md."""
    if not isinstance(data, dict):
        raise ScenarioError("a scenario must be a JSON object")
    schema.check_keys(data, KEYS, "", ScenarioError)
    for key in ("ball", "goal", "air", "integrator", "search"):  # the required blocks
        _block(data, key, BLOCK_KEYS[key])
    wall_data = _block(data, "wall", BLOCK_KEYS["wall"], nullable=True)
    wall = None
    if wall_data is not None:
        yaw = wall_data.get("yaw_deg")
        players = wall_data.get("players")
        jump_s = wall_data.get("jump_s")
        wall = Wall(
            center_xy=_vector(_get(data, "wall.center"), "wall.center", 2),
            width_m=_number(_get(data, "wall.width"), "wall.width"),
            thickness_m=_number(_get(data, "wall.thickness"), "wall.thickness"),
            height_m=_number(_get(data, "wall.height"), "wall.height"),
            yaw_deg=None if yaw is None else _number(yaw, "wall.yaw_deg"),
            players=None if players is None else _integer(players, "wall.players"),
            jump_m=_number(wall_data.get("jump_m", 0.0), "wall.jump_m"),
            jump_s=None if jump_s is None else _number(jump_s, "wall.jump_s"),
        )
    ga_data = _block(data, "ga", BLOCK_KEYS["ga"], default={})
    defaults = GASettings()
    ga = GASettings(
        **{
            f.name: _integer(ga_data.get(f.name, getattr(defaults, f.name)), f"ga.{f.name}")
            for f in dataclasses.fields(GASettings)
        }
    )
    contact = schema.choice(_get(data, "contact"), "contact", ScenarioError, CONTACTS)
    method = schema.choice(_get(data, "integrator.method"), "integrator.method",
                           ScenarioError, L.METHODS)
    aero_model = schema.choice(data.get("aero", "paper"), "aero", ScenarioError, L.AEROS)
    conditions = _conditions(data)
    if conditions is None:
        density = _number(_get(data, "air.density"), "air.density")
        viscosity = _number(_get(data, "air.viscosity"), "air.viscosity")
    else:
        density = conditions.density_kg_m3()
        viscosity = conditions.viscosity_pa_s()
    decay = data.get("spin_decay_s")
    name = schema.text(data.get("name", fallback_name), "name", ScenarioError, 200)
    description = schema.text(data.get("description", ""), "description", ScenarioError)
    if "frame" in data:
        schema.text(data["frame"], "frame", ScenarioError)
    scenario = Scenario(
        name=name,
        description=description,
        ball_position_m=_vector(_get(data, "ball.position"), "ball.position", 3),
        ball_radius_m=_number(_get(data, "ball.radius"), "ball.radius"),
        ball_mass_kg=_number(_get(data, "ball.mass"), "ball.mass"),
        target_m=_vector(_get(data, "target"), "target", 3),
        goal_width_m=_number(_get(data, "goal.width"), "goal.width"),
        goal_height_m=_number(_get(data, "goal.height"), "goal.height"),
        goal_depth_m=_number(_get(data, "goal.depth"), "goal.depth"),
        wall=wall,
        air_density_kg_m3=density,
        air_viscosity_pa_s=viscosity,
        wind_mps=_vector(_get(data, "air.wind"), "air.wind", 3),
        gravity_mps2=_number(_get(data, "gravity"), "gravity"),
        contact=contact,
        integrator=method,
        dt_s=_number(_get(data, "integrator.dt"), "integrator.dt"),
        t_max_s=_number(_get(data, "t_max"), "t_max"),
        cost_weights=_vector(_get(data, "cost_weights"), "cost_weights", 2),
        search=SearchRanges(
            speed_mps=_range(_get(data, "search.speed"), "search.speed"),
            direction=_ranges3(_get(data, "search.direction"), "search.direction"),
            spin_rad_s=_range(_get(data, "search.spin"), "search.spin"),
            axis=_ranges3(_get(data, "search.axis"), "search.axis"),
        ),
        ga=ga,
        aero=aero_model,
        spin_decay_s=None if decay is None else _number(decay, "spin_decay_s"),
        conditions=conditions,
        keeper=_keeper(data),
        ball_type=_ball_type(data),
    )
    validate(scenario)
    return scenario


def _ball_type(data: dict) -> BallType:
    """`ball.type`: a shipped ball's name, a ball file, or an object of coefficients;
    left out, the modern match ball."""
    value = data["ball"].get("type")
    if value is None:
        return default_ball()
    try:
        return ball_type_from(value)
    except BallError as exc:
        raise ScenarioError(str(exc)) from None


def ball_type_json(ball: BallType) -> str | dict:
    """A shipped ball by its name, any other (a file, a calibrated ball) in full, so
    that a saved scenario flies the same ball wherever it is opened."""
    try:
        if shipped_ball(ball.name) == ball:
            return ball.name
    except BallError:
        pass
    return ball.to_json()


def _keeper(data: dict) -> Keeper | None:
    goal = data.get("goal") if isinstance(data.get("goal"), dict) else {}
    try:
        return keeper_from_dict(data.get("keeper"), goal.get("width", GOAL_WIDTH_M),
                                goal.get("depth", 2.0))
    except KeeperError as exc:
        raise ScenarioError(str(exc)) from None


def _conditions(data: dict) -> Conditions | None:
    """The optional `conditions` block: altitude, temperature and humidity, from
    which the air's density and viscosity follow (physics/atmosphere.py)."""
    block = data.get("conditions")
    if block is None:
        return None
    schema.obj(block, "conditions", ScenarioError, nullable=True)
    schema.check_keys(block, BLOCK_KEYS["conditions"], "conditions", ScenarioError)
    air = data.get("air", {})
    if isinstance(air, dict) and ("density" in air or "viscosity" in air):
        raise ScenarioError(
            "fields 'air.density'/'air.viscosity' and 'conditions' contradict: give one"
        )
    temperature = block.get("temperature_c")
    c = Conditions(
        altitude_m=_number(block.get("altitude_m", 0.0), "conditions.altitude_m"),
        temperature_c=None if temperature is None
        else _number(temperature, "conditions.temperature_c"),
        relative_humidity=_number(block.get("relative_humidity", 0.0),
                                  "conditions.relative_humidity"),
    )
    for name, message in c.problems():
        raise ScenarioError(f"field 'conditions.{name}' {message}")
    return c


def _check_ranges(s: Scenario) -> None:
    """Every number finite, of the right type and inside its physical range; names
    known. Runs on every Scenario, from a file or from `replace` (the app, the API)."""
    def num(path: str, value: Any, lo: float | None = None, hi: float | None = None,
            unit: str = "", lo_open: bool = False) -> float:
        if path in SCENARIO_RANGES and lo is None:
            r = SCENARIO_RANGES[path]
            lo, hi, unit, lo_open = r.lo, r.hi, r.unit, r.lo_open
        return schema.number(value, path, ScenarioError, lo, hi, unit, lo_open)

    schema.text(s.name, "name", ScenarioError, 200)
    schema.choice(s.contact, "contact", ScenarioError, CONTACTS)
    schema.choice(s.integrator, "integrator.method", ScenarioError, L.METHODS)
    schema.choice(s.aero, "aero", ScenarioError, L.AEROS)
    for path, value in (("ball.radius", s.ball_radius_m), ("ball.mass", s.ball_mass_kg),
                        ("goal.width", s.goal_width_m), ("goal.height", s.goal_height_m),
                        ("goal.depth", s.goal_depth_m), ("air.density", s.air_density_kg_m3),
                        ("air.viscosity", s.air_viscosity_pa_s), ("gravity", s.gravity_mps2),
                        ("t_max", s.t_max_s)):
        num(path, value)
    if s.spin_decay_s is not None:
        num("spin_decay_s", s.spin_decay_s)
    num("integrator.dt", s.dt_s, MIN_DT_S, MAX_DT_S[s.integrator], "s")
    bx, by, bz = (num(f"ball.position[{i}]", v) for i, v in enumerate(_three(
        s.ball_position_m, "ball.position")))
    num("ball.position[0]", bx, 0.0, MAX_PITCH_X_M, "m")
    num("ball.position[1]", by, -MAX_PITCH_Y_M, MAX_PITCH_Y_M, "m")
    num("ball.position[2]", bz, 0.0, MAX_BALL_Z_M, "m")
    for i, v in enumerate(_three(s.target_m, "target")):
        num(f"target[{i}]", v)
    for i, v in enumerate(_three(s.wind_mps, "air.wind")):
        num(f"air.wind[{i}]", v, -MAX_WIND_MPS, MAX_WIND_MPS, "m/s")
    if not isinstance(s.cost_weights, (tuple, list)) or len(s.cost_weights) != 2:
        raise ScenarioError("field 'cost_weights' must be [w1, w2]")
    # w1 > 0: with w1 = 0 every miss costs the same (a ground ball costs 0 with w2 = 0)
    # and the solver has nothing to follow.
    num("cost_weights[0]", s.cost_weights[0], 0.0, MAX_COST_WEIGHT, lo_open=True)
    num("cost_weights[1]", s.cost_weights[1], 0.0, MAX_COST_WEIGHT)
    b = s.search.bounds()
    if not np.all(np.isfinite(b)):
        raise ScenarioError("field 'search' must hold finite numbers")
    for row, path, lo, hi in ((0, "search.speed", 0.0, limits.KICK_MAX_SPEED_MPS),
                              (4, "search.spin", 0.0, limits.KICK_MAX_SPIN_RAD_S)):
        if not (lo <= b[row, 0] and b[row, 1] <= hi):
            raise ScenarioError(f"field '{path}' must lie in {schema.interval(lo, hi)}, "
                                f"got {list(b[row])}")
    for rows, path in (((1, 2, 3), "search.direction"), ((5, 6, 7), "search.axis")):
        part = b[list(rows)]
        if np.abs(part).max() > MAX_SEARCH_COMPONENT:
            raise ScenarioError(f"field '{path}' components must lie in "
                                f"[-{MAX_SEARCH_COMPONENT:g}, {MAX_SEARCH_COMPONENT:g}]")
        if np.all(part == 0.0):
            raise ScenarioError(f"field '{path}' allows only the zero vector")
    ga = s.ga
    for name, lo, hi in (("population", 1, limits.MAX_POPULATION),
                         ("parents", 1, limits.MAX_POPULATION),
                         ("children", 1, limits.MAX_POPULATION),
                         ("new", 0, limits.MAX_POPULATION),
                         ("generations", 1, limits.MAX_GENERATIONS),
                         ("refocus_every", 0, limits.MAX_GENERATIONS)):
        schema.integer(getattr(ga, name), f"ga.{name}", ScenarioError, lo, hi)
    if ga.population * ga.generations > limits.MAX_EVALUATIONS:
        raise ScenarioError(
            f"fields 'ga.population' x 'ga.generations' ({ga.population:,} x "
            f"{ga.generations:,}) exceed the budget of {limits.MAX_EVALUATIONS:,} kicks")
    if s.wall is not None:
        w = s.wall
        cx, cy = (num(f"wall.center[{i}]", v) for i, v in enumerate(_pair(w.center_xy)))
        num("wall.center[0]", cx, 0.0, MAX_PITCH_X_M, "m")
        num("wall.center[1]", cy, -MAX_PITCH_Y_M, MAX_PITCH_Y_M, "m")
        for path, value in (("wall.width", w.width_m), ("wall.thickness", w.thickness_m),
                            ("wall.height", w.height_m)):
            num(path, value)
        if w.yaw_deg is not None:
            num("wall.yaw_deg", w.yaw_deg)


def _three(value: Any, path: str) -> tuple:
    if not isinstance(value, (tuple, list, np.ndarray)) or len(value) != 3:
        raise ScenarioError(f"field '{path}' must be a list of 3 numbers, "
                            f"got {schema.short(value)}")
    return tuple(value)


def _pair(value: Any) -> tuple:
    if not isinstance(value, (tuple, list, np.ndarray)) or len(value) != 2:
        raise ScenarioError(f"field 'wall.center' must be [x, y], got {schema.short(value)}")
    return tuple(value)


def validate(s: Scenario) -> None:
    """Raise ScenarioError naming the first field that makes the scenario unusable."""
    _check_ranges(s)
    if s.dt_s > s.t_max_s:
        raise ScenarioError(f"field 'integrator.dt' ({s.dt_s}) is longer than 't_max'")
    if s.t_max_s / s.dt_s > 2_000_000:
        raise ScenarioError("fields 'integrator.dt' and 't_max' ask for over 2 million steps")
    if any(w < 0 for w in s.cost_weights):
        raise ScenarioError(f"field 'cost_weights' must not be negative, got {s.cost_weights}")
    tx, ty, tz = s.target_m
    if abs(tx) > 1e-9 or abs(ty) > s.goal_width_m / 2 or not 0 <= tz <= s.goal_height_m:
        raise ScenarioError(
            f"field 'target' {list(s.target_m)} is outside the goal mouth "
            f"(x = 0, |y| <= {s.goal_width_m / 2}, 0 <= z <= {s.goal_height_m})"
        )
    bx, by, bz = s.ball_position_m
    if bx <= s.ball_radius_m:
        raise ScenarioError(
            f"field 'ball.position' {list(s.ball_position_m)} must be on the pitch (x > R)"
        )
    if bz < 0:
        raise ScenarioError(f"field 'ball.position' {list(s.ball_position_m)} is below the ground")
    if s.contact == "sphere" and bz < s.ball_radius_m - 1e-9:
        raise ScenarioError(
            f"field 'ball.position' z = {bz} is below the ball's radius (sphere contact)"
        )
    if s.wall is not None:
        w = s.wall
        for name, value in (
            ("wall.width", w.width_m),
            ("wall.thickness", w.thickness_m),
            ("wall.height", w.height_m),
        ):
            if not value > 0:
                raise ScenarioError(f"field '{name}' must be positive, got {value}")
        if w.players is not None and not 1 <= w.players <= 11:
            raise ScenarioError(f"field 'wall.players' must lie in [1, 11], got {w.players}")
        if not 0.0 <= w.jump_m <= 1.0:
            raise ScenarioError(f"field 'wall.jump_m' must lie in [0, 1] m, got {w.jump_m}")
        if w.jump_s is not None and not 0.1 <= w.jump_s <= 2.0:
            raise ScenarioError(f"field 'wall.jump_s' must lie in [0.1, 2] s, got {w.jump_s}")
        if math.hypot(bx - w.center_xy[0], by - w.center_xy[1]) < 1e-9 and w.yaw_deg is None:
            raise ScenarioError("field 'wall.center' is on the ball")
        from physics.core.kernels import goal_box_distance, wall_distance

        p = s.params()
        if wall_distance(p, bx, by, bz) <= s.ball_radius_m:
            raise ScenarioError("field 'wall' overlaps the ball")
        normal = w.normal_rad((bx, by))
        nx, ny = math.cos(normal), math.sin(normal)
        for su in (-0.5, 0.5):
            for sw in (-0.5, 0.5):
                cx = w.center_xy[0] + su * w.thickness_m * nx - sw * w.width_m * ny
                cy = w.center_xy[1] + su * w.thickness_m * ny + sw * w.width_m * nx
                if cx <= 0.0 or goal_box_distance(p, cx, cy, 0.0) <= 0.0:
                    raise ScenarioError(
                        "field 'wall' overlaps the goal: the wall must stand on the pitch (x > 0)"
                    )
    ga = s.ga
    for name in ("population", "parents", "children", "generations", "refocus_every"):
        if getattr(ga, name) < (0 if name == "refocus_every" else 1):
            raise ScenarioError(f"field 'ga.{name}' must be positive, got {getattr(ga, name)}")
    if ga.new < 0:
        raise ScenarioError(f"field 'ga.new' must not be negative, got {ga.new}")
    if ga.parents > ga.population:
        raise ScenarioError(
            f"field 'ga.parents' ({ga.parents}) exceeds 'ga.population' ({ga.population})"
        )
    if ga.parents + ga.children + ga.new != ga.population:
        raise ScenarioError(
            f"fields 'ga.parents' + 'ga.children' + 'ga.new' "
            f"({ga.parents} + {ga.children} + {ga.new}) must equal 'ga.population' "
            f"({ga.population})"
        )
    b = s.search.bounds()
    if b[0, 0] <= 0:
        raise ScenarioError(f"field 'search.speed' must be positive, got {list(b[0])}")
    if b[4, 0] < 0:
        raise ScenarioError(f"field 'search.spin' must not be negative, got {list(b[4])}")


def describe_air(s: Scenario) -> str:
    """One line on the aerodynamics and the air, for reports."""
    where = s.conditions.describe() if s.conditions is not None else (
        f"air {s.air_density_kg_m3:.3f} kg/m^3")
    decay = f", spin decays with tau {s.spin_decay_s:g} s" if s.spin_decay_s else ""
    return f"{s.aero} aerodynamics, {where}{decay}"


def load(name_or_path: str) -> Scenario:
    """A shipped scenario by name (assets/scenarios/NAME.json), else a path to a JSON file."""
    data, path = schema.read_named(SCENARIOS_DIR, name_or_path, "scenario", ScenarioError,
                                   shipped_names())
    return from_dict(data, fallback_name=path.stem)


def shipped_names() -> list[str]:
    return sorted(p.stem for p in SCENARIOS_DIR.glob("*.json"))
