"""``python -m drake_geomp``: the same command line as ``drake-geomp``."""

import sys

from .app.cli import main

sys.exit(main())
