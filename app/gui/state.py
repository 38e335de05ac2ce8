"""The app's one state object. GUI callbacks change it (under its lock) and
signal the worker; the worker and the animator read it."""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field

import numpy as np

from physics.chance import Robustness
from physics.coaching.session import FlownKick, MeasuredKick
from physics.flight import Flight
from physics.kick import LaunchTerms
from physics.pitch import WALL_DISTANCE_M
from physics.player import PlayerProfile
from physics.scenario import Scenario, Wall

# Search ranges a coach can pick in the app (speed m/s, spin rad/s).
RANGES = {
    "scenario": None,
    "paper (30-70 m/s, 50-150 rad/s)": ((30.0, 70.0), (50.0, 150.0)),
    "human (15-35 m/s, 5-70 rad/s)": ((15.0, 35.0), (5.0, 70.0)),
}


@dataclass
class WallLayout:
    """The wall as a coach places it: relative to the line from the ball to the goal."""

    enabled: bool = True
    distance_m: float = WALL_DISTANCE_M
    offset_m: float = 0.0  # along the wall's face, + to the kicker's right
    width_m: float = 2.2
    height_m: float = 1.85
    yaw_offset_deg: float = 0.0  # 0: faces the ball
    players: int | None = None  # None: one per 0.5 m of width
    jump_m: float = 0.0  # how high the players jump at the strike
    jump_s: float | None = None  # None: the time in the air of that jump

    @staticmethod
    def from_scenario(s: Scenario) -> WallLayout:
        if s.wall is None:
            return WallLayout(enabled=False)
        bx, by = s.ball_position_m[:2]
        ux, uy = unit_to_goal(s)
        dx, dy = s.wall.center_xy[0] - bx, s.wall.center_xy[1] - by
        facing = math.degrees(s.wall.normal_rad((bx, by)))
        toward_ball = math.degrees(math.atan2(by - s.wall.center_xy[1], bx - s.wall.center_xy[0]))
        return WallLayout(
            enabled=True,
            distance_m=dx * ux + dy * uy,
            offset_m=-(dx * -uy + dy * ux),
            width_m=s.wall.width_m,
            height_m=s.wall.height_m,
            yaw_offset_deg=(facing - toward_ball + 180) % 360 - 180,
            players=s.wall.players,
            jump_m=s.wall.jump_m,
            jump_s=s.wall.jump_s,
        )

    def to_wall(self, s: Scenario, thickness_m: float) -> Wall | None:
        if not self.enabled:
            return None
        bx, by = s.ball_position_m[:2]
        ux, uy = unit_to_goal(s)
        cx = bx + self.distance_m * ux + self.offset_m * uy
        cy = by + self.distance_m * uy - self.offset_m * ux
        yaw = None
        if abs(self.yaw_offset_deg) > 1e-9:
            yaw = math.degrees(math.atan2(by - cy, bx - cx)) + self.yaw_offset_deg
        return Wall((cx, cy), self.width_m, thickness_m, self.height_m, yaw,
                    players=self.players, jump_m=self.jump_m, jump_s=self.jump_s)


def unit_to_goal(s: Scenario) -> tuple[float, float]:
    bx, by = s.ball_position_m[:2]
    n = math.hypot(bx, by)
    return -bx / n, -by / n


@dataclass
class AppState:
    scenario: Scenario
    scenario_name: str
    wall_layout: WallLayout
    wall_thickness_m: float = 0.4
    method: str = "default"
    seed: int = 0
    generations: int = 500
    ranges: str = "scenario"
    manual: LaunchTerms | None = None
    version: int = 0  # bumped on every change of the situation: stale solves stop
    solving: bool = False
    best: Flight | None = None  # best-so-far or solved kick, on the current scenario
    result_summary: dict | None = None
    history: list[tuple[int, float, float]] = field(default_factory=list)
    display: Flight | None = None  # what the ball animates along
    display_serial: int = 0
    compare_models: bool = False  # overlay the shown kick flown with the other model
    player: PlayerProfile | None = None  # its limits become the search ranges
    # Whose chance of scoring the card shows while no player is picked (the league's
    # taker, app/gui/opening.py): it does not bound the search, `player` does.
    default_taker: PlayerProfile | None = None
    objective: str = "needle"  # or "forgiving": the most likely to score for the player
    robustness: Robustness | None = None  # of the best kick, under the player's scatter
    needle_robustness: Robustness | None = None  # a forgiving solve's needle, same draws
    measured: list[MeasuredKick] = field(default_factory=list)  # the session, in order
    session_errors: list[tuple[int, str]] = field(default_factory=list)
    flown: list[FlownKick] = field(default_factory=list)  # the session flown (worker)
    atlas: object | None = None  # app.gui.panels.atlas.AtlasJob: the atlas computed or shown
    atlas_pick: dict | None = None  # the atlas spot a screen tapped, for the worker
    playing: bool = True
    slow_motion: float = 1.0
    lock: threading.RLock = field(default_factory=threading.RLock)

    def search_bounds(self) -> np.ndarray:
        """The player's limits when a player is picked, else the chosen ranges."""
        if self.player is not None:
            return self.player.search(self.scenario).bounds()
        b = self.scenario.search.bounds()
        choice = RANGES.get(self.ranges)
        if choice is not None:
            b[0], b[4] = choice
        return b

    def solve_scenario(self) -> Scenario:
        """The scenario the solver searches: the player's limits as its ranges."""
        if self.player is not None:
            return self.player.for_scenario(self.scenario)
        return self.scenario

    def set_scenario(self, scenario: Scenario, name: str | None = None) -> None:
        """A new situation: stale results go, and any running solve is cancelled."""
        with self.lock:
            self.scenario = scenario
            if name is not None:
                self.scenario_name = name
                self.wall_thickness_m = scenario.wall.thickness_m if scenario.wall else 0.4
                self.wall_layout = WallLayout.from_scenario(scenario)
                self.generations = scenario.ga.generations
            self.version += 1
            self.best = None
            self.result_summary = None
            self.robustness = None
            self.needle_robustness = None
            self.history = []
            self.show(None)

    def show(self, flight: Flight | None) -> None:
        with self.lock:
            self.display = flight
            self.display_serial += 1
