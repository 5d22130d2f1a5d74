"""The name a command's usage and error lines give it: ``wetgran COMMAND`` while the
``wetgran`` command runs it (``cli.wetgran`` says so here: ``runpy`` replaces
``sys.argv[0]`` with the module's file), else the form a checkout runs, ``python3 -m MODULE``."""
WETGRAN = "wetgran"
_called = None  # what wetgran runs the command as, while it does


def called_as(text):
    """What the next command runs as (``None``: its module form)."""
    global _called
    _called = text


def name(module):
    """The command's name for its usage line."""
    return _called or f"python3 -m {module}"
