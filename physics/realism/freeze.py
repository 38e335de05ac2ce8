"""Where walls and keepers stood, from StatsBomb freeze frames
(assets/realism/freeze_2004_2016.csv: x_m across, z_m out from the goal line).

The sample is biased: the 17 frames are all goals by one taker (Messi), the only
shots of these seasons with a frame. They say where walls and keepers stand
before a goal-scoring kick by a great taker, not before every kick.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from physics.pitch import GOAL_HALF_WIDTH_M, WALL_DISTANCE_M
from physics.realism.data import FREEZE_CSV, SHOTS_CSV
from physics.scenario import PLAYER_WIDTH_M

WALL_BAND_M = 1.5  # a wall's players stand within this of its nearest man
WALL_MAX_M = 13.0  # defenders further from the ball are not in the wall
# Along the wall's face, neighbours further apart than this are not one wall (a
# man posted apart, a marker): the shape is read from the longest chain.
CHAIN_GAP_M = 1.5
HALF_BODY_M = PLAYER_WIDTH_M / 2  # half a player's shoulder width
GOAL_HALF_M = GOAL_HALF_WIDTH_M


@dataclass(frozen=True)
class SetUp:
    shot_id: str
    ball_m: tuple[float, float]  # out, across
    wall_distance_m: float | None  # mean distance of the wall's players from the ball
    wall_nearest_m: float | None  # distance of its nearest player from the ball
    wall_players: int
    keeper_depth_m: float | None
    keeper_across_m: float | None
    # The wall's shape along its face, from its longest chain of players (None
    # when the chain has fewer than three): the median centre-to-centre spacing,
    # and the outer edge's distance beyond the ball-to-near-post line.
    wall_spacing_m: float | None = None
    wall_outside_post_m: float | None = None


def wall_shape(ball_m: tuple[float, float], wall: list[tuple[float, float]]
               ) -> tuple[float | None, float | None]:
    """(spacing, outside the post) of a wall's players (out, across), or Nones.

    Each player is placed by his signed distance from the line through the ball
    and the near post (the post on the ball's side; the -y post for a central
    ball, as physics/setpiece.py sets it), positive away from the goal's middle."""
    bx, by = ball_m
    side = math.copysign(1.0, by) if abs(by) > 1e-9 else -1.0
    ux, uy = -bx, side * GOAL_HALF_M - by
    n = math.hypot(ux, uy)
    nx, ny = -uy / n, ux / n
    if ny * side < 0:
        nx, ny = -nx, -ny
    offsets = sorted((x - bx) * nx + (y - by) * ny for x, y in wall)
    if not offsets:
        return None, None
    chains = [[offsets[0]]]
    for v in offsets[1:]:
        if v - chains[-1][-1] <= CHAIN_GAP_M:
            chains[-1].append(v)
        else:
            chains.append([v])
    core = max(chains, key=len)
    if len(core) < 3:
        return None, None
    return float(np.median(np.diff(core))), float(core[-1] + HALF_BODY_M)


def read_setups(freeze_csv: Path = FREEZE_CSV, shots_csv: Path = SHOTS_CSV) -> list[SetUp]:
    shots = {r["id"]: r for r in csv.DictReader(open(shots_csv, encoding="utf-8"))}
    frames: dict[str, list[dict]] = {}
    for r in csv.DictReader(open(freeze_csv, encoding="utf-8")):
        frames.setdefault(r["shot_id"], []).append(r)
    out = []
    for sid, players in frames.items():
        s = shots[sid]
        bx, by = float(s["distance_m"]), float(s["lateral_m"])
        opp = [(float(p["z_m"]), float(p["x_m"])) for p in players
               if p["teammate"] == "0" and p["keeper"] == "0"]
        # The wall: defenders between the ball and the goal, grouped round the nearest.
        ahead = [(math.hypot(x - bx, y - by), x, y) for x, y in opp if x < bx]
        ahead = sorted(d for d in ahead if d[0] <= WALL_MAX_M)
        wall = [d for d in ahead if ahead and d[0] - ahead[0][0] <= WALL_BAND_M]
        # A lone man well short of the others is a runner, not the wall.
        if len(wall) == 1 and len(ahead) > 1:
            rest = ahead[1:]
            wall = [d for d in rest if d[0] - rest[0][0] <= WALL_BAND_M]
        keeper = [(float(p["z_m"]), float(p["x_m"])) for p in players if p["keeper"] == "1"]
        spacing, outside = wall_shape((bx, by), [(x, y) for _, x, y in wall])
        out.append(SetUp(
            sid, (bx, by),
            float(np.mean([d[0] for d in wall])) if wall else None,
            float(wall[0][0]) if wall else None, len(wall),
            keeper[0][0] if keeper else None, keeper[0][1] if keeper else None,
            spacing, outside))
    return sorted(out, key=lambda u: int(u.shot_id) if u.shot_id.isdigit() else 0)


def summary(setups: list[SetUp]) -> dict:
    """Medians and ranges for docs/realism.md."""
    walls = np.array([u.wall_distance_m for u in setups if u.wall_distance_m is not None])
    nearest = np.array([u.wall_nearest_m for u in setups if u.wall_nearest_m is not None])
    players = np.array([u.wall_players for u in setups if u.wall_players])
    angle = np.array([abs(math.degrees(math.atan2(u.ball_m[1], u.ball_m[0])))
                      for u in setups if u.wall_players])
    central = players[angle <= 15.0]
    angled = players[(angle > 15.0) & (angle <= 45.0)]
    depth = np.array([u.keeper_depth_m for u in setups if u.keeper_depth_m is not None])
    spacing = np.array([u.wall_spacing_m for u in setups if u.wall_spacing_m is not None])
    outside = np.array([u.wall_outside_post_m for u in setups
                        if u.wall_outside_post_m is not None])
    return {
        "frames": len(setups),
        "wall_distance_m": {"median": float(np.median(walls)), "min": float(walls.min()),
                            "max": float(walls.max()),
                            "share_closer_than_9_15": float(np.mean(walls < WALL_DISTANCE_M))},
        "wall_nearest_m": {"median": float(np.median(nearest)), "min": float(nearest.min()),
                           "max": float(nearest.max()),
                           "share_closer_than_9_15": float(np.mean(nearest < WALL_DISTANCE_M))},
        "wall_players": {"median": float(np.median(players)), "min": int(players.min()),
                         "max": int(players.max()),
                         "central_median": float(np.median(central)),
                         "angled_median": float(np.median(angled))},
        "keeper_depth_m": {"median": float(np.median(depth)), "min": float(depth.min()),
                           "max": float(depth.max())},
        "wall_spacing_m": {"median": float(np.median(spacing)), "walls": len(spacing),
                           "q25": float(np.percentile(spacing, 25)),
                           "q75": float(np.percentile(spacing, 75))},
        "wall_outside_post_m": {"median": float(np.median(outside)), "walls": len(outside),
                                "q25": float(np.percentile(outside, 25)),
                                "q75": float(np.percentile(outside, 75))},
    }
