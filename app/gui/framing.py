"""The camera presets, framed for each screen, and where the control panel sits.

Every preset (*Behind the ball*, *Keeper*, *Top*, *Side*) is a direction of view;
the camera is then placed along it so that the ball, the wall, the target, the goal
and the flight all fall inside the screen's own canvas, with a margin, for that
screen's field of view and aspect (viser reports both per client). The control panel
is docked to the right edge on every screen, which makes viser inset the canvas (it
no longer lies over the scene, measured in headless Chromium: a 1280 px window
leaves a 892 px canvas), so "inside the canvas" is "not under the panel". A screen
whose canvas left beside the panel is portrait (a tablet upright) keeps the panel
open, narrower (viser's minimised rail is 36 px wide, under a finger's 44 px, and its
opener 15 px tall); a phone gets viser's own bottom sheet, and its camera frames the
situation in the top 40 % of the canvas, above the sheet.

*Follow the ball* rides behind the ball for the slow-motion replays: the animator
calls `follow` with the ball's position and velocity every frame.

The camera is re-framed when the screen's canvas changes size (a rotation, the panel
docking), when a preset is pressed, and when the ball, the wall or the target move
(`on_scenario`, after the worker has redrawn the scene); never while a coach only
orbits the view.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import numpy as np

from physics.scenario import Scenario

PRESETS = ("Behind the ball", "Keeper", "Top", "Side", "Follow the ball")
DEFAULT_PRESET = "Behind the ball"
DEFAULT_FOV_RAD = math.radians(75.0)  # viser's default vertical field of view
DEFAULT_ASPECT = 892 / 800  # a laptop's canvas beside the docked panel
MARGIN = 0.10  # of the half-width and half-height, kept clear at every edge
PORTRAIT_ASPECT = 0.6  # a canvas narrower than this beside the panel: narrow the panel
LANDSCAPE_ASPECT = 1.0  # a narrowed panel widens again once the canvas is wider than this
# viser's control_width "large", measured (a 1280 px window leaves a 892 px canvas), and
# the panel an upright tablet keeps open beside the scene: its card and Solve in view at
# once, the scene still over half the screen's width (768 px: a 448 px canvas).
PANEL_PX = 388
UPRIGHT_PANEL_PX = 320
# viser shows its bottom sheet on canvases up to its mobile breakpoint (Mantine's xs,
# 36em); the sheet opens up to 60 % of the height from the bottom, so a phone's
# camera frames the situation into the top of its canvas.
PHONE_MAX_WIDTH_PX = 576
# The top tenth is left to the result card, drawn above the crossbar (its text grows up
# from its anchor, which is framed; at 0.0 its first two lines were off the screen).
PHONE_WINDOW = (0.1, 0.4)
APEX_M = 3.0  # a free kick's usual highest point, framed before any flight is shown
CARD_ABOVE_BAR_M = 1.4  # the result card's anchor in the scene, this far over the crossbar
REFRAME_M = 0.3  # key points moving less than this keep the camera where it is
FOLLOW_BACK_M, FOLLOW_UP_M = 4.5, 1.0  # the follow camera, behind and above the ball
DOT_PX = 7.0  # the copies' dots on the goal line, in the canvas's pixels, at any distance
DOT_RESIZE = 0.15  # re-send a screen's dots when its distance to the goal changes this much

# Direction of view for each preset: (heading, pitch down in degrees), the heading
# relative to the line from the ball to the goal.
# The standoff is how far the camera stays short of the nearest point (the kicker's
# run-up behind the ball, the net behind the keeper).
VIEWS = {
    "Behind the ball": ("to goal", 12.0, 5.0),
    "Keeper": ("to ball", 14.0, 1.5),  # from behind the net, over the keeper's shoulder
    "Top": ("to goal", 72.0, 1.0),
    "Side": ("across", 14.0, 1.0),
}


def key_points(s: Scenario, flight=None) -> np.ndarray:
    """What every preset must show: ball, target, the wall (its ends at the grass and
    at its top), the goal frame, and the flight (or its usual apex before there is
    one), and the result card's anchor over the crossbar (last)."""
    bx, by, bz = s.ball_position_m
    w, h = s.goal_width_m / 2, s.goal_height_m
    pts = [(bx, by, bz), tuple(s.target_m), (0, -w, 0), (0, w, 0), (0, -w, h), (0, w, h)]
    if s.wall is not None:
        wall = s.wall
        a = wall.normal_rad(s.ball_position_m[:2]) + math.pi / 2  # along its face
        cx, cy = wall.center_xy
        for side in (-1, 1):
            ex = cx + side * wall.width_m / 2 * math.cos(a)
            ey = cy + side * wall.width_m / 2 * math.sin(a)
            pts += [(ex, ey, 0.0), (ex, ey, wall.height_m)]
    if flight is not None and len(flight.positions_m) >= 2:
        p = np.asarray(flight.positions_m, dtype=np.float64)
        step = max(1, len(p) // 24)
        pts += [tuple(q) for q in p[::step]] + [tuple(p[-1])]
    else:
        pts.append((bx / 2, by / 2, APEX_M))
    pts.append((0.0, 0.0, h + CARD_ABOVE_BAR_M))
    return np.array(pts, dtype=np.float64)


def direction(preset: str, s: Scenario) -> np.ndarray:
    """The unit direction the camera looks along for a preset."""
    bx, by, _ = s.ball_position_m
    n = math.hypot(bx, by)
    ux, uy = bx / n, by / n  # from the goal towards the ball
    heading, pitch, _ = VIEWS.get(preset, VIEWS[DEFAULT_PRESET])
    hx, hy = {"to goal": (-ux, -uy), "to ball": (ux, uy),
              # from the kicker's right-hand touchline, so the goal is on the left
              "across": (-uy, ux)}[heading]
    if heading == "across" and by < 0:  # stand on the side the ball is, not across it
        hx, hy = uy, -ux
    p = math.radians(pitch)
    return np.array([hx * math.cos(p), hy * math.cos(p), -math.sin(p)])


def fit(points: np.ndarray, view: np.ndarray, fov_rad: float, aspect: float,
        margin: float = MARGIN, standoff_m: float = 1.0,
        window: tuple[float, float] = (0.0, 1.0)) -> tuple[tuple, tuple]:
    """(position, look_at): the camera looking along `view` as close as it can be
    with every point inside the frustum, `margin` of the half-extent clear at each
    edge, and the points centred across the other axis. `window` is the band of the
    canvas (from its top, as fractions of its height) the points must fall in: all of
    it, or the top of a phone's canvas above viser's bottom sheet.

    In the camera's axes (right x, up y, forward z) the camera at (px, py, pz) sees a
    point when |x - px| <= tx (z - pz) and |y - py| <= ty (z - pz): linear in the
    camera's position. For a given pz a px exists when every pair of points allows
    it, so the closest pz is a minimum over pairs, and px, py are the middles of what
    is left."""
    t = math.tan(fov_rad / 2)
    # The window's band in tangents of the vertical angle (+ up): its middle c and half
    # ty. Seen from a camera at height py, a point at height y and depth z - pz lies in
    # it when |(y - c z) - (py - c pz)| <= ty (z - pz): the symmetric problem in y - c z.
    top, bottom = t * (1 - 2 * window[0]), t * (1 - 2 * window[1])
    c = (top + bottom) / 2
    ty = (top - bottom) / 2 * (1 - margin)
    d = view / np.linalg.norm(view)
    right = np.cross(d, (0.0, 0.0, 1.0))
    right /= np.linalg.norm(right)
    up = np.cross(right, d)
    if c != 0.0:
        # The band's middle keeps the preset's direction; the camera itself pitches
        # down (up, for c < 0) by atan(c), so the band is where the view goes.
        a = math.atan(c)
        d = math.cos(a) * d - math.sin(a) * up
        up = np.cross(right, d)
    tx = t * aspect * (1 - margin)
    x, y, z = points @ right, points @ up, points @ d
    y = y - c * z
    zz = z[:, None] + z[None, :]
    pz = min(float(np.min((x[None, :] - x[:, None] + tx * zz) / (2 * tx))),
             float(np.min((y[None, :] - y[:, None] + ty * zz) / (2 * ty))),
             float(np.min(z)) - standoff_m)  # short of the nearest point
    px = centre(x, z - pz, tx)
    py = centre(y, z - pz, ty) + c * pz
    position = px * right + py * up + pz * d
    # The orbit's pivot: on the line of sight, as far as the points' middle.
    look_at = position + d * max(float(np.mean(z)) - pz, 1.0)
    return tuple(float(v) for v in position), tuple(float(v) for v in look_at)


def centre(x: np.ndarray, depth: np.ndarray, half: float) -> float:
    """The camera's offset across one axis that centres the points' picture (the
    extremes equally far from either edge), within the offsets that keep them all
    inside `half` (tan of the half-angle)."""
    lo, hi = float(np.max(x - half * depth)), float(np.min(x + half * depth))
    if hi - lo < 1e-6:
        return (lo + hi) / 2
    for _ in range(50):  # the picture's middle falls as the camera moves along +x
        mid = (lo + hi) / 2
        a = (x - mid) / depth
        if a.max() + a.min() > 0:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


def camera_pose(preset: str, s: Scenario, flight=None, fov_rad: float = DEFAULT_FOV_RAD,
                aspect: float = DEFAULT_ASPECT, window: tuple[float, float] = (0.0, 1.0)
                ) -> tuple[tuple, tuple]:
    """(position, look_at) for a preset, framed for a canvas of this aspect (in the
    band `window` of its height)."""
    if preset not in VIEWS:
        preset = DEFAULT_PRESET
    return fit(key_points(s, flight), direction(preset, s), fov_rad, aspect,
               standoff_m=VIEWS[preset][2], window=window)


def follow_pose(position_m, velocity_mps, s: Scenario) -> tuple[tuple, tuple]:
    """Behind and a little above the ball, looking past it along its flight."""
    p = np.asarray(position_m, dtype=np.float64)
    v = np.asarray(velocity_mps, dtype=np.float64)[:2]
    if float(np.linalg.norm(v)) < 0.5:  # at rest: towards the goal
        v = -np.asarray(s.ball_position_m[:2], dtype=np.float64)
    v = v / np.linalg.norm(v)
    eye = (p[0] - FOLLOW_BACK_M * v[0], p[1] - FOLLOW_BACK_M * v[1],
           max(p[2], 0.0) + FOLLOW_UP_M)
    look = (p[0] + 6.0 * v[0], p[1] + 6.0 * v[1], max(p[2], 0.0) * 0.7 + 0.6)
    return tuple(float(x) for x in eye), tuple(float(x) for x in look)


def dot_size(client, s: Scenario) -> tuple[float, float] | None:
    """(point size in metres, camera's distance to the goal's middle) that makes a
    point DOT_PX canvas pixels tall on this client's screen; None before it reports.
    viser draws a point point_size / tan(fov / 2) * canvas height / depth pixels."""
    cam = client.camera
    try:
        if not cam.update_timestamp or cam.image_height <= 0:
            return None
        position, fov, height = np.asarray(cam.position), float(cam.fov), cam.image_height
    except AssertionError:
        return None
    distance = float(np.linalg.norm(position - np.array([0.0, 0.0, s.goal_height_m / 2])))
    distance = max(distance, 0.5)
    return DOT_PX * math.tan(fov / 2) * distance / height, distance


@dataclass
class Screen:
    preset: str = DEFAULT_PRESET
    size: tuple[int, int] | None = None  # the canvas as last framed
    narrowed: bool = False  # the panel set to UPRIGHT_PANEL_PX (an upright canvas)
    docked: bool = False  # the canvas changed after that: a docked panel, not a phone's sheet
    points: np.ndarray | None = None  # the key points last framed
    player: bool = False  # the player view: the player's controls in the panel
    resized: bool = False  # the app set this screen's panel width (the player view)
    dots: object | None = None  # this screen's own cloud of the copies' crossings
    dot_distance: float = 0.0  # the camera's distance the dots were sized for


class Framing:
    """Per-client camera presets and panel placement (the app's one instance)."""

    def __init__(self, server, state, scene=None):
        self.server = server
        self.state = state
        self.scene = scene  # app.gui.scene.Scene: its dots, sized here for each screen
        if scene is not None:
            scene.dot_listeners.append(self.on_dots)
        self.screens: dict[int, Screen] = {}
        self.lock = threading.Lock()
        self.frames = 0  # camera poses sent (tests)
        self.dots_lock = threading.Lock()  # one screen's dots sized at a time, in order

    # -- connections
    def attach(self, client) -> None:
        """A new screen: dock its panel to the right, and frame it once its browser
        has said how big its canvas is."""
        with self.lock:
            self.screens[client.client_id] = Screen()
        client.gui.main_panel.dock_right()
        client.camera.up_direction = (0.0, 0.0, 1.0)
        self.frame(client)  # with the default aspect, until the browser reports

        @client.camera.on_update
        def _(camera) -> None:
            self.on_camera(client)

    def detach(self, client) -> None:
        with self.lock:
            self.screens.pop(client.client_id, None)

    def screen(self, client) -> Screen | None:
        with self.lock:
            return self.screens.get(client.client_id)

    # -- events
    def on_camera(self, client) -> None:
        sc = self.screen(client)
        if sc is None:
            return
        cam = client.camera
        size = (int(cam.image_width), int(cam.image_height))
        self.size_dots(client)
        if size == sc.size or size[0] <= 0 or size[1] <= 0:
            return  # an orbit, not a new canvas: the coach's view is his
        sc.size = size
        aspect = size[0] / size[1]
        if (sc.narrowed or sc.resized) and not sc.docked:
            sc.docked = True  # the canvas answered the panel's width: a docked panel
        if not sc.player:
            # An upright tablet keeps the panel open, narrower: one screen shows the
            # kick, its card and Solve without a tap (a 36 px rail was the only opener).
            # A phone's bottom sheet takes no width, so its canvas never answers: it
            # stays framed as a phone's (window).
            if not sc.narrowed and aspect < PORTRAIT_ASPECT:
                sc.narrowed = True
                client.gui.main_panel.set_width(UPRIGHT_PANEL_PX)
            elif sc.narrowed and aspect > LANDSCAPE_ASPECT * 1.6:
                sc.narrowed = False
                client.gui.main_panel.set_width(PANEL_PX)
                return  # framed on the canvas's next report
        self.frame(client)

    def set_preset(self, preset: str, client) -> None:
        """A camera button: this screen (or every screen, from Python)."""
        if preset not in PRESETS:
            return
        clients = [client] if client is not None else list(self.server.get_clients().values())
        for c in clients:
            sc = self.screen(c)
            if sc is not None:
                sc.preset = preset
                self.frame(c)

    def on_scenario(self, s: Scenario) -> None:
        """The worker has moved the scene: re-frame the screens whose key points
        moved (the ball, the wall, the target)."""
        pts = key_points(s, None)
        for client in list(self.server.get_clients().values()):
            sc = self.screen(client)
            if sc is None or sc.preset == "Follow the ball":
                continue
            old = sc.points
            if old is not None and old.shape == pts.shape and \
                    float(np.max(np.linalg.norm(old - pts, axis=1))) < REFRAME_M:
                continue
            self.frame(client)

    def follow(self, position_m, velocity_mps, s: Scenario) -> None:
        """One animation frame: the screens on *Follow the ball* ride with it."""
        followers = [c for c in list(self.server.get_clients().values())
                     if (sc := self.screen(c)) is not None and sc.preset == "Follow the ball"]
        if not followers:
            return
        eye, look = follow_pose(position_m, velocity_mps, s)
        for c in followers:
            c.camera.position = eye
            c.camera.look_at = look

    # -- the copies' dots, in pixels
    def on_dots(self) -> None:
        """New crossings (or none): every screen's own cloud."""
        for client in list(self.server.get_clients().values()):
            self.size_dots(client, force=True)

    def size_dots(self, client, force: bool = False) -> None:
        """viser sizes points in metres (they swell as the camera comes close): each
        screen gets its own cloud, a client-scoped node that shadows the shared one,
        with a size that makes DOT_PX pixels at its camera's distance to the goal."""
        with self.dots_lock:  # camera callbacks run at once in viser's thread pool
            self._size_dots(client, force)

    def _size_dots(self, client, force: bool) -> None:
        sc = self.screen(client)
        if sc is None or self.scene is None:
            return
        dots = self.scene.dots
        if dots is None:
            if sc.dots is not None:
                sc.dots.remove()
                sc.dots = None
            return
        size = dot_size(client, self.state.scenario)
        if size is None:
            return
        size_m, distance = size
        if not force and sc.dots is not None and \
                abs(distance - sc.dot_distance) <= DOT_RESIZE * sc.dot_distance:
            return
        pts, colors = dots
        cloud = client.scene.add_point_cloud("/robustness/cloud", pts, colors,
                                             point_size=size_m, point_shape="circle")
        sc.dots, sc.dot_distance = cloud, distance

    # -- the pose
    def view_of(self, client) -> tuple[float, float]:
        """(vertical fov, aspect) of the client's canvas, or the defaults until its
        browser has reported them."""
        cam = client.camera
        try:
            if cam.update_timestamp and cam.image_height > 0:
                return float(cam.fov), cam.image_width / cam.image_height
        except AssertionError:
            pass
        return DEFAULT_FOV_RAD, DEFAULT_ASPECT

    def window(self, client) -> tuple[float, float]:
        """The band of the canvas the situation is framed into: a phone's top, clear
        of viser's bottom sheet (the coach's or the player's, issue 29: the player's
        controls are in it now); the whole canvas elsewhere (a docked panel's canvas
        is already clear of it, and a landscape tablet's player canvas, 564 px beside
        the player's 460 px, answered its width)."""
        sc = self.screen(client)
        if sc is None or sc.docked:
            return (0.0, 1.0)
        try:
            cam = client.camera
            if cam.update_timestamp and 0 < cam.image_width <= PHONE_MAX_WIDTH_PX:
                return PHONE_WINDOW
        except AssertionError:
            pass
        return (0.0, 1.0)

    def frame(self, client) -> None:
        sc = self.screen(client)
        if sc is None:
            return
        with self.state.lock:
            s = self.state.scenario
            flight = self.state.display
        if sc.preset == "Follow the ball":
            eye, look = follow_pose(s.ball_position_m, (0.0, 0.0, 0.0), s)
        else:
            fov, aspect = self.view_of(client)
            eye, look = camera_pose(sc.preset, s, flight, fov, aspect, self.window(client))
        sc.points = key_points(s, None)
        client.camera.up_direction = (0.0, 0.0, 1.0)
        client.camera.position = eye
        client.camera.look_at = look
        self.frames += 1
