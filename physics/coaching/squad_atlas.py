"""A squad's atlases: every player against each keeper, one resumable atlas each,
and a summary a coach reads in a minute.

- One atlas per player and keeper: physics/coaching/atlas.py's Store in its own
  folder, OUT/<player>__<keeper>/, computed by atlas.run. A stopped squad run
  started again skips the finished pairs and the finished spots of the others
  (each Store resumes on its own), so a night's work is never lost.
- One Dask cluster for the whole squad: a LocalCluster is started once and every
  pair's atlas is sent to it (its start-up, 2-3 s, paid once, not per pair).
- The summary: each player's best spots and his mean P(goal) by zone (the
  population model's zones, physics/realism/population.py: distance bands times
  central or angled), as squad.csv and squad.png, written atomically.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import json
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from physics.coaching import atlas
from physics.files import FileRefused, write_atomic
from physics.keeper import NO_KEEPER, Keeper
from physics.player import PlayerProfile
from physics.realism.population import ZONE_BANDS_M, ZONE_CENTRAL_DEG, ZONES, zone_of
from physics.scenario import Scenario

PAIR_SEP = "__"  # OUT/<player>__<keeper>/
BEST_SPOTS = 3  # best spots per player and keeper in the summary
MAX_FOLDERS = 5_000  # sub-folders a squad folder is searched through (the app's load)
SUMMARY_CSV = "squad.csv"
SUMMARY_PNG = "squad.png"
_SAFE = re.compile(r"[^A-Za-z0-9._-]+")


def zone_words() -> dict[str, tuple[str, str]]:
    """Each zone of ZONES as a coach says it, (how far out, how central), from the
    population model's own bands (one home for those numbers)."""
    lo = 0.0
    bands = []
    for hi in ZONE_BANDS_M:
        bands.append(f"under {hi:g} m out" if lo == 0 else
                     f"{lo:g}-{hi:g} m out" if math.isfinite(hi) else f"{lo:g} m out or more")
        lo = hi
    return {ZONES[2 * i + j]: (band, side) for i, band in enumerate(bands)
            for j, side in enumerate(("central", "angled"))}


CENTRAL_WORDS = (f"central: within {ZONE_CENTRAL_DEG:g}° of the line from the goal's "
                 "middle; angled: wider")
ZONE_WORDS = zone_words()


def folder_name(player: str, keeper: str) -> str:
    """The pair's sub-folder: the names in safe letters; a name that had to change gets
    a few letters of its hash, so "A B" and "A_B" never share a folder."""
    parts = []
    for name in (player, keeper):
        safe = _SAFE.sub("_", name).strip("._") or "x"
        if safe != name or PAIR_SEP in name:
            safe = f"{safe[:60]}-{hashlib.sha256(name.encode()).hexdigest()[:6]}"
        parts.append(safe)
    return PAIR_SEP.join(parts)


def placed_like(keeper: Keeper | None, own: Keeper | None) -> Keeper | None:
    """A named keeper where the scenario's own keeper stands (his depth and offset;
    the usual set-up in a scenario without one). An atlas's settings name the keeper's
    profile only, so in one scenario one name must be one keeper: "league" in the
    default scenario is its own league keeper, 0.82 m off his line as the league fit
    has him, whether the scenario or a list named him."""
    if keeper is None or own is None:
        return keeper
    if own.profile == keeper.profile:
        return own
    return dataclasses.replace(keeper, depth_m=own.depth_m, offset_m=own.offset_m)


@dataclass(frozen=True)
class Pair:
    """One player against one keeper (None: an empty goal)."""

    player: PlayerProfile
    keeper: Keeper | None

    @property
    def keeper_name(self) -> str:
        return NO_KEEPER if self.keeper is None else self.keeper.profile.name

    @property
    def folder(self) -> str:
        return folder_name(self.player.name, self.keeper_name)


class SquadError(ValueError):
    """A squad that cannot be run: no player, no keeper, a name given twice. `field`
    is "players" or "keepers"."""

    def __init__(self, message: str, field: str):
        super().__init__(message)
        self.field = field


def pairs(players: Sequence[PlayerProfile], keepers: Sequence[Keeper | None]) -> list[Pair]:
    """Every player against every keeper, players first (one player's atlases
    finish together, so a stopped night still has whole players)."""
    if not players:
        raise SquadError("the squad has no player", "players")
    if not keepers:
        raise SquadError("no keeper is named", "keepers")
    for what, names in (("players", [p.name for p in players]),
                        ("keepers", [NO_KEEPER if k is None else k.profile.name
                                     for k in keepers])):
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise SquadError(f"{', '.join(repr(n) for n in twice)} is named twice", what)
    return [Pair(p, k) for p in players for k in keepers]


@dataclass
class PairResult:
    pair: Pair
    settings: atlas.Settings
    directory: Path
    rows: list[dict]


@dataclass
class SquadProgress:
    index: int  # the pair being computed, from 0
    pairs: int
    pair: Pair
    spots: atlas.Progress


def stores(base: Scenario, squad: Sequence[Pair], region, spacing_m: float, seed: int,
           out: str | Path, coords: str = "metres") -> list[tuple[atlas.Settings, atlas.Store]]:
    """Every pair's settings and Store, made before anything is computed: a folder
    holding another atlas, or one that cannot be written, is refused at once, not
    hours into the night."""
    atlas.grid(region, spacing_m)  # the region and spacing checked once
    out = Path(out)
    made = []
    for pair in squad:
        settings = atlas.Settings(pair.player.name, pair.keeper_name, base.name,
                                  tuple(region), float(spacing_m), seed)
        made.append((settings, atlas.Store(out / pair.folder, settings, coords)))
    return made


def reachable(scheduler: str) -> None:
    """An AtlasError naming the scheduler if no client can connect to it."""
    from dask.distributed import Client

    try:
        Client(scheduler, timeout="10s").close()
    except (OSError, TimeoutError, ValueError) as exc:
        raise atlas.AtlasError(f"{atlas.FIELDS['scheduler']} {scheduler!r} cannot be reached: "
                               f"{exc}", "scheduler") from None


def run(base: Scenario, squad: Sequence[Pair], region, spacing_m: float, seed: int,
        out: str | Path, workers: int = 0, scheduler: str | None = None,
        coords: str = "metres",
        progress: Callable[[SquadProgress], None] | None = None) -> list[PairResult]:
    """Every pair's atlas (resumed where it stopped), then squad.csv and squad.png."""
    spots = atlas.grid(region, spacing_m)
    if scheduler is not None:
        reachable(scheduler)  # before any folder is made
    made = stores(base, squad, region, spacing_m, seed, out, coords)
    keys = {atlas.spot_key(s) for s in spots}
    missing = any(not keys <= store.done().keys() for _, store in made)
    cluster = None
    try:
        if workers > 0 and scheduler is None and missing:
            # One cluster for the night: each pair's atlas.run connects to it.
            from dask.distributed import LocalCluster

            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=50)
            scheduler = cluster.scheduler_address
        results = []
        for i, (pair, (settings, store)) in enumerate(zip(squad, made, strict=True)):
            report = None if progress is None else (
                lambda p, i=i, pair=pair: progress(SquadProgress(i, len(squad), pair, p)))
            scenario = base.replace(keeper=pair.keeper)
            rows = atlas.run(scenario, pair.player, settings, store, workers=0,
                             scheduler=scheduler, progress=report)
            results.append(PairResult(pair, settings, store.dir, rows))
    finally:
        if cluster is not None:
            cluster.close()
    write_summary(Path(out), results)
    return results


# --------------------------------------------------------------------------- the summary


def best_spots(rows: Sequence[dict], n: int = BEST_SPOTS) -> list[dict]:
    """The n spots of highest P(goal); a tie goes to the spot nearer goal, then the
    one further left (the same order in every run)."""
    return sorted(rows, key=lambda r: (-r["p_goal"], r["x_m"], r["y_m"]))[:n]


def zone_means(rows: Sequence[dict]) -> dict[str, float | None]:
    """The mean P(goal) of the spots in each zone (None: the region has none there)."""
    by_zone: dict[str, list[float]] = {z: [] for z in ZONES}
    for r in rows:
        by_zone[ZONES[zone_of(r["x_m"], r["y_m"])]].append(r["p_goal"])
    return {z: (sum(ps) / len(ps) if ps else None) for z, ps in by_zone.items()}


def summary(results: Sequence[PairResult]) -> list[dict]:
    """One row per player and keeper: spots, the mean P(goal), the best spots and the
    mean P(goal) by zone."""
    out = []
    for res in results:
        rows = res.rows
        row: dict = {"player": res.pair.player.name, "keeper": res.pair.keeper_name,
                     "spots": len(rows),
                     "mean_p_goal": sum(r["p_goal"] for r in rows) / len(rows)}
        for k, r in enumerate(best_spots(rows), start=1):
            row.update({f"best{k}_x_m": r["x_m"], f"best{k}_y_m": r["y_m"],
                        f"best{k}_p_goal": r["p_goal"]})
        row.update({f"p_goal_{z.replace('-', '_')}": v for z, v in zone_means(rows).items()})
        row["folder"] = res.directory.name
        out.append(row)
    return out


def columns() -> list[str]:
    return ["player", "keeper", "spots", "mean_p_goal",
            *(f"best{k}_{c}" for k in range(1, BEST_SPOTS + 1) for c in ("x_m", "y_m", "p_goal")),
            *(f"p_goal_{z.replace('-', '_')}" for z in ZONES), "folder"]


def _cell(name: str, value) -> object:
    """Chances to 0.1 % (0.001), spots to the millimetre, None as an empty cell."""
    if value is None:
        return ""
    if isinstance(value, float):
        return round(value, 3)
    return value


def summary_csv(rows: Sequence[dict]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    names = columns()
    writer.writerow(names)
    for r in rows:
        writer.writerow([_cell(n, r.get(n)) for n in names])
    return buf.getvalue()


def side_words(y_m: float) -> str:
    """A spot's place across in a coach's words (the kicker's left is -y)."""
    if abs(y_m) < 0.05:
        return "central"
    return f"{abs(y_m):.0f} m {'left' if y_m < 0 else 'right'}"


def summary_png(rows: Sequence[dict]) -> bytes:
    """One panel per keeper: a player a row, a zone a column, each cell his mean
    P(goal) there in %, and his best spot beside his name."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.colors import Normalize

    from physics.coaching.colour import COLORMAP, color_top

    keepers = list(dict.fromkeys(r["keeper"] for r in rows))
    players = list(dict.fromkeys(r["player"] for r in rows))
    keys = [f"p_goal_{z.replace('-', '_')}" for z in ZONES]
    top = 100 * color_top([v for r in rows for k in keys if (v := r.get(k)) is not None])
    fig, axes = plt.subplots(1, len(keepers), squeeze=False,
                             figsize=(8.5 * len(keepers), 2.0 + 0.5 * len(players)))
    for ax, keeper in zip(axes[0], keepers, strict=True):
        mine = {r["player"]: r for r in rows if r["keeper"] == keeper}
        grid = np.full((len(players), len(ZONES)), np.nan)
        labels = []
        for i, name in enumerate(players):
            r = mine.get(name)
            best = ""
            if r is not None:
                grid[i] = [np.nan if r.get(k) is None else 100 * r[k] for k in keys]
                best = (f"\nbest {r['best1_x_m']:.0f} m out, {side_words(r['best1_y_m'])}: "
                        f"{100 * r['best1_p_goal']:.0f} %")
            labels.append(f"{name}{best}")
        ax.set_facecolor("#dddddd")  # a zone without a spot
        ax.imshow(np.ma.masked_invalid(grid), cmap=COLORMAP, norm=Normalize(0, top),
                  aspect="auto")
        for (i, j), v in np.ndenumerate(grid):
            dark = np.isnan(v) or v > 0.6 * top
            ax.text(j, i, "-" if np.isnan(v) else f"{v:.0f} %", ha="center", va="center",
                    color="black" if dark else "white", fontsize=9)
        ax.set_xticks(range(len(ZONES)), ["\n".join(ZONE_WORDS[z]) for z in ZONES],
                      fontsize=7)
        ax.set_yticks(range(len(players)), labels, fontsize=8)
        who = "no keeper" if keeper == NO_KEEPER else f"the {keeper} keeper"
        ax.set_title(f"Mean P(goal) by zone against {who}\n(his most forgiving kick from "
                     "each spot; '-': no spot there)", fontsize=10)
    fig.text(0.5, 0.005, CENTRAL_WORDS, ha="center", va="bottom", fontsize=8)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    return buf.getvalue()


def write_summary(out: Path, results: Sequence[PairResult]) -> tuple[Path, Path]:
    """squad.csv and squad.png, each whole or not at all."""
    rows = summary(results)
    paths = (out / SUMMARY_CSV, out / SUMMARY_PNG)
    try:
        write_atomic(paths[0], summary_csv(rows))
        write_atomic(paths[1], summary_png(rows))
    except FileRefused as exc:
        raise atlas.AtlasError(f"the atlas folder {str(out)!r}: {exc}", "out") from None
    except OSError as exc:
        raise atlas.AtlasError(f"the atlas folder {str(out)!r}: cannot write the summary: "
                               f"{atlas.disk_problem(exc)}", "out") from None
    return paths


# --------------------------------------------------------------------------- reading back


def saved_settings(directory: Path) -> atlas.Settings | None:
    """The settings of the atlas in a folder, or None (no atlas, or unreadable)."""
    try:
        meta = json.loads((directory / "settings.json").read_text())
        s = meta["settings"]
        settings = atlas.Settings(**{**s, "region": tuple(s["region"])})
    except (OSError, ValueError, KeyError, TypeError):
        return None
    # A file edited by hand (or another program's) must not hand the app a list for a
    # name: only the types an atlas writes are taken.
    names_ok = all(isinstance(v, str) and len(v) <= 200
                   for v in (settings.player, settings.keeper, settings.scenario))
    numbers_ok = len(settings.region) == 4 and all(
        isinstance(v, (int, float)) for v in (*settings.region, settings.spacing_m))
    return settings if names_ok and numbers_ok and isinstance(settings.seed, int) else None


def atlases(folder: str | Path) -> list[tuple[atlas.Settings, Path]]:
    """The atlases of a squad folder (its sub-folders holding one), by the names in
    their settings, not by the folders' names."""
    root = Path(folder)
    found = []
    try:
        subs = sorted(p for p in root.iterdir() if p.is_dir())[:MAX_FOLDERS]
    except OSError:
        return []
    for sub in subs:
        settings = saved_settings(sub)
        if settings is not None:
            found.append((settings, sub))
    return found


def find(folder: str | Path, player: str, keeper: str) -> Path | None:
    """The folder of that player's atlas against that keeper in a squad folder."""
    return next((d for s, d in atlases(folder) if s.player == player and s.keeper == keeper),
                None)
