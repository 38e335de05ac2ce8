"""The player's view for the tablet, and the coach's lock on the situation.

Every screen chooses for itself (viser's per-client GUI, `client.gui`): a coach's
screen has *Player view (this screen)* and *Lock situation* at the top of its panel;
a screen in the player view gets the player's controls at the top of its panel
instead (big touch targets, the result card and the strike picture large, replay,
slow motion and the follow camera, and *Add measured kick*), with the shared controls
hidden on that screen. The choice is kept in the
browser's local storage, so a tablet that wakes up and reconnects comes back as the
player's.

What a screen may change is decided on the server, never by `disabled`, by
`Roles` (app/web/roles.py).
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import viser

from app.gui.framing import PANEL_PX as COACH_PX
from app.gui.framing import UPRIGHT_PANEL_PX as COACH_UPRIGHT_PX
from app.gui.picture import strike_svg
from app.gui.state import AppState
from app.web.roles import Roles
from physics.coaching.report import kick_summary
from physics.coaching.session import check_terms
from physics.kick import KickError, LaunchTerms
from physics.limits import ENTERED as E

VIEW_KEY = "freekick-view"  # the browser's local storage: "player" or "coach"
PANEL_WIDTH_PX = 460
UPRIGHT_PANEL_PX = 340  # an upright tablet keeps more of its width for the scene
TOUCH_PX = 48  # every touch target on the player's screen (Apple and Google ask 44-48)
PICTURE_PX = 260

# On a phone (viser's bottom sheet, under 576 px) the sheet takes the whole width (it
# opened 266 px wide at x = 124 on a 390 px screen), on the coach's screen and the
# player's alike.
FULL_WIDTH_SHEET = """@media (max-width: 575px) {
  .mantine-Paper-root:has(> div > .mantine-ScrollArea-root) {
    left: 0 !important; right: 0 !important; width: 100vw !important;
    max-width: 100vw !important; }
  .mantine-Paper-root:has(> div > .mantine-ScrollArea-root) .mantine-ScrollArea-content > div {
    width: 100% !important; }
}"""
# The player's controls sit at the top of the screen's main panel, and this marker
# ends them: PLAYER_CSS hides everything after it (the coach's shared panel) on that
# screen. Only the layout: the server still refuses what a player's screen sends.
PLAYER_END = "freekick-player-end"

# The player's screen only: large type and large touch targets for everything on it;
# the card wraps inside the panel (a long strike line scrolled a tablet sideways).
PLAYER_CSS = f"""<style>
.freekick-player-card {{ font-size: 22px; line-height: 1.45; overflow-wrap: anywhere;
  padding: 0 8px; }}
button, [role="button"], [role="tab"], .mantine-SegmentedControl-control,
.mantine-Input-input, input, select, .mantine-Checkbox-body {{
  min-height: {TOUCH_PX}px !important; }}
button, [role="button"] {{ min-width: {TOUCH_PX}px !important; font-size: 1.05rem !important; }}
.mantine-ScrollArea-viewport {{ overflow-x: hidden !important; }}
input[type="checkbox"] {{ min-width: 32px !important; min-height: 32px !important; }}
[data-dock-collapsed] {{ display: none !important; }}
.mantine-ScrollArea-content *:has(.{PLAYER_END}) ~ * {{ display: none !important; }}
@media (max-width: 575px) {{ .freekick-player-card {{ font-size: 19px; }} }}
{FULL_WIDTH_SHEET}
</style>"""

# Every coach's screen (its own HTML block in viser's per-client GUI: the means viser
# offers for style; its theme API sets no sizes for controls). On a touch screen
# (`pointer: coarse`) every button, text box and checkbox of the panel is at least a
# finger's 44 px, and a slider thumb is 28 px with a 44 px hit area around it (a 44 px
# disc would hide most of a 150 px track).
COACH_TOUCH_PX = 44
COACH_CSS = f"""<style>
@media (pointer: coarse), (any-pointer: coarse) {{
  .mantine-ScrollArea-content button, .mantine-ScrollArea-content [role="button"],
  .mantine-ScrollArea-content .mantine-Input-input,
  .mantine-ScrollArea-content .mantine-SegmentedControl-control {{
    min-height: {COACH_TOUCH_PX}px !important; }}
  .mantine-Checkbox-inner, .mantine-Checkbox-input {{
    width: {COACH_TOUCH_PX}px !important; height: {COACH_TOUCH_PX}px !important; }}
  .mantine-Slider-root {{ min-height: {COACH_TOUCH_PX}px !important; }}
  .mantine-Slider-thumb {{ width: 28px !important; height: 28px !important; }}
  .mantine-Slider-thumb::before {{ content: ""; position: absolute; inset: -11px;
    border-radius: 50%; }}
}}
{FULL_WIDTH_SHEET}
</style>"""


def upright(client) -> bool:
    """Whether the client's canvas (as its browser last reported it) is taller than
    wide."""
    try:
        cam = client.camera
        return bool(cam.update_timestamp) and cam.image_height > cam.image_width
    except AssertionError:
        return False


@dataclass
class PlayerControls:
    """One player screen's own panel."""

    panel: object | None  # viser PanelHandle; None on a phone (the main panel's top)
    status: viser.GuiMarkdownHandle
    card: viser.GuiMarkdownHandle
    picture: viser.GuiHtmlHandle
    replay: viser.GuiButtonHandle
    slow: viser.GuiButtonGroupHandle
    follow: viser.GuiButtonHandle
    behind: viser.GuiButtonHandle
    speed: viser.GuiNumberHandle
    launch: viser.GuiNumberHandle
    aim: viser.GuiNumberHandle
    aim_side: viser.GuiButtonGroupHandle
    spin: viser.GuiNumberHandle
    curl: viser.GuiButtonGroupHandle
    add: viser.GuiButtonHandle
    coach_view: viser.GuiButtonHandle
    extras: list


@dataclass
class CoachControls:
    """One coach screen's own controls, at the top of the shared panel."""

    player_view: viser.GuiButtonHandle
    lock: viser.GuiCheckboxHandle
    status: viser.GuiMarkdownHandle
    style: viser.GuiHtmlHandle  # COACH_CSS, for this screen only


SLOW = {"Normal": 1.0, "1/2": 0.5, "1/4": 0.25, "1/10": 0.1}
CURL = {"Curls left": 90.0, "Backspin": 0.0, "Curls right": -90.0}


class PlayerViews:
    """Builds each screen's own controls on connect (and again on every reconnect:
    viser's per-client GUI goes with the connection)."""

    def __init__(self, server: viser.ViserServer, state: AppState, roles: Roles,
                 view, framing, worker, coaching=None):
        self.server = server
        self.state = state
        self.roles = roles
        self.view = view  # app.gui.view.View: its card_listeners feed the player's card
        self.framing = framing
        self.worker = worker
        self.coaching = coaching  # app.gui.panels.coaching.CoachingPanel: rate limit, recorder
        self.players: dict[int, PlayerControls] = {}
        self.coaches: dict[int, CoachControls] = {}
        self.lock = threading.Lock()
        self.card = getattr(view, "card", "") or "Press **Solve** on the coach's screen."
        view.card_listeners.append(self.on_card)
        roles.listeners.append(self.refresh_status)

    # -- connections
    def attach(self, client) -> None:
        """A new screen: the coach's controls, or the player's panel if this browser
        chose the player view before."""
        try:
            stored = client.local_storage.get_item(VIEW_KEY, timeout=2.0)
        except (RuntimeError, TimeoutError, AttributeError):
            stored = None
        if client.client_id not in self.server.get_clients():
            return  # gone while its browser was asked
        if stored == "player":
            self.to_player(client)
        else:
            self.to_coach(client)

    def detach(self, client) -> None:
        with self.lock:
            self.players.pop(client.client_id, None)
            self.coaches.pop(client.client_id, None)
        self.roles.forget(client.client_id)

    # -- the coach's screen
    def _set_role(self, client, player: bool) -> None:
        """Take down this screen's player panel (if any) and give it its new role."""
        with self.lock:
            old = self.players.pop(client.client_id, None)
        if old is not None:
            if old.panel is not None:
                old.panel.remove()
            for handle in old.extras:
                handle.remove()
        self.roles.set_player(client.client_id, player)
        sc = self.framing.screen(client)
        if sc is not None:
            sc.player = player

    def to_coach(self, client) -> None:
        self._set_role(client, False)
        client.gui.main_panel.expand()
        sc = self.framing.screen(client)
        if sc is not None:  # the coach's width again (the player's panel was wider)
            client.gui.main_panel.set_width(COACH_UPRIGHT_PX if sc.narrowed else COACH_PX)
        gui = client.gui
        style = gui.add_html(COACH_CSS, order=-101.0)
        player_view = gui.add_button("Player view (this screen)", icon=viser.Icon.DEVICE_TABLET,
                                     order=-100.0,
                                     hint="this screen becomes the player's: big buttons, "
                                          "the result, replay; it cannot change the situation")
        lock = gui.add_checkbox("Lock situation", self.roles.holder == client.client_id,
                                order=-99.0, hint="only this screen may change the situation")
        status = gui.add_markdown("", order=-98.0)
        c = CoachControls(player_view, lock, status, style)
        # Callbacks first, then the screen is listed: a screen listed as a coach's can
        # already lock (a fast screen's first click was dropped the other way round).
        player_view.on_click(lambda event: self.choose_player(event.client))
        lock.on_update(lambda event: self.on_lock(event.client, c))
        with self.lock:
            self.coaches[client.client_id] = c
        client.local_storage.set_item(VIEW_KEY, "coach")
        self.refresh_status()

    def on_lock(self, client, c: CoachControls) -> None:
        if client is None:
            return
        value = c.lock.value
        if not isinstance(value, bool):
            c.lock.value = self.roles.holder == client.client_id
            return
        if value:
            if not self.roles.take_lock(client.client_id):
                c.lock.value = False
                client.add_notification("Locked elsewhere", self.roles.why_not(client.client_id),
                                        auto_close_seconds=6.0, color="red")
        else:
            self.roles.release_lock(client.client_id)

    def choose_player(self, client) -> None:
        if client is None:
            return
        with self.lock:
            c = self.coaches.pop(client.client_id, None)
        if c is not None:
            self.roles.release_lock(client.client_id)
            for handle in (c.player_view, c.lock, c.status, c.style):
                handle.remove()
        self.to_player(client)

    def refresh_status(self) -> None:
        holder = self.roles.holder
        with self.lock:
            coaches = list(self.coaches.items())
            players = list(self.players.values())
        n_players = len(self.roles.players)
        for cid, c in coaches:
            if holder is None:
                text = "The situation is open: every coach screen may change it."
            elif holder == cid:
                text = "**Locked**: only this screen changes the situation."
            else:
                text = "**Locked** by the coach's screen: this one only watches."
            if n_players:
                text += f" {n_players} player screen{'s' if n_players > 1 else ''} watching."
            c.status.content = text
            if c.lock.value != (holder == cid):
                c.lock.value = holder == cid
        for p in players:
            p.status.content = self.player_status()

    def player_status(self) -> str:
        locked = " The coach has locked it." if self.roles.holder is not None else ""
        return f"**Player view.** The coach's screen sets the situation.{locked}"

    # -- the player's screen
    def to_player(self, client) -> None:
        """The player's controls at the top of this screen's main panel, and the
        shared controls after them hidden on this screen (PLAYER_CSS, after the
        PLAYER_END marker). One place on every screen: a panel of its own (as until
        issue 29) is, on a phone, a folded section at the foot of viser's bottom sheet
        (y = 1826 px), under the coach's controls."""
        self._set_role(client, True)
        gui = client.gui
        order = iter(range(-300, -200))  # before the shared controls (orders >= 0)
        style = gui.add_html(PLAYER_CSS, order=next(order))
        # Replay and the card (the result and the strike) first: a phone's first screen
        # is the top of its sheet; the rest scrolls.
        replay = gui.add_button("Replay", icon=viser.Icon.PLAYER_PLAY, order=next(order))
        card = gui.add_html(self.card_html(self.card), order=next(order))
        status = gui.add_markdown(self.player_status(), order=next(order))
        picture = gui.add_html(self.picture_html(), order=next(order))
        slow = gui.add_button_group("Slow motion", list(SLOW), order=next(order))
        follow = gui.add_button("Follow the ball", icon=viser.Icon.VIDEO, order=next(order))
        behind = gui.add_button("Behind the ball", icon=viser.Icon.CAMERA, order=next(order))
        folder = gui.add_folder("Add measured kick", order=next(order))
        with folder:
            speed = gui.add_number("Ball speed (km/h)", 95.0, min=E.speed_kmh.lo,
                                   max=E.speed_kmh.hi, step=1.0)
            launch = gui.add_number("Launch (degrees)", 15.0, min=E.launch_deg.lo,
                                    max=E.launch_deg.hi, step=0.5)
            aim = gui.add_number("Aim (degrees off the target)", 0.0, min=0.0,
                                 max=E.aim_deg.hi, step=0.5)
            aim_side = gui.add_button_group("Aim to the", ["left", "right"])
            spin = gui.add_number("Spin (rpm)", 500.0, min=E.spin_rpm.lo,
                                  max=E.spin_rpm.hi, step=10.0)
            curl = gui.add_button_group("Spin", list(CURL))
            add = gui.add_button("Add measured kick", icon=viser.Icon.PLUS)
        coach_view = gui.add_button("Coach view (this screen)", order=next(order))
        end = gui.add_html(f'<div class="{PLAYER_END}"></div>', order=next(order))
        client.gui.main_panel.expand()
        # Framing decided whether this screen is upright (the canvas now reported is
        # the one beside the coach's panel, upright even on a landscape tablet).
        sc = self.framing.screen(client)
        narrow = sc.narrowed if sc is not None else upright(client)
        if sc is not None:
            sc.resized = True  # a canvas that answers this width is beside a docked panel
        client.gui.main_panel.set_width(UPRIGHT_PANEL_PX if narrow else PANEL_WIDTH_PX)
        p = PlayerControls(None, status, card, picture, replay, slow, follow, behind, speed,
                           launch, aim, aim_side, spin, curl, add, coach_view,
                           [style, replay, card, status, picture, slow, follow, behind, folder,
                            coach_view, end])
        p.aim_side.value = "left"
        p.curl.value = "Curls left"
        replay.on_click(lambda event: self.on_replay())
        slow.on_click(lambda event: self.on_slow(p))
        follow.on_click(lambda event: self.on_follow(event.client))
        behind.on_click(lambda event: self.framing.set_preset("Behind the ball", event.client))
        add.on_click(lambda event: self.on_add(event.client, p))
        coach_view.on_click(lambda event: self.choose_coach(event.client))
        with self.lock:  # listed once its buttons answer (as for the coach's controls)
            self.players[client.client_id] = p
        client.local_storage.set_item(VIEW_KEY, "player")
        self.refresh_status()

    def choose_coach(self, client) -> None:
        if client is not None:
            self.to_coach(client)

    def card_html(self, markdown: str) -> str:
        """The card in the player's large type: an HTML block (viser's markdown takes
        no class to size it), from the card's few markdown forms."""
        return f'<div class="freekick-player-card">{markdown_to_html(markdown)}</div>'

    def picture_html(self) -> str:
        with self.state.lock:
            s = self.state.scenario
            flight = self.state.best
        if flight is None:
            return ""
        strike = kick_summary(s, flight)["strike"]
        return ('<div style="display:flex;justify-content:center">'
                + strike_svg(strike["left_cm"] / 100, strike["up_cm"] / 100, s.ball_radius_m,
                             size_px=PICTURE_PX) + "</div>")

    def on_card(self, markdown: str) -> None:
        """The result card changed (the worker's thread): every player screen's."""
        self.card = markdown
        with self.lock:
            players = list(self.players.values())
        if not players:
            return
        card = self.card_html(markdown)
        picture = self.picture_html()
        with self.server.atomic():
            for p in players:
                p.card.content = card
                p.picture.content = picture

    def on_replay(self) -> None:
        with self.state.lock:
            self.state.playing = True
            self.state.show(self.state.display)  # a new serial: the animator starts over

    def on_slow(self, p: PlayerControls) -> None:
        speed = SLOW.get(p.slow.value)
        if speed is None:
            return
        with self.state.lock:
            self.state.slow_motion = speed

    def on_follow(self, client) -> None:
        with self.state.lock:
            if self.state.slow_motion >= 1.0:
                self.state.slow_motion = 0.25  # the follow camera is for slow motion
            self.state.playing = True
            self.state.show(self.state.display)
        self.framing.set_preset("Follow the ball", client)

    def on_add(self, client, p: PlayerControls) -> None:
        if client is None:
            return
        limit = getattr(self.coaching, "busy_limit", None)
        if limit is not None and not limit.allow(client.client_id):
            client.add_notification("Too many taps", "Wait a moment.", auto_close_seconds=4.0)
            return
        try:
            terms = self.measured_terms(p)
        except (KickError, TypeError, ValueError) as exc:
            client.add_notification("Not a kick", str(exc), auto_close_seconds=6.0,
                                    color="red")
            return
        # The coach's panel's own path: the same checks against the picked player.
        why = self.coaching.add_measured(terms, client)
        if why is not None:
            client.add_notification("Not added", why, auto_close_seconds=6.0, color="red")
            return
        client.add_notification("Kick added", f"{p.speed.value:.0f} km/h",
                                auto_close_seconds=3.0)

    def measured_terms(self, p: PlayerControls) -> LaunchTerms:
        values = (p.speed.value, p.launch.value, p.aim.value, p.spin.value)
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                   and math.isfinite(v) for v in values):
            raise ValueError("the kick must be numbers")
        E.speed_kmh.check(p.speed.value, "ball speed")
        E.launch_deg.check(p.launch.value, "launch")
        if not 0.0 <= p.aim.value <= E.aim_deg.hi:
            raise ValueError(f"aim must lie within {E.aim_deg.hi:g} degrees of the target")
        E.spin_rpm.check(p.spin.value, "spin")
        side = {"left": 1.0, "right": -1.0}.get(p.aim_side.value)
        tilt = CURL.get(p.curl.value)
        if side is None or tilt is None:
            raise ValueError("pick left or right, and the spin")
        terms = LaunchTerms(speed_mps=p.speed.value / 3.6, launch_deg=float(p.launch.value),
                            azimuth_deg=side * float(p.aim.value),  # + is left
                            spin_rpm=float(p.spin.value), axis_tilt_deg=tilt)
        check_terms(terms)
        return terms


def markdown_to_html(text: str) -> str:
    """The few markdown forms the result card uses (### headings, - lists, **bold**,
    paragraphs) as HTML; anything else is kept as escaped text. Raw HTML the card
    carries (its greyed block) passes through."""
    import html
    import re

    def inline(s: str) -> str:
        if s.lstrip().startswith("<"):
            return s
        s = html.escape(s, quote=False)
        return re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", s)

    out, in_list = [], False
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("- "):
            if not in_list:
                out.append("<ul>")
                in_list = True
            out.append(f"<li>{inline(stripped[2:])}</li>")
            continue
        if in_list:
            out.append("</ul>")
            in_list = False
        if stripped.startswith("#"):
            level = min(len(stripped) - len(stripped.lstrip("#")), 4)
            out.append(f"<h{level}>{inline(stripped.lstrip('#').strip())}</h{level}>")
        elif stripped:
            out.append(f"<p>{inline(stripped)}</p>")
    if in_list:
        out.append("</ul>")
    return "\n".join(out)
