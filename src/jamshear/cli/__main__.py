"""``python3 -m jamshear.cli ...`` is the ``jamshear`` command."""

import sys

from jamshear.cli import main

sys.exit(main())
