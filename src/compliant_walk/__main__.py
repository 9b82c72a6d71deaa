"""``python -m compliant_walk``: the same as the ``compliant-walk`` command."""

import sys

from compliant_walk.cli import main

sys.exit(main())
