"""``python -m blockwave``: the command line of :mod:`blockwave.cli`."""

import sys

from .cli import main

sys.exit(main())
