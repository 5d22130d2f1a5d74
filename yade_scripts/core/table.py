"""Parameter tables (the format ``yade-batch`` reads), parsed and checked without YADE.

The format is YADE's (``yade.utils.TableParamReader`` and ``readParamsFromTable``): ``#``
starts a comment, blank lines are skipped but counted, the first other line holds the
column names, each further line one run; cells are separated by blanks (so a cell holds
no blank) and are Python expressions evaluated with the ``math`` names (``inf``,
``sqrt(10)``), strings quoted; ``=`` repeats the cell of the previous run, ``*`` keeps the
default; a trailing ``!`` on a column name marks it for the description and columns
starting with ``!`` are environment settings (``!OMP_NUM_THREADS``), not parameters.
Without a ``description`` column one is built from the marked columns (all, if none is).

``problems(path)`` lists every problem of every line (unknown column, wrong number of
cells, a cell that does not evaluate, a value of the wrong type or out of range, two lines
with one description) so that nothing starts on a bad table. Each line's run lives in the
folder ``run_name(description)``.
"""
import math
import re
from typing import NamedTuple

from .params import ShearParams

_NAMES = {k: v for k, v in vars(math).items() if not k.startswith("_")}
_BUILTINS = {"True": True, "False": False, "None": None}


class Row(NamedTuple):
    line: int            # as an editor shows it
    description: str
    cells: dict          # column -> cell text, '=' resolved


def read(path):
    """(columns, rows, problems) of a table file, rows as ``Row``; a line with a different
    number of cells, or '=' with no run above, is a problem and not a row. Raises
    ValueError for a table with no column line."""
    with open(path) as fh:
        lines = [re.sub(r"\s*#.*", "", raw.rstrip("\n")) for raw in fh]
    usable = [(i + 1, ln.split()) for i, ln in enumerate(lines) if ln.strip()]
    if not usable:
        raise ValueError(f"{path}: no column names (the first line that is not blank or a comment)")
    (_, heads), runs = usable[0], usable[1:]
    marked = [h[:-1] for h in heads if h.endswith("!")] if "description" not in heads else []
    columns = [h[:-1] if h.endswith("!") else h for h in heads]
    rows, previous, bad = [], None, []
    for line, cells in runs:
        if len(cells) != len(columns):
            bad.append(f"line {line}: {len(cells)} cells for {len(columns)} columns (cells hold no blanks)")
            continue
        values = dict(zip(columns, cells))
        repeats = [c for c, v in values.items() if v == "="]
        if repeats and previous is None:
            bad.append(f"line {line}: '=' in column(s) {repeats} but no run above it")
            continue
        values.update({c: previous[c] for c in repeats})
        previous = values
        desc = values.get("description") or ",".join(f"{c}={values[c]}" for c in (marked or columns)).replace("'", "").replace('"', "")
        rows.append(Row(line, desc, values))
    return columns, rows, bad


def run_name(description):
    """The folder name of a run: its description with every character that is not a letter,
    digit, '.', '-' or '_' replaced by '_' (``P1-I0.0316`` stays as it is)."""
    return re.sub(r"[^\w.-]", "_", description)


def evaluate(cell):
    """A cell's value, as readParamsFromTable computes it (math names, no other builtins)."""
    return eval(cell, {"__builtins__": _BUILTINS, **_NAMES})  # noqa: S307 - the user's own table


def parameters(row):
    """The ShearParams a row asks for (``*`` cells keep the default); ValueError or TypeError
    naming what is wrong."""
    values, errors = {}, []
    for c, cell in row.cells.items():
        if c == "description" or c.startswith("!") or cell == "*":
            continue
        try:
            values[c] = evaluate(cell)
        except Exception as e:  # SyntaxError (a missing quote), NameError (an unquoted string), ...
            errors.append(f"{c} = {cell}: {type(e).__name__}: {e}" + (" (a missing quote?)" if isinstance(e, SyntaxError) else ""))
    try:
        params = ShearParams.from_mapping(values)
    except ValueError as e:  # the cells that did evaluate, checked all the same
        errors.append(str(e))
    if errors:
        raise ValueError("; ".join(errors))
    return params


def problems(path):
    """Every problem of the table at ``path``, as lines of text (empty: the table is good)."""
    try:
        columns, rows, bad = read(path)
    except (OSError, ValueError) as e:
        return [str(e)]
    known = set(ShearParams.__dataclass_fields__)
    unknown = [c for c in columns if c not in known and c != "description" and not c.startswith("!")]
    out = [f"column {c!r} is not a parameter (known: {', '.join(sorted(known))})" for c in unknown] + bad
    for row in rows:
        row = row._replace(cells={c: v for c, v in row.cells.items() if c not in unknown})
        try:
            parameters(row)
        except (TypeError, ValueError) as e:
            out.append(f"line {row.line} ({row.description}): {e}")
    if not rows and not bad:
        out.append("no runs: the table has column names only")
    seen = {}
    for row in rows:
        name = run_name(row.description)
        if name in seen:
            out.append(f"lines {seen[name]} and {row.line} have the same description {row.description!r} "
                       f"(folder {name}): give each line its own")
        seen.setdefault(name, row.line)
    return out
