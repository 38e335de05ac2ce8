"""The "Atlas" layer: a player's chance of scoring from every spot, drawn on the
grass, computed on demand (progress shown, Stop ends it) or loaded from a saved
atlas (`freekick atlas --out DIR`) or from a squad's (`freekick atlas --squad --out
DIR`: the chosen player's atlas against the chosen keeper). The player is the one
picked in Ball & scenario or any profile (the squad's, the shipped ones, or one
of the squad folder's); the keeper the situation's or a shipped one. Tapping a
coloured spot moves the ball there, with the standard wall and the atlas's keeper
(where the situation's keeper stands), and shows the kick that scores most often
from it.

The computing is the worker's (app/gui/worker.py `do_atlas`: one block of spots at a
time, so the scene stays live); this panel only checks the values and sets the
job. viser can hand a callback any value, so every one is checked here.
"""

from __future__ import annotations

import html
import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import viser

from app.gui.state import AppState
from app.gui.worker import Worker
from app.web.rate import RateLimit
from physics.coaching import atlas, squad_atlas
from physics.keeper import NO_KEEPER, Keeper, KeeperError, load_profile, shipped_keepers
from physics.pitch import PITCH_HALF_WIDTH_M
from physics.player import PlayerProfile, load_player, shipped_players

SPACINGS = {"3 m (about a minute)": 3.0, "2 m (a few minutes)": 2.0,
            "1 m (slow: many minutes)": 1.0}
WIDTHS = {"in front of goal (up to 20 m across)": 20.0, "the whole width": PITCH_HALF_WIDTH_M}
MAX_PATH_CHARS = 300
MAX_FOLDER_PLAYERS = 200  # a squad folder's names offered in Atlas of
PICKED = "the player picked in Ball & scenario"
SITUATION_KEEPER = "the situation's keeper"
NO_KEEPER_WORDS = "no keeper (an empty goal)"


@dataclass
class AtlasJob:
    """An atlas being computed or shown (held by the state, under its lock)."""

    settings: atlas.Settings
    base: object  # the Scenario it was computed on
    player: object  # the PlayerProfile
    todo: list[list[tuple[float, float]]] = field(default_factory=list)
    rows: list[dict] = field(default_factory=list)
    total: int = 0
    cancelled: bool = False


def spot_at(rows: list[dict], spacing_m: float, origin, direction) -> dict | None:
    """The atlas spot under a tap: the ray from the camera meets the grass (z = 0)."""
    o = np.asarray(origin, dtype=np.float64)
    d = np.asarray(direction, dtype=np.float64)
    if o.shape != (3,) or d.shape != (3,) or not (np.all(np.isfinite(o))
                                                  and np.all(np.isfinite(d))):
        return None
    if d[2] >= -1e-9:
        return None  # looking up or along the grass
    t = -o[2] / d[2]
    x, y = o[0] + t * d[0], o[1] + t * d[1]
    best, best_d = None, spacing_m * 0.75
    for r in rows:
        dist = math.hypot(r["x_m"] - x, r["y_m"] - y)
        if dist <= best_d:
            best, best_d = r, dist
    return best


def league_words(x_m: float, y_m: float) -> str:
    """What a league taker scores from a spot against a league keeper and wall, or ""."""
    try:
        from physics.realism.league import league_probs

        return (f"a league taker scores {100 * float(league_probs(x_m, y_m)[0, 0]):.0f} % "
                "from there against a league keeper and wall")
    except (ValueError, OSError):  # no league fit shipped
        return ""


def keeper_words(name: str) -> str:
    return "no keeper" if name == NO_KEEPER else f"the {name} keeper"


def zone_words(rows: list[dict]) -> str:
    """The mean P(goal) of each zone the atlas has spots in, band by band, as a coach
    reads it: "under 21.5 m out: central 13 %, angled 34 %; ..."."""
    bands: dict[str, list[str]] = {}
    for zone, p in squad_atlas.zone_means(rows).items():
        if p is not None:
            band, side = squad_atlas.ZONE_WORDS[zone]
            bands.setdefault(band, []).append(f"{side} {100 * p:.0f} %")
    return "; ".join(f"{band}: {', '.join(sides)}" for band, sides in bands.items())


class AtlasPanel:
    def __init__(self, server: viser.ViserServer, state: AppState, worker: Worker,
                 notify_client: Callable[[object, str, str], None],
                 players: Callable[[], dict[str, PlayerProfile]] | None = None):
        """players: the profiles a coach may pick (the Player picker's: the squad's and
        the shipped ones); by default the shipped ones."""
        self.state = state
        self.worker = worker
        self.notify_client = notify_client
        shipped = {n: load_player(n) for n in shipped_players()}
        self.players = players or (lambda: shipped)
        self.lock = threading.Lock()
        self.folder_players: list[str] = []  # the names in the last squad folder opened
        gui = server.gui
        with gui.add_folder("Atlas", expand_by_default=False):
            gui.add_markdown("The chance of scoring from every spot for a **player** with "
                             "his most forgiving kick, against a keeper and a wall set as "
                             "teams set it; tap a spot to take the kick from there.")
            self.who = gui.add_dropdown("Atlas of", [PICKED, *self.players()],
                                        initial_value=PICKED)
            self.against = gui.add_dropdown(
                "Against", [SITUATION_KEEPER, *shipped_keepers(), NO_KEEPER_WORDS],
                initial_value=SITUATION_KEEPER)
            self.spacing = gui.add_dropdown("Spots every", list(SPACINGS),
                                            initial_value=list(SPACINGS)[0])
            self.width = gui.add_dropdown("Across", list(WIDTHS),
                                          initial_value=list(WIDTHS)[0])
            self.compute = gui.add_button("Compute atlas", icon=viser.Icon.MAP)
            self.stop = gui.add_button("Stop atlas", disabled=True,
                                       icon=viser.Icon.PLAYER_STOP)
            self.path = gui.add_text("Saved atlas folder", "",
                                     hint="a folder written by `freekick atlas --out` (one "
                                     "atlas) or `freekick atlas --squad --out` (the player's "
                                     "against the keeper above), under the folder the app "
                                     "was started in")
            self.load = gui.add_button("Load saved atlas", icon=viser.Icon.FOLDER_OPEN)
            self.show = gui.add_checkbox("Show on the pitch", True)
            self.note = gui.add_markdown("")
        self.compute.on_click(self.on_compute)
        self.stop.on_click(self.on_stop)
        self.load.on_click(self.on_load)
        self.show.on_update(self.on_show)
        # A tap moves the ball on every screen: a screen (or a script) may not do it
        # faster than a coach taps.
        self.tap_limit = RateLimit(per_second=1.0, burst=3)
        server.scene.on_click()(self.on_tap)

    def refresh_players(self) -> None:
        """The Atlas of picker's names: the profiles, then the last squad folder's."""
        with self.lock:
            extra = list(self.folder_players)
        names = [PICKED, *dict.fromkeys([*self.players(), *extra])]
        if list(self.who.options) != names:
            self.who.options = names

    # ------------------------------------------------------------------ the choices
    def chosen_player(self, client) -> tuple[str | None, PlayerProfile | None]:
        """The chosen player's name and profile (None: a squad folder's name with no
        profile here, only loadable). The browser may send any value: only the
        server's names are taken."""
        name = self.who.value
        if name == PICKED:
            with self.state.lock:
                player = self.state.player
            if player is None:
                self.notify_client(client, "Pick a player",
                                   "The atlas is a player's chance of scoring: pick one in "
                                   "Ball & scenario > Player, or in Atlas of.")
                return None, None
            return player.name, player
        profiles = self.players()
        with self.lock:
            known = name in self.folder_players
        if not isinstance(name, str) or (name not in profiles and not known):
            self.notify_client(client, "No such player",
                               f"{str(name)[:80]!r} is not a profile")
            return None, None
        return name, profiles.get(name)

    def chosen_keeper(self, client) -> tuple[bool, object]:
        """(ok, the keeper: a shipped one where the situation's keeper stands, None for
        an empty goal, or the situation's own)."""
        name = self.against.value
        with self.state.lock:
            own = self.state.scenario.keeper
        if name == SITUATION_KEEPER:
            return True, own
        if name == NO_KEEPER_WORDS:
            return True, None
        if not isinstance(name, str) or name not in shipped_keepers():
            self.notify_client(client, "No such keeper", f"{str(name)[:80]!r} is not a keeper")
            return False, None
        try:  # where the situation's keeper stands, as `atlas --squad` has him
            return True, squad_atlas.placed_like(Keeper(load_profile(name)), own)
        except KeeperError as exc:
            self.notify_client(client, "No such keeper", str(exc))
            return False, None

    # ------------------------------------------------------------------ callbacks
    def on_compute(self, event) -> None:
        self.refresh_players()  # a profile calibrated since is in the list
        spacing = SPACINGS.get(self.spacing.value) if isinstance(self.spacing.value, str) else None
        half = WIDTHS.get(self.width.value) if isinstance(self.width.value, str) else None
        if spacing is None or half is None:
            self.notify_client(event.client, "Not possible", "unknown atlas setting")
            return
        name, player = self.chosen_player(event.client)
        if name is None:
            return
        if player is None:
            self.notify_client(event.client, "Cannot compute",
                               f"{name[:80]!r} has an atlas in the squad folder but no "
                               "profile here: load it instead")
            return
        ok, keeper = self.chosen_keeper(event.client)
        if not ok:
            return
        with self.state.lock:
            running = self.state.atlas is not None and self.state.atlas.todo
        if running:
            self.notify_client(event.client, "Already computing",
                               "An atlas is being computed; wait or press Stop atlas.")
            return
        self.start((17.0, 35.0, -half, half), spacing, player, keeper)

    def start(self, region: tuple[float, float, float, float], spacing: float,
              player: PlayerProfile | None = None, keeper: object = SITUATION_KEEPER) -> None:
        """Compute the atlas of the region for a player (default: the state's) against
        a keeper (default: the situation's; None: an empty goal)."""
        with self.state.lock:
            player = player or self.state.player
            base = self.state.scenario
        if keeper is not SITUATION_KEEPER:
            base = base.replace(keeper=keeper)
        keeper_name = NO_KEEPER if base.keeper is None else base.keeper.profile.name
        settings = atlas.Settings(player.name, keeper_name, base.name, region, spacing, 0)
        spots = atlas.grid(region, spacing)
        job = AtlasJob(settings, base, player, atlas.blocks(spots), [], len(spots))
        with self.state.lock:
            self.state.atlas = job
        self.compute.disabled = True
        self.stop.disabled = False
        self.note.content = (f"Computing {len(spots)} spots for **{html.escape(player.name)}** "
                             f"against {html.escape(keeper_words(keeper_name))}...")
        self.worker.signal("atlas")

    def on_stop(self, event) -> None:
        with self.state.lock:
            job = self.state.atlas
            if job is not None:
                job.cancelled = True
                job.todo = []
        self.compute.disabled = False
        self.stop.disabled = True

    def folder(self, event) -> Path | None:
        """The typed folder, if it lies under the app's folder (else a notice)."""
        text = self.path.value
        if not isinstance(text, str) or not text.strip() or len(text) > MAX_PATH_CHARS:
            self.notify_client(event.client, "Cannot load the atlas",
                               f"give a folder name of at most {MAX_PATH_CHARS} characters")
            return None
        root = Path.cwd().resolve()
        try:
            folder = (root / text.strip()).resolve()
        except (OSError, ValueError):
            folder = None
        if folder is None or (folder != root and root not in folder.parents):
            self.notify_client(event.client, "Cannot load the atlas",
                               "the folder must be under the one the app was started in")
            return None
        return folder

    def squad_member(self, event, folder: Path) -> Path | None:
        """The chosen player's atlas against the chosen keeper in a squad folder (else a
        notice saying what the folder holds)."""
        found = squad_atlas.atlases(folder)
        if not found:
            return folder  # neither kind: load_saved says so in its words
        with self.lock:
            self.folder_players = list(dict.fromkeys(s.player for s, _ in found))[
                :MAX_FOLDER_PLAYERS]
        self.refresh_players()
        name, _ = self.chosen_player(event.client)
        ok, keeper = self.chosen_keeper(event.client)
        if name is None or not ok:
            return None
        keeper_name = NO_KEEPER if keeper is None else keeper.profile.name
        hit = next((d for s, d in found if s.player == name and s.keeper == keeper_name), None)
        if hit is None:
            against = sorted({s.keeper for s, _ in found if s.player == name})
            where = (f"it has {name[:80]} against {', '.join(map(keeper_words, against))}: "
                     "pick that keeper in Against" if against else
                     f"it has no atlas of {name[:80]}; its players: "
                     f"{', '.join(p[:40] for p in self.folder_players[:12])} (in Atlas of)")
            self.notify_client(event.client, "No such atlas in the squad folder",
                               f"Not against {keeper_words(keeper_name)}: {where}.")
            return None
        return hit

    def on_load(self, event) -> None:
        folder = self.folder(event)
        if folder is None:
            return
        if not (folder / "settings.json").exists():
            folder = self.squad_member(event, folder)  # a squad's folder
            if folder is None:
                return
        try:
            settings, rows = atlas.load_saved(folder)
        except atlas.AtlasError as exc:
            self.notify_client(event.client, "Cannot load the atlas", str(exc))
            return
        with self.state.lock:
            base = self.state.scenario
        # A tapped spot flies the kick against the keeper the atlas was made for.
        own = base.keeper
        if settings.keeper == NO_KEEPER:
            keeper = None
        elif own is not None and own.profile.name == settings.keeper:
            keeper = own  # the situation's, in its own set-up
        elif settings.keeper in shipped_keepers():
            keeper = squad_atlas.placed_like(Keeper(load_profile(settings.keeper)), own)
        else:
            keeper = own  # a keeper from a file of its own: not known here
        base = base.replace(keeper=keeper)
        with self.state.lock:
            if self.state.atlas is not None and self.state.atlas.todo:
                self.state.atlas.cancelled = True
            self.state.atlas = AtlasJob(settings, base, None, [], rows, len(rows))
        self.worker.signal("atlas")

    def on_show(self, event) -> None:
        if not isinstance(self.show.value, bool):
            return
        self.worker.signal("atlas")

    def on_tap(self, event) -> None:
        if not self.tap_limit.allow(getattr(event, "client_id", None)):
            return
        with self.state.lock:
            job = self.state.atlas
            rows = list(job.rows) if job is not None and self.show.value is True else []
            spacing = job.settings.spacing_m if job is not None else 1.0
        if not rows:
            return
        row = spot_at(rows, spacing, event.ray_origin, event.ray_direction)
        if row is None:
            return
        with self.state.lock:
            self.state.atlas_pick = row
        self.worker.signal("atlas_pick")

    # ------------------------------------------------------------------ from the worker
    def progress(self, job: AtlasJob) -> None:
        """The panel's words for a job (the worker calls it after each block)."""
        done = len(job.rows)
        if job.rows:
            best = max(job.rows, key=lambda r: r["p_goal"])
            where = (f"best so far {best['x_m']:.0f} m out, {abs(best['y_m']):.0f} m "
                     f"{'left' if best['y_m'] < 0 else 'right'}: "
                     f"**{100 * best['p_goal']:.0f} %**")
            ref = league_words(best["x_m"], best["y_m"])
            where += f" ({ref})" if ref else ""
        else:
            where = ""
        keeper = keeper_words(job.settings.keeper)
        state = ("stopped" if job.cancelled else "computing" if job.todo else "done")
        zones = (f" Mean by zone: {zone_words(job.rows)}." if job.rows and state == "done"
                 else "")
        self.note.content = (f"**{html.escape(job.settings.player)}** against "
                             f"{html.escape(keeper)}: {done} of {job.total} spots ({state}). "
                             f"{where}.{zones} Dark: rarely scores; yellow: the best spots. "
                             "Tap a spot to take the kick from there.")
        busy = bool(job.todo) and not job.cancelled
        self.compute.disabled = busy
        self.stop.disabled = not busy
