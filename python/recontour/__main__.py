"""``python -m recontour``: the same command line as the ``recontour`` script."""

import sys

from recontour.cli import main

sys.exit(main())
