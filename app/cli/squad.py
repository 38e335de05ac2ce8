"""`freekick players`, `freekick history` and `freekick backup`: the squad
database from the command line (physics/club/), and the --data option that every
command using it takes."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from app.cli.common import UsageError, add_data_argument, open_db
from physics.club.faults import ClubError


def add_parser(sub) -> None:
    pl = sub.add_parser("players", help="the squad's own player profiles (list, add, remove)")
    add_data_argument(pl)
    pl.add_argument("--json", action="store_true", help="print one JSON object")
    pl_sub = pl.add_subparsers(dest="players_command")
    pl_list = pl_sub.add_parser("list", help="list the squad's profiles (the default)")
    pl_list.add_argument("--json", action="store_true", default=argparse.SUPPRESS,
                         help="print one JSON object")
    add_data_argument(pl_list, nested=True)
    add = pl_sub.add_parser("add", help="add a profile from a JSON file (docs/players.md)")
    add.add_argument("file", help="the profile's JSON file")
    add.add_argument("--replace", action="store_true", help="replace a profile of that name")
    rm = pl_sub.add_parser("remove", help="remove a profile")
    rm.add_argument("name")
    rm.add_argument("--with-history", action="store_true",
                    help="remove the player's saved sessions and solves too")
    for p in (add, rm):
        add_data_argument(p, nested=True)

    hist = sub.add_parser("history", help="a player's saved sessions and progress")
    hist.add_argument("--player", required=True, help="the player's name")
    hist.add_argument("--json", action="store_true", help="print one JSON object")
    add_data_argument(hist)

    bak = sub.add_parser("backup", help="copy the squad database (safe while the app runs)")
    bak.add_argument("out", metavar="OUT.db", help="a new file")
    bak.add_argument("--json", action="store_true", help="print one JSON object")
    add_data_argument(bak)
    pl.set_defaults(run=run_players)
    hist.set_defaults(run=run_history)
    bak.set_defaults(run=run_backup)


def run_players(args: argparse.Namespace) -> int:
    from physics.player import shipped_players

    command = getattr(args, "players_command", None) or "list"
    with open_db(args, "read" if command == "list" else "write") as db:
        try:
            if command == "list":
                rows = db.players()
                if getattr(args, "json", False):
                    print(json.dumps({"database": str(db.path), "players": [
                        {**p.to_json(), "sessions": len(db.sessions(p.name))} for p in rows]}))
                    return 0
                if not rows:
                    print(f"no players in the squad ({db.path}); add one with "
                          "`freekick players add FILE.json`")
                for p in rows:
                    n = len(db.sessions(p.name))
                    print(f"{p.name:32s} {p.min_speed_mps:.0f}-{p.max_speed_mps:.0f} m/s, "
                          f"spin {p.spin_rpm[0]:.0f}-{p.spin_rpm[1]:.0f} rpm; {n} session(s)")
            elif command == "add":
                profile = read_profile(Path(args.file))
                if profile.name in shipped_players():
                    raise UsageError(f"{args.file}: {profile.name!r} is a shipped profile's "
                                     "name; give the club's player another name")
                db.save_player(profile, replace=args.replace)
                print(f"added {profile.name!r} to the squad ({db.path})")
            elif command == "remove":
                try:
                    n = db.remove_player(args.name, with_history=args.with_history)
                except ClubError as exc:  # the library names the setting; this, the flag
                    raise ClubError(str(exc).replace("(with_history)",
                                                     "(add --with-history)")) from None
                print(f"removed {args.name!r}" + (f" and {n} session(s)" if n else ""))
        except ClubError as exc:
            raise UsageError(str(exc)) from None
    return 0


def read_profile(path: Path):
    from physics import schema
    from physics.player import PlayerError, from_dict

    try:
        if path.is_dir():
            raise UsageError(f"{str(path)!r} is a folder, not a profile")
        data = schema.read_json(path, "player profile", PlayerError)
        return from_dict(data, fallback_name=path.stem)
    except PlayerError as exc:
        raise UsageError(str(exc) if "player profile" in str(exc)
                         else f"{schema.short(str(path))}: {exc}") from None
    except OSError as exc:
        raise UsageError(f"cannot read {str(path)!r}: {exc.strerror or exc}") from None


def run_history(args: argparse.Namespace) -> int:
    from physics import schema
    from physics.club.history import progress
    from physics.coaching.export import measured_columns
    from physics.player import shipped_players

    with open_db(args, "read") as db:
        records = db.sessions(args.player)
        known = {p.name for p in db.players()} | set(db.session_players()) | set(
            shipped_players())  # a shipped profile with no session yet has an empty history
    if not records and args.player not in known:
        near = schema.suggest(args.player, sorted(known))
        raise UsageError(f"no player {args.player!r} in the squad or its sessions"
                         + (near if near.startswith(";") else ""))
    rows = progress(records)
    if args.json:
        print(json.dumps({"player": args.player, "sessions": [
            {**p.to_json(), "kicks": [{"line": k.line, "label": k.label, **k.terms.__dict__,
                                       **measured_columns(k)} for k in r.kicks]}
            for p, r in zip(rows, [r for r in records if r.kicks], strict=True)]}))
        return 0
    print(f"{args.player}: {len(rows)} session(s)")
    for p in rows:
        pg = "-" if p.p_goal is None else f"{p.p_goal * 100:.0f} %"
        print(f"{p.started[:16].replace('T', ' ')}  {p.n_kicks:4d} kicks  spread: speed "
              f"{p.speed_sd_kmh:5.1f} km/h, direction {p.direction_sd_deg:4.1f} deg, spin "
              f"{p.spin_sd_rpm:5.0f} rpm; P(goal) {pg:>5s}  {p.source} ({p.scenario})")
    return 0


def run_backup(args: argparse.Namespace) -> int:
    out = Path(args.out)
    with open_db(args, "read") as db:
        if out.resolve() == db.path.resolve():
            raise UsageError("OUT.db is the database itself; give a new file name")
        try:
            db.backup(out)
        except ClubError as exc:
            raise UsageError(str(exc)) from None
    if getattr(args, "json", False):
        print(json.dumps({"database": str(db.path), "backup": str(out),
                          "bytes": out.stat().st_size}))
    else:
        print(f"backed up {db.path} to {out}")
    return 0
