"""What a client sends is checked on the server before viser applies it. viser
enforces `disabled`, slider bounds and dropdown options in the browser only, and
casts a value with the control's type (a string for a number is a traceback in the
server log, "nan" a NaN). This guard runs first on every GUI update and on every
file transfer: a value of the wrong type, not finite, out of the control's bounds
or not among its options is refused, the control goes back on that client's
screen, and that client is told; a client flooding updates is slowed down; an
upload larger than the limit is dropped before it is buffered.

viser has no public hook for this, so the guard sits at the head of the handler
list of its websocket server, through app/web/viser_internals.py (viser is pinned
at 1.1.1; tests/test_hardening.py fails if these internals move)."""

from __future__ import annotations

import logging
import math
from collections.abc import Callable

import viser

from app.web import viser_internals as vi
from app.web.rate import GUI_UPDATES, NOTICES, RateLimit
from physics.limits import MAX_SESSION_CSV_BYTES
from physics.schema import finite

MAX_TEXT_CHARS = 1000
MAX_UPLOAD_BYTES = MAX_SESSION_CSV_BYTES  # a session of 1000 kicks (physics/limits.py)
MAX_UPLOADS_IN_FLIGHT = 2  # per client
MAX_PARTS = 10_000  # the browser sends parts of about 512 kB


def value_problem(handle, value) -> str | None:
    """Why a client's value for this control is refused, or None."""
    if isinstance(handle, viser.GuiButtonHandle):
        return None if isinstance(value, bool) else "a button is pressed or not"
    if isinstance(handle, viser.GuiCheckboxHandle):
        return None if isinstance(value, bool) else "must be on or off"
    if isinstance(handle, viser.GuiDropdownHandle):
        if isinstance(value, str) and value in handle.options:
            return None
        return "is not one of its choices"
    if isinstance(handle, (viser.GuiSliderHandle, viser.GuiNumberHandle)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return "must be a number"
        if not finite(value):
            return "must be a finite number"
        if isinstance(handle.value, int) and value != int(value):
            return "must be a whole number"
        lo, hi = handle.min, handle.max
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            return f"must lie in {lo:g}-{hi:g}"
        return None
    if isinstance(handle, viser.GuiTextHandle):
        if not isinstance(value, str) or len(value) > MAX_TEXT_CHARS:
            return f"must be text of at most {MAX_TEXT_CHARS} characters"
        return None
    return "cannot be set from a screen"  # progress bars, upload buttons (files come apart)


class OneLineHandlerErrors(logging.Filter):
    """A client that sends what viser cannot decode (not msgpack, an unknown message,
    a text frame) is disconnected by websockets, which logs the decoder's traceback;
    one line names the client's fault instead."""

    def filter(self, record: logging.LogRecord) -> bool:
        if record.getMessage() == "connection handler failed" and record.exc_info:
            exc = record.exc_info[1]
            record.msg = ("freekick: a client sent a message the server cannot read "
                          f"({type(exc).__name__}: {str(exc)[:120]}); it was disconnected")
            record.args = ()
            record.exc_info = None
            record.exc_text = None
        return True


_ONE_LINE = OneLineHandlerErrors()


class GuiGuard:
    def __init__(self, server: viser.ViserServer,
                 notify_client: Callable[[object, str, str], None]):
        self.server = server
        self.notify_client = notify_client
        self.updates = RateLimit(**GUI_UPDATES)
        self.notices = RateLimit(**NOTICES)
        self.refused: list[tuple[int, str]] = []  # (client id, why), the last few
        self.inline: dict[str, object] = {}  # control uuid -> its note (app/gui/widgets.py)
        # Upload buttons allowed more than MAX_UPLOAD_BYTES (a video clip): uuid -> bytes;
        # and each transfer's limit, fixed when it starts.
        self.upload_limits: dict[str, int] = {}
        self._transfer_limits: dict[str, int] = {}
        _GUARDS[id(server)] = self
        logging.getLogger("websockets.server").addFilter(_ONE_LINE)  # once: same object

        @server.on_client_disconnect
        def _(client: viser.ClientHandle) -> None:
            self.updates.forget(client.client_id)
            self.notices.forget(client.client_id)

    def install(self) -> None:
        """Put the checks at the head of viser's handlers (app/web/viser_internals.py's
        install_filters calls it, before the roles wrap them)."""
        for cls, check in ((vi.GuiUpdate, self.check_update),
                           (vi.UploadStart, self.check_upload_start),
                           (vi.UploadPart, self.check_upload_part)):
            vi.prepend_handler(self.server, cls, check)

    # -- GUI values, on viser's event loop, before its own handler
    def check_update(self, client_id: int, message) -> None:
        handle = vi.input_handle(self.server, message.uuid)
        if handle is None:
            return
        if not isinstance(message.updates, dict):
            self.refuse(client_id, message, handle, "the update is not readable")
            return
        updates = message.updates
        if not self.updates.allow(client_id):
            self.refuse(client_id, message, handle, None)  # a flood: dropped quietly
            return
        label = getattr(handle, "label", None) or "this control"
        for prop, value in updates.items():
            # A screen only ever sends a control's value; its bounds, options and
            # `disabled` are the server's.
            why = (f"{prop!r} is the server's to set" if prop != "value"
                   else value_problem(handle, value))
            if why is None and getattr(handle, "disabled", False):
                why = "is disabled"
            if why is not None:
                note = self.inline.get(message.uuid)
                self.refuse(client_id, message, handle, f"{label} {why}")
                if note is not None and prop == "value":
                    note.say(limit_words(label, value, getattr(handle, "min", None),
                                         getattr(handle, "max", None), unit_of(label),
                                         handle.value))
                return
        note = self.inline.get(message.uuid)
        if note is not None:
            note.say(None)  # a good value: the note goes

    def refuse(self, client_id: int, message, handle, why: str | None) -> None:
        """Drop the update (viser's handler finds no such control), put the control
        back on that client's screen, and tell that client once in a while."""
        message.uuid = ""
        message.updates = {}
        client = self.server.get_clients().get(client_id)
        if why is None:
            return
        self.refused = [*self.refused[-19:], (client_id, why)]
        if client is None:
            return
        if not isinstance(handle, (viser.GuiButtonHandle, viser.GuiUploadButtonHandle)):
            vi.put_back_value(client, handle)
        if self.notices.allow(client_id):
            self.notify_client(client, "Not accepted", why)

    # -- file transfers: the declared size first, then what actually arrives
    def _transfers(self) -> dict:
        return vi.upload_states(self.server)

    def check_upload_start(self, client_id: int, message) -> None:
        size = message.size_bytes if isinstance(message.size_bytes, int) else -1
        mine = [t for t, s in self._transfers().items() if s.get("client_id") == client_id]
        why = None
        if not (isinstance(message.part_count, int) and 0 <= message.part_count <= MAX_PARTS
                and isinstance(message.transfer_uuid, str)
                and isinstance(message.filename, str)):
            why = "the upload is not readable"
        limit = self.upload_limits.get(message.source_component_uuid, MAX_UPLOAD_BYTES) \
            if isinstance(message.source_component_uuid, str) else MAX_UPLOAD_BYTES
        if why is None and not 0 <= size <= limit:
            why = f"the file is {size:,} bytes; the limit is {limit:,}"
        elif why is None and len(mine) >= MAX_UPLOADS_IN_FLIGHT:
            why = "wait for the upload in progress to finish"
        if why is not None:
            message.source_component_uuid = ""  # viser's handler then keeps nothing
            self.tell_upload(client_id, why)
            return
        if len(self._transfer_limits) > 64:  # finished transfers' entries: forgotten
            live = self._transfers()
            self._transfer_limits = {t: v for t, v in self._transfer_limits.items()
                                     if t in live}
        self._transfer_limits[message.transfer_uuid] = limit

    def check_upload_part(self, client_id: int, message) -> None:
        state = self._transfers().get(message.transfer_uuid) \
            if isinstance(message.transfer_uuid, str) else None
        if state is None or state.get("client_id") != client_id \
                or not isinstance(message.part_index, int) \
                or not isinstance(message.content, bytes):
            message.transfer_uuid = ""  # not this client's transfer: ignored
            return
        limit = self._transfer_limits.get(message.transfer_uuid, MAX_UPLOAD_BYTES)
        if state.get("transferred_bytes", 0) + len(message.content) > limit:
            self._transfers().pop(message.transfer_uuid, None)  # the parts so far go
            message.transfer_uuid = ""
            self.tell_upload(client_id, f"the file is over the limit of {limit:,} bytes")

    def tell_upload(self, client_id: int, why: str) -> None:
        self.refused = [*self.refused[-19:], (client_id, why)]
        client = self.server.get_clients().get(client_id)
        if client is not None and self.notices.allow(client_id):
            self.notify_client(client, "Upload refused", why)


# --------------------------------------------------------------------------- inline notes
# A refused value is told where it was typed: a note just below the control names the
# limit and the value really used. Notes are shared (every screen sees the field put
# back); the refusal notice itself goes to the screen that sent the value.
_GUARDS: dict[int, GuiGuard] = {}


def guard_for(server: viser.ViserServer) -> GuiGuard | None:
    return _GUARDS.get(id(server))


def shown(value: float, decimals: int = 2) -> str:
    """A number as a person writes it: no trailing zeros, thousands apart."""
    if float(value).is_integer() and abs(value) < 1e15:
        return f"{int(value):,}"
    return f"{value:,.{decimals}f}".rstrip("0").rstrip(".")


def limit_words(label: str, value, lo, hi, unit: str, used) -> str:
    """'**Wall distance**: 1 m is below the least, 3 m; using 9.15 m.'"""
    name = label.split(" (")[0]
    u = with_unit(unit)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        v = float(value) if finite(value) else math.nan
        if finite(v) and lo is not None and v < lo:
            what = f"{shown(v)}{u} is below the least, {shown(lo)}{u}"
        elif finite(v) and hi is not None and v > hi:
            what = f"{shown(v)}{u} is above the most, {shown(hi)}{u}"
        else:
            what = f"{value!r} is not a number it can use"
    else:
        what = f"{str(value)[:40]!r} is not a number"
    return f"**{name}**: {what}; using {shown(used)}{u}."


def with_unit(unit: str) -> str:
    """What follows a number: ' m', '°' (no space), or nothing."""
    return "" if not unit else unit if unit == "°" else f" {unit}"


def unit_of(label: str) -> str:
    """The unit in a label's brackets: 'Wall distance (m)' -> 'm'."""
    if label.endswith(")") and " (" in label:
        return label.rsplit(" (", 1)[1][:-1]
    return ""


def allow_upload(server: viser.ViserServer, handle: viser.GuiUploadButtonHandle,
                 limit_bytes: int) -> None:
    """Let one upload button take files up to limit_bytes (the others keep
    MAX_UPLOAD_BYTES): the video clip of Measured kicks > From video."""
    guard = _GUARDS.get(id(server))
    if guard is not None:
        guard.upload_limits[vi.uuid_of(handle)] = int(limit_bytes)
