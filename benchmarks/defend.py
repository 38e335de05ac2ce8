"""docs/defend.md's evidence: `freekick defend` on three situations (central 20 m,
angled 25 m, 30 m), each set up as the league sets it (physics/realism/league.py's
set_piece: the freeze frames' wall and the keeper's usual place) against the elite and
the league taker; and, with --reference, the default search against the finer one
(`--fine`) on the situations named.

    python benchmarks/defend.py [--takers elite,league] [--reference central,30m]
        [--out benchmarks/defend_results.json] [--occlusion 0]

Each run is the command line a coach runs (python -m app.cli defend ... --json),
on scenario files written to a temporary folder; the table printed is docs/defend.md's.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SITUATIONS = {  # name: the ball's spot (x out from the goal line, y across, m)
    "central 20 m": (20.0, 0.0),
    "angled 25 m": (23.5, 8.6),  # 25.0 m from the goal's centre, 20 degrees off
    "30 m": (30.0, 0.0),
}


def situation_file(folder: Path, name: str, spot: tuple[float, float],
                   occlusion_s: float | None = None) -> Path:
    import dataclasses

    from physics.realism.league import set_piece
    from physics.scenario import load
    from physics.setpiece import wall_players

    s = set_piece(load("default"), spot)
    s = s.replace(name=name.replace(" ", "-"), description=f"{name}, as the league sets it")
    if occlusion_s is not None:  # the same keeper, the wall's occlusion delay changed
        profile = dataclasses.replace(s.keeper.profile, occlusion_delay_s=occlusion_s,
                                      name=f"{s.keeper.profile.name}-occlusion-{occlusion_s:g}")
        s = s.replace(keeper=dataclasses.replace(s.keeper, profile=profile))
    path = folder / f"{s.name}.json"
    path.write_text(json.dumps(s.to_json(), indent=2))
    print(f"{name}: league set-up {s.wall.n_players if s.wall else 0}-man wall; the coaches' "
          f"rule {wall_players(spot)}", flush=True)
    return path


def defend(path: Path, taker: str, *extra: str) -> dict:
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "app.cli", "defend", "--scenario", str(path),
                          "--player", taker, "--json", *extra], capture_output=True, text=True,
                         check=False)
    if out.returncode:
        raise SystemExit(out.stderr)
    data = json.loads(out.stdout)
    data["wall_clock_s"] = time.perf_counter() - t0
    return data


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--takers", default="elite,league")
    ap.add_argument("--situations", default=",".join(SITUATIONS))
    ap.add_argument("--reference", default="", help="situations to search with --fine too")
    ap.add_argument("--out", default=None)
    ap.add_argument("--occlusion", type=float, default=None,
                    help="the keeper's occlusion delay, s (default: his profile's 0.08)")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in [n for n in args.situations.split(",") if n]:
            path = situation_file(Path(tmp), name, SITUATIONS[name], args.occlusion)
            for taker in args.takers.split(","):
                budgets = ["default"] + (["fine"] if name in args.reference.split(",")
                                         and taker == "elite" else [])
                for budget in budgets:
                    d = defend(path, taker, *(["--fine"] if budget == "fine" else []))
                    rows.append({"situation": name, "taker": taker, "budget": budget, **d})
                    r, own = d["recommended"], d["own"]
                    print(f"{name:13s} {taker:7s} {budget:7s} league set-up "
                          f"{100 * own['p_goal']:4.1f} %  recommended "
                          f"{100 * r['p_goal']:4.1f} % ({100 * r['ci95'][0]:.0f}-"
                          f"{100 * r['ci95'][1]:.0f})  {d['solves']} solves "
                          f"{d['seconds']:.0f} s: {d['sentence']}", flush=True)
                    print("    by wall size: " + "; ".join(
                        f"{a['players']}: {100 * a['p_goal']:.0f}" for a in d["by_wall_size"]),
                        flush=True)
    if args.out:
        Path(args.out).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
