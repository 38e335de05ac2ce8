"""The one way the filters go in front of viser's handlers
(app/web/viser_internals.py's install_filters): the roles first in the chain, then
the guard's checks, then viser's own handler, for every message that can change
the shared situation."""

from __future__ import annotations

import pytest

from app.web import viser_internals as vi
from app.web.roles import SITUATION_MESSAGES


@pytest.fixture(scope="module")
def app(built_app):
    return built_app


def test_every_situation_message_passes_the_roles_first(app):
    for cls in SITUATION_MESSAGES:
        chain = vi.handlers(app.server, cls)
        assert chain, cls
        assert all(hasattr(h, "freekick_guarded") for h in chain), cls


def test_the_guard_checks_a_value_before_viser_applies_it(app):
    first = vi.handlers(app.server, vi.GuiUpdate)[0]
    assert first.freekick_guarded == app.guard.check_update
    for cls, check in ((vi.UploadStart, app.guard.check_upload_start),
                       (vi.UploadPart, app.guard.check_upload_part)):
        assert vi.handlers(app.server, cls)[0] == check


def test_a_player_screen_is_stopped_before_the_guard_and_a_coach_at_it(app):
    handle = app.controls.c.wall_distance
    first = vi.handlers(app.server, vi.GuiUpdate)[0]
    player, coach = 9001, 9002  # no such screens: nothing is sent back
    app.roles.set_player(player, True)
    try:
        before = list(app.guard.refused)
        first(player, vi.GuiUpdate(vi.uuid_of(handle), {"value": 1e9}))
        assert app.guard.refused == before  # the roles dropped it
        assert app.roles.refused[-1][0] == player
        first(coach, vi.GuiUpdate(vi.uuid_of(handle), {"value": 1e9}))
        assert app.guard.refused[-1][0] == coach and "must lie in" in app.guard.refused[-1][1]
        assert handle.value != 1e9
    finally:
        app.roles.set_player(player, False)
