"""``python -m pump_env``: the same command line as ``pump-env``."""

import sys

from .cli import main

sys.exit(main())
