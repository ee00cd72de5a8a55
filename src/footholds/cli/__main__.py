"""``python -m footholds.cli``: the same as the ``footholds`` command."""

import sys

from . import main

sys.exit(main())
