"""``python3 -m yade_scripts COMMAND ...``: the ``wetgran`` command in a checkout (``cli.wetgran``)."""
import sys

from yade_scripts.cli.wetgran import main

sys.exit(main())
