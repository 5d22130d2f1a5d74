"""One direction of imports: the YADE-free core (``yade_scripts/core``) imports neither YADE
nor the analysis package; the driver (``yade_scripts/*.py``) imports the core and YADE,
never ``analysis``; the analysis package imports the core, never YADE. Only entry points
(``yade_scripts/cli``, ``yade_scripts/bench``) compose driver and analysis."""
import os
import subprocess
import sys

import pytest

from tests.conftest import REPO
from tests.imports import imports

# Entry points (``python3 -m yade_scripts`` too) and the core are layers of their own; every
# other module under yade_scripts/ (its packages too, e.g. sweep/) is the driver.
NOT_DRIVER = ("core", "cli", "bench", "__main__")
# Imported first in a subprocess: YADE cannot be imported after it.
NO_YADE = ("import sys\n"
           "class NoYade:\n"
           "    def find_spec(self, name, path=None, target=None):\n"
           "        if name == 'yade' or name.startswith('yade.'):\n"
           "            raise ImportError('YADE is blocked in this test')\n"
           "sys.meta_path.insert(0, NoYade())\n")


def _python(code, tmp_path=None):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path or REPO,
                          env=dict(os.environ, PYTHONPATH=REPO + os.pathsep + os.environ.get("PYTHONPATH", "")))


def _wrong(name, layer, depth=0):
    """Whether the import ``name`` breaks ``layer``'s rule; ``depth``: how many packages deep
    inside its layer the importing file lies (a relative import may climb that far)."""
    top = name.split(".")[0]
    if layer == "driver":
        return top == "analysis"
    if layer == "core":
        return top in ("yade", "analysis", "yade_scripts") or name.startswith("." * (depth + 2))
    return top == "yade" or (top == "yade_scripts" and not name.startswith("yade_scripts.core."))  # analysis


@pytest.mark.yade
def test_the_driver_runs_without_the_analysis_package(tmp_path, cache):
    # analysis made unimportable (sys.modules[name] = None makes every import of it fail):
    # a whole short run, to its summary and figures, and the sweep's modules.
    code = ("import sys\n"
            "sys.modules['analysis'] = None\n"
            + "".join(f"import yade_scripts.{m}\n" for m in _driver()) +
            "from yade_scripts.core.params import ShearParams\n"
            "p = ShearParams(N=64, P_star=1.0, strain=0.4, steady_from=0.1, record_every=0.01, checkpoint_every=0.2,\n"
            "                snapshot_every=0.1, endings=True)\n"
            f"s = yade_scripts.shear.ShearRun.create(p, 'run', cache={cache!r}).run()\n"
            "print('RESULT', s['status'], 'mu_star' in s['values'], sorted(m for m in sys.modules if m.startswith('analysis')))")
    done = _python(code, tmp_path)
    line = next((ln for ln in done.stdout.splitlines() if ln.startswith("RESULT")), None)
    assert line == "RESULT complete True ['analysis']", done.stdout[-2000:] + done.stderr[-2000:]
    assert (tmp_path / "run" / "cost.png").exists() and (tmp_path / "run" / "summary.json").exists()


def _driver():
    return [m for m in _modules("yade_scripts") if m.split(".")[0] not in NOT_DRIVER]


def _modules(folder):
    """Dotted names (relative to ``folder``) of every module under ``folder``, packages included."""
    out = []
    for d, _, files in os.walk(os.path.join(REPO, folder)):
        rel = os.path.relpath(d, os.path.join(REPO, folder))
        prefix = "" if rel == "." else rel.replace(os.sep, ".") + "."
        out += [prefix + f[:-3] for f in files if f.endswith(".py") and f != "__init__.py"]
    return sorted(out)


def test_the_core_needs_neither_yade_nor_the_analysis_package():
    core = _modules(os.path.join("yade_scripts", "core"))
    assert "runfolder.folder" in core  # the packages inside the core are read too
    code = (NO_YADE + "sys.modules['analysis'] = None\n"
            + "".join(f"import yade_scripts.core.{m}\n" for m in core)
            + "print(sorted(m for m in sys.modules if m.split('.')[0] in ('yade', 'analysis')))")
    done = _python(code)
    assert done.returncode == 0 and done.stdout.strip() == "['analysis']", done.stderr[-2000:]


def test_analysis_imports_without_yade():
    # YADE made unimportable: the analysis package (and the core it stands on) must load and
    # pull in no yade module.
    modules = sorted(f[:-3] for f in os.listdir(os.path.join(REPO, "analysis")) if f.endswith(".py"))
    code = (NO_YADE + "".join(f"import analysis.{m}\n" for m in modules if m != "__main__")
            + "print(sorted(m for m in sys.modules if m == 'yade' or m.startswith('yade.')))")
    done = _python(code)
    assert done.returncode == 0 and done.stdout.strip() == "[]", done.stderr[-2000:]


def test_no_import_runs_the_wrong_way_anywhere_in_the_code():
    # What the runs above do not reach (a function never called there) is read here.
    files = [("driver", os.path.join("yade_scripts", *m.split(".")) + ".py") for m in _driver()]
    for layer, folder in (("core", os.path.join("yade_scripts", "core")), ("analysis", "analysis")):
        files += [(layer, os.path.join(folder, *m.split(".")) + ".py") for m in _modules(folder) + ["__init__"]]
    depth = {"core": 2, "analysis": 0, "driver": 1}  # path parts above a file at the top of its layer
    wrong = [(path, name) for layer, path in files for name in imports(os.path.join(REPO, path))
             if _wrong(name, layer, len(os.path.normpath(path).split(os.sep)) - 1 - depth[layer])]
    assert not wrong, wrong
