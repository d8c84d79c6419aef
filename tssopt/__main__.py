"""``python -m tssopt``: the command line."""

import sys

from tssopt.cli import main

sys.exit(main())
