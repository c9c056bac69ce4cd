"""`isoink view`'s server against raw sockets: the token, the Host and Origin checks, bounded
bodies, garbage, a client that stops reading or stops sending half way, and scenes that try to
read files the opened scene does not name. After each, the server must still answer a good
request. ISOINK_BINARY is the CLI, ISOINK_SOURCE_DIR the tree."""
import json
import os
import socket
import subprocess
import time
import urllib.error
import urllib.request

import pytest

SOURCE = os.environ.get("ISOINK_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("ISOINK_BINARY", os.path.join(SOURCE, "build", "isoink"))
DEMO = os.path.join(SOURCE, "data", "scenes", "demo.json")


@pytest.fixture(scope="module")
def server():
    proc = subprocess.Popen([BINARY, "view", DEMO, "--no-browser", "-q", "--set", "image.width=256",
                             "--set", "image.height=256"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    url = proc.stdout.readline().strip()
    assert url.startswith("http://127.0.0.1:"), proc.stderr.read()
    host_port = url.split("/")[2]
    port = int(host_port.split(":")[1])
    token = url.split("t=")[1]
    yield {"proc": proc, "port": port, "token": token, "base": "http://" + host_port}
    proc.terminate()
    assert proc.wait(10) in (0, -15)


def raw(port, data, read=True, timeout=10):
    """Sends bytes, returns what comes back until the server closes (or the timeout)."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        s.sendall(data)
        if not read:
            return b""
        out = b""
        try:
            while True:
                chunk = s.recv(65536)
                if not chunk:
                    break
                out += chunk
        except socket.timeout:
            pass
        return out


def request(port, path, host=None, headers=(), method="GET", body=b""):
    host = host or f"127.0.0.1:{port}"
    lines = [f"{method} {path} HTTP/1.1", f"Host: {host}", "Connection: close",
             f"Content-Length: {len(body)}", *headers, "", ""]
    return raw(port, "\r\n".join(lines).encode() + body)


def status(reply):
    return int(reply.split(b" ", 2)[1]) if reply.startswith(b"HTTP/1.1 ") else None


def healthy(server):
    r = request(server["port"], f"/api/scene?t={server['token']}")
    assert status(r) == 200, r[:200]
    assert server["proc"].poll() is None


def post(server, path, body):
    """A JSON POST through urllib: (status, headers, bytes), errors included."""
    req = urllib.request.Request(f"{server['base']}{path}?t={server['token']}",
                                 data=json.dumps(body).encode(),
                                 headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=60) as r:
            return r.status, r.headers, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers, e.read()


def frame(server, scene, draft=True, fmt=""):
    return post(server, "/api/frame",
                {"scene": scene, "draft": draft, "client": "sockets", "format": fmt})


def test_the_token_host_and_origin_are_checked(server):
    p, t = server["port"], server["token"]
    assert status(request(p, "/api/scene")) == 403
    assert status(request(p, "/api/scene?t=" + "0" * 32)) == 403
    assert status(request(p, "/api/scene", headers=[f"X-Isoink-Token: {t}"])) == 200
    # DNS rebinding: a name that is not localhost or an IP literal, or another port.
    r = request(p, f"/api/scene?t={t}", host=f"evil.example:{p}")
    assert status(r) == 403 and b"Host" in r
    assert status(request(p, f"/api/scene?t={t}", host=f"localhost:{p}")) == 200
    assert status(request(p, f"/api/scene?t={t}", host=f"127.0.0.1:{p + 1}")) == 403
    # Cross-site requests.
    r = request(p, f"/api/scene?t={t}", headers=["Origin: http://evil.example"])
    assert status(r) == 403 and b"Origin" in r
    assert status(request(p, f"/api/scene?t={t}", headers=[f"Origin: http://127.0.0.1:{p}"])) == 200
    # The page carries the token into its script and style links, under a strict CSP.
    page = request(p, f"/?t={t}")
    assert status(page) == 200 and f"view.js?t={t}".encode() in page
    assert b"Content-Security-Policy: default-src 'self'" in page
    healthy(server)


def test_garbage_large_bodies_and_bad_json_are_refused_and_the_server_goes_on(server):
    p, t = server["port"], server["token"]
    raw(p, b"\x00\xff\xfe GARBAGE \r\n\r\n\r\n", timeout=8)
    raw(p, b"GET /" + b"a" * 20000 + b" HTTP/1.1\r\n\r\n", timeout=8)
    raw(p, b"GET / HTTP/1.1\r\n" + b"X: " + b"b" * 20000 + b"\r\n\r\n", timeout=8)
    big = b"{" + b" " * (3 << 20) + b"}"
    r = request(p, f"/api/frame?t={t}", method="POST", body=big)
    assert status(r) in (413, 400, None)  # refused, or the connection closed
    r = request(p, f"/api/frame?t={t}", method="POST", body=b"{not json")
    assert status(r) == 400 and b"not JSON" in r
    r = request(p, f"/api/frame?t={t}", method="POST", body=b"[1, 2]")
    assert status(r) == 400
    healthy(server)


def test_a_client_that_stops_reading_or_sending_does_not_stop_the_others(server):
    p, t = server["port"], server["token"]
    scene = json.loads(request(p, f"/api/scene?t={t}").split(b"\r\n\r\n", 1)[1])["scene"]
    # Stops sending half way through its headers, and stays.
    slow = socket.create_connection(("127.0.0.1", p))
    slow.sendall(b"POST /api/frame HTTP/1.1\r\nHost: 127.0.0.1\r\n")
    # Asks for a full frame, then never reads it.
    deaf = socket.create_connection(("127.0.0.1", p))
    deaf.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    body = json.dumps({"scene": scene, "draft": False, "client": "deaf"}).encode()
    deaf.sendall(f"POST /api/frame?t={t} HTTP/1.1\r\nHost: 127.0.0.1:{p}\r\n"
                 f"Content-Length: {len(body)}\r\n\r\n".encode() + body)
    start = time.time()
    code, headers, data = frame(server, scene)
    assert code == 200 and data[:2] == b"\xff\xd8", (code, data[:200])  # a JPEG draft
    assert time.time() - start < 30
    # Closes mid-render.
    gone = socket.create_connection(("127.0.0.1", p))
    gone.sendall(f"POST /api/frame?t={t} HTTP/1.1\r\nHost: 127.0.0.1:{p}\r\n"
                 f"Content-Length: {len(body)}\r\n\r\n".encode() + body)
    gone.close()
    slow.close()
    deaf.close()
    healthy(server)


def test_scenes_that_name_other_files_are_refused(server):
    p, t = server["port"], server["token"]
    scene = json.loads(request(p, f"/api/scene?t={t}").split(b"\r\n\r\n", 1)[1])["scene"]
    other = json.loads(json.dumps(scene))
    other["volumes"]["dose"] = {"file": "/etc/passwd"}
    code, _, data = frame(server, other)
    assert code == 400 and b"reads only the files the opened scene names" in data
    other = json.loads(json.dumps(scene))
    other["structures"] = {"file": "/etc/hostname"}
    code, _, data = frame(server, other)
    assert code == 400 and b"structures.file" in data
    # A bad edit names its key, as the parser does.
    other = json.loads(json.dumps(scene))
    other["surfaces"][0]["texture"]["no_such_key"] = 1
    code, _, data = frame(server, other)
    assert code == 400 and b"no_such_key" in data
    healthy(server)


def test_frames_as_png_and_jpeg(server):
    p, t = server["port"], server["token"]
    scene = json.loads(request(p, f"/api/scene?t={t}").split(b"\r\n\r\n", 1)[1])["scene"]
    code, headers, png = frame(server, scene, draft=False)
    assert code == 200 and png[:8] == b"\x89PNG\r\n\x1a\n"
    info = json.loads(headers["X-Isoink-Info"])
    assert info["width"] == 256 and not info["draft"]
    code, headers, jpg = frame(server, scene, draft=True)
    assert code == 200 and jpg[:2] == b"\xff\xd8"
    assert json.loads(headers["X-Isoink-Info"])["width"] == 64
    code, _, data = frame(server, scene, draft=True, fmt="gif")
    assert code == 400 and b"png or jpeg" in data


def test_exports_at_a_chosen_size(server):
    p, t = server["port"], server["token"]
    scene = json.loads(request(p, f"/api/scene?t={t}").split(b"\r\n\r\n", 1)[1])["scene"]

    def export(fmt, w, h):
        return post(server, "/api/export", {"scene": scene, "format": fmt, "width": w, "height": h})

    code, headers, png = export("png", 200, 120)
    assert code == 200 and png[:8] == b"\x89PNG\r\n\x1a\n"
    assert int.from_bytes(png[16:20], "big") == 200 and int.from_bytes(png[20:24], "big") == 120
    assert "attachment" in headers["Content-Disposition"]
    code, _, svg = export("svg", 200, 120)
    assert code == 200 and b"<svg" in svg[:400] and b"<image" in svg
    code, _, pdf = export("pdf", 200, 120)
    assert code == 200 and pdf[:4] == b"%PDF"
    code, _, data = export("gif", 200, 120)
    assert code == 400 and b"png, svg or pdf" in data
    code, _, data = export("png", 100000, 10)
    assert code == 400 and b"16 to 8192" in data
    healthy(server)
