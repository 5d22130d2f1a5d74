"""Child processes that do not outlive their parent."""
import ctypes
import signal

PR_SET_PDEATHSIG = 1


def die_with_parent():
    """For ``subprocess.Popen(preexec_fn=...)``: the child gets SIGTERM when its parent
    dies (Linux ``prctl``), so a run checkpoints, or a daemon stops, instead of going on
    unwatched."""
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
