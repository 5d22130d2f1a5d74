"""Loaded by every Python process of ``test_write_audit`` (this folder leads its PYTHONPATH):
with ``WETGRAN_AUDIT_LOG`` set, each write under ``WETGRAN_AUDIT_ROOT`` is logged as a JSON
line, with whether a module of ``yade_scripts/core/runfolder/`` was on the call stack.

Writes seen: ``open`` for writing (Python's audit event: ``savefig`` and every other
Python-level open meet it), ``os.replace``/``os.rename``, ``os.remove`` and
``shutil.rmtree``; ``O.save`` and ``h5py.File`` write from C++, so they are wrapped when
their modules are imported.
"""
import importlib.abc
import json
import os
import sys

LOG = os.environ.get("WETGRAN_AUDIT_LOG")
OWNER = os.sep + os.path.join("yade_scripts", "core", "runfolder") + os.sep  # the package, any of its modules
WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_APPEND | os.O_TRUNC


def _through_owner():
    f = sys._getframe(2)
    while f is not None:
        if OWNER in f.f_code.co_filename:
            return True
        f = f.f_back
    return False


def _caller():
    f = sys._getframe(3)
    while f is not None and (f.f_code.co_filename == __file__ or "importlib" in f.f_code.co_filename):
        f = f.f_back
    return f"{f.f_code.co_filename}:{f.f_lineno}" if f is not None else "?"


_busy = False


def _note(event, path):
    global _busy
    if _busy or not isinstance(path, (str, bytes, os.PathLike)):
        return
    path = os.path.realpath(os.fsdecode(path))
    if not path.startswith(ROOT + os.sep):
        return
    _busy = True
    try:
        with open(LOG, "a") as fh:
            fh.write(json.dumps(dict(event=event, path=path, owner=_through_owner(), caller=_caller(),
                                     pid=os.getpid())) + "\n")
    finally:
        _busy = False


def _hook(event, args):
    if event == "open":
        path, mode, flags = args
        if (mode and any(c in mode for c in "wax+")) or (mode is None and flags & WRITE_FLAGS):
            _note(event, path)
    elif event == "os.rename":
        _note("os.replace", args[1])
    elif event in ("os.remove", "shutil.rmtree"):
        _note(event, args[0])


def _wrap_save(module):
    save = module.Omega.save

    def audited_save(self, path, *args, **kwargs):
        _note("O.save", path)
        return save(self, path, *args, **kwargs)
    module.Omega.save = audited_save


def _wrap_h5py(module):
    init = module.File.__init__

    def audited_init(self, name, mode="r", *args, **kwargs):
        if mode != "r":
            _note("h5py.File", name)
        init(self, name, mode, *args, **kwargs)
    module.File.__init__ = audited_init


WRAPS = {"yade.wrapper": _wrap_save, "h5py": _wrap_h5py}


class _Wrapper(importlib.abc.MetaPathFinder):
    """Finds the modules of WRAPS as the other finders do, and wraps them once loaded."""

    def find_spec(self, name, path=None, target=None):
        if name not in WRAPS:
            return None
        for finder in sys.meta_path:
            if finder is self or not hasattr(finder, "find_spec"):
                continue
            spec = finder.find_spec(name, path, target)
            if spec is not None:
                break
        else:
            return None
        run = spec.loader.exec_module

        def exec_module(module):
            run(module)
            WRAPS[name](module)
        spec.loader.exec_module = exec_module
        return spec


if LOG:
    ROOT = os.path.realpath(os.environ["WETGRAN_AUDIT_ROOT"])
    sys.addaudithook(_hook)
    sys.meta_path.insert(0, _Wrapper())
