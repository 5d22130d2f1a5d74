"""Version-2 sweep folders (the runs' states in ``state/<name>.json``) moved into today's
layout, the state of each run in its own folder."""
import json
import os
import shutil

from .. import states
from .folder import RunFolder
from .schema import PARAMS, V2_STATE


def migrate_sweep_v2(out, names):
    """A sweep folder ``out`` of format 2 kept each run's state in ``state/<name>.json``: its
    tries become the run's ``attempts.json``, a run it had given up gets its failed
    summary, and the state files go. Returns the state folder moved, or None."""
    old = os.path.join(out, V2_STATE)
    if not os.path.isdir(old):
        return None
    for name in names:
        path = os.path.join(old, f"{name}.json")
        if not os.path.exists(path):
            continue
        with open(path) as fh:
            s = json.load(fh)
        folder = RunFolder(os.path.join(out, name))
        if folder.exists(PARAMS) and not folder.attempts():
            for _ in range(int(s.get("tries", 0))):
                folder.record_attempt(started=s.get("started"), host=s.get("host"), worker_pid=s.get("worker_pid"))
        if s.get("status") == "failed" and folder.state() not in states.FINAL:
            params = folder.params() if folder.exists(PARAMS) else {}
            folder.write_summary(dict(params=params, status=states.FAILED, failure=s.get("failure"),
                                      tries=int(s.get("tries", 0))))
    shutil.rmtree(old)
    return old
