"""The opening kick: the default situation's solved kick, drawn the moment the app
starts, before numba has compiled a kernel (issue 29).

A record holds a solved kick's flight (every sample the scene and the card need)
and its chance of scoring for the default taker, so that drawing it needs no
kernel. It is keyed by `situation_key`, a hash of everything the flight and the
chance depend on that a file says (the scenario as loaded, with its ball, keeper
and wall, the solver's settings and the taker's profile): a record whose key is
not the situation's is never drawn.

Two places hold records:

- shipped: `assets/opening/<scenario>.json`, written by `python benchmarks/ship_kick.py`
  and checked by tests/test_opening.py (which fails when the default scenario, or the
  physics that flies it, no longer gives the shipped kick);
- the cache of the last run: `$FREEKICK_CACHE` (else `$XDG_CACHE_HOME/freekick`, else
  `~/.cache/freekick`), `opening-<key>.json`, written by the app after it has solved
  the opening situation itself.

The app tries the shipped record, then the cache, then solves. Once its kernels are
ready it flies the drawn kick again (`Worker.do_opening`); a kick that no longer
flies the same way is replaced by a fresh solve.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from physics.chance import Ellipse, Robustness
from physics.files import ASSETS_DIR
from physics.flight import Flight
from physics.kick import Kick
from physics.scenario import Scenario

FORMAT = 1
OPENING_DIR = ASSETS_DIR / "opening"
CACHE_ENV = "FREEKICK_CACHE"
# The opening solve: what build_app's first solve uses (the worker's defaults).
METHOD = "default"
SEED = 0
DEFAULT_TAKER = "league"  # the profile P(goal) is shown for while no player is picked
COPIES = 2000  # app/gui/worker.py's ROBUSTNESS_COPIES (checked by tests/test_opening.py)
SAME_END_M = 1e-3  # a re-flown kick ending within 1 mm of the record's is the same kick


class OpeningError(ValueError):
    """A record that cannot be read (a torn file, another format)."""


def canonical(obj: Any) -> Any:
    """obj as plain JSON values, the same for equal content: dataclasses by field,
    tuples and arrays as lists, floats by their exact repr (json's)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: canonical(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): canonical(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [canonical(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return canonical(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return repr(obj)
    return obj


def situation_key(s: Scenario, taker, generations: int | None = None) -> str:
    """sha256 of the situation's content: the scenario as loaded (ball type, keeper
    profile, wall and air in full, not their names), the opening solve's settings and
    the default taker's profile. The scenario's `name` is left out: the same content
    under another name is the same situation."""
    content = {
        "format": FORMAT,
        "scenario": {k: v for k, v in canonical(s).items() if k != "name"},
        "solve": {"method": METHOD, "seed": SEED,
                  "generations": s.ga.generations if generations is None else generations},
        "taker": canonical(taker),
        "copies": COPIES,
    }
    text = json.dumps(content, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class Opening:
    """A solved kick as drawn on the first screen, with where it came from."""

    key: str
    flight: Flight
    robustness: Robustness | None
    seconds: float  # how long the solve took when it was made
    evaluations: int
    generations: int
    source: str  # "shipped" or "cache"

    def to_json(self) -> dict:
        f = self.flight
        r = self.robustness
        flight = {
            "kick": [float(g) for g in f.kick.genes()], "outcome": f.outcome,
            "t_s": f.t_s, "end_m": f.end_m.tolist(), "cost": f.cost, "miss_m": f.miss_m,
            "force_evaluations": f.force_evaluations, "times_s": f.times_s.tolist(),
            "positions_m": f.positions_m.tolist(),
            "velocities_mps": f.velocities_mps.tolist(),
            "spins_rad_s": f.spins_rad_s.tolist(),
            "bounce": None if f.bounce is None else {
                k: np.asarray(v).tolist() for k, v in f.bounce.items()},
        }
        chance = None
        if r is not None:
            chance = {**r.to_json(),
                      # 0.1 mm is far finer than the dots drawn from them
                      "crossings_m": np.round(r.crossings_m, 4).tolist(),
                      "crossing_categories": r.crossing_categories.tolist()}
        return {"format": FORMAT, "key": self.key, "seconds": self.seconds,
                "evaluations": self.evaluations, "generations": self.generations,
                "flight": flight, "robustness": chance}

    @staticmethod
    def from_json(data: Any, source: str) -> Opening:
        try:
            if data.get("format") != FORMAT:
                raise OpeningError(f"format {data.get('format')!r}, not {FORMAT}")
            f = data["flight"]
            bounce = f.get("bounce")
            flight = Flight(
                kick=Kick.from_genes(f["kick"]), outcome=str(f["outcome"]),
                t_s=float(f["t_s"]), end_m=np.asarray(f["end_m"], dtype=np.float64),
                cost=float(f["cost"]), miss_m=float(f["miss_m"]),
                force_evaluations=int(f["force_evaluations"]),
                times_s=np.asarray(f["times_s"], dtype=np.float64),
                positions_m=np.asarray(f["positions_m"], dtype=np.float64).reshape(-1, 3),
                velocities_mps=np.asarray(f["velocities_mps"], dtype=np.float64).reshape(-1, 3),
                spins_rad_s=np.asarray(f["spins_rad_s"], dtype=np.float64).reshape(-1, 3),
                bounce=None if bounce is None else {
                    k: np.asarray(v) for k, v in bounce.items()})
            n = len(flight.times_s)
            if n < 2 or any(len(a) != n for a in (flight.positions_m, flight.velocities_mps,
                                                   flight.spins_rad_s)):
                raise OpeningError("the flight's samples do not line up")
            r = data.get("robustness")
            chance = None
            if r is not None:
                e = r.get("ellipse")
                chance = Robustness(
                    kick=Kick.from_genes(r["kick"]), n=int(r["n"]), seed=int(r["seed"]),
                    p_goal=float(r["p_goal"]), ci95=(float(r["ci95"][0]), float(r["ci95"][1])),
                    shares={str(k): float(v) for k, v in r["shares"].items()},
                    crossings_m=np.asarray(r["crossings_m"], dtype=np.float64).reshape(-1, 2),
                    crossing_categories=np.asarray(r["crossing_categories"], dtype=np.int64),
                    ellipse=None if e is None else Ellipse(
                        tuple(e["center_m"]), tuple(e["semi_axes_m"]), float(e["angle_deg"])),
                    keeper=r.get("keeper"), estimator=str(r.get("estimator", "plain")))
            return Opening(key=str(data["key"]), flight=flight, robustness=chance,
                           seconds=float(data["seconds"]), evaluations=int(data["evaluations"]),
                           generations=int(data["generations"]), source=source)
        except OpeningError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
            raise OpeningError(f"not an opening record ({type(exc).__name__}: {exc})") from None


def cache_dir(environ: dict | None = None) -> Path:
    env = os.environ if environ is None else environ
    if env.get(CACHE_ENV):
        return Path(env[CACHE_ENV])
    base = env.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "freekick"


def shipped_path(scenario_name: str) -> Path:
    """Where a shipped scenario's record is (its name, not a path: a path's record is
    found by its key)."""
    name = scenario_name if scenario_name.isidentifier() else "_"
    return OPENING_DIR / f"{name}.json"


def cache_path(key: str, environ: dict | None = None) -> Path:
    return cache_dir(environ) / f"opening-{key}.json"


def read(path: Path, source: str) -> Opening:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise OpeningError(f"{path}: {exc}") from None
    return Opening.from_json(data, source)


def find(s: Scenario, scenario_name: str, taker, generations: int | None = None,
         environ: dict | None = None) -> Opening | None:
    """The record to draw for this situation: the shipped one when its key is this
    situation's, else the last run's cache, else None (the app solves). A record of
    another situation (a changed scenario file) or a torn one is never drawn."""
    key = situation_key(s, taker, generations)
    # The scenario's own shipped record first; any other shipped one whose key is this
    # situation's (the default scenario given by its path) will do as well.
    named = shipped_path(scenario_name)
    others = sorted(p for p in OPENING_DIR.glob("*.json") if p != named)
    for path, source in ((named, "shipped"), *((p, "shipped") for p in others),
                         (cache_path(key, environ), "cache")):
        if not path.is_file():
            continue
        try:
            opening = read(path, source)
        except OpeningError:
            continue
        if opening.key == key:
            return opening
    return None


def write(path: Path, opening: Opening) -> None:
    """Atomically (a torn cache file would only be skipped, but a reader should not
    even see one)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".opening-", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(opening.to_json(), f, separators=(",", ":"))
        os.chmod(tmp, 0o644)  # mkstemp's 0600 would keep a shipped file from its readers
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_cache(opening: Opening, environ: dict | None = None) -> Path | None:
    """The last run's record; None when the cache cannot be written (a read-only
    home: the next start solves again, nothing worse)."""
    path = cache_path(opening.key, environ)
    try:
        write(path, opening)
    except OSError:
        return None
    return path


def solve_opening(s: Scenario, taker, key: str, source: str = "shipped") -> Opening:
    """Solve the situation as the app's first solve does and measure the taker's
    chance (the kernels run here: for benchmarks/ship_kick.py and the tests)."""
    from physics.chance import evaluate
    from physics.solvers import budget_for, solve

    result = solve(s, METHOD, seed=SEED, budget=budget_for(s, METHOD, s.ga.generations,
                                                           seconds=300.0))
    r = evaluate(s, result.flight.kick, taker.scatter, n=COPIES, seed=SEED)
    return Opening(key=key, flight=result.flight, robustness=r, seconds=result.seconds,
                   evaluations=result.evaluations, generations=result.generations,
                   source=source)


def same_flight(a: Flight, b: Flight) -> bool:
    """Whether a re-flown kick is the drawn one (same outcome, end within 1 mm)."""
    return a.outcome == b.outcome and float(np.max(np.abs(a.end_m - b.end_m))) <= SAME_END_M
