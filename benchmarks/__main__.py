"""``python -m benchmarks``: the benchmarks, with the options of ``ilc bench``."""

import sys

from benchmarks.cli import main

sys.exit(main())
