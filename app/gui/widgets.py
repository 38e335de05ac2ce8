"""The GUI's own widgets: a note below a control that says why its value was refused,
and a number typed as text and checked on the server. The guard (app/web/guard.py)
refuses values and writes the notes; these are what a panel builds."""

from __future__ import annotations

import math
import threading
from collections.abc import Callable

import viser

from app.web import viser_internals as vi
from app.web.guard import guard_for, shown, unit_of, with_unit


class InlineNote:
    """A markdown just below a control, shown while its last typed value was refused."""

    def __init__(self, gui, handle):
        self.handle = handle
        self.note = gui.add_markdown("", visible=False)

    def say(self, text: str | None) -> None:
        if text is None:
            if self.note.visible:
                self.note.visible = False
            return
        if self.note.content != text:  # a flood of one bad value is one message
            self.note.content = text
        if not self.note.visible:
            self.note.visible = True


def add_inline_note(server: viser.ViserServer, gui, handle) -> InlineNote:
    """A note below `handle` (call right after making it, in the same folder); the
    guard writes it when a value for the handle is refused and hides it again when
    one is accepted."""
    note = InlineNote(gui, handle)
    guard = guard_for(server)
    if guard is not None:
        guard.inline[vi.uuid_of(handle)] = note
    return note


class TypedNumber:
    """A number typed as text, checked on the server.

    viser's number box strips what it cannot parse before anything is sent ("1e9"
    arrives as 19, "abc" as nothing, leaving the box empty for good), so a typed
    number is a text field here: the server reads what was typed, refuses a value out
    of range or not a number with a note below the field naming the limit, keeps
    the last good value, and puts it back in the field once the typing has paused.
    `.value` is the number in use; setting it (from Python) is checked the same way.
    """

    REWRITE_AFTER_S = 1.5

    def __init__(self, gui, label: str, value: float, lo: float, hi: float, *,
                 whole: bool = False, decimals: int = 2, hint: str | None = None,
                 unit: str | None = None, words: Callable[[float], str | None] | None = None,
                 too_low: str = "is below the least", too_high: str = "is above the most"):
        self.label = label
        self.min, self.max = lo, hi
        self.whole = whole
        self.decimals = decimals
        self.unit = unit_of(label) if unit is None else unit
        self.words = words  # an extra check in plain words (None: fine)
        self.too_low, self.too_high = too_low, too_high
        self._value = int(value) if whole else float(value)
        self.problem: str | None = None  # the note's text while the field is refused
        self._callbacks: list[Callable] = []
        self._quiet = False
        self._lock = threading.Lock()
        self._timer: threading.Timer | None = None
        self.text = gui.add_text(label, self.format(self._value), hint=hint)
        self.note = gui.add_markdown("", visible=False)
        self.text.on_update(self._on_text)

    # what the rest of the app and the tests use, like a number handle
    @property
    def value(self):
        return self._value

    @value.setter
    def value(self, v) -> None:
        """Checked as if typed: 12.5 for a whole number is refused, not cut to 12."""
        number = isinstance(v, (int, float)) and not isinstance(v, bool)
        exact = number and (not self.whole or float(v).is_integer())
        self.text.value = self.format(v) if exact else str(v)

    @property
    def uuid(self) -> str | None:
        """The text field's id, as viser's messages name it."""
        return vi.uuid_of(self.text)

    @property
    def _impl(self):  # a handle's face, for code and tests that treat this as one
        return vi.impl_of(self.text)

    @property
    def disabled(self) -> bool:
        return self.text.disabled

    @disabled.setter
    def disabled(self, v: bool) -> None:
        self.text.disabled = v

    def on_update(self, callback: Callable) -> Callable:
        self._callbacks.append(callback)
        return callback

    def format(self, v) -> str:
        if self.whole:
            return str(int(v))
        return f"{float(v):.{self.decimals}f}".rstrip("0").rstrip(".")

    def parse(self, raw: str) -> tuple[float | None, str | None]:
        """(value, None) or (None, the note's words)."""
        text = raw.strip().replace(",", "") if isinstance(raw, str) else ""
        u = with_unit(self.unit)
        used = f"using {self.format(self._value)}{u}"
        name = self.label.split(" (")[0]
        if not text:
            return None, f"**{name}** is empty; {used}."
        try:
            v = float(text)
        except ValueError:
            return None, f"**{name}**: {raw.strip()[:40]!r} is not a number; {used}."
        if not math.isfinite(v):
            return None, f"**{name}**: {raw.strip()[:40]!r} is not a number; {used}."
        if v < self.min:
            return None, (f"**{name}**: {shown(v)}{u} {self.too_low} "
                          f"(at least {shown(self.min)}{u}); {used}.")
        if v > self.max:
            return None, (f"**{name}**: {shown(v)}{u} {self.too_high} "
                          f"(at most {shown(self.max)}{u}); {used}.")
        if self.whole and not v.is_integer():
            return None, f"**{name}** takes a whole number, not {shown(v)}; {used}."
        if self.words is not None:
            why = self.words(v)
            if why is not None:
                return None, f"**{name}**: {why}; {used}."
        return (int(v) if self.whole else v), None

    def _on_text(self, event) -> None:
        if self._quiet:
            return
        raw = self.text.value
        v, why = self.parse(raw)
        if why is None:
            with self._lock:
                self._value = v
                self.problem = None
            self.note.visible = False
            for cb in list(self._callbacks):
                cb(event)
            return
        self.note.content = why  # the note first: whoever sees `problem` sees it said
        self.note.visible = True
        with self._lock:
            self.problem = why
            if self._timer is not None:
                self._timer.cancel()
            self._timer = threading.Timer(self.REWRITE_AFTER_S, self._put_back, (raw,))
            self._timer.daemon = True
            self._timer.start()

    def _put_back(self, raw: str) -> None:
        """The field shows the value in use once the typing has paused (the note stays,
        so the coach sees what happened)."""
        with self._lock:
            if self.text.value != raw or self.problem is None:
                return  # typed on, or fixed meanwhile
            self.problem = None
            self._quiet = True
            try:
                self.text.value = self.format(self._value)
            finally:
                self._quiet = False
