"""``python -m swellgrow``: the same command line as ``swellgrow``."""

import sys

from swellgrow.cli.main import main

sys.exit(main())
