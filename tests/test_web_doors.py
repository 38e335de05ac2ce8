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


def test_a_notice_for_a_screen_that_has_gone_is_not_queued(monkeypatch):
    """A video job can outlive its screen (a tablet closed mid-measurement): its
    "Cannot measure" was queued on the closed connection, and viser said so with a
    UserWarning and a source line in the log. viser warns once per connection, so
    the test counts what is queued, not the warnings."""
    import threading

    from viser_clients import connect_clients

    from app.gui.main import build_app

    srv = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = build_app(srv, "default", start=False)
    stop = threading.Event()
    queued: list[str] = []
    try:
        ws = connect_clients(srv.get_port(), 1, stop)[0]
        wait_for(lambda: srv.get_clients(), 20.0, "the screen")
        client = next(iter(srv.get_clients().values()))
        monkeypatch.setattr(client, "add_notification",
                            lambda title, body, **kw: queued.append(title))
        app.coaching.video.notify_client(client, "Still here", "the screen is open")
        assert queued == ["Still here"]
        ws.socket.shutdown(socket.SHUT_RDWR)  # gone without a goodbye
        wait_for(lambda: not srv.get_clients(), 20.0, "the screen gone")
        app.coaching.video.notify_client(client, "Cannot measure", "the ball was not found")
        app.coaching.video.notify_client(None, "Saved", "to every screen left: none")
    finally:
        stop.set()
        app.stop()
        srv.stop()
    assert queued == ["Still here"]


def test_a_device_has_one_spelling():
    assert origin.normal_host("::ffff:127.0.0.1") == "127.0.0.1"  # a dual-stack socket's
    assert origin.normal_host("::1") == "::1"
    assert origin.normal_host("0:0:0:0:0:0:0:1") == "::1"
    assert origin.normal_host("192.168.1.20") == "192.168.1.20"
    assert origin.normal_host("not an address") == "not an address"
