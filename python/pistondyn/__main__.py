"""``python -m pistondyn``: the ``pistondyn`` command."""

import sys

from pistondyn.cli import main

sys.exit(main())
