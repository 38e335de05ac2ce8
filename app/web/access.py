"""The access code: with it in force, every HTTP request and websocket handshake
must carry the code, or it is refused (403, a one-line page saying how to join).

A page opened as http://HOST:PORT/?code=CODE gets a cookie holding the code
(HttpOnly, SameSite=Strict), which the browser then sends with the page's own
websocket handshake and any later request: viser's client opens its websocket on
the page's address, and a query parameter on the websocket works too (a program).

Codes are compared in constant time (hmac.compare_digest). Each wrong code from
an address counts; after MAX_WRONG of them the address waits WAIT_S before any
request of its is looked at again (429). Besides, the whole server takes at most
MAX_WRONG_GLOBAL wrong codes a minute from all addresses together (a client with
many addresses): past that, no code is looked at until the minute is over, and
every request carrying one is told to wait (429); screens already open stay open.
The cookie's name carries a digest of the code, so a tablet still holding the
cookie of an earlier run (another code) sends no code at all rather than a wrong
one, and is not locked out by its own reloads.

The code comes from --access-code, --access-code-file or $FREEKICK_ACCESS_CODE
(code_from): the last two keep it out of `ps`.

What this does not do (docs/reliability.md): the app speaks plain HTTP, so anyone
who can read the network's traffic can read the code (README, "From a tablet");
and anyone holding the code, or a screen holding its cookie, can drive the app."""

from __future__ import annotations

import collections
import hashlib
import hmac
import http
import re
import secrets
import threading
import time
from http.cookies import CookieError, SimpleCookie
from urllib.parse import parse_qs, urlsplit

MAX_WRONG = 5  # a mistyped code or two, not a guessing script
WAIT_S = 60.0
MAX_TRACKED = 4096  # addresses remembered at once: a bound on the table, not a feature
# Wrong codes a minute from every address together: a squad's mistypes are a handful;
# at this rate a 96-bit code takes far longer than the universe's age to guess.
MAX_WRONG_GLOBAL = 30
GLOBAL_WINDOW_S = 60.0
ENV_VAR = "FREEKICK_ACCESS_CODE"
MAX_FILE_BYTES = 4096
CODE_RE = re.compile(r"^[A-Za-z0-9_\-.~]{4,128}$")  # what sits in a URL as it is


def new_code() -> str:
    return secrets.token_urlsafe(12)  # 96 bits: not guessable at any rate


class AccessCodeError(ValueError):
    """An access code that cannot be used: one line naming it and its limit."""


def check_code(code: str, where: str = "the access code") -> str:
    """An access code: 4-128 characters that need no escaping in a URL. `where` names
    it (the command line names its flag)."""
    if not CODE_RE.match(code):
        raise AccessCodeError(f"{where} must be 4-128 letters, digits or - _ . ~ "
                              f"(got {len(code)} characters)")
    return code


class AccessCode:
    def __init__(self, code: str, port: int = 0, max_wrong: int = MAX_WRONG,
                 wait_s: float = WAIT_S, clock=time.monotonic,
                 max_wrong_global: int = MAX_WRONG_GLOBAL):
        self.code = code
        self.port = port  # set to the bound port once the server runs
        self.max_wrong = max_wrong
        self.wait_s = wait_s
        self.clock = clock
        self.digest = hashlib.sha256(code.encode()).hexdigest()[:12]
        self._wrong: dict[str, tuple[int, float]] = {}  # address -> (wrong codes, wait until)
        self._lock = threading.Lock()  # handshakes arrive on the event loop, tests call too
        self.refused = 0
        self.max_wrong_global = max_wrong_global
        self._recent: collections.deque[float] = collections.deque()  # wrong codes' times
        self.global_waits = 0  # requests told to wait by the server-wide ceiling

    @property
    def cookie_name(self) -> str:
        return f"freekick_{self.port}_{self.digest}"

    def join_url(self, host: str) -> str:
        return f"http://{host}:{self.port}/?code={self.code}"

    def _given(self, request) -> tuple[str | None, bool]:
        """(the code the request carries, whether it came in the query)."""
        try:
            query = parse_qs(urlsplit(request.path).query)
        except ValueError:
            query = {}
        if "code" in query:
            return query["code"][-1], True
        for header in request.headers.get_all("Cookie"):
            try:
                jar = SimpleCookie(header)
            except CookieError:
                continue
            if self.cookie_name in jar:
                return jar[self.cookie_name].value, False
        return None, False

    def _matches(self, given: str) -> bool:
        return hmac.compare_digest(given.encode("utf-8", "replace"), self.code.encode())

    def verdict(self, address: str, given: str | None) -> int:
        """200 (let it through), 403 (no or a wrong code) or 429 (waiting)."""
        now = self.clock()
        with self._lock:
            wrong, until = self._wrong.get(address, (0, 0.0))
            if until > now:
                return 429
            if until:  # the wait is over: a fresh handful of tries
                wrong, until = 0, 0.0
                self._wrong.pop(address, None)
            if given is None:
                return 403
            while self._recent and self._recent[0] <= now - GLOBAL_WINDOW_S:
                self._recent.popleft()
            if len(self._recent) >= self.max_wrong_global:
                self.global_waits += 1
                return 429  # no code is looked at until the minute is over
            if self._matches(given):
                self._wrong.pop(address, None)
                return 200
            wrong += 1
            self._recent.append(now)
            if len(self._wrong) >= MAX_TRACKED and address not in self._wrong:
                self._wrong.pop(next(iter(self._wrong)))
            self._wrong[address] = (wrong, now + self.wait_s if wrong >= self.max_wrong else 0.0)
            return 403

    def process_request(self, connection, request):
        """websockets' hook, ahead of the Origin check and of viser's own files."""
        remote = getattr(connection, "remote_address", None)
        address = str(remote[0]) if remote else "?"
        given, _ = self._given(request)
        status = self.verdict(address, given)
        if status == 200:
            return None
        self.refused += 1
        if status == 429:
            held = self._wrong.get(address, (0, 0.0))[1] > self.clock()
            where = "from this address" if held else "on this server in the last minute"
            wait = self.wait_s if held else GLOBAL_WINDOW_S
            return connection.respond(
                http.HTTPStatus.TOO_MANY_REQUESTS,
                f"Too many wrong access codes {where}: wait {wait:g} s, then open the join "
                "address again.\n")
        said = ("That access code is wrong" if given is not None
                else "This app needs its access code")
        return connection.respond(
            http.HTTPStatus.FORBIDDEN,
            f"{said}: open the join address that `freekick serve` printed, or scan the QR code "
            "on the coach's screen (http://HOST:PORT/?code=...).\n")

    def decorate(self, request, response) -> None:
        """A page opened with ?code= keeps the code in a cookie for its websocket."""
        given, in_query = self._given(request)
        if in_query and given is not None and self._matches(given):
            response.headers["Set-Cookie"] = (f"{self.cookie_name}={self.code}; Path=/; "
                                              "HttpOnly; SameSite=Strict; Max-Age=86400")


def qr_svg(url: str) -> str:
    """The join address as an inline SVG QR code (segno), for gui.add_html."""
    import segno

    return segno.make(url, error="m").svg_inline(scale=5, dark="#000", light="#fff")
