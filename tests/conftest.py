"""Test-wide settings: the squad database and the opening kicks' cache
(app/gui/opening.py) of every app, CLI and server a test starts live in a temporary
folder, never in the user's data and cache folders (docs/squad.md, docs/app.md)."""

import atexit
import os
import shutil
import tempfile

import pytest

_DATA_DIR = tempfile.mkdtemp(prefix="freekick-tests-")
os.environ["FREEKICK_DATA"] = os.path.join(_DATA_DIR, "squad.db")
os.environ["FREEKICK_CACHE"] = os.path.join(_DATA_DIR, "cache")
atexit.register(shutil.rmtree, _DATA_DIR, ignore_errors=True)



@pytest.fixture(scope="module")
def built_app():
    """The app built on a server of its own, its worker not started: its panels,
    filters and view as a coach's screen meets them, for tests that read them."""
    import viser

    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = build_app(server, "default", start=False)
    yield app
    server.stop()
