"""A server that stays quiet under abuse. viser 1.1.1 serves its page and its
websocket through one websockets 16 server, which under a hostile network wrote a
traceback per bad connection and, out of file descriptors, one per accept retry.
Here, handed to websockets' `serve` by app/web/origin.py:

- QuietConnection: at most `pending.cap` connections wait for their request line
  at once (a new one beyond that closes the one that has waited longest, so a
  flood of half-open sockets cannot hold the descriptors a real screen needs);
  HEAD is answered as GET without the body, OPTIONS with the methods allowed, any
  other method with 405; a connection that closes early, sends garbage or half a
  request is counted, not traced.
- Quiet: what clients cause is said one line per kind per LOG_INTERVAL_S, with a
  count, never a traceback (FREEKICK_DEBUG=1 logs the traces again); it is also
  the event loop's exception handler, for accept() out of file descriptors.
"""

from __future__ import annotations

import collections
import http
import logging
import os
import resource
import sys
import threading
import time

from websockets.asyncio.server import ServerConnection
from websockets.datastructures import Headers
from websockets.http11 import Response

LOG_INTERVAL_S = 10.0
MAX_PENDING = 64  # connections waiting for their request line: a room's reloads at once
ALLOWED = "GET, HEAD, OPTIONS"
_METHOD_BYTES = 16  # enough of the request line to read its method


def pending_cap(limit: int = MAX_PENDING) -> int:
    """MAX_PENDING, or fewer when the descriptor limit leaves less than twice that
    free: the waiting connections must never take the last descriptors."""
    try:
        soft, _ = resource.getrlimit(resource.RLIMIT_NOFILE)
        used = len(os.listdir("/proc/self/fd"))
    except (OSError, ValueError):
        return limit
    if soft == resource.RLIM_INFINITY:
        return limit
    return max(4, min(limit, (soft - used) // 3))


class Quiet:
    """Counts what clients cause and says it at most once per interval per kind."""

    def __init__(self, interval_s: float = LOG_INTERVAL_S, clock=time.monotonic,
                 stream=None):
        self.interval_s = interval_s
        self.clock = clock
        self.stream = stream
        self.counts: collections.Counter[str] = collections.Counter()  # since the start
        self._unsaid: collections.Counter[str] = collections.Counter()
        self._last: dict[str, float] = {}
        self._lock = threading.Lock()
        self.debug = bool(os.environ.get("FREEKICK_DEBUG"))

    def note(self, kind: str, detail: str) -> None:
        now = self.clock()
        with self._lock:
            self.counts[kind] += 1
            self._unsaid[kind] += 1
            if now - self._last.get(kind, -1e18) < self.interval_s:
                return
            n, self._unsaid[kind] = self._unsaid[kind], 0
            self._last[kind] = now
        stream = self.stream or sys.stderr
        print(f"freekick: {kind} ({n} since the last such line; last: {detail[:160]})",
              file=stream, flush=True)

    def exception_handler(self, loop, context: dict) -> None:
        """The event loop's: accept() out of descriptors is one line per interval
        (asyncio retries it every second), a client's broken connection a count."""
        exc = context.get("exception")
        message = str(context.get("message", ""))
        if "out of system resource" in message:
            self.note("cannot accept connections: out of file descriptors or memory",
                      f"{exc}")
        elif isinstance(exc, (ConnectionError, TimeoutError)):
            self.note("connections broken by clients", f"{type(exc).__name__}: {exc}")
        else:
            loop.default_exception_handler(context)


class QuietFilter(logging.Filter):
    """On websockets' logger: a record with a traceback becomes one counted line
    (the trace only with FREEKICK_DEBUG); routine records below WARNING are dropped."""

    def __init__(self, quiet: Quiet):
        super().__init__()
        self.quiet = quiet

    def filter(self, record: logging.LogRecord) -> bool:
        if self.quiet.debug:
            return True
        if record.exc_info:
            exc = record.exc_info[1]
            self.quiet.note(f"websocket errors ({record.getMessage()})",
                            f"{type(exc).__name__}: {exc}")
            return False
        return record.levelno >= logging.WARNING


class Pending:
    """The connections that have not finished their handshake, oldest first."""

    def __init__(self, quiet: Quiet, cap: int = MAX_PENDING):
        self.quiet = quiet
        self.cap = cap
        self.waiting: collections.OrderedDict[object, None] = collections.OrderedDict()

    def add(self, connection: QuietConnection) -> None:
        self.waiting[connection] = None
        while len(self.waiting) > self.cap:
            oldest, _ = self.waiting.popitem(last=False)
            oldest.closed_early = True
            oldest.transport.abort()
            self.quiet.note(f"closed connections that waited for their request "
                            f"({self.cap} may wait at once)", "a new connection came")

    def done(self, connection: QuietConnection) -> None:
        self.waiting.pop(connection, None)


def quiet_connection(pending: Pending) -> type[ServerConnection]:
    """A ServerConnection class bound to this server's Pending and Quiet."""

    class Bound(QuietConnection):
        pass

    Bound.pending = pending
    return Bound


class QuietConnection(ServerConnection):
    pending: Pending

    def connection_made(self, transport) -> None:
        self.closed_early = False  # answered here, or closed to make room
        self.head = False  # a HEAD request, answered as GET without the body
        self._start = b""
        self._method_read = False
        super().connection_made(transport)
        self.pending.add(self)

    def connection_lost(self, exc) -> None:
        self.pending.done(self)
        super().connection_lost(exc)

    def data_received(self, data: bytes) -> None:
        if not self._method_read:
            self._start += data
            if not any(c in self._start for c in b" \n") and len(self._start) < _METHOD_BYTES:
                return  # half a method: wait for the rest
            data, self._start, self._method_read = self._start, b"", True
            method = data.split(b" ", 1)[0]
            if method == b"HEAD":
                self.head = True
                data = b"GET" + data[4:]
            elif method == b"OPTIONS":
                return self._answer("204 No Content")
            elif method != b"GET" and method.isalpha() and method.isupper():
                return self._answer("405 Method Not Allowed")
        super().data_received(data)

    def _answer(self, status: str) -> None:
        self.closed_early = True
        self.transport.write(f"HTTP/1.1 {status}\r\nAllow: {ALLOWED}\r\nContent-Length: 0\r\n"
                             "Connection: close\r\n\r\n".encode())
        self.transport.close()

    async def handshake(self, *args, **kwargs) -> None:
        """websockets' handshake; a client that fails it (closed before its request,
        garbage, half a request) is counted in one line, not logged with a trace.
        Returning leaves the connection not OPEN, so websockets closes it."""
        try:
            await super().handshake(*args, **kwargs)
        except Exception as exc:  # noqa: BLE001 - each is the client's doing, said below
            if not self.closed_early:
                cause = exc.__cause__ or exc
                self.pending.quiet.note(
                    "connections that closed or sent no valid request",
                    f"{type(exc).__name__}: {exc}"
                    + (f" ({type(cause).__name__}: {cause})" if cause is not exc else ""))
        finally:
            self.pending.done(self)


def strip_head_body(connection, request, response: Response) -> Response | None:
    """websockets' process_response: a HEAD gets GET's status and headers only."""
    if getattr(connection, "head", False):
        return Response(response.status_code, response.reason_phrase,
                        Headers(response.headers), b"")
    return None


def refuse_head_upgrade(connection, request):
    if getattr(connection, "head", False) and request.headers.get("Upgrade"):
        return connection.respond(http.HTTPStatus.BAD_REQUEST,
                                  "A websocket opens with GET, not HEAD.\n")
    return None
