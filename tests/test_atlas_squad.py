"""`freekick atlas --squad`: one resumable atlas per player and keeper, the squad's
summary by zone, a run killed with SIGKILL that resumes to the same tables, and bad
input in one line."""

import csv
import dataclasses
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from app.cli.main import main
from physics.coaching import atlas, squad_atlas
from physics.keeper import Keeper, load_profile
from physics.player import load_player
from physics.scenario import load

ROOT = Path(__file__).resolve().parents[1]
REGION = (20.0, 22.0, -1.0, 1.0)  # 2 rows of 2 spots: two blocks a pair


def row(x, y, p):
    return {"x_m": x, "y_m": y, "p_goal": p}


def result(name, keeper, rows):
    pair = squad_atlas.Pair(dataclasses.replace(load_player("academy"), name=name), keeper)
    s = atlas.Settings(name, pair.keeper_name, "default", REGION, 2.0, 0)
    return squad_atlas.PairResult(pair, s, Path("out") / pair.folder, rows)


def test_the_summary_gives_the_best_spots_and_the_mean_by_zone():
    # close-central (20 m, straight on), close-angled (18 m, 10 m across: 29 degrees),
    # far-central (30 m, 2 m across).
    rows = [row(20.0, 0.0, 0.30), row(20.0, 1.0, 0.10), row(18.0, -10.0, 0.05),
            row(30.0, 2.0, 0.20), row(18.0, 10.0, 0.30)]
    elite = Keeper(load_profile("elite"))
    out = squad_atlas.summary([result("Jamie", elite, rows)])
    assert len(out) == 1
    r = out[0]
    assert (r["player"], r["keeper"], r["spots"]) == ("Jamie", "elite", 5)
    assert r["mean_p_goal"] == pytest.approx(0.19)
    # Ties go to the spot nearer goal: (18, 10) before (20, 0), then the 20 % spot.
    assert [(r[f"best{k}_x_m"], r[f"best{k}_y_m"]) for k in (1, 2, 3)] == \
        [(18.0, 10.0), (20.0, 0.0), (30.0, 2.0)]
    assert r["p_goal_close_central"] == pytest.approx(0.20)
    assert r["p_goal_close_angled"] == pytest.approx(0.175)
    assert r["p_goal_far_central"] == pytest.approx(0.20)
    assert r["p_goal_mid_central"] is None and r["p_goal_far_angled"] is None
    table = list(csv.DictReader(io.StringIO(squad_atlas.summary_csv(out))))
    assert table[0]["p_goal_close_angled"] == "0.175" and table[0]["p_goal_mid_central"] == ""
    assert table[0]["folder"] == "Jamie__elite"
    png = squad_atlas.summary_png(out + squad_atlas.summary([result("Alex", None, rows[:2])]))
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    # Every zone has a coach's name, from the population model's bands.
    assert squad_atlas.ZONE_WORDS["close-central"] == ("under 21.5 m out", "central")
    assert squad_atlas.ZONE_WORDS["far-angled"] == ("27.5 m out or more", "angled")


def test_each_pair_has_a_folder_of_its_own():
    names = ["A B", "A_B", "a/b", "..", "x__y", "Zoë"]
    folders = [squad_atlas.folder_name(n, "elite") for n in names]
    assert len(set(folders)) == len(names)
    assert all("/" not in f and not f.startswith(".") for f in folders)
    assert squad_atlas.folder_name("academy", "none") == "academy__none"
    players = [load_player("academy"), load_player("youth")]
    keepers = [Keeper(load_profile("league")), None]
    pairs = squad_atlas.pairs(players, keepers)
    assert [(p.player.name, p.keeper_name) for p in pairs] == [
        ("academy", "league"), ("academy", "none"), ("youth", "league"), ("youth", "none")]
    with pytest.raises(squad_atlas.SquadError, match="named twice"):
        squad_atlas.pairs([players[0], players[0]], keepers)
    with pytest.raises(squad_atlas.SquadError, match="no player"):
        squad_atlas.pairs([], keepers)


def test_a_squad_folder_is_read_by_its_settings_not_its_folder_names(tmp_path):
    good = atlas.Settings("Jamie", "elite", "default", REGION, 2.0, 0)
    atlas.Store(tmp_path / "anything", good)
    for name, text in (("list", json.dumps({"key": "x", "settings": {
            **dataclasses.asdict(good), "player": ["Jamie"]}})),
                       ("torn", '{"key": "x", "sett'), ("empty", "")):
        (tmp_path / name).mkdir()
        (tmp_path / name / "settings.json").write_text(text)
    (tmp_path / "a-file").write_text("not a folder")
    found = squad_atlas.atlases(tmp_path)
    assert [(s.player, d.name) for s, d in found] == [("Jamie", "anything")]
    assert squad_atlas.find(tmp_path, "Jamie", "elite") == tmp_path / "anything"
    assert squad_atlas.find(tmp_path, "Jamie", "league") is None
    assert squad_atlas.atlases(tmp_path / "missing") == []


@pytest.mark.parametrize("args, words", [
    (["--squad", "nobody"], "--squad: no player profile named 'nobody'"),
    (["--squad", "academy", "--keepers", "nobody"], "--keepers: no keeper profile"),
    (["--squad", " , "], "--squad names nothing"),
    (["--squad", "academy", "--keepers", ","], "--keepers names nothing"),
    (["--squad"], "has no players"),  # the empty squad database of --data
    (["--squad", "academy,academy"], "'academy' is named twice"),
    (["--squad", "academy", "--keepers", "elite,elite"], "'elite' is named twice"),
    (["--squad", "academy", "--keeper", "elite", "--keepers", "league"], "not both"),
    (["--player", "academy", "--keepers", "elite"], "--keepers goes with --squad"),
    (["--squad", "academy", "--region", "30,20,-1,1"], "--region"),
])
def test_bad_squad_input_is_one_line_and_exit_2(tmp_path, capsys, args, words):
    code = main(["atlas", *args, "--workers", "0", "--data", str(tmp_path / "squad.db"),
                 "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and words in err[0], err
    assert not (tmp_path / "out").exists()  # nothing written
    assert not (tmp_path / "squad.db").exists()  # a read changes nothing on disk


def test_a_scheduler_that_cannot_be_reached_is_one_line_before_any_folder(tmp_path, capsys):
    code = main(["atlas", "--squad", "academy", "--scheduler", "tcp://127.0.0.1:9",
                 "--out", str(tmp_path / "out")])  # (Dask tries for its 10 s)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--scheduler 'tcp://127.0.0.1:9' cannot be " \
        "reached" in err[0], err
    assert not (tmp_path / "out").exists()


def test_named_keepers_stand_where_the_scenarios_keeper_stands():
    from app.cli.atlas import squad_keepers
    from app.cli.main import build_parser

    args = build_parser().parse_args(["atlas", "--squad", "academy", "--keepers",
                                      "league,elite,none"])
    base = load("default")
    league, elite, empty = squad_keepers(args, base)
    # One name, one keeper: the folder academy__league is the same atlas with or
    # without --keepers league.
    assert league == base.keeper and empty is None
    assert elite.profile == load_profile("elite")
    assert elite.depth_m == base.keeper.depth_m == 0.82 and elite.offset_m is None


def lines(path: Path) -> list[str]:
    return path.read_text().splitlines() if path.exists() else []


def test_a_killed_squad_run_resumes_to_the_same_tables(tmp_path):
    out = tmp_path / "night"
    argv = [sys.executable, "-m", "app.cli", "atlas", "--squad", "academy,youth",
            "--keepers", "league", "--region", ",".join(f"{v:g}" for v in REGION),
            "--spacing", "2", "--workers", "0", "--out", str(out)]
    first = out / "academy__league" / "spots.jsonl"
    proc = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, start_new_session=True)
    try:
        deadline = time.monotonic() + 180
        while len(lines(first)) < 2 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)  # the first block has landed
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read()
    kept = lines(first)
    # Killed mid-run: no summary, the second player's atlas not done.
    assert 2 <= len(kept) < 4 and not (out / "squad.csv").exists()
    assert not (out / "youth__league" / "atlas.csv").exists()
    again = subprocess.run([*argv, "--json"], cwd=ROOT, capture_output=True, text=True,
                           timeout=180)
    assert again.returncode == 0, again.stderr
    summary = json.loads(again.stdout)
    assert [(p["player"], p["keeper"]) for p in summary["pairs"]] == \
        [("academy", "league"), ("youth", "league")]
    # Only the missing spots were computed: what the killed run wrote is kept as it was.
    assert lines(first)[:len(kept)] == kept and len(lines(first)) == 4
    # The same tables as a run that was never stopped.
    base = load("default")
    keepers = [base.keeper]  # --keepers league: the scenario's own league keeper
    squad = squad_atlas.pairs([load_player("academy"), load_player("youth")], keepers)
    squad_atlas.run(base, squad, REGION, 2.0, 0, tmp_path / "ref")
    for name in ("academy__league/atlas.csv", "youth__league/atlas.csv", "squad.csv"):
        assert (out / name).read_text() == (tmp_path / "ref" / name).read_text(), name
    assert (out / "squad.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
