"""A free kick set up as teams set it up: the wall 9.15 m from the ball covering
the near post, as many players as the distance calls for, and the keeper in his
usual place (physics/keeper.py). Used to move a scenario to another spot (the
keeper docs' table, the atlas). Sources: docs/keeper.md."""

from __future__ import annotations

import dataclasses
import math

from physics.pitch import WALL_DISTANCE_M
from physics.scenario import PLAYER_WIDTH_M, Scenario, Wall

OUTSIDE_POST_M = 0.25  # the outer player stands half a body outside the post's line


def wall_players(ball_xy: tuple[float, float]) -> int:
    """Coaching guidance (docs/keeper.md): 4 central within 25 m, 3 beyond or
    off-centre, 2 from wide angles (estimates from coaching sources)."""
    bx, by = ball_xy
    angle = abs(math.degrees(math.atan2(by, bx)))
    distance = math.hypot(bx, by)
    if angle > 45.0:
        return 2
    if angle > 15.0 or distance > 25.0:
        return 3
    return 4


def standard_wall(ball_xy: tuple[float, float], goal_width_m: float, like: Wall | None = None,
                  players: int | None = None, distance_m: float = WALL_DISTANCE_M,
                  spacing_m: float = PLAYER_WIDTH_M,
                  outside_post_m: float = OUTSIDE_POST_M) -> Wall:
    """The wall covering the near post (the -y post for a central kick), distance_m
    from the ball; height, thickness and jump from `like` (the scenario's own wall).

    spacing_m is the distance between neighbouring players' centres (shoulder to
    shoulder by default) and outside_post_m how far the outer player's outer edge
    stands beyond the ball-to-post line: league walls are measured wider on both
    counts (physics/realism/freeze.py)."""
    bx, by = ball_xy
    post_y = math.copysign(goal_width_m / 2, by) if abs(by) > 1e-9 else -goal_width_m / 2
    dx, dy = -bx, post_y - by
    n = math.hypot(dx, dy)
    ux, uy = dx / n, dy / n
    # Along the wall's face, towards the middle of the goal.
    tx, ty = -uy, ux
    if post_y * ty > 0:  # pointing past the post: turn it towards the middle
        tx, ty = -tx, -ty
    count = players if players is not None else wall_players(ball_xy)
    # Players' bodies from the outer edge of the first to the far edge of the last.
    width = (count - 1) * spacing_m + PLAYER_WIDTH_M
    ex = bx + distance_m * ux - outside_post_m * tx
    ey = by + distance_m * uy - outside_post_m * ty
    centre = (ex + width / 2 * tx, ey + width / 2 * ty)
    base = like or Wall((0.0, 0.0), width, 0.4, 1.85)
    return dataclasses.replace(base, center_xy=centre, width_m=width, players=count,
                               yaw_deg=None)


def free_kick_from(scenario: Scenario, ball_xy: tuple[float, float],
                   target_m: tuple[float, float, float] | None = None,
                   wall_distance_m: float = WALL_DISTANCE_M,
                   wall_players: int | None = None, wall_spacing_m: float = PLAYER_WIDTH_M,
                   wall_outside_post_m: float = OUTSIDE_POST_M) -> Scenario:
    """The scenario with the ball at ball_xy (on the grass), the standard wall and
    the keeper in his usual set-up; by default the target is the top corner over
    the wall (its side of the goal, 0.5 m inside the post and under the bar)."""
    wall = None
    if scenario.wall is not None:
        wall = standard_wall(ball_xy, scenario.goal_width_m, scenario.wall,
                             players=wall_players, distance_m=wall_distance_m,
                             spacing_m=wall_spacing_m, outside_post_m=wall_outside_post_m)
    if target_m is None:
        side = -1.0 if wall is None or wall.center_xy[1] <= ball_xy[1] * 0.5 else 1.0
        target_m = (0.0, side * (scenario.goal_width_m / 2 - 0.76), scenario.goal_height_m - 0.44)
    keeper = scenario.keeper
    if keeper is not None:
        keeper = dataclasses.replace(keeper, offset_m=None)
    z = scenario.ball_radius_m if scenario.contact == "sphere" else 0.0
    return scenario.replace(ball_position_m=(float(ball_xy[0]), float(ball_xy[1]), z),
                            wall=wall, keeper=keeper, target_m=target_m)
