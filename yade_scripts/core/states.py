"""The states of a run: one vocabulary for the run's summary, the sweep and the collector.

A run writes its state into ``summary.json`` (``status``) when it ends:

* ``complete``: it sheared to its target;
* ``partial``: it finished before its target (``finish()`` in the shell), and may go on;
* ``stopped``: a signal stopped it after a checkpoint; resume it;
* ``failed``: it diverged (``failure`` says what and when), or the sweep gave it up after
  its last try (``failure`` names the log);
* ``unsteady``: it reached its largest strain still drifting; ``localised``: its flow is
  stationary but not homogeneous (Delta > 0.1). The error-target stop of the quasistatic
  runs ends runs in these two.

A folder without a summary is ``pending`` (not started: no ``params.json``) or
``started`` (running, or its process died: resume it). ``runfolder.RunFolder.state`` gives
a folder's state from its files; nothing else keeps it.

A final state is never run again by a sweep (``--retry-failed`` tries ``failed`` runs
again); the others are resumed, or started.
"""
COMPLETE, PARTIAL, STOPPED, FAILED = "complete", "partial", "stopped", "failed"
UNSTEADY, LOCALISED = "unsteady", "localised"
PENDING, STARTED = "pending", "started"

SUMMARY_STATES = (COMPLETE, PARTIAL, STOPPED, FAILED, UNSTEADY, LOCALISED)
FINAL = frozenset((COMPLETE, FAILED, UNSTEADY, LOCALISED))
ALL = SUMMARY_STATES + (PENDING, STARTED)


def of_summary(summary):
    """The state a ``summary.json`` (a dict) records; summaries from before states were
    recorded: ``stopped`` when they name a signal, else ``complete``."""
    status = summary.get("status")
    if status is None:
        return STOPPED if summary.get("stopped") else COMPLETE
    if status not in ALL:
        raise ValueError(f"unknown run state {status!r} (known: {', '.join(ALL)})")
    return status
