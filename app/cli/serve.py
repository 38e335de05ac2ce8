"""`freekick serve` and `freekick demo`: start the coaching app (the demo with its
live demo running). Both start the same server, so they share this module."""

from __future__ import annotations

import argparse
import errno
import ipaddress
import os
import signal
import socket
import sys
import time
from pathlib import Path

from app.cli.common import UsageError, add_data_argument, add_scenario_argument, int_in
from app.web import access
from app.web.access import ENV_VAR, MAX_FILE_BYTES


def add_parser(sub) -> None:
    srv = sub.add_parser("serve", help="start the coaching app (the default command)")
    add_serve_arguments(srv)
    srv.set_defaults(run=run_serve)
    demo = sub.add_parser("demo", help="start the app with the live demo running: famous "
                                       "free kicks rebuilt in the model, then live solves")
    add_serve_arguments(demo)
    demo.set_defaults(run=run_demo)


def add_serve_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenario_argument(parser, "shipped name or JSON path")
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to bind; 0.0.0.0 serves tablets on the same network")
    parser.add_argument("--port", type=int_in(1, 65535, "a port number"), default=8080,
                        help="the port to serve on")
    code = parser.add_mutually_exclusive_group()
    code.add_argument("--access-code", metavar="CODE",
                      help="the code every screen needs (default: $FREEKICK_ACCESS_CODE, else "
                           "a random one when bound to anything but this computer's loopback; "
                           "none on loopback). Other users see it in `ps`: prefer the file "
                           "or the variable")
    code.add_argument("--access-code-file", metavar="PATH",
                      help="read the access code from the first line of this file")
    add_data_argument(parser)


def run_serve(args: argparse.Namespace) -> int:
    return serve(scenario_name=args.scenario, host=args.host, port=args.port,
                 access_code=code_from(args.access_code, args.access_code_file),
                 data=args.data)


def run_demo(args: argparse.Namespace) -> int:
    return serve(scenario_name=args.scenario, host=args.host, port=args.port,
                 access_code=code_from(args.access_code, args.access_code_file),
                 data=args.data, demo=True)


def check_code(code: str, where: str = "--access-code") -> str:
    """app/web/access.py's check, its error worded for the command line."""
    try:
        return access.check_code(code, where)
    except access.AccessCodeError as exc:
        raise UsageError(str(exc)) from None


def code_from(code: str | None, code_file: str | None,
              environ: dict | None = None) -> str | None:
    """The access code from --access-code, else --access-code-file (its first line),
    else $FREEKICK_ACCESS_CODE; None when none is given. Checked as --access-code is."""
    env = os.environ if environ is None else environ
    if code is not None:
        return check_code(code, "--access-code")
    if code_file is not None:
        path = Path(code_file)
        try:
            if path.is_dir():
                raise UsageError(f"--access-code-file {code_file!r} is a folder, not a file")
            if path.exists() and not path.is_file():  # a pipe would be waited on for ever
                raise UsageError(f"--access-code-file {code_file!r} is not a regular file")
            with open(path, "rb") as f:
                data = f.read(MAX_FILE_BYTES + 1)
        except OSError as exc:
            raise UsageError(f"--access-code-file {code_file!r} cannot be read: "
                             f"{exc.strerror or exc}") from None
        if len(data) > MAX_FILE_BYTES:
            raise UsageError(f"--access-code-file {code_file!r} is over {MAX_FILE_BYTES} bytes; "
                             "it should hold the code alone, on one line")
        lines = data.decode("utf-8", "replace").strip().splitlines()
        if not lines:
            raise UsageError(f"--access-code-file {code_file!r} is empty; write the code in it")
        return check_code(lines[0].strip(), f"--access-code-file {code_file!r}")
    given = env.get(ENV_VAR)
    if given is not None and given.strip():
        return check_code(given.strip(), f"${ENV_VAR}")
    return None


class PortTakenError(RuntimeError):
    pass


def resolve_host(host: str) -> tuple[int, tuple]:
    """(address family, socket address) for --host, or a UsageError that says the host
    is bad (not that the port is taken)."""
    if not host or len(host) > 253 or any(c.isspace() for c in host):
        raise UsageError(f"--host {host!r} is not a host name or an IP address")
    try:
        infos = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError, ValueError):
        raise UsageError(f"--host {host!r} is not an address of this computer or a name "
                         "that resolves (try 127.0.0.1, or 0.0.0.0 for every interface)"
                         ) from None
    family, _, _, _, address = infos[0]
    return family, address


def check_port(host: str, port: int) -> None:
    """viser silently moves to the next free port; we would rather say so. A host
    that is not this computer's, or a port that needs root, is said as such.

    SO_REUSEADDR, as the server itself binds (asyncio's create_server sets it on
    POSIX): a port whose last connections wait in TIME_WAIT after a Ctrl-C with a
    browser open is free to serve on at once (it was refused for about a minute);
    one that something listens on still fails, with its one line."""
    family, address = resolve_host(host)
    with socket.socket(family, socket.SOCK_STREAM) as sock:
        if os.name == "posix":  # on Windows it would let two servers share the port
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((address[0], port, *address[2:]))
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise PortTakenError(
                    f"port {port} on {host} is taken ({exc.strerror}); pick another with --port"
                ) from None
            if exc.errno == errno.EADDRNOTAVAIL:
                raise UsageError(f"--host {host!r} is not an address of this computer "
                                 "(`hostname -I` lists them; 0.0.0.0 serves them all)") from None
            if exc.errno == errno.EACCES:
                raise UsageError(f"port {port} needs administrator rights (ports below 1024); "
                                 "pick another with --port") from None
            raise UsageError(f"cannot serve on {host}:{port}: {exc.strerror or exc}") from None


def url_host(host: str) -> str:
    """The host as written in a URL: 'localhost' for the IPv4 loopback (a browser may
    try 127.0.0.1 first for 'localhost', so ::1 stays as it is), IPv6 in brackets."""
    if host in ("127.0.0.1", "localhost"):
        return "localhost"
    return f"[{host}]" if ":" in host else host


def is_loopback(host: str) -> bool:
    """Whether --host binds this computer's loopback only (127.x, ::1, localhost)."""
    _, address = resolve_host(host)
    try:
        return ipaddress.ip_address(address[0]).is_loopback
    except ValueError:
        return False


def lan_address() -> str | None:
    """This computer's address on its network, as a tablet would reach it: the
    source address of a route out (a UDP connect sends nothing)."""
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            sock.connect(("10.255.255.255", 1))
            address = sock.getsockname()[0]
    except OSError:
        return None
    return None if address.startswith("127.") or address == "0.0.0.0" else address


def serve(scenario_name: str, host: str, port: int, access_code: str | None = None,
          data: str | None = None, demo: bool = False) -> int:
    """demo: start the live demo (app/gui/demo.py) once the app is up (`freekick demo`)."""
    from physics.scenario import load

    load(scenario_name)  # a bad scenario fails here, before any server starts
    from app.cli.common import open_db
    from app.web.access import AccessCode, new_code

    if access_code is not None:
        check_code(access_code)
    try:
        check_port(host, port)
    except PortTakenError as exc:
        raise UsageError(str(exc)) from None
    # Anything but loopback is a network others share: a code, made here unless given.
    if access_code is None and not is_loopback(host):
        access_code = new_code()
    squad = open_db(argparse.Namespace(data=data), "auto")  # a bad one: one line, exit 2
    from app.gui.main import build_app
    from app.web.origin import viser_server

    access = AccessCode(access_code, port) if access_code is not None else None
    # The websocket takes only pages from this server's own addresses (app/web/origin.py),
    # and with a code every request needs it (app/web/access.py).
    server, _ = viser_server(host, port, access=access, verbose=False)
    if server.get_port() != port:
        server.stop()
        squad.close()
        raise UsageError(f"port {port} is taken; pick another with --port")
    shown = url_host(host)
    if host in ("0.0.0.0", "::", ""):
        shown = lan_address() or url_host(socket.gethostname())
    join = access.join_url(shown) if access is not None else f"http://{shown}:{port}"
    # Returns at once: the opening kick is drawn from its record while the kernels
    # compile in a child process (app/gui/warmup.py), so the page is live meanwhile.
    app = build_app(server, scenario_name, squad=squad, join_url=join if access else None,
                    wait=False, warm_in_child=True)
    if demo:
        app.controls.on_demo(None)  # as if Demo were pressed: every screen sees it
    print(f"freekick: open {join} (Ctrl-C stops)", flush=True)
    if not app.worker.ready.is_set():
        print("freekick: getting the solver ready in the background (about 30 s on first "
              "start; the page shows the solved kick meanwhile)", file=sys.stderr, flush=True)
    print(f"freekick: squad database {squad.path}" + (
        " (read-only: the Squad panel shows it; nothing new is saved)" if squad.read_only
        else ""), flush=True)
    if access is not None:
        print("freekick: every screen needs the access code: open the address above (the "
              "coach's screen shows it as a QR code under Join from a tablet)", flush=True)
    def interrupt(signum, frame):
        raise KeyboardInterrupt

    # Ctrl-C even when started from a shell that ignores SIGINT in the background,
    # and a clean stop on SIGTERM (a service manager, a test harness).
    signal.signal(signal.SIGINT, interrupt)
    signal.signal(signal.SIGTERM, interrupt)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        print("\nfreekick: stopping", file=sys.stderr)
    finally:
        app.stop()
        server.stop()
        squad.close()
    return 0
