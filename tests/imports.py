"""The modules Python code imports, read with ``ast`` (imports inside functions included),
for the tests that audit them: the layers (``test_layers``) and the install lists
(``test_install_audit``)."""
import ast
import os

SKIP_DIRS = {".git", "build", "__pycache__", ".pytest_cache", "results"}


def imports(path, embedded=False):
    """The modules a module imports anywhere in its code, as written (relative ones with their
    leading dots; ``from x import y`` as ``x.y``). ``embedded``: also the imports of the
    Python source held in its string constants (scripts a test writes for a subprocess)."""
    names = set()
    for tree in _trees(open(path).read(), embedded):
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                base = "." * node.level + (node.module or "")
                names |= {base + ("." if base and not base.endswith(".") else "") + a.name for a in node.names}
    return names


def _trees(source, embedded):
    tree = ast.parse(source)
    yield tree
    if not embedded:
        return
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and "import " in node.value:
            try:
                yield from _trees(node.value, True)
            except SyntaxError:  # prose or a fragment (an f-string's pieces), not a script
                pass


def python_files(root):
    """Every ``.py`` file under ``root`` but build outputs, caches and results, sorted."""
    found = []
    for folder, dirs, files in os.walk(root):
        dirs[:] = [d for d in dirs if d not in SKIP_DIRS]
        found += [os.path.join(folder, f) for f in files if f.endswith(".py")]
    return sorted(found)
