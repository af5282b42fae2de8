"""``python -m vib`` runs the command line."""

import sys

from vib.cli import main

sys.exit(main())
