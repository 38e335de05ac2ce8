"""The free-kick atlas: for each spot on a grid of the attacking third, the kick
most likely to score for a player against a keeper, and its P(goal).

- The grid: spots `spacing_m` apart in a region x0-x1 (metres from the goal
  line) by y0-y1 (across; the kicker's left is -y), without the penalty area
  (16.5 m by 40.32 m, Law 1) and off the pitch (68 m wide). Each spot gets the
  league wall (physics/realism/league.py: as the freeze frames show walls stand)
  and the keeper's usual set-up.
- The work: near-equal blocks of spots along a row of constant x, each block one
  task. A block's first spot is solved cold (`solve_cold`: the search from the
  needle kick and from other kinds of kick, raced); each next spot starts from
  its neighbour's kick or its mirror image's, raced (a warm start: one short run),
  and is searched cold too if it scores far less than its neighbour. A spot's
  result depends only on its block, the settings and the seed, so any worker in
  any order gives the same atlas (docs/scale.md).
- The store: a directory with `settings.json` and `spots.jsonl`, one line a
  finished spot, flushed as it lands; a run started again skips the spots
  already there, and a line torn by a kill is dropped and its spot recomputed.
  `atlas.csv` and `atlas.png` are written (atomically) only when every spot is
  done; a full or read-only disk is one AtlasError, with no `.part` file left.
"""

from __future__ import annotations

import csv
import dataclasses
import errno
import hashlib
import io
import json
import math
import os
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from physics import keeper as K
from physics import limits
from physics import pitch as P
from physics.chance import CATEGORIES, genes_from_terms, terms_array
from physics.coaching.colour import COLORMAP, color_top
from physics.files import FileRefused, output_problem, write_atomic
from physics.kick import Kick
from physics.pitch import (
    HALFWAY_M,
    PENALTY_AREA_DEPTH_M,
    PENALTY_AREA_HALF_WIDTH_M,
    PITCH_HALF_WIDTH_M,
)
from physics.player import PlayerProfile
from physics.realism.league import set_piece
from physics.scenario import Scenario

MAX_X_M = HALFWAY_M
MIN_SPACING_M = limits.ATLAS_MIN_SPACING_M
MAX_SPOTS = 20_000
DEFAULT_REGION = limits.ATLAS_DEFAULT_REGION
BLOCK = 12  # spots per task at most: one cold start, then warm starts along the row
# A warm spot: one run of the forgiving search from its neighbour's kick, with a
# small first step, that ends once it stops improving (physics/solvers/pipeline.py
# search_forgiving); a cold spot gets the whole search. Measured against cold
# searches on the same spots in docs/scale.md (benchmarks/atlas_warm.py).
WARM_RESTARTS = 1
WARM_SIGMA = 0.06
WARM_GENERATIONS = 24
WARM_PATIENCE = 6
NEEDLE_EVALUATIONS = 3000  # the cold start's needle solve (the default method needs ~1000)
# The kinds of kick a block's first spot is searched from (the league's names).
COLD_KINDS = ("over_far", "round", "low")
COLD_RESTARTS = 1  # runs of the search from each kind's aimed kick
REPAIR_DROP = 0.015  # a warm spot scoring this much less than its neighbour is searched cold


# The settings by the names a coach reads (the Atlas panel shows these errors); the
# command line puts its flags in their place (app/cli/atlas.py, FLAGS).
FIELDS = {"region": "the region", "spacing_m": "the spacing", "out": "the atlas folder",
          "scheduler": "the Dask scheduler"}


class AtlasError(ValueError):
    """Settings or a store that cannot be used, with the setting named: `field` is
    the setting (a key of FIELDS), and the message starts with its name."""

    def __init__(self, message: str, field: str | None = None):
        super().__init__(message)
        self.field = field


def _error(field: str, rest: str) -> AtlasError:
    return AtlasError(f"{FIELDS[field]}{rest}", field)


@dataclass(frozen=True)
class Settings:
    player: str
    keeper: str  # the keeper profile's name, or "none"
    scenario: str
    region: tuple[float, float, float, float]  # x0, x1, y0, y1
    spacing_m: float
    seed: int

    def key(self) -> str:
        return hashlib.sha256(json.dumps(dataclasses.asdict(self), sort_keys=True)
                              .encode()).hexdigest()[:16]


def check_region(region: tuple[float, float, float, float], spacing_m: float) -> None:
    x0, x1, y0, y1 = region
    if not all(math.isfinite(v) for v in region):
        raise _error("region", " must be four finite numbers x0,x1,y0,y1 in metres")
    if not x0 < x1 or not y0 < y1:
        raise _error("region", f" {x0:g},{x1:g},{y0:g},{y1:g} is empty or inverted "
                         "(x0 < x1 and y0 < y1)")
    if x1 > MAX_X_M or x0 < 0 or abs(y0) > PITCH_HALF_WIDTH_M or abs(y1) > PITCH_HALF_WIDTH_M:
        raise _error("region", f" must lie on the attacking half: x in [0, {MAX_X_M:g}] m, "
                         f"y in [-{PITCH_HALF_WIDTH_M:g}, {PITCH_HALF_WIDTH_M:g}] m")
    if not math.isfinite(spacing_m) or spacing_m < MIN_SPACING_M:
        raise _error("spacing_m", f" must be at least {MIN_SPACING_M:g} m, got {spacing_m:g}")


def in_penalty_area(x: float, y: float) -> bool:
    return x <= PENALTY_AREA_DEPTH_M and abs(y) <= PENALTY_AREA_HALF_WIDTH_M


def grid(region: tuple[float, float, float, float], spacing_m: float) -> list[tuple[float, float]]:
    """The spots, row by row (x), each row across (y); rounded to the millimetre so
    that a spot's key is the same in every run."""
    check_region(region, spacing_m)
    x0, x1, y0, y1 = region
    nx = int(math.floor((x1 - x0) / spacing_m + 1e-9)) + 1
    ny = int(math.floor((y1 - y0) / spacing_m + 1e-9)) + 1
    if nx * ny > MAX_SPOTS:
        raise _error("region", f" and the spacing give {nx * ny:,} spots; the limit is "
                         f"{MAX_SPOTS:,} (use a larger spacing or a smaller region)")
    spots = []
    for i in range(nx):
        x = round(x0 + i * spacing_m, 3)
        for j in range(ny):
            y = round(y0 + j * spacing_m, 3)
            if not in_penalty_area(x, y):
                spots.append((x, y))
    if not spots:
        raise _error("region", " holds no spot outside the penalty area")
    return spots


def blocks(spots: list[tuple[float, float]], size: int = BLOCK) -> list[list[tuple]]:
    """Each row's spots (consecutive, one x) in near-equal blocks of at most `size`
    (a row of 13 is 7 and 6, not 12 and a lone spot that would be a cold start of
    its own)."""
    rows: list[list[tuple]] = []
    for spot in spots:
        if rows and rows[-1][-1][0] == spot[0]:
            rows[-1].append(spot)
        else:
            rows.append([spot])
    out: list[list[tuple]] = []
    for row in rows:
        parts = -(-len(row) // size)
        for edges in np.array_split(np.arange(len(row)), parts):
            out.append(row[edges[0]:edges[-1] + 1])
    return out


def spot_key(spot: tuple[float, float]) -> str:
    return f"{spot[0]:.3f},{spot[1]:.3f}"


def solve_spot(base: Scenario, player: PlayerProfile, spot: tuple[float, float], seed: int,
               start_terms: np.ndarray | list[np.ndarray] | None = None,
               expect_p: float | None = None) -> tuple[dict, np.ndarray]:
    """One spot's row and its kick's launch terms (the next spot's warm start).

    Warm-started (`start_terms`, the neighbour's kick), a spot whose kick scores
    REPAIR_DROP less than `expect_p` (the neighbour's P(goal)) is searched cold
    too, and the two raced: two spots 1-2 m apart differ by less, unless the
    neighbour's kind of kick has stopped being the best one here."""
    from physics.solvers import Budget, solve
    from physics.solvers.race import race

    t0 = time.perf_counter()
    s = player.for_scenario(set_piece(base, spot))
    start = None
    if start_terms is not None:
        # Several neighbours' kicks (the one before along the row and the mirror
        # image's): the race on this spot picks the start.
        starts = [Kick.from_genes(genes_from_terms(np.atleast_2d(t), s)[0])
                  for t in (start_terms if isinstance(start_terms, list) else [start_terms])]
        start = starts[race(s, player, starts, seed).winner] if len(starts) > 1 else starts[0]
    # A spot from which no kick scores would spend the paper's whole budget on the
    # needle; the forgiving search needs only a start.
    warm = {} if start is None else dict(
        forgiving_restarts=WARM_RESTARTS, forgiving_sigma=WARM_SIGMA,
        forgiving_generations=WARM_GENERATIONS, forgiving_patience=WARM_PATIENCE)
    repaired = False
    if start is not None:
        r = solve(s, "default", seed=seed, objective="forgiving", player=player, start=start,
                  budget=Budget(evaluations=NEEDLE_EVALUATIONS), compare_needle=False, **warm)
        if expect_p is not None and r.robustness.p_goal < expect_p - REPAIR_DROP:
            cold = solve_cold(s, player, seed)
            r = (r, cold)[race(s, player, [r.kick, cold.kick], seed).winner]
            repaired = True
    else:
        r = solve_cold(s, player, seed)
    rob = r.robustness
    terms = terms_array(r.kick, s)
    row = {
        "x_m": spot[0], "y_m": spot[1],
        "p_goal": rob.p_goal, "ci95_lo": rob.ci95[0], "ci95_hi": rob.ci95[1],
        **{f"share_{c}": rob.shares[c] for c in CATEGORIES},
        "speed_kmh": terms[0] * 3.6, "launch_deg": terms[1], "azimuth_deg": terms[2],
        "spin_rpm": terms[3], "tilt_deg": terms[4],
        "cross_y_m": float(r.flight.end_m[1]), "cross_z_m": float(r.flight.end_m[2]),
        "outcome": r.outcome, "warm": start is not None, "repaired": repaired,
        "seconds": time.perf_counter() - t0,
        "kick": [float(g) for g in r.kick.genes()],
    }
    return row, terms


def solve_cold(s: Scenario, player: PlayerProfile, seed: int):
    """A block's first spot: the whole forgiving search from the needle kick, one
    run from each of COLD_KINDS' aimed kicks (physics/realism/population.py: the
    kinds of kick league takers choose between), and the bests raced on fresh
    draws.

    One search from the needle kick lands in a poorer kind of kick about one time
    in five (a curler where a dipper scores more), and a block's warm starts would
    carry its kind along the row (benchmarks/atlas_warm.py, docs/scale.md)."""
    from physics.realism.population import KICK_TYPES, candidate_scenario
    from physics.solvers import Budget, solve
    from physics.solvers.race import race

    kinds = {k.name: k for k in KICK_TYPES}
    # The whole search from the needle kick (the set piece's target is the wall's
    # top corner: the league's "over the wall"), then one run from each other kind.
    tries = [solve(s, "default", seed=seed, objective="forgiving", player=player,
                   budget=Budget(evaluations=NEEDLE_EVALUATIONS), compare_needle=False)]
    for i, name in enumerate(COLD_KINDS, start=1):
        aimed = solve(candidate_scenario(s, kinds[name]), "default", seed=seed + i,
                      max_evaluations=NEEDLE_EVALUATIONS)
        tries.append(solve(s, "default", seed=seed + i, objective="forgiving", player=player,
                           start=aimed.kick, compare_needle=False,
                           forgiving_restarts=COLD_RESTARTS))
    return tries[race(s, player, [t.kick for t in tries], seed).winner]


def solve_block(base: Scenario, player: PlayerProfile, spots: list[tuple[float, float]],
                seed: int, one_thread: bool = False) -> list[dict]:
    """A block's spots in order, each warm-started from the one before (a task)."""
    if one_thread:
        import numba

        numba.set_num_threads(1)  # one process per core: no oversubscription
    rows = []
    terms = None
    side = None
    # The launch terms and P(goal) of the kicks by y along this row of spots.
    solved: dict[float, tuple[np.ndarray, float]] = {}
    for spot in spots:
        # The standard wall covers the near post: it changes sides where the row crosses
        # the middle, and the neighbour's kick is then no start at all. The model is
        # left-right symmetric, so the mirror image of the spot across the middle, if
        # the row has solved it, is (a cold start there once missed the kick its mirror
        # found: 0.9 % against 10.2 %, tests/test_atlas.py).
        new_side = 1 if spot[1] > 0 else -1
        expect = rows[-1]["p_goal"] if rows else None
        mirror, mirror_p = solved.get(round(-spot[1], 6), (None, None))
        starts = [] if terms is None or new_side != side else [terms]
        if mirror is not None:
            # The mirror image's kick, mirrored, is this spot's best kick if the mirror
            # spot's was (the model is left-right symmetric): it races the neighbour's.
            starts.append(mirrored(mirror))
            expect = max(expect or 0.0, mirror_p)
        side = new_side
        row, terms = solve_spot(base, player, spot, seed, starts or None, expect)
        solved[round(spot[1], 6)] = (terms, row["p_goal"])
        rows.append(row)
    return rows


def mirrored(terms: np.ndarray | None) -> np.ndarray | None:
    """A kick's launch terms seen in a mirror across the goal's centre line: the aim's
    and the spin axis' tilt's signs turn (the target mirrors with the wall)."""
    if terms is None:
        return None
    out = np.array(terms, dtype=np.float64, copy=True)
    out[2] = -out[2]
    out[4] = -out[4]
    return out


# --------------------------------------------------------------------------- the store


def read_spots(path: Path) -> dict[str, dict]:
    """The finished spots of a spots.jsonl by key; a torn line (a run killed
    mid-write) is skipped, and its spot is then computed again."""
    rows: dict[str, dict] = {}
    if not path.exists():
        return rows
    with open(path, encoding="utf-8") as f:
        for line in f:
            try:
                row = json.loads(line)
            except ValueError:
                continue
            if isinstance(row, dict) and "x_m" in row and "y_m" in row:
                rows[spot_key((row["x_m"], row["y_m"]))] = row
    return rows


def disk_problem(exc: OSError) -> str:
    """An OSError of the store in plain words."""
    if exc.errno == errno.ENOSPC or exc.errno == errno.EDQUOT:
        return "the disk is full"
    if exc.errno in (errno.EROFS, errno.EACCES, errno.EPERM):
        return "the folder is read-only"
    return exc.strerror or str(exc)


class Store:
    """An atlas directory: settings, the finished spots, and the final outputs.
    A disk that fails under it (full, read-only) raises an AtlasError naming the
    file and the problem, and leaves no half-written file behind."""

    def __init__(self, directory: Path, settings: Settings, coords: str = "metres"):
        """coords: the pitch convention of atlas.csv's spot columns (physics/pitch.py);
        it changes how the table is written, not the spots, so it is not a setting."""
        self.dir = Path(directory)
        self.settings = settings
        self.coords = coords
        self.spots_path = self.dir / "spots.jsonl"
        self.settings_path = self.dir / "settings.json"
        try:
            self.dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _error("out", f" {str(self.dir)!r}: cannot create it: "
                             f"{disk_problem(exc)}") from None
        if not self.dir.is_dir():
            raise _error("out", f" {str(self.dir)!r} is not a directory")
        for name in ("settings.json", "spots.jsonl", "atlas.csv", "atlas.png"):
            # A pipe of that name would hang the append; a device would be replaced.
            problem = output_problem(self.dir / name)
            if problem is not None:
                raise _error("out", f" {str(self.dir)!r}: its {name} {problem}")
        if self.settings_path.exists():
            try:
                old = json.loads(self.settings_path.read_text())
            except (OSError, ValueError):
                raise _error("out", f" {str(self.dir)!r}: its settings.json is unreadable; "
                                 "use another directory") from None
            if old.get("key") != settings.key():
                raise _error("out", f" {str(self.dir)!r} holds an atlas with other settings "
                                 f"({old.get('settings')}); use another directory")
        else:
            self._write_atomic(self.settings_path, json.dumps(
                {"key": settings.key(), "settings": dataclasses.asdict(settings),
                 "complete": False}, indent=1))

    def _failed(self, path: Path, exc: OSError) -> AtlasError:
        kept = " (the spots done so far are kept in spots.jsonl)" if path.name != \
            "settings.json" else ""
        return _error("out", f" {str(self.dir)!r}: cannot write {path.name}: "
                          f"{disk_problem(exc)}{kept}")

    def done(self) -> dict[str, dict]:
        """The finished spots by key."""
        return read_spots(self.spots_path)

    def append(self, rows: Iterable[dict]) -> None:
        """Finished spots, one line each. A line torn by a kill mid-write is ended
        first, so the first new row starts a line of its own (the torn one is then
        dropped when read, and its spot computed again)."""
        text = "".join(json.dumps(row) + "\n" for row in rows)
        try:
            with open(self.spots_path, "ab+") as f:
                if f.tell() > 0:
                    f.seek(-1, os.SEEK_END)
                    if f.read(1) != b"\n":
                        text = "\n" + text
                f.write(text.encode("utf-8"))
                f.flush()
                os.fsync(f.fileno())
        except OSError as exc:
            raise self._failed(self.spots_path, exc) from None

    def _write_atomic(self, path: Path, text: str | bytes) -> None:
        try:
            write_atomic(path, text)  # a new file beside it, synced, renamed over it
        except FileRefused as exc:
            raise _error("out", f" {str(self.dir)!r}: {exc}") from None
        except OSError as exc:
            raise self._failed(path, exc) from None

    def finish(self, rows: list[dict]) -> tuple[Path, Path]:
        """Write atlas.csv and atlas.png, then mark the atlas complete; a spot that
        is not in spots.jsonl (its line lost) is written there first."""
        on_file = self.done()
        missing = [r for r in rows if spot_key((r["x_m"], r["y_m"])) not in on_file]
        if missing:
            self.append(missing)
        csv_path = self.dir / "atlas.csv"
        png_path = self.dir / "atlas.png"
        self._write_atomic(csv_path, table_csv(rows, self.coords))
        self._write_atomic(png_path, heat_map_png(rows, self.settings))
        try:
            data = json.loads(self.settings_path.read_text())
        except (OSError, ValueError):
            raise _error("out", f" {str(self.dir)!r}: its settings.json is unreadable; "
                             "use another directory") from None
        data["complete"] = True
        self._write_atomic(self.settings_path, json.dumps(data, indent=1))
        return csv_path, png_path


# atlas.csv's columns (docs/formats.md) and the spots.jsonl key each is read from: the
# JSON rows keep the keys of earlier releases; the CSV takes the one naming scheme.
CSV_FROM_ROW = {
    "p_goal": "p_goal", "p_goal_ci95_lo": "ci95_lo", "p_goal_ci95_hi": "ci95_hi",
    **{f"share_{c}": f"share_{c}" for c in CATEGORIES},
    "speed_kmh": "speed_kmh", "launch_deg": "launch_deg", "azimuth_deg": "azimuth_deg",
    "spin_rpm": "spin_rpm", "axis_tilt_deg": "tilt_deg", "cross_y_m": "cross_y_m",
    "cross_z_m": "cross_z_m", "outcome": "outcome",
}
COLUMNS = ("x_m", "y_m", *CSV_FROM_ROW, "kick")


def sorted_rows(rows: Iterable[dict]) -> list[dict]:
    return sorted(rows, key=lambda r: (r["x_m"], r["y_m"]))


def table_csv(rows: list[dict], coords: str = "metres") -> str:
    """atlas.csv: a spot a row, its place in `coords` (physics/pitch.py), its P(goal),
    the kick's launch terms and the kick itself (`--kick`'s eight numbers), at the
    resolution of physics/coaching/formats.py."""
    from physics.coaching.formats import cell, kick_text
    from physics.pitch import column_names, from_metres

    rows = sorted_rows(rows)
    xs, ys = from_metres([r["x_m"] for r in rows], [r["y_m"] for r in rows], coords)
    spot = column_names(coords)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow([*spot, *COLUMNS[2:]])
    for r, x, y in zip(rows, xs, ys, strict=True):
        # Grid units (StatsBomb's, Opta's) have no unit suffix; they are written to the
        # resolution of a millimetre on the pitch too.
        writer.writerow([cell("x_m", float(x)), cell("y_m", float(y)),
                         *(cell(name, r[key]) for name, key in CSV_FROM_ROW.items()),
                         kick_text(r["kick"]) if "kick" in r else ""])
    return buf.getvalue()


def heat_map_png(rows: list[dict], settings: Settings) -> bytes:
    """P(goal) on the attacking half of the pitch seen from above, goal at the top (the
    vertical half pitch analysts know): the kicker's right is the picture's right, and
    every spot is a square of the grid's spacing, to scale."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    rows = sorted_rows(rows)
    xs = np.array([r["x_m"] for r in rows])
    ys = np.array([r["y_m"] for r in rows])
    ps = np.array([r["p_goal"] for r in rows])
    d = settings.spacing_m
    top = color_top(ps)
    fig, ax = plt.subplots(figsize=(8, 7.2))
    ax.set_facecolor("#4a8f4a")
    # A regular grid of cells spacing_m wide, NaN (grass) where there is no spot.
    x0, y0 = xs.min(), ys.min()
    nx = int(round((xs.max() - x0) / d)) + 1
    ny = int(round((ys.max() - y0) / d)) + 1
    grid_p = np.full((nx, ny), np.nan)
    grid_p[np.round((xs - x0) / d).astype(int), np.round((ys - y0) / d).astype(int)] = 100 * ps
    y_edges = y0 - d / 2 + d * np.arange(ny + 1)
    x_edges = x0 - d / 2 + d * np.arange(nx + 1)
    mesh = ax.pcolormesh(y_edges, x_edges, np.ma.masked_invalid(grid_p), cmap=COLORMAP,
                         norm=Normalize(0.0, 100 * top), shading="flat", linewidth=0)
    white = dict(color="white", lw=1.5)
    half_w = PITCH_HALF_WIDTH_M
    ax.plot([-half_w, half_w, half_w, -half_w, -half_w], [0, 0, MAX_X_M, MAX_X_M, 0], **white)
    ax.plot([-PENALTY_AREA_HALF_WIDTH_M, -PENALTY_AREA_HALF_WIDTH_M, PENALTY_AREA_HALF_WIDTH_M,
             PENALTY_AREA_HALF_WIDTH_M], [0, PENALTY_AREA_DEPTH_M, PENALTY_AREA_DEPTH_M, 0],
            **white)
    ax.plot([-P.GOAL_AREA_HALF_WIDTH_M, -P.GOAL_AREA_HALF_WIDTH_M, P.GOAL_AREA_HALF_WIDTH_M,
             P.GOAL_AREA_HALF_WIDTH_M], [0, P.GOAL_AREA_DEPTH_M, P.GOAL_AREA_DEPTH_M, 0],
            **white)  # goal area
    t = np.linspace(math.radians(37), math.radians(143), 60)
    r = P.CIRCLE_RADIUS_M
    ax.plot(r * np.cos(t), P.PENALTY_MARK_M + r * np.sin(t), **white)  # the penalty arc
    t = np.linspace(0, math.pi, 60)
    ax.plot(r * np.cos(t), MAX_X_M - r * np.sin(t), **white)  # the centre circle's half
    ax.plot([-P.GOAL_HALF_WIDTH_M, P.GOAL_HALF_WIDTH_M], [-0.4, -0.4], color="white",
            lw=5)  # the goal
    ax.set_xlim(-half_w - 1, half_w + 1)
    ax.set_ylim(min(MAX_X_M, max(36.0, xs.max() + 2)) + 1, -2)  # goal line at the top
    ax.set_aspect("equal")
    ax.set_xlabel("across the pitch, m (the kicker's left is negative)")
    ax.set_ylabel("from the goal line, m")
    keeper = "no keeper" if settings.keeper == K.NO_KEEPER else f"{settings.keeper} keeper"
    ax.set_title(f"P(goal) of the most forgiving kick: {settings.player} against {keeper}\n"
                 f"seen from above, goal at the top; squares {d:g} m", fontsize=10)
    fig.colorbar(mesh, ax=ax, label="P(goal), %", shrink=0.8)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


# --------------------------------------------------------------------------- running


@dataclass
class Progress:
    done: int
    total: int
    seconds: float

    @property
    def eta_s(self) -> float | None:
        return None if self.done == 0 else self.seconds / self.done * (self.total - self.done)


def run(base: Scenario, player: PlayerProfile, settings: Settings, store: Store | None,
        workers: int = 0, scheduler: str | None = None,
        progress: Callable[[Progress], None] | None = None) -> list[dict]:
    """Compute the atlas: serially in this process (workers 0), on a LocalCluster of
    `workers` processes, or on the Dask cluster at `scheduler`. Returns every row."""
    spots = grid(settings.region, settings.spacing_m)
    done = store.done() if store is not None else {}
    todo = [b for b in blocks(spots) if any(spot_key(s) not in done for s in b)]
    rows = dict(done)
    total = len(spots)
    t0 = time.perf_counter()
    # A block is recomputed whole (its warm starts chain), but only its new spots count.
    finished = sum(spot_key(s) in done for s in spots)

    def land(block_rows: list[dict]) -> None:
        nonlocal finished
        fresh = [r for r in block_rows if spot_key((r["x_m"], r["y_m"])) not in rows]
        for r in block_rows:
            rows[spot_key((r["x_m"], r["y_m"]))] = r
        if store is not None and fresh:
            store.append(fresh)
        finished += len(fresh)
        if progress is not None:
            progress(Progress(finished, total, time.perf_counter() - t0))

    if progress is not None:
        progress(Progress(finished, total, 0.0))
    if todo and workers == 0 and scheduler is None:
        for b in todo:
            land(solve_block(base, player, b, settings.seed))
    elif todo:
        run_dask(base, player, settings, todo, workers, scheduler, land)
    out = [rows[spot_key(s)] for s in spots]
    if store is not None:
        store.finish(out)
    return out


def run_dask(base, player, settings, todo, workers, scheduler, land) -> None:
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    try:
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout="10s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise _error("scheduler", f" {scheduler!r} cannot be reached: {exc}") from None
        else:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=50)
            client = Client(cluster)
        with client:
            futures = [client.submit(solve_block, base, player, b, settings.seed, True,
                                     pure=False) for b in todo]
            for future in as_completed(futures):
                land(future.result())
    finally:
        if cluster is not None:
            cluster.close()


def load_saved(directory: str | Path) -> tuple[Settings, list[dict]]:
    """A saved atlas (complete or not): its settings and finished spots."""
    d = Path(directory)
    try:
        meta = json.loads((d / "settings.json").read_text())
        settings = Settings(**{**meta["settings"], "region": tuple(meta["settings"]["region"])})
    except (OSError, ValueError, KeyError, TypeError):
        raise AtlasError(f"{str(d)!r} holds no atlas (no readable settings.json)") from None
    rows = [r for r in read_spots(d / "spots.jsonl").values()
            if all(isinstance(r.get(k), (int, float)) for k in ("x_m", "y_m", "p_goal"))]
    if not rows:
        raise AtlasError(f"the atlas in {str(d)!r} has no finished spot yet")
    return settings, sorted_rows(rows)
