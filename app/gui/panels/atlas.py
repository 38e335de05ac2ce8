"""The "Atlas" layer: the picked player's chance of scoring from every spot,
drawn on the grass, computed on demand (progress shown, Stop ends it) or loaded
from a saved atlas (`freekick atlas --out DIR`). Tapping a coloured spot moves the
ball there, with the standard wall and the keeper's usual set-up, and shows the
kick that scores most often from it.

The computing is the worker's (app/gui/worker.py `do_atlas`: one block of spots at a
time, so the scene stays live); this panel only checks the values and sets the
job. viser can hand a callback any value, so every one is checked here.
"""

from __future__ import annotations

import html
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import viser

from app.gui.state import AppState
from app.gui.worker import Worker
from app.web.rate import RateLimit
from physics.coaching import atlas
from physics.keeper import NO_KEEPER
from physics.pitch import PITCH_HALF_WIDTH_M

SPACINGS = {"3 m (about a minute)": 3.0, "2 m (a few minutes)": 2.0,
            "1 m (slow: many minutes)": 1.0}
WIDTHS = {"in front of goal (up to 20 m across)": 20.0, "the whole width": PITCH_HALF_WIDTH_M}
MAX_PATH_CHARS = 300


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


class AtlasPanel:
    def __init__(self, server: viser.ViserServer, state: AppState, worker: Worker,
                 notify_client: Callable[[object, str, str], None]):
        self.state = state
        self.worker = worker
        self.notify_client = notify_client
        gui = server.gui
        with gui.add_folder("Atlas", expand_by_default=False):
            gui.add_markdown("The chance of scoring from every spot for the picked **player** "
                             "with his most forgiving kick, against the keeper and a wall set "
                             "as teams set it; tap a spot to take the kick from there.")
            self.spacing = gui.add_dropdown("Spots every", list(SPACINGS),
                                            initial_value=list(SPACINGS)[0])
            self.width = gui.add_dropdown("Across", list(WIDTHS),
                                          initial_value=list(WIDTHS)[0])
            self.compute = gui.add_button("Compute atlas", icon=viser.Icon.MAP)
            self.stop = gui.add_button("Stop atlas", disabled=True,
                                       icon=viser.Icon.PLAYER_STOP)
            self.path = gui.add_text("Saved atlas folder", "",
                                     hint="a folder written by `freekick atlas --out`, under "
                                     "the folder the app was started in")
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

    # ------------------------------------------------------------------ callbacks
    def on_compute(self, event) -> None:
        spacing = SPACINGS.get(self.spacing.value) if isinstance(self.spacing.value, str) else None
        half = WIDTHS.get(self.width.value) if isinstance(self.width.value, str) else None
        if spacing is None or half is None:
            self.notify_client(event.client, "Not possible", "unknown atlas setting")
            return
        with self.state.lock:
            player = self.state.player
            running = self.state.atlas is not None and self.state.atlas.todo
        if player is None:
            self.notify_client(event.client, "Pick a player",
                               "The atlas is a player's chance of scoring: pick one in "
                               "Ball & scenario > Player.")
            return
        if running:
            self.notify_client(event.client, "Already computing",
                               "An atlas is being computed; wait or press Stop atlas.")
            return
        self.start((17.0, 35.0, -half, half), spacing)

    def start(self, region: tuple[float, float, float, float], spacing: float) -> None:
        """Compute the atlas of the region for the state's player and scenario."""
        with self.state.lock:
            player = self.state.player
            base = self.state.scenario
        keeper = NO_KEEPER if base.keeper is None else base.keeper.profile.name
        settings = atlas.Settings(player.name, keeper, base.name, region, spacing, 0)
        spots = atlas.grid(region, spacing)
        job = AtlasJob(settings, base, player, atlas.blocks(spots), [], len(spots))
        with self.state.lock:
            self.state.atlas = job
        self.compute.disabled = True
        self.stop.disabled = False
        self.note.content = f"Computing {len(spots)} spots for **{html.escape(player.name)}**..."
        self.worker.signal("atlas")

    def on_stop(self, event) -> None:
        with self.state.lock:
            job = self.state.atlas
            if job is not None:
                job.cancelled = True
                job.todo = []
        self.compute.disabled = False
        self.stop.disabled = True

    def on_load(self, event) -> None:
        text = self.path.value
        if not isinstance(text, str) or not text.strip() or len(text) > MAX_PATH_CHARS:
            self.notify_client(event.client, "Cannot load the atlas",
                               f"give a folder name of at most {MAX_PATH_CHARS} characters")
            return
        root = Path.cwd().resolve()
        try:
            folder = (root / text.strip()).resolve()
        except (OSError, ValueError):
            folder = None
        if folder is None or (folder != root and root not in folder.parents):
            self.notify_client(event.client, "Cannot load the atlas",
                               "the folder must be under the one the app was started in")
            return
        try:
            settings, rows = atlas.load_saved(folder)
        except atlas.AtlasError as exc:
            self.notify_client(event.client, "Cannot load the atlas", str(exc))
            return
        with self.state.lock:
            if self.state.atlas is not None and self.state.atlas.todo:
                self.state.atlas.cancelled = True
            self.state.atlas = AtlasJob(settings, self.state.scenario, None, [], rows,
                                        len(rows))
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
        keeper = ("no keeper" if job.settings.keeper == NO_KEEPER
                  else f"the {job.settings.keeper} keeper")
        state = ("stopped" if job.cancelled else "computing" if job.todo else "done")
        self.note.content = (f"**{job.settings.player}** against {keeper}: {done} of "
                             f"{job.total} spots ({state}). {where}. Dark: rarely scores; "
                             "yellow: the best spots. Tap a spot to take the kick from there.")
        busy = bool(job.todo) and not job.cancelled
        self.compute.disabled = busy
        self.stop.disabled = not busy
