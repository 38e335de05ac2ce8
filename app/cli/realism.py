"""`freekick predict` and `freekick calibrate`: the population model against a
club's event data (physics/realism/)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from app.cli.common import UsageError, int_in
from physics import limits
from physics.pitch import COORDS, column_names, from_metres

MAX_COPIES = 2000


def add_parser(sub) -> None:
    pre = sub.add_parser(
        "predict", help="each shot's chance of a goal, save, block, miss or woodwork")
    pre.add_argument("--shots", required=True, metavar="FILE.csv",
                     help="shots with at least the columns id, lateral_m, distance_m "
                          "(docs/realism.md)")
    pre.add_argument("--player", metavar="NAME|FILE",
                     help="a player profile (shipped name or JSON path, e.g. one written by "
                          "freekick calibrate); default: the league taker")
    pre.add_argument("--copies", type=int_in(50, MAX_COPIES), default=None,
                     help="Monte Carlo copies per candidate kick and grid spot for --player "
                          "(default 300)")
    pre.add_argument("--seed", type=int_in(0, limits.MAX_SEED), default=0)
    pre.add_argument("--coords", choices=COORDS, default="metres",
                     help="each shot's spot also in these pitch coordinates (uefa, statsbomb, "
                          "opta; docs/formats.md); metres: lateral_m and distance_m alone")
    pre.add_argument("--json", action="store_true", help="print one JSON object")
    pre.set_defaults(run=run_predict)

    cal = sub.add_parser(
        "calibrate", help="fit one taker's scatter and choice from his shots' outcomes")
    cal.add_argument("--shots", required=True, metavar="FILE.csv",
                     help="his shots: id, lateral_m, distance_m, outcome (docs/realism.md)")
    cal.add_argument("--out", required=True, metavar="PLAYER.json",
                     help="where to write his player profile")
    cal.add_argument("--name", help="the profile's name (default: the file's stem)")
    cal.add_argument("--copies", type=int_in(50, MAX_COPIES), default=200,
                     help="Monte Carlo copies per candidate kick and grid spot (default 200)")
    cal.add_argument("--seed", type=int_in(0, limits.MAX_SEED), default=0)
    cal.add_argument("--json", action="store_true", help="print one JSON object")
    cal.set_defaults(run=run_calibrate)


def _read_shots(path: str, need_outcome: bool):
    """The shots of a file, read with a bound (physics/files.py: /dev/zero or a pipe
    cannot fill the memory) and parsed by the realism reader."""
    from physics.files import FileRefused, read_text_limited
    from physics.realism.data import MAX_BYTES, ShotsError, parse

    try:
        text = read_text_limited(Path(path), MAX_BYTES, "shots file")
        shots, skipped = parse(text, need_outcome=need_outcome, source=path)
    except (FileRefused, ShotsError) as e:
        raise UsageError(str(e)) from None
    for line in skipped:
        print(f"{path}: {line}", file=sys.stderr)
    if len(shots) == 0:
        raise UsageError(f"{path} has no usable shot ({len(skipped)} row(s) skipped)")
    return shots


def _player(name: str | None):
    if name is None:
        return None
    from physics.player import load_player

    return load_player(name)


def run_predict(args: argparse.Namespace) -> int:
    import numpy as np

    from physics.realism import league
    from physics.realism import population as P
    from physics.realism.data import CLASSES

    shots = _read_shots(args.shots, need_outcome=False)
    profile = _player(args.player)
    t0 = time.perf_counter()
    try:
        fit = league.load_fit()
    except league.LeagueError as e:
        raise UsageError(str(e)) from None
    g = fit["grid"]
    if profile is None or profile.name == league.LEAGUE and args.copies is None:
        spot = league.league_spot_probs(fit)
        who = "league"
    else:
        spot = league.player_table(profile, n=args.copies or league.PREDICT_COPIES,
                                   seed=args.seed, fit=fit)
        who = profile.name
    shape = P.Grid(tuple(g["distances_m"]), tuple(g["across_m"]), [], np.zeros((0, 4, 8)))
    w, idx = P.interpolation(shape, shots.distance_m, shots.lateral_m)
    p = np.einsum("nk,nkc->nc", w, spot[idx])
    p = p / p.sum(axis=1, keepdims=True)
    rows = [{"id": sid, "lateral_m": float(shots.lateral_m[i]),
             "distance_m": float(shots.distance_m[i]),
             **{f"p_{c}": round(float(p[i, k]), 6) for k, c in enumerate(CLASSES)}}
            for i, sid in enumerate(shots.ids)]
    # Rounding must not break "sums to 1": the last term takes the remainder.
    for r in rows:
        r["p_woodwork"] = round(1.0 - sum(r[f"p_{c}"] for c in CLASSES[:-1]), 6)
    spot_names = column_names(args.coords)
    if args.coords != "metres":  # the shots' frame is the model's: lateral_m is its y
        a, b = from_metres(shots.distance_m, shots.lateral_m, args.coords)
        for r, u, v in zip(rows, a, b, strict=True):
            r[spot_names[0]], r[spot_names[1]] = round(float(u), 3), round(float(v), 3)
    out = {"player": who, "keeper": "league", "wall": "league", "shots": rows,
           "seconds": round(time.perf_counter() - t0, 3)}
    if args.json:
        print(json.dumps(out))
    else:
        spot = args.coords != "metres"
        print(f"{'id':>10} " + (f"{spot_names[0]:>12} {spot_names[1]:>12} " if spot else "")
              + f"{'goal':>6} {'saved':>6} {'blocked':>8} {'off':>6} {'post':>6}")
        for r in rows:
            where = f"{r[spot_names[0]]:12.2f} {r[spot_names[1]]:12.2f} " if spot else ""
            print(f"{str(r['id'])[:10]:>10} {where}{100 * r['p_goal']:5.1f}% "
                  f"{100 * r['p_saved']:5.1f}%"
                  f" {100 * r['p_blocked']:7.1f}% {100 * r['p_off_target']:5.1f}%"
                  f" {100 * r['p_woodwork']:5.1f}%")
        print(f"{len(rows)} shots, {who} taker against a league keeper and wall; "
              f"expected goals {p[:, 0].sum():.1f}")
    return 0


def _output(text: str) -> Path:
    """--out, checked before the fit: a new file or a regular one to replace, never
    a folder, a device, a pipe or a socket (physics/files.py)."""
    from physics.files import FileRefused, check_output

    out = Path(text)
    if out.is_dir():
        raise UsageError(f"--out {out} is a folder; give a file name such as {out}/player.json")
    try:
        return check_output(out)
    except FileRefused as e:
        raise UsageError(f"--out {e}") from None


def run_calibrate(args: argparse.Namespace) -> int:
    from physics.files import FileRefused, write_atomic
    from physics.realism import calibrate

    out = _output(args.out)  # before the shots are read: a wrong flag is said first
    shots = _read_shots(args.shots, need_outcome=True)
    if len(shots) < calibrate.MIN_SHOTS:
        raise UsageError(f"{args.shots} has {len(shots)} usable shot(s); a taker's fit needs "
                         f"at least {calibrate.MIN_SHOTS}")
    name = args.name or out.stem
    t0 = time.perf_counter()
    result = calibrate.calibrate(shots, name, n=args.copies, seed=args.seed,
                                 progress=lambda a, b: print(f"  scale {a}/{b}",
                                                             file=sys.stderr))
    text = json.dumps(result.profile.to_json(), indent=2) + "\n"
    try:
        write_atomic(out, text)
    except FileRefused as e:  # made a pipe or a device while the fit ran
        raise UsageError(f"--out {e}") from None
    except OSError as e:
        raise UsageError(f"cannot write {out}: {e.strerror or e}") from None
    summary = {**result.summary(), "out": str(out), "seconds": round(time.perf_counter() - t0, 1)}
    if args.json:
        print(json.dumps(summary))
    else:
        ci = summary["scale_ci95"]
        spread = summary["choice_spread"]
        print(f"{name}: {len(shots)} shots, {summary['goals']} goals; scatter "
              f"{summary['scale']:.2f} x the base spread (95 % {ci[0]:.2f}-{ci[1]:.2f}), "
              f"{summary['vs_league']}; "
              f"choice spread {spread}")
        print(f"wrote {out}")
    return 0
