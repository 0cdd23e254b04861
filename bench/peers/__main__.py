"""``python -m peers``: run the peer benchmark (see :mod:`peers.run`)."""

import sys

from .run import main

sys.exit(main())
