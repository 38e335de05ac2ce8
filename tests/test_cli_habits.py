"""Issue 21: the command line's habits. `--version`; --json wherever a command prints
a result (players, backup); argparse choices for the enumerated flags; one seed range;
--data wherever a squad player can be named (solve, robustness, atlas); warnings on
stderr; one error prefix; defaults in --help; unit-suffixed JSON keys beside the old."""

from __future__ import annotations

import dataclasses
import json

import pytest

from app.cli import main
from physics import __version__, limits
from physics.club.db import SquadDB
from physics.player import load_player

KICK = "25,-1,-0.12,0.16,60,0,0,1"


def cli(capsys, *args: str) -> tuple[int, str, str]:
    try:
        code = main(list(args))
    except SystemExit as exc:  # argparse's own exits (--version, --help, a bad flag)
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def one_line(code: int, err: str, *words: str) -> None:
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1, err
    for w in words:
        assert w in err, err


@pytest.fixture
def squad(tmp_path):
    """A squad database with Sam, a club player slower than any shipped profile."""
    path = tmp_path / "squad.db"
    sam = dataclasses.replace(load_player("academy"), name="Sam", max_speed_mps=20.0,
                              min_speed_mps=12.0)
    with SquadDB(path) as db:
        db.save_player(sam)
    return path


def test_version(capsys):
    code, out, _ = cli(capsys, "--version")
    assert code == 0 and out.strip() == f"freekick {__version__}"


def test_players_and_backup_print_json(capsys, squad, tmp_path):
    code, out, err = cli(capsys, "players", "--data", str(squad), "--json")
    assert code == 0, err
    data = json.loads(out)
    assert [p["name"] for p in data["players"]] == ["Sam"]
    assert data["players"][0]["limits"]["max_speed_mps"] == 20.0
    assert data["players"][0]["sessions"] == 0
    code, out, err = cli(capsys, "players", "list", "--data", str(squad), "--json")
    assert code == 0 and json.loads(out)["players"][0]["name"] == "Sam", err
    code, out, err = cli(capsys, "backup", str(tmp_path / "copy.db"), "--data", str(squad),
                         "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["backup"] == str(tmp_path / "copy.db") and data["bytes"] > 0
    with SquadDB(tmp_path / "copy.db", mode="read") as db:
        assert [p.name for p in db.players()] == ["Sam"]


def test_one_error_prefix(capsys, squad):
    code, _, err = cli(capsys, "backup", str(squad), "--data", str(squad))
    one_line(code, err, "freekick backup: error: OUT.db is the database itself")
    assert "backup: error: backup:" not in err


def test_enumerated_flags_have_choices(capsys):
    code, _, err = cli(capsys, "solve", "--method", "genetic")
    one_line(code, err, "invalid choice: 'genetic'", "'default', 'paper'")
    code, _, err = cli(capsys, "simulate", "--kick", KICK, "--integrator", "rk45")
    one_line(code, err, "invalid choice: 'rk45'", "'euler', 'rk4'")
    code, _, err = cli(capsys, "atlas", "--player", "academy", "--coords", "wyscout")
    one_line(code, err, "invalid choice: 'wyscout'", "'statsbomb'")


@pytest.mark.parametrize("command", [
    ["solve"], ["robustness", "--player", "elite", "--kick", KICK],
    ["session", "assets/sessions/example.csv"], ["atlas", "--player", "academy"],
    ["predict", "--shots", "assets/realism/shots_2004_2016.csv"]])
def test_one_seed_range(capsys, command):
    code, _, err = cli(capsys, *command, "--seed", str(limits.MAX_SEED + 1))
    one_line(code, err, f"must lie in 0-{limits.MAX_SEED}")


def test_a_squad_player_is_named_with_data(capsys, squad):
    code, _, err = cli(capsys, "solve", "--player", "Sam")  # not shipped, no --data
    one_line(code, err, "Sam")
    code, out, err = cli(capsys, "solve", "--player", "Sam", "--data", str(squad), "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["player"] == "Sam" and data["launch"]["speed_mps"] <= 20.0 + 1e-9
    code, out, err = cli(capsys, "robustness", "--player", "Sam", "--data", str(squad),
                         "--kick", KICK, "--n", "100", "--json")
    assert code == 0 and json.loads(out)["player"] == "Sam", err


def test_session_warnings_go_to_stderr(capsys, tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg\n"
                    "26,15,-3,700,95\nfast,15,-3,700,95\n")
    code, out, err = cli(capsys, "session", str(path))
    assert code == 0, err
    assert "line 3: skipped" in err and "line 3" not in out
    assert "session      1 kicks" in out


def test_help_shows_the_defaults(capsys):
    code, out, _ = cli(capsys, "solve", "--help")
    assert code == 0
    flat = " ".join(out.split())
    assert "the solver's seed (default: 0)" in flat
    assert "(default: needle)" in flat and "(default: default)" in flat
    code, out, _ = cli(capsys, "serve", "--help")
    assert "(default: 8080)" in " ".join(out.split())


def test_simulate_json_names_each_value_once_with_its_unit(capsys):
    code, out, err = cli(capsys, "simulate", "--kick", KICK, "--json", "--trajectory")
    assert code == 0, err
    data = json.loads(out)
    assert "t_s" in data and "end_m" in data and "t" not in data and "end" not in data
    assert set(data["trajectory"]) == {"t_s", "x_m", "y_m", "z_m"}
