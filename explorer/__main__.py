"""``python -m explorer``: the same command line as the ``explorer`` console script."""

import sys

from .cli import main

sys.exit(main())
