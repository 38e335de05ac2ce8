"""The app's Atlas layer in-process: computed by the worker block by block, drawn on
the grass, stopped, loaded from a saved atlas, and a tap that moves the ball."""

from types import SimpleNamespace

import numpy as np
import pytest
import viser
from viser_clients import wait_for as shared_wait_for

from app.gui.main import build_app
from app.gui.panels.atlas import spot_at
from physics.coaching import atlas
from physics.player import load_player


def wait_for(predicate, timeout=120.0, what="condition"):
    """tests/viser_clients.py's wait_for with this file's timeout and poll step."""
    shared_wait_for(predicate, timeout, what, step=0.02)


@pytest.fixture(scope="module")
def app():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    a = build_app(server, "default")
    a.worker.ready.wait(120)
    yield a
    a.stop()
    server.stop()


def test_the_atlas_needs_a_player(app):
    seen = []
    app.atlas_panel.notify_client = lambda client, title, body: seen.append(title)
    app.state.player = None
    app.atlas_panel.on_compute(SimpleNamespace(client=None))
    assert seen == ["Pick a player"] and app.state.atlas is None


def test_computed_drawn_and_tapped(app):
    app.state.player = load_player("academy")
    app.atlas_panel.start((20.0, 23.0, -3.0, 3.0), 3.0)  # 2 x 3 spots
    wait_for(lambda: app.state.atlas is not None and not app.state.atlas.todo
             and len(app.state.atlas.rows) == 6, what="the atlas")
    # The worker draws the layer just after it adds a block's rows: wait for the drawing
    # of the last block, not the first block's layer.
    wait_for(lambda: app.scene.atlas.visible and "done" in app.atlas_panel.note.content
             and app.scene.atlas.render_width == pytest.approx(6.0), what="the layer")
    # The map lies on the grass over the spots: 2 rows (x 20, 23) by 3 (y -3, 0, 3), 3 m each.
    assert app.scene.atlas.render_width == pytest.approx(6.0)
    assert app.scene.atlas.render_height == pytest.approx(9.0)
    assert np.allclose(app.scene.atlas.position, (21.5, 0.0, 0.008))
    img = np.asarray(app.scene.atlas.image)
    assert img.shape == (24, 16, 4) and (img[..., 3] > 0).sum() == 6 * 49
    assert "done" in app.atlas_panel.note.content
    # A tap from a camera above the spot (23, 3) looking down.
    row = spot_at(app.state.atlas.rows, 3.0, (23.0, 3.0, 30.0), (0.0, 0.0, -1.0))
    assert (row["x_m"], row["y_m"]) == (23.0, 3.0)
    assert spot_at(app.state.atlas.rows, 3.0, (0, 0, 30.0), (0.0, 0.0, 1.0)) is None
    assert spot_at(app.state.atlas.rows, 3.0, (float("nan"), 0, 1), (0, 0, -1)) is None
    app.atlas_panel.on_tap(SimpleNamespace(ray_origin=(23.0, 3.0, 30.0),
                                           ray_direction=(0.0, 0.0, -1.0)))
    wait_for(lambda: app.state.scenario.ball_position_m[:2] == (23.0, 3.0), what="the move")
    # The worker stores the kick, then draws the card and moves the sliders: wait for
    # what the coach sees, not for the state behind it.
    wait_for(lambda: "From the atlas" in app.panels.result.content, what="the kick's card")
    wait_for(lambda: app.controls.c.ball_x.value == 23.0, what="the sliders to follow")


def test_stop_and_load_a_saved_atlas(app, tmp_path, monkeypatch):
    app.state.player = load_player("youth")
    app.atlas_panel.start((20.0, 29.0, -3.0, 3.0), 3.0)
    app.atlas_panel.on_stop(SimpleNamespace(client=None))
    assert app.state.atlas.cancelled and not app.state.atlas.todo
    assert not app.atlas_panel.compute.disabled
    # A saved atlas, loaded by a folder name under the app's folder.
    s = atlas.Settings("youth", "elite", "default", (25.0, 27.0, -1.0, 1.0), 2.0, 0)
    atlas.run(app.state.scenario, load_player("youth"), s, atlas.Store(tmp_path / "a", s))
    monkeypatch.chdir(tmp_path)
    seen = []
    app.atlas_panel.notify_client = lambda client, title, body: seen.append(body)
    app.atlas_panel.path.value = "a"
    app.atlas_panel.on_load(SimpleNamespace(client=None))
    wait_for(lambda: len(app.state.atlas.rows) == 4 and app.scene.atlas.visible
             and (np.asarray(app.scene.atlas.image)[..., 3] > 0).sum() == 4 * 49,
             what="the saved atlas")
    for bad in ("../../etc", "", "x" * 400, "nothing-here"):
        app.atlas_panel.path.value = bad
        app.atlas_panel.on_load(SimpleNamespace(client=None))
    assert len(seen) == 4 and "under the one the app was started in" in seen[0]
    # Hidden, the layer lets go of its points.
    app.atlas_panel.show.value = False
    wait_for(lambda: not app.scene.atlas.visible, what="hidden")


def test_a_chosen_players_atlas_from_a_squad_folder(app, tmp_path, monkeypatch):
    from physics.coaching import squad_atlas
    from physics.keeper import Keeper, load_profile

    panel = app.atlas_panel
    panel.show.value = True  # (the test before hid the layer)
    base = app.state.scenario
    assert base.keeper.profile.name == "league"
    # A squad's night: youth against the elite keeper (computed), and academy against
    # no keeper (his folder holds youth's rows: the panel only reads them).
    region = (25.0, 27.0, -1.0, 1.0)
    youth = squad_atlas.run(base, [squad_atlas.Pair(load_player("youth"),
                                                    Keeper(load_profile("elite")))],
                            region, 2.0, 0, tmp_path / "night")[0]
    other = atlas.Settings("academy", "none", base.name, region, 2.0, 0)
    atlas.Store(tmp_path / "night" / "academy__none", other).finish(youth.rows)
    monkeypatch.chdir(tmp_path)
    seen = []
    panel.notify_client = lambda client, title, body: seen.append((title, body))
    panel.path.value = "night"
    # Chosen in the panel, not in Ball & scenario: the picked player stays as he was.
    app.state.player = load_player("elite")
    panel.who.value = "youth"
    panel.against.value = "elite"
    panel.on_load(SimpleNamespace(client=None))
    wait_for(lambda: app.state.atlas.settings.player == "youth" and "done" in panel.note.content
             and (np.asarray(app.scene.atlas.image)[..., 3] > 0).sum() == 4 * 49,
             what="youth's atlas")
    assert seen == [] and app.state.atlas.settings.keeper == "elite"
    assert app.state.player.name == "elite"
    note = panel.note.content
    assert "**youth** against the elite keeper: 4 of 4 spots (done)" in note
    assert "Mean by zone: 21.5-27.5 m out: central " in note and " %" in note
    # The squad folder's players are offered, and a keeper he has no atlas against is
    # answered with the ones he has.
    assert {"youth", "academy"} <= set(panel.who.options)
    panel.against.value = "league"
    panel.on_load(SimpleNamespace(client=None))
    assert seen[-1][0] == "No such atlas in the squad folder"
    assert "youth against the elite keeper: pick that keeper in Against" in seen[-1][1]
    panel.who.value = "academy"
    panel.against.value = "no keeper (an empty goal)"
    panel.on_load(SimpleNamespace(client=None))
    wait_for(lambda: app.state.atlas.settings.player == "academy", what="academy's atlas")
    assert app.state.atlas.settings.keeper == "none" and app.state.atlas.base.keeper is None
    # Values no screen offers are refused on the server, whatever the browser sent.
    for field, bad, title in ((panel.who, "nobody", "No such player"),
                              (panel.who, 3, "No such player"),
                              (panel.against, "../elite", "No such keeper")):
        good = field.value
        field.value = bad
        panel.on_load(SimpleNamespace(client=None))
        assert seen[-1][0] == title, seen[-1]
        field.value = good
    # A tap flies the kick against the atlas's keeper: youth's atlas is the elite's.
    panel.who.value = "youth"
    panel.against.value = "elite"
    panel.on_load(SimpleNamespace(client=None))
    wait_for(lambda: app.state.atlas.settings.player == "youth", what="youth's atlas again")
    panel.tap_limit = type(panel.tap_limit)(per_second=100.0, burst=100)
    before = app.panels.robustness.content
    panel.on_tap(SimpleNamespace(ray_origin=(27.0, 1.0, 30.0), ray_direction=(0.0, 0.0, -1.0)))
    wait_for(lambda: app.state.scenario.ball_position_m[:2] == (27.0, 1.0)
             and app.state.scenario.keeper.profile.name == "elite", what="the elite keeper")
    # The kick's chance from there is measured last: the tap's work is done.
    wait_for(lambda: app.panels.robustness.content != before, what="the tapped kick's chance")
    # Computed for the chosen player against the chosen keeper (stopped at once).
    panel.who.value = "academy"
    panel.against.value = "youth"
    panel.on_compute(SimpleNamespace(client=None))
    job = app.state.atlas
    assert (job.settings.player, job.settings.keeper) == ("academy", "youth")
    assert job.player.name == "academy" and job.base.keeper.profile.name == "youth"
    panel.on_stop(SimpleNamespace(client=None))
    assert job.cancelled
