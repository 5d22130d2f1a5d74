"""YADE's launchers, patched so that nothing this package starts listens on the network.

The stock ``yade-double`` starts, before every session, a Python console server (code
execution behind a weak cookie, on all interfaces from port 9000) and an unauthenticated
XMLRPC server (all interfaces, from port 21000); ``yade-double-batch`` serves its status
page, with "Stop" links for every job, on all interfaces from port 9080. The shadow
prefix (``build_plugin.shadow_prefix``) gets copies of both launchers with:

* the servers replaced by ``yade_scripts.remote_console.run_servers``: none by default;
  with ``WETGRAN_REMOTE_CONSOLE=1`` a console bound to 127.0.0.1 with a 128-bit token, and
  the info server on 127.0.0.1;
* the batch status page bound to 127.0.0.1.

The system's and the root's YADE files are never edited. Each replaced text must occur
exactly once in the installed launcher: if a future YADE changes it, the prefix is not
laid out and the set-up stops with a message, instead of running an unpatched launcher.
"""
import os

# launcher role -> [(text in YADE 2025.2.0, replacement)]; the roles' files are Debian's
# yade-double and yade-double-batch, or a source build's bin/yade${SUFFIX}(-batch)
PATCHES = {
    "main": [(
        "\tyade.remote.runServers()\n",
        "\timport yade_scripts.remote_console  # wetgran: no server unless opted in, and loopback only\n"
        "\tyade_scripts.remote_console.run_servers()\n",
    )],
    "batch": [(
        "server=HTTPServer(('',port),HttpStatsServer)",
        "server=HTTPServer(('127.0.0.1',port),HttpStatsServer)  # wetgran: loopback only",
    )],
}
# Names that are links to a patched launcher (by role): what scripts and yade-batch call.
ALIASES = {"yade": "main", "yade-batch": "batch"}
# Debian's launchers, the default YADE's
DEBIAN = {"main": "/usr/bin/yade-double", "batch": "/usr/bin/yade-double-batch"}


class LauncherMismatch(RuntimeError):
    """The installed launcher no longer holds the text a patch replaces."""


def patched(name, text):
    """``text`` of launcher ``name`` with its patches applied; LauncherMismatch if any
    replaced text is not there exactly once."""
    for old, new in PATCHES[name]:
        count = text.count(old)
        if count != 1:
            raise LauncherMismatch(
                f"YADE's launcher {name} holds the text the security patch replaces {count} times, not once: "
                f"{old.strip()!r}. This YADE differs from the one the patch was written for; refusing to run "
                f"it unpatched (it would open network servers). What runs without a launcher (python3 -m "
                f"yade_scripts ..., with YADE's py folder on PYTHONPATH) opens none; for the yade shell and "
                f"yade-batch, add this YADE's texts to PATCHES in capillary_law/safe_launchers.py.")
        text = text.replace(old, new)
    return text


def write_launchers(bindir, launchers=DEBIAN):
    """Patched copies of the ``launchers`` (role -> path) in ``bindir``, under their own
    names (rewritten when YADE's change), and the aliases as links to them."""
    os.makedirs(bindir, exist_ok=True)
    for role in PATCHES:
        with open(launchers[role]) as fh:
            text = patched(role, fh.read())
        target = os.path.join(bindir, os.path.basename(launchers[role]))
        if os.path.islink(target) or not os.path.exists(target) or open(target).read() != text:
            tmp = target + ".tmp"
            with open(tmp, "w") as fh:
                fh.write(text)
            os.chmod(tmp, 0o755)
            os.replace(tmp, target)  # atomic: a job starting now sees the old or the new copy
    for alias, role in ALIASES.items():
        link, name = os.path.join(bindir, alias), os.path.basename(launchers[role])
        if os.path.realpath(link) != os.path.join(os.path.realpath(bindir), name):
            if os.path.lexists(link):
                os.remove(link)
            os.symlink(name, link)
