"""The 3D scene, to scale in the scenario's frame: pitch, markings, goal, wall,
target, ball, flights and arrows, the goalkeeper and the wall's players. Handles
are made once, then updated in place."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import viser

from physics import pitch as P
from physics.flight import Flight
from physics.scenario import Scenario

PITCH_DEPTH_M = 45.0
LINE_Z_M = 0.012  # markings sit just above the grass, against z-fighting
WHITE = (245, 245, 245)
BEST_COLOR = (255, 196, 0)
GLOVE_COLOR = (0, 215, 230)  # cyan: the keeper's gloves, and the copies he saves
MANUAL_COLOR = (60, 160, 255)
COMPARE_COLOR = (250, 150, 30)  # the same kick flown with the other aerodynamic model
# Monte Carlo copies on the goal line, by category of physics.chance.CATEGORIES.
# The 7th, "saved", is the keeper's glove cyan.
CATEGORY_COLORS = np.array([(40, 200, 70), (200, 40, 40), (250, 150, 30), (170, 60, 220),
                            (255, 255, 255), (120, 120, 120), GLOVE_COLOR], np.uint8)
ELLIPSE_COLOR = (20, 20, 20)
SESSION_GOAL_COLOR = (40, 200, 70)
SESSION_MISS_COLOR = (230, 60, 60)
VELOCITY_COLOR = (255, 80, 60)
SPIN_COLOR = (40, 120, 255)
# The ball: true size (a size-5 ball, the scenario's radius), in a high-visibility
# yellow (as the winter match balls) that stands out from the grass and the white
# markings, with black seams so that its spin shows in slow motion.
BALL_COLOR = (255, 226, 0)
SEAM_COLOR = (20, 20, 20)
SHADOW_COLOR = (28, 62, 28)  # the flight's and the ball's shadow on the grass
# The trail is coloured by time: yellow at the strike to red at the end.
TRAIL_START = np.array([255, 190, 0], np.float32)
TRAIL_END = np.array([200, 0, 40], np.float32)
GRASS_LIGHT = (92, 166, 74)
GRASS_DARK = (74, 146, 60)
STRIPE_M = P.GOAL_AREA_DEPTH_M  # mowing stripes across the pitch, as grounds mow them
SKY_TOP = (92, 150, 214)
SKY_HORIZON = (222, 236, 246)


ATLAS_PIXELS_PER_SPOT = 8  # a crisp square per spot, with a one-pixel gap between them


def atlas_image(rows: list[dict], spacing_m: float):
    """(RGBA image, centre (x, y), (width, height) in m) of the atlas's spots: the
    image lies in the grass's plane, its columns along +x, its first row at +y;
    no spot (the penalty area, spots not done yet) is transparent."""
    from physics.coaching.colour import colors_for

    xs = np.array([r["x_m"] for r in rows])
    ys = np.array([r["y_m"] for r in rows])
    x0, y0 = xs.min(), ys.min()
    nx = int(round((xs.max() - x0) / spacing_m)) + 1
    ny = int(round((ys.max() - y0) / spacing_m)) + 1
    k = ATLAS_PIXELS_PER_SPOT
    image = np.zeros((ny * k, nx * k, 4), np.uint8)
    colors = colors_for(np.array([r["p_goal"] for r in rows]))
    for x, y, c in zip(xs, ys, colors, strict=True):
        i = ny - 1 - int(round((y - y0) / spacing_m))  # row 0 is the +y edge
        j = int(round((x - x0) / spacing_m))
        image[i * k:(i + 1) * k - 1, j * k:(j + 1) * k - 1, :3] = c
        image[i * k:(i + 1) * k - 1, j * k:(j + 1) * k - 1, 3] = 235
    width, height = nx * spacing_m, ny * spacing_m
    center = (x0 - spacing_m / 2 + width / 2, y0 - spacing_m / 2 + height / 2)
    return image, center, (width, height)


def yaw_quaternion(angle_rad: float) -> tuple[float, float, float, float]:
    return (math.cos(angle_rad / 2), 0.0, 0.0, math.sin(angle_rad / 2))


def polyline_segments(points: np.ndarray) -> np.ndarray:
    """(n, 3) points to (n-1, 2, 3) segments."""
    points = np.asarray(points, dtype=np.float32)
    if len(points) < 2:
        points = np.vstack([points, points])[:2]
    return np.stack([points[:-1], points[1:]], axis=1)


def arc(center, radius, a0, a1, n=48, z=LINE_Z_M) -> np.ndarray:
    t = np.linspace(a0, a1, n)
    return np.column_stack([center[0] + radius * np.cos(t), center[1] + radius * np.sin(t),
                            np.full(n, z)])


def pitch_markings(goal_width_m: float) -> np.ndarray:
    """Goal line, goal area, penalty area, penalty spot and arc (Laws of the Game)."""
    half = goal_width_m / 2
    segs = []

    def box(depth, half_w):
        pts = np.array([[0, -half_w], [depth, -half_w], [depth, half_w], [0, half_w]])
        pts = np.column_stack([pts, np.full(4, LINE_Z_M)])
        segs.append(polyline_segments(pts))

    segs.append(polyline_segments(np.array([[0, -P.PITCH_HALF_WIDTH_M, LINE_Z_M],
                                            [0, P.PITCH_HALF_WIDTH_M, LINE_Z_M]])))
    box(P.GOAL_AREA_DEPTH_M, half + P.GOAL_AREA_DEPTH_M)
    box(P.PENALTY_AREA_DEPTH_M, half + P.PENALTY_AREA_DEPTH_M)
    spot = (P.PENALTY_MARK_M, 0.0)
    # The arc is the part of the 9.15 m circle about the spot outside the area.
    a = math.acos((P.PENALTY_AREA_DEPTH_M - spot[0]) / P.CIRCLE_RADIUS_M)
    segs.append(polyline_segments(arc(spot, P.CIRCLE_RADIUS_M, -a, a)))
    segs.append(polyline_segments(arc(spot, 0.11, 0, 2 * math.pi, n=12)))
    return np.concatenate(segs).astype(np.float32)


def net_segments(s: Scenario, spacing_m: float = 0.25) -> np.ndarray:
    w, h, d = s.goal_width_m / 2, s.goal_height_m, s.goal_depth_m
    segs = []
    for y in np.arange(-w, w + 1e-9, spacing_m):
        segs.append([[-d, y, 0], [-d, y, h]])
        segs.append([[0, y, h], [-d, y, h]])
    for z in np.arange(0, h + 1e-9, spacing_m):
        segs.append([[-d, -w, z], [-d, w, z]])
        for side in (-w, w):
            segs.append([[0, side, z], [-d, side, z]])
    for x in np.arange(-d, 0 + 1e-9, spacing_m):
        segs.append([[x, -w, h], [x, w, h]])
        for side in (-w, w):
            segs.append([[x, side, 0], [x, side, h]])
    return np.array(segs, dtype=np.float32)


def flight_segments(flight: Flight) -> np.ndarray:
    return polyline_segments(flight.positions_m)


def trail_colors(flight: Flight) -> np.ndarray:
    """(n-1, 2, 3) colours of a flight's segments, from the strike to its end."""
    t = np.asarray(flight.times_s, dtype=np.float32)
    if len(t) < 2:
        return np.broadcast_to(TRAIL_START.astype(np.uint8), (1, 2, 3)).copy()
    a = (t - t[0]) / max(float(t[-1] - t[0]), 1e-6)
    c = (1 - a)[:, None] * TRAIL_START + a[:, None] * TRAIL_END
    c = c.astype(np.uint8)
    return np.stack([c[:-1], c[1:]], axis=1)


def shadow_segments(flight: Flight) -> np.ndarray:
    """The flight straight down on the grass (the sun overhead)."""
    p = np.array(flight.positions_m, dtype=np.float32)
    p[:, 2] = LINE_Z_M + 0.004
    return polyline_segments(p)


def stripes_image(n_stripes: int) -> np.ndarray:
    """Mowing stripes: alternating bands across x (parallel to the goal line)."""
    k = 16  # pixels a stripe, so the bands stay crisp when the image is filtered
    col = np.zeros((n_stripes * k, 3), np.uint8)
    for i in range(n_stripes):
        col[i * k:(i + 1) * k] = GRASS_LIGHT if i % 2 == 0 else GRASS_DARK
    return np.broadcast_to(col[None, :, :], (4, n_stripes * k, 3)).copy()


def sky_image(height: int = 128) -> np.ndarray:
    """A vertical gradient, deep blue at the top to pale at the horizon."""
    a = np.linspace(0.0, 1.0, height)[:, None] ** 0.8
    col = (1 - a) * np.array(SKY_TOP) + a * np.array(SKY_HORIZON)
    return np.broadcast_to(col[:, None, :].astype(np.uint8), (height, 2, 3)).copy()


def seam_segments(radius_m: float, n: int = 40) -> np.ndarray:
    """Two seams round the ball (like a tennis ball's, in three rings), a hair
    outside its surface: a spinning ball shows them turning."""
    rings = []
    t = np.linspace(0, 2 * np.pi, n + 1)
    r = radius_m * 1.02
    rings.append(np.column_stack([r * np.cos(t), r * np.sin(t), np.zeros_like(t)]))
    rings.append(np.column_stack([r * np.cos(t), np.zeros_like(t), r * np.sin(t)]))
    rings.append(np.column_stack([np.zeros_like(t), r * np.cos(t), r * np.sin(t)]))
    return np.concatenate([polyline_segments(ring) for ring in rings]).astype(np.float32)


def axis_angle(axis, angle_rad: float) -> tuple[float, float, float, float]:
    a = np.asarray(axis, dtype=np.float64)
    n = float(np.linalg.norm(a))
    if n < 1e-12:
        return (1.0, 0.0, 0.0, 0.0)
    a = a / n * math.sin(angle_rad / 2)
    return (math.cos(angle_rad / 2), float(a[0]), float(a[1]), float(a[2]))


def show_flight(line: viser.LineSegmentsHandle, flight: Flight | None) -> None:
    """A flight's line in place, or hidden when there is none."""
    if flight is None:
        line.visible = False
        return
    line.points = flight_segments(flight)
    line.visible = True


# --------------------------------------------------------------------------- figures
# Low-poly players to scale. Proportions are fractions of standing height, after
# Drillis & Contini's segment table (hip joint about 0.52, shoulder 0.82, chin 0.87,
# shoulder width 0.26); limbs are plain cylinders, the head an icosphere.
SKIN = (222, 170, 130)
KEEPER_KIT = (190, 235, 30)  # a goalkeeper's lime jersey, unlike either outfield kit
KEEPER_SHORTS = (25, 25, 25)
WALL_KIT = (200, 40, 40)  # the defending side's shirts (the wall was a red box)
WALL_SHORTS = (245, 245, 245)
MAX_WALL_PLAYERS = 11  # the most physics.scenario.validate allows
HIP, SHOULDER, NECK, HEAD_R = 0.52, 0.82, 0.855, 0.065
LEG_R, ARM_R, TORSO_DEPTH, SHOULDERS = 0.042, 0.028, 0.12, 0.26
GLOVE_R_M = 0.06


def qmul(a, b) -> tuple[float, float, float, float]:
    """Hamilton product a * b of wxyz quaternions (b is applied first)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def quat_matrix(q) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def z_to(v: np.ndarray) -> tuple[float, float, float, float]:
    """The rotation that takes +z (a cylinder's axis) to the direction of v."""
    n = float(np.linalg.norm(v))
    if n < 1e-9:
        return (1.0, 0.0, 0.0, 0.0)
    u = v / n
    axis = np.array([-u[1], u[0], 0.0])  # z x u
    s = float(np.linalg.norm(axis))
    if s < 1e-9:
        return (1.0, 0.0, 0.0, 0.0) if u[2] > 0 else (0.0, 1.0, 0.0, 0.0)
    half = math.atan2(s, float(u[2])) / 2
    axis = axis / s * math.sin(half)
    return (math.cos(half), float(axis[0]), float(axis[1]), float(axis[2]))


def limb(handle: viser.CylinderHandle, a: np.ndarray, b: np.ndarray) -> None:
    """A cylinder from a to b (in its parent's frame)."""
    handle.position = tuple(float(x) for x in (a + b) / 2)
    handle.wxyz = z_to(b - a)
    handle.height = max(float(np.linalg.norm(b - a)), 0.02)


@dataclass
class Body:
    """One player under one frame: legs, torso, head and arms. The frame's origin is
    where `shape` puts it (the feet for the wall, the centre of mass for the keeper)."""

    root: viser.FrameHandle
    legs: tuple[viser.CylinderHandle, viser.CylinderHandle]
    torso: viser.BoxHandle
    head: viser.IcosphereHandle
    arms: tuple[viser.CylinderHandle, viser.CylinderHandle]

    @staticmethod
    def add(sc, name: str, kit, shorts, visible: bool = True) -> Body:
        root = sc.add_frame(name, show_axes=False, visible=visible)

        def cyl(part, color):
            return sc.add_cylinder(f"{name}/{part}", radius=0.05, height=1.0, color=color,
                                   radial_segments=8, flat_shading=True)

        return Body(root, (cyl("leg_l", shorts), cyl("leg_r", shorts)),
                    sc.add_box(f"{name}/torso", color=kit, dimensions=(0.2, 0.4, 0.6)),
                    sc.add_icosphere(f"{name}/head", radius=0.1, color=SKIN, subdivisions=1,
                                     flat_shading=True),
                    (cyl("arm_l", kit), cyl("arm_r", kit)))

    def shape(self, height_m: float, width_m: float, feet_z: float,
              arms_down: bool = True) -> None:
        """Lay the parts out for a player height_m tall and width_m wide (arms
        included), feet at feet_z in the frame; arms_down hangs the arms at the sides
        (the wall), else the animator places them (the keeper)."""
        h = height_m
        torso_w = max(min(SHOULDERS * h, width_m - 4 * ARM_R * h), 0.15 * h)
        leg_y = min(0.055 * h, torso_w / 4)
        for side, leg in zip((-1, 1), self.legs, strict=True):
            leg.radius = LEG_R * h
            limb(leg, np.array([0.0, side * leg_y, feet_z]),
                 np.array([0.0, side * leg_y, feet_z + HIP * h]))
        self.torso.dimensions = (TORSO_DEPTH * h, torso_w, (NECK - HIP) * h)
        self.torso.position = (0.0, 0.0, feet_z + (HIP + NECK) / 2 * h)
        self.head.radius = HEAD_R * h
        self.head.position = (0.0, 0.0, feet_z + (1.0 - HEAD_R) * h)
        arm_y = torso_w / 2 + ARM_R * h
        for side, arm in zip((-1, 1), self.arms, strict=True):
            arm.radius = ARM_R * h
            if arms_down:
                limb(arm, np.array([0.0, side * arm_y, feet_z + SHOULDER * h]),
                     np.array([0.02 * h, side * arm_y, feet_z + 0.42 * h]))


@dataclass
class Figures:
    """The goalkeeper and the wall's players. `set_scenario` (the worker) sizes them
    and shows or hides them; the animator alone moves them: the keeper's frame
    (his centre of mass and lean) with his arms and gloves, and the wall's jump."""

    keeper: Body
    gloves: tuple[viser.IcosphereHandle, viser.IcosphereHandle]
    wall_root: viser.FrameHandle  # on the wall's centre, facing the ball
    wall_jump: viser.FrameHandle  # its height is the jump's rise
    players: list[Body]

    @staticmethod
    def build(sc) -> Figures:
        keeper = Body.add(sc, "/keeper", KEEPER_KIT, KEEPER_SHORTS, visible=False)
        gloves = tuple(sc.add_icosphere(f"/keeper/glove_{side}", radius=GLOVE_R_M,
                                        color=GLOVE_COLOR, subdivisions=1)
                       for side in ("l", "r"))
        wall_root = sc.add_frame("/players", show_axes=False, visible=False)
        wall_jump = sc.add_frame("/players/jump", show_axes=False)
        players = [Body.add(sc, f"/players/jump/p{i}", WALL_KIT, WALL_SHORTS)
                   for i in range(MAX_WALL_PLAYERS)]
        return Figures(keeper, gloves, wall_root, wall_jump, players)

    def set_scenario(self, s: Scenario) -> None:
        k = s.keeper
        if k is not None:
            pr = k.profile  # a full-width torso: he has the goal to himself
            self.keeper.shape(pr.height_m, SHOULDERS * pr.height_m + 4 * ARM_R * pr.height_m,
                              -pr.com_fraction * pr.height_m, arms_down=False)
        self.keeper.root.visible = k is not None
        w = s.wall
        if w is None:
            self.wall_root.visible = False
            return
        self.wall_root.position = (w.center_xy[0], w.center_xy[1], 0.0)
        self.wall_root.wxyz = yaw_quaternion(w.normal_rad(s.ball_position_m[:2]))
        n = min(w.n_players, MAX_WALL_PLAYERS)
        slot = w.width_m / n  # shoulder to shoulder across the wall's width
        for i, body in enumerate(self.players):
            body.root.visible = i < n
            if i < n:
                body.root.position = (0.0, (i - (n - 1) / 2) * slot, 0.0)
                body.shape(w.height_m, slot, 0.0)
        self.wall_root.visible = True

    def pose_keeper(self, height_m: float, com_fraction: float, com_m, yaw_rad: float,
                    lean_rad: float, hand_m, extend: float) -> None:
        """His frame at com_m, turned to face yaw_rad and leaned lean_rad from upright
        in the goal's plane (towards +y for a positive lean); his gloves move from the
        set position (extend 0) to either side of hand_m (extend 1)."""
        q = qmul((math.cos(-lean_rad / 2), math.sin(-lean_rad / 2), 0.0, 0.0),
                 yaw_quaternion(yaw_rad))
        r = quat_matrix(q)
        com = np.asarray(com_m, dtype=np.float64)
        self.keeper.root.position = tuple(float(x) for x in com)
        self.keeper.root.wxyz = q
        h = height_m
        reach = r.T @ (np.asarray(hand_m, dtype=np.float64) - com)  # in his frame
        shoulder_z = (SHOULDER - com_fraction) * h
        arm_y = (SHOULDERS / 2 + ARM_R) * h  # as `shape` lays out a full-width torso
        for side, glove, arm in zip((-1, 1), self.gloves, self.keeper.arms, strict=True):
            ready = np.array([0.14 * h, side * 0.11 * h, (0.62 - com_fraction) * h])
            # Either side of his hand, a little in front of his head so that it shows.
            spread = np.array([0.06 * h, side * GLOVE_R_M * 1.5, 0.0])
            at = (1.0 - extend) * ready + extend * (reach + spread)
            glove.position = tuple(float(x) for x in at)
            limb(arm, np.array([0.0, side * arm_y, shoulder_z]), at)

    def lift_wall(self, rise_m: float) -> None:
        self.wall_jump.position = (0.0, 0.0, float(rise_m))


@dataclass(kw_only=True)
class Scene:
    """Every handle of the 3-D scene, made once by `Scene.build` and passed whole."""

    server: viser.ViserServer
    goal: viser.SceneNodeHandle
    net: viser.LineSegmentsHandle
    markings: viser.LineSegmentsHandle
    wall: viser.BoxHandle
    target: viser.IcosphereHandle
    target_drag: viser.TransformControlsHandle
    ball: viser.FrameHandle  # where the ball is; its arrows and its spin frame below it
    arrows: viser.ArrowsHandle
    best_line: viser.LineSegmentsHandle
    manual_line: viser.LineSegmentsHandle
    compare_line: viser.LineSegmentsHandle
    cloud: viser.PointCloudHandle
    ellipse: viser.LineSegmentsHandle
    session_lines: viser.LineSegmentsHandle
    posts: tuple[viser.CylinderHandle, viser.CylinderHandle, viser.CylinderHandle]
    figures: Figures
    atlas: viser.ImageHandle  # the atlas laid flat on the grass
    ball_spin: viser.FrameHandle  # the ball's own turning (the seams)
    ball_shadow: viser.MeshHandle
    best_shadow: viser.LineSegmentsHandle
    wall_label: viser.LabelHandle  # "9.15 m" between the ball and the wall
    wall_gauge: viser.LineSegmentsHandle
    speed_label: viser.LabelHandle  # the shown kick's speed at the line
    dots: tuple[np.ndarray, np.ndarray] | None = None  # the copies' crossings, colours
    dot_listeners: list = dataclasses.field(default_factory=list)

    @staticmethod
    def build(server: viser.ViserServer, s: Scenario) -> Scene:
        sc = server.scene
        # The grass: mowing stripes on one flat image (one draw), and the sky behind.
        depth = PITCH_DEPTH_M + 6
        n_stripes = int(math.ceil(depth / STRIPE_M))
        sc.add_image("/pitch/grass", stripes_image(n_stripes), n_stripes * STRIPE_M,
                     2 * P.PITCH_HALF_WIDTH_M, format="png", cast_shadow=False,
                     receive_shadow=True,
                     position=(n_stripes * STRIPE_M / 2 - 3, 0.0, -0.002))
        sc.set_background_image(sky_image(), format="png")
        markings = sc.add_line_segments("/pitch/markings", pitch_markings(s.goal_width_m),
                                        WHITE, thickness=2.0, thickness_units="screen")
        goal = sc.add_frame("/goal", show_axes=False)
        net = sc.add_line_segments("/goal/net", net_segments(s), (230, 230, 230),
                                   thickness=1.0, thickness_units="screen")
        # The wall's footprint on the grass, like the referee's spray: the players
        # above it stand for the box the ball flies against (a glass box around
        # them read as an odd display case).
        wall = sc.add_box("/wall", color=WHITE, dimensions=(0.4, 2.0, 0.01), opacity=0.6,
                          cast_shadow=False, receive_shadow=False)
        target = sc.add_icosphere("/target", radius=0.12, color=(255, 40, 40))
        target_drag = sc.add_transform_controls(
            "/target_drag", scale=1.2, active_axes=(False, True, True), disable_rotations=True,
            depth_test=False)
        ball = sc.add_frame("/ball", show_axes=False)
        ball_spin = sc.add_frame("/ball/spin", show_axes=False)
        sc.add_icosphere("/ball/spin/sphere", radius=s.ball_radius_m, color=BALL_COLOR,
                         subdivisions=2, material="toon3")
        sc.add_line_segments("/ball/spin/seams", seam_segments(s.ball_radius_m), SEAM_COLOR,
                             thickness=1.5, thickness_units="screen")
        ball_shadow = sc.add_cylinder("/ball_shadow", radius=s.ball_radius_m, height=0.002,
                                      color=SHADOW_COLOR, radial_segments=16,
                                      cast_shadow=False, receive_shadow=False)
        arrows = sc.add_arrows("/ball/arrows", np.zeros((2, 2, 3), np.float32),
                               np.array([VELOCITY_COLOR, SPIN_COLOR], np.uint8),
                               shaft_radius=0.03, head_radius=0.08, head_length=0.18)
        best_line = sc.add_line_segments("/flight/best", np.zeros((1, 2, 3), np.float32),
                                         BEST_COLOR, thickness=4.0, thickness_units="screen")
        best_shadow = sc.add_line_segments(
            "/flight/best_shadow", np.zeros((1, 2, 3), np.float32), SHADOW_COLOR,
            thickness=3.0, thickness_units="screen", visible=False)
        wall_gauge = sc.add_line_segments(
            "/pitch/wall_gauge", np.zeros((1, 2, 3), np.float32), WHITE, thickness=1.5,
            thickness_units="screen")
        wall_label = sc.add_label("/pitch/wall_distance", "9.15 m", font_screen_scale=0.9,
                                  anchor="center-center")
        speed_label = sc.add_label("/flight/speed_at_line", "", font_screen_scale=0.9,
                                   anchor="bottom-center", visible=False)
        manual_line = sc.add_line_segments("/flight/manual", np.zeros((1, 2, 3), np.float32),
                                           MANUAL_COLOR, thickness=3.0,
                                           thickness_units="screen", visible=False)
        compare_line = sc.add_line_segments("/flight/compare", np.zeros((1, 2, 3), np.float32),
                                            COMPARE_COLOR, thickness=3.0,
                                            thickness_units="screen", visible=False)
        cloud = sc.add_point_cloud("/robustness/cloud", np.zeros((1, 3), np.float32),
                                   np.zeros((1, 3), np.uint8), point_size=0.06,
                                   point_shape="circle", visible=False)
        ellipse = sc.add_line_segments("/robustness/ellipse", np.zeros((1, 2, 3), np.float32),
                                       ELLIPSE_COLOR, thickness=3.0, thickness_units="screen",
                                       visible=False)
        session_lines = sc.add_line_segments(
            "/flight/session", np.zeros((1, 2, 3), np.float32), SESSION_MISS_COLOR,
            thickness=3.0, thickness_units="screen", visible=False)
        bar_wxyz = (math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0)  # z axis to y
        posts = (
            sc.add_cylinder("/goal/post_left", radius=0.06, height=1.0, color=WHITE),
            sc.add_cylinder("/goal/post_right", radius=0.06, height=1.0, color=WHITE),
            sc.add_cylinder("/goal/crossbar", radius=0.06, height=1.0, color=WHITE,
                            wxyz=bar_wxyz),
        )
        # The atlas: an image laid flat on the grass, one square per spot coloured by
        # P(goal). (Point sprites would face the camera and stand up like boards in
        # the views from behind the ball.)
        atlas = sc.add_image("/atlas/map", np.zeros((2, 2, 4), np.uint8), 1.0, 1.0,
                             format="png", cast_shadow=False, receive_shadow=False,
                             position=(0.0, 0.0, 0.008), visible=False)
        scene = Scene(server=server, goal=goal, net=net, markings=markings, wall=wall,
                      target=target, target_drag=target_drag, ball=ball, arrows=arrows,
                      best_line=best_line, manual_line=manual_line, compare_line=compare_line,
                      cloud=cloud, ellipse=ellipse, session_lines=session_lines, posts=posts,
                      figures=Figures.build(sc), atlas=atlas, ball_spin=ball_spin,
                      ball_shadow=ball_shadow, best_shadow=best_shadow, wall_label=wall_label,
                      wall_gauge=wall_gauge, speed_label=speed_label)
        scene.set_scenario(s)
        return scene

    def set_scenario(self, s: Scenario) -> None:
        """Move every scenario-dependent object in place."""
        with self.server.atomic():
            self.markings.points = pitch_markings(s.goal_width_m)
            self.net.points = net_segments(s)
            w, h = s.goal_width_m / 2, s.goal_height_m
            left, right, bar = self.posts
            left.height = right.height = h
            left.position = (0.0, -w, h / 2)
            right.position = (0.0, w, h / 2)
            bar.height = 2 * w
            bar.position = (0.0, 0.0, h)
            self.set_wall(s)
            self.figures.set_scenario(s)
            self.set_target(s.target_m)
            self.ball.position = tuple(float(x) for x in s.ball_position_m)

    def set_wall(self, s: Scenario) -> None:
        self.set_wall_gauge(s)
        if s.wall is None:
            self.wall.visible = False
            return
        w = s.wall
        self.wall.dimensions = (w.thickness_m, w.width_m, 0.01)
        self.wall.position = (w.center_xy[0], w.center_xy[1], LINE_Z_M / 2)
        self.wall.wxyz = yaw_quaternion(w.normal_rad(s.ball_position_m[:2]))
        self.wall.visible = True

    def set_wall_gauge(self, s: Scenario) -> None:
        """The distance from the ball to the wall, on the grass: a line and its length
        (9.15 m by law)."""
        if s.wall is None:
            self.wall_label.visible = False
            self.wall_gauge.visible = False
            return
        b = np.array(s.ball_position_m[:2], dtype=np.float64)
        c = np.array(s.wall.center_xy, dtype=np.float64)
        # Square to the wall's line (9.15 m by law), to where the ball's line meets it.
        a = s.wall.normal_rad(s.ball_position_m[:2])
        n = np.array([math.cos(a), math.sin(a)])
        face = b + float(np.dot(c - b, n)) * n
        dist = float(np.linalg.norm(face - b))
        z = LINE_Z_M + 0.002
        self.wall_gauge.points = np.array([[[b[0], b[1], z], [face[0], face[1], z]]],
                                          np.float32)
        mid = (b + face) / 2
        self.wall_label.text = f"{dist:.2f} m"
        self.wall_label.position = (float(mid[0]), float(mid[1]), 0.05)
        self.wall_label.visible = True
        self.wall_gauge.visible = True

    def set_target(self, target_m) -> None:
        self.target.position = tuple(target_m)
        self.target_drag.position = tuple(target_m)

    def show_best(self, flight: Flight | None) -> None:
        """The shown kick as a trail coloured by time, its shadow on the grass, and its
        speed where it crosses the goal line."""
        if flight is None:
            self.best_line.points = np.zeros((1, 2, 3), np.float32)
            self.best_shadow.visible = False
            self.speed_label.visible = False
            return
        self.best_line.points = flight_segments(flight)
        self.best_line.colors = trail_colors(flight)
        self.best_shadow.points = shadow_segments(flight)
        self.best_shadow.visible = True
        crossing = flight.crossing()
        if crossing is None:
            self.speed_label.visible = False
            return
        self.speed_label.text = f"{3.6 * crossing.speed_mps:.0f} km/h at the line"
        self.speed_label.position = (0.05, crossing.y_m, crossing.z_m + 0.35)
        self.speed_label.visible = True

    def show_manual(self, flight: Flight | None) -> None:
        show_flight(self.manual_line, flight)

    def show_compare(self, flight: Flight | None) -> None:
        show_flight(self.compare_line, flight)

    def show_robustness(self, crossings_m: np.ndarray | None, categories: np.ndarray | None,
                        outline_m: np.ndarray | None) -> None:
        """The copies' crossing points on the goal line (just in front of it, so that the
        net does not hide them) and their 95 % ellipse."""
        if crossings_m is None or len(crossings_m) == 0:
            self.cloud.visible = False
            self.ellipse.visible = False
            if self.dots is not None:
                self.dots = None
                for listener in list(self.dot_listeners):
                    listener()
            return
        pts = np.column_stack([np.full(len(crossings_m), 0.03), crossings_m]).astype(np.float32)
        self.dots = (pts, CATEGORY_COLORS[categories])
        # The shared cloud, for a screen that has not said how it sees the scene yet;
        # app/gui/framing.py gives every other screen its own, sized in pixels, which
        # shadows this one on that screen.
        self.cloud.points = pts
        self.cloud.colors = self.dots[1]
        self.cloud.visible = True
        for listener in list(self.dot_listeners):
            listener()
        if outline_m is None:
            self.ellipse.visible = False
            return
        ring = np.column_stack([np.full(len(outline_m), 0.04), outline_m])
        self.ellipse.points = polyline_segments(ring)
        self.ellipse.visible = True

    def show_atlas(self, rows: list[dict] | None, spacing_m: float) -> None:
        """The atlas's spots as squares on the grass, dark (rarely scores) to yellow."""
        if not rows:
            self.atlas.image = np.zeros((2, 2, 4), np.uint8)  # let go of the last atlas
            self.atlas.visible = False
            return
        image, center, size = atlas_image(rows, spacing_m)
        self.atlas.image = image
        self.atlas.render_width, self.atlas.render_height = size
        self.atlas.position = (center[0], center[1], 0.008)  # under the pitch markings
        self.atlas.visible = True

    def show_session(self, flights: list[Flight]) -> None:
        """Measured kicks: green lines for goals, red for the rest."""
        if not flights:
            # Let go of the last session's lines: viser keeps a node's data for every
            # new client, so hiding alone would hold it (Clear session frees it).
            self.session_lines.points = np.zeros((1, 2, 3), np.float32)
            self.session_lines.colors = np.zeros((1, 2, 3), np.uint8)
            self.session_lines.visible = False
            return
        segs = [flight_segments(f) for f in flights]
        colors = [np.broadcast_to(np.array(SESSION_GOAL_COLOR if f.scored else
                                           SESSION_MISS_COLOR, np.uint8), (len(s), 2, 3))
                  for f, s in zip(flights, segs, strict=True)]
        self.session_lines.points = np.concatenate(segs)
        self.session_lines.colors = np.concatenate(colors)
        self.session_lines.visible = True

    def place_ball(self, position_m, velocity_mps, spin_rad_s,
                   turned_rad: float = 0.0, axis=None) -> None:
        """The ball and its arrows (velocity, and spin axis as in the paper's Fig. 6);
        turned_rad is how far it has turned about its spin axis (axis, or the spin's)
        since the strike."""
        self.ball.position = tuple(float(x) for x in position_m)
        self.ball_spin.wxyz = axis_angle(spin_rad_s if axis is None else axis, turned_rad)
        self.ball_shadow.position = (float(position_m[0]), float(position_m[1]),
                                     LINE_Z_M + 0.003)
        v = np.asarray(velocity_mps, dtype=np.float32)
        w = np.asarray(spin_rad_s, dtype=np.float32)
        speed = float(np.linalg.norm(v))
        spin = float(np.linalg.norm(w))
        tip_v = v / speed * 1.5 if speed > 0 else np.zeros(3, np.float32)
        tip_w = w / spin * 1.0 if spin > 0 else np.zeros(3, np.float32)
        self.arrows.points = np.array([[np.zeros(3), tip_v], [np.zeros(3), tip_w]], np.float32)
