"""The ``wetgran`` command (``yade_scripts.cli.wetgran``) and the package as pip installs it
(``pyproject.toml``): every command reaches a module that exists, errors are one line, the
YADE commands say how to get YADE where there is none, and a fresh virtual environment with
the package installed from a copy of the checkout writes a stored run's report with the
package's data found through ``importlib.resources`` (not the checkout's paths)."""
import importlib.util
import os
import subprocess
import sys

import pytest

from tests.conftest import REPO, copy_parts
from yade_scripts.cli import run as run_cli
from yade_scripts.cli import wetgran
from yade_scripts.core import data, registry


def test_every_command_reaches_a_module_and_is_listed(capsys):
    for name, c in wetgran.COMMANDS.items():
        modules = [c.module.format(b) for b in wetgran.BENCHES] if name == "bench" else [c.module]
        for m in modules:
            assert importlib.util.find_spec(m) is not None, (name, m)
    with pytest.raises(SystemExit):
        wetgran.main(["--help"])
    listed = capsys.readouterr().out
    assert all(f"    {name} " in listed for name in list(wetgran.COMMANDS) + ["env"])


def test_the_package_data_are_the_checkouts_files():
    # the links in yade_scripts/core/plugin_lists are the plugin's own lists
    for name in ("StressParts.def", "BridgeModelRegistry.def"):
        assert os.path.samefile(data.plugin_list(name), os.path.join(REPO, "capillary_law", "src", name))
    assert os.path.samefile(data.tables(), os.path.join(REPO, "yade_scripts", "tables"))
    assert registry.STRESS_PARTS[0] and "maugis" in registry.FORCE_MODELS


def test_a_yade_command_without_yade_says_how_to_get_it(monkeypatch):
    monkeypatch.setattr(wetgran, "has_yade", lambda: False)
    with pytest.raises(SystemExit) as e:
        wetgran.main(["demo"])
    assert "capillary_law/yade-env python3 -m yade_scripts demo" in str(e.value) and "\n" not in str(e.value)


def test_an_error_inside_a_command_is_one_line(monkeypatch, capsys):
    def fails(*a, **k):
        raise ValueError("the table has no line 7")
    monkeypatch.setattr(wetgran.runpy, "run_module", fails)
    assert wetgran.main(["check", "x.table"]) == 1
    assert capsys.readouterr().err == "wetgran check: ValueError: the table has no line 7\n"


@pytest.mark.filterwarnings("ignore:.* found in sys.modules")  # modules imported before (this file, earlier tests): runpy runs them again
def test_a_commands_usage_names_it_as_it_was_called(capsys):
    """Through wetgran, ``wetgran COMMAND``; as a module, its module form."""
    for command in ("run", "card", "plan", "reference", "sweep", "report", "finite-size"):
        assert wetgran.main([command, "--help"]) == 0
        assert capsys.readouterr().out.startswith(f"usage: wetgran {command} ["), command
    from yade_scripts.cli import card
    with pytest.raises(SystemExit):
        card.main(["--help"])
    assert capsys.readouterr().out.startswith("usage: python3 -m yade_scripts.cli.card [")


def test_a_run_takes_its_parameters_as_a_tables_cells():
    p = run_cli.parse(["N=64", "I=0.1", "P_star=inf", "force_model='maugis'", "strain=0.5"])
    assert (p.N, p.I, p.P_star, p.strain) == (64, 0.1, float("inf"), 0.5)
    with pytest.raises(ValueError) as e:
        run_cli.parse(["N=abc", "I", "I=-1"])
    assert "N=abc: NameError" in str(e.value) and "'I' is not NAME=VALUE" in str(e.value)
    with pytest.raises(ValueError, match="I = -1"):
        run_cli.parse(["I=-1"])


SOURCES = ("pyproject.toml", "README.md", "yade_scripts", "analysis", os.path.join("capillary_law", "src"))


@pytest.mark.skipif(importlib.util.find_spec("setuptools") is None or importlib.util.find_spec("pip") is None,
                    reason="needs pip and setuptools (the YADE environment has them)")
def test_pip_installs_the_package_and_its_report_runs_outside_the_checkout(tmp_path):
    # A copy of what the package is built from (pip builds a local folder in place), a venv
    # seeing the system's numpy/pandas/... (no registry here), the package installed without
    # YADE's path: `wetgran report` on a run the package ships, from another folder.
    src = tmp_path / "src"
    copy_parts(src, SOURCES)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", "--system-site-packages", str(venv)], check=True)
    py = str(venv / "bin" / "python")
    subprocess.run([py, "-m", "pip", "install", "-q", "--no-build-isolation", "--no-deps", "--no-index", str(src)],
                   check=True, env=env, cwd=tmp_path)
    where = subprocess.run([py, "-c", "from yade_scripts.core import data; print(data.reference())"], env=env,
                           cwd=tmp_path, capture_output=True, text=True, check=True).stdout.strip()
    assert where.startswith(str(venv)), where  # the installed copy, not the checkout
    run = os.path.join(where, "quasistatic-replicas", "qs-P1-I0.1-seed1")
    wg = str(venv / "bin" / "wetgran")
    done = subprocess.run([wg, "report", run, "--out", str(tmp_path / "report")], env=env, cwd=tmp_path,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    text = open(tmp_path / "report" / "report.md").read()
    summary = __import__("json").load(open(os.path.join(run, "summary.json")))
    assert f"{summary['values']['mu_star']['mean']:.4f}"[:5] in text  # its mu* is in the report
    # outside YADE's environment a command that runs YADE says how to get there, in one line
    demo = subprocess.run([wg, "demo"], env=env, cwd=tmp_path, capture_output=True, text=True)
    assert demo.returncode == 1 and demo.stderr.count("\n") == 1 and "yade-env" in demo.stderr


def test_a_target_runs_report_averages_over_its_summarys_window(tmp_path):
    # An error-target run chose its window's start as it went (the stop's MSER start, 2.01
    # here, not params' 0.51): the report's steady state is the summary's, mean for mean.
    from analysis.report import run_report
    run = os.path.join(data.reference(), "quasistatic-replicas", "qs-P1-I0.1-seed1")
    summary = __import__("json").load(open(os.path.join(run, "summary.json")))
    text = open(run_report(run, str(tmp_path))).read()
    assert f"Averaged over strain {summary['window'][0]:.3g} to" in text
    for name in ("mu_star", "Phi"):
        assert f"| {summary['values'][name]['mean']:.4g} ±" in text, name
