"""Who may change the shared situation: the screens in the player view, and the
coach's lock (app/gui/player_view.py builds the screens; this decides).

What a screen may change is decided on the server, never by `disabled`: `Roles`
wraps viser's handlers of every message a screen sends about the shared GUI, the
target's drag handle and taps on the scene (through app/web/viser_internals.py). A
screen in the player view, or any screen but the coach's while the situation is
locked, gets only the controls in `Roles.free` (camera buttons, replay, slow
motion, measured kicks, exports); anything else it sends is dropped before any
callback runs, the control goes back on that screen, and that screen is told why.
The lock goes with the coach's screen when it disconnects.
"""

from __future__ import annotations

import inspect
import threading
from collections.abc import Callable

import viser

from app.web import viser_internals as vi
from app.web.rate import NOTICES, RateLimit

SITUATION_MESSAGES = (
    vi.GuiUpdate,
    vi.TransformUpdate,
    vi.TransformDragStart,
    vi.TransformDragEnd,
    vi.ScenePointer,
    vi.SceneNodeClick,
)


class Roles:
    """Which screens are in the player view, and who holds the lock."""

    def __init__(self, server: viser.ViserServer,
                 notify_client: Callable[[object, str, str], None]):
        self.server = server
        self.notify_client = notify_client
        self.players: set[int] = set()
        self.holder: int | None = None  # the coach's screen that locked the situation
        self.free: set[str] = set()  # uuids of shared controls anyone may use
        self.refused: list[tuple[int, str]] = []  # (client id, what), the last few
        self.notices = RateLimit(**NOTICES)
        self.lock = threading.Lock()
        self.listeners: list[Callable[[], None]] = []  # the lock or a role changed

    # -- who may
    def may_change(self, client_id: int) -> bool:
        with self.lock:
            if client_id in self.players:
                return False
            return self.holder is None or self.holder == client_id

    def why_not(self, client_id: int) -> str:
        with self.lock:
            if client_id in self.players:
                return ("This screen is in the player view: the coach's screen sets the "
                        "situation.")
        return "The coach has locked the situation: only the coach's screen changes it."

    def set_player(self, client_id: int, player: bool) -> None:
        with self.lock:
            (self.players.add if player else self.players.discard)(client_id)
        self._changed()

    def take_lock(self, client_id: int) -> bool:
        with self.lock:
            if client_id in self.players or self.holder not in (None, client_id):
                return False
            self.holder = client_id
        self._changed()
        return True

    def release_lock(self, client_id: int) -> None:
        with self.lock:
            if self.holder != client_id:
                return
            self.holder = None
        self._changed()

    def forget(self, client_id: int) -> None:
        with self.lock:
            self.players.discard(client_id)
            if self.holder == client_id:
                self.holder = None
        self.notices.forget(client_id)
        self._changed()

    def _changed(self) -> None:
        for listener in list(self.listeners):
            listener()

    # -- the guard on what screens send
    def install(self) -> None:
        """Wrap viser's handlers (and the GUI guard's) of every message that can change
        the shared situation: the wrapper drops what this client may not send."""
        vi.wrap_handlers(self.server, SITUATION_MESSAGES, self._wrap)

    def _wrap(self, handler):
        if inspect.iscoroutinefunction(handler):
            async def guarded(client_id, message):
                if self.allows(client_id, message):
                    await handler(client_id, message)
        else:
            def guarded(client_id, message):
                if self.allows(client_id, message):
                    handler(client_id, message)
        guarded.freekick_guarded = handler
        return guarded

    def allows(self, client_id: int, message) -> bool:
        if isinstance(message, vi.GuiUpdate):
            handle = vi.input_handle(self.server, message.uuid)
            if handle is None or message.uuid in self.free:
                return True  # this screen's own controls, or a free one
            if self.may_change(client_id):
                return True
            self._refuse(client_id, getattr(handle, "label", "a control"))
            client = self.server.get_clients().get(client_id)
            if client is not None and not isinstance(handle, viser.GuiButtonHandle):
                # Put the shared value back on the screen that tried to change it.
                vi.put_back_value(client, handle)
            return False
        if isinstance(message, (vi.ScenePointer, vi.SceneNodeClick)):
            if getattr(message, "owner", "") not in ("", None):
                return True  # a tap on this screen's own scene nodes
            if self.may_change(client_id):
                return True
            self._refuse(client_id, "a tap on the scene")
            return False
        # The target's drag handle.
        if getattr(message, "owner", "") not in ("", None) or self.may_change(client_id):
            return True
        if isinstance(message, vi.TransformUpdate):
            self._refuse(client_id, "the target's handle")
            handle = vi.transform_handle(self.server, message.name)
            client = self.server.get_clients().get(client_id)
            if handle is not None and client is not None:
                vi.put_back_position(client, message.name, handle.position)
        return False

    def _refuse(self, client_id: int, what: str) -> None:
        self.refused = [*self.refused[-19:], (client_id, str(what)[:80])]
        client = self.server.get_clients().get(client_id)
        if client is not None and self.notices.allow(client_id):
            self.notify_client(client, "Not on this screen", self.why_not(client_id))
