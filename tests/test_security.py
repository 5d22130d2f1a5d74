"""What the package's launchers open on the network: nothing by default, loopback only when
opted in (issue: yade-batch and the yade launcher exposed a code-executing console on all
interfaces). Every connection made here goes to 127.0.0.1."""
import os
import shutil
import socket
import stat
import subprocess
import sys
import time

import pytest

from tests.sockets import is_loopback, listening, process_tree
from yade_scripts import remote_console

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "capillary_law"))
import safe_launchers  # noqa: E402

pytestmark = pytest.mark.yade

BIN = os.path.join(os.environ.get("YADE_PREFIX", ""), "bin")
# Launchers by name, as a user types them inside capillary_law/yade-env (its PATH decides).
WAITER = """
import os, time
open({ready!r}, "w").close()
deadline = time.time() + 120  # bounded: the test creates the go file long before
while not os.path.exists({go!r}) and time.time() < deadline:
    time.sleep(0.05)
"""


def _sockets_while_running(cmd, tmp_path, env=None, inspect=None):
    """Start ``cmd`` (whose script is WAITER), wait until it is ready, read the listening
    sockets of its whole process tree (and call ``inspect(proc, sockets)``), then let it end."""
    ready, go = tmp_path / "ready", tmp_path / "go"
    script = tmp_path / "wait.py"
    script.write_text(WAITER.format(ready=str(ready), go=str(go)))
    proc = subprocess.Popen([c if c != "SCRIPT" else str(script) for c in cmd], cwd=tmp_path,
                            env=dict(os.environ, **(env or {})), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    try:
        deadline = time.time() + 180
        while not ready.exists():
            assert proc.poll() is None and time.time() < deadline, proc.communicate()[0][-3000:]
            time.sleep(0.1)
        time.sleep(1.0)  # the launcher's servers, had it any, start before the script
        found = listening(process_tree(proc.pid))
        if inspect:
            inspect(proc, found)
    finally:
        go.touch()
        out = proc.communicate(timeout=120)[0]
    return found, out


def test_yade_launcher_opens_no_socket(tmp_path):
    found, out = _sockets_while_running(["yade-double", "-n", "-x", "SCRIPT"], tmp_path)
    assert found == [], out[-2000:]
    assert "TCP python prompt" not in out and "XMLRPC" not in out


def test_plain_python_route_opens_no_socket(tmp_path):
    (tmp_path / "route.py").write_text("import yade\n" + WAITER.format(ready=str(tmp_path / "ready"),
                                                                   go=str(tmp_path / "go")))
    found, out = _sockets_while_running([sys.executable, str(tmp_path / "route.py")], tmp_path)
    assert found == [], out[-2000:]


def test_batch_job_listens_on_loopback_only(tmp_path):
    table = tmp_path / "one.table"
    table.write_text("description x\nfirst 1\n")
    (tmp_path / "logs").mkdir()
    cmd = ["yade-batch", "--log", str(tmp_path / "logs" / "@.log"), str(table), "SCRIPT"]
    found, out = _sockets_while_running(cmd, tmp_path)
    assert found, out[-2000:]  # the status page (its jobs open nothing: see below)
    assert all(is_loopback(addr) for _, _, addr, _ in found), found
    batch_pid = {pid for pid, *_ in found}
    assert len(batch_pid) == 1  # one process listens: yade-batch itself, not its job
    logs = list((tmp_path / "logs").glob("*.log"))
    assert logs and "XMLRPC info provider" not in logs[0].read_text()


def test_opt_in_console_is_loopback_only_and_needs_its_token(tmp_path):
    done = {}

    def talk(proc, found):
        assert len(found) == 2 and all(str(addr) == "127.0.0.1" for _, _, addr, _ in found), found
        token_file = os.path.join(os.environ.get("XDG_RUNTIME_DIR") or "/tmp", f"wetgran-console-{proc.pid}.token")
        assert stat.S_IMODE(os.stat(token_file).st_mode) == 0o600
        token = open(token_file).read().strip()
        assert len(bytes.fromhex(token)) * 8 >= 128
        ports = sorted(port for *_, port in found)
        console = ports[0]  # from 9000; the info server's from 21000
        done["wrong"] = _converse(console, "0" * len(token), RAN_LINE)
        done["right"] = _converse(console, token, RAN_LINE)

    _sockets_while_running(["yade-double", "-n", "-x", "SCRIPT"], tmp_path,
                           env={remote_console.OPT_IN: "1"}, inspect=talk)
    assert RAN not in done["wrong"] and RAN in done["right"]


# A line whose output can only come from running it (not from an echo, a port or an address).
RAN_LINE, RAN = "print('ran-' + str(6 * 7))", "ran-42"


def _converse(port, token, line):
    with socket.create_connection(("127.0.0.1", port), timeout=20) as s:
        s.recv(100)  # the prompt
        s.sendall(token.encode() + b"\n")
        time.sleep(0.3)
        s.sendall(line.encode() + b"\n")
        got = b""
        try:
            while RAN.encode() not in got:
                chunk = s.recv(4096)
                if not chunk:
                    break  # closed: a refused token
                got += chunk
        except socket.timeout:
            pass
    return got.decode(errors="replace")


class _Request:
    def __init__(self):
        self.sent, self.read = [], 0

    def send(self, data):
        self.sent.append(data)

    def recv(self, n):
        self.read += 1
        return b"print(1)\n"


def test_console_ignores_connections_not_from_loopback():
    # No traffic to a non-loopback address: the handler is driven by hand with such a peer.
    from yade import remote
    handler = remote_console._handler(remote)
    h = handler.__new__(handler)
    h.client_address, h.request = ("192.0.2.7", 5555), _Request()
    h.server = type("S", (), {"token": "t", "authenticated": []})()
    h.setup()
    h.handle()
    h.finish()
    assert h.request.sent == [] and h.request.read == 0


def test_the_launchers_on_the_path_are_the_patched_ones():
    for name in ("yade", "yade-double", "yade-batch"):
        assert os.path.realpath(shutil.which(name)).startswith(os.path.realpath(BIN) + os.sep), shutil.which(name)


def test_launcher_patch_refuses_a_launcher_it_does_not_know():
    with pytest.raises(safe_launchers.LauncherMismatch, match="refusing to run it unpatched"):
        safe_launchers.patched("main", "#!/usr/bin/python3\nyade.remote.startEverything()\n")
    for role in safe_launchers.PATCHES:
        text = open(os.path.join(BIN, os.path.basename(safe_launchers.DEBIAN[role]))).read()
        assert "wetgran" in text and "runServers()" not in text and "HTTPServer((''," not in text
