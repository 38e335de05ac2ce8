"""Issue 30, the server's small doors: a request path longer than a file name may
be (viser looks it up as a file) is a 404 or a 414, not a 500 with a trace; one
device holds at most MAX_PER_ADDRESS websockets, so one client cannot take all 32
places. Loopback only: the other devices are 127.0.0.2 and 127.0.0.3 (Linux routes
all of 127/8 to the loopback)."""

from __future__ import annotations

import http.client
import socket

import pytest
import viser
from viser_clients import wait_for
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from app.web import origin
from app.web.origin import viser_server


@pytest.fixture
def server():
    server, policy = viser_server("127.0.0.1", 0, verbose=False)
    yield server, policy
    server.stop()


def get(port: int, path: str) -> int:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    try:
        conn.request("GET", path)
        return conn.getresponse().status
    finally:
        conn.close()


@pytest.mark.parametrize("length, status", [(300, 404), (1000, 404), (8000, 414)])
def test_a_long_path_is_not_found_or_too_long_never_a_500(server, capfd, length, status):
    srv, _ = server
    assert get(srv.get_port(), "/" + "a" * length) == status
    assert get(srv.get_port(), "/") == 200  # the page is still served
    err = capfd.readouterr().err
    assert "Traceback" not in err and "File name too long" not in err


def screen(port: int, source: str):
    """A websocket opened from the address source (an address of the loopback)."""
    sock = socket.create_connection(("127.0.0.1", port), timeout=10,
                                    source_address=(source, 0))
    ws = connect(f"ws://127.0.0.1:{port}", sock=sock,
                 subprotocols=[f"viser-v{viser.__version__}"], open_timeout=10)
    ws.recv(timeout=10)  # the state arrives: it is one of the live ones
    return ws


def test_one_device_cannot_take_every_websocket(server):
    srv, policy = server
    port = srv.get_port()
    sockets = []
    try:
        for _ in range(origin.MAX_PER_ADDRESS):
            sockets.append(screen(port, "127.0.0.2"))
        wait_for(lambda: policy.addresses().count("127.0.0.2") == origin.MAX_PER_ADDRESS,
                 20.0, "the device's screens")
        with pytest.raises(InvalidStatus) as refused:
            screen(port, "127.0.0.2")
        assert refused.value.response.status_code == 503
        assert b"from this device" in refused.value.response.body
        sockets.append(screen(port, "127.0.0.3"))  # another device still gets in
        for _ in range(origin.MAX_PER_ADDRESS + 1):  # a proxy's address is not capped
            sockets.append(screen(port, "127.0.0.1"))
        sockets.pop(0).close()
        wait_for(lambda: policy.addresses().count("127.0.0.2") < origin.MAX_PER_ADDRESS,
                 20.0, "a place freed")
        sockets.append(screen(port, "127.0.0.2"))
    finally:
        for ws in sockets:
            ws.close()
