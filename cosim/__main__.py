"""``python -m cosim`` = ``drillcosim``."""

import sys

from cosim.cli import main

sys.exit(main())
