"""``python -m granet``: the same command line as the ``granet`` script."""

import sys

from granet.cli import main

sys.exit(main())
