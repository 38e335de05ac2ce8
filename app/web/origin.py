"""The websocket's Origin check, and a cap on open websockets. A browser sends the
Origin of the page that opens a websocket, and a page from another site (or another
local port) would otherwise drive the app: viser 1.1.1 accepts any Origin. Only
the server's own addresses pass: the loopback, the address it is bound to and, when
bound to every interface, this computer's own addresses and names, each on the
server's port. A handshake
without an Origin comes from a program, not a page, and Origin cannot stop those.

viser builds its websockets server in its own thread and has no hook for it, so
`viser_server` hands it a `serve` that adds a `process_request` check, for the
duration of the constructor only."""

from __future__ import annotations

import contextlib
import http
import ipaddress
import logging
import socket
import threading
from collections.abc import Callable, Iterable, Iterator
from urllib.parse import urlsplit

import viser
import websockets.asyncio.server as ws_server

from app.web import quiet
from app.web import viser_internals as vi
from app.web.access import AccessCode

WILDCARDS = ("0.0.0.0", "::", "")
# Every screen holds a websocket, its buffers and a share of each broadcast: a squad
# and its coaches is about 30; more is a script opening sockets.
MAX_CLIENTS = 32
# One address may hold this many of them: one tablet's tabs, not every place (issue
# 30: one client took all 32). The loopback's own 127.0.0.1 and ::1 are exempt: a
# reverse proxy in front (README, "From a tablet") brings every screen from there.
MAX_PER_ADDRESS = 8
PROXY_ADDRESSES = ("127.0.0.1", "::1")
# A request path longer than this is answered 414: viser looks a path up as a file,
# and one longer than the system's name limit was a 500 with a trace in the log.
MAX_PATH_CHARS = 2048
_PATCH_LOCK = threading.Lock()


def is_own_ip(address: str) -> bool:
    """Whether an IP address belongs to this computer: a socket can bind to it."""
    try:
        ip = ipaddress.ip_address(address)
    except ValueError:
        return False
    if ip.is_loopback:
        return True
    family = socket.AF_INET6 if ip.version == 6 else socket.AF_INET
    try:
        with socket.socket(family, socket.SOCK_STREAM) as sock:
            sock.bind((address, 0))
        return True
    except OSError:
        return False


class OriginPolicy:
    def __init__(self, host: str, port: int = 0, extra_origins: Iterable[str] = ()):
        self.host = host
        self.port = port  # set to the bound port once the server runs
        self.extra = {o.rstrip("/").lower() for o in extra_origins}
        self._ips: dict[str, bool] = {}
        self.refused = 0
        self.noise = quiet.Quiet()  # what clients did that is said once a while (app/web/quiet.py)
        self.live: Callable[[], int] = lambda: 0  # open websockets, set once the server runs
        # Their remote addresses, set once the server runs.
        self.addresses: Callable[[], list[str]] = lambda: []
        names = {"localhost"}
        if host in WILDCARDS:
            hostname = socket.gethostname().lower()
            names |= {hostname, f"{hostname}.local", socket.getfqdn().lower()}
        else:
            names.add(host.lower().strip("[]"))
        self.names = names

    def _own_ip(self, address: str) -> bool:
        if address not in self._ips:
            self._ips[address] = is_own_ip(address)
        return self._ips[address]

    def allows(self, origin: str | None) -> bool:
        if origin is None:
            return True
        origin = origin.strip()
        if origin.rstrip("/").lower() in self.extra:
            return True
        try:
            parts = urlsplit(origin)
            port = parts.port or {"http": 80, "https": 443}.get(parts.scheme)
        except ValueError:  # a malformed port
            return False
        host = (parts.hostname or "").lower()
        if parts.scheme not in ("http", "https") or not host or port != self.port:
            return False
        if host in self.names:
            return True
        try:
            ip = ipaddress.ip_address(host)
        except ValueError:
            return False  # another site's name, or one that only resolves here (rebinding)
        if ip.is_loopback:
            return True
        if self.host in WILDCARDS:
            return self._own_ip(host)
        return host == self.host.strip("[]").lower()

    def process_request(self, connection, request):
        """websockets' hook: refuse the handshake (403) before any state is sent."""
        if request.headers.get("Upgrade", "").lower() != "websocket":
            return None  # the page itself and its files
        if not self.allows(request.headers.get("Origin")):
            self.refused += 1
            return connection.respond(http.HTTPStatus.FORBIDDEN,
                                      "Origin not allowed: open the app from its own address.\n")
        if self.live() >= MAX_CLIENTS:
            self.refused += 1
            return connection.respond(http.HTTPStatus.SERVICE_UNAVAILABLE,
                                      f"{MAX_CLIENTS} screens are connected; close one first.\n")
        address = remote_host(connection)
        if address is not None and address not in PROXY_ADDRESSES and \
                self.addresses().count(address) >= MAX_PER_ADDRESS:
            self.refused += 1
            return connection.respond(http.HTTPStatus.SERVICE_UNAVAILABLE,
                                      f"{MAX_PER_ADDRESS} screens are open from this device; "
                                      "close one first.\n")
        return None


def remote_host(connection) -> str | None:
    """The address a connection comes from, or None when the socket does not say."""
    try:
        peer = connection.remote_address
    except (AttributeError, OSError):
        return None
    return normal_host(str(peer[0])) if isinstance(peer, tuple) and peer else None


def normal_host(address: str) -> str:
    """One spelling per device: an IPv4 address seen through a dual-stack socket
    ('::ffff:127.0.0.1', a proxy's when bound to '::') as the IPv4 address itself."""
    try:
        ip = ipaddress.ip_address(address.split("%")[0])
    except ValueError:
        return address
    mapped = getattr(ip, "ipv4_mapped", None)
    return str(mapped) if mapped is not None else str(ip)


def path_problem(connection, request):
    """414 for a request path over MAX_PATH_CHARS, else None."""
    if len(request.path) > MAX_PATH_CHARS:
        return connection.respond(http.HTTPStatus.REQUEST_URI_TOO_LONG,
                                  f"The address is over {MAX_PATH_CHARS} characters.\n")
    return None


@contextlib.contextmanager
def _checked_serve(policy: OriginPolicy, access: AccessCode | None = None) -> Iterator[None]:
    original = ws_server.serve
    logger = logging.Logger("freekick.websockets")  # this server's own, not the root's
    logger.addFilter(quiet.QuietFilter(policy.noise))
    pending = quiet.Pending(policy.noise, quiet.pending_cap())

    def serve(handler, *args, process_request=None, **kwargs):
        def check(connection, request):
            refused = quiet.refuse_head_upgrade(connection, request)
            if refused is not None:
                return refused
            if access is not None:  # the access code first: no code, nothing else is said
                refused = access.process_request(connection, request)
                if refused is not None:
                    return refused
            refused = policy.process_request(connection, request) or path_problem(
                connection, request)
            if refused is not None or process_request is None:
                return refused
            try:
                response = process_request(connection, request)
            except OSError:  # viser's file lookup: a name the system refuses is no file
                response = connection.respond(http.HTTPStatus.NOT_FOUND, "Not found.\n")
            if access is not None and response is not None:
                access.decorate(request, response)
            return response

        kwargs.update(create_connection=quiet.quiet_connection(pending), logger=logger,
                      process_response=quiet.strip_head_body)
        return original(handler, *args, process_request=check, **kwargs)

    with _PATCH_LOCK:
        ws_server.serve = serve
        try:
            yield
        finally:
            ws_server.serve = original


def viser_server(host: str, port: int, extra_origins: Iterable[str] = (),
                 access: AccessCode | None = None,
                 **kwargs) -> tuple[viser.ViserServer, OriginPolicy]:
    """A ViserServer whose websocket refuses foreign Origins and, with an access
    code (app/web/access.py), every request without it, and that stays quiet under
    abuse (app/web/quiet.py); and its Origin policy (`policy.noise` counts the abuse)."""
    policy = OriginPolicy(host, port, extra_origins)
    with _checked_serve(policy, access):
        # The constructor starts the server thread and waits until it listens, so
        # the wrapped serve is the one it calls.
        server = viser.ViserServer(host=host, port=port, **kwargs)
    policy.port = server.get_port()
    if access is not None:
        access.port = policy.port
    policy.live = vi.live_connections(server)
    live_addresses = vi.live_addresses(server)
    policy.addresses = lambda: [normal_host(a) for a in live_addresses()]
    loop = vi.event_loop(server)
    if loop is not None:  # accept() out of descriptors: one line a while, not a trace a second
        loop.call_soon_threadsafe(loop.set_exception_handler, policy.noise.exception_handler)
    return server, policy
