"""``python -m runs.cli``: the same as ``synvis``."""

import sys

from runs.cli.main import main

sys.exit(main())
