"""The free-kick atlas: the grid, determinism on two Dask workers, resuming, the
outputs, and bad input."""

import json
import subprocess
import sys

import pytest

from physics.coaching import atlas
from physics.player import load_player
from physics.scenario import load

BASE = load("default")
PLAYER = load_player("academy")


def settings(region, spacing=2.0, seed=0):
    return atlas.Settings("academy", "elite", "default", region, spacing, seed)


def strip(rows):
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


def test_the_grid_leaves_out_the_penalty_area_and_keeps_rows_together():
    spots = atlas.grid((15.0, 18.0, -22.0, 22.0), 1.0)
    assert all(not (x <= 16.5 and abs(y) <= 20.16) for x, y in spots)
    assert (15.0, -22.0) in spots and (17.0, 0.0) in spots and (16.0, 0.0) not in spots
    for block in atlas.blocks(spots):
        assert len({x for x, _ in block}) == 1 and len(block) <= atlas.BLOCK


def test_a_row_splits_into_near_equal_blocks_each_with_one_cold_start():
    """13 spots of a row are 7 and 6 (not 12 and a lone cold start), in order."""
    row = [(20.0, float(y)) for y in range(-6, 7)]
    parts = atlas.blocks(row, size=12)
    assert [len(b) for b in parts] == [7, 6]
    assert [s for b in parts for s in b] == row
    assert [len(b) for b in atlas.blocks(row[:12], size=12)] == [12]


def test_a_warm_start_that_scores_far_less_than_its_neighbour_is_searched_cold_too():
    """Started from a kick into the wall, with the neighbour at 15 %: the spot is
    searched cold as well, and the race keeps the kick that scores."""
    import numpy as np

    into_wall = np.array([25.0, 8.0, 0.0, 100.0, 180.0, 0.0])  # low and straight
    row, _ = atlas.solve_spot(BASE, PLAYER, (22.0, -4.0), 0, into_wall, expect_p=0.15)
    assert row["warm"] and row["repaired"]
    assert row["p_goal"] > 0.05
    unrepaired, _ = atlas.solve_spot(BASE, PLAYER, (22.0, -4.0), 0, into_wall, expect_p=None)
    assert not unrepaired["repaired"]
    assert row["p_goal"] >= unrepaired["p_goal"]


def test_two_dask_workers_give_the_serial_atlas():
    s = settings((20.0, 24.0, -2.0, 2.0))  # 3 x 3 spots
    serial = atlas.run(BASE, PLAYER, s, None, workers=0)
    parallel = atlas.run(BASE, PLAYER, s, None, workers=2)
    assert len(serial) == 9
    assert strip(serial) == strip(parallel)
    # The kick moves away from the keeper: no spot aims at where he starts.
    from physics import keeper as K
    from physics.realism.league import set_piece

    for r in serial:
        spot = set_piece(BASE, (r["x_m"], r["y_m"]))
        assert abs(r["cross_y_m"] - K.start_y(spot, spot.keeper)) > 1.0
        # A real chance (the league set piece's six-man wall and the fitted keeper:
        # 10-25 % for the elite from here, docs/realism.md), not a kick into his arms.
        assert r["p_goal"] > 0.05


def test_a_stopped_atlas_computes_only_the_missing_spots(tmp_path):
    s = settings((20.0, 22.0, -2.0, 2.0))
    store = atlas.Store(tmp_path, s)
    first = atlas.run(BASE, PLAYER, s, store)
    assert json.loads((tmp_path / "settings.json").read_text())["complete"]
    lines = (tmp_path / "spots.jsonl").read_text().splitlines()
    # Killed mid-write: two spots lost and a torn last line.
    (tmp_path / "spots.jsonl").write_text("\n".join(lines[:4]) + "\n" + lines[4][:30])
    (tmp_path / "atlas.csv").unlink()
    seen = []
    again = atlas.run(BASE, PLAYER, s, atlas.Store(tmp_path, s), progress=seen.append)
    assert seen[0].done == 4 and seen[-1].done == 6
    assert strip(again) == strip(first)
    csv = (tmp_path / "atlas.csv").read_text().splitlines()
    assert len(csv) == 7 and csv[0].startswith("x_m,y_m,p_goal")
    png = (tmp_path / "atlas.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_an_atlas_directory_with_other_settings_is_refused(tmp_path):
    atlas.Store(tmp_path, settings((20.0, 22.0, -2.0, 2.0)))
    with pytest.raises(atlas.AtlasError, match="other settings"):
        atlas.Store(tmp_path, settings((20.0, 22.0, -2.0, 2.0), seed=1))


def cli(*args):
    return subprocess.run([sys.executable, "-m", "app.cli", "atlas", *args],
                          capture_output=True, text=True, timeout=300)


def test_cli_atlas_writes_the_table_and_the_heat_map(tmp_path):
    out = cli("--player", "youth", "--region", "25,27,-1,1", "--spacing", "2", "--workers",
              "0", "--out", str(tmp_path / "a"), "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["spots"] == 4 and data["keeper"] == "league"
    assert (tmp_path / "a" / "atlas.png").exists()


@pytest.mark.parametrize("args, words", [
    (["--region", "30,20,-5,5"], "empty or inverted"),
    (["--region", "20,30,5,5"], "empty or inverted"),
    (["--spacing", "0"], "--spacing"),
    (["--spacing", "0.05"], "--spacing"),
    (["--region", "5,16,-10,10"], "no spot outside the penalty area"),
    (["--region", "20,30,-50,50"], "attacking half"),
    (["--region", "20,30,-5"], "four numbers"),
    (["--scheduler", "tcp://127.0.0.1:9"], "cannot be reached"),
    (["--workers", "-1"], "--workers"),
])
def test_bad_atlas_input_is_one_line(tmp_path, args, words):
    out = cli("--player", "academy", "--out", str(tmp_path / "x"), *args)
    assert out.returncode == 2, out.stdout + out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], out.stderr
    assert not (tmp_path / "x" / "atlas.csv").exists()
