"""The one door to viser's private parts (viser 1.1.1, ../shared/notes/viser.md).

viser has no public hook to see a message before its own handler applies it, to
send one screen a value back, or to empty an upload button. The guard
(app/web/guard.py), the roles (app/web/roles.py), the Origin check
(app/web/origin.py) and two panels need exactly that, so every touch of a name
viser keeps private is here and nowhere else (tests/test_architecture.py checks).
When viser changes, this is the file to read again.

`install_filters` is the one way the app puts its filters in front of viser's
handlers, in the order that matters: the guard's value checks first in the queue,
then the roles wrap every handler (the guard's included), so a player screen's
message is dropped before any check or callback runs.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

import viser
from viser import _messages

# The messages the app filters, under our own names.
GuiUpdate = _messages.GuiUpdateMessage
UploadStart = _messages.FileTransferStartUpload
UploadPart = _messages.FileTransferPart
TransformUpdate = _messages.TransformControlsUpdateMessage
TransformDragStart = _messages.TransformControlsDragStartMessage
TransformDragEnd = _messages.TransformControlsDragEndMessage
ScenePointer = _messages.ScenePointerMessage
SceneNodeClick = _messages.SceneNodeClickMessage

Handler = Callable[[int, object], object]


def uuid_of(handle) -> str | None:
    """A GUI handle's id as viser's messages name it (None if it has none). A widget
    of ours that wraps a handle (a TypedNumber) answers with its own `uuid`."""
    own = getattr(handle, "uuid", None)
    if isinstance(own, str):
        return own
    impl = getattr(handle, "_impl", None)
    return getattr(impl, "uuid", None)


def impl_of(handle):
    """viser's state object behind a GUI handle (its uuid, value, callbacks)."""
    return handle._impl


def input_handle(server: viser.ViserServer, uuid: str):
    """The GUI input handle a GuiUpdate message names, or None."""
    return server.gui._gui_input_handle_from_uuid.get(uuid)


def input_handles(server: viser.ViserServer) -> list:
    """Every GUI input handle the server holds."""
    return list(server.gui._gui_input_handle_from_uuid.values())


def upload_states(server: viser.ViserServer) -> dict:
    """The file transfers in progress: transfer id -> viser's state of it."""
    return server.gui._current_file_upload_states


def transform_handle(server: viser.ViserServer, name: str):
    """The transform-controls handle a drag message names, or None."""
    return server.scene._handle_from_transform_controls_name.get(name)


def send(client, message) -> None:
    """Queue one message to one screen only."""
    client._websock_connection.queue_message(message)


def put_back_value(client, handle) -> None:
    """Show one screen the server's value of a control again (its change was refused)."""
    uuid = uuid_of(handle)
    if uuid is not None:
        send(client, GuiUpdate(uuid, {"value": handle.value}))


def put_back_position(client, name: str, position: Iterable[float]) -> None:
    """Put a dragged handle back where the server holds it, on one screen."""
    send(client, _messages.SetPositionMessage(name, tuple(float(v) for v in position)))


def clear_upload(handle: viser.GuiUploadButtonHandle) -> None:
    """Drop an upload button's bytes (they are the app's now), without firing it."""
    handle._impl.value = viser.UploadedFile("", b"")


def live_connections(server: viser.ViserServer) -> Callable[[], int]:
    """A function counting the websocket connections open right now."""
    ws = server._websock_server
    return lambda: len(ws._live_connections)


def live_addresses(server: viser.ViserServer) -> Callable[[], list[str]]:
    """A function listing the remote address of each websocket open right now."""
    ws = server._websock_server

    def addresses() -> list[str]:
        out = []
        for connection in tuple(ws._live_connections.values()):
            peer = getattr(connection, "remote_address", None)
            if isinstance(peer, tuple) and peer:
                out.append(str(peer[0]))
        return out

    return addresses


def event_loop(server: viser.ViserServer):
    """viser's background asyncio loop (None before it runs)."""
    return server._websock_server._background_event_loop


def prepend_handler(server: viser.ViserServer, message_cls: type, check: Handler) -> None:
    """Run `check(client_id, message)` before viser's own handlers of that message."""
    server._websock_server._incoming_handlers.setdefault(message_cls, []).insert(0, check)


def wrap_handlers(server: viser.ViserServer, message_classes: Iterable[type],
                  wrap: Callable[[Handler], Handler]) -> None:
    """Replace every handler of each message class by `wrap(handler)`."""
    table = server._websock_server._incoming_handlers
    for cls in message_classes:
        table[cls] = [wrap(h) for h in table.get(cls, [])]


def handlers(server: viser.ViserServer, message_cls: type) -> list[Handler]:
    """The handlers viser runs for a message class, in order (for tests)."""
    return list(server._websock_server._incoming_handlers.get(message_cls, []))


def install_filters(server: viser.ViserServer, guard, roles) -> None:
    """Put the app's filters in front of viser's handlers, in their one order: the
    guard's checks first (`guard.install`), then the roles wrap every handler of a
    message that can change the shared situation (`roles.install`). Call it once,
    after every panel has registered its callbacks."""
    guard.install()
    roles.install()
