"""``python -m heliafc.cli``."""

import sys

from heliafc.cli.main import main

sys.exit(main())
