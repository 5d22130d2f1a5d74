"""Parameter tables: parsed as YADE parses them, every problem of every line reported, and
no run started on a bad table."""
import glob
import math
import os
import subprocess
import sys

import pytest

from yade_scripts.core import table

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TABLES = sorted(glob.glob(os.path.join(REPO, "yade_scripts", "tables", "*.table")))
BAD = """# a comment
description N I bogus force_model hysteresis
good 300 0.1 1 'maugis' True
b 300.5 2 1 maugis 2

c abc 0.1 1 'maugis True
d 10 = 1 'soulie' 1 extra
"""


@pytest.mark.parametrize("path", TABLES, ids=os.path.basename)
def test_the_package_tables_read_as_yade_reads_them(path):
    from yade.utils import TableParamReader
    yade_rows = TableParamReader(path).paramDict()
    columns, rows, problems = table.read(path)
    assert problems == [] and table.problems(path) == []
    assert [r.line for r in rows] == sorted(yade_rows)
    for r in rows:
        assert r.description == yade_rows[r.line]["description"]
        assert {c: v for c, v in r.cells.items() if c != "description"} == \
            {c: v for c, v in yade_rows[r.line].items() if c != "description"}
        p = table.parameters(r)
        assert p.N == int(r.cells["N"]) and p.I == pytest.approx(eval(r.cells["I"], vars(math)))


def test_every_problem_of_every_line_is_reported(tmp_path):
    path = tmp_path / "bad.table"
    path.write_text(BAD)
    found = "\n".join(table.problems(str(path)))
    for expected in ("column 'bogus' is not a parameter",
                     "line 7: 7 cells for 6 columns",
                     "line 4 (b): force_model = maugis: NameError",  # an unquoted string
                     "N = 300.5 is not an integer", "hysteresis = 2 is not True or False", "I = 2.0 (needs 0 < I <= 1)",
                     "line 6 (c): N = abc: NameError", "(a missing quote?)"):
        assert expected in found, found
    assert "line 3" not in found  # the good line has no problem


def test_equals_repeats_the_line_above_and_star_keeps_the_default(tmp_path):
    path = tmp_path / "t.table"
    path.write_text("N I! P_star strain\n64 0.1 inf 2\n= 0.2 1 *\n")
    _, rows, _ = table.read(str(path))
    a, b = (table.parameters(r) for r in rows)
    assert (b.N, b.I, b.P_star, b.strain) == (64, 0.2, 1.0, 10.0) and a.P_star == math.inf
    assert [r.description for r in rows] == ["I=0.1", "I=0.2"]


def test_the_checker_command_and_the_batch_job_refuse_a_bad_table(tmp_path):
    path = tmp_path / "bad.table"
    path.write_text(BAD)
    done = subprocess.run([sys.executable, "-m", "yade_scripts.cli.check_table", str(path)], cwd=REPO,
                          capture_output=True, text=True)
    assert done.returncode == 1 and done.stderr.count(str(path)) == 4
    ok = subprocess.run([sys.executable, "-m", "yade_scripts.cli.check_table", *TABLES], cwd=REPO, capture_output=True,
                        text=True)
    assert ok.returncode == 0 and "no problem" in ok.stdout
    env = dict(os.environ, YADE_BATCH=f"{path}:3", WETGRAN_BATCH_OUT=str(tmp_path / "out"))
    job = subprocess.run([sys.executable, os.path.join(REPO, "yade_scripts", "cli", "batch_job.py")], env=env, cwd=tmp_path,
                         capture_output=True, text=True)
    assert job.returncode != 0 and "no run starts" in job.stderr and "column 'bogus'" in job.stderr
    assert not (tmp_path / "out").exists()  # nothing started
