"""``python -m termshade``."""

import sys

from termshade.cli import main

sys.exit(main())
