"""What YADE's launcher starts before a session, made safe: by default nothing.

The package's launchers (``capillary_law/safe_launchers.py``) call ``run_servers`` where
stock YADE calls ``yade.remote.runServers``, which opens a Python console (code
execution behind a 6-letter cookie) and an XMLRPC server on every interface. Here:

* by default no server, no listening socket;
* with the explicit opt-in ``WETGRAN_REMOTE_CONSOLE=1``:

  - the Python console on 127.0.0.1 (first free port from 9000). A connection must send
    a 128-bit token (``secrets``) first; a wrong token closes it after a pause; a
    connection from any address that is not loopback is closed before anything is read
    or run. The token is written to a file that only the user can read, whose path is
    printed (job logs may be readable by others);
  - YADE's read-only info server (``yade.remote.InfoProvider``: iteration, plots, pause)
    on 127.0.0.1 (first free port from 21000), which the yade-batch status page reads.
"""
import hmac
import ipaddress
import os
import secrets
import socketserver
import sys
import tempfile
import time

OPT_IN = "WETGRAN_REMOTE_CONSOLE"
LOOPBACK = "127.0.0.1"
TOKEN_BYTES = 16  # 128 bits
WRONG_TOKEN_PAUSE = 2.0  # seconds before a refused connection closes


def opted_in():
    return os.environ.get(OPT_IN, "") == "1"


def run_servers():
    """Start the opted-in servers (see the module); return their (console, info) ports, or None."""
    if not opted_in():
        return None
    from xmlrpc.server import SimpleXMLRPCServer

    from yade import remote
    console = _first_free_port(lambda port: socketserver.ThreadingTCPServer((LOOPBACK, port), _handler(remote)), 9000)
    console.token, console.authenticated = secrets.token_hex(TOKEN_BYTES), []
    path = _write_private(f"wetgran-console-{os.getpid()}.token", console.token)
    remote._runInBackground(console.serve_forever)
    print(f"TCP python prompt on {LOOPBACK}:{console.server_address[1]}; its token is in {path} "
          f"(readable by you only)", file=sys.stderr)
    info = _first_free_port(lambda port: SimpleXMLRPCServer((LOOPBACK, port), logRequests=False, allow_none=True), 21000)
    info.register_instance(remote.InfoProvider())
    remote._runInBackground(info.serve_forever)
    print(f"XMLRPC info provider on http://{LOOPBACK}:{info.server_address[1]}", flush=True)  # yade-batch reads this line
    return console.server_address[1], info.server_address[1]


def _first_free_port(make, first, tries=1000):
    for port in range(first, first + tries):
        try:
            return make(port)
        except OSError:
            continue
    raise RuntimeError(f"no free port on {LOOPBACK} in {first}-{first + tries - 1}")


def _write_private(name, text):
    """Write ``text`` to a new file in the user's runtime folder (or the temporary folder),
    mode 0600, refusing to follow or reuse an existing name."""
    path = os.path.join(os.environ.get("XDG_RUNTIME_DIR") or tempfile.gettempdir(), name)
    if os.path.lexists(path):
        os.remove(path)  # left by an earlier process with the same pid
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
    with os.fdopen(fd, "w") as fh:
        fh.write(text + "\n")
    return path


def _handler(remote):
    """YADE's console handler with a loopback check that holds and a constant-time token check."""

    class Console(remote.PythonConsoleSocketEmulator):
        def setup(self):
            self.allowed = ipaddress.ip_address(self.client_address[0]).is_loopback
            if self.allowed:
                self.request.send(b"Enter token: ")

        def tryLogin(self):
            got = self.request.recv(1024).strip()
            if hmac.compare_digest(got, self.server.token.encode()):
                self.server.authenticated.append(self.client_address)
                self.request.send(b">>> ")
                return True
            time.sleep(WRONG_TOKEN_PAUSE)
            return False

        def handle(self):
            if self.allowed:
                super().handle()

        def finish(self):
            if self.allowed:
                super().finish()

    return Console
